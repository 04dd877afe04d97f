"""Snapshot pictures and movies: mirrored periods, physical axes, non-blank output, GIF fallback."""

from __future__ import annotations

import warnings

import imageio.v3 as iio
import numpy as np
import pytest

from monolayer.plotting import movies
from monolayer.plotting.movies import MovieFallbackWarning, render_frame, write_movie
from monolayer.plotting.snapshots import (
    edges_figure,
    mirror_x,
    plot_edges,
    plot_snapshot,
    plot_snapshot_file,
    snapshot_figure,
)

K = 1.0


@pytest.fixture(scope="module")
def field():
    """A structured triangulation of the half cell under y = 1 - 0.2 cos x, with fields."""
    nx, ny = 25, 9
    s, r = np.meshgrid(np.linspace(0, np.pi / K, nx), np.linspace(0, 1, ny), indexing="ij")
    h = 1.0 - 0.2 * np.cos(K * s)
    pts = np.column_stack([s.ravel(), (r * h).ravel()])
    idx = np.arange(nx * ny).reshape(nx, ny)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    tris = np.concatenate(
        [
            np.column_stack([a.ravel(), b.ravel(), c.ravel()]),
            np.column_stack([a.ravel(), c.ravel(), d.ravel()]),
        ]
    )
    speed = pts[:, 1] ** 2
    pol = np.exp(4 * (pts[:, 1] - 1))
    edge = np.column_stack([s[:, -1], h[:, -1]])
    return pts, tris, speed, pol, edge


def _not_blank(path, min_colours=40):
    img = np.asarray(iio.imread(path))[..., :3]
    non_white = np.mean(np.any(img < 245, axis=-1))
    colours = len(np.unique(img.reshape(-1, 3), axis=0))
    return non_white, colours


def test_mirror_images_tile_several_wavelengths():
    x = np.linspace(0, np.pi / K, 7)
    images = mirror_x(x, K, periods=3)
    assert len(images) == 6
    allx = np.concatenate(images)
    assert allx.min() == pytest.approx(-3 * np.pi) and allx.max() == pytest.approx(3 * np.pi)
    # copy j = -1 is the reflection across x = 0, copy j = 1 the one across x = pi/k
    np.testing.assert_allclose(images[3], x)  # image i is copy j = i - periods
    np.testing.assert_allclose(images[3 - 1], -x)
    np.testing.assert_allclose(images[3 + 1], 2 * np.pi / K - x)
    with pytest.raises(ValueError):
        mirror_x(x, K, periods=0)


def test_snapshot_picture_is_not_blank(field, tmp_path):
    pts, tris, speed, pol, edge = field
    path = plot_snapshot(pts, tris, speed, pol, edge, K, tmp_path / "snap.png", title="t = 1")
    non_white, colours = _not_blank(path)
    assert non_white > 0.3 and colours > 100


def test_snapshot_has_physical_axes_and_periods(field):
    pts, tris, speed, pol, edge = field
    fig = snapshot_figure(pts, tris, speed, pol, edge, K, length_scale=100.0, periods=2)
    ax_u, ax_p = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert "mu" in ax_p.get_xlabel() and "mu" in ax_u.get_ylabel()
    assert ax_u.get_xlim() == pytest.approx((-200 * np.pi, 200 * np.pi))
    line = ax_u.lines[0].get_xydata()
    assert line[:, 1].max() == pytest.approx(120.0)  # the crest, 1.2 ell, in um
    # the drawn field covers all 2 * periods mirror images
    coll = ax_p.collections[0]
    assert len(coll.get_array()) == 4 * len(pts)


