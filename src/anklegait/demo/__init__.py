"""``anklegait demo``: the whole pipeline on the built-in defaults, written as an HTML report.

One module per stage, each with a frozen, validated settings dataclass (``preset(full=...,
tiny=...)`` gives the quick, ``--full`` and ``--tiny`` values) and a ``run_<stage>(settings,
...)`` that computes with the domain packages and returns the stage's result:

- :mod:`~anklegait.demo.data`: synthetic cohort, real recordings, synthetic vs real;
- :mod:`~anklegait.demo.gait`: gait recognition (train, evaluate, baselines, personalisation);
- :mod:`~anklegait.demo.runtime`: the streaming runtime's post-filter study;
- :mod:`~anklegait.demo.export`: the runtime model as C on the emulated Cortex-M4F;
- :mod:`~anklegait.demo.spring`: the SEA spring design study;
- :mod:`~anklegait.demo.prosthesis`: spec sheet, the seed's field test, stiffness sweep;
- :mod:`~anklegait.demo.hardware`: the 100 Hz loop on simulated devices.

:func:`~anklegait.demo.pipeline.run_demo` orders and times the stages and hands each result
to its renderer in :mod:`anklegait.report.sections`, which only adds tables, figures and text.
"""

from anklegait.demo.gait import TINY_OURS, TINY_PAPER
from anklegait.demo.pipeline import DemoConfig, DemoResult, run_demo

__all__ = ["TINY_OURS", "TINY_PAPER", "DemoConfig", "DemoResult", "run_demo"]
