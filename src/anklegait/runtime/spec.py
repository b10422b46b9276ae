"""``RuntimeModel``: a fitted two-stage network as plain float32 arrays, without torch.

This is the one description of a trained model that every runtime back end executes (the
numpy streaming estimator here, the ONNX export, the generated C of ``runtime/export``).
It is built from a fitted ``NetworkEstimator`` (:meth:`RuntimeModel.from_estimator`), from a
model folder (:meth:`RuntimeModel.from_model_dir`, reads ``weights.safetensors`` and the JSON
files with numpy only, and the optional ``post_filter.json``, ``event_phase.json`` and
``normative.json``), or from its own single-file form (:meth:`save` / :meth:`load`, an
``.npz`` holding the arrays and one JSON string ``meta``).

The computation of one sample, in order (``x`` has ``n_inputs = len(lags) * len(signals)``):

1. **Window** (:attr:`signals`, :attr:`lags_s`). ``signals`` are IMU column names (a subset
   of ``anklegait.data.schema.IMU_COLUMNS``, in that order; :attr:`signal_index` gives their
   positions in the six-signal IMU sample). ``lags_s`` are the tap delays in seconds, 0
   first. At a sample rate ``r`` Hz tap ``j`` is the sample ``round(lags_s[j] * r)`` samples
   back (:meth:`lag_samples`); before a trial's first sample the first sample repeats. ``x``
   is **tap-major, newest first**: ``x[j * n_signals + s]`` = signal ``s`` at tap ``j``.
   ``paper`` has one tap (lag 0, six signals); ``ours`` 11 taps 0.04 s apart (0.4 s).
2. **Input normalisation**: ``xn = (x - input_mean) / input_scale`` (float32, length
   ``n_inputs``).
3. **Stage 1** (:attr:`stage1`, a tuple of :class:`Dense`): ``h = xn``; for each layer
   ``h = W @ h + b`` with ``W`` of shape ``(n_out, n_in)`` (torch's layout, row-major),
   followed by ``max(h, 0)`` when ``layer.relu``. Every layer but the last has a ReLU. The
   result is the *middle* output ``mid`` (2 values for ``paper``, 4 for ``ours``).
4. **Stage 2** (:attr:`stage2`, same form): its input is ``mid`` (``paper``), or the
   concatenation ``[xn, mid]`` when :attr:`stage2_takes_input` (``ours``). The result is the
   *final* output ``fin`` (2 values for ``paper``, 3 for ``ours``).
5. **De-normalisation**: ``y = concat(mid, fin) * target_scale + target_mean`` (float64 in
   Python; the targets are named by :attr:`target_names`).
6. **Decoding** (:meth:`decode`) to the four outputs (``anklegait.data.schema.LABEL_COLUMNS``):

   - ``paper`` (targets phase_pct, speed_mps, ankle_angle_deg, ankle_velocity_dps):
     phase = ``mod(y0, 100)``, speed = ``y1``, angle = ``y2``, velocity = ``y3``.
   - ``ours`` (targets phase_cos, phase_sin, speed_mps, phase_rate_pct_s, ankle_angle_deg,
     ankle_velocity_dps, ankle_dangle_dphase_deg_pct; cos/sin have mean 0, scale 1):
     phase = ``mod(degrees(atan2(y1, y0)) / 3.6, 100)``, speed = ``y2``, angle = ``y4``;
     velocity by :attr:`velocity_mode`: ``direct`` = ``y5``, ``chain`` = ``y6 * y3`` (dα/dφ
     × phase rate, rounded in float32 as torch does), ``mean`` = their average. ``y3``
     (phase rate, %/s) is also returned as ``phase_rate_pct_s``.

The outputs are then clamped to the prosthesis's range (:class:`MotionLimits` in
``runtime.health``) and optionally post-filtered (:attr:`post_filter`, the fitted Lipschitz
bounds of ``runtime.filter``, stored here so every back end filters alike).
"""

from __future__ import annotations

