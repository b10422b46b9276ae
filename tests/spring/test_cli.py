from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

import anklegait.spring.search as search_mod
import anklegait.spring.study as study_mod
from anklegait.cli import app, run

runner = CliRunner()


def test_evaluate_writes_the_contract(tmp_path: Path) -> None:
    out = tmp_path / "e.json"
    res = runner.invoke(
        app, ["spring", "evaluate", "--mesh-mm", "1.6", "--torque-nm", "10", "--json", str(out)]
    )
    assert res.exit_code == 0, res.output
    data = json.loads(out.read_text())
    for key in ("stiffness_nm_per_deg", "max_von_mises_mpa", "safety_factor", "dofs", "seconds"):
        assert key in data
    assert data["torque_nm"] == 10.0
    assert data["params"]["r_outer_mm"] == 4.0


def test_evaluate_rejects_invalid_parameters_with_the_reason(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert run(["spring", "evaluate", "--t-inner-mm", "0.3"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "inner ring thinner than the fillet" in err


def test_draw(tmp_path: Path) -> None:
    out = tmp_path / "d.png"
    res = runner.invoke(app, ["spring", "draw", "--out", str(out), "--n-arms", "3"])
    assert res.exit_code == 0, res.output
    assert out.stat().st_size > 10_000


def _surrogate(job: dict[str, Any]) -> dict[str, Any]:
    """A fast analytic stand-in for the FE evaluation (tests the study plumbing only)."""
    p = job["params"]
    t = job.get("torque_nm", 20.0)
    base = {"params": p, "family": job.get("family", "hairpin"), "torque_nm": t, "dofs": 1}
    base |= {"seconds": 0.0, "max_von_mises_xy_mm": [0.0, 0.0], "mesh_mm": job["mesh_mm"]}
    if base["family"] == "spiral":
        k = 2.0 * p["thickness_mm"] * p["mid_width_mm"]
        vm = 30.0 * t * p["mid_width_mm"] / p["thickness_mm"]  # 160 w² MPa built, at 20 Nm
        vm_k = {"stiffness_nm_per_deg": k, "max_von_mises_mpa": vm, "safety_factor": 1900 / vm}
        return base | vm_k | {"area_mm2": 600.0}
    k = 6.5 * (p["d_mm"] / 1.5) ** 3 * (9.0 / p["l_mm"]) * (4.0 / p["r_outer_mm"])
    k *= 1.0 + 0.05 * (p["t_inner_mm"] - 1.0)
    vm = 175.0 * t * (1.5 / p["d_mm"]) * (1 + 0.1 * (1.0 - p["t_inner_mm"]))
    vm *= (p["l_mm"] / 9.0) ** 0.2 * (p["r_outer_mm"] / 4.0) ** 0.5
    return base | {
        "stiffness_nm_per_deg": k,
        "max_von_mises_mpa": vm,
        "safety_factor": 1900 / vm,
        "area_mm2": 700.0 * p["thickness_mm"] / p["thickness_mm"],
    }


@pytest.fixture
def surrogate_study(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Any:
    """``spring study --no-solid`` with the analytic stand-in: (CLI result, study.json)."""
    monkeypatch.setattr(study_mod, "evaluate_job", _surrogate)
    monkeypatch.setattr(search_mod, "evaluate_job", _surrogate)
    args = ["spring", "study", "--out", str(tmp_path), "--backend", "serial", "--no-pictures"]

    def run(*extra: str) -> tuple[Any, dict[str, Any]]:
        res = runner.invoke(app, [*args, "--no-solid", *extra])
        ok = res.exit_code == 0
        return res, json.loads((tmp_path / "study.json").read_text()) if ok else {}

    return run


def test_study_writes_study_json_with_chosen(tmp_path: Path, surrogate_study: Any) -> None:
    res, data = surrogate_study()
    assert res.exit_code == 0, res.output
    assert len(data["single_factor"]) == 21
    assert len(data["orthogonal_array"]["runs"]) == 16
    chosen = data["chosen"]
    keys = {"params", "stiffness_nm_per_deg", "max_von_mises_mpa", "safety_factor", "prediction"}
    assert keys | {"goodman_factor", "mass_g", "family"} <= set(chosen)
    assert abs(chosen["stiffness_nm_per_deg"] / 7.5 - 1) <= 0.05
    assert chosen["meets_all"] and chosen["safety_factor"] >= 1.5 and chosen["goodman_factor"] >= 1
    # the seed's L16 choice stays, with its failure stated
    assert data["l16_choice"]["failure"] != "none"
    assert keys <= set(data["l16_choice"])
    assert data["stack"]["springs"] == 3
    assert len(data["designs"]) >= 30
    assert "L16 choice" in (tmp_path / "tables.md").read_text()


def test_study_with_the_torque_shared_by_the_stack(tmp_path: Path, surrogate_study: Any) -> None:
    res, data = surrogate_study("--torque-per", "stack")
    assert res.exit_code == 0, res.output
    crit = data["criteria"]
    assert crit["torque_per"] == "stack" and crit["stack_springs"] == 3
    assert crit["torque_nm"] == pytest.approx(20.0 / 3) and crit["sea_torque_nm"] == 20.0
    assert data["settings"]["spring_torque_nm"] == pytest.approx(20.0 / 3)

    def torque_behind(case: str, row: dict[str, Any]) -> float:  # the torque the limits scale
        return data["fatigue"][case]["yield_torque_nm"] * row["max_von_mises_mpa"] / 1900.0

    assert torque_behind("l16_choice", data["l16_choice"]) == pytest.approx(20.0)  # the seed's
    assert torque_behind("chosen", data["chosen"]) == pytest.approx(20.0 / 3)
    assert data["stack"]["designed_spring_torque_nm"] == pytest.approx(20.0 / 3)
    assert "shared by 3 springs" in (tmp_path / "tables.md").read_text()
    bad, _ = surrogate_study("--torque-per", "plate")
    assert bad.exit_code == 2 and "--torque-per" in bad.output


def test_study_rejects_unknown_backend(tmp_path: Path) -> None:
    res = runner.invoke(app, ["spring", "study", "--out", str(tmp_path), "--backend", "mpi"])
    assert res.exit_code != 0


def test_solid_rejects_a_study_without_a_chosen_design(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "study.json"
    bad.write_text(json.dumps({"chosen": None}))
    assert run(["spring", "solid", "--study", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "study.json: chosen: needs a design" in err


def test_feasibility_bound_overrides() -> None:
    from anklegait.cli.spring import with_bounds
    from anklegait.spring.families import SPIRAL

    s = with_bounds(SPIRAL, ["n_arms=2:6", "taper_exponent=0.5:0.5"])
    assert s.bounds["n_arms"] == (2.0, 6.0) and s.name == "spiral"
    assert s.bounds["taper_exponent"] == (0.5, 0.5)
    with pytest.raises(ValueError, match="'arms' is not one of"):
        with_bounds(s, ["arms=2:6"])
    with pytest.raises(ValueError, match="HI must be >= LO"):
        with_bounds(s, ["sweep_deg=300:60"])


def test_rescreen_reads_a_search_json(tmp_path: Path) -> None:
    from tests.spring.rows import spiral_row

    row = spiral_row(unit=[])
    src = tmp_path / "search.json"
    src.write_text(json.dumps({"settings": {"family": "spiral"}, "designs": [row]}))
    out = tmp_path / "re.json"
    res = runner.invoke(
        app,
        ["spring", "rescreen", "--search", str(src), "--torque-nm", "6.667", "--json", str(out)],
    )
    assert res.exit_code == 0, res.output
    data = json.loads(out.read_text())
    assert data["designs"] == 1 and data["criteria"]["torque_nm"] == pytest.approx(6.667)
