"""Spring material constants (MPa, g/cm³) as a validated frozen dataclass."""

from __future__ import annotations

from dataclasses import dataclass

from anklegait.errors import ParameterError


@dataclass(frozen=True)
class Material:
    """Linear-elastic isotropic material with strength data for the safety checks.

    ``endurance_mpa`` is the fully reversed fatigue limit at 10⁷ cycles.
    """

    name: str
    youngs_mpa: float
    poisson: float
    yield_mpa: float
    ultimate_mpa: float
    endurance_mpa: float
    density_g_cm3: float

    def __post_init__(self) -> None:
        if not self.youngs_mpa > 0:
            raise ParameterError(f"Material.youngs_mpa must be > 0, got {self.youngs_mpa}")
        if not 0.0 <= self.poisson < 0.5:
            raise ParameterError(f"Material.poisson must be in [0, 0.5), got {self.poisson}")
        if not 0 < self.endurance_mpa <= self.yield_mpa <= self.ultimate_mpa:
            raise ParameterError(
                "Material needs 0 < endurance_mpa <= yield_mpa <= ultimate_mpa, got "
                f"{self.endurance_mpa}, {self.yield_mpa}, {self.ultimate_mpa}"
            )

    @property
    def shear_mpa(self) -> float:
        """Shear modulus μ = E / (2(1+ν)) (the same in plane stress)."""
        return self.youngs_mpa / (2.0 * (1.0 + self.poisson))

    @property
    def lame_plane_stress_mpa(self) -> float:
        """Plane-stress first Lamé parameter λ* = Eν / (1−ν²), computed explicitly."""
        return self.youngs_mpa * self.poisson / (1.0 - self.poisson**2)


#: Aged maraging steel 300 (hardware.md §4). The lower yield bound (1900 MPa) is used for the
#: safety factor; no 10⁷-cycle datum was found, so the endurance limit is 0.3 × yield ≈ 600 MPa
#: as shown by related maraging grades (fully reversed).
MARAGING_300 = Material(
    name="maraging steel 300 (aged)",
    youngs_mpa=190_000.0,
    poisson=0.3,
    yield_mpa=1900.0,
    ultimate_mpa=2060.0,
    endurance_mpa=600.0,
    density_g_cm3=8.0,
)
