"""A dimensioned drawing of the spring geometry with every parameter labelled."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.axes import Axes
from matplotlib.patches import Arc, Wedge

from anklegait.spring.geometry import layout
from anklegait.spring.params import SpringParams

_STEEL = "#9fb3c8"


def _dim(
    ax: Axes,
    p0: tuple[float, float],
    p1: tuple[float, float],
    text: str,
    offset: tuple[float, float] = (0.0, 0.0),
    color: str = "k",
) -> None:
    """A two-headed dimension arrow with a label near its middle."""
    ax.annotate("", p1, p0, arrowprops={"arrowstyle": "<->", "color": color, "lw": 0.9})
    mx, my = (p0[0] + p1[0]) / 2 + offset[0], (p0[1] + p1[1]) / 2 + offset[1]
    ax.text(
        mx,
        my,
        text,
        color=color,
        fontsize=8,
        ha="center",
        va="center",
        bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 0.5},
    )


def _pol(r: float, a: float) -> tuple[float, float]:
    return (r * math.cos(a), r * math.sin(a))


def draw_spring(p: SpringParams, out: Path, title: str = "") -> Path:
    """Save a PNG drawing of ``p`` (fillets not drawn) with the parameters labelled."""
    lay = layout(p)
    fig, (ax, az) = plt.subplots(1, 2, figsize=(12, 6), gridspec_kw={"width_ratios": [1, 1.2]})
    for axis in (ax, az):
        axis.add_patch(Wedge((0, 0), lay.hub_r, 0, 360, width=p.t_inner_mm, color=_STEEL))
        axis.add_patch(Wedge((0, 0), lay.outer_r, 0, 360, width=p.ring_mm, color=_STEEL))
        for s in lay.pieces:
            axis.add_patch(
                Wedge(
                    (s.cx, s.cy),
                    s.r_out,
                    math.degrees(s.a0),
                    math.degrees(s.a1),
                    width=s.r_out - s.r_in,
                    color=_STEEL,
                    lw=0,
                )
            )
        axis.set_aspect("equal")
        axis.axis("off")
    lim = lay.outer_r * 1.05
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_title(title or f"{p.n_arms} pair arms, plate {p.thickness_mm} mm thick", fontsize=10)
    _annotate_arm(
        az, p, lay.hub_r, lay.ring_in_r, lay.outer_r, lay.inner_branch_r, lay.outer_branch_r
    )
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out


def _annotate_arm(
    az: Axes, p: SpringParams, hub_r: float, ring_r: float, outer_r: float, rho1: float, rho2: float
) -> None:
    """Zoom on pair arm 0 and label R_outer, T_inner, L, d, H, h, D and the root width."""
    rm = p.mid_radius_mm
    au = p.l_mm / rm
    az.set_xlim(-1.0, outer_r + 1.0)
    az.set_ylim(-5.5, max(rm * math.sin(au) + p.r_outer_mm, outer_r * 0.6) + 1.0)
    az.set_title("pair arm 0 (root face on the x axis; fillets not drawn)", fontsize=10)
    az.add_patch(
        Arc(
            (0, 0),
            2 * rm,
            2 * rm,
            theta1=0,
            theta2=math.degrees(au),
            ls="--",
            color="tab:red",
            lw=1,
        )
    )
    az.text(
        *_pol(rm + 0.2, au * 0.55),
        "L (centre line)",
        color="tab:red",
        fontsize=8,
        rotation=math.degrees(au * 0.55) - 90,
    )
    c = _pol(rm, au)
    up = au + math.pi / 2
    _dim(
        az,
        c,
        (c[0] + p.r_outer_mm * math.cos(up + 0.5), c[1] + p.r_outer_mm * math.sin(up + 0.5)),
        "R_outer",
        color="tab:blue",
    )
    a_d = au * 0.35
    _dim(
        az, _pol(rho2 - p.d_mm / 2, a_d), _pol(rho2 + p.d_mm / 2, a_d), "d", (0.6, 0.0), "tab:green"
    )
    _dim(
        az, _pol(p.bore_radius_mm, -0.08), _pol(hub_r, -0.08), "T_inner", (0.0, -0.8), "tab:purple"
    )
    _dim(az, _pol(hub_r, -0.18), _pol(ring_r, -0.18), "H (window)", (0.0, -0.7))
    _dim(az, _pol(ring_r, 0.25), _pol(outer_r, 0.25), "D", (0.5, 0.0), "tab:brown")
    _dim(az, (0.0, 0.0), _pol(p.bore_radius_mm, -0.05), "h (bore radius)", (0.0, 0.6))
    root = p.root_mm / rm
    _dim(az, _pol(rm, 0.0), _pol(rm, root), "root", (0.9, 0.0), "tab:orange")