import json
import math
import re
import zipfile
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from anklegait._json import dumps
from anklegait.data.schema import IMU_COLUMNS
from anklegait.errors import AnkleGaitError, ParameterError
from anklegait.models.archs import N_MID, SIGNAL_SETS, TARGETS
from anklegait.models.checksums import ModelIntegrityError
from anklegait.runtime.integrity import check_weights, integrity, verify_npz
from anklegait.runtime.normative import NORMATIVE_FILE, NormativeTable
from anklegait.streaming.event_phase import EVENT_PHASE_FILE

F32 = NDArray[np.float32]
F64 = NDArray[np.float64]

#: Version of the ``.npz`` runtime-model file.
RUNTIME_FORMAT = "anklegait-runtime-model"
RUNTIME_FORMAT_VERSION = 1
#: Optional file in a model folder with the fitted post-filter (``FilterParams.to_dict``).
POST_FILTER_FILE = "post_filter.json"

VELOCITY_MODES: tuple[str, ...] = ("direct", "chain", "mean")


class RuntimeModelError(AnkleGaitError):
    """A runtime model (or the model folder it is read from) is missing, corrupt or invalid."""


@dataclass(frozen=True, eq=False)
class Dense:
    """One fully connected layer ``y = weight @ x + bias`` (float32), then ReLU if ``relu``."""

    weight: F32  # (n_out, n_in)
    bias: F32  # (n_out,)
    relu: bool

    @property
    def n_in(self) -> int:
        """Input width."""
        return int(self.weight.shape[1])

    @property
    def n_out(self) -> int:
        """Output width."""
        return int(self.weight.shape[0])

    def __call__(self, h: NDArray[np.floating]) -> F32:
        """Apply the layer to one vector ``(n_in,)`` or a batch ``(n, n_in)``."""
        y = (np.asarray(h, dtype=np.float32) @ self.weight.T + self.bias).astype(np.float32)
        return np.maximum(y, np.float32(0.0)) if self.relu else y


