"""Edge spectrum and finger count of strip runs: exact modes, convergence, noise, the CLI."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from monolayer import Parameters
from monolayer.analysis.spectrum import (
    dominant_wavenumber,
    edge_envelope,
    edge_spectrum,
    finger_history,
    linear_most_amplified,
    mean_wavenumber,
    mode_growth_rates,
    outer_edge,
    spectrum_history,
)
from monolayer.cli import main
from monolayer.freeboundary.diagnostics import cosine_amplitude, finger_count
from monolayer.io.timeseries import timeseries_dataset
from monolayer.linear.stability import LinearStability

K = 0.4
W = math.pi / K
#: mode -> amplitude of the test edge h = sum a_m cos(m pi x / W)
MODES = {0: 1.0, 1: -0.05, 3: 0.02, 8: 1e-3, 13: 5e-4}


def height(x, modes=MODES):
    return sum(a * np.cos(m * np.pi * x / W) for m, a in modes.items())


def graded(n_points: int) -> np.ndarray:
    """``n_points`` abscissae of a smooth graded map of [0, 1] onto [0, W]."""
    s = np.linspace(0.0, 1.0, n_points)
    return W * (s + 0.15 * np.sin(2 * np.pi * s) / (2 * np.pi))


def p2_points(n_elements: int, modes=MODES) -> np.ndarray:
    """A graph sampled as a P2 edge: the vertices and the element midpoints (reference
    coordinate 1/2) of a graded map, so the midpoints sit off the element centres."""
    x = graded(2 * n_elements + 1)
    return np.column_stack([x, height(x, modes)])


def exact(n_modes: int, modes=MODES) -> np.ndarray:
    a = np.zeros(n_modes + 1)
    for m, c in modes.items():
        a[m] = c
    return a


def test_exact_cosines_recovered():
    k, a = edge_spectrum(p2_points(2000), W, n_modes=16)
    assert np.allclose(k, np.arange(17) * K, rtol=1e-14)
    assert np.max(np.abs(a - exact(16))) < 1e-10


def test_simpson_converges_at_fourth_order():
    n = np.array([32, 64, 128, 256])
    err = [np.max(np.abs(edge_spectrum(p2_points(i), W, 16)[1] - exact(16))) for i in n]
    slope = np.polyfit(np.log(1.0 / n), np.log(err), 1)[0]
    assert 3.8 < slope < 4.5, (err, slope)


def test_first_mode_is_minus_the_solver_cosine_amplitude():
    pts = p2_points(60)
    _, a = edge_spectrum(pts, W, 10)
    for m in range(1, 11):
        assert a[m] == pytest.approx(-cosine_amplitude(pts, m * K) / m, abs=1e-14)


def test_polyline_trapezoids_converge_at_second_order():
    n = np.array([200, 400, 800])
    err = []
    for i in n:
        x = graded(2 * i)  # an even count: read as a polyline
        err.append(np.max(np.abs(edge_spectrum(np.c_[x, height(x)], W, 16)[1] - exact(16))))
    slope = np.polyfit(np.log(1.0 / n), np.log(err), 1)[0]
    assert 1.9 < slope < 2.1, (err, slope)


def test_envelope_of_a_graph_is_the_graph():
    # the P2 arcs drawn with 8 chords each: a sag of (H/8)^2 |h''| / 8, 2e-7 at H = W/200
    errors = []
    for n in (200, 400):
        x, h = edge_envelope(p2_points(n), W)
        errors.append(np.max(np.abs(h - height(x))))
    assert errors[0] < 3e-7 and errors[0] / errors[1] > 3.5


# An overhang: the edge runs along g(x) = 1 + 0.1 cos(2 pi x / W) to x_b, folds back
# below itself to x_a and forward again 0.4 below g to the mirror x = W. Its envelope is g
# on [0, x_b] and g - 0.4 beyond: a_m(g) - 0.4 * a_m(indicator of (x_b, W]).
XA, XB = 2.5, 3.75


def _g(x):
    return 1.0 + 0.1 * np.cos(2 * np.pi * x / W)


def _segment(x0, x1, y, n):
    x = np.linspace(x0, x1, 2 * n + 1)
    return np.column_stack([x, y(x)])


def overhang(n: int) -> np.ndarray:
    parts = [
        _segment(0.0, XB, _g, n),
        np.column_stack([[XB, XB], _g(XB) - [0.1, 0.2]]),
        _segment(XB, XA, lambda x: _g(x) - 0.2, n // 2)[1:],
        np.column_stack([[XA, XA], _g(XA) - [0.3, 0.4]]),
        _segment(XA, W, lambda x: _g(x) - 0.4, n)[1:],
    ]
    return np.vstack(parts)


def envelope_modes(n_modes: int) -> np.ndarray:
    m = np.arange(1, n_modes + 1)
    a = np.zeros(n_modes + 1)
    a[0] = 1.0 - 0.4 * (W - XB) / W
    a[2] = 0.1
    a[1:] -= 0.4 * (-2.0 / (m * np.pi)) * np.sin(m * np.pi * XB / W)
    return a


def test_overhang_spectrum_is_that_of_the_envelope():
    pts = overhang(400)
    assert np.any(np.diff(pts[:, 0]) < 0) and len(pts) % 2 == 1
    errors = [
        np.max(np.abs(edge_spectrum(overhang(n), W, 12)[1] - envelope_modes(12))) for n in (10, 400)
    ]
    assert errors[1] < 2e-5 < errors[0]


def test_outer_edge_first_curve_and_incomplete_edges():
    edge = p2_points(20)
    hole = np.array([[3.0, 0.5], [3.1, 0.4], [3.0, 0.3], [2.9, 0.4]])
    packed = np.vstack([edge, [[np.nan, np.nan]], hole])
    np.testing.assert_array_equal(outer_edge(packed, W), edge)
    ends_inside = edge[: len(edge) // 2]
    assert outer_edge(ends_inside, W) is None


def test_a_sheet_split_at_its_midline_is_a_profile_with_gaps_at_height_zero():
    """Two pieces ending on y = 0: one P2 profile from x = 0 to W (odd length, the gap at
    height 0), whose spectrum is that of the height with the gap filled by zeros."""
    edge = p2_points(40, {0: 1.0, 2: 0.3})
    x, y = edge[:, 0], edge[:, 1]
    # each piece drops to y = 0 along one vertical P2 element (as the solver's pieces)
    left = np.vstack([edge[:31], [[x[30], 0.5 * y[30]], [x[30], 0.0]]])
    right = np.vstack([[[x[50], 0.0], [x[50], 0.5 * y[50]]], edge[50:]])
    packed = np.vstack([left, [[np.nan, np.nan]], right])
    profile = outer_edge(packed, W)
    assert len(profile) % 2 == 1 and profile[0, 0] == 0 and profile[-1, 0] == W
    gap = (profile[:, 0] > x[30]) & (profile[:, 0] < x[50])
    assert np.all(profile[gap, 1] == 0)
    # against the spectrum of the profile with the gap's heights set to zero on a fine grid
    fine = np.linspace(0, W, 20001)
    h = np.interp(fine, x, y)
    h[(fine > x[30]) & (fine < x[50])] = 0.0
    _, a = edge_spectrum(profile, W, 6)
    for m in range(7):
        ref = (2 / W) * np.trapezoid(h * np.cos(m * np.pi * fine / W), fine) / (2 if m == 0 else 1)
        assert a[m] == pytest.approx(ref, abs=2e-3)


def three_fingers(amplitude: float, n: int = 4001) -> np.ndarray:
    x = np.linspace(0.0, W, n)
    return np.column_stack([x, 1.0 + amplitude * np.cos(3 * np.pi * x / W)])


def run_dataset(edges, times, **attrs) -> xr.Dataset:
    """A strip run's time series as ``monolayer simulate`` writes it (edges only)."""
    base = {
        "param_Lambda": 8.0,
        "param_beta": 1.5,
        "param_alpha": -1.4,
        "param_Ca": 0.0,
        "k": K,
        "h_edge": 0.05,
    }
    L_mean = np.ones(len(times))
    return timeseries_dataset(times, {"L_mean": L_mean}, edges, {**base, **attrs})


