"""Drawing helpers shared by the figure modules (they read results; no physics here).

* :func:`overlay_amplitude` - filled circles of a nonlinear :math:`L_1(t)/L_{1,0}` on a
  linear-theory panel, or a visible note when the run is unavailable;
* :func:`draw_snapshot` - the edge of a run mirrored across :math:`x = 0` and
  :math:`x = \\pi/k` (several wavelengths), filled with :math:`|u|` and/or :math:`|p|` when
  the fields were sampled, else the edge curves at several times: a true-aspect zoom on the
  edge region (:func:`zoom_window`) with an inset of the whole domain;
* :func:`field_norm`, :func:`shared_colorbar` - one labelled colour scale for several panels;
* :func:`draw_mode_history`, :func:`draw_spectra` - the harmonics of a run's edge over time;
* :func:`note` - a boxed message on a panel.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from typing import TYPE_CHECKING

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.cm import ScalarMappable
from matplotlib.colors import LogNorm, Normalize
from matplotlib.figure import Figure, SubFigure
from matplotlib.patches import Rectangle
from matplotlib.ticker import MaxNLocator
from matplotlib.tri import Triangulation

from monolayer.figures.runner import SUBDIVISION_TRIANGLES, RunRecord
from monolayer.plotting.mirror import mirror_images, mirrored_polyline
from monolayer.plotting.style import CMAP_POLARITY, CMAP_SPEED

if TYPE_CHECKING:
    from monolayer.figures.harmonics import HarmonicSummary

__all__ = [
    "FIELD_LABELS",
    "SYMBOLS",
    "ZoomWindow",
    "draw_mode_history",
    "draw_snapshot",
    "draw_spectra",
    "field_norm",
    "note",
    "shared_colorbar",
    "status_text",
    "overlay_amplitude",
    "panel_label",
    "unavailable_reason",
    "zoom_window",
]


#: The paper's symbols of the run parameters (titles, notes).
SYMBOLS = {"Lambda": "Λ", "beta": "β", "alpha": "α", "k": "k", "Ca": "Ca"}
#: Colour-bar labels of the sampled fields.
FIELD_LABELS = {"u": r"$|\mathbf{u}|$", "p": r"$|\mathbf{p}|$"}


def panel_label(ax: Axes, letter: str) -> None:
    """``(a)``, ``(b)``, ... in the upper left corner, as in the paper."""
    ax.text(
        -0.02,
        1.02,
        f"({letter})",
        transform=ax.transAxes,
        ha="right",
        va="bottom",
        fontweight="bold",
    )


def note(ax: Axes, text: str, loc: str = "lower right", width: int = 48) -> None:
    """A visible boxed note (e.g. "nonlinear run unavailable: ...") on a panel."""
    x, ha = (0.98, "right") if "right" in loc else (0.02, "left")
    y, va = (0.02, "bottom") if "lower" in loc else (0.98, "top")
    ax.text(
        x,
        y,
        textwrap.fill(text, width),
        transform=ax.transAxes,
        ha=ha,
        va=va,
        fontsize=6.5,
        color="0.15",
        zorder=10,
        bbox={"boxstyle": "round,pad=0.3", "fc": "#fff4d6", "ec": "#c9a227", "lw": 0.6},
    )


def unavailable_reason(rec: RunRecord) -> str:
    """Short reason a run has no usable data."""
    msg = rec.message.splitlines()[0] if rec.message else rec.status
    return msg[:160]


def overlay_amplitude(
    ax: Axes, rec: RunRecord, color: str, label: str | None = None, time_scale: float = 1.0
) -> bool:
    """Filled circles of the run's :math:`L_1(t)/L_{1,0}`; returns False if none drawn."""
    if not rec.usable:
        return False
    a = rec.amplitude_ratio()
    ok = np.isfinite(a) & (a > 0)
    ax.plot(
        rec.t[ok] * time_scale,
        a[ok],
        "o",
        color=color,
        ms=4,
        mec="k",
        mew=0.4,
        label=label,
        zorder=5,
    )
    return True


