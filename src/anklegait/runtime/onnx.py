"""ONNX export of a :class:`RuntimeModel` (the ``onnx`` extra), checked with onnxruntime.

The graph (opset 17) computes steps 2-5 of ``runtime/spec.py`` on a batch of windows:

- input ``x``: float32 ``(batch, n_inputs)``, the raw (un-normalised) window, tap-major and
  newest first, as :meth:`RuntimeModel.predict_windows` takes it;
- outputs ``mid`` ``(batch, n_mid)`` and ``fin`` ``(batch, n_fin)`` (the networks' outputs in
  standardised target units) and ``targets`` ``(batch, n_targets)`` = ``concat(mid, fin) ×
  target_scale + target_mean`` in physical units (float32).

Decoding the targets to phase/speed/angle/velocity (``atan2`` of the phase vector, ``mod``)
is :meth:`RuntimeModel.decode`; ONNX has no ``atan2`` operator, so it stays outside the graph.
The window (ring buffer) is the caller's, as in the C export.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from anklegait._extras import require
from anklegait.runtime.spec import N_MID, Dense, RuntimeModel

OPSET = 17
ONNX_NAME = "anklegait_model.onnx"


def build_onnx(model: RuntimeModel) -> Any:
    """The ``onnx.ModelProto`` of ``model`` (checked by ``onnx.checker``)."""
    onnx = require("onnx", "onnx")
    helper, tp = onnx.helper, onnx.TensorProto
    inits: list[Any] = []
    nodes: list[Any] = []

    def const(name: str, value: NDArray[Any]) -> str:
        inits.append(onnx.numpy_helper.from_array(np.ascontiguousarray(value), name))
        return name

    def stage(prefix: str, x: str, layers: tuple[Dense, ...]) -> str:
        h = x
        for i, layer in enumerate(layers):
            w = const(f"{prefix}.{i}.weight", layer.weight)
            b = const(f"{prefix}.{i}.bias", layer.bias)
            out = f"{prefix}.{i}.out"
            nodes.append(helper.make_node("Gemm", [h, w, b], [out], transB=1))
            if layer.relu:
                nodes.append(helper.make_node("Relu", [out], [out + ".relu"]))
                out += ".relu"
            h = out
        return h

    mean = const("input_mean", model.input_mean)
    scale = const("input_scale", model.input_scale)
    nodes.append(helper.make_node("Sub", ["x", mean], ["x_centred"]))
    nodes.append(helper.make_node("Div", ["x_centred", scale], ["xn"]))
    mid = stage("stage1", "xn", model.stage1)
    nodes.append(helper.make_node("Identity", [mid], ["mid"]))
    s2_in = "mid"
    if model.stage2_takes_input:
        nodes.append(helper.make_node("Concat", ["xn", "mid"], ["stage2_in"], axis=1))
        s2_in = "stage2_in"
    fin = stage("stage2", s2_in, model.stage2)
    nodes.append(helper.make_node("Identity", [fin], ["fin"]))
    t_scale = const("target_scale", model.target_scale.astype(np.float32))
    t_mean = const("target_mean", model.target_mean.astype(np.float32))
    nodes.append(helper.make_node("Concat", ["mid", "fin"], ["y_std"], axis=1))
    nodes.append(helper.make_node("Mul", ["y_std", t_scale], ["y_scaled"]))
    nodes.append(helper.make_node("Add", ["y_scaled", t_mean], ["targets"]))
    n_mid = N_MID[model.arch]
    n_fin = len(model.target_names) - n_mid
    graph = helper.make_graph(
        nodes,
        f"anklegait_{model.arch}",
        [helper.make_tensor_value_info("x", tp.FLOAT, ["batch", model.n_inputs])],
        [
            helper.make_tensor_value_info("mid", tp.FLOAT, ["batch", n_mid]),
            helper.make_tensor_value_info("fin", tp.FLOAT, ["batch", n_fin]),
            helper.make_tensor_value_info("targets", tp.FLOAT, ["batch", n_mid + n_fin]),
        ],
        inits,
    )
    proto = helper.make_model(
        graph, opset_imports=[helper.make_opsetid("", OPSET)], producer_name="anklegait"
    )
    proto.ir_version = min(proto.ir_version, 9)
    doc = {"targets": ",".join(model.target_names), "signals": ",".join(model.signals)}
    doc["lags_s"] = ",".join(f"{v:g}" for v in model.lags_s)
    onnx.helper.set_model_props(proto, doc)
    onnx.checker.check_model(proto)
    return proto


def onnx_session(path: str | Path) -> Any:
    """An onnxruntime session on one CPU thread."""
    ort = require("onnxruntime", "onnx")
    opts = ort.SessionOptions()
    opts.intra_op_num_threads = 1
    opts.inter_op_num_threads = 1
    return ort.InferenceSession(str(path), opts, providers=["CPUExecutionProvider"])


def onnx_predict(session: Any, model: RuntimeModel, x: NDArray[np.floating]) -> dict[str, Any]:
    """Decoded outputs of raw windows through onnxruntime (decoding by ``model.decode``)."""
    mid, fin, _ = session.run(None, {"x": np.asarray(x, dtype=np.float32)})
    return model.decode(mid, fin)


def export_onnx(
    model: RuntimeModel, out_dir: str | Path, check_windows: NDArray[np.floating] | None = None
) -> dict[str, Any]:
    """Write ``out_dir/anklegait_model.onnx``; check it with onnxruntime against the numpy
    runtime on ``check_windows`` (default: 512 seeded windows of the input distribution) and
    return ``{"onnx": path, "opset", "max_abs_error": {...}, "n_checked"}``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / ONNX_NAME
    proto = build_onnx(model)
    path.write_bytes(proto.SerializeToString())
    if check_windows is None:
        rng = np.random.default_rng(0)
        noise = rng.standard_normal((512, model.n_inputs)).astype(np.float32)
        check_windows = model.input_mean + noise * model.input_scale
    x = np.asarray(check_windows, dtype=np.float32)
    sess = onnx_session(path)
    mid, fin, targets = sess.run(None, {"x": x})
    ref_mid, ref_fin = model.forward(model.normalize(x))
    ref = model.decode(ref_mid, ref_fin)
    got = model.decode(mid, fin)
    errors = {"mid": _max_abs(mid, ref_mid), "fin": _max_abs(fin, ref_fin)}
    scaled = np.concatenate([ref_mid, ref_fin], axis=1) * model.target_scale + model.target_mean
    errors["targets_rel"] = float(np.max(np.abs(targets - scaled) / model.target_scale))
    for name, values in ref.items():
        d = np.asarray(got[name]) - values
        if name == "phase_pct":
            d = np.mod(d + 50.0, 100.0) - 50.0
        errors[name] = float(np.max(np.abs(d)))
    return {"onnx": str(path), "opset": OPSET, "n_checked": len(x), "max_abs_error": errors}


def _max_abs(a: NDArray[Any], b: NDArray[Any]) -> float:
    return float(np.max(np.abs(np.asarray(a, dtype=float) - np.asarray(b, dtype=float))))