@dataclass(frozen=True, eq=False)
class RuntimeModel:
    """A fitted two-stage network as float32 arrays; see the module docstring for the maths."""

    arch: str
    signals: tuple[str, ...]
    lags_s: tuple[float, ...]
    input_mean: F32
    input_scale: F32
    stage1: tuple[Dense, ...]
    stage2: tuple[Dense, ...]
    stage2_takes_input: bool
    target_mean: F64
    target_scale: F64
    velocity_mode: str = "mean"
    speed_range_mps: tuple[float, float] = (0.0, float("inf"))
    post_filter: dict[str, Any] | None = None
    meta: dict[str, Any] = field(default_factory=dict)
    event_phase: dict[str, Any] | None = None
    #: the normative stage 2's table (``runtime.normative``; used only when asked for)
    normative: NormativeTable | None = None

    def __post_init__(self) -> None:
        check_model(self)

    # ------------------------------------------------------------------ geometry
    @property
    def target_names(self) -> tuple[str, ...]:
        """Names of ``concat(mid, fin)`` after de-normalisation."""
        return TARGETS[self.arch]

    @property
    def n_signals(self) -> int:
        """Signals per tap."""
        return len(self.signals)

    @property
    def n_taps(self) -> int:
        """Taps in the history window."""
        return len(self.lags_s)

    @property
    def n_inputs(self) -> int:
        """Network input width ``n_taps * n_signals``."""
        return self.n_taps * self.n_signals

    @property
    def signal_index(self) -> tuple[int, ...]:
        """Positions of :attr:`signals` in a six-signal IMU sample (``IMU_COLUMNS`` order)."""
        return tuple(IMU_COLUMNS.index(s) for s in self.signals)

    @property
    def history_s(self) -> float:
        """Length of the history window (s)."""
        return float(self.lags_s[-1])

    def lag_samples(self, rate_hz: float) -> NDArray[np.int64]:
        """Tap delays in samples at ``rate_hz`` (as the training windows round them)."""
        return np.rint(np.asarray(self.lags_s) * float(rate_hz)).astype(np.int64)

    @property
    def layers(self) -> tuple[Dense, ...]:
        """All layers, stage 1 then stage 2."""
        return (*self.stage1, *self.stage2)

    @property
    def macs(self) -> int:
        """Multiply-accumulates of one forward pass."""
        return sum(layer.n_in * layer.n_out for layer in self.layers)

    @property
    def n_weights(self) -> int:
        """Number of stored parameters (weights, biases, normalisation)."""
        params = sum(layer.weight.size + layer.bias.size for layer in self.layers)
        return int(params + 2 * self.n_inputs + 2 * len(self.target_names))

    # ------------------------------------------------------------------ batch forward
    def normalize(self, x: NDArray[np.floating]) -> F32:
        """``(x - input_mean) / input_scale`` as float32."""
        return ((np.asarray(x, dtype=np.float32) - self.input_mean) / self.input_scale).astype(
            np.float32
        )

    def forward(self, xn: NDArray[np.floating]) -> tuple[F32, F32]:
        """Middle and final outputs of normalised inputs ``(n, n_inputs)`` or ``(n_inputs,)``."""
        h = np.asarray(xn, dtype=np.float32)
        for layer in self.stage1:
            h = layer(h)
        mid = h
        h = np.concatenate([xn, mid], axis=-1) if self.stage2_takes_input else mid
        for layer in self.stage2:
            h = layer(h)
        return mid, h

    def decode(self, mid: NDArray[np.floating], fin: NDArray[np.floating]) -> dict[str, F64]:
        """The four outputs (plus ``phase_rate_pct_s`` for ``ours``) from network outputs."""
        y = np.concatenate([np.atleast_2d(mid), np.atleast_2d(fin)], axis=1).astype(np.float64)
        y = y * self.target_scale + self.target_mean
        if self.arch == "paper":
            return {
                "phase_pct": np.mod(y[:, 0], 100.0),
                "speed_mps": y[:, 1],
                "ankle_angle_deg": y[:, 2],
                "ankle_velocity_dps": y[:, 3],
            }
        direct, chain = y[:, 5], self._chain_velocity(np.atleast_2d(mid), np.atleast_2d(fin))
        vel = {"direct": direct, "chain": chain, "mean": 0.5 * (direct + chain)}
        return {
            "phase_pct": np.mod(np.degrees(np.arctan2(y[:, 1], y[:, 0])) / 3.6, 100.0),
            "speed_mps": y[:, 2],
            "ankle_angle_deg": y[:, 4],
            "ankle_velocity_dps": vel[self.velocity_mode],
            "phase_rate_pct_s": y[:, 3],
        }

    def _chain_velocity(self, mid: NDArray[np.floating], fin: NDArray[np.floating]) -> F64:
        """dα/dφ × phase rate (deg/s), rounded in float32 exactly as the torch model does."""
        m = self.target_mean.astype(np.float32)
        s = self.target_scale.astype(np.float32)
        rate = mid[:, 3].astype(np.float32) * s[3] + m[3]
        slope = fin[:, 2].astype(np.float32) * s[6] + m[6]
        chain_n = (slope * rate - m[5]) / s[5]
        return chain_n.astype(np.float64) * self.target_scale[5] + self.target_mean[5]

    def predict_windows(self, x: NDArray[np.floating]) -> dict[str, F64]:
        """Decoded outputs of raw (un-normalised) windows ``(n, n_inputs)``."""
        return self.decode(*self.forward(self.normalize(np.atleast_2d(x))))

    # ------------------------------------------------------------------ constructors
    @staticmethod
    def from_estimator(est: Any) -> RuntimeModel:
        """From a fitted ``NetworkEstimator`` (its torch weights are copied once)."""
        if not hasattr(est, "net_"):
            raise RuntimeModelError("RuntimeModel.from_estimator: the estimator is not fitted")
        state = {k: v.detach().cpu().numpy().copy() for k, v in est.net_.state_dict().items()}
        config = est.config_.to_dict() if hasattr(est.config_, "to_dict") else vars(est.config_)
        return _assemble(
            config,
            state,
            {"mean": est.input_norm_.mean, "scale": est.input_norm_.scale},
            {"mean": est.target_norm_.mean, "scale": est.target_norm_.scale},
            tuple(getattr(est, "speed_range_mps_", (0.0, float("inf")))),
            {"source": "estimator", "seed": getattr(est, "seed", None)},
            where="estimator",
        )

    @staticmethod
    def from_model_dir(directory: str | Path) -> RuntimeModel:
        """From a model folder (``docs/models.md``) with numpy only: no torch is imported."""
        from safetensors.numpy import load_file

        from anklegait.models.checksums import verify

        path = Path(directory)
        for name in ("model.json", "normalization.json", "weights.safetensors"):
            if not (path / name).is_file():
                raise RuntimeModelError(f"{path / name}: missing file (not a model folder?)")
        verify(path)  # a changed file is refused before anything is read
        meta = _read_json(path / "model.json")
        norm = _read_json(path / "normalization.json")
        try:
            state = load_file(str(path / "weights.safetensors"))
        except Exception as exc:  # safetensors raises several types
            raise RuntimeModelError(f"{path / 'weights.safetensors'}: unreadable ({exc})") from exc
        check_weights(state, path / "weights.safetensors")
        if not isinstance(meta, dict) or "config" not in meta:
            raise RuntimeModelError(f"{path / 'model.json'}: no 'config' field")
        if not isinstance(norm, dict) or "input" not in norm or "target" not in norm:
            raise RuntimeModelError(f"{path / 'normalization.json'}: needs 'input' and 'target'")
        speed = tuple(meta.get("speed_range_mps", (0.0, float("inf"))))
        info = {"source": str(path), "seed": meta.get("seed")}
        model = _assemble(
            meta["config"], state, norm["input"], norm["target"], speed, info, where=str(path)
        )
        extra = path / POST_FILTER_FILE
        model = model.with_post_filter(_read_object(extra)) if extra.is_file() else model
        event = path / EVENT_PHASE_FILE
        model = model.with_event_phase(_read_object(event)) if event.is_file() else model
        table = path / NORMATIVE_FILE
        return model.with_normative(NormativeTable.load(table)) if table.is_file() else model

    def with_post_filter(self, params: dict[str, Any] | None) -> RuntimeModel:
        """A copy carrying the post-filter parameters (``runtime.filter``'s JSON form)."""
        return replace(self, post_filter=params)

    def with_event_phase(self, params: dict[str, Any] | None) -> RuntimeModel:
        """A copy whose streaming phase is blended with the time since the last shank event
        (``streaming.event_phase.event_phase_params``' JSON form; ``None``: the network's)."""
        return replace(self, event_phase=params)

    def with_normative(self, table: NormativeTable | None) -> RuntimeModel:
        """A copy carrying the normative stage 2's table (``None``: none)."""
        return replace(self, normative=table)

    # ------------------------------------------------------------------ single-file form
    def save(self, file: str | Path) -> Path:
        """Write the model as one ``.npz`` (arrays + a JSON ``meta`` string); return the path."""
        out = Path(file)
        out.parent.mkdir(parents=True, exist_ok=True)
        arrays: dict[str, NDArray[Any]] = {
            "input_mean": self.input_mean,
            "input_scale": self.input_scale,
            "target_mean": self.target_mean,
            "target_scale": self.target_scale,
        }
        for stage, layers in (("stage1", self.stage1), ("stage2", self.stage2)):
            for i, layer in enumerate(layers):
                arrays[f"{stage}.{i}.weight"] = layer.weight
                arrays[f"{stage}.{i}.bias"] = layer.bias
        meta = {
            "format": RUNTIME_FORMAT,
            "format_version": RUNTIME_FORMAT_VERSION,
            "arch": self.arch,
            "signals": list(self.signals),
            "lags_s": list(self.lags_s),
            "stage2_takes_input": self.stage2_takes_input,
            "relu": {
                "stage1": [layer.relu for layer in self.stage1],
                "stage2": [layer.relu for layer in self.stage2],
            },
            "velocity_mode": self.velocity_mode,
            "speed_range_mps": list(self.speed_range_mps),
            "post_filter": self.post_filter,
            "event_phase": self.event_phase,
            "meta": self.meta,
        }
        if self.normative is not None:  # only then: files without one keep their bytes
            meta["normative"] = self.normative.to_dict()
        with out.open("wb") as fh:
            savez: Any = np.savez
            meta["integrity"] = integrity(meta, arrays)
            savez(fh, meta=np.array(dumps(meta, indent=None)), **arrays)
        return out

    @staticmethod
    def load(file: str | Path) -> RuntimeModel:
        """Inverse of :meth:`save`; errors name the file and the field."""
        path = Path(file)
        try:
            with np.load(path, allow_pickle=False) as z:
                arrays = {k: z[k] for k in z.files}
        except (OSError, ValueError, zipfile.BadZipFile) as exc:
            raise RuntimeModelError(f"{path}: not a readable .npz runtime model ({exc})") from exc
        try:
            meta_text = str(arrays.pop("meta"))
            meta = json.loads(meta_text)
            if meta.get("format") != RUNTIME_FORMAT:
                raise RuntimeModelError(f"{path}: field 'format' is not {RUNTIME_FORMAT!r}")
            if meta.get("format_version") != RUNTIME_FORMAT_VERSION:
                raise RuntimeModelError(
                    f"{path}: field 'format_version' is {meta.get('format_version')!r}, "
                    f"this version reads {RUNTIME_FORMAT_VERSION}"
                )
            verify_npz(path, meta, arrays)
            stages = {
                s: tuple(
                    Dense(arrays[f"{s}.{i}.weight"], arrays[f"{s}.{i}.bias"], bool(relu))
                    for i, relu in enumerate(meta["relu"][s])
                )
                for s in ("stage1", "stage2")
            }
            return RuntimeModel(
                arch=meta["arch"],
                signals=tuple(meta["signals"]),
                lags_s=tuple(float(v) for v in meta["lags_s"]),
                input_mean=arrays["input_mean"],
                input_scale=arrays["input_scale"],
                stage1=stages["stage1"],
                stage2=stages["stage2"],
                stage2_takes_input=bool(meta["stage2_takes_input"]),
                target_mean=arrays["target_mean"],
                target_scale=arrays["target_scale"],
                velocity_mode=meta["velocity_mode"],
                speed_range_mps=_speed_range(meta["speed_range_mps"]),
                post_filter=meta.get("post_filter"),
                meta=meta.get("meta", {}),
                event_phase=meta.get("event_phase"),
                normative=(
                    NormativeTable.from_dict(meta["normative"], f"{path}: field 'normative'")
                    if meta.get("normative")
                    else None
                ),
            )
        except KeyError as exc:
            raise RuntimeModelError(f"{path}: missing field or array {exc}") from exc
        except ModelIntegrityError as exc:
            if str(exc).startswith(str(path)):
                raise
            raise ModelIntegrityError(f"{path}: {exc}") from exc
        except (TypeError, ValueError) as exc:
            raise RuntimeModelError(f"{path}: invalid runtime model ({exc})") from exc
        except RuntimeModelError as exc:
            if str(exc).startswith(str(path)):
                raise
            raise RuntimeModelError(f"{path}: {exc}") from exc