def nonlinear_notes(
    ax: Axes, recs: list[RunRecord], loc: str = "lower right", name: str = "k"
) -> None:
    """One note listing the runs that are unavailable or ended before their final time.

    ``name`` is the parameter that tells the runs of a panel apart (``"k"`` or ``"alpha"``).
    """
    lines = []
    for rec in recs:
        who = f"{SYMBOLS.get(name, name)} = {getattr(rec.spec, name):.4g}"
        if not rec.usable:
            lines.append(f"{who}: nonlinear run unavailable: {unavailable_reason(rec)}")
        elif rec.status in ("failed", "stopped"):
            lines.append(
                f"{who}: run {rec.status} at t = {rec.t_last:.6g} of "
                f"{rec.spec.t_end:.6g} ({unavailable_reason(rec)})"
            )
    if lines:
        note(ax, "; ".join(dict.fromkeys(lines)), loc=loc, width=60)


def status_text(rec: RunRecord) -> str:
    """How a run ended, in a few words: "reached the end", "stopped: wall-time limit",
    "failed: remesh", ... (for titles)."""
    if not rec.usable:
        return "no data"
    if rec.status == "reached_end":
        return "reached the end"
    msg = rec.message.lower()
    why = (
        "wall-time limit"
        if "wall_time_limit" in msg or "wall-time" in msg
        else "remesh failed"
        if "mesh" in msg
        else "singular edge"
        if "singular" in msg
        else "contact"
        if "contact" in msg
        else ""
    )
    return f"{rec.status}: {why}" if why else rec.status


def _copies(n_wavelengths: int) -> range:
    """Mirror copies covering [-W, (2n - 1) W]: the half cell, its image across x = 0, ..."""
    return range(-1, 2 * n_wavelengths - 1)


def _edge_line(edge: np.ndarray, width: float, n_wavelengths: int) -> tuple[np.ndarray, ...]:
    dx = np.diff(edge[:, 0])
    if np.all(dx <= 0) and np.any(dx < 0):
        edge = edge[::-1]  # a graph stored right to left: draw it left to right
    line = mirrored_polyline(edge, width, _copies(n_wavelengths))
    return line[:, 0], line[:, 1]


#: Smallest height/width of a snapshot's zoom window (equal aspect): a panel of a wide, thin
#: layer stays a readable strip instead of a hairline.
ZOOM_MIN_ASPECT = 0.05
#: Height/width the zoom window aims for when choosing between one and all wavelengths.
ZOOM_TARGET_ASPECT = 0.5
#: Margin above the highest crest and below the lowest trough, as a fraction of their distance.
ZOOM_PAD = 0.15


@dataclass(frozen=True)
class ZoomWindow:
    """The zoomed region of a snapshot (data coordinates) and the whole domain around it."""

    x0: float
    x1: float
    y0: float
    y1: float
    full_x0: float
    full_x1: float
    top: float

    @property
    def whole(self) -> bool:
        """The window already shows the whole domain (no inset needed)."""
        return (
            self.x0 <= self.full_x0 + 1e-9
            and self.x1 >= self.full_x1 - 1e-9
            and self.y0 <= 1e-9
            and self.y1 >= self.top
        )


def zoom_window(
    y_min: float, y_max: float, top: float, width: float, n_wavelengths: int
) -> ZoomWindow:
    """The edge region a snapshot panel shows at equal aspect (unscaled lengths).

    The mirrored range is :math:`-W \\le x \\le (2n - 1)W` (:math:`W = \\pi/k`, ``n``
    wavelengths); the edge lies in :math:`y_{min} \\le y \\le y_{max}` and the domain in
    :math:`0 \\le y \\le` ``top``. The rule:

    * height :math:`h = (1 + 2p)(y_{max} - y_{min})` with :math:`p` = :data:`ZOOM_PAD`;
    * width :math:`h` / :data:`ZOOM_TARGET_ASPECT`, clipped to between one wavelength
      :math:`2W` and the whole mirrored range :math:`2nW`, plus half a cell :math:`W/2` on
      each side when that is still inside the range (so the crests and troughs on the
      mirror lines at its ends are seen whole), centred on the range;
    * the window runs from :math:`p (y_{max} - y_{min})` below the lowest trough to as much
      above the highest crest, but is at least :data:`ZOOM_MIN_ASPECT` times its width tall
      (grown downwards first, never below :math:`y = 0`; above the crest only when the
      whole layer is thinner than that).
    """
    full_x0, full_x1 = -width, (2 * n_wavelengths - 1) * width
    extent = max(y_max - y_min, 1e-12)
    pad = ZOOM_PAD * extent
    w = float(np.clip((extent + 2 * pad) / ZOOM_TARGET_ASPECT, 2 * width, full_x1 - full_x0))
    if w < full_x1 - full_x0:  # half a cell more on each side: the extrema at its ends whole
        w = min(w + width, full_x1 - full_x0)
    xc = 0.5 * (full_x0 + full_x1)
    y0, y1 = max(0.0, y_min - pad), y_max + pad
    h_min = ZOOM_MIN_ASPECT * w
    if y1 - y0 < h_min:
        y0 = max(0.0, y1 - h_min)
        y1 = y0 + h_min
    return ZoomWindow(xc - w / 2, xc + w / 2, y0, y1, full_x0, full_x1, top)


