"""Causal one-sample-at-a-time building blocks shared by evaluation and the device.

Torch-free (numpy, scipy, pandas, ``anklegait.data`` and the top-level modules only), below
both ``models`` and ``runtime`` so that a model is scored with the same arithmetic the
runtime and the generated C run:

- :mod:`.windows`: the causal IMU history windows a network sees (``WindowSpec``,
  ``window_inputs``) and the trial-then-time row order of a frame (``trial_order``);
- :mod:`.smoothing`: the causal smoother of speed and phase (``SmootherConfig``,
  ``SpeedAverage``, ``CausalSmoother``, ``smooth_predictions`` over a frame);
- :mod:`.event_timer`: the time-based phase from the shank's last event
  (``StreamingEventTimer``, the detector's settings ``EventDetectorConfig``);
- :mod:`.event_phase`: that phase blended into the network's (``StreamingPhaseFusion``,
  ``PhaseFusionConfig``) and its model-folder JSON form (``EVENT_PHASE_FILE``,
  ``event_phase_params``, ``streaming_fusion``).
"""
