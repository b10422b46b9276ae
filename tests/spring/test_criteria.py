from __future__ import annotations

import pytest

from anklegait.spring.criteria import (
    allowable_stress_mpa,
    fatigue_check,
    fatigue_factor,
    ideal_bending_mass_g,
    stored_energy_nmm,
)


def test_stored_energy_of_the_seed_spring() -> None:
    """T²/(2k) at 20 Nm and 7.5 Nm/° is 0.47 J (the issue's number)."""
    assert stored_energy_nmm(20.0, 7.5) == pytest.approx(465.4, rel=1e-3)


def test_ideal_bending_limit_is_about_five_grams_at_the_goodman_stress() -> None:
    energy = stored_energy_nmm(20.0, 7.5)
    allow = fatigue_check(1.0)["allowable_peak_pulsating_mpa"]
    assert allow == pytest.approx(928.5, rel=1e-3)
    assert ideal_bending_mass_g(energy, allow) == pytest.approx(4.9, abs=0.05)
    # σ²/(6E) per volume: halving the stress needs four times the mass
    assert ideal_bending_mass_g(energy, allow / 2) == pytest.approx(
        4 * ideal_bending_mass_g(energy, allow)
    )


def test_goodman_factor_is_the_worse_load_case() -> None:
    f = fatigue_check(800.0)
    assert f["safe_pulsating"] and not f["safe_reversed"]
    assert f["goodman_factor"] == pytest.approx(600.0 / 800.0)
    assert fatigue_factor(f, "both") == f["goodman_factor"]
    assert fatigue_factor(f, "pulsating") == f["goodman_factor_pulsating"] > 1.0
    with pytest.raises(ValueError, match="fatigue_cases"):
        fatigue_factor(f, "sometimes")


def test_allowable_stress() -> None:
    assert allowable_stress_mpa(1.5, "both") == pytest.approx(600.0)
    assert allowable_stress_mpa(1.5, "pulsating") == pytest.approx(928.5, rel=1e-3)
    assert allowable_stress_mpa(3.0, "pulsating") == pytest.approx(1900 / 3)
