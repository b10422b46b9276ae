"""The strict protocol: real subjects held out with the synthetic template re-fitted per fold.

- :mod:`.folds`: leave-real-subjects-out CV with the template re-fitted on each fold's
  training subjects (``refit_template_cv``, ``StrictOptions``);
- :mod:`.scoring`: what one fold scores on its held-out subjects (the smoothed,
  personalised, calibrated, oracle and event-timed rows) and the summary over folds;
- :mod:`.rows`: the names of the summary's rows (torch-free, for the report and the CLI);
- :mod:`.repeated`: the protocol repeated over several fold splits;
- :mod:`.stride_floor`, :mod:`.offset_bound`: the two yardsticks computed from the labels.
"""
