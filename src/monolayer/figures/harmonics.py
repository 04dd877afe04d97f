"""The harmonics of a figure's run: edge spectrum, finger count and growth of the modes.

A run seeded by one cosine mode :math:`L_{1,0}\\cos kx` on the half-cell
:math:`0 \\le x \\le W = \\pi/k` stays harmonic while its edge is that mode; the secondary
instability of the paper is the growth of the harmonics :math:`m k`, :math:`m \\ge 2`, until
the edge splits into finer fingers. This module reads a :class:`~monolayer.figures.runner.
RunRecord` (the edges at the output times) with :mod:`monolayer.analysis.spectrum`:
the cosine amplitudes :math:`|a_m|(t)` of the outer edge, the fingers per wavelength
:math:`2W` (crests standing out by a tenth of the edge's relief), and the largest harmonic
:math:`\\max_{m \\ge 2}|a_m|` next to :math:`|a_1|`; and it sets the measured growth of
each harmonic against the linear theory's amplification of a mode :math:`mk` over the same
interval (:func:`monolayer.perturbation_amplitude`).

:func:`harmonic_summary` is pure (a record in, a :class:`HarmonicSummary` out); figures
draw it and the gallery quotes it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr
from numpy.typing import NDArray

from monolayer.figures.runner import RunRecord

__all__ = [
    "CatchUp",
    "Departure",
    "HarmonicSummary",
    "catch_up",
    "crest_prominences",
    "half_relief",
    "harmonic_summary",
    "linear_departure",
    "linear_selection",
    "mode_gains",
    "record_dataset",
]


def record_dataset(rec: RunRecord) -> xr.Dataset:
    """The record's edges as a strip run's ``timeseries.nc`` layout (``edge_x``, ``edge_y``,
    ``edge_n`` on ``t``; attributes ``k``, ``h_edge`` and the parameters), which
    :mod:`monolayer.analysis.spectrum` reads."""
    times = sorted(rec.edges)
    n = max((len(rec.edges[t]) for t in times), default=0)
    ex = np.full((len(times), n), np.nan)
    ey = np.full((len(times), n), np.nan)
    counts = np.zeros(len(times), dtype=int)
    for i, t in enumerate(times):
        e = np.asarray(rec.edges[t], float)
        ex[i, : len(e)], ey[i, : len(e)], counts[i] = e[:, 0], e[:, 1], len(e)
    s = rec.spec
    L_mean = np.interp(times, rec.t, rec.L_mean) if rec.t.size else np.full(len(times), np.nan)
    return xr.Dataset(
        {
            "edge_x": (("t", "point"), ex),
            "edge_y": (("t", "point"), ey),
            "edge_n": ("t", counts),
            "L_mean": ("t", L_mean),
        },
        coords={"t": np.asarray(times, float)},
        attrs={
            "k": s.k,
            "h_edge": s.h_edge,
            "param_Lambda": s.Lambda,
            "param_beta": s.beta,
            "param_alpha": s.alpha,
            "param_Ca": s.Ca,
        },
    )


@dataclass(frozen=True)
class HarmonicSummary:
    """Spectrum of a run's edge over time (see :func:`harmonic_summary`).

    Attributes
    ----------
    t : (T,) array
        Times of the stored edges.
    amplitudes : (T, M + 1) array
        :math:`|a_m|(t)`, :math:`m = 0..M` (NaN where the outer edge does not span the cell).
    wavenumbers : (M + 1,) array
        :math:`k_m = mk`.
    fingers : (T,) array
        Fingers per wavelength :math:`2W` (prominence 0.1 of the relief).
    harmonic : (T,) array
        :math:`\\max_{2 \\le m,\\ k_m \\le k_{max}} |a_m|`.
    harmonic_m : (T,) array
        The ``m`` of that largest harmonic.
    linear_gain : (M + 1,) array
        Linear amplification of the mode :math:`k_m` from ``t[0]`` to ``t[-1]`` (NaN for
        :math:`m = 0`).
    k_max : float
        Top of the band of harmonics searched (3 :math:`k_{S,m}`, or every stored mode).
    k_sm : float
        Most amplified short-time wavenumber of the run's parameters (NaN if none).
    """

    t: NDArray[np.float64]
    amplitudes: NDArray[np.float64]
    wavenumbers: NDArray[np.float64]
    fingers: NDArray[np.float64]
    harmonic: NDArray[np.float64]
    harmonic_m: NDArray[np.float64]
    linear_gain: NDArray[np.float64]
    k_max: float
    k_sm: float

    @property
    def a1(self) -> NDArray[np.float64]:
        """:math:`|a_1|(t)`, the seeded mode."""
        return self.amplitudes[:, 1]

    @property
    def ratio(self) -> NDArray[np.float64]:
        """Largest harmonic over the seeded mode, :math:`\\max_{m\\ge2}|a_m| / |a_1|`."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.harmonic / self.a1

    def measured_gain(self, m: int) -> float:
        """:math:`|a_m|(t_{last})/|a_m|(t_0)` over the stored span (NaN if undefined)."""
        a = self.amplitudes[:, m]
        ok = np.flatnonzero(np.isfinite(a))
        if ok.size < 2 or a[ok[0]] <= 0:
            return float("nan")
        return float(a[ok[-1]] / a[ok[0]])

    def last(self) -> dict[str, float]:
        """The last time with a spectrum: t, |a_1|, largest harmonic (its m), fingers."""
        ok = np.flatnonzero(np.isfinite(self.a1))
        if not ok.size:
            return {"t": float("nan")}
        i = int(ok[-1])
        return {
            "t": float(self.t[i]),
            "a1": float(self.a1[i]),
            "harmonic": float(self.harmonic[i]),
            "m": float(self.harmonic_m[i]),
            "ratio": float(self.ratio[i]),
            "fingers": float(self.fingers[i]),
        }

    def __repr__(self) -> str:
        d = self.last()
        if not np.isfinite(d["t"]):
            return "HarmonicSummary(no spectrum)"
        return (
            f"HarmonicSummary(t={d['t']:.4g}, |a1|={d['a1']:.3g}, max harmonic "
            f"|a_{int(d['m'])}|={d['harmonic']:.3g} (ratio {d['ratio']:.3g}), "
            f"fingers={d['fingers']:g}, k_S,m={self.k_sm:.3g})"
        )


