"""The gait template: joint angles as Fourier series in gait phase whose coefficients are
low-order polynomials in speed, one set per regime (walking, running), and cadence as a
polynomial in speed.

A joint angle (deg) at phase fraction ``p`` (0-1, 0 at heel strike) and speed ``v`` (m/s) is

    q_j(p, v) = sum_m sum_d C[j, m, d] * u(v)**d * B_m(p),   u = (clip(v) - center) / scale,

with ``B = (1, cos 2πp, sin 2πp, cos 4πp, sin 4πp, ...)``. Outside a regime's fitted speed
range the speed is clamped (constant extrapolation), so nothing explodes beyond the data.
Walking and running are blended with a smoothstep run weight over a narrow band around
``transition_speed_mps`` (by default fully walking below 1.9 m/s, fully running from 2 m/s).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from anklegait._blend import blend_fields, check_blend, regime_fields, run_weight
from anklegait._json import read_json_object, write_json
from anklegait.data.synth.variation import VariationModel
from anklegait.errors import AnkleGaitError

Array = NDArray[np.float64]

#: Joint angles of the template (deg), in the order of the FK chain, then the ankle.
JOINTS: tuple[str, ...] = (
    "pelvis_tilt",
    "pelvis_list",
    "pelvis_rotation",
    "hip_flexion",
    "hip_adduction",
    "hip_rotation",
    "knee_angle",
    "ankle_angle",
)
REGIMES: tuple[str, ...] = ("walk", "run")
DEFAULT_TEMPLATE = "template_default.json"


class TemplateError(AnkleGaitError, ValueError):
    """A template file or object is malformed."""


def fourier_basis(phase_frac: Array, n_harmonics: int) -> tuple[Array, Array]:
    """Basis (N, 2K+1) ``1, cos 2πkp, sin 2πkp`` and its derivative wrt ``p`` (per cycle).

    Harmonics come from powers of ``exp(2πip)`` (one sin/cos per sample)."""
    p = np.asarray(phase_frac, dtype=float)
    n = p.shape[0]
    z1 = np.exp(2j * np.pi * p)
    zk = np.empty((n, n_harmonics), dtype=complex)
    zk[:, 0] = z1
    for k in range(1, n_harmonics):
        zk[:, k] = zk[:, k - 1] * z1
    basis = np.empty((n, 2 * n_harmonics + 1))
    dbasis = np.empty_like(basis)
    basis[:, 0], dbasis[:, 0] = 1.0, 0.0
    basis[:, 1::2], basis[:, 2::2] = zk.real, zk.imag
    w = 2.0 * np.pi * np.arange(1, n_harmonics + 1, dtype=float)
    dbasis[:, 1::2], dbasis[:, 2::2] = -w * zk.imag, w * zk.real
    return basis, dbasis


def _floating(x: Array) -> Array:
    """``x`` as an array, float64 unless it already is a float32/float64 array."""
    a = np.asarray(x)
    return a if a.dtype in (np.float32, np.float64) else a.astype(float)


def basis_rows(phase_frac: Array, n_harmonics: int) -> Array:
    """The same basis as :func:`fourier_basis` laid out (2K+1, N), by the Chebyshev
    recurrences ``cos kx = 2 cos x cos (k-1)x - cos (k-2)x`` (and the same for sin); in the
    precision of ``phase_frac`` (float32 or float64)."""
    p = _floating(phase_frac)
    out = np.empty((2 * n_harmonics + 1, p.shape[0]), dtype=p.dtype)
    out[0] = 1.0
    x = 2.0 * np.pi * p
    out[1], out[2] = np.cos(x), np.sin(x)
    two_c = 2.0 * out[1]
    for k in range(2, n_harmonics + 1):
        prev_c = out[2 * k - 5] if k > 2 else out[0]
        prev_s = out[2 * k - 4] if k > 2 else np.zeros_like(p)
        np.multiply(two_c, out[2 * k - 3], out=out[2 * k - 1])
        out[2 * k - 1] -= prev_c
        np.multiply(two_c, out[2 * k - 2], out=out[2 * k])
        out[2 * k] -= prev_s
    return out


@dataclass(frozen=True, eq=False)
class RegimeTemplate:
    """One regime (walk or run): joint coefficients, cadence, tibia offset and variation.

    ``coefficients`` has shape (joints, 2K+1, degree+1), deg; ``cadence_poly`` gives strides
    per minute as an ascending polynomial in ``u``; ``tibia_offset_zxy_deg`` is the constant
    rotation between the simple FK chain's tibia and the recorded models' tibia.
    """

    name: str
    speed_min_mps: float
    speed_max_mps: float
    coefficients: Array
    cadence_poly: tuple[float, ...]
    tibia_offset_zxy_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    variation: VariationModel = field(default_factory=VariationModel)

    def __post_init__(self) -> None:
        where = f"regime '{self.name}'"
        if self.name not in REGIMES:
            raise TemplateError(f"{where}: name must be one of {REGIMES}")
        if not 0.0 < self.speed_min_mps < self.speed_max_mps:
            raise TemplateError(f"{where}: need 0 < speed_min_mps < speed_max_mps")
        coef = np.asarray(self.coefficients, dtype=float)
        if coef.ndim != 3 or coef.shape[0] != len(JOINTS) or coef.shape[1] % 2 != 1:
            raise TemplateError(
                f"{where}: coefficients must have shape ({len(JOINTS)}, 2K+1, degree+1), "
                f"got {coef.shape}"
            )
        if not np.all(np.isfinite(coef)):
            raise TemplateError(f"{where}: coefficients must be finite")
        if not self.cadence_poly or not np.all(np.isfinite(self.cadence_poly)):
            raise TemplateError(f"{where}: cadence_poly must be a non-empty finite list")
        object.__setattr__(self, "coefficients", coef)
        object.__setattr__(self, "cadence_poly", tuple(float(c) for c in self.cadence_poly))
        lo, hi = self.speed_min_mps, self.speed_max_mps
        cad = self.cadence_spm(np.linspace(lo, hi, 20))
        if np.any(cad <= 0):
            raise TemplateError(f"{where}: cadence must be positive over {lo}-{hi} m/s")

    @property
    def n_harmonics(self) -> int:
        """Number of Fourier harmonics K."""
        return (self.coefficients.shape[1] - 1) // 2

    @property
    def center_mps(self) -> float:
        """Centre of the speed normalisation."""
        return 0.5 * (self.speed_min_mps + self.speed_max_mps)

    @property
    def scale_mps(self) -> float:
        """Half-width of the speed normalisation."""
        return 0.5 * (self.speed_max_mps - self.speed_min_mps)

    def normalised_speed(self, speed_mps: Array) -> tuple[Array, Array]:
        """``u`` in [-1, 1] and ``du/dv`` (zero where the speed is clamped)."""
        v = _floating(speed_mps)
        inside = (v >= self.speed_min_mps) & (v <= self.speed_max_mps)
        u = (np.clip(v, self.speed_min_mps, self.speed_max_mps) - self.center_mps) / self.scale_mps
        one = v.dtype.type(1.0 / self.scale_mps)
        return u, np.where(inside, one, v.dtype.type(0.0))

    def cadence_spm(self, speed_mps: Array) -> Array:
        """Cadence (strides per minute) at ``speed_mps``."""
        u, _ = self.normalised_speed(speed_mps)
        return np.asarray(np.polynomial.polynomial.polyval(u, self.cadence_poly), dtype=float)

    @cached_property
    def _stacked(self) -> Array:
        """Rows ``(d, j)`` of the coefficients (D1 * J, M), then rows ``d`` of the ankle's
        derivative wrt phase (D1, M): one matrix product evaluates everything."""
        coef = self.coefficients  # (J, M, D1)
        n_m, d1 = coef.shape[1:]
        k = np.arange(1, (n_m - 1) // 2 + 1, dtype=float) * 2.0 * np.pi
        ankle = coef[JOINTS.index("ankle_angle")]  # (M, D1)
        deriv = np.zeros_like(ankle)
        deriv[1::2] = ankle[2::2] * k[:, None]  # cos row <- b_k * 2πk
        deriv[2::2] = -ankle[1::2] * k[:, None]  # sin row <- -a_k * 2πk
        rows = [coef[:, :, d] for d in range(d1)] + [deriv[:, d][None, :] for d in range(d1)]
        return np.ascontiguousarray(np.concatenate(rows, axis=0))

    @cached_property
    def _stacked32(self) -> NDArray[np.float32]:
        """:attr:`_stacked` in single precision (the synthesis computes in float32)."""
        return self._stacked.astype(np.float32)

    def evaluate(
        self, basis_rows: Array, speed_mps: Array
    ) -> tuple[Array, Array, Array, Array, Array]:
        """For basis rows (2K+1, N) from :func:`basis_rows`: joint angles (J, N) and their
        cycle means (J, N) in deg, the ankle's derivatives wrt phase (N, deg per cycle) and
        speed (N, deg per m/s), and the derivative of the ankle's mean wrt speed (N,).
        Row layout keeps every step contiguous."""
        u, dudv = self.normalised_speed(speed_mps)
        n_j, _, d1 = self.coefficients.shape
        a_j = JOINTS.index("ankle_angle")
        stacked = self._stacked if basis_rows.dtype == np.float64 else self._stacked32
        y = stacked @ basis_rows
        q: Array = y[(d1 - 1) * n_j : d1 * n_j].copy()
        dq_dp: Array = y[d1 * n_j + d1 - 1].copy()
        dq_du: Array = np.zeros_like(dq_dp)
        for d in range(d1 - 2, -1, -1):  # Horner in u
            dq_du = dq_du * u + q[a_j]
            q = q * u + y[d * n_j : (d + 1) * n_j]
            dq_dp = dq_dp * u + y[d1 * n_j + d]
        c0 = self.coefficients[:, 0, :].astype(u.dtype)  # (J, D1): cycle means
        mean = np.repeat(c0[:, d1 - 1 : d1], u.size, axis=1)
        dmean = np.zeros_like(u)
        for d in range(d1 - 2, -1, -1):
            dmean = dmean * u + mean[a_j]
            mean = mean * u + c0[:, d : d + 1]
        return q, mean, dq_dp, dq_du * dudv, dmean * dudv

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready representation."""
        return {
            **regime_fields(self),
            "coefficients": np.round(self.coefficients, 6).tolist(),
            "cadence_poly": list(self.cadence_poly),
            "tibia_offset_zxy_deg": list(self.tibia_offset_zxy_deg),
            "variation": self.variation.to_dict(),
        }

    @staticmethod
    def from_dict(data: dict[str, Any], where: str = "template") -> RegimeTemplate:
        """Build from :meth:`to_dict` output; raise :class:`TemplateError` naming the field."""
        try:
            offset = tuple(float(x) for x in data.get("tibia_offset_zxy_deg", (0, 0, 0)))
            if len(offset) != 3:
                raise TemplateError(f"{where}: tibia_offset_zxy_deg must have 3 values")
            return RegimeTemplate(
                name=str(data["name"]),
                speed_min_mps=float(data["speed_min_mps"]),
                speed_max_mps=float(data["speed_max_mps"]),
                coefficients=np.asarray(data["coefficients"], dtype=float),
                cadence_poly=tuple(float(c) for c in data["cadence_poly"]),
                tibia_offset_zxy_deg=(offset[0], offset[1], offset[2]),
                variation=VariationModel.from_dict(data.get("variation", {}), where),
            )
        except KeyError as exc:
            raise TemplateError(f"{where}: missing field {exc.args[0]!r}") from exc
        except (TypeError, ValueError) as exc:
            if isinstance(exc, TemplateError):
                raise
            raise TemplateError(f"{where}: {exc}") from exc


