"""Morphology diagram: the class of each run of a ``morphology`` sweep on its parameter grid.

The figure reads a sweep's ``results.nc`` (kind ``morphology``, two swept parameters among
``Lambda``, ``beta``, ``alpha``); the classes come from
:mod:`monolayer.analysis.morphology`. The wetting-dewetting transition of the linear
theory, :math:`\\alpha = \\alpha_c(\\Lambda, \\beta)` at :math:`L_0 = 1`
(:func:`monolayer.baseflow.critical_alpha`, paper eq. criticalalpha), is drawn over it as
the reference the retracting region is compared with.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.patches import Patch

from monolayer.analysis.morphology import MORPHOLOGIES
from monolayer.plotting.style import figure, save

__all__ = ["plot_morphology", "plot_morphology_runs", "CLASS_COLOURS"]

#: Colour of each class code (-2: no result, the job failed or has not run).
CLASS_COLOURS = {
    -2: "#ffffff",
    -1: "#bdbdbd",
    0: "#4575b4",
    1: "#91cf60",
    2: "#f46d43",
}

_SYMBOLS = {"Lambda": r"$\Lambda$", "beta": r"$\beta$", "alpha": r"$\alpha$", "k": "$k$"}
_TEXT = {"Lambda": "Λ", "beta": "β", "alpha": "α", "k": "k"}


def _scale(values: np.ndarray, log: bool) -> np.ndarray:
    return np.log(values) if log else np.asarray(values, dtype=float)


def _to_index(v: np.ndarray, values: np.ndarray, log: bool) -> np.ndarray:
    """Position of parameter values on an axis with one unit per grid value: piecewise
    linear between the grid values (in the logarithm on a log axis), extended linearly
    with the end spacings."""
    g, w = _scale(values, log), _scale(np.asarray(v, dtype=float), log)
    i = np.arange(len(g), dtype=float)
    if len(g) == 1:
        return np.zeros_like(w)
    out = np.interp(w, g, i)
    lo, hi = w < g[0], w > g[-1]
    out[lo] = (w[lo] - g[0]) / (g[1] - g[0])
    out[hi] = len(g) - 1 + (w[hi] - g[-1]) / (g[-1] - g[-2])
    return out


def _axes(ds: xr.Dataset, x: str | None, y: str | None) -> tuple[str, str]:
    dims = list(ds["morphology"].dims)
    if len(dims) != 2:
        raise ValueError(
            f"a morphology diagram needs two swept parameters, the dataset has {dims} "
            "(select one value of the others first, e.g. ds.sel(k=0.5))"
        )
    if x is None:
        x = "beta" if "beta" in dims else dims[1]
    if y is None:
        y = next(d for d in dims if d != x)
    if {x, y} != set(dims):
        raise ValueError(f"x and y must be the swept parameters {dims}, got {x!r}, {y!r}")
    return x, y


def _fixed(ds: xr.Dataset, name: str) -> float | None:
    if name in ds.coords and ds[name].size == 1:
        return float(ds[name])
    value = ds.attrs.get(name)
    return None if value is None else float(value)


def plot_morphology(
    results: xr.Dataset | str | Path,
    path: str | Path,
    *,
    x: str | None = None,
    y: str | None = None,
    critical: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
    annotate: bool = True,
) -> Path:
    """Draw the morphology diagram of a ``morphology`` sweep.

    Each job is a cell of equal size (the axes count grid values and are labelled with
    them; between them a curve is placed piecewise linearly, in :math:`\\ln\\Lambda` for
    :math:`\\Lambda`), coloured by its class (blue retracting, green harmonic,
    orange tip-splitting, grey unclassified, white no result), with the finger count per
    seeded wavelength :math:`2\\pi/k` written in it (for the spreading classes), "split"
    where a spreading sheet was cut through at a trough (``midline_splits`` > 0), and the time
    reached where the run stopped before ``t_end`` (``L_max``, a contact). The
    linear-theory transition :math:`\\alpha = \\alpha_c(\\Lambda, \\beta)` is overlaid: on
    an :math:`(\\alpha, \\beta)` diagram the curve :math:`\\alpha_c(\\Lambda, \\beta)` at
    the sweep's fixed :math:`\\Lambda`, on a :math:`(\\Lambda, \\beta)` diagram the contour
    :math:`\\alpha_c(\\Lambda, \\beta) = \\alpha` at its fixed :math:`\\alpha` (retracting
    on the side where :math:`\\alpha < \\alpha_c`).

    Parameters
    ----------
    results
        The sweep's dataset or the path of its ``results.nc``: variables ``morphology``,
        ``fingers``, ``t_final`` on two swept dimensions; the other parameters in its
        attributes.
    path
        Output picture (PNG or PDF by extension).
    x, y
        Swept parameters on the horizontal and vertical axes (default: ``beta``
        horizontal); the values are drawn in increasing order.
    critical
        :math:`\\alpha_c(\\Lambda, \\beta)` (default
        :func:`monolayer.baseflow.critical_alpha` at :math:`L_0 = 1`).
    annotate
        Write the finger counts and early stopping times in the cells.

    Returns
    -------
    Path
        ``path``.
    """
    ds = results if isinstance(results, xr.Dataset) else xr.load_dataset(results)
    if "morphology" not in ds:
        raise ValueError("the dataset has no variable 'morphology' (a 'morphology' sweep?)")
    x, y = _axes(ds, x, y)
    if critical is None:
        from monolayer.baseflow import critical_alpha

        def critical(lam: np.ndarray, beta: np.ndarray) -> np.ndarray:
            return critical_alpha(lam, beta, 1.0)

    ds = ds.sortby([x, y])  # increasing along both axes
    da = ds["morphology"].transpose(y, x)
    codes = np.where(np.isfinite(da.values), da.values, -2).astype(int)
    xv, yv = ds[x].values.astype(float), ds[y].values.astype(float)
    xlog = x == "Lambda" and bool(np.all(xv > 0))
    ylog = y == "Lambda" and bool(np.all(yv > 0))
    order = sorted(CLASS_COLOURS)
    cmap = ListedColormap([CLASS_COLOURS[c] for c in order])
    norm = BoundaryNorm(np.arange(order[0] - 0.5, order[-1] + 1.0), cmap.N)

    # one cell per job: the axes count grid values, labelled with the values
    fig, ax = figure(figsize=(6.6, 4.4))
    ax.grid(False)
    xi, yi = np.arange(len(xv) + 1) - 0.5, np.arange(len(yv) + 1) - 0.5
    ax.pcolormesh(xi, yi, codes, cmap=cmap, norm=norm, edgecolors="0.3", lw=0.4)
    ax.set_xticks(np.arange(len(xv)), [f"{v:g}" for v in xv])
    ax.set_yticks(np.arange(len(yv)), [f"{v:g}" for v in yv])
    ax.set_xlim(xi[0], xi[-1])
    ax.set_ylim(yi[0], yi[-1])

    if annotate:
        fingers = ds["fingers"].transpose(y, x).values if "fingers" in ds else None
        t_fin = ds["t_final"].transpose(y, x).values if "t_final" in ds else None
        splits = ds["midline_splits"].transpose(y, x).values if "midline_splits" in ds else None
        t_end = _fixed(ds, "t_end")
        for i in range(len(yv)):
            for j in range(len(xv)):
                lines = []
                spreading = codes[i, j] > 0
                if spreading and fingers is not None and np.isfinite(fingers[i, j]):
                    lines.append(f"{fingers[i, j]:g}")
                torn = splits is not None and np.isfinite(splits[i, j]) and splits[i, j] > 0
                if spreading and torn:  # a retracting sheet splits as a rule
                    lines.append("split")
                if spreading and t_fin is not None and t_end and np.isfinite(t_fin[i, j]):
                    if t_fin[i, j] < t_end * (1 - 1e-9):
                        lines.append(f"t = {t_fin[i, j]:.3g}")
                if lines:
                    ax.text(j, i, "\n".join(lines), ha="center", va="center", fontsize=7)

    handles = [Patch(color=CLASS_COLOURS[c], label=MORPHOLOGIES[c]) for c in (0, 1, 2)]
    if (codes == -1).any():
        handles.append(Patch(color=CLASS_COLOURS[-1], label=MORPHOLOGIES[-1]))
    if (codes == -2).any():
        handles.append(Patch(facecolor="white", edgecolor="0.3", label="no result"))
    lam_fixed, alpha_fixed = _fixed(ds, "Lambda"), _fixed(ds, "alpha")
    if {x, y} == {"alpha", "beta"} and lam_fixed is not None:
        bv = xv if x == "beta" else yv
        lo, hi = bv[0] - 0.5 * (bv[1] - bv[0]), bv[-1] + 0.5 * (bv[-1] - bv[-2])
        beta = np.linspace(max(lo, 0.0), hi, 400)
        ac = critical(np.full_like(beta, lam_fixed), beta)
        bi, ai = _to_index(beta, bv, False), _to_index(ac, xv if x == "alpha" else yv, False)
        (line,) = ax.plot(*((bi, ai) if x == "beta" else (ai, bi)), "k--", lw=1.5)
        line.set_label(rf"$\alpha_c(\Lambda = {lam_fixed:g}, \beta)$, linear theory")
        handles.append(line)
    elif {x, y} == {"Lambda", "beta"} and alpha_fixed is not None:
        gx = _fine(xv, xlog)
        gy = _fine(yv, ylog)
        X, Y = np.meshgrid(gx, gy)
        lam, beta = (X, Y) if x == "Lambda" else (Y, X)
        ok = (lam >= 0) & (beta >= 0)
        ac = np.full(X.shape, np.nan)
        ac[ok] = critical(lam[ok], beta[ok])
        cs = ax.contour(
            _to_index(gx, xv, xlog),
            _to_index(gy, yv, ylog),
            ac,
            levels=[alpha_fixed],
            colors="k",
            linestyles="--",
        )
        if cs.allsegs and any(len(seg) for seg in cs.allsegs[0]):
            label = rf"$\alpha_c(\Lambda, \beta) = {alpha_fixed:g}$, linear theory"
            handles.append(ax.plot([], [], "k--", label=label)[0])
    ax.set_xlabel(_SYMBOLS.get(x, x))
    ax.set_ylabel(_SYMBOLS.get(y, y))
    ax.legend(
        handles=handles,
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        fontsize=8,
        frameon=False,
    )
    ax.set_title(_title(ds, (x, y)), fontsize=9)
    save(fig, path)
    return Path(path)


def _fine(values: np.ndarray, log: bool) -> np.ndarray:
    """400 values over the cells' extent (half a spacing beyond the end values)."""
    g = _scale(values, log)
    lo, hi = (
        (g[0] - 0.5 * (g[1] - g[0]), g[-1] + 0.5 * (g[-1] - g[-2]))
        if len(g) > 1
        else (
            g[0] - 0.5,
            g[0] + 0.5,
        )
    )
    fine = np.linspace(lo, hi, 400)
    return np.exp(fine) if log else fine


