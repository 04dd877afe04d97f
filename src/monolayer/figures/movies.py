"""Movies of the runs behind the figures (``monolayer figures --movies``).

Every frame is drawn from a cached :class:`~monolayer.figures.runner.RunRecord` (nothing is
recomputed): the edge at one output time, mirrored across :math:`x = 0` and
:math:`x = \\pi/k`, over the whole domain at true aspect (fixed axes, the earlier edges
faint), below it the true-aspect zoom on the current edge (:func:`~monolayer.figures.
panels.zoom_window`), and the edge's relief :math:`y - \\bar L` about the mean front,
stretched vertically (a thin layer's harmonics are seen there). A run whose fields were
sampled (the snapshot at its last time) ends on that snapshot, :math:`|u|` and :math:`|p|`
as in the figure. Files are mp4
(:func:`monolayer.plotting.movies.write_movie`; a GIF if ffmpeg is missing).
"""

from __future__ import annotations

import functools
import re
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.figure import Figure

from monolayer.figures.panels import SYMBOLS, _edge_line, draw_snapshot, zoom_window
from monolayer.figures.runner import RunRecord
from monolayer.plotting.style import CMAP_SPEED, RC

__all__ = ["movie_name", "run_movie"]

#: Frames per second; the last frame (the fields) is held for :data:`HOLD` frames.
FPS = 4.0
HOLD = 8


def movie_name(rec: RunRecord) -> str:
    """A stable file name of a run's movie: parameters, seed, final time, contact mode (a run
    shared by two figures has one movie)."""
    s = rec.spec
    parts = [
        f"Lambda{s.Lambda:g}",
        f"beta{s.beta:g}",
        f"alpha{s.alpha:.4g}",
        f"k{s.k:g}",
        f"L10{s.amplitude:g}" if not s.random_modes else f"random{s.random_modes}",
        f"t{s.t_end:g}",
        *([s.contact] if s.contact != "off" else []),
    ]
    return re.sub(r"[^A-Za-z0-9_.+-]", "", "_".join(parts)) + ".mp4"


def _title(rec: RunRecord, t: float) -> str:
    s = rec.spec
    params = ", ".join(
        f"{SYMBOLS[n]} = {getattr(s, n):.4g}" for n in ("Lambda", "beta", "alpha", "k")
    )
    seed = f"L₁,₀ = {s.amplitude:g}" if not s.random_modes else f"random modes 1..{s.random_modes}"
    return f"{params}, {seed}:  t = {t:.4g} (run {rec.status} at t = {rec.t_last:.6g})"


#: Width of a frame and the height range of each of its two panels (inches).
FRAME_WIDTH = 9.0
PANEL_HEIGHT = (0.9, 4.0)
#: Height of the third panel: the edge's relief about the mean front, stretched.
RELIEF_HEIGHT = 1.3


def _layout(rec: RunRecord, n_wavelengths: int) -> tuple[float, float]:
    """Heights (inches) of the whole-domain and zoom panels, from their true aspect (the
    zoom's over every frame), so a wide thin strip is not padded with white."""
    width = np.pi / rec.spec.k
    span = 2 * n_wavelengths * width
    top = max(float(np.nanmax(e[:, 1])) for e in rec.edges.values())
    zoom = 0.0
    for e in rec.edges.values():
        win = zoom_window(
            float(np.nanmin(e[:, 1])), float(np.nanmax(e[:, 1])), top, width, n_wavelengths
        )
        zoom = max(zoom, (win.y1 - win.y0) / (win.x1 - win.x0))
    inner = FRAME_WIDTH - 1.0
    lo, hi = PANEL_HEIGHT
    return float(np.clip(inner * 1.05 * top / span, lo, hi)), float(np.clip(inner * zoom, lo, hi))


