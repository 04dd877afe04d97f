"""Snapshots of the monolayer like the paper's Figs. 0(b,c), 4(e,f), 5(e-g) and 7.

The simulation covers half a wavelength, :math:`0 \\le x \\le \\pi/k`, with mirror symmetry
about both ends. For display the cell is reflected across :math:`x = 0` and
:math:`x = \\pi/k` repeatedly (:mod:`monolayer.plotting.mirror`), giving ``periods`` full
wavelengths :math:`-\\,\\text{periods}\\,\\pi/k \\le x \\le \\text{periods}\\,\\pi/k`
(copies :math:`j = -\\text{periods}, \\dots, \\text{periods} - 1`).

Colour maps of :math:`|u|` and :math:`|p|` are drawn with ``tripcolor`` (Gouraud shading) on
the nodal values, with the edge curve on top. With ``length_scale`` (the initial half-width
:math:`\\ell` in um) the axes are in um; speeds are then still shown in the unit of the data.
These functions only read arrays or files written by a run; they never solve anything.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.tri import Triangulation
from numpy.typing import ArrayLike, NDArray

from monolayer.io.p2 import split_quadratic
from monolayer.plotting.mirror import mirror_images, mirrored_polyline
from monolayer.plotting.style import CMAP_POLARITY, CMAP_SPEED, RC

__all__ = [
    "mirror_x",
    "snapshot_figure",
    "plot_snapshot",
    "plot_snapshot_file",
    "edges_figure",
    "plot_edges",
]


def mirror_x(x: ArrayLike, k: float, periods: int = 3) -> list[NDArray[np.float64]]:
    """The ``2 periods`` mirror images of coordinates ``x`` in the half cell ``[0, pi/k]``.

    Returns a list of arrays; image ``i`` corresponds to copy ``j = i - periods`` (see
    :mod:`monolayer.plotting.mirror`).
    """
    return mirror_images(x, np.pi / k, _copies(periods))


def _copies(periods: int) -> range:
    if int(periods) != periods or periods < 1:
        raise ValueError(f"periods must be an integer >= 1, got {periods!r}")
    return range(-int(periods), int(periods))


def _mirrored_triangulation(
    points: NDArray[np.float64], triangles: NDArray[np.int64], k: float, periods: int, scale: float
) -> Triangulation:
    tri = split_quadratic(triangles)
    n = len(points)
    xs = mirror_x(points[:, 0], k, periods)
    x = np.concatenate(xs) * scale
    y = np.tile(points[:, 1], len(xs)) * scale
    t = np.concatenate([tri + i * n for i in range(len(xs))])
    return Triangulation(x, y, t)


def _mirrored_edge(edge: NDArray[np.float64], k: float, periods: int) -> NDArray[np.float64]:
    """One continuous polyline through all mirror images of the edge, left to right."""
    return mirrored_polyline(edge, np.pi / k, _copies(periods))


def _axes_labels(ax: Any, length_scale: float | None) -> None:
    unit = r" ($\mu$m)" if length_scale else ""
    ax.set_xlabel(f"$x${unit}")
    ax.set_ylabel(f"$y${unit}")


def _layout(width: float, height: float, rows: int) -> tuple[tuple[float, float], str]:
    """Figure size and aspect: true aspect unless the strip would be thinner than 0.9 in."""
    ax_w = 7.4  # inches of a 9 in wide figure left for the axes
    natural = ax_w * height / max(width, 1e-12)
    if natural >= 0.9:
        panel, aspect = min(natural, 4.0), "equal"
    else:
        panel, aspect = 1.2, "auto"
    return (9.0, rows * (panel + 0.6) + 0.4), aspect


def snapshot_figure(
    points: ArrayLike,
    triangles: ArrayLike,
    speed: ArrayLike,
    polarity: ArrayLike,
    edge: ArrayLike,
    k: float,
    length_scale: float | None = None,
    periods: int = 3,
    title: str | None = None,
    speed_label: str = "$|u|$",
    vmax: Mapping[str, float] | None = None,
    ylim: tuple[float, float] | None = None,
) -> Figure:
    """Figure with colour maps of :math:`|u|` (top) and :math:`|p|` (bottom) and the edge.

    Parameters
    ----------
    points : (N, 2) array
        Node coordinates in the half cell (dimensionless).
    triangles : (M, 3) or (M, 6) int array
        Linear or quadratic triangles (quadratic ones are split into four for drawing).
    speed, polarity : (N,) arrays
        :math:`|u|` and :math:`|p|` at the nodes.
    edge : (P, 2) array
        Edge points from :math:`x = 0` to :math:`x = \\pi/k`.
    k : float
        Wavenumber of the cell.
    length_scale : float, optional
        :math:`\\ell` in um: coordinates are multiplied by it and the axes say um.
    periods : int
        Number of wavelengths shown (default 3).
    title : str, optional
        Figure title (e.g. the time).
    speed_label : str
        Colour-bar label of the speed.
    vmax : mapping, optional
        Fixed colour limits ``{"speed": ..., "polarity": ...}`` (for movies).
    ylim : (float, float), optional
        Fixed vertical range in the plotted unit (for movies); default ``0 .. 1.05 max y``.

    Returns
    -------
    matplotlib.figure.Figure
        Not attached to pyplot (no global state); save it or render it.
    """
    pts = np.asarray(points, dtype=float)
    tris = np.asarray(triangles, dtype=np.int64)
    edge = np.asarray(edge, dtype=float)
    speed = np.asarray(speed, dtype=float)
    polarity = np.asarray(polarity, dtype=float)
    if speed.shape != (len(pts),) or polarity.shape != (len(pts),):
        raise ValueError("speed and polarity need one value per point")
    scale = float(length_scale) if length_scale else 1.0
    tri = _mirrored_triangulation(pts, tris, k, periods, scale)
    line = _mirrored_edge(edge, k, periods) * scale
    reps = 2 * periods
    width = 2 * periods * np.pi / k * scale
    height = max(float(np.nanmax(pts[:, 1])), float(np.nanmax(edge[:, 1]))) * scale
    vmax = dict(vmax or {})
    with _rc():
        figsize, aspect = _layout(width, ylim[1] if ylim else height, 2)
        fig = Figure(figsize=figsize, layout="constrained")
        axes = fig.subplots(2, 1, sharex=True)
        panels = [
            (speed, CMAP_SPEED, speed_label, vmax.get("speed")),
            (polarity, CMAP_POLARITY, "$|p|$", vmax.get("polarity", 1.0)),
        ]
        for ax, (vals, cmap, label, top) in zip(axes, panels, strict=True):
            im = ax.tripcolor(
                tri, np.tile(vals, reps), shading="gouraud", cmap=cmap, vmin=0.0, vmax=top
            )
            ax.plot(line[:, 0], line[:, 1], color="k", lw=1.0)
            ax.set_xlim(-width / 2, width / 2)
            ax.set_ylim(*(ylim or (0.0, 1.05 * height)))
            ax.set_aspect(aspect)
            ax.grid(False)
            fig.colorbar(im, ax=ax, label=label, fraction=0.03, pad=0.01)
            _axes_labels(ax, length_scale)
        axes[0].set_xlabel("")
        if title:
            fig.suptitle(title)
    return fig


def plot_snapshot(
    points: ArrayLike,
    triangles: ArrayLike,
    speed: ArrayLike,
    polarity: ArrayLike,
    edge: ArrayLike,
    k: float,
    path: str | Path,
    length_scale: float | None = None,
    periods: int = 3,
    title: str | None = None,
    **kwargs: Any,
) -> Path:
    """Save :func:`snapshot_figure` to ``path`` (PNG, PDF, ... by extension)."""
    fig = snapshot_figure(
        points, triangles, speed, polarity, edge, k, length_scale, periods, title, **kwargs
    )
    return _save(fig, path)


def plot_snapshot_file(
    vtu: str | Path,
    edge: ArrayLike,
    k: float,
    path: str | Path,
    length_scale: float | None = None,
    periods: int = 3,
    title: str | None = None,
    **kwargs: Any,
) -> Path:
    """:func:`plot_snapshot` of a ``.vtu`` snapshot (as written by :mod:`monolayer.io.vtk`)."""
    import meshio

    m = meshio.read(vtu)
    cells = m.cells[0]
    return plot_snapshot(
        m.points[:, :2],
        cells.data,
        m.point_data["|u|"],
        m.point_data["|p|"],
        edge,
        k,
        path,
        length_scale,
        periods,
        title,
        **kwargs,
    )


def edges_figure(
    edges_by_time: Mapping[float, ArrayLike],
    k: float,
    length_scale: float | None = None,
    periods: int = 3,
    time_label: str = "$t$",
    cmap: str = "viridis",
    tlim: tuple[float, float] | None = None,
    ylim: tuple[float, float] | None = None,
) -> Figure:
    """Figure of the edge curves at several times, coloured by time, mirrored.

    Parameters
    ----------
    edges_by_time : mapping of float to (P, 2) arrays
        Edge points (half cell) by time.
    k : float
        Wavenumber.
    length_scale : float, optional
        :math:`\\ell` in um (axes in um).
    periods : int
        Number of wavelengths shown.
    time_label : str
        Colour-bar label.
    cmap : str
        Colour map of the times.
    tlim, ylim : (float, float), optional
        Fixed time range of the colours and vertical range of the axes (for movies).
    """
    import matplotlib as mpl

    if not edges_by_time:
        raise ValueError("no edges to plot")
    times = sorted(edges_by_time)
    scale = float(length_scale) if length_scale else 1.0
    lines = [_mirrored_edge(np.asarray(edges_by_time[t], float), k, periods) * scale for t in times]
    width = 2 * periods * np.pi / k * scale
    height = max(float(np.nanmax(line[:, 1])) for line in lines)
    t0, t1 = tlim or (times[0], times[-1])
    norm = mpl.colors.Normalize(t0, t1 if t1 > t0 else t0 + 1)
    cm = mpl.colormaps[cmap]
    with _rc():
        figsize, aspect = _layout(width, ylim[1] if ylim else height, 1)
        fig = Figure(figsize=figsize, layout="constrained")
        ax = fig.subplots()
        for t, line in zip(times, lines, strict=True):
            ax.plot(line[:, 0], line[:, 1], color=cm(norm(t)), lw=1.0)
        ax.set_xlim(-width / 2, width / 2)
        ax.set_ylim(*(ylim or (0.0, 1.05 * height)))
        ax.set_aspect(aspect)
        fig.colorbar(mpl.cm.ScalarMappable(norm=norm, cmap=cm), ax=ax, label=time_label)
        _axes_labels(ax, length_scale)
    return fig


def plot_edges(
    edges_by_time: Mapping[float, ArrayLike],
    k: float,
    path: str | Path,
    length_scale: float | None = None,
    periods: int = 3,
    **kwargs: Any,
) -> Path:
    """Save :func:`edges_figure` to ``path``."""
    return _save(edges_figure(edges_by_time, k, length_scale, periods, **kwargs), path)


def _rc() -> Any:
    import matplotlib.pyplot as plt

    return plt.rc_context(RC)


def _save(fig: Figure, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with _rc():
        fig.savefig(path)
    return path
