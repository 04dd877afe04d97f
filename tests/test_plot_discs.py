"""Pictures of disc and ring runs: mirror images of the wedge, files written, dispatch."""

from __future__ import annotations

import warnings

import imageio.v3 as iio
import numpy as np
import pytest

from monolayer.plotting.discs import disc_pictures, wedge_images, whole_curve

EPS = 0.1


def _mode_curve(theta: np.ndarray, m: int) -> np.ndarray:
    r = 1.0 + EPS * np.cos(m * theta)
    return np.column_stack([r * np.cos(theta), r * np.sin(theta)])


def _angles(points: np.ndarray) -> np.ndarray:
    return np.mod(np.arctan2(points[..., 1], points[..., 0]), 2 * np.pi)


@pytest.mark.parametrize("m", [1, 2, 3, 5])
def test_images_of_the_wedge_reproduce_the_mode_m_curve(m):
    n = 41
    wedge = _mode_curve(np.linspace(0.0, np.pi / m, n), m)
    images = wedge_images(wedge, m)
    assert images.shape == (2 * m, n, 2)
    pts = images.reshape(-1, 2)
    th = _angles(pts)
    # every image point lies on the curve r = 1 + eps cos(m theta) ...
    np.testing.assert_allclose(np.hypot(pts[:, 0], pts[:, 1]), 1 + EPS * np.cos(m * th), atol=1e-12)
    # ... image i fills the sector [i pi/m, (i+1) pi/m] ...
    for i, img in enumerate(images):
        a = np.unwrap(_angles(img))
        a = a - 2 * np.pi * np.floor((a.min() + 1e-9) / (2 * np.pi))
        assert a.min() == pytest.approx(i * np.pi / m, abs=1e-9)
        assert a.max() == pytest.approx((i + 1) * np.pi / m, abs=1e-9)
    # ... and together they are the curve sampled on the full circle at the same spacing
    full = _mode_curve(np.arange(2 * m * (n - 1)) * np.pi / (m * (n - 1)), m)
    dist = np.linalg.norm(pts[:, None, :] - full[None, :, :], axis=-1)
    assert dist.min(axis=0).max() < 1e-12  # every full-circle sample is an image
    assert dist.min(axis=1).max() < 1e-12  # every image is a full-circle sample


@pytest.mark.parametrize("m", [1, 2, 3, 5])
def test_images_of_a_point_on_a_mirror_line_coincide_pairwise(m):
    on_first = np.array([1.3, 0.0])  # theta = 0
    on_second = 0.7 * np.array([np.cos(np.pi / m), np.sin(np.pi / m)])  # theta = pi/m
    a = wedge_images(on_first, m)
    b = wedge_images(on_second, m)
    for j in range(m):
        # theta = 0 is shared by sectors 2j - 1 and 2j, theta = pi/m by 2j and 2j + 1
        np.testing.assert_allclose(a[2 * j], a[(2 * j - 1) % (2 * m)], atol=1e-12)
        np.testing.assert_allclose(b[2 * j], b[2 * j + 1], atol=1e-12)
    # and the m distinct images are m points at angles 2 pi j / m (+ pi/m)
    assert len(np.unique(np.round(a, 9), axis=0)) == m
    assert len(np.unique(np.round(b, 9), axis=0)) == m


def test_vectors_transform_like_points_and_whole_shape_is_identity():
    pts = _mode_curve(np.linspace(0.0, np.pi / 3, 9), 3)
    radial = 0.5 * pts  # a radial field stays radial in every image
    img_p, img_v = wedge_images(pts, 3), wedge_images(radial, 3)
    np.testing.assert_allclose(img_v, 0.5 * img_p, atol=1e-14)
    for m in (None, 0):
        out = wedge_images(pts, m)
        assert out.shape == (1, *pts.shape)
        np.testing.assert_array_equal(out[0], pts)


