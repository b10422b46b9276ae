"""A drawing of a torsion bar (:mod:`.torsion`): its axial section with the von Mises field at
a torque and the dimensions a machinist needs."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import matplotlib.tri as mtri
import numpy as np
from matplotlib.axes import Axes

from anklegait.spring.material import MARAGING_300, Material
from anklegait.spring.torsion import TorsionBarParams, stress_field


def _dim(
    ax: Axes, p0: tuple[float, float], p1: tuple[float, float], text: str, at: float = 0.5
) -> None:
    """A two-headed dimension arrow (mm) with its label ``at`` that fraction along it."""
    ax.annotate("", p1, p0, arrowprops={"arrowstyle": "<->", "lw": 0.8})
    x, y = p0[0] + at * (p1[0] - p0[0]), p0[1] + at * (p1[1] - p0[1])
    ax.text(x, y, text, fontsize=7, ha="center",
            va="center", bbox={"fc": "white", "ec": "none", "alpha": 0.85, "pad": 0.4})  # fmt: skip


def draw_torsion_bar(
    p: TorsionBarParams, torque_nm: float, path: Path, title: str = "",
    m: Material = MARAGING_300,
) -> Path:  # fmt: skip
    """Save the axial section of ``p`` (axis horizontal, mm) coloured by von Mises (MPa) at
    ``torque_nm``, dimensioned: length, heads, tube, bore and head diameters, fillet."""
    mesh, vm = stress_field(p, torque_nm, p.bar_radius_mm / 4.0, m)
    r, z = mesh.p[0, : vm.size], mesh.p[1, : vm.size]  # the vertices (P2 nodes follow)
    fig, ax = plt.subplots(figsize=(7.0, 4.6))
    tri = mesh.t.T
    for sign in (1.0, -1.0):
        art = ax.tripcolor(mtri.Triangulation(z, sign * r, tri), vm, shading="gouraud",
                           cmap="viridis", vmin=0.0, vmax=float(vm.max()))  # fmt: skip
    fig.colorbar(art, ax=ax, label=f"von Mises (MPa) at {torque_nm:.0f} Nm")
    ax.axhline(0.0, color="k", lw=0.6, ls="-.")
    top, h, rh = p.axial_length_mm, p.head_length_mm, p.head_radius_mm
    ro, ri, rf = p.bar_radius_mm, p.bore_radius_mm, p.fillet_mm
    pad = 0.35 * rh
    _dim(ax, (0.0, rh + pad), (top, rh + pad), f"{top:.2f}")
    _dim(ax, (0.0, rh + 0.5 * pad), (h, rh + 0.5 * pad), f"head {h:.2f}")
    _dim(ax, (top * 0.5, -ro), (top * 0.5, ro), f"⌀{2 * ro:.2f}", at=0.7)
    if ri > 0:
        _dim(ax, (top * 0.62, -ri), (top * 0.62, ri), f"⌀{2 * ri:.2f}", at=0.3)
    _dim(ax, (top + 0.6 * pad, -rh), (top + 0.6 * pad, rh), f"⌀{2 * rh:.2f}")
    ax.text(h + rf, -rh - 0.5 * pad, f"fillets R{rf:.2f}, splined heads", fontsize=7)
    ax.set_xlim(-0.3 * pad, top + 1.3 * pad)
    ax.set_ylim(-rh - pad, rh + 1.5 * pad)
    ax.set_aspect("equal")
    ax.set_xlabel("z (mm)")
    ax.set_ylabel("r (mm)")
    ax.set_title(title or f"torsion bar, {p.mass_g(m):.1f} g", fontsize=9)
    peak = int(np.argmax(vm))
    ax.plot([z[peak]], [r[peak]], "r+", ms=8)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path
