"""Morphology of a strip run: retracting, harmonic or tip-splitting (paper Sec. 4).

The paper sorts its nonlinear runs into three shapes: a front that **retracts** when the
contractility is below the wetting-dewetting transition, :math:`\\alpha < \\alpha_c` (and
flattens); a front that spreads and stays **harmonic**, one finger per seeded wavelength
(without friction, even when the amplitude is of order one); and a front on which friction
drives a **secondary fingering** instability: the broad crests split (tip splitting) and
fingers shorter than the seeded wavelength grow. :func:`classify` makes this a measurement
on the stored edges of a strip run (the ``timeseries.nc`` layout: ``L_mean`` and ``edge_x``,
``edge_y``, ``edge_n`` on ``t``, attribute ``k``), or on a
:class:`~monolayer.freeboundary.result.SimulationResult` through :func:`result_timeseries`.

**Quantities.** On the half-cell :math:`0 \\le x \\le W = \\pi/k` the outer edge
(:func:`~monolayer.analysis.spectrum.outer_edge`: holes and islands left out; once the
sheet has split at its midline, the pieces' edges joined along :math:`y = 0`) has the
cosine amplitudes :math:`a_m` of :func:`~monolayer.analysis.spectrum.edge_spectrum`
(its envelope where it overhangs), mode :math:`m` with wavenumber :math:`k_m = mk` and
:math:`m` crests per wavelength :math:`2W`. The seeded edge
:math:`y = 1 - L_1\\cos(m_0 k x)` is mode :math:`m_0` (:math:`m_0 = 1` for the paper's
:math:`L = L_0 - L_1 \\cos kx`). At each output time:

* the front change :math:`\\Delta L = L_{mean}(t) - L_{mean}(0)`;
* the finger count :math:`N_f`, crests per :math:`2W` whose prominence exceeds a tenth of
  the edge's relief (:func:`~monolayer.analysis.spectrum.finger_history`: independent of
  the amplitude, blind to mesh-scale wiggles);
* the harmonic ratio

  .. math::

      R = \\max_{m > m_0,\\ k_m \\le k_{band}} \\frac{|a_m|}{|a_{m_0}|},

  the largest shorter-wavelength mode against the seeded one, over the band
  :math:`k_m \\le k_{band} = 10` (the unstable band of the linear theory ends below
  :math:`k \\approx 10` at the paper's parameters, 9.5 for Fig. 0, while mesh-scale
  wiggles sit at :math:`k \\gtrsim \\pi/h_{edge} \\ge 20`);
* the amplitude growth :math:`G = |a_{m_0}(t)|/|a_{m_0}(0)|` and the relief
  :math:`\\max y - \\min y` of the outer edge.

**Criteria**, applied to the last output time :math:`t_f` (and, for the shape, to the last
output times that have an outer-edge profile):

1. **retracting** (code 0) when :math:`\\Delta L(t_f) < -10^{-3} L_{mean}(0)`: the mean
   front has receded. The sign of :math:`\\Delta L` is the wetting state, and it does not
   change later: :math:`|\\alpha_c(L_0)|` grows with the half-width :math:`L_0`
   (:func:`monolayer.baseflow.critical_alpha`; at :math:`\\Lambda = 2`, :math:`\\beta = 1`:
   0.52, 1.09, 2.00, 2.43 at :math:`L_0 = 0.5, 1, 2, 4`), so a receding front makes
   :math:`\\alpha < \\alpha_c(L_0)` more so and keeps receding, and a spreading one keeps
   spreading. The tolerance is far above the error of :math:`L_{mean}` (an area quadrature)
   and lets a quiescent front (:math:`\\alpha \\approx \\alpha_c`) be classified by its
   shape.
2. **tip-splitting** (code 2) when the perturbation has not decayed (relief at least its
   initial value) and either

   * :math:`N_f > m_0` at each of the last two classified times (a crest has split or a new
     finger has grown between the seeded ones; two times, so that a lobe flickering about
     the prominence threshold does not decide), or
   * :math:`R \\ge 1` at the last one: a shorter wavelength carries more amplitude than the
     seeded mode, i.e. it has overtaken it.

   Why 1: every single-crested shape measured or tried keeps :math:`R < 1`. A pure mode has
   :math:`R = 0`; the harmonics that the growing mode drives itself stay below it (at
   second order :math:`a_{2m_0} \\propto a_{m_0}^2`, and in the nonlinear stage of the
   spreading runs, where the trough sharpens into a cusp or a seam under a flat crest,
   :math:`R` levels off at 0.35-0.5, decaying as :math:`|a_m| \\sim m^{-1.4}`); a periodic
   parabola has :math:`R = 1/4`, a triangle wave :math:`1/9`; a box-shaped finger of
   width :math:`w` has :math:`R = \\max(|\\cos\\theta|,\\ |\\sin 3\\theta|/(3|\\sin\\theta|))`,
   :math:`\\theta = \\pi w/2W`, which tends to 1 only for a needle (:math:`w \\to 0`) or a
   slot (:math:`w \\to 2W`). Secondary fingers, by contrast, grow from a seed (noise) at
   their own, larger rate: with friction the short-time growth rate peaks at
   :math:`k_{S,m} \\approx 1.5`-5 (paper Fig. 8), well above the seeded :math:`k`, so their
   amplitude relative to the seeded mode grows without bound until they dominate. The
   finger count sees them first (at a tenth of the relief); :math:`R \\ge 1` catches an
   edge whose secondary lobes are not separated by cols deep enough to count.
3. **harmonic** (code 1) otherwise: one finger per seeded wavelength and no overtaking
   harmonic (or a perturbation that has decayed on a spreading front).
4. **unclassified** (code -1): the front has not receded and no output time has an
   outer-edge profile (a first curve that ends neither on a mirror nor on the midline).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import xarray as xr

from monolayer.analysis.spectrum import (
    FINGER_PROMINENCE,
    _check_strip,
    _outer_edges,
    edge_spectrum,
    finger_history,
)

__all__ = [
    "MORPHOLOGIES",
    "UNCLASSIFIED",
    "RETRACTING",
    "HARMONIC",
    "TIP_SPLITTING",
    "Morphology",
    "classify",
    "harmonic_ratio_history",
    "result_timeseries",
]

#: Class codes.
UNCLASSIFIED, RETRACTING, HARMONIC, TIP_SPLITTING = -1, 0, 1, 2

#: Names of the class codes.
MORPHOLOGIES = {
    UNCLASSIFIED: "unclassified",
    RETRACTING: "retracting",
    HARMONIC: "harmonic",
    TIP_SPLITTING: "tip-splitting",
}

#: Relative recession :math:`-\Delta L / L_{mean}(0)` beyond which a front is retracting.
FRONT_TOL = 1e-3

#: Top :math:`k_{band}` of the band of modes of the harmonic ratio.
K_BAND = 10.0

#: Harmonic ratio at which a shorter wavelength has overtaken the seeded mode.
OVERTAKE = 1.0

#: Consecutive final times with more fingers than seeded for a split to count.
PERSIST = 2


@dataclass(frozen=True)
class Morphology:
    """The class of a run's final state and the numbers it was decided on.

    Attributes
    ----------
    code : int
        -1 unclassified, 0 retracting, 1 harmonic, 2 tip-splitting (:data:`MORPHOLOGIES`).
    t : float
        Last output time :math:`t_f` (the front change is taken there).
    t_shape : float
        Time of the edge whose shape was classified (the last one with an outer-edge
        profile; NaN if none).
    front_change : float
        :math:`\\Delta L = L_{mean}(t_f) - L_{mean}(0)`.
    fingers : float
        Fingers per wavelength :math:`2W` at ``t_shape`` (NaN if none).
    seeded_mode : int
        :math:`m_0`.
    harmonic_ratio : float
        :math:`R = \\max_{m > m_0, k_m \\le k_{band}} |a_m|/|a_{m_0}|` at ``t_shape``.
    amplitude_growth : float
        :math:`|a_{m_0}(t_{shape})| / |a_{m_0}(0)|`.
    relief_growth : float
        Relief :math:`\\max y - \\min y` of the outer edge at ``t_shape`` over its initial
        value.
    reason : str
        Which criterion decided, with its numbers.
    """

    code: int
    t: float
    t_shape: float
    front_change: float
    fingers: float
    seeded_mode: int
    harmonic_ratio: float
    amplitude_growth: float
    relief_growth: float
    reason: str

    @property
    def name(self) -> str:
        """``"retracting"``, ``"harmonic"``, ``"tip-splitting"`` or ``"unclassified"``."""
        return MORPHOLOGIES[self.code]

    def __repr__(self) -> str:
        return (
            f"Morphology({self.name!r}, t={self.t:.4g}, dL={self.front_change:.4g}, "
            f"fingers={self.fingers:g}, R={self.harmonic_ratio:.3g}, "
            f"G={self.amplitude_growth:.3g}: {self.reason})"
        )


def _spectra(dataset: xr.Dataset, k_band: float) -> tuple[float, list[Any], np.ndarray, np.ndarray]:
    """Width, outer edges, :math:`|a_m|` on ``(t, m)`` for :math:`k_m \\le k_{band}` (NaN
    where there is no outer-edge profile) and the reliefs."""
    W = _check_strip(dataset)
    k = math.pi / W
    n_modes = max(1, int(math.floor(k_band / k * (1 + 1e-12))))
    edges = _outer_edges(dataset, W)
    amp = np.full((len(edges), n_modes + 1), np.nan)
    relief = np.full(len(edges), np.nan)
    for i, e in enumerate(edges):
        if e is not None:
            amp[i] = np.abs(edge_spectrum(e, W, n_modes)[1])
            relief[i] = float(e[:, 1].max() - e[:, 1].min())
    return W, edges, amp, relief


def _ratio(amp: np.ndarray, seeded_mode: int) -> np.ndarray:
    """:math:`R` on each row of :math:`|a_m|` (NaN where the seeded mode is 0 or missing)."""
    if amp.shape[1] <= seeded_mode + 1:
        return np.zeros(amp.shape[0])
    base = amp[:, seeded_mode]
    higher = np.max(amp[:, seeded_mode + 1 :], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(base > 0, higher / base, np.inf)


def harmonic_ratio_history(
    dataset: xr.Dataset, seeded_mode: int = 1, k_band: float = K_BAND
) -> xr.DataArray:
    """:math:`R(t) = \\max_{m > m_0,\\ k_m \\le k_{band}} |a_m(t)|/|a_{m_0}(t)|` of a strip run.

    Parameters
    ----------
    dataset
        A strip run's ``timeseries.nc`` (``edge_x``, ``edge_y``, ``edge_n`` on ``t``;
        attribute ``k``).
    seeded_mode
        :math:`m_0`, the mode of the seeded cosine (1 for :math:`\\cos kx`).
    k_band
        Top of the band of modes compared.

    Returns
    -------
    xarray.DataArray
        On ``t``; NaN where there is no outer-edge profile, ``inf`` where the seeded mode
        vanishes and a higher one does not.
    """
    _check_mode(seeded_mode)
    _, _, amp, _ = _spectra(dataset, k_band)
    return xr.DataArray(
        _ratio(amp, seeded_mode),
        dims=("t",),
        coords={"t": dataset["t"].values},
        name="harmonic_ratio",
        attrs={
            "long_name": f"max |a_m|/|a_{seeded_mode}| over {seeded_mode} < m, k_m <= {k_band:g}",
            "seeded_mode": seeded_mode,
            "k_band": k_band,
        },
    )


def _check_mode(seeded_mode: int) -> None:
    if isinstance(seeded_mode, bool) or not isinstance(seeded_mode, int | np.integer):
        raise ValueError(f"seeded_mode must be an integer >= 1, got {seeded_mode!r}")
    if seeded_mode < 1:
        raise ValueError(f"seeded_mode must be an integer >= 1, got {seeded_mode!r}")


def classify(
    dataset: xr.Dataset,
    seeded_mode: int = 1,
    *,
    front_tol: float = FRONT_TOL,
    prominence: float = FINGER_PROMINENCE,
    k_band: float = K_BAND,
    overtake: float = OVERTAKE,
    persist: int = PERSIST,
) -> Morphology:
    """Classify the final state of a strip run as retracting, harmonic or tip-splitting.

    The criteria and their justification are in the module docstring
    (:mod:`monolayer.analysis.morphology`); the keywords are its numbers.

    Parameters
    ----------
    dataset
        A strip run's ``timeseries.nc`` layout: ``L_mean``, ``edge_x``, ``edge_y``,
        ``edge_n`` on ``t`` (at least two output times), attribute ``k``; after changes of
        topology the extra curves follow the edge after rows of NaN
        (:func:`result_timeseries` builds it from a :class:`SimulationResult`).
    seeded_mode
        :math:`m_0`: the seeded edge is :math:`\\cos(m_0 k x)`, :math:`m_0` fingers per
        :math:`2W`.
    front_tol
        Retracting when :math:`\\Delta L < -` ``front_tol`` :math:`L_{mean}(0)`.
    prominence
        Finger threshold as a fraction of the relief
        (:func:`~monolayer.analysis.spectrum.finger_history`).
    k_band
        Top of the band of the harmonic ratio.
    overtake
        Tip-splitting when the harmonic ratio reaches this.
    persist
        Number of final classified times at which :math:`N_f > m_0` must hold.

    Returns
    -------
    Morphology
    """
    _check_mode(seeded_mode)
    if persist < 1:
        raise ValueError(f"persist must be >= 1, got {persist}")
    if "L_mean" not in dataset:
        raise ValueError("the dataset has no variable 'L_mean' (mean front position)")
    if dataset.sizes.get("t", 0) < 2:
        raise ValueError("classify needs at least two output times (the start and the end)")
    L_mean = np.asarray(dataset["L_mean"].values, dtype=float)
    times = np.asarray(dataset["t"].values, dtype=float)
    if not (np.isfinite(L_mean[0]) and np.isfinite(L_mean[-1])):
        raise ValueError("L_mean is not finite at the first or the last output time")
    dL = float(L_mean[-1] - L_mean[0])
    t_f = float(times[-1])

    _, _, amp, relief = _spectra(dataset, k_band)
    ok = np.flatnonzero(np.isfinite(relief))
    counts = finger_history(dataset, prominence).values
    ratio = _ratio(amp, seeded_mode)
    if ok.size and ok[0] == 0:
        a0, r0 = amp[0, seeded_mode], relief[0]
    else:
        a0, r0 = math.nan, math.nan
    if ok.size:
        j = int(ok[-1])
        shape = {
            "t_shape": float(times[j]),
            "fingers": float(counts[j]),
            "harmonic_ratio": float(ratio[j]),
            "amplitude_growth": _quotient(amp[j, seeded_mode], a0),
            "relief_growth": _quotient(relief[j], r0),
        }
    else:
        shape = {
            "t_shape": math.nan,
            "fingers": math.nan,
            "harmonic_ratio": math.nan,
            "amplitude_growth": math.nan,
            "relief_growth": math.nan,
        }

    def result(code: int, reason: str) -> Morphology:
        return Morphology(
            code, t_f, front_change=dL, seeded_mode=seeded_mode, reason=reason, **shape
        )

    if dL < -front_tol * abs(float(L_mean[0])):
        return result(RETRACTING, f"the mean front receded by {-dL:.3g} by t = {t_f:.4g}")
    if not ok.size:
        return result(UNCLASSIFIED, "no output time has an outer-edge profile")
    t_s = shape["t_shape"]
    if shape["relief_growth"] < 1.0:
        return result(
            HARMONIC,
            f"the perturbation decayed (relief x{shape['relief_growth']:.3g} at t = {t_s:.4g})",
        )
    last = ok[-persist:]
    if len(last) == persist and np.all(counts[last] > seeded_mode):
        n = ", ".join(f"{c:g}" for c in counts[last])
        return result(
            TIP_SPLITTING,
            f"{n} fingers per wavelength at the last {persist} times (seeded {seeded_mode})",
        )
    if shape["harmonic_ratio"] >= overtake:
        return result(
            TIP_SPLITTING,
            f"a shorter wavelength overtook the seeded mode (R = "
            f"{shape['harmonic_ratio']:.3g} >= {overtake:g} at t = {t_s:.4g})",
        )
    return result(
        HARMONIC,
        f"{shape['fingers']:g} finger(s) per wavelength, R = {shape['harmonic_ratio']:.3g} "
        f"< {overtake:g} at t = {t_s:.4g}",
    )


def _quotient(a: float, b: float) -> float:
    if not (math.isfinite(a) and math.isfinite(b)) or b == 0:
        return math.nan
    return float(a / b)


def result_timeseries(result: Any) -> xr.Dataset:
    """A :class:`~monolayer.freeboundary.result.SimulationResult` in the ``timeseries.nc``
    layout that :func:`classify` reads.

    The diagnostics and edges at the output times (``result.timeseries``,
    ``result.edges``), followed by the last good state (``result.edge`` at ``result.t``,
    with the diagnostics of the last accepted step) when the run stopped after its last
    output time (a stop criterion, a wall-time limit, a failure). Attributes are those of
    the run (parameters, ``k``, ``h_edge``, ...).
    """
    from monolayer.io.timeseries import timeseries_dataset

    ts, steps = result.timeseries, result.steps
    times = [float(t) for t in ts["t"].values]
    missing = [t for t in times if t not in result.edges]
    if missing:
        raise ValueError(f"the result has no edge at output time(s) {missing[:3]}")
    names = [str(v) for v in ts.data_vars]
    rows = {v: [float(x) for x in ts[v].values] for v in names}
    edges = [np.asarray(result.edges[t], dtype=float) for t in times]
    t_last = float(result.t)
    if not times or t_last > times[-1]:
        last = steps.sel(t=t_last, method="nearest")
        times.append(t_last)
        for v in names:
            rows[v].append(float(last[v]) if v in last else math.nan)
        edges.append(np.asarray(result.edge.points, dtype=float))
    return timeseries_dataset(times, rows, edges, dict(ts.attrs))