@pytest.mark.parametrize("m", [1, 3, None])
def test_whole_curve_is_closed_counterclockwise(m):
    if m is None:
        curve = _mode_curve(np.linspace(0, 2 * np.pi, 200, endpoint=False), 4)
    else:
        curve = _mode_curve(np.linspace(0.0, np.pi / m, 60), m)
    line = whole_curve(curve, m)
    np.testing.assert_array_equal(line[0], line[-1])
    x, y = line[:-1, 0], line[:-1, 1]
    area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert area == pytest.approx(np.pi * (1 + EPS**2 / 2), rel=2e-3)  # area of the mode curve
    assert len(np.unique(np.round(line[:-1], 12), axis=0)) == len(line) - 1  # no repeats


@pytest.fixture(scope="module")
def disc_run(tmp_path_factory):
    """A short run of a disc with 3-fold symmetry (the wedge 0 <= theta <= pi/3)."""
    from monolayer.freeboundary import Simulation
    from monolayer.freeboundary.geometry import Disc
    from monolayer.io.outputs import attach_outputs
    from monolayer.parameters import Parameters

    out = tmp_path_factory.mktemp("disc_run")
    times = np.linspace(0.0, 1.0, 3)
    sim = Simulation(
        Parameters(Lambda=1, beta=0.5, alpha=-0.5), geometry=Disc(2.0, m=3), amplitude=0.05
    )
    attach_outputs(sim, out, times)
    res = sim.run(1.0, output_times=times)
    assert res.success, res.message
    return out


def _not_blank(path):
    img = np.asarray(iio.imread(path))[..., :3]
    return float(np.mean(np.any(img < 245, axis=-1))), len(np.unique(img.reshape(-1, 3), axis=0))


def test_disc_pictures_writes_pictures_and_gif_movies(disc_run):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # MovieFallbackWarning: GIF on request
        files = disc_pictures(disc_run, force_gif=True, dpi=30)
    names = [f.name for f in files]
    assert names == ["edges.png", "snapshot_final.png", "edges.gif", "fields.gif"]
    for f in files:
        assert f.is_file() and f.stat().st_size > 0
    for name, min_ink in (("edges.png", 0.03), ("snapshot_final.png", 0.25)):
        ink, colours = _not_blank(disc_run / name)
        assert ink > min_ink and colours > 40
    frames = iio.imread(disc_run / "fields.gif")
    assert frames.shape[0] == 3  # one frame per snapshot


def test_edges_figure_in_physical_units(disc_run):
    import xarray as xr

    from monolayer.io.timeseries import edges_from_dataset
    from monolayer.plotting.discs import disc_edges_figure

    with xr.open_dataset(disc_run / "timeseries.nc", engine="h5netcdf") as ds:
        ds = ds.load()
    edges = edges_from_dataset(ds)
    series = {name: ds[name].values for name in ("R_mean", "R_in_mean", "R1")}
    series["t"] = ds["t"].values
    r_max = max(np.nanmax(np.hypot(e[:, 0], e[:, 1])) for e in edges.values())
    for scale in (None, 100.0):
        fig = disc_edges_figure(edges, 3, series, length_scale=scale)
        shape = fig.axes[0]
        assert shape.get_aspect() == 1.0
        assert shape.get_xlim()[1] == pytest.approx(1.05 * r_max * (scale or 1.0))
        assert ("mu" in shape.get_xlabel()) == (scale is not None)


def test_make_pictures_dispatches_disc_runs(disc_run, monkeypatch):
    import monolayer.plotting.discs as discs
    from monolayer.plotting.runs import make_pictures

    calls = []
    real = discs.disc_pictures

    def spy(*args, **kwargs):
        calls.append((args, kwargs))
        return real(*args, **kwargs)

    monkeypatch.setattr(discs, "disc_pictures", spy)
    files = make_pictures(disc_run, movies=False)  # the strip path would need attrs["k"]
    assert len(calls) == 1
    assert [f.name for f in files] == ["edges.png", "snapshot_final.png"]


def test_disc_pictures_refuses_a_strip_run(tmp_path):
    import xarray as xr

    xr.Dataset(attrs={"k": 1.0}).to_netcdf(tmp_path / "timeseries.nc", engine="h5netcdf")
    with pytest.raises(ValueError, match="not a disc or ring"):
        disc_pictures(tmp_path)