@dataclass(frozen=True, eq=False)
class GaitTemplate:
    """Walking and running regimes, the walk-run transition and where the numbers come from.

    The run weight is 0 below ``transition_speed_mps - transition_width_mps / 2``, 1 above
    ``transition_speed_mps + transition_width_mps / 2`` and a smoothstep in between.
    """

    walk: RegimeTemplate
    run: RegimeTemplate
    transition_speed_mps: float = 1.95
    transition_width_mps: float = 0.1
    source: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_blend(self, TemplateError, "template")
        if self.walk.coefficients.shape[1] != self.run.coefficients.shape[1]:
            raise TemplateError("template: both regimes need the same number of harmonics")

    @property
    def n_harmonics(self) -> int:
        """Number of Fourier harmonics K."""
        return self.walk.n_harmonics

    def run_weight(self, speed_mps: Array) -> tuple[Array, Array]:
        """Run weight (0 walk, 1 run) and its derivative wrt speed (per m/s)."""
        return run_weight(speed_mps, self.transition_speed_mps, self.transition_width_mps)

    def cadence_spm(self, speed_mps: Array) -> Array:
        """Cadence (strides per minute), blended across the transition."""
        w, _ = self.run_weight(speed_mps)
        return (1.0 - w) * self.walk.cadence_spm(speed_mps) + w * self.run.cadence_spm(speed_mps)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready representation."""
        return {
            "format": "anklegait-gait-template",
            "version": 1,
            "joints": list(JOINTS),
            "basis": "1, cos(2pi k p), sin(2pi k p) for k = 1..K; p = phase fraction",
            "speed_polynomial": "ascending in u = (clip(v) - center) / scale per regime",
            **blend_fields(self),
        }

    @staticmethod
    def from_dict(data: dict[str, Any], where: str = "template") -> GaitTemplate:
        """Build from :meth:`to_dict` output; raise :class:`TemplateError` naming the field."""
        if data.get("format") != "anklegait-gait-template":
            raise TemplateError(f"{where}: 'format' must be 'anklegait-gait-template'")
        if list(data.get("joints", [])) != list(JOINTS):
            raise TemplateError(f"{where}: 'joints' must be {list(JOINTS)}")
        for key in ("walk", "run"):
            if key not in data:
                raise TemplateError(f"{where}: missing field '{key}'")
        return GaitTemplate(
            walk=RegimeTemplate.from_dict(data["walk"], f"{where}: walk"),
            run=RegimeTemplate.from_dict(data["run"], f"{where}: run"),
            transition_speed_mps=float(data.get("transition_speed_mps", 1.95)),
            transition_width_mps=float(data.get("transition_width_mps", 0.1)),
            source=dict(data.get("source", {})),
        )

    def save(self, path: str | Path) -> Path:
        """Write the template as JSON."""
        return write_json(path, self.to_dict(), indent=1)


def load_template(path: str | Path | None = None) -> GaitTemplate:
    """Load a template JSON file; ``None`` loads the calibrated default shipped with anklegait."""
    data, where = read_json_object(path, ("anklegait.data.synth", DEFAULT_TEMPLATE), TemplateError)
    return GaitTemplate.from_dict(data, where)