def test_finger_count_robust_to_mesh_noise(rng):
    noisy = three_fingers(0.05)
    noisy[:, 1] += 1e-6 * rng.standard_normal(len(noisy))
    assert finger_count(noisy, 0.0) > 3  # the noise has crests of its own
    ds = run_dataset(
        [three_fingers(0.05), noisy, three_fingers(1e-3), three_fingers(1.0)], [0.0, 1.0, 2.0, 3.0]
    )
    np.testing.assert_array_equal(finger_history(ds).values, [3, 3, 3, 3])


def test_flat_front_has_no_fingers(rng):
    flat = three_fingers(0.0)
    flat[:, 1] += 1e-9 * rng.standard_normal(len(flat))
    assert finger_history(run_dataset([flat], [0.0])).values[0] == 0


def test_spectrum_history_growth_rates_holes_and_open_edges():
    rates = {3: 0.2, 8: 0.3}
    times = np.array([0.0, 2.0, 4.0, 6.0])
    edges = []
    for t in times:
        modes = {0: 1.0, **{m: 1e-3 * np.exp(w * t) for m, w in rates.items()}}
        edges.append(p2_points(200, modes))
    hole = np.array([[4.0, 0.5], [4.1, 0.45], [4.0, 0.4], [3.9, 0.45]])
    edges[2] = np.vstack([edges[2], [[np.nan, np.nan]], hole])
    edges[3] = edges[3][: len(edges[3]) // 2]  # ends inside the half-cell
    S = spectrum_history(run_dataset(edges, times), n_modes=16)
    assert S.dims == ("t", "m") and S.sizes["m"] == 17
    np.testing.assert_allclose(S["wavenumber"], np.arange(17) * K, rtol=1e-14)
    assert np.all(np.isnan(S.isel(t=3))) and np.all(np.isfinite(S.isel(t=slice(0, 3))))
    growth = mode_growth_rates(S, 0.0, 4.0)
    for m, w in rates.items():
        assert float(growth.sel(m=m)) == pytest.approx(w, abs=1e-8)
    peak = dominant_wavenumber(S).values
    assert peak[0] == pytest.approx(3 * K) and peak[2] == pytest.approx(8 * K)
    assert np.isnan(peak[3])
    # power-weighted mean: (3 a_3^2 + 8 a_8^2) K / (a_3^2 + a_8^2)
    a3, a8 = 1e-3 * np.exp(0.2 * times[:3]), 1e-3 * np.exp(0.3 * times[:3])
    expected = (3 * a3**2 + 8 * a8**2) * K / (a3**2 + a8**2)
    np.testing.assert_allclose(mean_wavenumber(S).values[:3], expected, rtol=1e-6)


def test_linear_most_amplified_is_k_Sm():
    ds = run_dataset([three_fingers(0.01)], [0.0])
    expected = LinearStability(Parameters(8.0, 1.5, -1.4)).most_unstable().k
    assert linear_most_amplified(ds) == pytest.approx(expected, rel=1e-12)
    assert expected == pytest.approx(3.248, abs=1e-3)


def test_discs_are_refused():
    ds = run_dataset([three_fingers(0.01)], [0.0], geometry_kind="disc")
    with pytest.raises(ValueError, match="disc run"):
        spectrum_history(ds)


def write_run(path, **attrs):
    times = np.linspace(0.0, 4.0, 5)
    edges = [p2_points(40, {0: 1.0, 3: 0.01 * np.exp(0.5 * t), 8: 1e-3}) for t in times]
    path.mkdir()
    run_dataset(edges, times, **attrs).to_netcdf(path / "timeseries.nc", engine="h5netcdf")
    return path


def test_cli_writes_the_picture(tmp_path, capsys):
    run = write_run(tmp_path / "run", time_scale_h=1.0 / 12.0)
    assert main(["spectrum", str(run)]) == 0
    text = capsys.readouterr().out
    assert (run / "spectrum.png").stat().st_size > 10_000
    assert "k_S,m" in text and "fingers per 2W at t = 4" in text
    other = tmp_path / "pics" / "s.png"
    assert main(["spectrum", str(run), "--out", str(other)]) == 0
    assert other.is_file()


def test_cli_errors(tmp_path, capsys):
    assert main(["spectrum", str(tmp_path)]) == 2
    assert "no timeseries.nc" in capsys.readouterr().err
    disc = write_run(tmp_path / "disc", geometry_kind="disc")
    assert main(["spectrum", str(disc)]) == 2
    assert "disc run" in capsys.readouterr().err
    assert not (disc / "spectrum.png").exists()


def test_figure_without_hours_and_with_an_open_edge(tmp_path):
    from monolayer.plotting.spectrum import wavelength_selection_figure

    times = np.array([0.0, 1.0, 2.0])
    edges = [p2_points(40, {0: 1.0, 3: 0.01 * np.exp(t), 5: 1e-3}) for t in times]
    edges[2] = edges[2][:41]  # ends inside the half-cell: a NaN column
    out = wavelength_selection_figure(run_dataset(edges, times), tmp_path / "s.png", 3 * K)
    assert out.stat().st_size > 10_000
