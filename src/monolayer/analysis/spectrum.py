"""Wavelength selection of a strip run: the edge's cosine spectrum and its finger count.

On the half-cell :math:`0 \\le x \\le W = \\pi/k` with mirrors at :math:`x = 0` and
:math:`x = W`, the edge :math:`y = h(x)` extends to an even function of period :math:`2W`,
so it is a cosine series with base wavenumber :math:`\\pi/W = k`:

.. math::

    h(x) = \\sum_{m \\ge 0} a_m \\cos\\frac{m\\pi x}{W}, \\qquad
    a_0 = \\frac1W \\int_0^W h\\,dx, \\qquad
    a_m = \\frac2W \\int_0^W h(x)\\cos\\frac{m\\pi x}{W}\\,dx \\quad (m \\ge 1),

mode :math:`m` having wavenumber :math:`k_m = m\\pi/W` and :math:`m` crests per period
:math:`2W`. With the paper's edge :math:`L = L_0 - L_1\\cos kx` (eqn initial),
:math:`a_1 = -L_1` (:func:`~monolayer.freeboundary.diagnostics.cosine_amplitude`).

An edge that overhangs is not a graph. Its spectrum is then that of its *envelope*

.. math::

    h_{env}(x) = \\max\\{\\, y : (x, y) \\text{ on the edge} \\,\\},

the outermost extent of the tissue at each :math:`x` (the front seen from outside, the tips
of overhanging fingers included, the pockets under them left out). On a graph
:math:`h_{env} = h`, so one definition holds for every edge.

The count of fingers (:func:`finger_history`) is that of
:func:`~monolayer.analysis.crests.finger_count`, with a threshold of prominence
relative to the edge's relief, so it does not depend on the amplitude and ignores mesh-scale
wiggles.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr
from numpy.typing import ArrayLike, NDArray
from scipy.fft import dct

from monolayer.analysis.crests import finger_count

__all__ = [
    "outer_edge",
    "edge_envelope",
    "edge_spectrum",
    "spectrum_history",
    "dominant_wavenumber",
    "mean_wavenumber",
    "mode_growth_rates",
    "finger_history",
    "linear_most_amplified",
    "FINGER_PROMINENCE",
]

#: Default threshold of :func:`finger_history`: a crest is a finger when its prominence is at
#: least this fraction of the edge's relief :math:`\max h - \min h`.
FINGER_PROMINENCE = 0.1

#: Points of each P2 element in the envelope of an overhanging edge.
_SUBDIVISIONS = 8


def outer_edge(points: ArrayLike, width: float, *, rtol: float = 1e-8) -> NDArray | None:
    """The outer edge as a height profile from :math:`x = 0` to :math:`x = W`, or ``None``.

    After changes of topology the stored points hold the edge, then the curves of the
    further pieces of the sheet, holes and islands, separated by rows of NaN. When the first
    curve runs from the mirror :math:`x = 0` to the mirror :math:`x = W` (both ends within
    ``rtol * max(1, W)`` of them) it is the outer edge. Once the sheet has split at its
    midline the first curve ends on :math:`y = 0`: the profile is then the edges of all the
    pieces (the curves with an end on :math:`y = 0`) in the order of :math:`x`, joined
    along :math:`y = 0` across the gaps between them (height 0: no tissue), each gap given a
    midpoint so that the P2 vertex, midpoint alternation is kept. ``None`` for a first curve
    that ends anywhere else.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    gaps = np.flatnonzero(np.isnan(pts).any(axis=1))
    chunks = [c[1:] if i else c for i, c in enumerate(np.split(pts, gaps))] if gaps.size else [pts]
    first = chunks[0]
    tol = rtol * max(1.0, float(width))
    if len(first) < 2:
        return None
    if abs(first[0, 0]) <= tol and abs(first[-1, 0] - width) <= tol:
        return first

    def on_midline(c: NDArray[np.float64]) -> bool:
        return len(c) >= 2 and (abs(c[0, 1]) <= tol or abs(c[-1, 1]) <= tol)

    if not on_midline(first):
        return None
    sheets = sorted((c for c in chunks if on_midline(c)), key=lambda c: float(c[0, 0]))
    corner = np.array([[0.0, 0.0]])
    rows: list[NDArray[np.float64]] = []
    at = corner[0] if abs(sheets[0][0, 0]) > tol else None  # (the tissue left x = 0)
    for c in sheets:
        if at is not None:  # across the gap from the last end on y = 0
            rows += [at[None, :], [[0.5 * (at[0] + c[0, 0]), 0.0]]]
        rows.append(c[:-1] if abs(c[-1, 1]) <= tol else c)
        at = c[-1] if abs(c[-1, 1]) <= tol else None
    if at is not None:
        rows += [at[None, :], [[0.5 * (at[0] + width), 0.0]], [[float(width), 0.0]]]
    profile = np.vstack(rows)
    if abs(profile[0, 0]) > tol or abs(profile[-1, 0] - width) > tol:
        return None
    return profile


