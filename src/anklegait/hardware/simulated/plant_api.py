"""What the simulated motor needs from a plant and a driver PID (``anklegait.sim.plant.Plant``
and ``anklegait.control.lowlevel.PositionPid`` provide them, see
:mod:`anklegait.hardware.simulated.prosthesis`)."""

from __future__ import annotations

from typing import Protocol


class PlantStateLike(Protocol):
    """A plant state: angles (rad), velocities (rad/s), current (A), voltage (V), °C."""

    @property
    def motor_angle_rad(self) -> float: ...
    @property
    def motor_velocity_rad_s(self) -> float: ...
    @property
    def ankle_angle_rad(self) -> float: ...
    @property
    def ankle_velocity_rad_s(self) -> float: ...
    @property
    def current_a(self) -> float: ...
    @property
    def voltage_v(self) -> float: ...
    @property
    def winding_temp_c(self) -> float: ...


class PlantLike(Protocol):
    """``step(current_a, dt_s, load_torque_nm)`` advances the plant and returns its state."""

    def step(self, current_a: float, dt_s: float, load_torque_nm: float = 0.0) -> PlantStateLike:
        """Advance by ``dt_s`` with the driver asked for ``current_a``."""
        ...

    @property
    def state(self) -> PlantStateLike:
        """The present state."""
        ...


class PidLike(Protocol):
    """The motor driver's position loop: ankle angle reference in, current (A) out."""

    def step(self, ref_rad: float, ref_vel_rad_s: float, y_rad: float, pos_v_rad: float) -> float:
        """Current command for one driver period."""
        ...

    def reset(self, initial_position_rad: float = 0.0) -> None:
        """Clear integral and filter state."""
