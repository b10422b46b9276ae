"""The gait-recognition stage's settings (the stage itself runs in the tiny demo,
``tests/report/test_browser.py``, and in ``tests/models/test_evaluation.py``)."""

from __future__ import annotations

import pytest

from anklegait.demo.gait import TINY_OURS, TINY_PAPER, GaitSettings


def test_presets() -> None:
    assert GaitSettings.preset() == GaitSettings(quick=True)
    assert GaitSettings.preset(full=True, backend="serial") == GaitSettings(False, backend="serial")
    tiny = GaitSettings.preset(tiny=True)
    assert tiny.quick and tiny.ours_params == TINY_OURS and tiny.paper_params == TINY_PAPER


def test_validation() -> None:
    with pytest.raises(ValueError):
        GaitSettings(backend="gpu")
