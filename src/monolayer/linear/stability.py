"""Short- and long-time growth rates, most-amplified wavenumbers and their maps (Sec. 4).

* :math:`\\omega_S(k)`: the initial plateau of :math:`\\omega_{inst}`, i.e. the growth rate
  on the initial front, :math:`\\omega(k, L_0(0))`.
* :math:`\\omega_L(k)`: the large-time plateau of :math:`\\omega_{inst}(t)`, detected with the
  paper's criterion :math:`|d\\omega_{inst}/dt| < 10^{-2}`; NaN (with the reason) where the
  front blows up, retracts or :math:`\\omega_{inst}` has not settled by ``t_max``.
* :math:`(k_{S,m}, \\omega_{S,m})`: maximum of :math:`\\omega_S(k)` over :math:`k`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from monolayer.linear.amplitude import perturbation_amplitude
from monolayer.linear.exact import growth_rate
from monolayer.parameters import Parameters

__all__ = ["LinearStability", "MostUnstable", "LongTimeRate", "most_unstable_map"]

_GOLDEN = (np.sqrt(5.0) - 1.0) / 2.0


@dataclass(frozen=True)
class MostUnstable:
    """Maximum of the short-time growth rate: ``k`` (:math:`k_{S,m}`), ``omega``
    (:math:`\\omega_{S,m}`). ``at_boundary`` is True when the maximum sits at the smallest
    wavenumber searched (the curve decreases monotonically: :math:`k_{S,m} \\to 0`) or at
    the largest (widen ``k_range``)."""

    k: float
    omega: float
    at_boundary: bool = False

    def __iter__(self):
        return iter((self.k, self.omega))


@dataclass(frozen=True)
class LongTimeRate:
    """Large-time plateau :math:`\\omega_L(k)` with the time the plateau starts and, where
    there is none, the reason (``omega`` is then NaN)."""

    k: NDArray
    omega: NDArray
    t_plateau: NDArray
    reason: list[str]


def _maximise_log_k(
    params_arrays: tuple, k_lo: float, k_hi: float, n_grid: int, n_iter: int, L0: float
) -> tuple[NDArray, NDArray, NDArray]:
    """Vectorised maximisation of omega(k, L0) over log k for many parameter points.

    Coarse log-spaced grid, then golden-section search in the bracket around the best grid
    point. Returns (k_max, omega_max, at_boundary).
    """
    Lambda, beta, alpha, Ca = (np.asarray(a, dtype=float).ravel() for a in params_arrays)
    npts = Lambda.size
    logk = np.linspace(np.log(k_lo), np.log(k_hi), n_grid)
    grid = growth_rate(
        np.exp(logk)[None, :], L0, Lambda[:, None], beta[:, None], alpha[:, None], Ca[:, None]
    )
    i = np.argmax(grid, axis=1)
    at_boundary = (i == 0) | (i == n_grid - 1)
    lo = logk[np.clip(i - 1, 0, n_grid - 1)]
    hi = logk[np.clip(i + 1, 0, n_grid - 1)]

    def f(x: NDArray) -> NDArray:
        return growth_rate(np.exp(x), L0, Lambda, beta, alpha, Ca)

    # Golden-section search (maximisation) on [lo, hi], all points at once.
    c = hi - _GOLDEN * (hi - lo)
    d = lo + _GOLDEN * (hi - lo)
    fc, fd = f(c), f(d)
    for _ in range(n_iter):
        left = fc > fd  # maximum in [lo, d]
        hi = np.where(left, d, hi)
        lo = np.where(left, lo, c)
        c_new = hi - _GOLDEN * (hi - lo)
        d_new = lo + _GOLDEN * (hi - lo)
        # Reuse one interior point per step, as golden section allows.
        c, d = np.where(left, c_new, d), np.where(left, c, d_new)
        f_reuse = np.where(left, fc, fd)
        f_new = f(np.where(left, c, d))
        fc, fd = np.where(left, f_new, f_reuse), np.where(left, f_reuse, f_new)
    x = 0.5 * (lo + hi)
    k_max = np.exp(x)
    omega_max = f(x)
    best_grid = grid[np.arange(npts), i]
    worse = best_grid > omega_max  # a grid point at the boundary beat the interior search
    k_max = np.where(worse, np.exp(logk[i]), k_max)
    omega_max = np.where(worse, best_grid, omega_max)
    return k_max, omega_max, at_boundary


class LinearStability:
    """Time-dependent linear stability of the flat front for one parameter set.

    Parameters
    ----------
    params : Parameters
        Dimensionless parameters (``Ca`` included).
    L0_initial : float
        Initial half-width (1 in the paper's scaling).

    Examples
    --------
    >>> from monolayer import Parameters
    >>> ls = LinearStability(Parameters(0.0, 0.0, 0.0))
    >>> round(ls.most_unstable().k, 2)
    1.47
    """

    def __init__(self, params: Parameters, L0_initial: float = 1.0) -> None:
        if not isinstance(params, Parameters):
            raise ValueError("LinearStability needs a monolayer.Parameters instance")
        if not (np.isfinite(L0_initial) and L0_initial > 0):
            raise ValueError("L0_initial must be a finite number > 0")
        self.params = params
        self.L0_initial = float(L0_initial)

    def __repr__(self) -> str:
        return f"LinearStability({self.params}, L0_initial={self.L0_initial:g})"

    def _args(self) -> tuple[float, float, float, float]:
        p = self.params
        return p.Lambda, p.beta, p.alpha, p.Ca

    def growth_rate(self, k: ArrayLike, L0: ArrayLike | None = None) -> NDArray:
        """:math:`\\omega(k, L_0)` (default :math:`L_0` = initial half-width)."""
        L0 = self.L0_initial if L0 is None else L0
        return growth_rate(k, L0, *self._args())

    def short_time_rate(self, k: ArrayLike) -> NDArray:
        """:math:`\\omega_S(k) = \\omega(k, L_0(0))`, the initial plateau of
        :math:`\\omega_{inst}`."""
        return growth_rate(k, self.L0_initial, *self._args())

    def amplitude(self, k: ArrayLike, t: ArrayLike):
        """:func:`monolayer.perturbation_amplitude` for these parameters."""
        return perturbation_amplitude(k, t, *self._args(), L0_initial=self.L0_initial)

    def long_time_rate(
        self, k: ArrayLike, t_max: float = 100.0, n_t: int = 2001, tol: float = 1e-2
    ) -> LongTimeRate:
        """Large-time plateau :math:`\\omega_L(k)` of :math:`\\omega_{inst}(t)`.

        :math:`\\omega_{inst}(t) = \\omega(k, L_0(t))` is sampled on ``[0, t_max]`` (or until
        the base flow's terminal event). The plateau is the final stretch over which
        :math:`|d\\omega_{inst}/dt| < ` ``tol`` (the paper's :math:`10^{-2}`); its value at the
        last time is :math:`\\omega_L`. NaN with a reason where the integration ended at a
        singularity (blow-up), at retraction, or where the criterion fails at the end.
        """
        k = np.atleast_1d(np.asarray(k, dtype=float))
        t = np.linspace(0.0, t_max, n_t)
        res = self.amplitude(k, t)
        ok = np.isfinite(res.L0)
        omega = np.full(k.size, np.nan)
        t_plateau = np.full(k.size, np.nan)
        reasons = [""] * k.size
        if res.status in ("blow-up", "retracted"):
            why = f"no long-time plateau: {res.message}"
            return LongTimeRate(k, omega, t_plateau, [why] * k.size)
        tt = t[ok]
        w = res.omega_inst[ok]
        dw = np.gradient(w, tt, axis=0)
        for j in range(k.size):
            flat = np.abs(dw[:, j]) < tol
            if not flat[-1]:
                reasons[j] = (
                    f"no plateau by t = {tt[-1]:g}: |d omega_inst/dt| = "
                    f"{abs(dw[-1, j]):.3g} >= {tol:g}"
                )
                continue
            start = len(flat) - np.argmin(flat[::-1]) if not flat.all() else 0
            omega[j] = w[-1, j]
            t_plateau[j] = tt[min(start, len(tt) - 1)]
        return LongTimeRate(k, omega, t_plateau, reasons)

    def most_unstable(self, k_range: tuple[float, float] = (1e-3, 1e3)) -> MostUnstable:
        """:math:`(k_{S,m}, \\omega_{S,m})`: maximum of :math:`\\omega_S(k)` on ``k_range``."""
        km, wm, edge = _maximise_log_k(
            tuple(np.array([v]) for v in self._args()),
            k_range[0],
            k_range[1],
            121,
            60,
            self.L0_initial,
        )
        return MostUnstable(float(km[0]), float(wm[0]), bool(edge[0]))

    def most_unstable_map(self, Lambda: ArrayLike, beta: ArrayLike, **kwargs):
        """:func:`most_unstable_map` over ``(Lambda, beta)`` at this ``alpha`` and ``Ca``."""
        return most_unstable_map(
            Lambda, beta, self.params.alpha, self.params.Ca, L0=self.L0_initial, **kwargs
        )

    def dispersion(self, k: ArrayLike, L0: ArrayLike | None = None):
        """``xarray.Dataset`` of :math:`\\omega(k, L_0)` with dimensions ``(k, L0)``."""
        from monolayer.io.netcdf import make_dataset

        k = np.atleast_1d(np.asarray(k, dtype=float))
        L0 = np.atleast_1d(np.asarray(self.L0_initial if L0 is None else L0, dtype=float))
        omega = growth_rate(k[:, None], L0[None, :], *self._args())
        return make_dataset(
            {"omega": (("k", "L0"), omega, {"long_name": "growth rate omega(k, L0)"})},
            coords={"k": k, "L0": L0},
            params=self.params,
        )


def most_unstable_map(
    Lambda: ArrayLike,
    beta: ArrayLike,
    alpha: float = 0.0,
    Ca: float = 0.0,
    *,
    L0: float = 1.0,
    k_range: tuple[float, float] = (1e-2, 30.0),
    n_grid: int = 41,
    n_iter: int = 40,
):
    """Map of :math:`k_{S,m}` and :math:`\\omega_{S,m}` over :math:`(\\Lambda, \\beta)`.

    Returns an ``xarray.Dataset`` with variables ``k_max``, ``omega_max`` and
    ``at_boundary`` on dimensions ``(Lambda, beta)`` (paper Figs. 3b,c and 8).
    The default ``k_range`` covers the maxima over the paper's ranges (k_S,m between about
    1.5 and 5); points whose maximum sits at either end of it are flagged in
    ``at_boundary``.
    """
    from monolayer.io.netcdf import make_dataset

    Lambda = np.atleast_1d(np.asarray(Lambda, dtype=float))
    beta = np.atleast_1d(np.asarray(beta, dtype=float))
    Parameters(float(Lambda.min()), float(beta.min()), alpha, Ca)  # validates ranges
    LL, BB = np.meshgrid(Lambda, beta, indexing="ij")
    km, wm, edge = _maximise_log_k(
        (LL, BB, np.full_like(LL, alpha), np.full_like(LL, Ca)),
        k_range[0],
        k_range[1],
        n_grid,
        n_iter,
        L0,
    )
    shape = LL.shape
    return make_dataset(
        {
            "k_max": (
                ("Lambda", "beta"),
                km.reshape(shape),
                {"long_name": "most amplified short-time wavenumber k_S,m"},
            ),
            "omega_max": (
                ("Lambda", "beta"),
                wm.reshape(shape),
                {"long_name": "maximum short-time growth rate omega_S,m"},
            ),
            "at_boundary": (
                ("Lambda", "beta"),
                edge.reshape(shape).astype(np.int8),
                {"long_name": "1 where the maximum is at the smallest k"},
            ),
        },
        coords={"Lambda": Lambda, "beta": beta},
        params={"alpha": alpha, "Ca": Ca, "L0": L0},
    )
