"""Host-side devices (IMU, motor, load cell) following the Open-Source Leg SDK's conventions:
context managers with ``start/stop/update``, SI-unit properties, ``CONTROL_MODES`` and mode
guards that raise (see ``docs/hardware.md`` for the name mapping)."""

from anklegait.hardware.devices.base import CONTROL_MODES, ControlModeError
from anklegait.hardware.devices.imu import ImuMounting, ImuSample, WitImu
from anklegait.hardware.devices.loadcell import SerialLoadcell
from anklegait.hardware.devices.motor import CubeMarsActuator, MotorConstants

__all__ = [
    "CONTROL_MODES",
    "ControlModeError",
    "CubeMarsActuator",
    "ImuMounting",
    "ImuSample",
    "MotorConstants",
    "SerialLoadcell",
    "WitImu",
]
