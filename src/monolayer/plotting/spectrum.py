"""Wavelength selection of a strip run: finger count and edge spectrum against time.

The figure reads a run's ``timeseries.nc`` dataset; the spectrum and the finger count come
from :mod:`monolayer.analysis.spectrum`.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import xarray as xr

from monolayer.analysis.spectrum import (
    dominant_wavenumber,
    finger_history,
    linear_most_amplified,
    mean_wavenumber,
    spectrum_history,
)
from monolayer.plotting.style import CMAP_SPEED, figure, save

__all__ = ["wavelength_selection_figure"]

#: Decades of |a_m| shown below the largest.
DECADES = 5.0


def _title(attrs: dict) -> str:
    symbols = (("param_Lambda", "Λ"), ("param_beta", "β"), ("param_alpha", "α"))
    parts = [f"{s} = {float(attrs[key]):g}" for key, s in symbols if key in attrs]
    if float(attrs.get("param_Ca", 0.0)) != 0.0:
        parts.append(f"Ca = {float(attrs['param_Ca']):g}")
    if "k" in attrs:
        parts.append(f"k = π/W = {float(attrs['k']):g}")
    return "Wavelength selection: " + ", ".join(parts)


def _time_label(attrs: dict) -> str:
    scale = attrs.get("time_scale_h")
    if scale is None:
        return "$t$ (dimensionless)"
    return rf"$t$ (time unit $\mu h/(\ell T)$ = {60.0 * float(scale):.3g} min)"


def _hours_axis(ax, attrs: dict) -> None:
    scale = attrs.get("time_scale_h")
    if scale is None:
        return
    s = float(scale)
    top = ax.secondary_xaxis("top", functions=(lambda t: t * s, lambda h: h / s))
    top.set_xlabel("time (h)")


def wavelength_selection_figure(
    dataset: xr.Dataset,
    path: str | Path,
    linear_k: float | None = None,
    *,
    k_max: float | None = None,
) -> Path:
    """Finger count and spectrogram :math:`\\log_{10}|a_m|(t, m\\pi/W)` of a strip run.

    Top: fingers per wavelength :math:`2W`
    (:func:`~monolayer.analysis.spectrum.finger_history`) against time, with the linear
    prediction :math:`k_{S,m} W/\\pi` (dashed). Bottom: the cosine amplitudes of the edge
    (:func:`~monolayer.analysis.spectrum.spectrum_history`, :math:`m \\ge 1`) over
    time and wavenumber, the largest at each time (dots), the power-weighted mean wavenumber
    over the wavenumbers shown (:func:`~monolayer.analysis.spectrum.mean_wavenumber`,
    line) and :math:`k_{S,m}` (dashed).

    Parameters
    ----------
    dataset
        A strip run's ``timeseries.nc``.
    path
        Output picture (PNG or PDF by extension).
    linear_k
        :math:`k_{S,m}`; default: from the run's parameters
        (:func:`~monolayer.analysis.spectrum.linear_most_amplified`).
    k_max
        Top of the wavenumber axis and of the band of the mean wavenumber (default
        :math:`3 k_{S,m}`, within the modes computed).

    Returns
    -------
    Path
        ``path``.
    """
    attrs = dict(dataset.attrs)
    if linear_k is None:
        linear_k = linear_most_amplified(dataset)
    spectrum = spectrum_history(dataset)
    fingers = finger_history(dataset)
    peak = dominant_wavenumber(spectrum)
    W = float(spectrum.attrs["width"])
    if k_max is None:
        k_max = 3.0 * linear_k if math.isfinite(linear_k) else float(spectrum["wavenumber"][-1])
    mean = mean_wavenumber(spectrum, k_max)
    t = spectrum["t"].values
    amp = spectrum.isel(m=slice(1, None))
    k = amp["wavenumber"].values
    with np.errstate(divide="ignore", invalid="ignore"):
        logs = np.log10(amp.values)
    logs = np.where(np.isfinite(logs), logs, np.nan)
    top = float(np.nanmax(logs)) if np.isfinite(logs).any() else 0.0

    fig, (ax_f, ax_s) = figure(2, 1, figsize=(7.0, 6.4), sharex=True, height_ratios=(1, 1.6))
    ax_f.step(t, fingers.values, where="mid", color="C0", label="fingers per $2W$")
    ax_f.plot(t, fingers.values, "o", color="C0", ms=3)
    if math.isfinite(linear_k):
        ax_f.axhline(
            linear_k * W / math.pi,
            color="k",
            ls="--",
            lw=1,
            label=rf"linear: $k_{{S,m}} W/\pi$ = {linear_k * W / math.pi:.3g}",
        )
    ax_f.set_ylabel("fingers per wavelength $2W$")
    ax_f.set_ylim(bottom=0)
    ax_f.legend(fontsize=8, loc="upper right")
    _hours_axis(ax_f, attrs)

    mesh = ax_s.pcolormesh(
        t, k, logs.T, shading="nearest", cmap=CMAP_SPEED, vmin=top - DECADES, vmax=top
    )
    fig.colorbar(mesh, ax=ax_s, label=r"$\log_{10}|a_m|$")
    ax_s.plot(t, peak.values, "o", color="w", mec="k", mew=0.5, ms=4, label="largest $|a_m|$")
    ax_s.plot(t, mean.values, "-", color="C1", lw=1.5, label=r"mean $\bar k$ (power-weighted)")
    if math.isfinite(linear_k):
        ax_s.axhline(linear_k, color="w", ls="--", lw=1.2, label=rf"$k_{{S,m}}$ = {linear_k:.3g}")
    ax_s.set_ylim(0.0, min(float(k_max), float(k[-1]) + 0.5 * math.pi / W))
    ax_s.set_ylabel(r"wavenumber $m\pi/W$")
    ax_s.set_xlabel(_time_label(attrs))
    ax_s.grid(False)
    ax_s.legend(fontsize=8, loc="upper right", facecolor="0.85", frameon=True)
    fig.suptitle(_title(attrs))
    out = Path(path)
    save(fig, out)
    return out
