r"""Growth rate from a direct 2D solve on a slightly perturbed domain (no linearisation).

The independent check of the linearised system behind :mod:`monolayer.linear.exact` and
:mod:`monolayer.linear.chebyshev`: the full problem of the paper (Sec. 2, eqs. pol, mom,
stress, bc_symmetry) is solved *as it stands* on the frozen domain

.. math::

    0 < x < \pi/k, \qquad 0 < y < h(x) = L_0 + \varepsilon \cos kx,

.. math::

    \nabla^2 \mathbf p = \Lambda^2 \mathbf p, \qquad
    \nabla\cdot\boldsymbol\sigma - \beta \mathbf u + \mathbf p = 0, \qquad
    \boldsymbol\sigma = \nabla\mathbf u + (\nabla\mathbf u)^{\mathsf T}
    - \alpha\,\mathbf p\mathbf p,

    y = 0:\ p_y = \partial_y p_x = u_y = \partial_y u_x = 0, \qquad
    y = h:\ \mathbf p = \mathbf n, \quad
    \boldsymbol\sigma\cdot\mathbf n = -\mathrm{Ca}\,\kappa\,\mathbf n,

with :math:`\mathbf n = (-h', 1)/\sqrt{1 + h'^2}`,
:math:`\kappa = -h''/(1 + h'^2)^{3/2}` and mirror symmetry at :math:`x = 0, \pi/k`
(:math:`p_x, u_x` sine series, :math:`p_y, u_y` cosine series). The edge moves with the
kinematic condition :math:`\partial_t h = u_y - u_x h'` at :math:`y = h`; its
:math:`\cos kx` Fourier coefficient :math:`c_1` is :math:`\dot\varepsilon`, so

.. math::

    \omega_{2D} = c_1 / \varepsilon = \omega(k; L_0) + O(\varepsilon^2)

(:math:`c_1` is odd in :math:`\varepsilon`: the domain for :math:`-\varepsilon` is the
one for :math:`\varepsilon` shifted by half a period), and the mean :math:`c_0` is the
flat-front edge speed :math:`u_0(L_0) + O(\varepsilon^2)`.

Discretisation: :class:`~monolayer.numerics.mapped2d.MappedStrip` (Fourier in
:math:`x`, Chebyshev in :math:`\eta = y/h`), collocation, one dense solve for each of
:math:`p_x`, :math:`p_y` and the coupled :math:`(u_x, u_y)`. The active-stress forcing
:math:`\alpha \nabla\cdot(\mathbf p\mathbf p)` is formed by differentiating the computed
products.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from monolayer.numerics.mapped2d import MappedStrip, Parity
from monolayer.numerics.threads import single_blas_thread

__all__ = ["Direct2DResult", "GrowthRate2D", "solve_direct2d", "growth_rate_2d"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Direct2DResult:
    """Outcome of :func:`solve_direct2d`.

    Attributes
    ----------
    omega : float
        :math:`c_1/\\varepsilon`, the growth rate of the edge amplitude.
    edge_speed : float
        :math:`c_0`, the mean edge speed (the flat-front speed up to
        :math:`O(\\varepsilon^2)`).
    harmonic_decay : float
        :math:`\\max_{j \\ge N/2} |c_j| / |c_1|`, a resolution measure in :math:`x`.
    """

    k: float
    L0: float
    Lambda: float
    beta: float
    alpha: float
    Ca: float
    eps: float
    nx: int
    ny: int
    omega: float
    edge_speed: float
    harmonic_decay: float
    grid: MappedStrip = field(repr=False)
    p: tuple[FloatArray, FloatArray] = field(repr=False)
    u: tuple[FloatArray, FloatArray] = field(repr=False)
    edge_velocity: FloatArray = field(repr=False)


def _solve_rows(M: FloatArray, rhs: FloatArray) -> FloatArray:
    return np.asarray(np.linalg.solve(M, rhs), dtype=np.float64)


def solve_direct2d(
    k: float,
    L0: float,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
    eps: float = 1e-4,
    nx: int = 8,
    ny: int = 24,
) -> Direct2DResult:
    r"""Solve the full 2D problem (module docstring) on :math:`y < L_0 + \varepsilon\cos kx`.

    Parameters
    ----------
    k : float
        Wavenumber, ``> 0``; the strip is :math:`0 < x < \pi/k`.
    L0 : float
        Mean half-width, ``> 0``.
    Lambda, beta, alpha, Ca : float
        Dimensionless groups (paper Table 1).
    eps : float
        Edge amplitude :math:`\varepsilon` (the harmonics decay like
        :math:`\varepsilon^j`, so a few Fourier modes suffice for small ``eps``).
    nx, ny : int
        Fourier resolution :math:`N` and Chebyshev degree :math:`n`.

    Returns
    -------
    Direct2DResult
    """
    with single_blas_thread():
        return _solve_direct2d(k, L0, Lambda, beta, alpha, Ca, eps, nx, ny)


def _solve_direct2d(
    k: float,
    L0: float,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
    eps: float = 1e-4,
    nx: int = 8,
    ny: int = 24,
) -> Direct2DResult:
    """Body of :func:`solve_direct2d` (called with one BLAS thread)."""
    if not (k > 0 and L0 > 0 and math.isfinite(k) and math.isfinite(L0)):
        raise ValueError("k and L0 must be positive and finite")
    if not (0 < abs(eps) < L0):
        raise ValueError("need 0 < |eps| < L0")

    def h(x: FloatArray, order: int) -> FloatArray:
        c, s = np.cos(k * x), np.sin(k * x)
        return (L0 + eps * c, -eps * k * s, -eps * k**2 * c)[order]

    g = MappedStrip(k, h, nx, ny)
    hp = g.grid("hp")
    hpp = g.grid("hpp")
    root = np.sqrt(1.0 + hp**2)
    nx_, ny_ = -hp / root, 1.0 / root
    kappa = -hpp / root**3
    Dy = g.d_y()
    F = g.size

    # ---- polarity: two scalar Helmholtz problems ----------------------------------------
    def helmholtz(parity: Parity, bottom_neumann: bool, top_value: FloatArray) -> FloatArray:
        unk = g.index(parity, "all")
        L = g.laplacian(parity) - Lambda**2 * np.eye(F)
        M = L[np.ix_(g.index(parity, "interior"), unk)]
        bottom = Dy if bottom_neumann else np.eye(F)
        rows = [
            M,
            bottom[np.ix_(g.index(parity, "bottom"), unk)],
            np.eye(F)[np.ix_(g.index(parity, "top"), unk)],
        ]
        rhs = np.concatenate(
            [
                np.zeros(M.shape[0]),
                np.zeros(len(g.index(parity, "bottom"))),
                top_value[g.index(parity, "top")],
            ]
        )
        sol = np.zeros(F)
        sol[unk] = _solve_rows(np.vstack(rows), rhs)
        return sol

    px = helmholtz("odd", True, nx_)
    py = helmholtz("even", False, ny_)

    # ---- velocity: coupled (u_x odd, u_y even) ------------------------------------------
    Dxo, Dxe = g.d_x("odd"), g.d_x("even")
    I = np.eye(F)
    # x-momentum (odd):  2 u_x,xx + u_x,yy + u_y,xy - beta u_x = alpha div(pp)_x - p_x
    Kxx = 2.0 * Dxe @ Dxo + Dy @ Dy - beta * I
    Kxy = Dxe @ Dy
    # y-momentum (even): u_y,xx + 2 u_y,yy + u_x,yx - beta u_y = alpha div(pp)_y - p_y
    Kyx = Dy @ Dxo
    Kyy = Dxo @ Dxe + 2.0 * Dy @ Dy - beta * I
    fx = alpha * (Dxe @ (px * px) + Dy @ (px * py)) - px
    fy = alpha * (Dxo @ (px * py) + Dy @ (py * py)) - py
    # edge stress: sigma . n = -Ca kappa n
    # sigma_xx = 2 u_x,x - a px^2 ; sigma_xy = u_x,y + u_y,x - a px py ; sigma_yy = 2 u_y,y - a py^2
    Sx_ux = nx_[:, None] * 2.0 * Dxo + ny_[:, None] * Dy
    Sx_uy = ny_[:, None] * Dxe
    Sx_rhs = -Ca * kappa * nx_ + alpha * (nx_ * px * px + ny_ * px * py)
    Sy_ux = nx_[:, None] * Dy
    Sy_uy = nx_[:, None] * Dxe + ny_[:, None] * 2.0 * Dy
    Sy_rhs = -Ca * kappa * ny_ + alpha * (nx_ * px * py + ny_ * py * py)

    ox, ey = g.index("odd", "all"), g.index("even", "all")
    oi, ot, ob = g.index("odd", "interior"), g.index("odd", "top"), g.index("odd", "bottom")
    ei, et, eb = g.index("even", "interior"), g.index("even", "top"), g.index("even", "bottom")
    blocks = [
        (Kxx[np.ix_(oi, ox)], Kxy[np.ix_(oi, ey)], fx[oi]),
        (Sx_ux[np.ix_(ot, ox)], Sx_uy[np.ix_(ot, ey)], Sx_rhs[ot]),
        (Dy[np.ix_(ob, ox)], np.zeros((len(ob), len(ey))), np.zeros(len(ob))),
        (Kyx[np.ix_(ei, ox)], Kyy[np.ix_(ei, ey)], fy[ei]),
        (Sy_ux[np.ix_(et, ox)], Sy_uy[np.ix_(et, ey)], Sy_rhs[et]),
        (np.zeros((len(eb), len(ox))), I[np.ix_(eb, ey)], np.zeros(len(eb))),
    ]
    M = np.vstack([np.hstack([a, b]) for a, b, _ in blocks])
    rhs = np.concatenate([r for _, _, r in blocks])
    sol = _solve_rows(M, rhs)
    ux = np.zeros(F)
    uy = np.zeros(F)
    ux[ox] = sol[: len(ox)]
    uy[ey] = sol[len(ox) :]

    # ---- kinematics: d h / dt = u_y - u_x h' on the edge ------------------------------
    top = g.index("even", "top")
    V = uy[top] - ux[top] * hp[top]
    c = g.cosine_coefficients(V)
    decay = float(np.max(np.abs(c[max(2, nx // 2) :])) / abs(c[1])) if c[1] != 0 else math.inf
    return Direct2DResult(
        k,
        L0,
        Lambda,
        beta,
        alpha,
        Ca,
        eps,
        nx,
        ny,
        omega=float(c[1] / eps),
        edge_speed=float(c[0]),
        harmonic_decay=decay,
        grid=g,
        p=(px, py),
        u=(ux, uy),
        edge_velocity=V,
    )


@dataclass(frozen=True)
class GrowthRate2D:
    r"""Growth rate from direct 2D solves, Richardson-extrapolated in :math:`\varepsilon`.

    Attributes
    ----------
    omega : float
        :math:`(4\omega_{2D}(\varepsilon) - \omega_{2D}(2\varepsilon))/3`, error
        :math:`O(\varepsilon^4)` (or :math:`\omega_{2D}(\varepsilon)` itself, error
        :math:`O(\varepsilon^2)`, when not extrapolated).
    edge_speed : float
        Extrapolated mean edge speed (the flat-front speed :math:`u_0(L_0)`).
    omega_eps, omega_2eps : float
        The raw :math:`c_1/\varepsilon` at :math:`\varepsilon` and :math:`2\varepsilon`
        (``nan`` for the latter when not extrapolated).
    """

    omega: float
    edge_speed: float
    omega_eps: float
    omega_2eps: float
    eps: float
    nx: int
    ny: int
    harmonic_decay: float


def growth_rate_2d(
    k: float,
    L0: float,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
    eps: float | None = None,
    nx: int = 8,
    ny: int = 24,
    richardson: bool = True,
) -> GrowthRate2D:
    r"""Growth rate :math:`\omega(k; L_0)` and flat edge speed from direct 2D solves.

    :func:`solve_direct2d` at :math:`\varepsilon` (and, with ``richardson``, at
    :math:`2\varepsilon`, cancelling the :math:`O(\varepsilon^2)` term: :math:`c_1` is odd
    in :math:`\varepsilon`, so :math:`c_1/\varepsilon` has an even expansion). Rounding
    in the solve contributes about :math:`10^{-11}/\varepsilon` absolute, so a moderate
    :math:`\varepsilon` with extrapolation beats a tiny one. The expansion parameter is
    :math:`\varepsilon` over the shortest length of the problem, hence the default
    :math:`\varepsilon = 10^{-2} \min(L_0, 1/k, 1/\Lambda)` (remainder
    :math:`O(10^{-8})`; measured worst 1e-7 of :math:`\max(|\omega|, |\alpha|/2)` over 60
    random points with :math:`kL_0 \le 5`, :math:`\Lambda L_0 \le 8`, median 4e-10).

    Parameters
    ----------
    k, L0, Lambda, beta, alpha, Ca : float
        As for :func:`solve_direct2d`.
    eps : float, optional
        Edge amplitude (default above).
    nx, ny : int
        Fourier resolution and Chebyshev degree.
    richardson : bool
        Extrapolate from :math:`\varepsilon, 2\varepsilon` (default) or not.

    Returns
    -------
    GrowthRate2D
    """
    if eps is None:
        eps = 1e-2 * min(L0, 1.0 / k, 1.0 / Lambda if Lambda > 0 else math.inf)
    r1 = solve_direct2d(k, L0, Lambda, beta, alpha, Ca, eps, nx, ny)
    if not richardson:
        return GrowthRate2D(
            r1.omega, r1.edge_speed, r1.omega, math.nan, eps, nx, ny, r1.harmonic_decay
        )
    r2 = solve_direct2d(k, L0, Lambda, beta, alpha, Ca, 2.0 * eps, nx, ny)
    return GrowthRate2D(
        omega=(4.0 * r1.omega - r2.omega) / 3.0,
        edge_speed=(4.0 * r1.edge_speed - r2.edge_speed) / 3.0,
        omega_eps=r1.omega,
        omega_2eps=r2.omega,
        eps=eps,
        nx=nx,
        ny=ny,
        harmonic_decay=max(r1.harmonic_decay, r2.harmonic_decay),
    )