def edge_envelope(
    points: ArrayLike, width: float, n_grid: int | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Upper envelope :math:`h_{env}(x_j)` of the edge on the uniform grid
    :math:`x_j = jW/M`, :math:`j = 0, \\dots, M`.

    An odd number of points is read as P2 elements (vertex, midpoint, vertex, ...), each
    the quadratic arc :math:`p(\\xi)`, :math:`\\xi \\in [0, 1]`, through its three points at
    :math:`\\xi = 0, \\tfrac12, 1`, drawn with 8 chords; an even number as a polyline. The
    envelope is the largest height of the chords over each grid point (vertical chords
    count by their upper end).

    Parameters
    ----------
    points
        Ordered edge points ``(N, 2)`` from :math:`x = 0` to :math:`x = W`.
    width
        Half-cell width :math:`W`.
    n_grid
        Number of grid intervals :math:`M` (default: 1024, or 4 per chord if more).

    Returns
    -------
    x, h : (M + 1,) arrays
    """
    pts = _chords(np.asarray(points, dtype=float).reshape(-1, 2))
    M = max(1024, 4 * len(pts)) if n_grid is None else int(n_grid)
    if M < 1:
        raise ValueError(f"n_grid must be >= 1, got {n_grid}")
    dx = float(width) / M
    xa, xb = pts[:-1, 0], pts[1:, 0]
    ya, yb = pts[:-1, 1], pts[1:, 1]
    lo, hi = np.minimum(xa, xb) / dx, np.maximum(xa, xb) / dx
    eps = 1e-9
    j_lo = np.clip(np.ceil(lo - eps), 0, M).astype(np.intp)
    j_hi = np.clip(np.floor(hi + eps), 0, M).astype(np.intp)
    counts = np.maximum(j_hi - j_lo + 1, 0)
    seg = np.repeat(np.arange(len(xa)), counts)
    start = np.cumsum(counts) - counts
    j = j_lo[seg] + np.arange(seg.size) - start[seg]
    span = xb - xa
    vertical = np.abs(span) <= eps * dx
    safe = np.where(vertical, 1.0, span)
    s = np.clip((j * dx - xa[seg]) / safe[seg], 0.0, 1.0)
    y = np.where(vertical[seg], np.maximum(ya, yb)[seg], ya[seg] + s * (yb - ya)[seg])
    env = np.full(M + 1, -np.inf)
    np.maximum.at(env, j, y)
    if not np.all(np.isfinite(env)):
        raise ValueError("the edge does not cover 0 <= x <= W")
    return np.linspace(0.0, float(width), M + 1), env


def _chords(pts: NDArray[np.float64]) -> NDArray[np.float64]:
    """The P2 arcs of an odd number of points as a polyline of 8 chords each."""
    if len(pts) % 2 == 0 or len(pts) < 3:
        return pts
    p0, p1, p2 = pts[:-2:2], pts[1:-1:2], pts[2::2]
    xi = np.arange(_SUBDIVISIONS) / _SUBDIVISIONS
    b0 = ((1 - xi) * (1 - 2 * xi))[None, :, None]
    b1 = (4 * xi * (1 - xi))[None, :, None]
    b2 = (xi * (2 * xi - 1))[None, :, None]
    arcs = b0 * p0[:, None] + b1 * p1[:, None] + b2 * p2[:, None]
    return np.vstack([arcs.reshape(-1, 2), pts[-1:]])


def _graph_weights(x: NDArray[np.float64]) -> NDArray[np.float64]:
    """Quadrature weights :math:`w_i` with :math:`\\int_{x_0}^{x_N} f \\approx \\sum w_i f_i`.

    Odd point count: on each triple :math:`x_0 < x_1 < x_2` the integral of the quadratic
    interpolant (Simpson's rule with an off-centre midpoint, as in
    :func:`~monolayer.freeboundary.diagnostics.cosine_amplitude`); even count: trapezoids.
    """
    w = np.zeros_like(x)
    if len(x) % 2 == 0:
        d = np.diff(x)
        w[:-1] += d / 2
        w[1:] += d / 2
        return w
    x0, x1, x2 = x[:-2:2], x[1:-1:2], x[2::2]
    H = x2 - x0
    t = (x1 - x0) / H
    np.add.at(w, np.arange(0, len(x) - 2, 2), H * (3 * t - 1) / (6 * t))
    w[1:-1:2] = H / (6 * t * (1 - t))
    np.add.at(w, np.arange(2, len(x), 2), H * (2 - 3 * t) / (6 * (1 - t)))
    return w


def edge_spectrum(
    points: ArrayLike, width: float, n_modes: int | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Cosine amplitudes :math:`a_m`, :math:`m = 0, \\dots,` ``n_modes``, of an edge.

    .. math::

        a_0 = \\frac1W \\int_0^W h\\,dx, \\qquad
        a_m = \\frac2W \\int_0^W h(x)\\cos\\frac{m\\pi x}{W}\\,dx,

    with :math:`h` the edge height where the edge is a graph (:math:`x` strictly increasing
    along the points) and its envelope :math:`h_{env}` where it overhangs. On a graph the
    integrals are taken on the points themselves: Simpson's rule on each vertex, midpoint,
    vertex triple of a P2 edge (exact for quadratics, error :math:`O(H^4)` in the element
    length :math:`H`), trapezoids for an even point count. Otherwise :math:`h_{env}` is
    sampled by :func:`edge_envelope` on :math:`M = \\max(1024, 4 N_{chords})` intervals and
    integrated by the trapezoidal rule, which is the rule of the even :math:`2W`-periodic
    extension (a discrete cosine transform of type I).

    Parameters
    ----------
    points
        Ordered edge points ``(N, 2)`` from :math:`x = 0` to :math:`x = W` (a P2 edge: an odd
        number, alternating vertex and midpoint).
    width
        Half-cell width :math:`W = \\pi/k`.
    n_modes
        Highest mode (default: one per P2 element, :math:`(N - 1)/2`; the grid resolves no
        more).

    Returns
    -------
    wavenumbers : (n_modes + 1,) array
        :math:`k_m = m\\pi/W`.
    amplitudes : (n_modes + 1,) array
        :math:`a_m` (signed).
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(pts) < 2 or not np.all(np.isfinite(pts)):
        raise ValueError("an edge needs at least 2 finite points")
    W = float(width)
    if not (math.isfinite(W) and W > 0):
        raise ValueError(f"width must be a finite number > 0, got {width!r}")
    n = max(1, (len(pts) - 1) // 2) if n_modes is None else int(n_modes)
    if n < 0:
        raise ValueError(f"n_modes must be >= 0, got {n_modes}")
    m = np.arange(n + 1)
    x, y = pts[:, 0], pts[:, 1]
    if np.all(np.diff(x) > 0):
        w = _graph_weights(x)
        a = (2.0 / W) * (np.cos(np.outer(m, x) * (np.pi / W)) @ (w * y))
    else:
        xg, h = edge_envelope(pts, W, n_grid=max(1024, 4 * len(_chords(pts)), 2 * n))
        M = len(xg) - 1
        c = dct(h, type=1) / M  # trapezoidal rule: a_m = (2/W) (W/M) (DCT-I)_m / 2
        a = np.zeros(n + 1)
        a[: min(n, M) + 1] = c[: min(n, M) + 1]
    a[0] /= 2.0
    return (m * (np.pi / W)).astype(np.float64), np.asarray(a, dtype=np.float64)


def _check_strip(dataset: xr.Dataset) -> float:
    """The half-cell width :math:`W = \\pi/k` of a strip run (ValueError for discs)."""
    kind = dataset.attrs.get("geometry_kind")
    if kind in ("disc", "ring"):
        raise ValueError(
            f"a {kind} run has no strip edge: its spectrum is azimuthal, not in x "
            "(see monolayer.plotting.discs)"
        )
    if "k" not in dataset.attrs:
        raise ValueError("the dataset has no attribute 'k' (the strip's base wavenumber)")
    for name in ("edge_x", "edge_y", "edge_n"):
        if name not in dataset:
            raise ValueError(f"the dataset has no variable {name!r} (no edge curves)")
    return math.pi / float(dataset.attrs["k"])


def _outer_edges(dataset: xr.Dataset, width: float) -> list[NDArray | None]:
    ex, ey = dataset["edge_x"].values, dataset["edge_y"].values
    counts = np.asarray(dataset["edge_n"].values, dtype=int)
    return [
        outer_edge(np.column_stack([ex[i, :n], ey[i, :n]]), width) for i, n in enumerate(counts)
    ]


def spectrum_history(dataset: xr.Dataset, n_modes: int | None = None) -> xr.DataArray:
    """:math:`|a_m|(t)` of the outer edge at each output time of a run.

    Parameters
    ----------
    dataset
        A strip run's ``timeseries.nc`` (``edge_x``, ``edge_y``, ``edge_n`` on ``t``;
        attribute ``k``).
    n_modes
        Highest mode (default: the smallest number of P2 elements of the stored edges, so
        every edge resolves every mode).

    Returns
    -------
    xarray.DataArray
        Dimensions ``(t, m)``, coordinate ``wavenumber`` :math:`m\\pi/W` on ``m``; NaN at the
        times without an outer edge profile (:func:`outer_edge`; a sheet split at its
        midline has one, its gaps at height 0).
    """
    W = _check_strip(dataset)
    edges = _outer_edges(dataset, W)
    if n_modes is None:
        sizes = [(len(e) - 1) // 2 for e in edges if e is not None]
        n_modes = max(1, min(sizes)) if sizes else 1
    amp = np.full((len(edges), n_modes + 1), np.nan)
    for i, e in enumerate(edges):
        if e is not None:
            amp[i] = np.abs(edge_spectrum(e, W, n_modes)[1])
    m = np.arange(n_modes + 1)
    return xr.DataArray(
        amp,
        dims=("t", "m"),
        coords={
            "t": dataset["t"].values,
            "m": m,
            "wavenumber": ("m", m * math.pi / W, {"long_name": "wavenumber m pi/W"}),
        },
        name="amplitude",
        attrs={
            "long_name": "|a_m|, cosine amplitude of the edge (its envelope where it overhangs)",
            "width": W,
        },
    )


def dominant_wavenumber(spectrum: xr.DataArray) -> xr.DataArray:
    """Wavenumber of the largest :math:`|a_m|`, :math:`m \\ge 1`, at each time (NaN where the
    spectrum is)."""
    amp = spectrum.isel(m=slice(1, None))
    ok = amp.notnull().all("m")
    idx = amp.fillna(-1.0).argmax("m")
    k = amp["wavenumber"].values[idx.values]
    return xr.DataArray(
        np.where(ok.values, k, np.nan),
        dims=("t",),
        coords={"t": spectrum["t"].values},
        name="dominant_wavenumber",
        attrs={"long_name": "wavenumber of the largest |a_m|, m >= 1"},
    )


def mean_wavenumber(spectrum: xr.DataArray, k_max: float | None = None) -> xr.DataArray:
    """Power-weighted mean wavenumber of the edge's relief at each time,

    .. math::

        \\bar k = \\frac{\\sum_{1 \\le m,\\ k_m \\le k_{max}} k_m\\,a_m^2}
                      {\\sum_{1 \\le m,\\ k_m \\le k_{max}} a_m^2},

    the first moment of the power spectrum over a band (:math:`m \\ge 1`: the mean front is
    left out). Unlike the wavenumber of the largest mode it does not jump between
    neighbouring modes of nearly equal amplitude (a broad band of growing modes); a pure
    mode gives its own :math:`k_m`. The band matters: mesh-scale wiggles (modes near one per
    element) and the :math:`1/k` tail of an envelope with jumps (an overhanging edge) carry
    little power but large :math:`k`, so take :math:`k_{max}` a few times the wavenumbers of
    interest (e.g. :math:`3 k_{S,m}`). NaN where the spectrum is.

    Parameters
    ----------
    spectrum
        :func:`spectrum_history`.
    k_max
        Top of the band (default: every mode of ``spectrum``).
    """
    amp = spectrum.isel(m=slice(1, None))
    k = amp["wavenumber"].values
    if k_max is not None:
        amp, k = amp.isel(m=k <= k_max), k[k <= k_max]
        if k.size == 0:
            raise ValueError(f"no mode m >= 1 with wavenumber <= k_max = {k_max:g}")
    power = amp.values**2
    total = power.sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        mean = np.where(total > 0, (power * k).sum(axis=1) / total, np.nan)
    band = "all modes" if k_max is None else f"k_m <= {k_max:g}"
    return xr.DataArray(
        mean,
        dims=("t",),
        coords={"t": spectrum["t"].values},
        name="mean_wavenumber",
        attrs={"long_name": f"power-weighted mean wavenumber sum k a^2 / sum a^2, m >= 1, {band}"},
    )


def mode_growth_rates(spectrum: xr.DataArray, t_start: float, t_end: float) -> xr.DataArray:
    """Mean growth rate of each mode between two output times,

    .. math::

        \\bar\\omega_m = \\frac{\\ln|a_m(t_1)| - \\ln|a_m(t_0)|}{t_1 - t_0},

    to set against the linear theory's :math:`\\omega(k_m, L_0)` while the modes are small
    (a mode whose amplitude passes through zero in between has no meaningful rate). The
    times are the output times nearest ``t_start`` and ``t_end``.
    """
    a0 = spectrum.sel(t=t_start, method="nearest")
    a1 = spectrum.sel(t=t_end, method="nearest")
    dt = float(a1["t"]) - float(a0["t"])
    if not dt > 0:
        raise ValueError(
            f"t_end must come after t_start (output times {float(a0['t'])}, {float(a1['t'])})"
        )
    with np.errstate(divide="ignore", invalid="ignore"):
        rate = (np.log(a1.values) - np.log(a0.values)) / dt
    return xr.DataArray(
        rate,
        dims=("m",),
        coords={"m": spectrum["m"].values, "wavenumber": ("m", spectrum["wavenumber"].values)},
        name="growth_rate",
        attrs={"long_name": "d ln|a_m|/dt", "t_start": float(a0["t"]), "t_end": float(a1["t"])},
    )


def finger_history(
    dataset: xr.Dataset, prominence: float = FINGER_PROMINENCE, floor: float | None = None
) -> xr.DataArray:
    """Fingers per wavelength :math:`2W` at each output time of a run.

    A crest of the outer edge counts as a finger when its topographic prominence
    (:func:`~monolayer.analysis.crests.finger_count`) exceeds

    .. math::

        \\max\\bigl(\\,f\\,(\\max h - \\min h),\\ \\delta\\bigr),

    a fraction :math:`f` (``prominence``) of the edge's relief, i.e. of the prominence of the
    highest crest. The relative threshold makes the count independent of the amplitude (a
    pure mode :math:`m` counts :math:`m` fingers at every amplitude, in the linear stage as
    in the nonlinear one) and ignores ripples: with :math:`f = 0.1` a bump must stand a tenth
    of the trough-to-tip height above the col that leads to a higher crest, so a lagging
    finger counts until it is overtaken and a wiggle of the mesh (:math:`\\lesssim h_{edge}^3`)
    never does. The absolute floor :math:`\\delta` makes a flat front, whose relief is noise,
    finger-free.

    Parameters
    ----------
    dataset
        A strip run's ``timeseries.nc``.
    prominence
        The fraction :math:`f`, in ``[0, 1)``.
    floor
        :math:`\\delta` in the run's length unit (default :math:`10^{-3} h_{edge}`, the
        solver's own ``fingers`` diagnostic threshold, or :math:`10^{-6} W` without the
        attribute ``h_edge``).

    Returns
    -------
    xarray.DataArray
        Dimension ``t``; NaN where the outer edge does not span the half-cell.
    """
    if not 0.0 <= prominence < 1.0:
        raise ValueError(f"prominence is a fraction of the relief in [0, 1), got {prominence}")
    W = _check_strip(dataset)
    if floor is None:
        h_edge = dataset.attrs.get("h_edge")
        floor = 1e-3 * float(h_edge) if h_edge is not None else 1e-6 * W
    counts = np.full(dataset.sizes["t"], np.nan)
    for i, e in enumerate(_outer_edges(dataset, W)):
        if e is not None:
            relief = float(e[:, 1].max() - e[:, 1].min())
            counts[i] = finger_count(e, max(prominence * relief, float(floor)))
    return xr.DataArray(
        counts,
        dims=("t",),
        coords={"t": dataset["t"].values},
        name="fingers",
        attrs={
            "long_name": "fingers per wavelength 2W (crests of prominence above "
            f"{prominence:g} of the relief)",
            "prominence": prominence,
            "floor": float(floor),
        },
    )


def linear_most_amplified(dataset: xr.Dataset) -> float:
    """:math:`k_{S,m}` of the run's parameters: the maximum over :math:`k` of the short-time
    growth rate :math:`\\omega_S(k) = \\omega(k, L_0(0))` of the linear theory
    (:meth:`monolayer.linear.stability.LinearStability.most_unstable`).

    The parameters are the attributes ``param_Lambda``, ``param_beta``, ``param_alpha``,
    ``param_Ca``; :math:`L_0(0)` is the run's first mean front ``L_mean`` (1 without it).
    NaN where the maximum lies at the end of the searched range (no interior maximum).
    """
    from monolayer.linear.stability import LinearStability
    from monolayer.parameters import Parameters

    missing = [
        f"param_{n}" for n in ("Lambda", "beta", "alpha") if f"param_{n}" not in dataset.attrs
    ]
    if missing:
        raise ValueError(f"the dataset has no parameters ({', '.join(missing)})")
    a = dataset.attrs
    params = Parameters(
        float(a["param_Lambda"]),
        float(a["param_beta"]),
        float(a["param_alpha"]),
        float(a.get("param_Ca", 0.0)),
    )
    L0 = 1.0
    if "L_mean" in dataset and dataset.sizes.get("t", 0) and np.isfinite(dataset["L_mean"][0]):
        L0 = float(dataset["L_mean"][0])
    best = LinearStability(params, L0_initial=L0).most_unstable()
    return float("nan") if best.at_boundary else best.k
