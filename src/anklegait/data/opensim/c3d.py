"""Raw C3D files (markers + analog force plates, e.g. Vicon): force-plate GRF, analog
channels and stored events, read with ``ezc3d``, so heel strikes can be found without
OpenSim processing.

Times are seconds from the C3D's first point frame being frame 0 of the file:
``time = (first_frame + i) / point_rate`` for points and ``first_frame / point_rate +
j / analog_rate`` for analog samples, the convention of Vicon Nexus event times.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from anklegait._extras import require
from anklegait.data.opensim.events import GrfThresholds, grf_heel_strikes
from anklegait.data.schema import DataFormatError

Array = NDArray[np.float64]


@dataclass(frozen=True)
class C3dEvent:
    """An event stored in the file (e.g. context 'Right', label 'Foot Strike')."""

    context: str
    label: str
    time_s: float


@dataclass(frozen=True)
class C3dRecording:
    """What a heel-strike search needs from a C3D file."""

    path: Path
    point_rate_hz: float
    analog_rate_hz: float
    first_frame: int
    analog_labels: tuple[str, ...]
    analog: Array  # (channels, samples)
    plate_forces_n: tuple[Array, ...]  # per plate (3, samples), global frame, newtons
    events: tuple[C3dEvent, ...] = field(default=())

    @property
    def analog_time_s(self) -> Array:
        """Time (s) of each analog sample."""
        start = self.first_frame / self.point_rate_hz
        return np.asarray(start + np.arange(self.analog.shape[1]) / self.analog_rate_hz)

    def channel(self, label: str) -> Array:
        """One analog channel by label; :class:`DataFormatError` naming the file if absent."""
        if label not in self.analog_labels:
            raise DataFormatError(f"{self.path}: no analog channel '{label}'")
        return np.asarray(self.analog[self.analog_labels.index(label)])

    def vertical_force_n(self, plate: int) -> Array:
        """Vertical force (N, positive upwards) of plate ``plate`` (0-based): the global axis
        with the largest mean absolute force, sign chosen so the load is positive."""
        if not 0 <= plate < len(self.plate_forces_n):
            raise DataFormatError(f"{self.path}: no force plate {plate}")
        force = self.plate_forces_n[plate]
        axis = int(np.argmax(np.mean(np.abs(force), axis=1)))
        vertical = force[axis]
        return np.asarray(vertical if vertical.sum() >= 0 else -vertical)


def _events(params: dict[str, Any]) -> tuple[C3dEvent, ...]:
    event = params.get("EVENT")
    if not event or "TIMES" not in event:
        return ()
    times = np.asarray(event["TIMES"]["value"], dtype=float)
    if times.ndim != 2 or times.shape[0] != 2:
        return ()
    seconds = 60.0 * times[0] + times[1]
    labels = list(event.get("LABELS", {}).get("value", []))
    contexts = list(event.get("CONTEXTS", {}).get("value", []))
    count = int(np.asarray(event.get("USED", {}).get("value", [seconds.size]))[0])
    out = []
    for i in range(min(count, seconds.size)):
        label = labels[i].strip() if i < len(labels) else ""
        context = contexts[i].strip() if i < len(contexts) else ""
        out.append(C3dEvent(context, label, float(seconds[i])))
    return tuple(sorted(out, key=lambda e: e.time_s))


def _force_unit_scale(path: Path, unit: str) -> float:
    u = unit.strip().lower()
    if u in ("n", "newton", "newtons", ""):
        return 1.0
    if u in ("kn",):
        return 1000.0
    raise DataFormatError(f"{path}: unknown force-plate force unit '{unit}'")


def read_c3d(path: str | Path) -> C3dRecording:
    """Read analog channels, force plates and events of a C3D file."""
    file = Path(path)
    if not file.is_file():
        raise DataFormatError(f"{file}: file not found")
    ezc3d = require("ezc3d", "opensim")
    try:
        c3d = ezc3d.c3d(str(file), extract_forceplat_data=True)
    except Exception as exc:  # ezc3d raises RuntimeError/IOError for corrupt files
        raise DataFormatError(f"{file}: not a readable C3D file ({exc})") from exc
    params = c3d["parameters"]
    point_rate = float(np.asarray(params["POINT"]["RATE"]["value"])[0])
    analog_rate = (
        float(np.asarray(params["ANALOG"]["RATE"]["value"])[0]) if "ANALOG" in params else 0.0
    )
    analogs = np.asarray(c3d["data"]["analogs"], dtype=float)
    analog = analogs[0] if analogs.ndim == 3 else np.zeros((0, 0))
    labels = tuple(
        str(v).strip() for v in params.get("ANALOG", {}).get("LABELS", {}).get("value", [])
    )
    plates = []
    for plate in c3d["data"].get("platform", []):
        scale = _force_unit_scale(file, str(plate.get("unit_force", "N")))
        plates.append(np.asarray(plate["force"], dtype=float) * scale)
    return C3dRecording(
        path=file,
        point_rate_hz=point_rate,
        analog_rate_hz=analog_rate,
        first_frame=int(c3d["header"]["points"]["first_frame"]),
        analog_labels=labels,
        analog=analog,
        plate_forces_n=tuple(plates),
        events=_events(params),
    )


def c3d_heel_strikes(
    recording: C3dRecording, thresholds: GrfThresholds | None = None
) -> dict[int, Array]:
    """Heel-strike times (s) on each force plate (1-based plate number -> times)."""
    if not recording.plate_forces_n:
        raise DataFormatError(f"{recording.path}: no force plates in the file")
    t = recording.analog_time_s
    return {
        k + 1: grf_heel_strikes(t, recording.vertical_force_n(k), thresholds)
        for k in range(len(recording.plate_forces_n))
    }


def foot_strike_events(recording: C3dRecording, context: str) -> Array:
    """Times (s) of stored 'Foot Strike' events of one context ('Right'/'Left')."""
    return np.asarray(
        [
            e.time_s
            for e in recording.events
            if e.context.lower() == context.lower() and "strike" in e.label.lower()
        ]
    )