def harmonic_summary(rec: RunRecord, n_modes: int = 64) -> HarmonicSummary | None:
    """Spectrum, fingers and the largest harmonic of a run; ``None`` without two edges.

    Parameters
    ----------
    rec : RunRecord
        A strip run with edges at its output times.
    n_modes : int
        Highest mode :math:`M` (capped by the coarsest stored edge).
    """
    from monolayer.analysis.spectrum import (
        finger_history,
        linear_most_amplified,
        spectrum_history,
    )

    if len(rec.edges) < 2:
        return None
    ds = record_dataset(rec)
    sizes = [(int(n) - 1) // 2 for n in ds["edge_n"].values]
    spec = spectrum_history(ds, max(1, min(n_modes, *sizes)))
    amp = np.asarray(spec.values, float)
    k_m = np.asarray(spec["wavenumber"].values, float)
    try:
        k_sm = linear_most_amplified(ds)
    except Exception:  # noqa: BLE001 - no maximum (e.g. all modes decay): no band
        k_sm = float("nan")
    k_max = 3.0 * k_sm if np.isfinite(k_sm) else float(k_m[-1])
    band = np.flatnonzero((np.arange(k_m.size) >= 2) & (k_m <= k_max + 1e-12))
    if band.size == 0:
        band = np.arange(2, k_m.size)
    sub = amp[:, band]
    finite = np.isfinite(sub).all(axis=1)
    j = np.argmax(np.where(np.isfinite(sub), sub, -1.0), axis=1)
    harmonic = np.where(finite, sub[np.arange(len(sub)), j], np.nan)
    harmonic_m = np.where(finite, band[j], np.nan).astype(float)
    fingers = np.asarray(finger_history(ds).values, float)
    gain = _linear_gain(rec, k_m, float(ds["t"].values[0]), float(ds["t"].values[-1]))
    return HarmonicSummary(
        t=np.asarray(ds["t"].values, float),
        amplitudes=amp,
        wavenumbers=k_m,
        fingers=fingers,
        harmonic=harmonic,
        harmonic_m=harmonic_m,
        linear_gain=gain,
        k_max=float(k_max),
        k_sm=float(k_sm),
    )


def _linear_gain(rec: RunRecord, k_m: NDArray[np.float64], t0: float, t1: float) -> NDArray:
    """Linear amplification of each mode k_m (m >= 1) from t0 to t1 (flat front from L0 = 1)."""
    import monolayer as ml

    gain = np.full(k_m.size, np.nan)
    if k_m.size < 2 or not t1 > t0:
        return gain
    s = rec.spec
    try:
        a = ml.perturbation_amplitude(k_m[1:], np.array([0.0, t0, t1]), s.Lambda, s.beta, s.alpha)
    except Exception:  # noqa: BLE001 - e.g. the flat front blows up before t1
        return gain
    with np.errstate(divide="ignore", invalid="ignore"):
        gain[1:] = np.asarray(a.amplitude[2] / a.amplitude[1], float)
    return gain


@dataclass(frozen=True)
class CatchUp:
    """When the harmonics would overtake the seeded mode if every mode kept growing at its
    linear rate from the run's last edge (see :func:`catch_up`).

    Attributes
    ----------
    m : int
        The harmonic that gets there first (or the largest at ``t_max``).
    t : float
        The time it reaches :math:`|a_1|` (NaN if not by ``t_max``).
    ratio : float
        :math:`|a_m|/|a_1|` at ``t_max`` on the same projection.
    t_last, t_max : float
        Start of the projection (the last edge) and its end (``t_max``, or earlier where the
        linear theory ends: a flat front that leaves the base flow's range).
    """

    m: int
    t: float
    ratio: float
    t_last: float
    t_max: float


def catch_up(rec: RunRecord, h: HarmonicSummary, t_max: float, n_t: int = 200) -> CatchUp | None:
    """Project every mode of the band (:math:`2 \\le m`, :math:`k_m \\le k_{max}`) and the
    seeded mode forward from the last edge at its linear rate,

    .. math::

        |a_m|(t) = |a_m|(t_{last})\\,\\frac{A(k_m, t)}{A(k_m, t_{last})},

    with :math:`A` the linear amplification of :func:`monolayer.perturbation_amplitude`
    (flat front from :math:`L_0 = 1`), and return the first time a harmonic reaches the
    seeded mode, up to ``t_max``. An estimate of when a secondary instability seeded at the
    run's harmonic level could show; ``None`` without a spectrum at the last edge.
    """
    import monolayer as ml

    last = h.last()
    if not np.isfinite(last.get("t", np.nan)):
        return None
    t_last = float(last["t"])
    i = int(np.flatnonzero(np.isclose(h.t, t_last))[0])
    band = np.flatnonzero((np.arange(h.wavenumbers.size) >= 2) & (h.wavenumbers <= h.k_max))
    if band.size == 0 or not t_max > t_last:
        return None
    modes = np.concatenate([[1], band])
    ts = np.linspace(t_last, t_max, n_t)
    s = rec.spec
    try:
        amp = ml.perturbation_amplitude(
            h.wavenumbers[modes], np.concatenate([[0.0], ts]), s.Lambda, s.beta, s.alpha, s.Ca
        ).amplitude[1:]
    except Exception:  # noqa: BLE001 - e.g. the flat front leaves the base flow's range
        return None
    with np.errstate(divide="ignore", invalid="ignore"):
        proj = h.amplitudes[i, modes][None, :] * amp / amp[:1]
        ratio = proj[:, 1:] / proj[:, :1]
    ok = np.isfinite(ratio)
    rows = np.flatnonzero(ok.any(axis=1))
    if not rows.size:
        return None
    end_row = int(rows[-1])  # the linear theory ends where the flat front leaves its range
    t_end = float(ts[end_row])
    reach = np.where(ok & (ratio >= 1.0))
    if reach[0].size:
        j = int(np.argmin(reach[0]))
        row, col = int(reach[0][j]), int(reach[1][j])
        return CatchUp(int(band[col]), float(ts[row]), float(ratio[end_row, col]), t_last, t_end)
    end = np.where(ok[end_row], ratio[end_row], -np.inf)
    col = int(np.argmax(end))
    return CatchUp(int(band[col]), float("nan"), float(ratio[end_row, col]), t_last, t_end)


def mode_gains(
    rec: RunRecord, h: HarmonicSummary, modes: list[int], t0: float, t1: float
) -> dict[int, tuple[float, float]]:
    """Measured against linear amplification of each mode between the stored edges nearest
    ``t0`` and ``t1``: ``{m: (|a_m|(t1)/|a_m|(t0), A(k_m, t1)/A(k_m, t0))}``."""
    import monolayer as ml

    i0 = int(np.argmin(np.abs(h.t - t0)))
    i1 = int(np.argmin(np.abs(h.t - t1)))
    modes = [m for m in modes if 1 <= m < h.wavenumbers.size]
    if not modes or i1 <= i0:
        return {}
    s = rec.spec
    try:
        amp = ml.perturbation_amplitude(
            h.wavenumbers[modes], np.array([0.0, h.t[i0], h.t[i1]]), s.Lambda, s.beta, s.alpha
        ).amplitude
        lin = amp[2] / amp[1]
    except Exception:  # noqa: BLE001 - the flat front leaves the base flow's range
        lin = np.full(len(modes), np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        meas = h.amplitudes[i1, modes] / h.amplitudes[i0, modes]
    return {m: (float(a), float(b)) for m, a, b in zip(modes, meas, lin, strict=True)}


@dataclass(frozen=True)
class Departure:
    """Where a run's amplitude (:func:`half_relief`) leaves the linear theory, and how fast
    it grows after that (see :func:`linear_departure`)."""

    t: float  #: first output time with :math:`|L_1/L_1^{lin} - 1| >` ``tolerance`` (NaN: never)
    rate: float  #: mean growth rate of the amplitude from there to the end
    ratio: float  #: amplitude over :math:`L_{1,0} A(k, t)` at the last output time
    t_last: float
    #: largest rate between consecutive outputs from there (a last, shorter step left out)
    max_rate: float = float("nan")


def half_relief(rec: RunRecord) -> NDArray[np.float64]:
    """:math:`\\tfrac12(\\max y - \\min y)` of the outer edge at each output time ``rec.t``
    (NaN where no edge spanning the cell is stored): the amplitude of the edge whatever its
    shape. For :math:`L = L_0 - L_1\\cos kx` it is :math:`L_1`; unlike :math:`L_1` from the
    mirror heights, :math:`\\tfrac12(h(\\pi/k) - h(0))`, it sees the even harmonics too."""
    from monolayer.analysis.spectrum import outer_edge

    width = np.pi / rec.spec.k
    out = np.full(rec.t.size, np.nan)
    times = np.asarray(sorted(rec.edges), float)
    for i, t in enumerate(rec.t):
        if not times.size:
            break
        j = int(np.argmin(np.abs(times - t)))
        if abs(times[j] - t) > 1e-9 * max(1.0, abs(t)):
            continue
        e = outer_edge(rec.edges[float(times[j])], width)
        if e is not None:
            out[i] = 0.5 * float(e[:, 1].max() - e[:, 1].min())
    return out


def linear_departure(rec: RunRecord, tolerance: float = 0.1) -> Departure | None:
    """Compare the run's amplitude :func:`half_relief` with :math:`L_{1,0}\\,A(k, t)` of
    :func:`monolayer.perturbation_amplitude` at its output times: where they first differ
    by more than ``tolerance`` (relative) and the mean growth rate of the run's amplitude
    from there to its last time; ``None`` for a run without a seeded mode or data."""
    import monolayer as ml

    s = rec.spec
    if not rec.usable or s.amplitude == 0:
        return None
    amp = half_relief(rec)
    lin = ml.perturbation_amplitude([s.k], rec.t, s.Lambda, s.beta, s.alpha, s.Ca).amplitude[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = amp / (s.amplitude * lin)
    ok = np.isfinite(ratio)
    if not ok.any():
        return None
    off = np.flatnonzero(ok & (np.abs(ratio - 1.0) > tolerance))
    last = int(np.flatnonzero(ok)[-1])
    if not off.size:
        return Departure(float("nan"), float("nan"), float(ratio[last]), float(rec.t[last]))
    i = int(off[0])
    rate = max_rate = float("nan")
    if last > i and amp[i] > 0 and amp[last] > 0:
        rate = float(np.log(amp[last] / amp[i]) / (rec.t[last] - rec.t[i]))
        seg, dt = amp[i : last + 1], np.diff(rec.t[i : last + 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            rates = np.diff(np.log(seg)) / dt
        full = np.isfinite(rates) & (dt >= 0.5 * np.median(dt))  # not a last partial step
        if full.any():
            max_rate = float(np.max(rates[full]))
    return Departure(float(rec.t[i]), rate, float(ratio[last]), float(rec.t[last]), max_rate)


def crest_prominences(rec: RunRecord, n: int = 4) -> NDArray[np.float64]:
    """The ``n`` largest crest prominences of the run's last edge along one wavelength
    :math:`2\\pi/k` (mirrored about :math:`x = 0`, as
    :func:`~monolayer.analysis.crests.finger_count` counts them), as fractions of
    the edge's relief :math:`\\max y - \\min y`: 1 for the highest crest, then how far each
    other crest stands out (a split crest shows as a second value well above 0)."""
    from monolayer.analysis.crests import periodic_prominences
    from monolayer.analysis.spectrum import outer_edge

    if not rec.edges:
        return np.zeros(0)
    e = outer_edge(rec.edges[max(rec.edges)], np.pi / rec.spec.k)
    if e is None:
        return np.zeros(0)
    y = e[:, 1]
    period = np.concatenate([y[::-1], y[1:-1]])
    relief = float(y.max() - y.min())
    if relief <= 0:
        return np.zeros(0)
    prom = np.sort(periodic_prominences(period))[::-1][:n]
    return prom / relief


def linear_selection(rec: RunRecord, t: float, k_max: float = 8.0) -> tuple[float, float]:
    """The wavenumber the linear theory amplifies most from 0 to ``t``,
    :math:`\\arg\\max_k A(k, t)` on :math:`0.02 \\le k \\le` ``k_max`` (400 points), and that
    largest gain over the seeded mode's, :math:`\\max_k A(k, t)/A(k_{seed}, t)`: where a
    harmonic seeded at the level of the seeded mode's harmonics would be after ``t`` (NaN if
    the flat front leaves the base flow's range before ``t``)."""
    import monolayer as ml

    s = rec.spec
    ks = np.linspace(0.02, k_max, 400)
    try:
        amp = ml.perturbation_amplitude(
            np.concatenate([[s.k], ks]), np.array([0.0, t]), s.Lambda, s.beta, s.alpha, s.Ca
        ).amplitude[-1]
    except Exception:  # noqa: BLE001
        return float("nan"), float("nan")
    if not np.isfinite(amp[1:]).any():
        return float("nan"), float("nan")
    j = int(np.nanargmax(amp[1:]))
    return float(ks[j]), float(amp[1 + j] / amp[0])
