"""A second spring family: curved (spiral) arms whose width varies along their length.

Published planar SEA springs use spiral arms and arms tapered for a uniform bending stress;
this family has both. ``n_arms`` arms run from the hub edge (radius a) to the outer ring's
inner edge (radius b). The centre line of arm ``k`` is

    r(s) = a + (b − a)·s,   φ(s) = 2πk/N + sweep·(s − sin(2πs)/2π),   s ∈ [0, 1],

an arm that leaves the hub radially and straight (zero curvature), winds through ``sweep_deg``
and meets the ring radially and straight
(``sweep_deg`` 0 gives straight radial spokes). Its width, measured normal to the centre line, is

    w(s) = w_mid + (w_root − w_mid)·|2s − 1|^q

(``q`` = ``taper_exponent``; ``w_root`` is ``root_width_mm`` for s < ½ and
``outer_root_width_mm`` beyond): wide at both roots, narrowest in the middle, where a guided beam's
bending moment passes through zero (q = 0.5 with w ∝ √|M| is the fully stressed profile of a
linear moment). The four concave root corners of each arm get fillets of ``fillet_mm``.
Everything is in mm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from anklegait.spring.params import MIN_CLEARANCE_MM, PlanarSpring

#: Radial length (mm) by which each arm reaches into the ring it joins (a clean union).
OVERLAP_MM = 0.3
#: Narrowest arm a wire-EDM shop makes reliably (mm).
MIN_WIDTH_MM = 0.3
#: Centre-line samples per arm (the edges are splines through them).
SAMPLES = 17


@dataclass(frozen=True)
class SpiralParams(PlanarSpring):
    """Tapered spiral-arm spring geometry (mm); the defaults are a valid example."""

    family: ClassVar[str] = "spiral"

    bore_radius_mm: float = 10.0
    t_inner_mm: float = 1.5
    window_mm: float = 11.0
    ring_mm: float = 2.4
    n_arms: int = 4
    sweep_deg: float = 30.0
    root_width_mm: float = 2.4
    outer_root_width_mm: float = 2.0
    mid_width_mm: float = 1.2
    taper_exponent: float = 1.0
    fillet_mm: float = 0.6
    thickness_mm: float = 3.0

    def width_mm(self, s: np.ndarray) -> np.ndarray:
        """Arm width (mm) at centre-line parameter ``s`` (clipped to [0, 1])."""
        sc = np.clip(s, 0.0, 1.0)
        root = np.where(sc < 0.5, self.root_width_mm, self.outer_root_width_mm)
        x = np.abs(2.0 * sc - 1.0)
        return self.mid_width_mm + (root - self.mid_width_mm) * x**self.taper_exponent

    def problems(self) -> list[str]:
        """Every reason this set cannot be built, each as ``"param: reason"`` (empty if valid)."""
        out = self.basic_problems()
        if not 0.0 <= self.sweep_deg <= 360.0:
            out.append(f"sweep_deg: must be in [0, 360], got {self.sweep_deg}")
        if not self.taper_exponent > 0:
            out.append(f"taper_exponent: must be > 0, got {self.taper_exponent}")
        if out:
            return out
        for name in ("t_inner_mm", "ring_mm"):
            if getattr(self, name) <= self.fillet_mm:
                out.append(
                    f"{name}: ring thinner than the fillet: {name}={getattr(self, name)} <= "
                    f"fillet_mm={self.fillet_mm}"
                )
        for name in ("mid_width_mm", "root_width_mm", "outer_root_width_mm"):
            if getattr(self, name) < MIN_WIDTH_MM:
                out.append(f"{name}: narrower than {MIN_WIDTH_MM} mm, got {getattr(self, name)}")
        if self.window_mm < 4.0 * self.fillet_mm + 1.0:
            out.append(
                f"window_mm: arms too short for their fillets: window_mm={self.window_mm} must be "
                f">= 4 fillet_mm + 1 = {4 * self.fillet_mm + 1:.3g}"
            )
        if out:
            return out
        return self._arm_problems()

    def _arm_problems(self) -> list[str]:
        out = []
        hub_gap = 2 * math.pi * self.hub_radius_mm / self.n_arms - self.root_width_mm
        if hub_gap < 2 * self.fillet_mm + MIN_CLEARANCE_MM:
            out.append(
                f"n_arms: roots crowd the hub: gap {hub_gap:.3g} mm between neighbouring roots "
                f"must be >= 2 fillet_mm + {MIN_CLEARANCE_MM} mm"
            )
            return out
        bend = float(np.max(self._curvature() * self.width_mm(np.linspace(0, 1, SAMPLES)) / 2))
        if bend > 0.9:
            out.append(
                f"sweep_deg: an arm's inner edge folds (half width × curvature {bend:.2f} > 0.9); "
                f"reduce sweep_deg={self.sweep_deg} or the widths"
            )
        gap = self.clearance_mm
        if gap < MIN_CLEARANCE_MM:
            out.append(
                f"n_arms: neighbouring arms overlap (self-intersecting): clearance {gap:.3g} mm "
                f"must be >= {MIN_CLEARANCE_MM} mm (reduce n_arms={self.n_arms}, sweep_deg="
                f"{self.sweep_deg} or the widths)"
            )
        return out

    def _curvature(self) -> np.ndarray:
        s = np.linspace(0.0, 1.0, SAMPLES)
        x, y = centreline(self, s)
        dx, dy = np.gradient(x, s), np.gradient(y, s)
        ddx, ddy = np.gradient(dx, s), np.gradient(dy, s)
        return np.asarray(np.abs(dx * ddy - dy * ddx) / (dx * dx + dy * dy) ** 1.5)

    @property
    def clearance_mm(self) -> float:
        """Smallest distance (mm) between the edges of two neighbouring arms."""
        from scipy.spatial import cKDTree

        left, right = arm_edges(self, 0, samples=4 * SAMPLES)
        a = np.vstack([left, right])
        b = rotate(a, 2.0 * math.pi / self.n_arms)
        r = np.hypot(*a.T)
        keep = (r > self.hub_radius_mm + self.fillet_mm) & (
            r < self.ring_inner_radius_mm - self.fillet_mm
        )
        return float(cKDTree(b).query(a[keep])[0].min()) if keep.any() else math.inf


def rotate(xy: np.ndarray, angle: float) -> np.ndarray:
    """Points (n, 2) rotated by ``angle`` (rad) about the origin."""
    c, s = math.cos(angle), math.sin(angle)
    return np.asarray(xy @ np.array([[c, s], [-s, c]]))


def centreline(p: SpiralParams, s: np.ndarray, arm: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Centre-line points (x, y) of arm ``arm``; outside [0, 1] it continues radially."""
    a, b = p.hub_radius_mm, p.ring_inner_radius_mm
    sc = np.clip(s, 0.0, 1.0)
    r = a + (b - a) * s
    phi = 2 * math.pi * arm / p.n_arms + math.radians(p.sweep_deg) * (
        sc - np.sin(2 * math.pi * sc) / (2 * math.pi)
    )
    return r * np.cos(phi), r * np.sin(phi)