def _speed_range(value: Any) -> tuple[float, float]:
    """The stored speed range (m/s); strict JSON writes an unbounded end as null (files of
    earlier versions hold -Infinity/Infinity, which the reader also takes)."""
    lo, hi = value
    return (-math.inf if lo is None else float(lo), math.inf if hi is None else float(hi))


def save_post_filter(folder: str | Path, params: dict[str, Any]) -> Path:
    """Write ``params`` (``runtime.filter.FilterParams``' JSON form, validated first) as
    ``folder/post_filter.json`` and re-seal the folder's checksum manifest (after checking
    the folder still matches it): every command that loads the folder then runs the filter
    the device runs. Returns the path."""
    from anklegait.models.checksums import add_sealed
    from anklegait.runtime.filter import FilterParams

    FilterParams.from_dict(params)
    return add_sealed(folder, POST_FILTER_FILE, params)


def load_runtime_model(path: str | Path) -> RuntimeModel:
    """A model folder or a ``.npz`` runtime model, whichever ``path`` is (``"default"``:
    the shipped model, ``models.pretrained``)."""
    from anklegait.models.pretrained import resolve_model

    p = resolve_model(path)
    if p.is_dir():
        return RuntimeModel.from_model_dir(p)
    if p.is_file():
        return RuntimeModel.load(p)
    raise RuntimeModelError(f"{p}: no such model folder or .npz runtime model")


