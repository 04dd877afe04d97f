r"""Chebyshev collocation of the axisymmetric polarity and force-balance ODEs.

An independent check of :mod:`monolayer.radial.baseflow`: both fields are computed from the
differential equations, never from Bessel functions. On :math:`[0, R]` (disc) or
:math:`[R_{in}, R_{out}]` (ring), multiplied by :math:`r^2/(r^2 + c^2)` (:math:`c` the
width of the panel at the centre, so the rows stay of order one and the equations stay
regular at :math:`r = 0`):

.. math::

    r^2 p'' + r p' - (1 + \Lambda^2 r^2)\,p = 0,

    2\,(r^2 u'' + r u' - u) - \beta r^2 u = \alpha\,(2 r^2 p p' + r p^2) - r^2 p,

with :math:`p(0) = u(0) = 0` (regularity) for a disc, :math:`p(R_{in}) = -1`,
:math:`2u'(R_{in}) = \alpha + \mathrm{Ca}/R_{in}` at a hole's edge and
:math:`p(R_{out}) = 1`, :math:`2u'(R_{out}) = \alpha - \mathrm{Ca}/R_{out}` at the outer
edge. At :math:`r = 0` the multiplied equations reduce to :math:`p(0) = 0`,
:math:`u(0) = 0`, the conditions imposed there.

Panels are graded geometrically towards each free edge (first panel
:data:`EDGE_PANEL` / rate wide, rate :math:`\max(2\Lambda, \sqrt{\beta/2})`; next to a hole
also at most :math:`R_{in}/2`), collocation of degree ``n`` on each; ``n`` is raised through
:data:`DEGREES` until the last three Chebyshev coefficients of both fields are below
:data:`TAIL_TOLERANCE` of their maxima.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from monolayer.numerics.chebyshev import (
    BoundaryCondition,
    PiecewiseChebyshev,
    geometric_edge_breaks,
    solve_linear_bvp,
)

__all__ = [
    "DEGREES",
    "TAIL_TOLERANCE",
    "RadialSolution",
    "solve_disc",
    "solve_ring",
    "edge_speed_chebyshev",
    "ring_speeds_chebyshev",
]

FloatArray = NDArray[np.float64]

#: Degrees per panel tried in turn.
DEGREES: tuple[int, ...] = (16, 24, 32, 48)
#: Resolution criterion: last three Chebyshev coefficients / maximum of the field.
TAIL_TOLERANCE: float = 1e-13
#: Width of the edge panel in units of the fastest decay length.
EDGE_PANEL: float = 8.0
#: Geometric growth of the panel widths away from an edge.
PANEL_RATIO: float = 3.0


class ResolutionWarning(UserWarning):
    """The adaptive collocation did not meet its tail tolerance."""


@dataclass(frozen=True)
class RadialSolution:
    """Collocation solution on a panel mesh: ``p`` and ``u`` at ``mesh.points``."""

    R_in: float
    R_out: float
    mesh: PiecewiseChebyshev = field(repr=False)
    p: FloatArray = field(repr=False)
    u: FloatArray = field(repr=False)
    tail: float

    @property
    def inner_speed(self) -> float:
        """:math:`u(R_{in})` (0 for a disc)."""
        return float(self.u[0, 0])

    @property
    def outer_speed(self) -> float:
        """:math:`u(R_{out})`."""
        return float(self.u[-1, -1])

    def evaluate(self, r: NDArray) -> tuple[FloatArray, FloatArray]:
        """:math:`(p(r), u(r))` from the piecewise interpolant."""
        return self.mesh.evaluate(self.p, r), self.mesh.evaluate(self.u, r)


def _bc(value: float, slope: float, rhs: float) -> BoundaryCondition:
    return BoundaryCondition(np.array([[value]]), np.array([[slope]]), np.array([rhs]))


def _breaks(R_in: float, R_out: float, rate: float) -> FloatArray:
    width = EDGE_PANEL / rate if rate > 0 else math.inf
    length = R_out - R_in
    if R_in == 0.0:
        return geometric_edge_breaks(length, width, PANEL_RATIO)
    half = 0.5 * length
    right = geometric_edge_breaks(half, width, PANEL_RATIO)
    left = geometric_edge_breaks(half, min(width, 0.5 * R_in), PANEL_RATIO)
    return np.concatenate([R_in + (half - left[::-1]), R_in + half + right[1:]])


def _tail(mesh: PiecewiseChebyshev, values: FloatArray) -> float:
    scale = float(np.max(np.abs(values)))
    if scale == 0.0:
        return 0.0
    c = mesh.coefficients(values)
    return float(np.max(np.abs(c[:, -3:])) / scale)


def _solve_on(
    mesh: PiecewiseChebyshev,
    R_in: float,
    R_out: float,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float,
) -> tuple[FloatArray, FloatArray]:
    r = mesh.points
    c = mesh.breaks[1] - mesh.breaks[0]
    g = r**2 / (r**2 + c**2)  # row weight: r^2 near the centre, 1 in the bulk
    inv = 1.0 / (r**2 + c**2)
    if R_in == 0.0:
        p_left, u_left = _bc(1.0, 0.0, 0.0), _bc(1.0, 0.0, 0.0)
    else:
        p_left, u_left = _bc(1.0, 0.0, -1.0), _bc(0.0, 2.0, alpha + Ca / R_in)
    p = solve_linear_bvp(
        mesh,
        [[g]],
        [[r * inv]],
        [[-(1.0 + Lambda**2 * r**2) * inv]],
        [0.0],
        p_left,
        _bc(1.0, 0.0, 1.0),
    )[0]
    dp = mesh.derivative(p)
    forcing = (alpha * (2.0 * r**2 * p * dp + r * p**2) - r**2 * p) * inv
    u = solve_linear_bvp(
        mesh,
        [[2.0 * g]],
        [[2.0 * r * inv]],
        [[-(2.0 + beta * r**2) * inv]],
        [forcing],
        u_left,
        _bc(0.0, 2.0, alpha - Ca / R_out),
    )[0]
    return p, u


def _check(R_in: float, R_out: float, Lambda: float, beta: float, Ca: float) -> None:
    for name, v in (("R_in", R_in), ("R_out", R_out), ("Lambda", Lambda), ("beta", beta)):
        if not math.isfinite(v):
            raise ValueError(f"{name} must be finite, got {v!r}")
    if not (0.0 <= R_in < R_out):
        raise ValueError(f"need 0 <= R_in < R_out, got R_in = {R_in!r}, R_out = {R_out!r}")
    if Lambda < 0 or beta < 0 or not (Ca >= 0):
        raise ValueError("Lambda, beta and Ca must be >= 0")


def _solve(
    R_in: float,
    R_out: float,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float,
    n: int | None,
) -> RadialSolution:
    _check(R_in, R_out, Lambda, beta, Ca)
    rate = max(2.0 * Lambda, math.sqrt(0.5 * beta))
    degrees = (n,) if n is not None else DEGREES
    for deg in degrees:
        mesh = PiecewiseChebyshev(_breaks(R_in, R_out, rate), deg)
        p, u = _solve_on(mesh, R_in, R_out, Lambda, beta, alpha, Ca)
        tail = max(_tail(mesh, p), _tail(mesh, u))
        if tail < TAIL_TOLERANCE:
            break
    else:
        if n is None:
            warnings.warn(
                f"radial collocation not resolved to {TAIL_TOLERANCE:g} (tail {tail:.1e})",
                ResolutionWarning,
                stacklevel=3,
            )
    return RadialSolution(R_in, R_out, mesh, p, u, tail)


def solve_disc(
    R: float, Lambda: float, beta: float, alpha: float, Ca: float = 0.0, n: int | None = None
) -> RadialSolution:
    """Collocation solution of the disc :math:`0 \\le r \\le R` (module docstring)."""
    return _solve(0.0, float(R), float(Lambda), float(beta), float(alpha), float(Ca), n)


def solve_ring(
    R_in: float,
    R_out: float,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
    n: int | None = None,
) -> RadialSolution:
    """Collocation solution of the ring :math:`R_{in} \\le r \\le R_{out}`."""
    if not R_in > 0:
        raise ValueError(f"R_in must be > 0, got {R_in!r} (use solve_disc for a disc)")
    return _solve(float(R_in), float(R_out), float(Lambda), float(beta), float(alpha), float(Ca), n)


def edge_speed_chebyshev(
    R: float, Lambda: float, beta: float, alpha: float, Ca: float = 0.0, n: int | None = None
) -> float:
    """Disc edge speed :math:`u(R)` by collocation (cf. :func:`monolayer.radial.edge_speed`)."""
    return solve_disc(R, Lambda, beta, alpha, Ca, n).outer_speed


def ring_speeds_chebyshev(
    R_in: float,
    R_out: float,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
    n: int | None = None,
) -> tuple[float, float]:
    """Ring edge speeds :math:`(u(R_{in}), u(R_{out}))` by collocation."""
    sol = solve_ring(R_in, R_out, Lambda, beta, alpha, Ca, n)
    return sol.inner_speed, sol.outer_speed
