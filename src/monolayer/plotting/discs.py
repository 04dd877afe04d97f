"""Pictures and movies of disc and ring runs, drawn from the wedge by its mirror images.

A disc or ring run with symmetry ``m`` computes only the wedge :math:`0 \\le \\theta \\le
\\pi/m`, with mirror lines :math:`\\theta = 0` and :math:`\\theta = \\pi/m` through the origin.
The two reflections generate the dihedral group of order :math:`2m`; its elements map the
wedge onto the :math:`2m` sectors :math:`S_i = [i\\pi/m, (i+1)\\pi/m]` of the whole shape.
Image ``i`` is

.. math::

    \\theta \\mapsto \\theta + i\\pi/m \\quad (i \\text{ even}), \\qquad
    \\theta \\mapsto (i+1)\\pi/m - \\theta \\quad (i \\text{ odd}),

the rotation by :math:`2\\pi j/m` (:math:`i = 2j`) or the reflection about the line at angle
:math:`(i+1)\\pi/(2m)`, i.e. the rotation by :math:`2\\pi (j+1)/m` after the reflection about the
x axis (:math:`i = 2j + 1`). Image 0 is the wedge itself, image :math:`2m - 1` its reflection
about :math:`\\theta = 0` and image 1 its reflection about :math:`\\theta = \\pi/m`. The maps are
linear, so vectors (:math:`u`, :math:`p`) transform exactly like points. ``m = None`` (stored
as ``geometry_m = 0``) is the whole shape: one image, the points themselves.

:func:`disc_pictures` reads ``timeseries.nc`` and ``fields.pvd`` of a run directory (it never
recomputes physics) and writes the same files as the strip's
:func:`monolayer.plotting.runs.make_pictures`.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.tri import Triangulation
from numpy.typing import ArrayLike, NDArray

from monolayer.freeboundary.curves import Boundary
from monolayer.io.p2 import split_quadratic
from monolayer.io.timeseries import edges_from_dataset
from monolayer.io.vtk import read_pvd
from monolayer.plotting.style import CMAP_POLARITY, CMAP_SPEED, RC

__all__ = [
    "wedge_images",
    "whole_curve",
    "disc_edges_figure",
    "disc_snapshot_figure",
    "disc_pictures",
]

TIMESERIES = "timeseries.nc"
FIELDS = "fields"

Series = Mapping[str, ArrayLike]


def _symmetry(m: int | None) -> int:
    """``m`` as an int, 0 for the whole shape."""
    if m is None:
        return 0
    if int(m) != m or m < 0:
        raise ValueError(f"m must be a non-negative integer or None, got {m!r}")
    return int(m)


def _image_matrices(m: int | None) -> NDArray[np.float64]:
    """The ``(2m, 2, 2)`` matrices of the images in sector order (``(1, 2, 2)``: identity)."""
    mm = _symmetry(m)
    if mm == 0:
        return np.eye(2)[None]
    mats = []
    for i in range(2 * mm):
        if i % 2 == 0:  # rotation by i pi/m
            a = i * np.pi / mm
            c, s = np.cos(a), np.sin(a)
            mats.append([[c, -s], [s, c]])
        else:  # reflection about the line at angle (i + 1) pi / (2m)
            a = (i + 1) * np.pi / mm
            c, s = np.cos(a), np.sin(a)
            mats.append([[c, s], [s, -c]])
    return np.asarray(mats, dtype=float)


def wedge_images(points: ArrayLike, m: int | None) -> NDArray[np.float64]:
    """The images of wedge points (or vectors) under the dihedral group of the wedge.

    Parameters
    ----------
    points : (..., 2) array
        Points of the wedge :math:`0 \\le \\theta \\le \\pi/m`, or vectors at such points
        (:math:`u`, :math:`p`: the maps are linear, so a vector reflects like a point).
    m : int or None
        Symmetry of the run; ``None`` or 0 is the whole shape.

    Returns
    -------
    (2m, ..., 2) array
        Image ``i`` lies in the sector :math:`[i\\pi/m, (i+1)\\pi/m]` (see the module); odd
        images are reflections, so they reverse orientation. ``(1, ..., 2)`` for the whole
        shape (the points, copied).
    """
    pts = np.asarray(points, dtype=float)
    if pts.shape[-1:] != (2,):
        raise ValueError(f"points must have shape (..., 2), got {pts.shape}")
    return np.einsum("iab,...b->i...a", _image_matrices(m), pts)


def whole_curve(points: ArrayLike, m: int | None) -> NDArray[np.float64]:
    """One closed counterclockwise polyline through the images of a wedge curve.

    Parameters
    ----------
    points : (P, 2) array
        A free edge from the line :math:`\\theta = 0` to :math:`\\theta = \\pi/m`, ordered
        counterclockwise; for ``m`` None or 0 a closed curve (first point not repeated).
    m : int or None
        Symmetry of the run.

    Returns
    -------
    (Q, 2) array
        The images in sector order, odd ones reversed, the points they share on the mirror
        lines once each, and the first point repeated at the end (the curve is closed).
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if _symmetry(m) == 0:
        return np.vstack([pts, pts[:1]])
    parts = [img if i % 2 == 0 else img[::-1] for i, img in enumerate(wedge_images(pts, m))]
    line = np.vstack([parts[0]] + [p[1:] for p in parts[1:]])
    return np.vstack([line[:-1], line[:1]])  # the last point is the first (on theta = 0)


