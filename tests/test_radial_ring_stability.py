"""Linear stability of a ring to azimuthal edge modes (docs/radial.md, Sec. 7): reciprocity
against collocation, m = 0 (Jacobian of the edge speeds), m = 1 (translation), the disc limit
R_in -> 0 and the strip limit of a thin ring far from the centre."""

import itertools
import warnings

import numpy as np
import pytest

import monolayer
from monolayer import radial
from monolayer.radial.ring_stability import _edge_velocities, ring_growth_matrix_reciprocity
from monolayer.radial.ring_stability_collocation import ring_growth_matrix_chebyshev

PARS = [(1.0, 1.0, -0.5, 0.0), (0.3, 0.1, 0.0, 0.02), (8.0, 2.0, -1.0, 0.01), (0.0, 0.5, -1.0, 0)]
RINGS = [(1.0, 3.0), (0.1, 2.0), (10.0, 12.0), (0.5, 50.0)]


def _scale(m, R_in, R_out, Lambda, beta, alpha, Ca):
    """|u0'| at both edges + the largest edge value of U, V: the size M is built from."""
    X = _edge_velocities(m, R_in, R_out, Lambda, beta, alpha, Ca)
    return abs(alpha) + Ca / R_in + np.max(np.abs(X))


def test_reciprocity_matches_collocation():
    worst = 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # tails of 1e-13..1e-12 at the finest degree
        for pars, (R_in, R_out), m in itertools.product(PARS, RINGS, [0, 1, 2, 5, 30]):
            a = ring_growth_matrix_reciprocity(m, R_in, R_out, *pars)
            b = ring_growth_matrix_chebyshev(m, R_in, R_out, *pars)
            worst = max(worst, np.max(np.abs(a - b)) / _scale(m, R_in, R_out, *pars))
    assert worst < 1e-8  # measured 1.1e-9


@pytest.mark.parametrize("pars", PARS[:3])
def test_m0_is_the_jacobian_of_the_edge_speeds(pars):
    R_in, R_out, h = 1.0, 3.0, 1e-3

    def speeds(a, b):
        inner, outer = radial.ring_speeds(a, b, *pars)
        return np.array([float(outer), float(inner)])

    J = np.column_stack(
        [
            (speeds(R_in, R_out + h) - speeds(R_in, R_out - h)) / (2 * h),
            (speeds(R_in + h, R_out) - speeds(R_in - h, R_out)) / (2 * h),
        ]
    )
    M = radial.ring_growth_matrix(0, R_in, R_out, *pars)
    assert np.max(np.abs(M - J)) < 1e-6 * np.max(np.abs(J))  # O(h^2) differences


@pytest.mark.parametrize("method", ["reciprocity", "chebyshev"])
@pytest.mark.parametrize("pars", PARS)
def test_m1_translation_is_neutral(pars, method):
    for R_in, R_out in RINGS[:3]:
        res = radial.ring_growth_rates(1, R_in, R_out, *pars, method=method)
        assert np.max(np.abs(res.matrix @ [1.0, 1.0])) < 1e-10  # measured <= 3e-13
        i = int(np.argmin(np.abs(res.omega)))
        assert abs(res.omega[i]) < 1e-10
        assert np.allclose(res.vectors[:, i], [2**-0.5, 2**-0.5], atol=1e-8)


def test_m1_at_zero_friction_is_refused():
    with pytest.raises(ValueError, match="singular"):
        radial.ring_growth_matrix(1, 1.0, 2.0, 1.0, 0.0, 0.0)


@pytest.mark.parametrize("m", [2, 5])
def test_small_hole_tends_to_the_disc(m):
    pars = (1.0, 1.0, -0.5, 0.0)
    disc = float(radial.growth_rate(m, 3.0, *pars))
    R_in = np.array([1e-1, 1e-2, 1e-3])
    diff = [abs(radial.ring_growth_matrix(m, r, 3.0, *pars)[0, 0] - disc) for r in R_in]
    slope = np.polyfit(np.log(R_in), np.log(diff), 1)[0]
    assert abs(slope - 1.0) < 0.05  # measured 0.99 (m = 2), O(R_in)


@pytest.mark.parametrize("pars", PARS[:2])
def test_thin_ring_far_out_tends_to_the_varicose_strip(pars):
    """Width W = 2 at R_c = 100..800, m = R_c (k = 1): the eigenvector (1, -1) is the strip's
    mirror-symmetric mode of half-width W/2."""
    strip = float(monolayer.growth_rate(1.0, 1.0, *pars))
    Rc = np.array([100.0, 200.0, 400.0, 800.0])
    diff = []
    for R in Rc:
        res = radial.ring_growth_rates(int(R), R - 1.0, R + 1.0, *pars)
        i = int(np.argmax(np.abs(res.vectors[0] - res.vectors[1])))
        assert res.vectors[0, i] * res.vectors[1, i] < 0
        diff.append(abs(res.omega[i] - strip) / abs(strip))
    assert diff[-1] < 2e-5  # measured 8.1e-6, 1.2e-5
    slope = np.polyfit(np.log(Rc), np.log(diff), 1)[0]
    assert abs(slope + 2.0) < 0.05  # O(1/R_c^2)


def test_vectorised_over_m_and_auto_falls_back():
    M = radial.ring_growth_matrix([0, 2, 3], 1.0, 2.0, 1.0, 1.0, -0.5)
    assert M.shape == (3, 2, 2)
    assert np.allclose(M[1], radial.ring_growth_matrix(2, 1.0, 2.0, 1.0, 1.0, -0.5))
    # beta = 0: only the collocation applies
    a = radial.ring_growth_matrix(2, 1.0, 2.0, 1.0, 0.0, -0.5)
    b = ring_growth_matrix_chebyshev(2, 1.0, 2.0, 1.0, 0.0, -0.5)
    assert np.allclose(a, b, rtol=0, atol=1e-13)
    with pytest.raises(ValueError):
        ring_growth_matrix_reciprocity(2, 1.0, 2.0, 1.0, 0.0, -0.5)
