"""A search-result row as ``spring feasibility`` writes it (for tests that judge rows again)."""

from __future__ import annotations

from typing import Any

from anklegait.spring.spiral import SpiralParams


def spiral_row(**extra: Any) -> dict[str, Any]:
    """The default spiral at 2.5 Nm/deg and 900 MPa under 20 Nm, 1500 mm² in plane."""
    return {
        "params": SpiralParams().to_dict(),
        "family": "spiral",
        "stiffness_nm_per_deg": 2.5,
        "max_von_mises_mpa": 900.0,
        "torque_nm": 20.0,
        "area_mm2": 1500.0,
        **extra,
    }
