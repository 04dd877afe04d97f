"""Finger statistics of a run against time.

The figure reads :func:`monolayer.analysis.finger_runs.finger_statistics_dataset`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from monolayer.plotting.style import figure, save

__all__ = ["finger_statistics_figure"]


def finger_statistics_figure(stats: xr.Dataset, path: str | Path) -> Path:
    """Four panels against time: the finger count (per edge and per period :math:`2W`), the
    fingers' lengths (each finger a dot; median and largest) and mean width, the mean
    :math:`|{\\rm tilt}|` and each finger's tilt, and the front's mean, maximum and roughness.

    Parameters
    ----------
    stats
        :func:`~monolayer.analysis.finger_runs.finger_statistics_dataset`. Lengths are drawn in
        um when it has the attribute ``length_scale_um``, time in hours with
        ``time_scale_h``.
    path
        Output picture (PNG or PDF by extension).

    Returns
    -------
    Path
        ``path``.
    """
    ell = stats.attrs.get("length_scale_um")
    hours = stats.attrs.get("time_scale_h")
    s = float(ell) if ell is not None else 1.0
    unit = " (um)" if ell is not None else " (run unit)"
    t = stats["t"].values * (float(hours) if hours is not None else 1.0)
    t_label = "time (h)" if hours is not None else "$t$ (dimensionless)"
    fig, axes = figure(2, 2, figsize=(9.0, 6.4), sharex=True)
    ax_n, ax_l, ax_a, ax_f = axes.ravel()

    ax_n.plot(t, stats["count"].values, "o-", ms=3, label="fingers of the edge")
    if np.isfinite(stats["count_per_period"].values).any():
        ax_n.plot(t, stats["count_per_period"].values, "s--", ms=3, label="per period $2W$")
    ax_n.set_ylabel("fingers")
    ax_n.set_ylim(bottom=0)
    ax_n.legend(fontsize=8)

    lengths = stats["finger_length"].values * s
    tt = np.broadcast_to(t[:, None], lengths.shape)
    ax_l.plot(tt.ravel(), lengths.ravel(), ".", color="0.6", ms=3, label="each finger")
    ax_l.plot(t, stats["length_median"].values * s, "-", color="C0", label="median length")
    ax_l.plot(t, stats["length_max"].values * s, "-", color="C3", label="largest length")
    ax_l.plot(t, stats["width_mean"].values * s, "--", color="C2", label="mean width")
    ax_l.set_ylabel("length, width" + unit)
    ax_l.legend(fontsize=8)

    tilts = stats["finger_tilt"].values
    ax_a.plot(tt.ravel(), tilts.ravel(), ".", color="0.6", ms=3, label="each finger")
    ax_a.plot(t, stats["tilt_abs_mean"].values, "-", color="C1", label="mean |tilt|")
    ax_a.axhline(0.0, color="k", lw=0.6)
    big = np.abs(tilts[np.isfinite(tilts)])
    ax_a.set_ylim(
        -1.1 * max(5.0, float(big.max(initial=0.0))), 1.1 * max(5.0, float(big.max(initial=0.0)))
    )
    ax_a.set_ylabel("tilt from $y$ (degrees, + towards $+x$)")
    ax_a.set_xlabel(t_label)
    ax_a.legend(fontsize=8)

    ax_f.plot(t, stats["front_mean"].values * s, "-", color="C0", label="mean front")
    ax_f.plot(t, stats["front_max"].values * s, "--", color="C3", label="max $y$")
    ax_r = ax_f.twinx()
    ax_r.plot(t, stats["roughness"].values * s, ":", color="C2", label="roughness (right)")
    ax_r.set_ylabel("roughness" + unit)
    ax_f.set_ylabel("front" + unit)
    ax_f.set_xlabel(t_label)
    lines = ax_f.get_lines() + ax_r.get_lines()
    ax_f.legend(lines, [ln.get_label() for ln in lines], fontsize=8)
    fig.suptitle("Finger statistics (monolayer.analysis.fingers)")
    out = Path(path)
    save(fig, out)
    return out
