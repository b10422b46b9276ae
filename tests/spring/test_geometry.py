from __future__ import annotations

import math

import pytest

from anklegait.spring.geometry import layout
from anklegait.spring.params import CONTROL, InvalidSpringError


def test_layout_pieces_and_corners() -> None:
    lay = layout(CONTROL)
    assert len(lay.pieces) == 5 * CONTROL.n_arms
    assert len(lay.corners) == 6 * CONTROL.n_arms
    assert lay.outer_branch_r - lay.inner_branch_r == pytest.approx(
        2 * CONTROL.r_outer_mm - CONTROL.d_mm
    )
    # the U-turn's outer arc has radius R_outer and the branches have width d
    u_turn = lay.pieces[4]
    assert u_turn.r_out == CONTROL.r_outer_mm
    assert lay.pieces[0].r_out - lay.pieces[0].r_in == pytest.approx(CONTROL.d_mm)
    # L is the arc on the mid radius from the root face to the U-turn centre
    assert CONTROL.mid_radius_mm * (lay.pieces[0].a1 - lay.pieces[0].a0) == pytest.approx(
        CONTROL.l_mm
    )
    assert math.hypot(u_turn.cx, u_turn.cy) == pytest.approx(CONTROL.mid_radius_mm)


def test_layout_validates_first() -> None:
    with pytest.raises(InvalidSpringError, match="inner ring thinner than the fillet"):
        layout(CONTROL.with_(t_inner_mm=0.2))
