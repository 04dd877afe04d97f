"""Closed-form growth rate: the paper's numbers, limits, resonance lines, surface tension."""

import numpy as np
import pytest

from monolayer import growth_rate


def test_paper_numbers_parameter_free_case():
    assert growth_rate(1e-3, 1.0, 0, 0, 0) == pytest.approx(1 / 3, rel=1e-5)
    k = np.linspace(1.0, 2.0, 2001)
    w = growth_rate(k, 1.0, 0, 0, 0)
    assert k[np.argmax(w)] == pytest.approx(1.48, abs=0.01)
    # omega ~ 1/k at large k (the constant is 9/8)
    kw = np.array([1e2, 1e3, 1e4]) * growth_rate(np.array([1e2, 1e3, 1e4]), 1.0, 0, 0, 0)
    assert np.all(np.abs(np.diff(kw)) < 1e-2) and kw[-1] == pytest.approx(9 / 8, rel=1e-3)


def test_long_wave_limit_is_base_flow_stretching():
    """As k -> 0 the mode is a uniform shift of the front: omega -> d u0(L0)/d L0."""
    from monolayer import edge_speed

    for Lambda, beta, alpha, L0 in [
        (1.0, 0.1, 0.0, 1.0),
        (8.0, 1.5, -1.4, 2.0),
        (1.0, 1.0, -0.9, 1.0),
    ]:
        h = 1e-5 * L0
        du = (edge_speed(L0 + h, Lambda, beta, alpha) - edge_speed(L0 - h, Lambda, beta, alpha)) / (
            2 * h
        )
        assert growth_rate(1e-4, L0, Lambda, beta, alpha) == pytest.approx(du, rel=1e-5)


RESONANT = [  # (Lambda, beta): beta = Lambda^2, 2 Lambda^2, beta = 0, Lambda = 0, both
    (1.0, 1.0),
    (1.0, 2.0),
    (2.0, 4.0),
    (1.0, 0.0),
    (0.0, 0.5),
    (0.0, 0.0),
    (3.0, 18.0),
]


@pytest.mark.parametrize("Lambda, beta", RESONANT)
def test_smooth_through_removable_singularities(Lambda, beta):
    """Finite on the singular set, and a smooth function of beta (and Lambda) across it."""
    k = np.array([1e-3, 0.3, 1.5, 20.0, 100.0])
    for L0, alpha, Ca in [(1.0, -0.9, 0.0), (5.0, 0.0, 0.03)]:
        h = 1e-6 * max(beta, 1.0)
        betas = np.array([max(beta - h, 0.0), beta, beta + h])
        if beta == 0.0:
            betas = np.array([0.0, h, 2 * h])
        w = growth_rate(k[None, :], L0, Lambda, betas[:, None], alpha, Ca)
        assert np.all(np.isfinite(w))
        second = w[2] - 2 * w[1] + w[0]
        assert np.all(np.abs(second) < 1e-9 * (1 + np.abs(w[1])))
        lams = np.array([Lambda, Lambda + 1e-6, Lambda + 2e-6])
        wl = growth_rate(k[None, :], L0, lams[:, None], beta, alpha, Ca)
        assert np.all(np.abs(wl[2] - 2 * wl[1] + wl[0]) < 1e-9 * (1 + np.abs(wl[1])))


def test_no_overflow_for_thin_layers():
    w = growth_rate(
        np.array([1e2, 1e2, 50.0]),
        20.0,
        np.array([8.0, 0.0, 8.0]),
        np.array([3.2, 0.0, 0.04]),
        -10.0,
        0.05,
    )
    assert np.all(np.isfinite(w))


def test_surface_tension_is_affine_and_stabilises_short_waves():
    k = np.array([0.5, 2.0, 10.0])
    Ca = np.array([0.0, 0.01, 0.02])
    w = growth_rate(k[None, :], 1.0, 1.0, 0.1, -0.5, Ca[:, None])
    np.testing.assert_allclose(w[2] - w[1], w[1] - w[0], rtol=1e-9, atol=1e-13)
    assert np.all(w[1] < w[0])
    drop = w[0] - w[1]
    assert drop[2] > drop[1] > drop[0]  # stronger at short wavelengths
    assert growth_rate(30.0, 1.0, 1.0, 0.1, -0.5, 0.05) < 0


def test_broadcasting():
    k = np.logspace(-2, 1, 7)
    L0 = np.array([0.5, 1.0, 2.0])
    w = growth_rate(k[:, None], L0[None, :], 1.0, 0.1, 0.0)
    assert w.shape == (7, 3)
    assert w[3, 1] == growth_rate(k[3], 1.0, 1.0, 0.1, 0.0)
    assert np.ndim(growth_rate(1.0, 1.0, 1.0, 0.1, 0.0)) == 0


@pytest.mark.parametrize(
    "bad",
    [
        dict(k=0.0),
        dict(k=-1.0),
        dict(L0=0.0),
        dict(Lambda=-1.0),
        dict(beta=-0.1),
        dict(Ca=-1.0),
        dict(k=np.nan),
    ],
)
def test_bad_input(bad):
    args = dict(k=1.0, L0=1.0, Lambda=1.0, beta=0.1, alpha=0.0, Ca=0.0)
    args.update(bad)
    with pytest.raises(ValueError, match=next(iter(bad))):
        growth_rate(**args)