def _draw_content(
    ax: Axes,
    rec: RunRecord,
    fields: tuple[str, ...],
    n_wavelengths: int,
    s: float,
    value_scale: dict[str, float],
    n_edges: int,
    norms: dict[str, Normalize] | None = None,
) -> tuple[str, dict[str, object], float]:
    """Fields (or edge curves) of the run's last snapshot on ``ax``.

    Returns what was drawn, the field mappables by name and the time of the zoomed edge.
    """
    width = np.pi / rec.spec.k
    t_snap = max(rec.fields) if rec.fields else None
    mappables: dict[str, object] = {}
    if t_snap is not None:
        f = rec.fields[t_snap]
        copies_x = mirror_images(f["x"], width, _copies(n_wavelengths))
        ncop = len(copies_x)
        groups = (
            {fields[0]: range(ncop)}
            if len(fields) == 1
            else {fields[0]: range(ncop // 2), fields[1]: range(ncop // 2, ncop)}
        )
        for name, idx in groups.items():
            xs = np.concatenate([copies_x[i] for i in idx]).ravel() * s
            ys = np.concatenate([f["y"]] * len(idx)).ravel() * s
            vs = np.concatenate([f[name]] * len(idx)).ravel() * value_scale.get(name, 1.0)
            base = np.arange(xs.size).reshape(-1, 6)
            tri = Triangulation(xs, ys, base[:, SUBDIVISION_TRIANGLES].reshape(-1, 3))
            cmap = CMAP_SPEED if name == "u" else CMAP_POLARITY
            norm = (norms or {}).get(name)
            if isinstance(norm, LogNorm):  # |u| = 0 on the mirror corners: clip to the floor
                vs = np.maximum(vs, float(norm.vmin or 0.0))
            mappables[name] = ax.tripcolor(
                tri, vs, shading="gouraud", cmap=cmap, norm=norm, rasterized=True
            )
        if rec.edges:
            t_edge = min(rec.edges, key=lambda t: abs(t - t_snap))
            ex, ey = _edge_line(rec.edges[t_edge], width, n_wavelengths)
            ax.plot(ex * s, ey * s, color="k", lw=0.6)
        return "fields", mappables, t_snap
    times = sorted(rec.edges)
    pick = [times[i] for i in np.unique(np.linspace(0, len(times) - 1, n_edges).astype(int))]
    cm = matplotlib.colormaps[CMAP_SPEED]
    for i, t in enumerate(pick):
        ex, ey = _edge_line(rec.edges[t], width, n_wavelengths)
        ax.plot(ex * s, ey * s, color=cm(i / max(1, len(pick) - 1)), lw=1.0, label=f"t = {t:.3g}")
    return "edges", mappables, times[-1]


def _inset_corner(edge: np.ndarray, win: ZoomWindow, width: float, n_wavelengths: int) -> str:
    """ "left" or "right": the lower corner of the zoom where the edge is higher (more bulk)."""
    ex, ey = _edge_line(edge, width, n_wavelengths)
    span = win.x1 - win.x0
    left = (ex >= win.x0) & (ex <= win.x0 + 0.3 * span)
    right = (ex <= win.x1) & (ex >= win.x1 - 0.3 * span)
    lo_left = float(np.min(ey[left])) if left.any() else np.inf
    lo_right = float(np.min(ey[right])) if right.any() else np.inf
    return "left" if lo_left >= lo_right else "right"


def draw_snapshot(
    ax: Axes,
    rec: RunRecord,
    fields: tuple[str, ...] = ("u",),
    n_wavelengths: int = 2,
    length_scale: float = 1.0,
    value_scale: dict[str, float] | None = None,
    cbar_labels: dict[str, str] | None = None,
    fig: Figure | SubFigure | None = None,
    n_edges: int = 5,
    norms: dict[str, Normalize] | None = None,
) -> str:
    """Draw the run's last snapshot; returns what was drawn ("fields", "edges" or "none").

    The panel shows the edge region at equal aspect (true shape), the window chosen by
    :func:`zoom_window` from the last edge: at least one wavelength and at most the
    ``n_wavelengths`` mirrored ones wide, from a little below the lowest trough to a little
    above the highest crest (at least :data:`ZOOM_MIN_ASPECT` times its width tall). An inset
    in a lower corner (the one where the edge is higher) shows the whole mirrored domain
    :math:`0 \\le y \\le \\max L` at equal aspect with a rectangle marking the zoomed region;
    it is left out when the window already is the whole domain. With
    ``fields = ("u", "p")`` the left half of the copies shows :math:`|u|` and the right half
    :math:`|p|`, each with its colour bar when ``fig`` is given; ``norms`` fixes the colour
    scale of a field (e.g. one scale shared by several panels, :func:`field_norm`, with one
    :func:`shared_colorbar`). Without sampled fields the edge curves at ``n_edges`` times
    are drawn (the zoom follows the last one).
    """
    value_scale = value_scale or {}
    cbar_labels = cbar_labels or {"u": r"$|\mathbf{u}|$", "p": r"$|\mathbf{p}|$"}
    width = np.pi / rec.spec.k
    s = length_scale
    if not rec.usable or not rec.edges:
        reason = unavailable_reason(rec) if not rec.usable else "no edge recorded"
        note(ax, f"nonlinear run unavailable: {reason}", loc="upper left")
        ax.set_xlim(-width * s, (2 * n_wavelengths - 1) * width * s)
        return "none"
    drawn, mappables, t_zoom = _draw_content(
        ax, rec, fields, n_wavelengths, s, value_scale, n_edges, norms
    )
    if fig is not None:
        for name, m in mappables.items():
            cb = fig.colorbar(m, ax=ax, label=cbar_labels[name], shrink=0.85, pad=0.01)  # type: ignore[arg-type]
            cb.ax.yaxis.set_major_locator(MaxNLocator(4))
            cb.ax.tick_params(labelsize=7)
    edge = rec.edges[min(rec.edges, key=lambda t: abs(t - t_zoom))]
    top = max(float(np.nanmax(e[:, 1])) for e in rec.edges.values())
    win = zoom_window(
        float(np.nanmin(edge[:, 1])), float(np.nanmax(edge[:, 1])), top, width, n_wavelengths
    )
    line = "w" if drawn == "fields" else "0.7"
    for j in range(1, 2 * n_wavelengths):
        ax.axvline((j - 1) * width * s, color=line, lw=0.3, ls=":")
    ax.set_xlim(win.x0 * s, win.x1 * s)
    ax.set_ylim(win.y0 * s, win.y1 * s)
    ax.set_aspect("equal", adjustable="box")
    ax.grid(False)
    if drawn == "edges":
        ax.legend(
            fontsize=6,
            title="fields not sampled:\nedge curves only",
            title_fontsize=6,
            loc="upper left",
            bbox_to_anchor=(1.01, 1.0),
        )
    if not win.whole:
        side = _inset_corner(edge, win, width, n_wavelengths)
        bounds = [0.01, 0.04, 0.2, 0.9] if side == "left" else [0.79, 0.04, 0.2, 0.9]
        ins = ax.inset_axes(bounds)
        _draw_content(ins, rec, fields, n_wavelengths, s, value_scale, n_edges, norms)
        ins.set_xlim(win.full_x0 * s, win.full_x1 * s)
        ins.set_ylim(0.0, 1.02 * win.top * s)
        ins.set_aspect("equal", adjustable="box")
        ins.set_anchor("SW" if side == "left" else "SE")
        ins.set_xticks([])
        ins.set_yticks([])
        ins.grid(False)
        ins.set_facecolor("w")
        for sp in ins.spines.values():
            sp.set_visible(True)
            sp.set_color("w" if drawn == "fields" else "0.3")
            sp.set_linewidth(0.8)
        ins.add_patch(
            Rectangle(
                (win.x0 * s, win.y0 * s),
                (win.x1 - win.x0) * s,
                (win.y1 - win.y0) * s,
                fill=False,
                ec="r",
                lw=0.9,
            )
        )
    return drawn


def field_norm(
    recs: list[RunRecord],
    name: str,
    *,
    log: bool = False,
    value_scale: float = 1.0,
    decades: float = 2.5,
) -> Normalize:
    """One colour scale of the field ``name`` ("u" or "p") over the last snapshots of
    ``recs``: linear from 0 to the largest value, or logarithmic over ``decades`` below it
    (``log``: for panels whose values differ by orders of magnitude). ``|p|`` is on
    :math:`[0, 1]` (unit polarity at the edge) unless a value exceeds it."""
    top = 0.0
    for rec in recs:
        if rec.fields:
            v = rec.fields[max(rec.fields)][name]
            if v.size:
                top = max(top, float(np.nanmax(v)) * value_scale)
    if name == "p":
        top = max(top, 1.0)
    top = top if top > 0 else 1.0
    if log:
        return LogNorm(vmin=top * 10.0**-decades, vmax=top)
    return Normalize(vmin=0.0, vmax=top)


def shared_colorbar(
    fig: Figure | SubFigure,
    axes: list[Axes],
    name: str,
    norm: Normalize,
    label: str | None = None,
    **kwargs: object,
) -> object:
    """One labelled colour bar of the field ``name`` for the panels ``axes`` drawn with
    ``norm`` (:func:`field_norm`)."""
    cmap = CMAP_SPEED if name == "u" else CMAP_POLARITY
    text = label or FIELD_LABELS[name]
    if isinstance(norm, LogNorm):
        text += " (log scale)"
    opts: dict[str, object] = {"shrink": 0.9, "pad": 0.01, **kwargs}
    cb = fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=axes, label=text, **opts)  # type: ignore[arg-type]
    cb.ax.tick_params(labelsize=7)
    return cb


def draw_mode_history(ax: Axes, h: HarmonicSummary, modes: tuple[int, ...] = (1, 2, 3)) -> None:
    """:math:`|a_m|(t)` of a run's edge (:class:`~monolayer.figures.harmonics.
    HarmonicSummary`): the given modes, and the largest harmonic of the band (its ``m`` is
    written at its last point)."""
    hs = h
    for i, m in enumerate(modes):
        if m < hs.amplitudes.shape[1]:
            ax.plot(hs.t, hs.amplitudes[:, m], color=f"C{i}", label=f"$|a_{m}|$")
    ax.plot(hs.t, hs.harmonic, "k.-", ms=3, lw=0.8, label=r"largest $|a_m|$, $m \geq 2$")
    ok = np.flatnonzero(np.isfinite(hs.harmonic))
    if ok.size:
        i = int(ok[-1])
        ax.annotate(
            f"m = {hs.harmonic_m[i]:.0f}",
            (hs.t[i], hs.harmonic[i]),
            textcoords="offset points",
            xytext=(-4, 6),
            ha="right",
            fontsize=7,
        )
    ax.set_yscale("log")
    ax.set_xlabel("$t$")
    ax.set_ylabel("$|a_m|$")


def draw_spectra(ax: Axes, h: HarmonicSummary, n_times: int = 5) -> None:
    """The edge spectrum :math:`|a_m|` against :math:`k_m` at ``n_times`` times of a run,
    with the most amplified short-time wavenumber :math:`k_{S,m}` dashed."""
    hs = h
    ok = np.flatnonzero(np.isfinite(hs.amplitudes[:, 1]))
    if not ok.size:
        return
    pick = ok[np.unique(np.linspace(0, ok.size - 1, n_times).astype(int))]
    cm = matplotlib.colormaps[CMAP_SPEED]
    k = hs.wavenumbers
    band = (np.arange(k.size) >= 1) & (k <= hs.k_max)
    for j, i in enumerate(pick):
        ax.plot(
            k[band],
            hs.amplitudes[i, band],
            ".-",
            ms=2.5,
            lw=0.8,
            color=cm(j / max(1, len(pick) - 1)),
            label=f"t = {hs.t[i]:.6g}",
        )
    if np.isfinite(hs.k_sm):
        ax.axvline(hs.k_sm, color="k", ls="--", lw=0.7, label=r"$k_{S,m}$")
    ax.set_yscale("log")
    ax.set_xlabel(r"$k_m = m k$")
    ax.set_ylabel("$|a_m|$")
