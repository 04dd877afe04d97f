"""The key cross-check: the full 2D problem on the perturbed domain y < L0 + eps cos kx
(no linearisation) against the 1D linear system (Chebyshev) and the closed form."""

from __future__ import annotations

import numpy as np
import pytest

import monolayer
from monolayer.linear.chebyshev import edge_speed_chebyshev, growth_rate_chebyshev
from monolayer.linear.direct2d import growth_rate_2d, solve_direct2d

# (k, L0, Lambda, beta, alpha, Ca), Chebyshev degree in eta
CASES = {
    "parameter-free k=0.5": ((0.5, 1.0, 0.0, 0.0, 0.0, 0.0), 16),
    "parameter-free k=1.5": ((1.5, 1.0, 0.0, 0.0, 0.0, 0.0), 16),
    "parameter-free k=3": ((3.0, 1.0, 0.0, 0.0, 0.0, 0.0), 16),
    "friction": ((1.5, 1.0, 1.0, 0.5, 0.0, 0.0), 16),
    "contractility": ((1.5, 1.0, 1.0, 1.0, -0.9, 0.0), 16),
    "surface tension": ((2.0, 1.0, 0.0, 0.0, 0.0, 0.05), 16),
    "all terms": ((2.0, 1.0, 1.0, 1.0, -0.9, 0.05), 16),
    "strong contractility": ((4.0, 0.7, 2.0, 0.2, -2.0, 0.01), 24),
    "edge polarity": ((1.0, 2.0, 3.0, 1.3, -4.0, 0.02), 32),
    "paper Fig. 1b k=3": ((3.0, 1.0, 8.0, 1.5, -1.4, 0.0), 24),
    "paper Fig. 1b k=10": ((10.0, 1.0, 8.0, 1.5, -1.4, 0.01), 24),
}


@pytest.mark.parametrize("name", list(CASES))
def test_direct_2d_growth_rate_matches_linear_theory(name):
    """Richardson-extrapolated (eps = 1e-3, 2e-3) 2D growth rate equals the 1D linear
    system's omega to 1e-8 of max(|omega|, |alpha|/2) (omega = alpha/2 + B(L0) cancels
    |alpha|/2; the 2D rounding, ~1e-11/eps, is relative to the O(1 + |alpha|) fields)."""
    point, ny = CASES[name]
    res = growth_rate_2d(*point, eps=1e-3, nx=8, ny=ny)
    w_cheb = growth_rate_chebyshev(*point)
    tol = 1e-8 * max(abs(w_cheb), abs(point[4]) / 2)
    assert abs(res.omega - w_cheb) < tol
    # the flat part is the base-flow edge speed u0 = E0 + alpha E1, to the same 1e-8 as omega
    # (relative to the traction part E0: the two cancel near the critical contractility;
    # the remainder after extrapolation is O((k eps)^4), measured <= 1.2e-9 of E0 at k = 10)
    u0 = edge_speed_chebyshev(*point[1:5])
    E0 = edge_speed_chebyshev(*point[1:4], 0.0)
    assert abs(res.edge_speed - u0) < 1e-8 * max(abs(u0), abs(E0))
    assert res.harmonic_decay < 1e-4
    growth_rate = getattr(monolayer, "growth_rate", None)
    if growth_rate is None:
        pytest.skip("monolayer.growth_rate not available yet")
    assert abs(res.omega - float(growth_rate(*point))) < tol


def test_amplitude_error_is_second_order():
    """c1/eps - omega = O(eps^2): c1 is odd in eps (eps -> -eps is a half-period shift)."""
    point = CASES["all terms"][0]
    w = growth_rate_chebyshev(*point)
    eps = np.array([0.04, 0.02, 0.01, 0.005])
    err = [abs(solve_direct2d(*point, eps=e, nx=8, ny=16).omega - w) for e in eps]
    assert np.polyfit(np.log(eps), np.log(err), 1)[0] == pytest.approx(2.0, abs=0.05)
    # the shift symmetry itself
    up = solve_direct2d(*point, eps=0.01, nx=8, ny=16).omega
    down = solve_direct2d(*point, eps=-0.01, nx=8, ny=16).omega
    assert up == pytest.approx(down, rel=1e-9)


def test_chebyshev_convergence_in_eta():
    """At finite amplitude (eps = 0.05) the error in omega falls geometrically with n."""
    point = (3.0, 1.0, 2.0, 1.0, -2.0, 0.01)
    ref = solve_direct2d(*point, eps=0.05, nx=8, ny=40).omega
    ns = np.array([6, 8, 10, 12])
    err = np.array([abs(solve_direct2d(*point, eps=0.05, nx=8, ny=n).omega - ref) for n in ns])
    assert np.all(err[1:] / err[:-1] < 0.05)
    assert np.polyfit(ns, np.log10(err / abs(ref)), 1)[0] < -0.8


def test_fourier_convergence_in_x():
    """At a large amplitude (eps = 0.2 L0) the harmonics matter; error falls geometrically
    with the number of Fourier modes."""
    point = (3.0, 1.0, 2.0, 1.0, -2.0, 0.01)
    ref = solve_direct2d(*point, eps=0.2, nx=24, ny=32).omega
    ns = np.array([4, 6, 8, 10])
    err = np.array([abs(solve_direct2d(*point, eps=0.2, nx=n, ny=32).omega - ref) for n in ns])
    assert np.all(err[1:] / err[:-1] < 0.05)
    assert np.polyfit(ns, np.log10(err / abs(ref)), 1)[0] < -0.8


def test_direct_2d_random_points_in_parameter_box():
    """20 random points with k L0 <= 5, Lambda L0 <= 8, alpha in [-10, 0], Ca <= 0.05 at the
    default amplitude eps = 1e-2 min(L0, 1/k, 1/Lambda) (measured worst 1e-7)."""
    rng = np.random.default_rng(7)
    for _ in range(20):
        L0 = 10 ** rng.uniform(-1, np.log10(3))
        k = 10 ** rng.uniform(-3, np.log10(5 / L0))
        Lam = rng.choice([0.0, rng.uniform(0, min(8, 8 / L0))])
        point = (
            k,
            L0,
            Lam,
            rng.choice([0.0, rng.uniform(0, 3.2)]),
            rng.uniform(-10, 0),
            rng.choice([0.0, rng.uniform(0, 0.05)]),
        )
        w = growth_rate_chebyshev(*point)
        res = growth_rate_2d(*point, nx=8, ny=32)
        assert abs(res.omega - w) < 5e-7 * max(abs(w), abs(point[4]) / 2), point