# --------------------------------------------------------------------------- assembly


def window_lags_s(history_s: float, step_s: float) -> tuple[float, ...]:
    """Tap delays (s) as ``WindowSpec.lags_s``: ``0, step, 2 step, ...`` up to ``history_s``."""
    n = round(float(history_s) / float(step_s))
    return tuple(float(v) for v in np.arange(n + 1, dtype=float) * float(step_s))


def _signals(value: Any, where: str) -> tuple[str, ...]:
    if isinstance(value, str):
        if value not in SIGNAL_SETS:
            raise RuntimeModelError(f"{where}: config field 'signals' unknown: {value!r}")
        return SIGNAL_SETS[value]
    return tuple(str(v) for v in value)


def _sort_key(name: str) -> tuple[Any, ...]:
    return tuple(int(p) if p.isdigit() else p for p in name.split("."))


def _stage_layers(state: dict[str, NDArray[Any]], stage: str, where: str) -> tuple[Dense, ...]:
    """The Linear layers of ``stage`` in module order; ReLU after all but the last."""
    names = sorted(
        (k for k in state if re.fullmatch(rf"{stage}\.(\d+\.)*weight", k)), key=_sort_key
    )
    if not names:
        raise RuntimeModelError(f"{where}: no '{stage}.*.weight' tensors in the weights")
    layers = []
    for i, name in enumerate(names):
        bias_name = name[: -len("weight")] + "bias"
        if bias_name not in state:
            raise RuntimeModelError(f"{where}: weights lack '{bias_name}'")
        w = np.ascontiguousarray(state[name], dtype=np.float32)
        b = np.ascontiguousarray(state[bias_name], dtype=np.float32)
        layers.append(Dense(w, b, relu=i < len(names) - 1))
    return tuple(layers)


