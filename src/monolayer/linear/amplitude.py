"""Perturbation amplitude along the moving front (paper eq. L1_sol).

The base state depends on time only through :math:`L_0(t)`, so each mode obeys

.. math::

    \\frac{dL_0}{dt} = u_0(L_0), \\qquad
    \\frac{d \\ln L_1}{dt} = \\omega(k, L_0(t)) \\equiv \\omega_{inst}(t),
    \\qquad L_1(t) = L_{1,0}\\exp\\Big(\\int_0^t \\omega\\,dt'\\Big).

Both are integrated together (all wavenumbers at once) with an adaptive 8th-order
Runge-Kutta method and dense output; the base flow's terminal events (finite-time blow-up,
retraction) end the integration cleanly and later times are NaN.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp

from monolayer.baseflow import edge_speed, front_position
from monolayer.linear.exact import growth_rate
from monolayer.parameters import Parameters

__all__ = ["AmplitudeResult", "perturbation_amplitude"]


@dataclass
class AmplitudeResult:
    """:math:`L_1(t)/L_1(0)` for each wavenumber, with the base-flow trajectory.

    Attributes
    ----------
    t : ndarray, shape (nt,)
    k : ndarray, shape (nk,)
    amplitude : ndarray, shape (nt, nk)
        :math:`L_1(t)/L_1(0)`; NaN after the integration ended at an event.
    omega_inst : ndarray, shape (nt, nk)
        Instantaneous rate :math:`d\\ln L_1/dt = \\omega(k, L_0(t))`.
    L0 : ndarray, shape (nt,)
        Base-flow half-width.
    status : str
        ``"completed"`` or the base-flow event (``"blow-up"``, ``"retracted"``,
        ``"max-width"``).
    t_end : float
    message : str
    params : Parameters
    """

    t: NDArray
    k: NDArray
    amplitude: NDArray
    omega_inst: NDArray
    L0: NDArray
    status: str
    t_end: float
    message: str
    params: Parameters
    sol: object = field(default=None, repr=False)

    @property
    def event(self) -> str | None:
        """Terminal event that ended the integration, or ``None``."""
        return None if self.status == "completed" else self.status

    def to_dataset(self):
        """``xarray.Dataset`` with dimensions ``(t, k)`` and self-describing attributes."""
        from monolayer.io.netcdf import make_dataset

        return make_dataset(
            {
                "amplitude": (
                    ("t", "k"),
                    self.amplitude,
                    {"long_name": "L1(t)/L1(0)", "units": "1"},
                ),
                "omega_inst": (
                    ("t", "k"),
                    self.omega_inst,
                    {"long_name": "instantaneous growth rate d ln L1/dt"},
                ),
                "L0": (("t",), self.L0, {"long_name": "base-flow half-width L0(t)"}),
            },
            coords={"t": self.t, "k": self.k},
            params=self.params,
            extra={"status": self.status, "t_end": self.t_end, "message": self.message},
        )


def perturbation_amplitude(
    k: ArrayLike,
    t: ArrayLike,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
    *,
    L0_initial: float = 1.0,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    L_max: float = 1e5,
    L_min: float = 1e-3,
) -> AmplitudeResult:
    """Amplitude ratio :math:`L_1(t)/L_1(0) = \\exp\\int_0^t \\omega(k, L_0(t'))\\,dt'`.

    Parameters
    ----------
    k : array_like
        Wavenumbers (> 0), scalar or 1-D.
    t : array_like
        Non-decreasing output times (>= 0).
    Lambda, beta, alpha, Ca : float
        Dimensionless parameters.
    L0_initial : float
        Initial half-width.
    rtol, atol : float
        Integrator tolerances on :math:`(\\ln L_0, \\ln L_1)`.
    L_max, L_min : float
        Base-flow event thresholds (see :func:`monolayer.front_position`).

    Returns
    -------
    AmplitudeResult
        Its ``amplitude`` has shape ``(len(t), len(k))``.
    """
    params = Parameters(Lambda, beta, alpha, Ca)
    k = np.atleast_1d(np.asarray(k, dtype=float))
    if k.ndim != 1 or np.any(~np.isfinite(k)) or np.any(k <= 0):
        raise ValueError("perturbation_amplitude: k must be finite, > 0 and at most 1-D")
    t = np.atleast_1d(np.asarray(t, dtype=float))
    if t.ndim != 1 or np.any(~np.isfinite(t)) or np.any(t < 0) or np.any(np.diff(t) < 0):
        raise ValueError("perturbation_amplitude: t must be finite, >= 0 and non-decreasing")

    # The base flow alone fixes the events; integrate it first (cheap) to know t_end.
    front = front_position(t, Lambda, beta, alpha, L0_initial, L_max=L_max, L_min=L_min)
    t_end = front.t_end
    nk = k.size

    def rhs(_t: float, state: NDArray) -> NDArray:
        L0 = np.exp(state[0])
        out = np.empty_like(state)
        out[0] = edge_speed(L0, Lambda, beta, alpha) / L0
        out[1:] = growth_rate(k, L0, Lambda, beta, alpha, Ca)
        return out

    amplitude = np.full((t.size, nk), np.nan)
    omega_inst = np.full((t.size, nk), np.nan)
    L0 = np.full(t.size, np.nan)
    ok = t <= t_end
    sol = None
    if t_end > 0:
        state0 = np.concatenate([[np.log(L0_initial)], np.zeros(nk)])
        sol = solve_ivp(
            rhs, (0.0, t_end), state0, method="DOP853", dense_output=True, rtol=rtol, atol=atol
        )
        if sol.status < 0:
            raise RuntimeError(f"perturbation_amplitude: integrator failed: {sol.message}")
        states = sol.sol(t[ok])
        L0[ok] = np.exp(states[0])
        amplitude[ok] = np.exp(states[1:]).T
    else:
        L0[ok] = L0_initial
        amplitude[ok] = 1.0
    if np.any(ok):
        omega_inst[ok] = growth_rate(k[None, :], L0[ok, None], Lambda, beta, alpha, Ca)
    return AmplitudeResult(
        t, k, amplitude, omega_inst, L0, front.status, t_end, front.message, params, sol=sol
    )
