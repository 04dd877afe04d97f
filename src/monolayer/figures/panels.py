"""Drawing helpers shared by the figure modules (they read results; no physics here).

* :func:`overlay_amplitude` - filled circles of a nonlinear :math:`L_1(t)/L_{1,0}` on a
  linear-theory panel, or a visible note when the run is unavailable;
* :func:`draw_snapshot` - the edge of a run mirrored across :math:`x = 0` and
  :math:`x = \\pi/k` (several wavelengths), filled with :math:`|u|` and/or :math:`|p|` when
  the fields were sampled, else the edge curves at several times;
* :func:`note` - a boxed message on a panel.
"""

from __future__ import annotations

import textwrap

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure, SubFigure
from matplotlib.tri import Triangulation

from monolayer.figures.runner import SUBDIVISION_TRIANGLES, RunRecord
from monolayer.plotting.mirror import mirror_images, mirrored_polyline
from monolayer.plotting.style import CMAP_POLARITY, CMAP_SPEED

__all__ = ["note", "overlay_amplitude", "draw_snapshot", "panel_label", "unavailable_reason"]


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
        who = f"{name}={getattr(rec.spec, name):.4g}"
        if not rec.usable:
            lines.append(f"{who}: nonlinear run unavailable: {unavailable_reason(rec)}")
        elif rec.status in ("failed", "stopped"):
            lines.append(
                f"{who}: run {rec.status} at t={rec.t_last:.3g} of "
                f"{rec.spec.t_end:.4g} ({unavailable_reason(rec)})"
            )
    if lines:
        note(ax, "; ".join(dict.fromkeys(lines)), loc=loc, width=60)


def _copies(n_wavelengths: int) -> range:
    """Mirror copies covering [-W, (2n - 1) W]: the half cell, its image across x = 0, ..."""
    return range(-1, 2 * n_wavelengths - 1)


def _edge_line(edge: np.ndarray, width: float, n_wavelengths: int) -> tuple[np.ndarray, ...]:
    dx = np.diff(edge[:, 0])
    if np.all(dx <= 0) and np.any(dx < 0):
        edge = edge[::-1]  # a graph stored right to left: draw it left to right
    line = mirrored_polyline(edge, width, _copies(n_wavelengths))
    return line[:, 0], line[:, 1]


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
) -> str:
    """Draw the run's last snapshot; returns what was drawn ("fields", "edges" or "none").

    With ``fields = ("u", "p")`` the left half of the copies shows :math:`|u|` and the right
    half :math:`|p|`, each with its colour bar.
    """
    value_scale = value_scale or {}
    cbar_labels = cbar_labels or {"u": r"$|\mathbf{u}|$", "p": r"$|\mathbf{p}|$"}
    width = np.pi / rec.spec.k
    if not rec.usable:
        note(ax, f"nonlinear run unavailable: {unavailable_reason(rec)}", loc="upper left")
        ax.set_xlim(-width * length_scale, (2 * n_wavelengths - 1) * width * length_scale)
        return "none"
    s = length_scale
    t_snap = max(rec.fields) if rec.fields else None
    drawn = "edges"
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
            m = ax.tripcolor(tri, vs, shading="gouraud", cmap=cmap, rasterized=True)
            if fig is not None:
                fig.colorbar(m, ax=ax, label=cbar_labels[name], shrink=0.85, pad=0.01)
        drawn = "fields"
        t_edge = min(rec.edges, key=lambda t: abs(t - t_snap)) if rec.edges else None
        if t_edge is not None:
            ex, ey = _edge_line(rec.edges[t_edge], width, n_wavelengths)
            ax.plot(ex * s, ey * s, color="k", lw=0.6)
    else:
        times = sorted(rec.edges)
        pick = [times[i] for i in np.unique(np.linspace(0, len(times) - 1, n_edges).astype(int))]
        cm = __import__("matplotlib").colormaps[CMAP_SPEED]
        for i, t in enumerate(pick):
            ex, ey = _edge_line(rec.edges[t], width, n_wavelengths)
            ax.plot(
                ex * s, ey * s, color=cm(i / max(1, len(pick) - 1)), lw=1.0, label=f"t = {t:.3g}"
            )
        ax.legend(fontsize=6, loc="lower right")
        note(ax, "fields not sampled: edge curves only", loc="upper left")
    for j in range(1, 2 * n_wavelengths):
        ax.axvline((j - 1) * width * s, color="w" if drawn == "fields" else "0.7", lw=0.3, ls=":")
    ax.set_xlim(-width * s, (2 * n_wavelengths - 1) * width * s)
    y_top = max(float(np.nanmax(e[:, 1])) for e in rec.edges.values()) if rec.edges else 1.0
    ax.set_ylim(0, 1.05 * y_top * s)
    ratio = y_top / (2 * n_wavelengths * width)
    if ratio >= 0.25:
        ax.set_aspect("equal", adjustable="box")
    else:  # a long flat front: keep it readable and say so
        ax.text(
            0.99,
            0.01,
            f"not to scale: height/width = {ratio:.2g}",
            transform=ax.transAxes,
            ha="right",
            va="bottom",
            fontsize=6.5,
            color="w" if drawn == "fields" else "k",
        )
    ax.grid(False)
    return drawn
