"""Stress maps (the seed's Fig. 4d) and study plots."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.tri import Triangulation

from anklegait.spring.solve import Solution


def stress_map(sol: Solution, out: Path, title: str = "", zoom_mm: float = 4.0) -> Path:
    """von Mises on the (undeformed) mesh, whole spring and a zoom on the peak."""
    n = sol.von_mises_mpa.size
    tri = Triangulation(sol.mesh.p[0, :n], sol.mesh.p[1, :n], sol.mesh.t.T)
    r = sol.result
    fig, axes = plt.subplots(1, 2, figsize=(11, 5))
    for ax in axes:
        pc = ax.tripcolor(
            tri,
            sol.von_mises_mpa,
            shading="gouraud",
            cmap="jet",
            vmin=0.0,
            vmax=r.max_von_mises_mpa,
        )
        ax.plot(*r.max_von_mises_xy_mm, "k+", ms=12)
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)")
    x, y = r.max_von_mises_xy_mm
    axes[1].set_xlim(x - zoom_mm, x + zoom_mm)
    axes[1].set_ylim(y - zoom_mm, y + zoom_mm)
    axes[1].set_title(
        f"peak {r.max_von_mises_mpa:.0f} MPa at r = {r.max_von_mises_radius_mm:.2f} mm", fontsize=10
    )
    axes[0].set_title(
        title or f"{r.torque_nm:g} Nm: {r.stiffness_nm_per_deg:.2f} Nm/°, SF {r.safety_factor:.2f}",
        fontsize=10,
    )
    fig.colorbar(pc, ax=axes, label="von Mises (MPa)", shrink=0.85)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out


def single_factor_plot(rows: Sequence[dict[str, Any]], out: Path) -> Path:
    """Stiffness and max von Mises against each factor's level."""
    factors = list(dict.fromkeys(r["factor"] for r in rows))
    fig, axes = plt.subplots(2, len(factors), figsize=(3.2 * len(factors), 5.5), squeeze=False)
    for j, f in enumerate(factors):
        sel = [r for r in rows if r["factor"] == f]
        x = np.array([r["level"] for r in sel])
        axes[0, j].plot(x, [r["stiffness_nm_per_deg"] for r in sel], "o-")
        axes[1, j].plot(x, [r["max_von_mises_mpa"] for r in sel], "s-", color="tab:red")
        axes[1, j].set_xlabel(f"{f} (mm)")
    axes[0, 0].set_ylabel("stiffness (Nm/°)")
    axes[1, 0].set_ylabel("max von Mises (MPa)")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out
