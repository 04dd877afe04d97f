"""Independent check of the amplitude integration (paper eq. L1_sol) from the Chebyshev
growth rate: along an expanding front dt = dL0/u0(L0), so

    t(L) = int_1^L dL'/u0(L'),    ln L1(t(L))/L1(0) = int_1^L omega(k, L')/u0(L') dL',

both evaluated here by Gauss-Legendre quadrature of collocation values (no ODE solver,
no closed form)."""

from __future__ import annotations

import numpy as np
import pytest

import monolayer
from monolayer.linear.chebyshev import edge_speed_chebyshev, growth_rate_chebyshev


def _quadrature(L_end, Lambda, beta, alpha, Ca, ks, n=32):
    x, w = np.polynomial.legendre.leggauss(n)
    L = 1.0 + (L_end - 1.0) * (x + 1.0) / 2.0
    w = w * (L_end - 1.0) / 2.0
    u0 = np.array([edge_speed_chebyshev(Li, Lambda, beta, alpha) for Li in L])
    t = float(w @ (1.0 / u0))
    logs = [
        float(
            w @ (np.array([growth_rate_chebyshev(k, Li, Lambda, beta, alpha, Ca) for Li in L]) / u0)
        )
        for k in ks
    ]
    return t, np.array(logs)


def test_parameter_free_front_time():
    """Lambda = beta = alpha = 0: L0 = 1/(1 - t/6), i.e. t(L) = 6 (1 - 1/L)."""
    t, _ = _quadrature(3.0, 0.0, 0.0, 0.0, 0.0, [])
    assert t == pytest.approx(4.0, rel=1e-13)


@pytest.mark.parametrize(
    "params",
    [(0.0, 0.0, 0.0, 0.0), (1.0, 0.1, 0.0, 0.0), (1.0, 1.0, -0.9, 0.01)],
    ids=["parameter-free", "friction", "contractility"],
)
def test_amplitude_matches_quadrature_of_chebyshev_growth_rate(params):
    amplitude = getattr(getattr(monolayer, "linear", None), "amplitude", None)
    if amplitude is None:
        pytest.skip("monolayer.linear.amplitude not available")
    ks = np.array([0.1, 1.0, 5.0])
    L_end = 2.5
    t, logs = _quadrature(L_end, *params, ks)
    res = amplitude.perturbation_amplitude(ks, [0.0, t], *params)
    # the integrator runs at rtol 1e-10; measured agreement 4e-11
    np.testing.assert_allclose(np.log(res.amplitude[-1]), logs, rtol=5e-10)
