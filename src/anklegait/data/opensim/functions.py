"""OpenSim ``Function`` objects used by CustomJoint transform axes, evaluated with numpy.

Supported: ``LinearFunction`` (``a*q + b``), ``Constant``, ``PolynomialFunction`` (highest
order first), ``SimmSpline`` (the Forsythe-Malcolm-Moler cubic spline SIMM and OpenSim use,
linear extrapolation with the end slopes), ``NaturalCubicSpline`` and ``MultiplierFunction``
(``scale * f(q)``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from anklegait.errors import ParameterError

Array = NDArray[np.float64]


class Function(Protocol):
    """A scalar function of one coordinate, vectorised over samples."""

    def __call__(self, q: Array) -> Array: ...


@dataclass(frozen=True)
class Linear:
    """``slope * q + intercept``."""

    slope: float
    intercept: float = 0.0

    def __call__(self, q: Array) -> Array:
        return self.slope * np.asarray(q, dtype=float) + self.intercept


@dataclass(frozen=True)
class Constant:
    """A constant value (does not depend on any coordinate)."""

    value: float

    def __call__(self, q: Array) -> Array:
        return np.full(np.shape(q), self.value, dtype=float)


@dataclass(frozen=True)
class Polynomial:
    """``numpy.polyval(coefficients, q)`` (highest order first, as in OpenSim)."""

    coefficients: tuple[float, ...]

    def __call__(self, q: Array) -> Array:
        return np.polyval(np.asarray(self.coefficients), np.asarray(q, dtype=float))


@dataclass(frozen=True)
class Multiplier:
    """``scale * inner(q)``."""

    inner: Function
    scale: float

    def __call__(self, q: Array) -> Array:
        return self.scale * self.inner(q)


@dataclass(frozen=True)
class CubicSpline:
    """Piecewise cubic ``y_i + b_i dx + c_i dx^2 + d_i dx^3`` with linear extrapolation."""

    x: Array
    y: Array
    b: Array
    c: Array
    d: Array

    def __call__(self, q: Array) -> Array:
        q = np.asarray(q, dtype=float)
        i = np.clip(np.searchsorted(self.x, q, side="right") - 1, 0, self.x.size - 2)
        dx = q - self.x[i]
        inside = self.y[i] + dx * (self.b[i] + dx * (self.c[i] + dx * self.d[i]))
        below = self.y[0] + (q - self.x[0]) * self.b[0]
        above = self.y[-1] + (q - self.x[-1]) * self.b[-1]
        return np.where(q < self.x[0], below, np.where(q > self.x[-1], above, inside))


def simm_spline(x: Array, y: Array) -> CubicSpline:
    """The FMM cubic spline of SIMM/OpenSim ``SimmSpline`` through points ``(x, y)``."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    n = x.size
    if n < 2 or y.size != n or not (np.diff(x) > 0).all():
        raise ParameterError("a spline needs >= 2 points with strictly increasing x")
    if n < 4:
        return _linear_spline(x, y)
    b, c, d = np.zeros(n), np.zeros(n), np.zeros(n)
    nm1 = n - 1
    d[0] = x[1] - x[0]
    c[1] = (y[1] - y[0]) / d[0]
    for i in range(1, nm1):
        d[i] = x[i + 1] - x[i]
        b[i] = 2.0 * (d[i - 1] + d[i])
        c[i + 1] = (y[i + 1] - y[i]) / d[i]
        c[i] = c[i + 1] - c[i]
    b[0] = -d[0]
    b[nm1] = -d[n - 2]
    c[0] = c[2] / (x[3] - x[1]) - c[1] / (x[2] - x[0])
    c[nm1] = c[n - 2] / (x[nm1] - x[n - 3]) - c[n - 3] / (x[n - 2] - x[n - 4])
    c[0] = c[0] * d[0] * d[0] / (x[3] - x[0])
    c[nm1] = -c[nm1] * d[n - 2] * d[n - 2] / (x[nm1] - x[n - 4])
    for i in range(1, n):
        t = d[i - 1] / b[i - 1]
        b[i] -= t * d[i - 1]
        c[i] -= t * c[i - 1]
    c[nm1] /= b[nm1]
    for i in range(nm1 - 1, -1, -1):
        c[i] = (c[i] - d[i] * c[i + 1]) / b[i]
    b[nm1] = (y[nm1] - y[n - 2]) / d[n - 2] + d[n - 2] * (c[n - 2] + 2.0 * c[nm1])
    for i in range(nm1):
        b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i])
        d[i] = (c[i + 1] - c[i]) / d[i]
        c[i] = 3.0 * c[i]
    c[nm1] = 3.0 * c[nm1]
    d[nm1] = d[n - 2]
    return CubicSpline(x, y, b, c, d)


def natural_spline(x: Array, y: Array) -> CubicSpline:
    """A natural cubic spline (OpenSim ``NaturalCubicSpline``)."""
    from scipy.interpolate import CubicSpline as _Scipy

    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.size < 3:
        return _linear_spline(x, y)
    cs = _Scipy(x, y, bc_type="natural")
    coef = cs.c  # (4, n-1): d, c, b, a
    b = np.append(coef[2], cs(x[-1], 1))
    c = np.append(coef[1], 0.0)
    d = np.append(coef[0], 0.0)
    return CubicSpline(x, y, b, c, d)


def _linear_spline(x: Array, y: Array) -> CubicSpline:
    slope = np.diff(y) / np.diff(x)
    b = np.append(slope, slope[-1])
    zeros = np.zeros_like(b)
    return CubicSpline(x, y, b, zeros, zeros)