def _mirrors(m: int | None) -> tuple[float, float] | None:
    mm = _symmetry(m)
    return None if mm == 0 else (0.0, np.pi / mm)


def _whole_edges(packed: ArrayLike, m: int | None) -> list[NDArray[np.float64]]:
    """Closed polylines of the outer edge (and the hole) from a packed wedge record."""
    boundary = Boundary.unpack(np.asarray(packed, dtype=float), _mirrors(m))
    return [whole_curve(curve.points, m) for curve in boundary.values()]


def _whole_triangulation(
    points: NDArray[np.float64], triangles: NDArray[np.int64], m: int | None, scale: float
) -> Triangulation:
    """All images of a (P1 or P2) wedge mesh as one linear triangulation, counterclockwise."""
    tri = split_quadratic(triangles)
    images = wedge_images(points, m) * scale
    n = len(points)
    tris = [tri[:, [0, 2, 1]] + i * n if i % 2 else tri + i * n for i in range(len(images))]
    xy = images.reshape(-1, 2)
    return Triangulation(xy[:, 0], xy[:, 1], np.concatenate(tris))


def _unit(length_scale: float | None) -> str:
    return r" ($\mu$m)" if length_scale else ""


def _shape_axes(ax: Any, half_width: float, length_scale: float | None) -> None:
    ax.set_xlim(-half_width, half_width)
    ax.set_ylim(-half_width, half_width)
    ax.set_aspect("equal")
    unit = _unit(length_scale)
    ax.set_xlabel(f"$x${unit}")
    ax.set_ylabel(f"$y${unit}")


def _draw_closed(ax: Any, curve: NDArray[np.float64], color: Any, lw: float = 1.0) -> None:
    """A closed polyline as one closed path (no line caps where its ends meet)."""
    from matplotlib.patches import Polygon

    ax.add_patch(Polygon(curve[:-1], closed=True, fill=False, edgecolor=color, lw=lw))


def _max_radius(curves: list[NDArray[np.float64]]) -> float:
    return max(float(np.max(np.hypot(c[:, 0], c[:, 1]))) for c in curves)