def _assemble(
    config: dict[str, Any],
    state: dict[str, NDArray[Any]],
    input_norm: dict[str, Any],
    target_norm: dict[str, Any],
    speed_range: tuple[Any, ...],
    info: dict[str, Any],
    where: str,
) -> RuntimeModel:
    try:
        arch = str(config["arch"])
        history_s = float(config.get("history_s", 0.0))
        step_s = float(config.get("step_s", 0.04))
        lags = window_lags_s(history_s, step_s)
        signals = _signals(config.get("signals", "all"), where)
        velocity_mode = str(config.get("velocity_mode", "mean"))
    except (KeyError, TypeError, ValueError, ZeroDivisionError) as exc:
        raise RuntimeModelError(f"{where}: invalid model config ({exc})") from exc
    if arch not in TARGETS:
        raise RuntimeModelError(
            f"{where}: config field 'arch' is {arch!r}, not one of {list(TARGETS)}"
        )
    if float(config.get("shank_mean_tau_s", 0.0) or 0.0) > 0:
        raise RuntimeModelError(
            f"{where}: config field 'shank_mean_tau_s' > 0 (the shank-mean input) is not "
            "supported by the runtime and the C export yet"
        )
    try:
        return _build(
            arch,
            signals,
            lags,
            velocity_mode,
            state,
            input_norm,
            target_norm,
            speed_range,
            {**info, "config": config},
            where,
        )
    except (RuntimeModelError, ModelIntegrityError) as exc:
        if str(exc).startswith(where):
            raise
        raise RuntimeModelError(f"{where}: {exc}") from exc


def _build(
    arch: str,
    signals: tuple[str, ...],
    lags: tuple[float, ...],
    velocity_mode: str,
    state: dict[str, NDArray[Any]],
    input_norm: dict[str, Any],
    target_norm: dict[str, Any],
    speed_range: tuple[Any, ...],
    meta: dict[str, Any],
    where: str,
) -> RuntimeModel:
    """The :class:`RuntimeModel` of :func:`_assemble`'s parsed fields."""
    return RuntimeModel(
        arch=arch,
        signals=signals,
        lags_s=lags,
        input_mean=np.asarray(input_norm["mean"], dtype=np.float32),
        input_scale=np.asarray(input_norm["scale"], dtype=np.float32),
        stage1=_stage_layers(state, "stage1", where),
        stage2=_stage_layers(state, "stage2", where),
        stage2_takes_input=arch == "ours",
        target_mean=np.asarray(target_norm["mean"], dtype=np.float64),
        target_scale=np.asarray(target_norm["scale"], dtype=np.float64),
        velocity_mode=velocity_mode,
        speed_range_mps=(float(speed_range[0]), float(speed_range[1])),
        meta=meta,
    )


