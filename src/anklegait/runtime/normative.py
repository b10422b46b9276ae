"""``NormativeTable``: the normative stage 2 on the device, a phase x speed grid of the ankle.

The training people's mean ankle angle (deg) and velocity (deg/s) in ``n_bins`` phase bins
at each speed level (the curves of :class:`~anklegait.models.oracle.OracleEstimator`, 50
bins x 0.1 m/s levels by default), read at the network's *estimated* phase and speed instead
of the network's own ankle outputs (``docs/models.md``, *A normative stage 2*). The read
(:meth:`NormativeTable.read`, :func:`~anklegait.models.curves.read_curves`) is bilinear:
periodic linear interpolation between the bin centres (the phase wraps at 0/100 %), linear
between the two neighbouring speed levels, the speed clamped to the first and last level.

A model folder holds it as ``normative.json`` (:data:`NORMATIVE_FILE`, sealed in the
folder's checksum manifest; ``anklegait train`` writes it from its training data,
``anklegait normative --model M --data D`` adds it to an existing folder). The streaming
runtime (``runtime.stream``, ``stage2="normative"``) and the generated C (``--stage2
normative``) use it only when asked; the network stays the default.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from anklegait.errors import AnkleGaitError
from anklegait.models.curves import read_curves

if TYPE_CHECKING:
    from anklegait.data.dataset import Dataset
    from anklegait.models.oracle import OracleEstimator

F64 = NDArray[np.float64]

#: The table's file in a model folder.
NORMATIVE_FILE = "normative.json"
NORMATIVE_FORMAT = "anklegait-normative-table"
NORMATIVE_FORMAT_VERSION = 1
#: What the streaming runtime's and the C export's stage 2 can be (the first: the default).
STAGE2_CHOICES: tuple[str, ...] = ("network", "normative")
#: The command that writes :data:`NORMATIVE_FILE` into an existing model folder.
NORMATIVE_COMMAND = "anklegait normative --model MODEL --data DATA"


class NormativeTableError(AnkleGaitError, ValueError):
    """A normative table is missing, unreadable or invalid (the message names the file)."""


def check_stage2(stage2: str) -> str:
    """``stage2`` if it is one of :data:`STAGE2_CHOICES`, else a clear error."""
    if stage2 not in STAGE2_CHOICES:
        raise NormativeTableError(
            f"stage2 must be one of {', '.join(STAGE2_CHOICES)}, got {stage2!r}"
        )
    return stage2


def _frozen(values: Any, name: str, ndim: int) -> F64:
    a = np.array(values, dtype=np.float64)
    if a.ndim != ndim:
        raise NormativeTableError(f"normative table: '{name}' must have {ndim} dimension(s)")
    if not np.all(np.isfinite(a)):
        raise NormativeTableError(f"normative table: '{name}' holds a non-finite value")
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class NormativeTable:
    """Mean ankle curves on a phase x speed grid (validated; the arrays are read-only).

    ``phase_centres_pct``: the ``n_bins`` bin centres ``(i + 0.5) * 100 / n_bins``;
    ``speed_levels_mps``: the levels, strictly increasing; ``angle_deg`` and
    ``velocity_dps``: ``(n_levels, n_bins)``. ``provenance``: which data, bins and levels.
    """

    phase_centres_pct: F64
    speed_levels_mps: F64
    angle_deg: F64
    velocity_dps: F64
    provenance: dict[str, Any] = field(default_factory=dict)
    #: the levels and both curves as Python lists (the scalar read's)
    _lists: tuple[list[float], list[list[float]], list[list[float]]] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        put = object.__setattr__
        put(self, "phase_centres_pct", _frozen(self.phase_centres_pct, "phase_centres_pct", 1))
        put(self, "speed_levels_mps", _frozen(self.speed_levels_mps, "speed_levels_mps", 1))
        put(self, "angle_deg", _frozen(self.angle_deg, "angle_deg", 2))
        put(self, "velocity_dps", _frozen(self.velocity_dps, "velocity_dps", 2))
        n, m = self.phase_centres_pct.size, self.speed_levels_mps.size
        if n < 2 or m < 1:
            raise NormativeTableError("normative table: need >= 2 phase bins and >= 1 level")
        uniform = (np.arange(n) + 0.5) * (100.0 / n)
        if not np.allclose(self.phase_centres_pct, uniform, rtol=0.0, atol=1e-9):
            raise NormativeTableError(
                "normative table: 'phase_centres_pct' must be the centres of equal bins"
            )
        if m > 1 and not np.all(np.diff(self.speed_levels_mps) > 0):
            raise NormativeTableError(
                "normative table: 'speed_levels_mps' must be strictly increasing"
            )
        for name in ("angle_deg", "velocity_dps"):
            if getattr(self, name).shape != (m, n):
                raise NormativeTableError(
                    f"normative table: '{name}' must have shape (levels, bins) = ({m}, {n})"
                )
        put(self, "provenance", dict(self.provenance))
        lists = (
            self.speed_levels_mps.tolist(),
            self.angle_deg.tolist(),
            self.velocity_dps.tolist(),
        )
        put(self, "_lists", lists)

    @property
    def n_bins(self) -> int:
        """Phase bins."""
        return int(self.phase_centres_pct.size)

    @property
    def n_levels(self) -> int:
        """Speed levels."""
        return int(self.speed_levels_mps.size)

    @property
    def n_values(self) -> int:
        """Values the grid holds (both curves)."""
        return 2 * self.n_bins * self.n_levels

    # ------------------------------------------------------------------ the read
    def read(self, phase_pct: Any, speed_mps: Any) -> tuple[F64, F64]:
        """Ankle angle (deg) and velocity (deg/s) at each phase (%, wrapped into [0, 100))
        and speed (m/s, clamped to the levels); NaN where either is not finite. The same
        read as :meth:`OracleEstimator.read <anklegait.models.oracle.OracleEstimator.read>`."""
        phase = np.atleast_1d(np.asarray(phase_pct, dtype=float))
        speed = np.atleast_1d(np.asarray(speed_mps, dtype=float))
        phase, speed = np.broadcast_arrays(phase, speed)
        ok = np.isfinite(phase) & np.isfinite(speed)
        p, v = np.mod(phase[ok], 100.0), speed[ok]
        out = []
        for curves in (self.angle_deg, self.velocity_dps):
            col = np.full(phase.shape, np.nan)
            col[ok] = read_curves(self.phase_centres_pct, self.speed_levels_mps, curves, p, v)
            out.append(col)
        return out[0], out[1]

    def read_one(self, phase_pct: float, speed_mps: float) -> tuple[float, float]:
        """:meth:`read` of one sample with Python floats (the streaming step's path; equal
        to :meth:`read` to rounding, and the same arithmetic as the generated C's)."""
        if not (math.isfinite(phase_pct) and math.isfinite(speed_mps)):
            return math.nan, math.nan
        n = self.n_bins
        u = (phase_pct % 100.0) * (n / 100.0) - 0.5  # in [-0.5, n - 0.5)
        i0 = math.floor(u)
        f = u - i0
        i0 %= n
        i1 = i0 + 1 if i0 + 1 < n else 0
        levels, angle, velocity = self._lists
        if len(levels) == 1:
            lo, hi, w = 0, 0, 0.0
        else:
            v = min(max(speed_mps, levels[0]), levels[-1])
            hi = 1
            while hi < len(levels) - 1 and levels[hi] <= v:
                hi += 1
            lo = hi - 1
            w = (v - levels[lo]) / (levels[hi] - levels[lo])
        out = []
        for rows in (angle, velocity):
            a, b = rows[lo], rows[hi]
            at_lo = a[i0] + f * (a[i1] - a[i0])
            at_hi = b[i0] + f * (b[i1] - b[i0])
            out.append(at_lo + w * (at_hi - at_lo))
        return out[0], out[1]

    # ------------------------------------------------------------------ building
    @classmethod
    def from_oracle(
        cls, oracle: OracleEstimator, provenance: dict[str, Any] | None = None
    ) -> NormativeTable:
        """The curves of a fitted :class:`~anklegait.models.oracle.OracleEstimator`."""
        return cls(
            oracle.phase_centres_pct_,
            oracle.speed_levels_mps_,
            oracle.curves_["ankle_angle_deg"],
            oracle.curves_["ankle_velocity_dps"],
            {
                "n_phase_bins": int(oracle.n_phase_bins),
                "speed_step_mps": float(oracle.speed_step_mps),
                **(provenance or {}),
            },
        )

    @classmethod
    def from_dataset(
        cls,
        dataset: Dataset,
        *,
        n_phase_bins: int = 50,
        speed_step_mps: float = 0.1,
        provenance: dict[str, Any] | None = None,
    ) -> NormativeTable:
        """Fit the curves on ``dataset``'s labelled samples (valid strides), as the strict
        folds' normative stage 2 does (``OracleEstimator(n_phase_bins, speed_step_mps)``)."""
        from anklegait.models.oracle import OracleEstimator

        oracle = OracleEstimator(n_phase_bins=n_phase_bins, speed_step_mps=speed_step_mps)
        oracle.fit(dataset)
        return cls.from_oracle(oracle, {**_describe(dataset), **(provenance or {})})

    # ------------------------------------------------------------------ files
    def to_dict(self) -> dict[str, Any]:
        """The JSON form of :data:`NORMATIVE_FILE`."""
        return {
            "format": NORMATIVE_FORMAT,
            "format_version": NORMATIVE_FORMAT_VERSION,
            "provenance": self.provenance,
            "phase_centres_pct": self.phase_centres_pct.tolist(),
            "speed_levels_mps": self.speed_levels_mps.tolist(),
            "ankle_angle_deg": self.angle_deg.tolist(),
            "ankle_velocity_dps": self.velocity_dps.tolist(),
        }

    @classmethod
    def from_dict(cls, data: Any, where: str = "normative table") -> NormativeTable:
        """Inverse of :meth:`to_dict`; errors name ``where`` and the field."""
        if not isinstance(data, dict) or data.get("format") != NORMATIVE_FORMAT:
            raise NormativeTableError(f"{where}: field 'format' is not {NORMATIVE_FORMAT!r}")
        if data.get("format_version") != NORMATIVE_FORMAT_VERSION:
            raise NormativeTableError(
                f"{where}: field 'format_version' is {data.get('format_version')!r}, this "
                f"version reads {NORMATIVE_FORMAT_VERSION}"
            )
        try:
            return cls(
                data["phase_centres_pct"],
                data["speed_levels_mps"],
                data["ankle_angle_deg"],
                data["ankle_velocity_dps"],
                data.get("provenance") or {},
            )
        except KeyError as exc:
            raise NormativeTableError(f"{where}: missing field {exc}") from exc
        except (TypeError, ValueError) as exc:
            raise NormativeTableError(f"{where}: {exc}") from exc

    def save(self, folder: str | Path) -> Path:
        """Write :data:`NORMATIVE_FILE` into a model folder and re-seal its checksum
        manifest (after checking the folder still matches it); return the path."""
        from anklegait.models.checksums import add_sealed

        return add_sealed(folder, NORMATIVE_FILE, self.to_dict())

    @classmethod
    def load(cls, path: str | Path) -> NormativeTable:
        """From a model folder's :data:`NORMATIVE_FILE` (or the file itself)."""
        import json

        p = Path(path)
        file = p / NORMATIVE_FILE if p.is_dir() else p
        try:
            data = json.loads(file.read_text())
        except FileNotFoundError as exc:
            raise NormativeTableError(missing_message(file)) from exc
        except (OSError, ValueError) as exc:
            raise NormativeTableError(f"{file}: unreadable normative table ({exc})") from exc
        return cls.from_dict(data, str(file))


def missing_message(file: str | Path) -> str:
    """What to say when ``--stage2 normative`` finds no table."""
    return (
        f"{file}: no normative table (--stage2 normative reads it); write it with "
        f"`{NORMATIVE_COMMAND}` (`anklegait train` writes it too)"
    )


def _describe(dataset: Dataset) -> dict[str, Any]:
    """Which data the table was fitted on: sources, subjects and samples."""
    frame = dataset.frame
    out: dict[str, Any] = {"n_samples": len(frame)}
    if "stride_valid" in frame:
        out["n_valid_samples"] = int(frame["stride_valid"].astype(bool).sum())
    if "source" in frame:
        out["sources"] = sorted(str(s) for s in frame["source"].dropna().unique())
    if "subject" in frame:
        out["n_subjects"] = int(frame["subject"].nunique())
    return out