def disc_edges_figure(
    edges_by_time: Mapping[float, ArrayLike],
    m: int | None,
    series: Series | None = None,
    length_scale: float | None = None,
    time_label: str = "$t$",
    cmap: str = "viridis",
    tlim: tuple[float, float] | None = None,
    radius: float | None = None,
    series_lim: Mapping[str, tuple[float, float]] | None = None,
) -> Figure:
    """The whole shape's edges at several times, and its mean radii and :math:`|R_1|`.

    Parameters
    ----------
    edges_by_time : mapping of float to (P, 2) arrays
        Packed wedge edges by time (outer edge, a row of NaN, the hole).
    m : int or None
        Symmetry of the run (``None`` or 0: the whole shape).
    series : mapping, optional
        Time series ``t``, ``R_mean``, ``R_in_mean`` (all NaN for a disc) and ``R1``; drawn
        in two panels to the right (omitted without ``series``).
    length_scale : float, optional
        Length unit in um: lengths (coordinates, radii, :math:`R_1`) are multiplied by it.
    time_label : str
        Label of the time axis and of the colour bar.
    cmap : str
        Colour map of the times.
    tlim : (float, float), optional
        Fixed time range of the colours and of the series (for movies).
    radius : float, optional
        Fixed half-width of the square shape panel, in the plotted unit (for movies).
    series_lim : mapping, optional
        Fixed limits ``{"R": (lo, hi), "R1": (lo, hi)}`` of the series panels (for movies).

    Returns
    -------
    matplotlib.figure.Figure
        Not attached to pyplot.
    """
    import matplotlib as mpl

    if not edges_by_time:
        raise ValueError("no edges to plot")
    times = sorted(edges_by_time)
    scale = float(length_scale) if length_scale else 1.0
    curves = {t: [c * scale for c in _whole_edges(edges_by_time[t], m)] for t in times}
    half = radius or 1.05 * max(_max_radius(c) for c in curves.values())
    t0, t1 = tlim or (times[0], times[-1])
    norm = mpl.colors.Normalize(t0, t1 if t1 > t0 else t0 + 1)
    cm = mpl.colormaps[cmap]
    lims = dict(series_lim or {})
    with _rc():
        if series is None:
            fig = Figure(figsize=(5.6, 4.8), layout="constrained")
            ax = fig.subplots()
            panels: dict[str, Any] = {}
        else:
            fig = Figure(figsize=(10.0, 4.8), layout="constrained")
            axd = fig.subplot_mosaic([["shape", "R"], ["shape", "R1"]], width_ratios=[1.25, 1.0])
            ax = axd["shape"]
            panels = {"R": axd["R"], "R1": axd["R1"]}
        for t in times:
            for c in curves[t]:
                _draw_closed(ax, c, cm(norm(t)))
        _shape_axes(ax, half, length_scale)
        fig.colorbar(mpl.cm.ScalarMappable(norm=norm, cmap=cm), ax=ax, label=time_label)
        if series is not None:
            _series_panels(panels, series, scale, length_scale, time_label, (t0, t1), lims)
    return fig


def _series_panels(
    panels: Mapping[str, Any],
    series: Series,
    scale: float,
    length_scale: float | None,
    time_label: str,
    tlim: tuple[float, float],
    lims: Mapping[str, tuple[float, float]],
) -> None:
    t = np.asarray(series["t"], dtype=float)
    unit = _unit(length_scale)
    ax = panels["R"]
    ax.plot(t, np.asarray(series["R_mean"], dtype=float) * scale, "-o", ms=2.5, label="outer")
    r_in = np.asarray(series.get("R_in_mean", np.full_like(t, np.nan)), dtype=float)
    if np.any(np.isfinite(r_in)):
        ax.plot(t, r_in * scale, "-o", ms=2.5, label="hole")
        ax.legend(loc="upper left" if "R" in lims else "best")  # movies: it stays put
    ax.set_ylabel(f"mean radius{unit}")
    ax.tick_params(labelbottom=False)
    ax = panels["R1"]
    r1 = np.abs(np.asarray(series["R1"], dtype=float)) * scale
    shown = np.isfinite(r1) & (r1 > 0)
    ax.semilogy(t[shown], r1[shown], "-o", ms=2.5, color="C3")
    ax.set_ylabel(f"$|R_1|${unit}")
    ax.set_xlabel(time_label)
    for name, a in panels.items():
        a.set_xlim(*(tlim if tlim[1] > tlim[0] else (tlim[0], tlim[0] + 1)))
        if name in lims:
            a.set_ylim(*lims[name])


def _series_limits(series: Series, scale: float) -> dict[str, tuple[float, float]]:
    """Axis limits covering a whole series (so that movie frames keep their axes)."""
    r = np.concatenate(
        [np.asarray(series["R_mean"], float), np.asarray(series["R_in_mean"], float)]
    )
    r = r[np.isfinite(r)] * scale
    out: dict[str, tuple[float, float]] = {}
    if r.size:
        pad = 0.05 * max(float(r.max() - r.min()), 1e-3 * float(np.abs(r).max()), 1e-12)
        out["R"] = (float(r.min()) - pad, float(r.max()) + pad)
    r1 = np.abs(np.asarray(series["R1"], float)) * scale
    r1 = r1[np.isfinite(r1) & (r1 > 0)]
    if r1.size:
        lo, hi = float(r1.min()), float(r1.max())
        out["R1"] = (lo / 1.3, hi * 1.3)
    return out


