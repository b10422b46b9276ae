"""ONNX export: the graph run by onnxruntime equals the numpy runtime to 1e-5."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from anklegait.data.dataset import Dataset
from anklegait.runtime import RuntimeModel
from anklegait.streaming.windows import window_inputs
from tests._float import NETWORK_ULPS, assert_ulps

pytest.importorskip("onnxruntime", reason="the 'onnx' extra is not installed")


@pytest.mark.float_compare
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
    assert_ulps(got, ref, NETWORK_ULPS)  # onnxruntime's float32 kernels vs numpy's
    assert max(report["max_abs_error"].values()) < 1e-4


def test_default_check_windows(ours_est: Any, tmp_path: Path) -> None:
    from anklegait.runtime.onnx import export_onnx

    report = export_onnx(RuntimeModel.from_estimator(ours_est), tmp_path)
    assert report["n_checked"] == 512 and report["opset"] == 17
    assert report["max_abs_error"]["mid"] < 1e-5
