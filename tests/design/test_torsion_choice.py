"""The torsion bar as the stack: one bar's load case carries the whole stack, and the bar
chosen meets every criterion the flow judges."""

from __future__ import annotations

from dataclasses import replace

import pytest

from anklegait.design.criteria import LoadCase, max_mpa_per_nm
from anklegait.design.loads import LoadSpectrum
from anklegait.design.rainflow import Cycle
from anklegait.design.torsion_choice import (
    BASIS,
    choose_torsion,
    one_bar_case,
    scaled,
    size_for,
)

pytest.importorskip("skfem", reason="the spring extra (scikit-fem) is not installed")
pytest.importorskip("gmsh", reason="the spring extra (gmsh) is not installed")


def _case(k_spring: float, springs: int = 3) -> LoadCase:
    walk = LoadSpectrum(1.2, "ankle", springs, 30.0, 40.0, [Cycle(40.0, 20.0, 30.0)])
    run = LoadSpectrum(3.2, "ankle", springs, 30.0, 80.0, [Cycle(80.0, 40.0, 30.0)])
    return LoadCase((walk, run), (0.8, 0.2), 88.0, k_spring, springs=springs)


def test_one_bar_carries_the_whole_stack() -> None:
    case = _case(160.0)
    bar = one_bar_case(case)
    assert bar.springs == 1 and bar.worst_torque_nm == pytest.approx(3 * 88.0)
    assert bar.target_k_nm_per_deg == pytest.approx(480.0)
    assert bar.max_thickness_mm == case.envelope.max_stack_axial_mm
    c = bar.spectra[1].cycles_per_stride[0]
    assert (c.range, c.mean, c.count) == (240.0, 120.0, 30.0)
    assert bar.spectra[1].peak_torque_per_spring_nm == 240.0
    # the allowed stress per Nm scales as 1/n: the same stress at n × the torque
    assert max_mpa_per_nm(bar) == pytest.approx(max_mpa_per_nm(case) / 3.0)
    with pytest.raises(ValueError, match="one-bar"):
        size_for(case)


def test_the_chosen_bar_meets_every_criterion() -> None:
    ch = choose_torsion(one_bar_case(_case(160.0)))
    assert ch.passed and ch.row is not None and ch.solid is not None
    assert ch.solid.basis == BASIS and ch.plane is None
    assert ch.row["family"] == "torsion" and ch.row["plates"] == 1
    assert ch.row["buckling_factor"] >= 1.5
    assert ch.solid.stiffness_nm_per_deg == pytest.approx(480.0, rel=0.05)


def test_a_compliant_stack_has_no_bar_that_fits() -> None:
    ch = choose_torsion(one_bar_case(_case(10.0)))
    assert not ch.passed and ch.row is None
    assert ch.searches["torsion"]["best"] is None and ch.searches["torsion"]["designs"]


def test_a_stricter_second_measurement_sizes_a_bar_that_meets_both() -> None:
    bar = one_bar_case(_case(160.0))
    # the same loads measured 5 % higher (Goodman binds here, not the worst torque)
    worse = replace(bar, spectra=tuple(scaled(x, 1.05, 1) for x in bar.spectra))
    first, again = choose_torsion(bar), choose_torsion(bar, worse)
    assert first.row is not None and again.row is not None
    assert again.row["mpa_per_nm"] <= max_mpa_per_nm(worse) < max_mpa_per_nm(bar)
    assert first.row["mpa_per_nm"] > max_mpa_per_nm(worse)  # the first has no such margin
    assert again.row["built_mass_g"] > first.row["built_mass_g"]
