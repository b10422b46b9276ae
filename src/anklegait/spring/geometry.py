"""Analytic layout of the spring: annular sectors to fuse and the root corners to fillet.

Everything is in mm with the spring centred on the origin. Pair arm ``k`` has its root face on
the polar angle ``2πk/N``: a root from the hub reaches the inner branch, which runs
counter-clockwise on radius ``ρ1`` for an arc ``L`` (measured on the mid radius), turns through
a semicircular U-turn of outer radius ``R_outer`` and comes back on radius ``ρ2`` to a root on
the outer ring, again at the root face.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from anklegait.spring.params import SpringParams

#: Overlap (mm) of a root into the ring it joins, so the boolean union is clean.
_OVERLAP_MM = 0.3


@dataclass(frozen=True)
class Sector:
    """Region between radii ``r_in``..``r_out`` about (cx, cy), polar angles a0..a1 (rad)."""

    cx: float
    cy: float
    r_in: float
    r_out: float
    a0: float
    a1: float


@dataclass(frozen=True)
class Layout:
    """Rings, arm pieces and root corners of one validated parameter set."""

    bore_r: float
    hub_r: float
    ring_in_r: float
    outer_r: float
    inner_branch_r: float
    outer_branch_r: float
    pieces: tuple[Sector, ...]
    corners: tuple[tuple[float, float], ...]


def _polar(r: float, a: float) -> tuple[float, float]:
    return (r * math.cos(a), r * math.sin(a))


def layout(p: SpringParams) -> Layout:
    """The spring's pieces for ``p`` (validated first)."""
    p.validate()
    rm, d = p.mid_radius_mm, p.d_mm
    half = p.r_outer_mm - d / 2.0  # U-turn centre-line radius = half the branch spacing
    rho1, rho2 = rm - half, rm + half
    sweep, root = p.l_mm / rm, p.root_mm / rm
    hub_r, ring_r = p.hub_radius_mm, p.ring_inner_radius_mm
    pieces: list[Sector] = []
    corners: list[tuple[float, float]] = []
    for k in range(p.n_arms):
        a0 = 2.0 * math.pi * k / p.n_arms
        au = a0 + sweep
        cx, cy = _polar(rm, au)
        pieces += [
            Sector(0.0, 0.0, rho1 - d / 2, rho1 + d / 2, a0, au),
            Sector(0.0, 0.0, rho2 - d / 2, rho2 + d / 2, a0, au),
            Sector(0.0, 0.0, hub_r - _OVERLAP_MM, rho1 + d / 2, a0, a0 + root),
            Sector(0.0, 0.0, rho2 - d / 2, ring_r + _OVERLAP_MM, a0, a0 + root),
            Sector(cx, cy, p.r_outer_mm - d, p.r_outer_mm, au, au + math.pi),
        ]
        corners += [
            _polar(hub_r, a0),
            _polar(hub_r, a0 + root),
            _polar(rho1 - d / 2, a0 + root),
            _polar(rho2 + d / 2, a0 + root),
            _polar(ring_r, a0),
            _polar(ring_r, a0 + root),
        ]
    return Layout(
        bore_r=p.bore_radius_mm,
        hub_r=hub_r,
        ring_in_r=ring_r,
        outer_r=p.outer_radius_mm,
        inner_branch_r=rho1,
        outer_branch_r=rho2,
        pieces=tuple(pieces),
        corners=tuple(corners),
    )
