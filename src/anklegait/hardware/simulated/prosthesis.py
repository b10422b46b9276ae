"""The simulated motor's physics from ``anklegait.sim`` and ``anklegait.control``.

The prosthesis plant (:class:`anklegait.sim.plant.Plant`: current loop, back-EMF, limits,
friction, optional SEA, winding thermal model), the driver's position PID with the gains of
the model-based tuning (:func:`anklegait.control.tuning.tune`), and the wearer's ankle
moment during stance (:mod:`anklegait.sim.ankle_load`, following the field test's sign
convention) along the simulated trial's own phase and speed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from anklegait.hardware.simulated.trial import ImuTrial


@dataclass
class ProsthesisSim:
    """A plant, its driver PID, the load along the trial and what was used."""

    plant: Any
    pid: Any
    current_limit_a: float
    load_nm: np.ndarray
    used: dict[str, Any]


def prosthesis_sim(
    trial: ImuTrial, actuator: str = "rigid", body_mass_kg: float = 75.0, load: bool = True
) -> ProsthesisSim:
    """Build the plant, the tuned PID and the stance load for ``trial``."""
    from anklegait.sim.ankle_load import load_ankle_load

    plant, pid, tuning = plant_and_pid(actuator)
    gains = tuning.gains
    moment = np.zeros(trial.n)
    if load:
        al = load_ankle_load()
        ph = np.nan_to_num(trial.phase_pct)
        v = np.clip(np.nan_to_num(trial.speed_mps), 0.1, None)
        moment = np.where(al.in_stance(ph, v), al.moment_nm(ph, v, body_mass_kg), 0.0)
    used = {
        "plant": f"anklegait.sim.plant.Plant ({actuator})",
        "pid": f"anklegait.control PositionPid, tuned ({tuning.feedback})",
        "kp_a_per_rad": gains.kp_a_per_rad,
        "current_limit_a": gains.current_limit_a,
        "body_mass_kg": body_mass_kg if load else None,
        "ankle_load": "anklegait.sim.ankle_load (stance)" if load else "none",
    }
    return ProsthesisSim(plant, pid, gains.current_limit_a, moment, used)


def plant_and_pid(actuator: str = "rigid") -> tuple[Any, Any, Any]:
    """The prosthesis plant with ``actuator`` ("rigid" or "sea"), its driver's position PID
    with the model-based gains, and that tuning (cached per drive train)."""
    from anklegait.control.fieldtest import tuned
    from anklegait.control.lowlevel import PositionPid
    from anklegait.sim.components import default_prosthesis
    from anklegait.sim.plant import Plant

    p = default_prosthesis(actuator)  # type: ignore[arg-type]
    tuning = tuned(p)
    return Plant(p), PositionPid(tuning.gains), tuning
