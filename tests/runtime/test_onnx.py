"""ONNX export: the graph run by onnxruntime equals the numpy runtime to 1e-5."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from anklegait.data.dataset import Dataset
from anklegait.runtime import RuntimeModel
from anklegait.streaming.windows import window_inputs

pytest.importorskip("onnxruntime", reason="the 'onnx' extra is not installed")


@pytest.mark.parametrize("arch", ["ours", "paper"])
def test_onnx_matches_the_runtime(
    arch: str, toy: Dataset, tmp_path: Path, request: pytest.FixtureRequest
) -> None:
    from anklegait.runtime.onnx import export_onnx, onnx_predict, onnx_session

    est = request.getfixturevalue(f"{arch}_est")
    rm = RuntimeModel.from_estimator(est)
    x = window_inputs(toy.frame, est.config_.window)
    report = export_onnx(rm, tmp_path, check_windows=x)
    path = Path(report["onnx"])
    assert path.is_file() and report["n_checked"] == len(x)
    got = onnx_predict(onnx_session(path), rm, x)
    ref = rm.predict_windows(x)
    for name, values in ref.items():
        d = got[name] - values
        if name == "phase_pct":
            d = np.mod(d + 50.0, 100.0) - 50.0
        # float32 graph: 1e-5 absolute, relative for values above 1 (one ulp of 100 is 7.6e-6)
        assert np.all(np.abs(d) <= 1e-5 * np.maximum(1.0, np.abs(values))), name
    assert max(report["max_abs_error"].values()) < 1e-4


def test_default_check_windows(ours_est: Any, tmp_path: Path) -> None:
    from anklegait.runtime.onnx import export_onnx

    report = export_onnx(RuntimeModel.from_estimator(ours_est), tmp_path)
    assert report["n_checked"] == 512 and report["opset"] == 17
    assert report["max_abs_error"]["mid"] < 1e-5