def arm_edges(p: SpiralParams, arm: int = 0, samples: int = SAMPLES) -> tuple[np.ndarray, ...]:
    """The two edges (n, 2) of one arm, each offset by w(s)/2 normal to the centre line, from
    OVERLAP_MM inside the hub to OVERLAP_MM inside the outer ring."""
    ext = OVERLAP_MM / p.window_mm
    s = np.linspace(-ext, 1.0 + ext, samples)
    x, y = centreline(p, s, arm)
    h = 1e-6
    xp, yp = centreline(p, s + h, arm)
    xm, ym = centreline(p, s - h, arm)
    tx, ty = xp - xm, yp - ym
    norm = np.hypot(tx, ty)
    nx, ny = -ty / norm, tx / norm
    half = p.width_mm(s) / 2.0
    left = np.column_stack([x + half * nx, y + half * ny])
    right = np.column_stack([x - half * nx, y - half * ny])
    return left, right


def root_corners(p: SpiralParams) -> list[tuple[float, float]]:
    """Where each arm edge crosses the hub edge and the ring's inner edge (the fillet corners)."""
    out: list[tuple[float, float]] = []
    for k in range(p.n_arms):
        for edge in arm_edges(p, k, samples=8 * SAMPLES):
            r = np.hypot(*edge.T)
            for j, radius in enumerate((p.hub_radius_mm, p.ring_inner_radius_mm)):
                d = r - radius
                i = int(np.flatnonzero(np.sign(d[:-1]) != np.sign(d[1:]))[-j])
                w = d[i] / (d[i] - d[i + 1])
                pt = edge[i] + w * (edge[i + 1] - edge[i])
                pt *= radius / float(np.hypot(*pt))
                out.append((float(pt[0]), float(pt[1])))
    return out


#: A spiral design for examples and tests (valid; not a search result).
SPIRAL_EXAMPLE = SpiralParams()
