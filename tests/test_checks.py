"""The one "finite and > 0" validation loop of the settings dataclasses."""

from __future__ import annotations

import math
from dataclasses import dataclass

import pytest

from anklegait._checks import check_positive
from anklegait.hardware.safety import SafetyConfig
from anklegait.sim.components import ComponentError, Motor


@dataclass
class _Box:
    width_mm: float = 1.0
    gap_mm: float = 0.0
    count: int = 2
    on: bool = False
    name: str = "x"


def test_names_the_class_and_field_and_allows_zero_where_told() -> None:
    check_positive(_Box(), allow_zero=("gap_mm",))
    with pytest.raises(ValueError, match=r"_Box\.gap_mm: must be finite and > 0, got 0\.0"):
        check_positive(_Box())
    with pytest.raises(KeyError, match="width_mm"):
        check_positive(_Box(width_mm=math.inf), error=KeyError)
    check_positive(_Box(width_mm=-1.0), names=("count",))  # only the named fields


def test_the_package_constants_use_it() -> None:
    with pytest.raises(ValueError, match=r"SafetyConfig\.max_rate_dps: must be finite and > 0"):
        SafetyConfig(max_rate_dps=math.nan)
    with pytest.raises(ComponentError, match=r"Motor\.\w+: must be finite"):
        Motor(torque_constant_nm_per_a=-0.1)


def test_numbers_only_refuses_a_non_number_the_default_skips() -> None:
    check_positive(_Box(), names=("name",))  # an optional/non-numeric field is skipped
    with pytest.raises(ValueError, match=r"_Box\.name: must be a number, got 'x'"):
        check_positive(_Box(), names=("width_mm", "name"), numbers_only=True)
    from anklegait.design.criteria import EnvelopeError, SpringEnvelope

    with pytest.raises(EnvelopeError, match=r"SpringEnvelope\.max_plate_mm: must be a number"):
        SpringEnvelope(max_plate_mm="6")  # type: ignore[arg-type]
    with pytest.raises(EnvelopeError, match=r"SpringEnvelope\.min_plate_mm: must be finite"):
        SpringEnvelope(min_plate_mm=math.nan)