def check_model(m: RuntimeModel) -> None:
    """Shapes chain and names are known; raise :class:`RuntimeModelError` naming the field."""
    if m.arch not in TARGETS:
        raise RuntimeModelError(f"runtime model: field 'arch' {m.arch!r} not in {list(TARGETS)}")
    unknown = [s for s in m.signals if s not in IMU_COLUMNS]
    if unknown or not m.signals:
        raise RuntimeModelError(f"runtime model: field 'signals' has unknown {unknown}")
    if not m.lags_s or m.lags_s[0] != 0.0 or bool(np.any(np.diff(m.lags_s) <= 0)):
        raise RuntimeModelError("runtime model: field 'lags_s' must start at 0 and increase")
    if m.velocity_mode not in VELOCITY_MODES:
        raise RuntimeModelError(f"runtime model: field 'velocity_mode' {m.velocity_mode!r}")
    for name in ("input_mean", "input_scale"):
        if getattr(m, name).shape != (m.n_inputs,):
            raise RuntimeModelError(f"runtime model: field '{name}' needs {m.n_inputs} values")
    for name in ("input_mean", "input_scale", "target_mean", "target_scale"):
        if not bool(np.all(np.isfinite(getattr(m, name)))):
            raise RuntimeModelError(f"runtime model: field '{name}' holds a non-finite value")
    if not np.all(m.input_scale > 0) or not np.all(m.target_scale > 0):
        raise RuntimeModelError("runtime model: normalisation scales must be > 0")
    layers = {f"{st}.{i}": ly for st in ("stage1", "stage2") for i, ly in enumerate(getattr(m, st))}
    check_weights(
        {
            f"{k}.{part}": getattr(ly, part)
            for k, ly in layers.items()
            for part in ("weight", "bias")
        },
        "runtime model",
    )
    n_targets = len(TARGETS[m.arch])
    for name in ("target_mean", "target_scale"):
        if getattr(m, name).shape != (n_targets,):
            raise RuntimeModelError(f"runtime model: field '{name}' needs {n_targets} values")
    _check_chain(m.stage1, m.n_inputs, N_MID[m.arch], "stage1")
    n2 = m.n_inputs + N_MID[m.arch] if m.stage2_takes_input else N_MID[m.arch]
    _check_chain(m.stage2, n2, n_targets - N_MID[m.arch], "stage2")
    if m.event_phase is not None:
        from anklegait.streaming.event_phase import streaming_fusion

        try:
            streaming_fusion(m.event_phase)
        except (TypeError, ValueError) as exc:
            raise RuntimeModelError(f"runtime model: field 'event_phase': {exc}") from exc


def _check_chain(layers: tuple[Dense, ...], n_in: int, n_out: int, stage: str) -> None:
    width = n_in
    for i, layer in enumerate(layers):
        if layer.weight.ndim != 2 or layer.bias.shape != (layer.n_out,):
            raise RuntimeModelError(f"runtime model: {stage} layer {i}: bad weight/bias shapes")
        if layer.n_in != width:
            raise RuntimeModelError(
                f"runtime model: {stage} layer {i} takes {layer.n_in} inputs, gets {width}"
            )
        width = layer.n_out
    if width != n_out:
        raise RuntimeModelError(f"runtime model: {stage} gives {width} outputs, needs {n_out}")


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise RuntimeModelError(f"{path}: unreadable JSON ({exc})") from exc


def _reject_constant(name: str) -> Any:
    raise ParameterError(f"{name} is not a JSON number")


def _read_object(path: Path) -> dict[str, Any]:
    """A JSON object of finite numbers (strict JSON: no NaN or Infinity), else an error
    naming the file."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"), parse_constant=_reject_constant)
    except (OSError, ValueError, UnicodeDecodeError) as exc:
        raise RuntimeModelError(f"{path}: unreadable JSON ({exc})") from exc
    if not isinstance(data, dict):
        raise RuntimeModelError(f"{path}: expected a JSON object, got {type(data).__name__}")
    return data