def disc_snapshot_figure(
    points: ArrayLike,
    triangles: ArrayLike,
    speed: ArrayLike,
    polarity: ArrayLike,
    edges: ArrayLike,
    m: int | None,
    length_scale: float | None = None,
    title: str | None = None,
    speed_label: str = "$|u|$",
    vmax: Mapping[str, float] | None = None,
    radius: float | None = None,
) -> Figure:
    """Colour maps of :math:`|u|` (left) and :math:`|p|` (right) on the whole shape.

    Parameters
    ----------
    points : (N, 2) array
        Node coordinates on the wedge (dimensionless).
    triangles : (M, 3) or (M, 6) int array
        Linear or quadratic triangles (quadratic ones are split into four for drawing).
    speed, polarity : (N,) arrays
        :math:`|u|` and :math:`|p|` at the nodes (invariant under the mirror images).
    edges : (P, 2) array
        The packed wedge edges (outer edge, a row of NaN, the hole), drawn on top.
    m : int or None
        Symmetry of the run (``None`` or 0: the mesh is the whole shape).
    length_scale : float, optional
        Length unit in um: coordinates are multiplied by it and the axes say um (speeds stay
        in the unit of the data).
    title : str, optional
        Figure title (e.g. the time).
    speed_label : str
        Colour-bar label of the speed.
    vmax : mapping, optional
        Fixed colour limits ``{"speed": ..., "polarity": ...}`` (for movies); the lower
        limits are 0. Every wedge image shares them (one triangulation).
    radius : float, optional
        Fixed half-width of the square panels in the plotted unit (for movies).

    Returns
    -------
    matplotlib.figure.Figure
        Not attached to pyplot.
    """

    pts = np.asarray(points, dtype=float)[:, :2]
    tris = np.asarray(triangles, dtype=np.int64)
    speed = np.asarray(speed, dtype=float)
    polarity = np.asarray(polarity, dtype=float)
    if speed.shape != (len(pts),) or polarity.shape != (len(pts),):
        raise ValueError("speed and polarity need one value per point")
    scale = float(length_scale) if length_scale else 1.0
    tri = _whole_triangulation(pts, tris, m, scale)
    lines = [c * scale for c in _whole_edges(edges, m)]
    reps = len(_image_matrices(m))
    half = radius or 1.05 * max(
        _max_radius(lines), scale * float(np.max(np.hypot(pts[:, 0], pts[:, 1])))
    )
    top = dict(vmax or {})
    with _rc():
        fig = Figure(figsize=(10.0, 4.6), layout="constrained")
        axes = fig.subplots(1, 2, sharey=True)
        panels = [
            (speed, CMAP_SPEED, speed_label, top.get("speed")),
            (polarity, CMAP_POLARITY, "$|p|$", top.get("polarity", 1.0)),
        ]
        for ax, (vals, cmap, label, hi) in zip(axes, panels, strict=True):
            im = ax.tripcolor(
                tri, np.tile(vals, reps), shading="gouraud", cmap=cmap, vmin=0.0, vmax=hi
            )
            for line in lines:
                _draw_closed(ax, line, "k")
            _shape_axes(ax, half, length_scale)
            ax.grid(False)
            fig.colorbar(im, ax=ax, label=label, fraction=0.046, pad=0.02)
        axes[1].set_ylabel("")
        if title:
            fig.suptitle(title)
    return fig


def _rc() -> Any:
    """The package style (:data:`monolayer.plotting.style.RC`) as a context."""
    import matplotlib.pyplot as plt

    rc: Any = RC  # a plain dict; matplotlib's stubs want literal keys
    return plt.rc_context(rc)


