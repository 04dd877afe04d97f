"""Morphology diagram: the class of each run of a ``morphology`` sweep on its parameter grid.

The figure reads a sweep's ``results.nc`` (kind ``morphology``, two swept parameters among
``Lambda``, ``beta``, ``alpha``); the classes come from
:mod:`monolayer.freeboundary.morphology`. The wetting-dewetting transition of the linear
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

from monolayer.freeboundary.morphology import MORPHOLOGIES
from monolayer.plotting.style import figure, save

__all__ = ["plot_morphology", "CLASS_COLOURS"]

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


def _edges(values: np.ndarray, log: bool) -> np.ndarray:
    """Cell edges around the grid values: midpoints (geometric on a log axis), the end
    cells as wide as their neighbours."""
    v = np.log(values) if log else np.asarray(values, dtype=float)
    if v.size == 1:
        e = np.array([v[0] - 0.5, v[0] + 0.5])
    else:
        mid = (v[1:] + v[:-1]) / 2
        e = np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])
    return np.exp(e) if log else e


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

    Each job is a cell of the grid, coloured by its class (blue retracting, green harmonic,
    orange tip-splitting, grey unclassified, white no result), with the finger count per
    seeded wavelength :math:`2\\pi/k` written in it (and the time reached where the run
    stopped before ``t_end``, e.g. at ``L_max``). The linear-theory transition
    :math:`\\alpha = \\alpha_c(\\Lambda, \\beta)` is overlaid: on an :math:`(\\alpha, \\beta)`
    diagram the curve :math:`\\alpha_c(\\Lambda, \\beta)` at the sweep's fixed
    :math:`\\Lambda`, on a :math:`(\\Lambda, \\beta)` diagram the contour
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
        horizontal). ``Lambda`` is drawn on a logarithmic axis.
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

    da = ds["morphology"].transpose(y, x)
    codes = np.where(np.isfinite(da.values), da.values, -2).astype(int)
    xv, yv = ds[x].values.astype(float), ds[y].values.astype(float)
    xlog, ylog = x == "Lambda" and bool(np.all(xv > 0)), y == "Lambda" and bool(np.all(yv > 0))
    order = sorted(CLASS_COLOURS)
    cmap = ListedColormap([CLASS_COLOURS[c] for c in order])
    norm = BoundaryNorm(np.arange(order[0] - 0.5, order[-1] + 1.0), cmap.N)

    fig, ax = figure(figsize=(6.4, 4.6))
    ax.grid(False)
    ax.pcolormesh(
        _edges(xv, xlog), _edges(yv, ylog), codes, cmap=cmap, norm=norm, edgecolors="0.3", lw=0.4
    )
    if xlog:
        ax.set_xscale("log")
    if ylog:
        ax.set_yscale("log")
    ax.set_xticks(xv, [f"{v:g}" for v in xv])
    ax.set_yticks(yv, [f"{v:g}" for v in yv])
    ax.minorticks_off()

    if annotate:
        fingers = ds["fingers"].transpose(y, x).values if "fingers" in ds else None
        t_fin = ds["t_final"].transpose(y, x).values if "t_final" in ds else None
        t_end = _fixed(ds, "t_end")
        for i, yy in enumerate(yv):
            for j, xx in enumerate(xv):
                lines = []
                if fingers is not None and np.isfinite(fingers[i, j]) and codes[i, j] > 0:
                    lines.append(f"{fingers[i, j]:g}")
                if t_fin is not None and t_end and np.isfinite(t_fin[i, j]):
                    if t_fin[i, j] < t_end * (1 - 1e-9):
                        lines.append(f"t={t_fin[i, j]:.3g}")
                if lines:
                    ax.text(xx, yy, "\n".join(lines), ha="center", va="center", fontsize=7)

    handles = [Patch(color=CLASS_COLOURS[c], label=MORPHOLOGIES[c]) for c in (0, 1, 2)]
    if (codes == -1).any():
        handles.append(Patch(color=CLASS_COLOURS[-1], label=MORPHOLOGIES[-1]))
    if (codes == -2).any():
        handles.append(Patch(facecolor="white", edgecolor="0.3", label="no result"))
    lam_fixed, alpha_fixed = _fixed(ds, "Lambda"), _fixed(ds, "alpha")
    if {x, y} == {"alpha", "beta"} and lam_fixed is not None:
        bx = np.linspace(*ax.get_xlim() if x == "beta" else ax.get_ylim(), 300)
        bx = bx[bx >= 0]
        ac = critical(np.full_like(bx, lam_fixed), bx)
        pts = (bx, ac) if x == "beta" else (ac, bx)
        (line,) = ax.plot(*pts, "k--", lw=1.5)
        line.set_label(rf"$\alpha_c(\Lambda = {lam_fixed:g}, \beta)$, linear theory")
        handles.append(line)
    elif {x, y} == {"Lambda", "beta"} and alpha_fixed is not None:
        gx = _fine(ax.get_xlim(), xlog)
        gy = _fine(ax.get_ylim(), ylog)
        X, Y = np.meshgrid(gx, gy)
        lam, beta = (X, Y) if x == "Lambda" else (Y, X)
        ok = (lam >= 0) & (beta >= 0)
        ac = np.full(X.shape, np.nan)
        ac[ok] = critical(lam[ok], beta[ok])
        cs = ax.contour(X, Y, ac, levels=[alpha_fixed], colors="k", linestyles="--")
        if cs.allsegs and any(len(s) for s in cs.allsegs[0]):
            handles.append(
                ax.plot([], [], "k--", label=rf"$\alpha_c(\Lambda, \beta) = {alpha_fixed:g}$")[0]
            )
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


def _fine(lim: tuple[float, float], log: bool) -> np.ndarray:
    lo, hi = lim
    if log:
        return np.geomspace(lo, hi, 200)
    return np.linspace(lo, hi, 200)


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