def _edge_frame(rec: RunRecord, i: int, n_wavelengths: int, heights: tuple[float, float]) -> Figure:
    """Frame ``i``: the edges up to the i-th time over the whole domain, and the zoom."""
    import matplotlib.pyplot as plt

    width = np.pi / rec.spec.k
    times = sorted(rec.edges)
    top = max(float(np.nanmax(e[:, 1])) for e in rec.edges.values())
    x0, x1 = -width, (2 * n_wavelengths - 1) * width
    cm = matplotlib.colormaps[CMAP_SPEED]
    with plt.rc_context(RC):  # type: ignore[arg-type]
        fig = Figure(
            figsize=(FRAME_WIDTH, sum(heights) + RELIEF_HEIGHT + 2.4), layout="constrained"
        )
        whole, zoom, relief = fig.subplots(3, 1, height_ratios=[*heights, RELIEF_HEIGHT])
        for j, t in enumerate(times[: i + 1]):
            ex, ey = _edge_line(rec.edges[t], width, n_wavelengths)
            last = j == i
            whole.plot(
                ex,
                ey,
                color="k" if last else cm(j / max(1, len(times) - 1)),
                lw=1.0 if last else 0.6,
                alpha=1.0 if last else 0.5,
            )
        whole.set_xlim(x0, x1)
        whole.set_ylim(0.0, 1.05 * top)
        whole.set_aspect("equal", adjustable="box")
        whole.set_title("whole domain (true aspect), earlier edges faint", fontsize=8)
        edge = rec.edges[times[i]]
        ex, ey = _edge_line(edge, width, n_wavelengths)
        win = zoom_window(
            float(np.nanmin(edge[:, 1])), float(np.nanmax(edge[:, 1])), top, width, n_wavelengths
        )
        zoom.plot(ex, ey, color="k", lw=1.0)
        zoom.fill_between(ex, 0.0, ey, color=cm(0.55), alpha=0.25, lw=0)
        zoom.set_xlim(win.x0, win.x1)
        zoom.set_ylim(win.y0, win.y1)
        zoom.set_aspect("equal", adjustable="box")
        zoom.set_title("zoom on the edge (true aspect)", fontsize=8)
        mean = float(np.interp(times[i], rec.t, rec.L_mean)) if rec.t.size else 0.0
        relief.plot(ex, ey - mean, color="k", lw=1.0)
        relief.set_xlim(x0, x1)
        relief.set_ylabel(r"$y - \bar L$")
        relief.set_title(
            "relief of the edge about the mean front (stretched vertically)", fontsize=8
        )
        for ax in (whole, zoom, relief):
            for j in range(1, 2 * n_wavelengths):
                ax.axvline((j - 1) * width, color="0.6", lw=0.4, ls=":")
            ax.set_xlabel("$x$")
        whole.set_ylabel("$y$")
        zoom.set_ylabel("$y$")
        fig.suptitle(_title(rec, times[i]), fontsize=9)
    return fig


def _field_frame(rec: RunRecord, n_wavelengths: int, heights: tuple[float, float]) -> Figure:
    """The last frame: |u| and |p| of the sampled snapshot (the frames' size)."""
    import matplotlib.pyplot as plt

    with plt.rc_context(RC):  # type: ignore[arg-type]
        fig = Figure(
            figsize=(FRAME_WIDTH, sum(heights) + RELIEF_HEIGHT + 2.4), layout="constrained"
        )
        ax = fig.subplots(1, 1)
        draw_snapshot(ax, rec, fields=("u", "p"), n_wavelengths=n_wavelengths, fig=fig)
        ax.set_xlabel("$x$")
        ax.set_ylabel("$y$")
        ax.set_title("|u| (left) and |p| (right) at the last time", fontsize=8)
        fig.suptitle(_title(rec, max(rec.fields)), fontsize=9)
    return fig


def run_movie(
    rec: RunRecord, path: str | Path, n_wavelengths: int = 1, dpi: float = 90.0
) -> Path | None:
    """Write the movie of one run (edges at every output time, then the fields if sampled).

    Returns the file written (mp4, or GIF without ffmpeg), ``None`` for a run without two
    edges.
    """
    from monolayer.plotting.movies import render_frame, write_movie

    if not rec.usable or len(rec.edges) < 2:
        return None
    heights = _layout(rec, n_wavelengths)
    frames: list[object] = [
        (lambda i=i: _edge_frame(rec, i, n_wavelengths, heights)) for i in range(len(rec.edges))
    ]
    if rec.fields:
        last = functools.cache(lambda: render_frame(_field_frame(rec, n_wavelengths, heights), dpi))
        frames += [last] * HOLD  # drawn once, held
    return write_movie(frames, path, fps=FPS, dpi=dpi)