def _save(fig: Figure, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    with _rc():
        fig.savefig(path)
    return path


def disc_pictures(
    out_dir: str | Path,
    length_scale: float | None = None,
    movies: bool = True,
    force_gif: bool = False,
    dpi: float = 80.0,
    timeseries_name: str = TIMESERIES,
    fields_name: str = FIELDS,
) -> list[Path]:
    """Pictures and movies of a disc or ring run, read from its output files.

    Writes ``edges.png`` (the whole shape's edges at all output times, the mean radii and
    :math:`|R_1|` against time), ``snapshot_final.png`` (|u| and |p| at the last field
    snapshot, on the whole shape) and, with ``movies``, ``edges.mp4`` and ``fields.mp4``
    (GIF if ffmpeg is missing or ``force_gif``), like
    :func:`monolayer.plotting.runs.make_pictures` for the strip.

    Parameters
    ----------
    out_dir : str or Path
        The run directory.
    length_scale : float, optional
        Length unit in um; default the ``length_scale_um`` attribute of a run from physical
        parameters (none: dimensionless axes).
    movies : bool
        Also write the movies.
    force_gif : bool
        Write GIFs, not mp4.
    dpi : float
        Resolution of the movie frames.
    timeseries_name, fields_name : str
        File name of the time series and name of the ParaView series (``NAME.pvd``).

    Returns
    -------
    list of Path
        The files written.
    """
    import xarray as xr

    from monolayer.plotting.movies import write_movie

    out = Path(out_dir)
    with xr.open_dataset(out / timeseries_name, engine="h5netcdf") as ds:
        ds = ds.load()
    kind = ds.attrs.get("geometry_kind")
    if kind not in ("disc", "ring"):
        raise ValueError(f"{out / timeseries_name} is not a disc or ring run (kind {kind!r})")
    m = int(ds.attrs.get("geometry_m", 0)) or None
    if length_scale is None and "length_scale_um" in ds.attrs:
        length_scale = float(ds.attrs["length_scale_um"])
    edges = edges_from_dataset(ds)
    written: list[Path] = []
    if not edges:
        return written
    t_all = np.asarray(ds["t"].values, dtype=float)
    nan = np.full_like(t_all, np.nan)
    series = {
        "t": t_all,
        "R_mean": ds["R_mean"].values if "R_mean" in ds else nan,
        "R_in_mean": ds["R_in_mean"].values if "R_in_mean" in ds else nan,
        "R1": ds["R1"].values if "R1" in ds else nan,
    }
    scale = float(length_scale) if length_scale else 1.0
    times = sorted(edges)
    tlim = (times[0], times[-1])
    radius = 1.05 * scale * max(_max_radius(_whole_edges(e, m)) for e in edges.values())
    lims = _series_limits(series, scale)
    fig = disc_edges_figure(edges, m, series, length_scale, tlim=tlim)
    written.append(_save(fig, out / "edges.png"))
    pvd = out / f"{fields_name}.pvd"
    entries = read_pvd(pvd) if pvd.is_file() else []

    def edge_at(t: float) -> NDArray[np.float64]:
        return edges[min(times, key=lambda s: abs(s - t))]

    def field_figure(t: float, vtu: Path, **kwargs: Any) -> Figure:
        import meshio

        mesh = meshio.read(vtu)
        return disc_snapshot_figure(
            mesh.points[:, :2],
            mesh.cells[0].data,
            mesh.point_data["|u|"],
            mesh.point_data["|p|"],
            edge_at(t),
            m,
            length_scale,
            title=f"t = {t:.4g}",
            **kwargs,
        )

    if entries:
        t_last, vtu = entries[-1]
        written.append(_save(field_figure(t_last, vtu), out / "snapshot_final.png"))
    if movies:

        def edges_frame(i: int) -> Figure:
            shown = t_all <= times[i] + 1e-12 * max(1.0, abs(times[i]))
            part = {name: np.asarray(v)[shown] for name, v in series.items()}
            return disc_edges_figure(
                {t: edges[t] for t in times[: i + 1]},
                m,
                part,
                length_scale,
                tlim=tlim,
                radius=radius,
                series_lim=lims,
            )

        frames = [functools.partial(edges_frame, i) for i in range(len(times))]
        written.append(write_movie(frames, out / "edges.mp4", fps=5, force_gif=force_gif, dpi=dpi))
        if entries:
            import meshio

            umax = max(float(np.max(meshio.read(f).point_data["|u|"])) for _, f in entries)
            vmax = {"speed": umax or 1.0, "polarity": 1.0}
            fields = [
                functools.partial(field_figure, t, f, vmax=vmax, radius=radius) for t, f in entries
            ]
            written.append(
                write_movie(fields, out / "fields.mp4", fps=5, force_gif=force_gif, dpi=dpi)
            )
    return written
