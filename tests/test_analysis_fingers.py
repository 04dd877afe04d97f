"""Finger statistics of edges with known fingers (monolayer.analysis.fingers).

The synthetic fingers are Gaussians :math:`A e^{-\\xi^2/2\\sigma^2}` sampled on uniform grids
with their tips and troughs on grid points and their samples symmetric about the tip, and
spaced so that their overlap (below :math:`e^{-50}`) is far below round-off. Then the tips,
the troughs and so the lengths and spacings are exact to round-off; the tilts too (a shear
maps the sampled finger, its walls and their midpoints affinely); and the only error of a
width is the linear interpolation of the walls at half the length:
:math:`|\\delta x| \\le \\frac{\\Delta^2}{8}\\max|f''| / |f'(x_{1/2})|` per wall, with
:math:`\\max|f''| = A/\\sigma^2` and :math:`|f'(x_{1/2})| = A\\sqrt{2\\ln 2}/(2\\sigma)`, so
:math:`|\\delta w| \\le \\Delta^2 / (2\\sigma\\sqrt{2\\ln 2})` on grid spacing :math:`\\Delta`.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from monolayer.analysis.crests import finger_count
from monolayer.analysis.finger_runs import finger_statistics_dataset
from monolayer.analysis.fingers import PROMINENCE_SPACINGS, finger_statistics
from monolayer.cli import main
from monolayer.io.timeseries import timeseries_dataset

FWHM = 2.0 * math.sqrt(2.0 * math.log(2.0))
ROUND = 1e-13  # round-off on lengths of order 1


def width_tolerance(dx: float, sigma: float) -> float:
    """The interpolation bound of a width (module docstring)."""
    return dx**2 / (2.0 * sigma * math.sqrt(2.0 * math.log(2.0)))


def gaussian_finger(
    centre: float, amplitude: float, sigma: float, tilt_deg: float = 0.0, half: int = 1000
):
    """A finger on xi in [-2, 2] (2000 intervals), sheared by the tilt: x = c + xi + eta tan."""
    dxi = 2.0 / half
    xi = np.arange(-half, half + 1) * dxi
    eta = amplitude * np.exp(-(xi**2) / (2 * sigma**2))
    return np.column_stack([centre + xi + eta * math.tan(math.radians(tilt_deg)), eta]), dxi


FINGERS = [(2.0, 1.0, 0.15), (6.0, 0.6, 0.12), (10.0, 0.8, 0.1)]  # centre, A, sigma


def gaussian_edge(fingers=FINGERS, base: float = 1.0, tilts=None):
    parts = []
    for i, (c, a, s) in enumerate(fingers):
        pts, dxi = gaussian_finger(c, a, s, 0.0 if tilts is None else tilts[i])
        parts.append(pts if i == 0 else pts[1:])  # (the joins are shared points)
    edge = np.vstack(parts)
    edge[:, 1] += base
    return edge, dxi


def test_sum_of_gaussians_recovered_exactly():
    edge, dx = gaussian_edge()
    s = finger_statistics(edge, prominence=0.1)
    A = np.array([a for _, a, _ in FINGERS])
    sigma = np.array([sg for _, _, sg in FINGERS])
    assert s.count == 3 and s.piece.tolist() == [0, 0, 0]
    np.testing.assert_allclose(s.tips, [[c, 1.0 + a] for c, a, _ in FINGERS], atol=ROUND)
    np.testing.assert_allclose(s.lengths, A, rtol=0, atol=ROUND)
    tol = width_tolerance(dx, sigma)
    assert np.all(np.abs(s.widths - FWHM * sigma) <= tol)
    assert np.all(np.abs(s.widths - FWHM * sigma) > 0.01 * tol)  # (the bound is not loose)
    np.testing.assert_allclose(s.spacings, [4.0, 4.0, np.nan], atol=ROUND)
    np.testing.assert_allclose(s.tilts, 0.0, atol=1e-10)
    assert not s.on_mirror.any()
    # the front: width 12 (x from 0 to 12), area 12 + sum A sigma sqrt(2 pi)
    assert s.width == pytest.approx(12.0, abs=ROUND)
    area = float(np.sum(A * sigma)) * math.sqrt(2 * math.pi)
    assert s.mean == pytest.approx(1.0 + area / 12.0, abs=ROUND)
    assert s.max == 2.0
    rms = math.sqrt(float(np.sum(A**2 * sigma)) * math.sqrt(math.pi) / 12.0 - (area / 12.0) ** 2)
    assert s.roughness == pytest.approx(rms, abs=ROUND)
    # the default threshold: 4 median point spacings (the samples are 1e-3 to 4e-3 apart)
    steps = np.hypot(*np.diff(edge, axis=0).T)
    default = finger_statistics(edge)
    assert default.prominence == PROMINENCE_SPACINGS * float(np.median(steps))
    assert default.count == 3


def test_a_bump_below_the_threshold_is_not_a_finger():
    edge, _ = gaussian_edge([(2.0, 1.0, 0.15), (6.0, 0.05, 0.12), (10.0, 0.8, 0.1)])
    s = finger_statistics(edge, prominence=0.1)
    assert s.count == 2
    np.testing.assert_allclose(s.lengths, [1.0, 0.8], atol=ROUND)
    np.testing.assert_allclose(s.spacings, [8.0, np.nan], atol=ROUND)
    assert finger_statistics(edge, prominence=0.01).count == 3


def test_sheared_fingers_have_their_tilt():
    tilts = [20.0, -35.0, 50.0]  # the last two overhang: A tan / (sigma sqrt e) > 1
    fingers = [(2.0, 1.0, 0.2), (6.0, 1.0, 0.2), (10.0, 0.8, 0.15)]
    edge, dx = gaussian_edge(fingers, base=0.5, tilts=tilts)
    assert np.any(np.diff(edge[:, 0]) < 0)  # not a graph
    s = finger_statistics(edge, prominence=0.1)
    assert s.count == 3
    np.testing.assert_allclose(s.tilts, tilts, rtol=0, atol=1e-9)
    np.testing.assert_allclose(s.lengths, [1.0, 1.0, 0.8], atol=ROUND)
    sigma = np.array([0.2, 0.2, 0.15])
    assert np.all(np.abs(s.widths - FWHM * sigma) <= width_tolerance(dx, sigma))
    tips_x = [
        c + a * math.tan(math.radians(t)) for (c, a, _), t in zip(fingers, tilts, strict=True)
    ]
    np.testing.assert_allclose(s.tips[:, 0], tips_x, atol=ROUND)
    np.testing.assert_allclose(s.spacings, [*np.diff(tips_x), np.nan], atol=ROUND)
    # the mean is the tissue's area over the width: a shear keeps each finger's area
    area = 0.5 * 12.0 + math.sqrt(2 * math.pi) * (0.2 + 0.2 + 0.8 * 0.15)
    assert s.mean == pytest.approx(area / s.width, abs=ROUND)


def test_a_finger_between_unequal_troughs_is_measured_from_their_chord():
    # straight walls from the tip (1.5, 2) to troughs (0, 0) and (2, 0.5), then up to (3, 1):
    # linear interpolation is exact, so is every quantity
    a, tip, b, end = (np.array(p) for p in ([0.0, 0.0], [1.5, 2.0], [2.0, 0.5], [3.0, 1.0]))
    f = np.linspace(0.0, 1.0, 101)[:, None]
    edge = np.vstack([a + f * (tip - a), (tip + f * (b - tip))[1:], (b + f * (end - b))[1:]])
    s = finger_statistics(edge, prominence=0.1)
    assert s.count == 1
    np.testing.assert_allclose(s.troughs[0], [a, b], atol=ROUND)
    chord = b - a
    length = abs(chord[0] * (tip - a)[1] - chord[1] * (tip - a)[0]) / math.hypot(*chord)
    assert s.lengths[0] == pytest.approx(length, abs=ROUND)  # 3.25 / sqrt(4.25)
    # at half the length the walls are at their midpoints (0.75, 1) and (1.75, 1.25)
    assert s.widths[0] == pytest.approx(math.hypot(1.0, 0.25), abs=ROUND)
    # the walls' midpoints run from the tip to the chord's midpoint (1, 0.25)
    assert s.tilts[0] == pytest.approx(math.degrees(math.atan2(0.5, 1.75)), abs=1e-10)


def test_two_pieces_are_counted_together():
    a, dx = gaussian_edge([(2.0, 1.0, 0.15), (6.0, 0.6, 0.12)], base=0.0)
    b, _ = gaussian_edge([(13.0, 0.8, 0.1)], base=0.0)
    s = finger_statistics([a, b], prominence=0.1)
    assert s.count == 3 and s.piece.tolist() == [0, 0, 1]
    np.testing.assert_allclose(s.lengths, [1.0, 0.6, 0.8], atol=ROUND)
    np.testing.assert_allclose(s.spacings, [4.0, 7.0, np.nan], atol=ROUND)
    # width: x from 0 to 15, the gap 8 to 11 has no tissue
    assert s.width == pytest.approx(15.0, abs=ROUND)
    area = math.sqrt(2 * math.pi) * (0.15 + 0.6 * 0.12 + 0.8 * 0.1)
    assert s.mean == pytest.approx(area / 15.0, abs=ROUND)
    assert s.max == 1.0
    # the same pieces as a 3-D array (equal sizes) and one piece alone
    assert finger_statistics(np.stack([b, b]), 0.1).count == 2
    assert finger_statistics(a, 0.1).count == 2


def test_a_flat_edge_has_no_fingers_and_no_roughness():
    x = np.linspace(0.0, math.pi, 401)
    flat = np.column_stack([x, np.full_like(x, 0.7)])
    for s in (finger_statistics(flat), finger_statistics(flat, 0.0, mirrors=(0.0, math.pi))):
        assert s.count == 0 and s.count_per_period == 0
        assert s.lengths.shape == (0,) and s.tips.shape == (0, 2) and s.troughs.shape == (0, 2, 2)
        assert s.roughness == pytest.approx(0.0, abs=1e-15)
        assert s.mean == pytest.approx(0.7, rel=1e-15) and s.max == 0.7


@pytest.mark.parametrize("m", [1, 2, 3, 4, 5])
def test_cosine_half_cells_with_mirrors(m):
    W, a, n = math.pi, 0.3, 2400  # every crest, trough and half level on a grid point
    x = np.linspace(0.0, W, n + 1)
    edge = np.column_stack([x, 1.0 - a * np.cos(m * x)])
    s = finger_statistics(edge, 0.05, mirrors=(0.0, W))
    crests = [j * W / m for j in range(m + 1) if j % 2 == 1]  # cos(m x) = -1
    assert s.count == len(crests) and s.count_per_period == m
    assert s.count_per_period == finger_count(edge, 0.05)
    np.testing.assert_allclose(s.tips[:, 0], crests, atol=ROUND)
    np.testing.assert_array_equal(s.on_mirror, np.isclose(crests, W, atol=1e-12))
    np.testing.assert_allclose(s.lengths, 2 * a, atol=ROUND)
    np.testing.assert_allclose(s.widths, W / m, atol=1e-12)
    np.testing.assert_allclose(s.spacings, 2 * W / m, atol=1e-12)
    np.testing.assert_allclose(s.tilts, 0.0, atol=1e-9)
    assert s.mean == pytest.approx(1.0, abs=1e-12)  # trapezoids of a full cosine period
    assert s.roughness == pytest.approx(a / math.sqrt(2), abs=1e-12)


def test_a_crest_next_to_a_mirror_is_one_finger_with_its_image():
    W = math.pi
    x = np.linspace(0.0, W, 3001)
    edge = np.column_stack([x, np.exp(-((x - 0.02) ** 2) / (2 * 0.3**2))])
    s = finger_statistics(edge, 0.1, mirrors=(0.0, W))
    assert s.count == 1 and s.on_mirror.tolist() == [True] and s.tilts[0] == 0.0
    assert s.count_per_period == 1 == finger_count(edge, 0.1)
    # without the mirror the crest has no trough on its left: not a finger
    assert finger_statistics(edge, 0.1).count == 0


def test_count_per_period_is_the_solvers_finger_count(rng):
    W = math.pi
    x = np.linspace(0.0, W, 1201)
    for _ in range(20):
        amps = rng.standard_normal(12) / np.arange(1, 13)
        y = 1.0 + sum(c * np.cos((j + 1) * x) for j, c in enumerate(amps))
        edge = np.column_stack([x, y])
        for delta in (0.01, 0.05, 0.2):
            s = finger_statistics(edge, delta, mirrors=(0.0, W))
            assert s.count_per_period == finger_count(edge, delta)


def test_bad_edges_are_refused():
    good = np.column_stack([np.linspace(0, 1, 5), np.zeros(5)])
    with pytest.raises(ValueError, match="2 points, at least 3"):
        finger_statistics(good[:2])
    nan = good.copy()
    nan[2, 1] = np.nan
    with pytest.raises(ValueError, match="NaN or infinite"):
        finger_statistics(nan)
    with pytest.raises(ValueError, match=r"shape \(5, 3\)"):
        finger_statistics(np.zeros((5, 3)))
    with pytest.raises(ValueError, match=r"shape \(5,\)"):
        finger_statistics(np.zeros(5))
    with pytest.raises(ValueError, match="piece 1 has shape"):
        finger_statistics([good, np.zeros((4, 3))])
    with pytest.raises(ValueError, match="prominence must be"):
        finger_statistics(good, -1.0)
    with pytest.raises(ValueError, match="no edge"):
        finger_statistics([])


# --- over a run --------------------------------------------------------------------------
K = 1.0


def run_edges():
    """Half-cell edges of three times: a cosine growing, then a split sheet and a hole."""
    W = math.pi / K
    x = np.linspace(0.0, W, 2401)
    first = np.column_stack([x, 1.0 - 0.2 * np.cos(3 * x)])
    second = np.column_stack([x, 1.0 - 0.4 * np.cos(3 * x)])
    a, _ = gaussian_finger(2.0, 1.0, 0.1)  # from the mirror x = 0 to y = 0 (e^-50) at x = 3
    a = a[a[:, 0] <= 3.0 + 1e-9]
    hole = np.array([[2.0, 0.5], [2.1, 0.6], [2.0, 0.7], [1.9, 0.6]])
    third = np.vstack([a, [[np.nan, np.nan]], hole])
    return [first, second, third], [a]


def write_run(path):
    edges, _ = run_edges()
    ds = timeseries_dataset(
        [0.0, 1.0, 2.0],
        {"L_mean": [1.0, 1.0, 0.3]},
        edges,
        {"k": K, "length_scale_um": 100.0, "time_scale_h": 0.5},
    )
    path.mkdir()
    ds.to_netcdf(path / "timeseries.nc", engine="h5netcdf")
    return path


def test_dataset_over_a_run(tmp_path):
    edges, pieces_last = run_edges()
    ds = xr.open_dataset(write_run(tmp_path / "run") / "timeseries.nc", engine="h5netcdf")
    out = finger_statistics_dataset(ds, prominence=0.05)
    W = math.pi / K
    assert out.sizes == {"t": 3, "finger": 2}
    np.testing.assert_array_equal(out["count"], [2, 2, 1])
    np.testing.assert_array_equal(out["count_per_period"], [3, 3, 2])
    np.testing.assert_allclose(out["length_max"], [0.4, 0.8, 1.0], atol=1e-12)
    np.testing.assert_allclose(out["spacing_mean"][:2], 2 * W / 3, atol=1e-12)
    np.testing.assert_array_equal(out["finger_on_mirror"][0], [0.0, 1.0])
    assert np.isnan(out["finger_length"][2, 1])  # padding beyond count
    # the last time: the sheet's piece only (the hole is left out), mirrors at 0 and W
    last = finger_statistics(pieces_last, 0.05, mirrors=(0.0, W))
    assert float(out["front_mean"][2]) == last.mean
    assert float(out["roughness"][2]) == last.roughness
    assert out.attrs["mirrors"].startswith("0, 3.14159")
    with pytest.raises(ValueError, match="disc run"):
        finger_statistics_dataset(ds.assign_attrs(geometry_kind="disc"))


def test_cli_prints_the_table_and_draws_the_picture(tmp_path, capsys):
    run = write_run(tmp_path / "run")
    nc = tmp_path / "f" / "fingers.nc"
    assert main(["fingers", str(run), "--prominence", "0.05", "--out", str(nc)]) == 0
    text = capsys.readouterr().out
    assert "count" in text and "length_max [um]" in text
    assert (run / "fingers.png").stat().st_size > 10_000
    with xr.open_dataset(nc, engine="h5netcdf") as saved:
        np.testing.assert_array_equal(saved["count"], [2, 2, 1])
    rows = [line.split() for line in text.splitlines() if line[:1].isdigit()]
    assert [r[2] for r in rows] == ["2", "2", "1"]  # t, hours, count, ...
    assert float(rows[1][5]) == pytest.approx(80.0, abs=1e-6)  # length_max in um


def test_cli_errors(tmp_path, capsys):
    assert main(["fingers", str(tmp_path)]) == 2
    assert "no timeseries.nc" in capsys.readouterr().err
    run = write_run(tmp_path / "run")
    assert main(["fingers", str(run), "--prominence", "-1"]) == 2
    assert "prominence must be" in capsys.readouterr().err


def test_cli_on_a_tiny_simulation(tmp_path, capsys):
    """``monolayer simulate examples/sim_tiny.toml`` (a cosine, crest on the mirror x = W,
    trough on x = 0), then ``monolayer fingers``: one finger per period, as the solver's
    ``fingers`` diagnostic, whose length is the tip's height above the trough,
    :math:`h(W) - h(0) = 2 L_1` exactly."""
    from pathlib import Path

    config = Path(__file__).resolve().parents[1] / "examples" / "sim_tiny.toml"
    run = tmp_path / "tiny"
    assert main(["simulate", str(config), "--out", str(run), "--no-pictures", "--no-progress"]) == 0
    capsys.readouterr()
    assert (
        main(["fingers", str(run), "--prominence", "0.005", "--out", str(tmp_path / "f.nc")]) == 0
    )
    text = capsys.readouterr().out
    assert text.splitlines()[0].split()[:3] == ["t", "count", "per_2W"]
    assert (run / "fingers.png").stat().st_size > 10_000
    with (
        xr.open_dataset(run / "timeseries.nc", engine="h5netcdf") as ds,
        xr.open_dataset(tmp_path / "f.nc", engine="h5netcdf") as stats,
    ):
        assert ds.sizes["t"] == 6
        np.testing.assert_array_equal(stats["count_per_period"], ds["fingers"])
        np.testing.assert_array_equal(stats["finger_on_mirror"][:, 0], 1.0)
        np.testing.assert_allclose(stats["length_max"], 2 * ds["L1"], rtol=1e-14)
        np.testing.assert_array_equal(stats["tilt_abs_mean"], 0.0)
