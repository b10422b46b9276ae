"""The reference model as a table for a tick-rate loop.

:mod:`anklegait.control.reference` evaluates the load model's splines on arrays: right for
a field test's thousands of periods at once, about a millisecond per call for a single
tick. The hardware loop asks one (phase, speed) per tick, so it reads this table instead:
the model's angle (deg), velocity (deg/s), acceleration (deg/s²) and stance moment (Nm/kg)
on a phase × speed grid, with the cadence and toe-off per speed, interpolated bilinearly in
plain floats (a few microseconds). The table agrees with the model to the interpolation
error of its grid (tested).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from anklegait.control.reference import MIN_MODEL_SPEED_MPS, acceleration_deg_s2, template
from anklegait.sim.ankle_load import AnkleLoad

#: Grid steps: phase (%), speed (m/s); and the fastest speed tabulated (m/s).
PHASE_STEP_PCT = 0.25
SPEED_STEP_MPS = 0.02
MAX_SPEED_MPS = 6.0


@dataclass(frozen=True)
class TickPoint:
    """The model at one (phase %, speed m/s): angle deg, velocity deg/s, acceleration
    deg/s², external moment (Nm/kg, dorsiflexion positive; 0 in swing), toe-off %, and
    phase rate %/s."""

    angle_deg: float
    velocity_dps: float
    acceleration_dps2: float
    moment_nm_per_kg: float
    toe_off_pct: float
    phase_rate_pct_s: float


class TickTable:
    """The load model tabulated (see the module docstring)."""

    def __init__(self, load: AnkleLoad) -> None:
        self.phases = np.arange(0.0, 100.0 + PHASE_STEP_PCT / 2, PHASE_STEP_PCT)
        self.speeds = np.arange(MIN_MODEL_SPEED_MPS, MAX_SPEED_MPS + 1e-9, SPEED_STEP_MPS)
        ph, v = np.meshgrid(self.phases, self.speeds, indexing="ij")
        ang, vel = template(load, ph.ravel(), v.ravel())
        acc = acceleration_deg_s2(load, ph.ravel(), v.ravel())
        mom = np.asarray(load.moment_nm(ph.ravel(), v.ravel(), 1.0), dtype=np.float64)
        shape = ph.shape
        self._grids = [a.reshape(shape).tolist() for a in (ang, vel, acc, mom)]
        self._toe = np.asarray(load.toe_off_pct(self.speeds), dtype=np.float64).tolist()
        self._rate = (100.0 * load.cadence_spm(self.speeds) / 60.0).tolist()

    def _cell(self, x: float, x0: float, step: float, n: int) -> tuple[int, float]:
        u = (x - x0) / step
        i = min(max(math.floor(u), 0), n - 2)
        return i, min(max(u - i, 0.0), 1.0)

    def at(self, phase_pct: float, speed_mps: float) -> TickPoint:
        """The model at ``phase_pct`` (wrapped into 0-100) and ``speed_mps`` (clamped into
        the table's 0.3-6 m/s)."""
        ph = phase_pct % 100.0
        v = min(max(speed_mps, MIN_MODEL_SPEED_MPS), MAX_SPEED_MPS)
        i, fp = self._cell(ph, 0.0, PHASE_STEP_PCT, len(self.phases))
        j, fv = self._cell(v, MIN_MODEL_SPEED_MPS, SPEED_STEP_MPS, len(self.speeds))
        out = []
        for g in self._grids:
            lo = g[i][j] + (g[i][j + 1] - g[i][j]) * fv
            hi = g[i + 1][j] + (g[i + 1][j + 1] - g[i + 1][j]) * fv
            out.append(lo + (hi - lo) * fp)
        toe = self._toe[j] + (self._toe[j + 1] - self._toe[j]) * fv
        rate = self._rate[j] + (self._rate[j + 1] - self._rate[j]) * fv
        moment = out[3] if ph < toe else 0.0
        return TickPoint(out[0], out[1], out[2], moment, toe, rate)

    def preview(self, estimate: tuple[float, float, float, float], lead_s: float
                ) -> tuple[float, float, float, float]:  # fmt: skip
        """:func:`anklegait.control.reference.preview` for one estimate (phase %, speed
        m/s, angle deg, velocity deg/s): ``lead_s`` ahead along the model."""
        ph, v, ang, vel = estimate
        if lead_s == 0.0:
            return estimate
        now = self.at(ph, v)
        ahead = ph + now.phase_rate_pct_s * lead_s
        nxt = self.at(ahead, v)
        return (ahead % 100.0, v, ang + nxt.angle_deg - now.angle_deg,
                vel + nxt.velocity_dps - now.velocity_dps)  # fmt: skip