def _title(ds: xr.Dataset, swept: tuple[str, str]) -> str:
    parts = []
    for name in ("Lambda", "beta", "alpha", "k"):
        value = _fixed(ds, name)
        if name not in swept and value is not None:
            parts.append(f"{_TEXT[name]} = {value:g}")
    t_end = _fixed(ds, "t_end")
    amp = _fixed(ds, "amplitude")
    if amp is not None:
        parts.append(f"L₁(0) = {amp:g}")
    noise = _fixed(ds, "noise")
    if noise:
        parts.append(f"noise {noise:g}")
    when = f" at t = {t_end:g}" if t_end is not None else ""
    return f"Morphology{when}: " + ", ".join(parts)


def plot_morphology_runs(runs: dict[str, xr.Dataset], path: str | Path) -> Path:
    """Edges and classification measures of a few strip runs, one column each.

    Top: the outer edge at every output time over one wavelength :math:`-W \\le x \\le W`
    (mirrored at :math:`x = 0`), coloured by time. Bottom: the finger count per :math:`2W`
    (:func:`~monolayer.analysis.spectrum.finger_history`) and the harmonic ratio
    :math:`R(t)` (:func:`~monolayer.analysis.morphology.harmonic_ratio_history`, with
    the threshold :math:`R = 1`) against time; the title gives the class of
    :func:`~monolayer.analysis.morphology.classify`.

    Parameters
    ----------
    runs
        Titles and the runs' ``timeseries.nc`` datasets.
    path
        Output picture.

    Returns
    -------
    Path
        ``path``.
    """
    import matplotlib.pyplot as plt

    from monolayer.analysis.morphology import OVERTAKE, classify, harmonic_ratio_history
    from monolayer.analysis.spectrum import finger_history, outer_edge

    n = len(runs)
    fig, axes = figure(2, n, figsize=(3.4 * n, 5.6), height_ratios=(1.6, 1), squeeze=False)
    for col, (title, ds) in enumerate(runs.items()):
        ax, ax_r = axes[0, col], axes[1, col]
        W = np.pi / float(ds.attrs["k"])
        times = ds["t"].values
        colours = plt.get_cmap("viridis")(np.linspace(0, 1, len(times)))
        for i in range(len(times)):
            n_i = int(ds["edge_n"][i])
            pts = np.column_stack([ds["edge_x"][i, :n_i].values, ds["edge_y"][i, :n_i].values])
            e = outer_edge(pts, W)
            if e is None:
                continue
            x = np.concatenate([-e[::-1, 0], e[:, 0]])
            y = np.concatenate([e[::-1, 1], e[:, 1]])
            ax.plot(x, y, color=colours[i], lw=0.8)
        ax.set_xlim(-W, W)
        ax.set_xlabel("$x$")
        ax.set_ylabel("$y$")
        m = classify(ds)
        ax.set_title(f"{title}\n{m.name} (t = {m.t:.3g})", fontsize=9)
        R = harmonic_ratio_history(ds)
        fingers = finger_history(ds)
        ax_r.plot(times, R.values, "o-", color="C3", ms=3, label="$R$")
        ax_r.axhline(OVERTAKE, color="C3", ls=":", lw=1)
        ax_r.set_ylim(0, max(1.2, float(np.nanmax(R.values)) * 1.1))
        ax_r.set_xlabel("$t$")
        ax_r.set_ylabel(r"$R = \max_{m \geq 2} |a_m|/|a_1|$", color="C3")
        ax_f = ax_r.twinx()
        ax_f.step(times, fingers.values, where="mid", color="C0")
        ax_f.set_ylim(0, max(2.0, float(np.nanmax(fingers.values)) + 1))
        ax_f.set_ylabel("fingers per $2W$", color="C0")
        ax_f.grid(False)
    save(fig, path)
    return Path(path)