def test_quadratic_triangles_and_vtu_input(field, tmp_path):
    import meshio

    from monolayer.io.vtk import FieldSnapshot, PVDWriter

    pts, tris, speed, pol, edge = field
    # promote to triangle6 with midpoints appended after the vertices
    pairs = np.sort(tris[:, [[0, 1], [1, 2], [2, 0]]], axis=2).reshape(-1, 2)
    uniq, inv = np.unique(pairs, axis=0, return_inverse=True)
    mid = 0.5 * (pts[uniq[:, 0]] + pts[uniq[:, 1]])
    pts6 = np.vstack([pts, mid])
    tris6 = np.column_stack([tris, len(pts) + inv.reshape(-1, 3)])
    data = {"|u|": pts6[:, 1] ** 2, "|p|": np.exp(4 * (pts6[:, 1] - 1))}
    vtu = PVDWriter(tmp_path).write(FieldSnapshot(pts6, tris6, data, 0.5))
    assert meshio.read(vtu).cells[0].type == "triangle6"
    path = plot_snapshot_file(vtu, edge, K, tmp_path / "snap6.png", length_scale=50.0)
    non_white, colours = _not_blank(path)
    assert non_white > 0.3 and colours > 100


def test_edges_picture(tmp_path):
    x = np.linspace(0, np.pi / K, 41)
    edges = {t: np.column_stack([x, 1 + t - 0.05 * (1 + t) * np.cos(K * x)]) for t in (0, 1, 2)}
    path = plot_edges(edges, K, tmp_path / "edges.png", length_scale=None)
    non_white, colours = _not_blank(path)
    assert non_white > 0.01 and colours > 20
    fig = edges_figure(edges, K)
    assert len(fig.axes[0].lines) == 3
    with pytest.raises(ValueError):
        edges_figure({}, K)


def _frames(n=4):
    x = np.linspace(0, np.pi / K, 41)
    return [
        (lambda t=t: edges_figure({t: np.column_stack([x, 1 + 0.1 * t * np.cos(x)])}, K))
        for t in range(n)
    ]


def test_movie_mp4(tmp_path):
    if not movies.ffmpeg_available():
        pytest.skip("ffmpeg not available")
    with warnings.catch_warnings():
        warnings.simplefilter("error", MovieFallbackWarning)
        path = write_movie(_frames(), tmp_path / "edges.mp4", fps=4, dpi=30)
    assert path == tmp_path / "edges.mp4" and path.stat().st_size > 1000
    import imageio.v2 as iio2

    reader = iio2.get_reader(path)
    assert reader.count_frames() == 4
    reader.close()
    assert [p.name for p in tmp_path.iterdir()] == ["edges.mp4"]


@pytest.mark.parametrize("how", ["flag", "no-ffmpeg", "ffmpeg-fails"])
def test_movie_gif_fallback(tmp_path, monkeypatch, how):
    force = how == "flag"
    if how == "no-ffmpeg":
        monkeypatch.setattr(movies, "ffmpeg_available", lambda: False)
    if how == "ffmpeg-fails":
        monkeypatch.setattr(movies, "ffmpeg_available", lambda: True)

        def broken(first, rest, path, fps, dpi):
            next(iter(rest))  # consume a frame, then fail
            raise RuntimeError("encoder crashed")

        monkeypatch.setattr(movies, "_write_mp4", broken)
    with pytest.warns(MovieFallbackWarning, match="m.gif instead of m.mp4"):
        path = write_movie(_frames(), tmp_path / "m.mp4", fps=4, force_gif=force, dpi=30)
    assert path == tmp_path / "m.gif"
    frames = iio.imread(path, index=None)
    assert frames.shape[0] == 4 and frames.shape[-1] in (3, 4)
    assert len({f.tobytes() for f in frames}) == 4  # the frames differ
    assert not (tmp_path / "m.mp4").exists()


def test_frames_of_any_kind(tmp_path):
    arr = np.zeros((10, 12, 4))
    arr[..., 0] = 1.0
    assert render_frame(arr)[0, 0].tolist() == [255, 0, 0]
    iio.imwrite(tmp_path / "f.png", np.full((10, 12, 3), 7, np.uint8))
    assert render_frame(tmp_path / "f.png").shape == (10, 12, 3)
    # frames of different sizes are padded to the first one
    path = write_movie(
        [np.zeros((10, 12, 3), np.uint8), np.zeros((8, 14, 3), np.uint8)], tmp_path / "x.gif"
    )
    assert iio.imread(path, index=None).shape[:3] == (2, 10, 12)
    with pytest.raises(ValueError, match="at least one frame"):
        write_movie([], tmp_path / "y.gif")
    with pytest.raises(ValueError, match="frame must be"):
        render_frame(np.zeros((3, 3, 5)))
