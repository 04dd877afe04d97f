r"""Chebyshev collocation on an interval and on a chain of panels.

Chebyshev--Lobatto points of degree :math:`n` on :math:`[a, b]`, in *ascending* order,

.. math::

    y_j = \tfrac{a + b}{2} - \tfrac{b - a}{2} \cos\frac{\pi j}{n}, \qquad j = 0, \dots, n,

the differentiation matrices of any order (Weideman & Reddy 2000, with the trigonometric
differences and the negative-sum diagonal that keep them accurate to high degree),
Clenshaw--Curtis weights, the map between point values and Chebyshev coefficients
:math:`f(y) = \sum_k c_k T_k(x(y))` (a type-I discrete cosine transform), Clenshaw
evaluation of a coefficient series and barycentric interpolation of point values.

:class:`PiecewiseChebyshev` strings panels together so that functions with a thin layer
at one end of a long interval are resolved with few points per panel, and
:func:`solve_linear_bvp` solves linear second-order two-point boundary-value systems on it
(collocation in each panel, continuity of value and first derivative at panel joints).

Nothing here knows about the physics of the monolayer.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.fft
from numpy.typing import ArrayLike, NDArray

from monolayer.numerics.threads import single_blas_thread

__all__ = [
    "chebyshev_points",
    "differentiation_matrices",
    "differentiation_matrix",
    "clenshaw_curtis_weights",
    "values_to_coefficients",
    "coefficients_to_values",
    "evaluate_coefficients",
    "barycentric_matrix",
    "PiecewiseChebyshev",
    "BoundaryCondition",
    "solve_linear_bvp",
    "geometric_edge_breaks",
]

FloatArray = NDArray[np.float64]


def _check_degree(n: int) -> int:
    if int(n) != n or n < 1:
        raise ValueError(f"Chebyshev degree n must be a positive integer, got {n!r}")
    return int(n)


def chebyshev_points(n: int, a: float = -1.0, b: float = 1.0) -> FloatArray:
    r"""Chebyshev--Lobatto points of degree ``n`` on ``[a, b]`` in ascending order.

    .. math:: y_j = \tfrac{a+b}{2} + \tfrac{b-a}{2} \sin\frac{\pi (2j - n)}{2n},
              \qquad j = 0, \dots, n,

    (the sine form is exactly antisymmetric about the midpoint).

    Parameters
    ----------
    n : int
        Polynomial degree (``n + 1`` points).
    a, b : float
        Interval end points, ``a < b``.

    Returns
    -------
    numpy.ndarray
        Shape ``(n + 1,)``; ``y[0] == a`` and ``y[-1] == b`` exactly.
    """
    n = _check_degree(n)
    x = np.sin(np.pi * (2.0 * np.arange(n + 1) - n) / (2.0 * n))
    y = 0.5 * (a + b) + 0.5 * (b - a) * x
    y[0], y[-1] = a, b
    return y


def differentiation_matrices(
    n: int, order: int, a: float = -1.0, b: float = 1.0
) -> list[FloatArray]:
    r"""Chebyshev differentiation matrices :math:`D^{(1)}, \dots, D^{(m)}` on ``[a, b]``.

    ``D[m-1] @ f(y)`` is the ``m``-th derivative of the degree-``n`` interpolant of ``f`` at
    the points :func:`chebyshev_points`. Built with the recursion of Weideman & Reddy
    (ACM TOMS 26, 2000, ``chebdif``):

    .. math::

        D^{(\ell)}_{ij} = \frac{\ell}{x_i - x_j}\Big(\frac{c_i}{c_j}(-1)^{i+j}
        D^{(\ell-1)}_{ii} - D^{(\ell-1)}_{ij}\Big), \quad i \ne j, \qquad
        D^{(\ell)}_{ii} = -\sum_{j \ne i} D^{(\ell)}_{ij},

    with :math:`c_0 = c_n = 2`, :math:`c_j = 1` otherwise, and :math:`x_i - x_j` from
    trigonometric identities (no cancellation).

    Parameters
    ----------
    n : int
        Polynomial degree.
    order : int
        Highest derivative wanted, ``>= 1``.
    a, b : float
        Interval.

    Returns
    -------
    list of numpy.ndarray
        ``order`` matrices of shape ``(n + 1, n + 1)`` for ascending points.
    """
    n = _check_degree(n)
    if order < 1:
        raise ValueError(f"order must be >= 1, got {order!r}")
    N = n + 1
    j = np.arange(N)
    theta = j * np.pi / n
    # Descending points x_j = cos(theta_j); differences via 2 sin((ti+tj)/2) sin((tj-ti)/2).
    T = theta[:, None] / 2.0
    DX = 2.0 * np.sin(T.T + T) * np.sin(T.T - T)
    n1, n2 = N // 2, (N + 1) // 2
    DX = np.vstack([DX[:n1, :], -np.flipud(np.fliplr(DX[:n2, :]))])
    np.fill_diagonal(DX, 1.0)
    C = (-1.0) ** (j[:, None] + j[None, :])
    C[0, :] *= 2.0
    C[-1, :] *= 2.0
    C[:, 0] /= 2.0
    C[:, -1] /= 2.0
    Z = 1.0 / DX
    np.fill_diagonal(Z, 0.0)
    D = np.eye(N)
    out = []
    scale = 2.0 / (b - a)
    for ell in range(1, order + 1):
        D = ell * Z * (C * np.diag(D)[:, None] - D)
        np.fill_diagonal(D, 0.0)
        np.fill_diagonal(D, -D.sum(axis=1))
        # descending -> ascending order: the same points, rows and columns reversed
        out.append(D[::-1, ::-1] * scale**ell)
    return out


def differentiation_matrix(n: int, a: float = -1.0, b: float = 1.0, order: int = 1) -> FloatArray:
    """The ``order``-th Chebyshev differentiation matrix on ``[a, b]``; see
    :func:`differentiation_matrices`."""
    return differentiation_matrices(n, order, a, b)[order - 1]


def clenshaw_curtis_weights(n: int, a: float = -1.0, b: float = 1.0) -> FloatArray:
    r"""Clenshaw--Curtis quadrature weights for the points :func:`chebyshev_points`.

    :math:`\int_a^b f\,dy \approx \sum_j w_j f(y_j)`, exact for polynomials of degree
    ``n`` (and ``n + 1`` for even ``n``). Trefethen, *Spectral Methods in MATLAB*,
    ``clencurt``.

    Parameters
    ----------
    n : int
        Polynomial degree.
    a, b : float
        Interval.

    Returns
    -------
    numpy.ndarray
        Shape ``(n + 1,)``.
    """
    n = _check_degree(n)
    theta = np.pi * np.arange(n + 1) / n
    w = np.zeros(n + 1)
    ii = np.arange(1, n)
    v = np.ones(n - 1)
    if n % 2 == 0:
        w[0] = w[n] = 1.0 / (n**2 - 1)
        for k in range(1, n // 2):
            v -= 2.0 * np.cos(2 * k * theta[ii]) / (4 * k**2 - 1)
        v -= np.cos(n * theta[ii]) / (n**2 - 1)
    else:
        w[0] = w[n] = 1.0 / n**2
        for k in range(1, (n - 1) // 2 + 1):
            v -= 2.0 * np.cos(2 * k * theta[ii]) / (4 * k**2 - 1)
    w[ii] = 2.0 * v / n
    return w[::-1] * 0.5 * (b - a)


def values_to_coefficients(values: ArrayLike, axis: int = 0) -> FloatArray:
    r"""Chebyshev coefficients :math:`c_k` of the interpolant through point values.

    ``values`` are at the ascending points :func:`chebyshev_points` along ``axis``;
    :math:`f = \sum_{k=0}^n c_k T_k(x)`, :math:`x \in [-1, 1]` the reference coordinate.
    """
    v = np.asarray(values, dtype=float)
    v = np.flip(v, axis=axis)  # descending x = cos(pi j / n)
    n = v.shape[axis] - 1
    c = scipy.fft.dct(v, type=1, axis=axis) / n
    c = np.moveaxis(c, axis, 0)
    c[0] *= 0.5
    c[-1] *= 0.5
    return np.moveaxis(c, 0, axis)


def coefficients_to_values(coeffs: ArrayLike, axis: int = 0) -> FloatArray:
    """Point values at the ascending Chebyshev points from coefficients (inverse of
    :func:`values_to_coefficients`)."""
    c = np.array(coeffs, dtype=float)
    c = np.moveaxis(c, axis, 0)
    c[1:-1] *= 0.5
    v = scipy.fft.dct(c, type=1, axis=0)
    v = np.moveaxis(v, 0, axis)
    return np.flip(v, axis=axis)


def evaluate_coefficients(
    coeffs: ArrayLike, y: ArrayLike, a: float = -1.0, b: float = 1.0
) -> FloatArray:
    r"""Evaluate :math:`\sum_k c_k T_k(x(y))` at ``y`` in ``[a, b]`` (Clenshaw recurrence)."""
    x = (2.0 * np.asarray(y, dtype=float) - (a + b)) / (b - a)
    return np.polynomial.chebyshev.chebval(x, np.asarray(coeffs, dtype=float))


def barycentric_matrix(n: int, y: ArrayLike, a: float = -1.0, b: float = 1.0) -> FloatArray:
    r"""Matrix ``B`` with ``B @ f(y_j) = p(y)``, ``p`` the degree-``n`` interpolant.

    Barycentric formula of the second kind with the Chebyshev--Lobatto weights
    :math:`w_j = (-1)^j \delta_j` (:math:`\delta_0 = \delta_n = 1/2`), stable for all ``y``;
    rows for ``y`` equal to a node are unit vectors.
    """
    n = _check_degree(n)
    nodes = chebyshev_points(n, a, b)
    w = (-1.0) ** np.arange(n + 1)
    w[0] *= 0.5
    w[-1] *= 0.5
    y = np.atleast_1d(np.asarray(y, dtype=float))
    diff = y[:, None] - nodes[None, :]
    exact = diff == 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        terms = w[None, :] / diff
        B = terms / terms.sum(axis=1, keepdims=True)
    rows = exact.any(axis=1)
    B[rows] = exact[rows].astype(float)
    return B


# ----------------------------------------------------------------------------------------
# Panels
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PiecewiseChebyshev:
    """Chebyshev--Lobatto points of degree ``n`` on each panel ``[breaks[p], breaks[p+1]]``.

    Point values of a function are stored as an array of shape ``(panels, n + 1)``;
    panel end points are duplicated (the joint value belongs to both panels).

    Parameters
    ----------
    breaks : sequence of float
        Strictly increasing panel end points.
    n : int
        Degree on every panel.
    """

    breaks: FloatArray
    n: int
    points: FloatArray = field(init=False, repr=False)
    D1: FloatArray = field(init=False, repr=False)
    D2: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        br = np.asarray(self.breaks, dtype=float)
        if br.ndim != 1 or br.size < 2 or np.any(np.diff(br) <= 0):
            raise ValueError(f"breaks must be strictly increasing, got {br!r}")
        n = _check_degree(self.n)
        object.__setattr__(self, "breaks", br)
        object.__setattr__(self, "n", n)
        ref = differentiation_matrices(n, 2)
        half = 0.5 * np.diff(br)
        pts = np.array(
            [chebyshev_points(n, lo, hi) for lo, hi in zip(br[:-1], br[1:], strict=True)]
        )
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "D1", ref[0][None] / half[:, None, None])
        object.__setattr__(self, "D2", ref[1][None] / half[:, None, None] ** 2)

    @property
    def panels(self) -> int:
        """Number of panels."""
        return self.breaks.size - 1

    @property
    def half_widths(self) -> FloatArray:
        """Half-width of each panel (the reference-to-physical scale)."""
        return 0.5 * np.diff(self.breaks)

    def derivative(self, values: ArrayLike, order: int = 1) -> FloatArray:
        """Derivative of the piecewise interpolant at the points, panel by panel."""
        v = np.asarray(values, dtype=float)
        D = self.D1 if order == 1 else self.D2
        if order not in (1, 2):
            raise ValueError("order must be 1 or 2")
        return np.einsum("pij,pj->pi", D, v)

    def coefficients(self, values: ArrayLike) -> FloatArray:
        """Chebyshev coefficients on each panel, shape ``(panels, n + 1)``."""
        return values_to_coefficients(np.asarray(values, dtype=float), axis=1)

    def tail(self, values: ArrayLike, width: int = 3) -> float:
        """Largest magnitude of the last ``width`` Chebyshev coefficients over all panels,
        relative to the maximum of ``|values|`` (a resolution measure)."""
        v = np.asarray(values, dtype=float)
        scale = np.max(np.abs(v))
        if scale == 0.0:
            return 0.0
        c = self.coefficients(v)
        return float(np.max(np.abs(c[:, -width:])) / scale)

    def evaluate(self, values: ArrayLike, y: ArrayLike) -> FloatArray:
        """Evaluate the piecewise interpolant at ``y`` in ``[breaks[0], breaks[-1]]``."""
        v = np.asarray(values, dtype=float)
        y = np.asarray(y, dtype=float)
        flat = np.atleast_1d(y).ravel()
        if np.any(flat < self.breaks[0] - 1e-12 * abs(self.breaks[-1])) or np.any(
            flat > self.breaks[-1] * (1 + 1e-12) + 1e-300
        ):
            raise ValueError("evaluation points outside the panels")
        idx = np.clip(np.searchsorted(self.breaks, flat, side="right") - 1, 0, self.panels - 1)
        out = np.empty_like(flat)
        for p in np.unique(idx):
            sel = idx == p
            B = barycentric_matrix(self.n, flat[sel], self.breaks[p], self.breaks[p + 1])
            out[sel] = B @ v[p]
        return out.reshape(y.shape)

    def integrate(self, values: ArrayLike) -> float:
        """Clenshaw--Curtis integral of the piecewise interpolant over all panels."""
        v = np.asarray(values, dtype=float)
        w = clenshaw_curtis_weights(self.n)
        return float(np.sum(self.half_widths[:, None] * w[None, :] * v))


def geometric_edge_breaks(length: float, width: float, ratio: float = 3.0) -> FloatArray:
    r"""Panel breaks on ``[0, length]`` graded geometrically towards the right end.

    The panel next to ``y = length`` has width ``width``; each further panel into the bulk
    is ``ratio`` times wider; the last (bulk) panel is at most ``ratio + 1/2`` times wider
    than its neighbour. A layer
    :math:`e^{-r (L - y)}` is then resolved to a fixed relative accuracy by a fixed degree
    per panel for *every* rate :math:`r \lesssim 1/\mathrm{width}`: on a panel
    :math:`s = L - y \in [s_j, \rho s_j]` the layer has amplitude :math:`e^{-r s_j}` and
    varies over :math:`r (\rho - 1) s_j` e-folds, so only panels with :math:`r s_j \lesssim 35`
    matter and those are all moderately resolved.

    Parameters
    ----------
    length : float
        Interval length ``L``.
    width : float
        Width of the panel at the edge (about the thinnest layer width).
    ratio : float
        Geometric growth factor of the panel widths, ``> 1``.
    """
    if width * ratio >= length:
        return np.array([0.0, length])
    s = [0.0, width]
    while s[-1] * ratio < length:
        s.append(s[-1] * ratio)
    if length - s[-1] < 0.5 * (s[-1] - s[-2]):
        s.pop()  # merge a sliver into the bulk panel (at most ratio + 1/2 times wider)
    s.append(length)
    return length - np.array(s[::-1])


# ----------------------------------------------------------------------------------------
# Linear two-point boundary-value systems
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BoundaryCondition:
    r"""Linear conditions :math:`\mathsf{V} u + \mathsf{S} u' = g` at one end.

    For a system of ``m`` unknowns, ``value`` and ``slope`` are ``(m, m)`` matrices and
    ``rhs`` has length ``m`` (one condition per unknown at each end).
    """

    value: FloatArray
    slope: FloatArray
    rhs: FloatArray


def solve_linear_bvp(
    mesh: PiecewiseChebyshev,
    second: Sequence[Sequence[ArrayLike]],
    first: Sequence[Sequence[ArrayLike]],
    zeroth: Sequence[Sequence[ArrayLike]],
    forcing: Sequence[ArrayLike],
    left: BoundaryCondition,
    right: BoundaryCondition,
) -> FloatArray:
    r"""Solve the linear system of second-order ODEs on a panel chain by collocation.

    .. math::

        \sum_{j} \big( a_{ij}(y) u_j'' + b_{ij}(y) u_j' + c_{ij}(y) u_j \big) = f_i(y),
        \qquad i = 1, \dots, m,

    with ``m`` conditions at each end (:class:`BoundaryCondition`). Equation ``i`` is
    collocated at the interior points of every panel; at each joint the value and the
    first derivative of every unknown are continuous. Rows are scaled by the panel
    half-widths so that all rows are of order one before the dense LU solve.

    Parameters
    ----------
    mesh : PiecewiseChebyshev
        The panels.
    second, first, zeroth : ``m x m`` nested sequences
        Coefficients :math:`a_{ij}, b_{ij}, c_{ij}`: scalars or arrays of shape
        ``(panels, n + 1)`` (values at ``mesh.points``).
    forcing : length-``m`` sequence
        :math:`f_i`, scalars or arrays like the coefficients.
    left, right : BoundaryCondition
        Conditions at ``breaks[0]`` and ``breaks[-1]``.

    Returns
    -------
    numpy.ndarray
        Shape ``(m, panels, n + 1)``: the unknowns at ``mesh.points``.
    """
    m = len(forcing)
    P, N = mesh.panels, mesh.n + 1
    size = m * P * N
    shape = (P, N)

    def field_of(c: ArrayLike) -> FloatArray:
        return np.broadcast_to(np.asarray(c, dtype=float), shape)

    M = np.zeros((size, size))
    rhs = np.zeros(size)

    def col(j: int, p: int) -> slice:
        start = (j * P + p) * N
        return slice(start, start + N)

    h = mesh.half_widths
    eye = np.eye(N)
    for i in range(m):
        f_i = field_of(forcing[i])
        for p in range(P):
            rows = slice((i * P + p) * N, (i * P + p + 1) * N)
            block_rhs = f_i[p] * h[p] ** 2
            for j in range(m):
                a = field_of(second[i][j])[p]
                b = field_of(first[i][j])[p]
                c = field_of(zeroth[i][j])[p]
                if not (np.any(a) or np.any(b) or np.any(c)):
                    continue
                block = a[:, None] * mesh.D2[p] + b[:, None] * mesh.D1[p] + c[:, None] * eye
                M[rows, col(j, p)] = block * h[p] ** 2
            rhs[rows] = block_rhs
            # Overwrite the end-point rows with joint / boundary conditions.
            r0 = (i * P + p) * N
            r1 = r0 + N - 1
            M[r0, :] = 0.0
            M[r1, :] = 0.0
            rhs[r0] = rhs[r1] = 0.0
            if p == 0:
                for j in range(m):
                    M[r0, col(j, 0)] += left.value[i][j] * eye[0]
                    M[r0, col(j, 0)] += left.slope[i][j] * mesh.D1[0][0]
                rhs[r0] = left.rhs[i]
            else:
                # derivative continuity with the previous panel, scaled by the half-widths
                M[r0, col(i, p - 1)] = mesh.D1[p - 1][-1] * h[p - 1]
                M[r0, col(i, p)] -= mesh.D1[p][0] * h[p - 1]
            if p == P - 1:
                for j in range(m):
                    M[r1, col(j, p)] += right.value[i][j] * eye[-1]
                    M[r1, col(j, p)] += right.slope[i][j] * mesh.D1[p][-1]
                rhs[r1] = right.rhs[i]
            else:
                # value continuity with the next panel
                M[r1, col(i, p)] = eye[-1]
                M[r1, col(i, p + 1)] = -eye[0]
    with single_blas_thread():
        sol: FloatArray = np.linalg.solve(M, rhs).astype(np.float64)
    return sol.reshape(m, P, N)
