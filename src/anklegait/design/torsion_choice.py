"""The torsion bar as the stack (issue 22, "Lighter"): one hollow bar on the ankle axis in place
of n planar springs, sized by axisymmetric FEA (:mod:`anklegait.spring.torsion_sizing`) on the
whole stack's measured loads and judged by the same criteria as a planar spring.

One bar carries the stack's torque at the stack's stiffness (at the placement) and may take
the whole axial envelope. n bars in parallel would each carry T/n at K/n in 60/n mm of the
axis and would need a nested, coaxial mounting; their total mass would barely change (the
stored energy is the stack's, and the heads scale with the torque), but the shorter length
rules out the compliant ones first. The bar's verdict is exact 3-D elasticity (Michell's
torsion of a body of revolution), so it needs no separate 3-D check.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from anklegait.design.criteria import LoadCase, judge, max_mpa_per_nm
from anklegait.design.loads import LoadSpectrum
from anklegait.design.rainflow import Cycle
from anklegait.design.spring_choice import SpringChoice
from anklegait.errors import ParameterError
from anklegait.spring.torsion_sizing import TorsionSizing, TorsionTargets, size_torsion_bar

#: The verdict's basis for a torsion bar.
BASIS = "axisymmetric 3-D"
#: The family name (``row["family"]``).
FAMILY = "torsion"


def scaled(spec: LoadSpectrum, factor: float, springs: int) -> LoadSpectrum:
    """``spec`` with every torque multiplied by ``factor`` (the load on ``springs`` springs)."""
    cycles = [Cycle(c.range * factor, c.mean * factor, c.count) for c in spec.cycles_per_stride]
    return replace(spec, springs=springs,
                   peak_torque_per_spring_nm=spec.peak_torque_per_spring_nm * factor,
                   cycles_per_stride=cycles)  # fmt: skip


def one_bar_case(case: LoadCase) -> LoadCase:
    """The load case of one bar carrying all of ``case.springs`` springs' torque at their
    summed stiffness, inside the whole envelope."""
    n = case.springs
    return replace(
        case, spectra=tuple(scaled(x, float(n), 1) for x in case.spectra),
        worst_torque_nm=case.worst_torque_nm * n, target_k_nm_per_deg=case.target_k_nm_per_deg * n,
        springs=1,
    )  # fmt: skip


def torsion_targets(case: LoadCase, also: LoadCase | None = None) -> TorsionTargets:
    """The sizing's targets on a one-bar ``case``: its stiffness, the largest stress per Nm that
    meets safety, Goodman and Miner there (and on ``also``, another measurement of the same
    loads, when given), its diameter and axial length."""
    c = max_mpa_per_nm(case) if also is None else min(max_mpa_per_nm(case), max_mpa_per_nm(also))
    return TorsionTargets(
        stiffness_nm_per_deg=case.target_k_nm_per_deg, max_mpa_per_nm=c,
        worst_torque_nm=case.worst_torque_nm, max_outer_diameter_mm=case.max_outer_diameter_mm,
        max_axial_mm=case.max_thickness_mm, stiffness_tolerance=case.stiffness_tolerance,
    )  # fmt: skip


def size_for(case: LoadCase, also: LoadCase | None = None) -> TorsionSizing:
    """The torsion sizing on a one-bar ``case`` (and ``also``: :func:`torsion_targets`)."""
    if case.springs != 1:
        raise ParameterError(f"size_for: needs a one-bar load case, got springs={case.springs}")
    return size_torsion_bar(torsion_targets(case, also))


def torsion_row(sizing: TorsionSizing) -> dict[str, Any] | None:
    """The best bar as a spring row (the keys the flow reads of a planar row), None if none."""
    b = sizing.best
    if b is None:
        return None
    p, sol = b.params, b.solution
    return {
        "family": FAMILY, "params": p.to_dict(), "built_mass_g": b.mass_g,
        "outer_diameter_mm": p.outer_diameter_mm, "plate_mm": p.axial_length_mm, "plates": 1,
        "stiffness_nm_per_deg": sol.stiffness_nm_per_deg, "mpa_per_nm": sol.mpa_per_nm,
        "peak_at_mm": list(sol.peak_at_mm), "buckling_factor": b.buckling_factor,
        "bore_ratio": b.bore_ratio, "fillet_ratio": b.fillet_ratio,
        "n_elements": sol.n_elements, "mesh_mm": sol.mesh_mm,
    }  # fmt: skip


def choose_torsion(case: LoadCase, also: LoadCase | None = None) -> SpringChoice:
    """The spring choice (:class:`~.spring_choice.SpringChoice`) of a one-bar ``case``: the
    lightest bar that meets everything (on ``also`` too, when given), judged on ``case`` as a
    planar spring is (exact 3-D basis)."""
    sizing = size_for(case, also)
    row = torsion_row(sizing)
    summary = {FAMILY: sizing.to_json()}
    if row is None:
        return SpringChoice(None, None, None, {}, len(sizing.designs), 0, summary)
    v = judge(case, row["stiffness_nm_per_deg"], row["mpa_per_nm"], row["outer_diameter_mm"],
              row["plate_mm"], BASIS)  # fmt: skip
    ok = sum(1 for d in sizing.designs if d.meets_all)
    return SpringChoice(row, None, v, sizing.best.solution.to_dict() if sizing.best else {},
                        len(sizing.designs), ok, summary)  # fmt: skip
