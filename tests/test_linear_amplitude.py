"""L1(t) along the moving front, growth-rate plateaus, maps, and dataset round trips."""

import numpy as np
import pytest
from scipy.integrate import quad

from monolayer import Parameters, growth_rate
from monolayer.io.netcdf import load_dataset, save_dataset
from monolayer.linear.amplitude import perturbation_amplitude
from monolayer.linear.stability import LinearStability, most_unstable_map


def test_amplitude_matches_quadrature_of_growth_rate():
    """Lambda = beta = alpha = 0: L0 = 1/(1 - t/6) exactly, so ln L1 = int omega dt."""
    k = np.array([0.05, 0.5, 1.5, 5.0])
    t = np.array([0.0, 1.0, 3.0, 5.0])
    res = perturbation_amplitude(k, t, 0.0, 0.0, 0.0)
    for j, kj in enumerate(k):
        for i, ti in enumerate(t):
            val, _ = quad(
                lambda s, kj=kj: float(growth_rate(kj, 1 / (1 - s / 6), 0, 0, 0)),
                0,
                ti,
                epsabs=1e-13,
                epsrel=1e-12,
            )
            assert res.amplitude[i, j] == pytest.approx(np.exp(val), rel=1e-8)
    np.testing.assert_allclose(res.L0, 1 / (1 - t / 6), rtol=1e-9)
    np.testing.assert_allclose(res.omega_inst, growth_rate(k[None], res.L0[:, None], 0, 0, 0))


def test_amplitude_stops_at_blow_up():
    res = perturbation_amplitude([0.1, 1.0], [1.0, 5.99, 6.5], 0.0, 0.0, 0.0)
    assert res.status == "blow-up" and res.event == "blow-up"
    assert np.all(np.isfinite(res.amplitude[:2])) and np.all(np.isnan(res.amplitude[2]))
    # Longer waves outgrow shorter ones near the singularity (paper Fig. 1c).
    assert res.amplitude[1, 0] > res.amplitude[1, 1]


def test_retracting_front_stabilises():
    """Below alpha_c the front retracts and the perturbation eventually decays (Fig. 5d)."""
    res = perturbation_amplitude([0.1], np.linspace(0, 60, 61), 1.0, 1.0, -1.0)
    amp = res.amplitude[:, 0]
    assert amp[1] > 1.0  # initial growth
    assert amp[-1] < np.nanmax(amp)  # later decay
    assert np.all(np.diff(res.L0) < 0)


def test_short_time_rate_and_most_unstable():
    ls = LinearStability(Parameters(0.0, 0.0, 0.0))
    np.testing.assert_allclose(ls.short_time_rate([0.5, 2.0]), growth_rate([0.5, 2.0], 1, 0, 0, 0))
    mu = ls.most_unstable()
    assert mu.k == pytest.approx(1.48, abs=0.01) and not mu.at_boundary
    grid = np.linspace(mu.k * 0.99, mu.k * 1.01, 201)
    assert mu.omega >= growth_rate(grid, 1.0, 0, 0, 0).max() - 1e-14
    # Friction shifts the maximum to larger k (paper, Sec. 4.3); Lambda does too (Fig. 3c).
    assert LinearStability(Parameters(0.0, 1.0, 0.0)).most_unstable().k > mu.k
    assert LinearStability(Parameters(8.0, 0.0, 0.0)).most_unstable().k > mu.k


def test_long_time_rate_plateau_and_reasons():
    lt = LinearStability(Parameters(1.0, 0.1, 0.0)).long_time_rate([0.1, 1.0, 10.0])
    assert np.all(np.isfinite(lt.omega)) and lt.reason == ["", "", ""]
    # Short waves: omega_inst barely changes, so omega_L ~ omega_S (paper: k >~ 5-10).
    ws = LinearStability(Parameters(1.0, 0.1, 0.0)).short_time_rate(10.0)
    assert lt.omega[2] == pytest.approx(float(ws), rel=0.2)
    blown = LinearStability(Parameters(0.0, 0.0, 0.0)).long_time_rate([1.0])
    assert np.isnan(blown.omega[0]) and "blow-up" in blown.reason[0]


def test_map_matches_pointwise_maximum():
    Lambda = np.array([0.0, 1.0, 8.0])
    beta = np.array([0.0, 0.5, 3.2])
    ds = most_unstable_map(Lambda, beta, alpha=-1.0)
    assert ds.k_max.dims == ("Lambda", "beta")
    for i, lam in enumerate(Lambda):
        for j, b in enumerate(beta):
            mu = LinearStability(Parameters(lam, b, -1.0)).most_unstable()
            assert float(ds.k_max[i, j]) == pytest.approx(mu.k, rel=1e-5)
            assert float(ds.omega_max[i, j]) == pytest.approx(mu.omega, rel=1e-10, abs=1e-12)


def test_datasets_round_trip_netcdf(tmp_path):
    res = perturbation_amplitude([0.1, 1.0], np.linspace(0, 2, 5), 1.0, 0.1, -0.5, 0.01)
    ds = res.to_dataset()
    assert ds.attrs["Lambda"] == 1.0 and ds.attrs["Ca"] == 0.01 and "monolayer_version" in ds.attrs
    back = load_dataset(save_dataset(ds, tmp_path / "amp.nc"))
    assert back.identical(ds)
    disp = LinearStability(Parameters(1.0, 0.1, 0.0)).dispersion(np.logspace(-2, 1, 5), [1.0, 2.0])
    assert load_dataset(save_dataset(disp, tmp_path / "d.nc")).identical(disp)
    m = most_unstable_map([1.0, 2.0], [0.1, 0.2])
    assert load_dataset(save_dataset(m, tmp_path / "m.nc")).identical(m)
