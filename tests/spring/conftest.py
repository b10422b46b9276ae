"""Shared fixtures: skip the area cleanly when the ``spring`` extra is missing."""

from __future__ import annotations

import pytest

pytest.importorskip("gmsh", reason="the spring extra (gmsh) is not installed")
pytest.importorskip("skfem", reason="the spring extra (scikit-fem) is not installed")
