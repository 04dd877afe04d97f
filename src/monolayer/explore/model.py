"""What the ``monolayer explore`` page shows, computed without a browser.

Every number comes from the library: :class:`~monolayer.linear.stability.LinearStability`
(:math:`\\omega(k, L_0)`, :math:`k_{S,m}`, :math:`\\omega_{S,m}`),
:func:`~monolayer.linear.amplitude.perturbation_amplitude` (:math:`L_0(t)` and
:math:`L_1(t)/L_{1,0}` in one integration), :func:`~monolayer.baseflow.edge_speed`,
:func:`~monolayer.baseflow.critical_alpha`, :func:`~monolayer.baseflow.wetting_state`,
:func:`~monolayer.linear.stability.most_unstable_map`,
:meth:`~monolayer.parameters.PhysicalParameters.to_dimensionless` and its scales, and, when
it is installed, ``monolayer.radial.critical_radius``. This module only reads the page's
text fields (every bad value becomes a message, never an exception), calls those functions
and packs their answers into small result objects for :mod:`monolayer.explore.app`.
"""

from __future__ import annotations

import functools
import importlib
import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from monolayer.baseflow import critical_alpha, edge_speed, wetting_state
from monolayer.linear.amplitude import perturbation_amplitude
from monolayer.linear.stability import LinearStability, most_unstable_map
from monolayer.parameters import TABLE1_RANGES, Parameters, PhysicalParameters

__all__ = [
    "DIMENSIONLESS",
    "PHYSICAL",
    "TABLE1_DIMENSIONLESS",
    "DEFAULT_PARAMETERS",
    "DEFAULT_PHYSICAL",
    "Field",
    "Point",
    "read_point",
    "Dispersion",
    "dispersion",
    "Evolution",
    "evolution",
    "Maps",
    "maps",
    "RadialResult",
    "disc_critical_radius",
    "Units",
    "units",
    "default_texts",
    "table1_range",
]

DIMENSIONLESS = ("Lambda", "beta", "alpha", "Ca")
PHYSICAL = ("ell", "mu", "h", "T", "Lc", "zeta", "xi", "gamma")
#: Page inputs that are not model parameters: the half-width at which omega(k) is shown
#: (and the trajectories start), the end of the time axis, the wavenumbers of L1(t).
OTHER = ("L0", "t_max", "ks")

#: The dimensionless rows of the paper's Table 1 (low, high); the physical rows are
#: :data:`monolayer.parameters.TABLE1_RANGES`.
TABLE1_DIMENSIONLESS: dict[str, tuple[float, float]] = {
    "Lambda": (1.0, 8.0),
    "beta": (0.04, 3.2),
    "alpha": (-10.0, -0.25),
    "Ca": (1e-4, 0.05),
}

#: The page's first point: the ``[physical]`` example of ``monolayer simulate --print-config``
#: (inside every Table 1 range; Lambda = 4, beta = 0.4, alpha = -1.25).
DEFAULT_PHYSICAL = PhysicalParameters(
    ell=200.0, mu=1e5, h=5.0, T=0.2, Lc=50.0, zeta=-10.0, xi=1.0, gamma=0.0
)
DEFAULT_PARAMETERS = DEFAULT_PHYSICAL.to_dimensionless()

#: Wavenumbers of the L1(t) plot when ``ks`` is "auto": these multiples of k_S,m.
AUTO_K_FACTORS = (0.5, 1.0, 2.0)
MAX_KS = 8
T_MAX_LIMIT = 1000.0
N_T = 201
#: The trajectories stop at these half-widths (the plots need no more; 1e5, the library's
#: default, costs several times the integration time at a blow-up for nothing visible).
L_MAX = 1e3
L_MIN = 1e-3
#: Tolerances of the page's integration of (ln L0, ln L1): 1e-8 relative is far below
#: what a plot shows and keeps an update well under a second at a blow-up.
RTOL, ATOL = 1e-8, 1e-10

#: The coarse (Lambda, beta) grid of the maps (the paper's Figs. 3, 6 and 8 cover it).
MAP_LAMBDA = np.linspace(0.0, 8.0, 33)
MAP_BETA = np.linspace(0.0, 3.2, 33)


def _fmt(value: float) -> str:
    return f"{value:g}"


def table1_range(name: str) -> tuple[float, float, str]:
    """(low, high, unit) of a parameter in the paper's Table 1 (dimensionless: no unit)."""
    if name in TABLE1_RANGES:
        return TABLE1_RANGES[name]
    low, high = TABLE1_DIMENSIONLESS[name]
    return low, high, ""


# --- reading the fields -------------------------------------------------------------------
@dataclass(frozen=True)
class Field:
    """One text field of the page: its value, or the message shown next to it.

    ``error`` (the value is unusable) and ``note`` (usable, but outside the paper's Table 1
    range, or advice) are empty strings when there is nothing to say.
    """

    name: str
    text: str
    value: float | None
    error: str = ""
    note: str = ""

    @property
    def ok(self) -> bool:
        return self.value is not None and not self.error


def parse_number(text: object) -> float:
    """The number typed in a field; ``ValueError`` with a short message otherwise."""
    if isinstance(text, bool):
        raise ValueError(f"not a number: {text!r}")
    if isinstance(text, int | float):
        return float(text)
    s = str(text).strip()
    if not s:
        raise ValueError("empty: type a number")
    try:
        return float(s)
    except ValueError:
        raise ValueError(f"not a number: {s!r}") from None


def _range_note(name: str, value: float) -> str:
    if name == "Ca" and value == 0.0:
        return ""  # no edge tension is the paper's own default
    low, high = TABLE1_DIMENSIONLESS[name]
    if low <= value <= high:
        return ""
    return f"outside Table 1 [{_fmt(low)}, {_fmt(high)}]"


def _check_with(cls: type, defaults: Mapping[str, float], name: str, value: float) -> Field:
    """Validate one value with the parameter class itself (the other fields at defaults).

    The library's ``ValueError`` is the message; its range warning about this field (a
    :class:`~monolayer.parameters.ParameterRangeWarning`) is the note.
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            cls(**{**defaults, name: value})
        except ValueError as exc:
            return Field(name, _fmt(value), None, str(exc))
    notes = [str(w.message) for w in caught if str(w.message).startswith(f"{name} ")]
    note = notes[0].split(";")[0] if notes else ""  # "... outside the paper's Table 1 range"
    return Field(name, _fmt(value), value, "", note)


def read_field(name: str, text: object) -> Field:
    """A parameter field (dimensionless or physical) read and validated on its own."""
    try:
        value = parse_number(text)
    except ValueError as exc:
        return Field(name, str(text), None, str(exc))
    if name in DIMENSIONLESS:
        f = _check_with(Parameters, DEFAULT_PARAMETERS.to_dict(), name, value)
        if f.ok:
            # alpha > 0 warns in Parameters too; Table 1's range covers that case.
            return Field(name, f.text, value, "", _range_note(name, value))
        return f
    if name in PHYSICAL:
        return _check_with(PhysicalParameters, DEFAULT_PHYSICAL.to_dict(), name, value)
    return read_other(name, text)


def read_other(name: str, text: object) -> Field:
    """``L0`` (> 0), ``t_max`` (> 0, at most :data:`T_MAX_LIMIT`) or ``ks``."""
    if name == "ks":
        return read_ks(text)
    try:
        value = parse_number(text)
    except ValueError as exc:
        return Field(name, str(text), None, str(exc))
    if not math.isfinite(value) or value <= 0:
        return Field(name, _fmt(value), None, f"{name} must be a finite number > 0")
    if name == "t_max" and value > T_MAX_LIMIT:
        return Field(name, _fmt(value), None, f"t_max must be <= {T_MAX_LIMIT:g}")
    return Field(name, _fmt(value), value)


@dataclass(frozen=True)
class KsField(Field):
    """The wavenumbers of the L1(t) plot: ``"auto"`` (multiples of k_S,m) or a list."""

    ks: tuple[float, ...] = ()


def read_ks(text: object) -> KsField:
    s = str(text).strip()
    if s.lower() in ("", "auto"):
        return KsField("ks", "auto", 0.0)
    values = []
    for part in s.replace(";", ",").split(","):
        if not part.strip():
            continue
        try:
            k = parse_number(part)
        except ValueError as exc:
            return KsField("ks", s, None, str(exc))
        if not (math.isfinite(k) and k > 0):
            return KsField("ks", s, None, f"wavenumbers must be finite and > 0, got {part.strip()}")
        values.append(k)
    if not values:
        return KsField("ks", s, None, "give 'auto' or a comma list of wavenumbers")
    if len(values) > MAX_KS:
        return KsField("ks", s, None, f"at most {MAX_KS} wavenumbers")
    return KsField("ks", s, 0.0, ks=tuple(values))


@dataclass(frozen=True)
class Point:
    """The page's current input: every field read, and the parameters if they are usable.

    ``source`` is ``"dimensionless"`` (the four groups are typed) or ``"physical"`` (the eight
    physical values are typed and the groups follow from
    :meth:`~monolayer.parameters.PhysicalParameters.to_dimensionless`; their fields then hold
    the converted values).
    """

    source: str
    fields: dict[str, Field]
    params: Parameters | None
    physical: PhysicalParameters | None
    L0: float | None
    t_max: float | None
    ks: tuple[float, ...] | None  # None: bad field; () means "auto"
    message: str = ""

    @property
    def ok(self) -> bool:
        return self.params is not None and None not in (self.L0, self.t_max, self.ks)

    def errors(self) -> dict[str, str]:
        """``{field: message}`` of the fields in use that are unusable."""
        used = (PHYSICAL if self.source == "physical" else DIMENSIONLESS) + OTHER
        return {n: f.error for n, f in self.fields.items() if f.error and n in used}


def default_texts() -> dict[str, str]:
    """The text of every field on a new page."""
    texts = {n: repr(float(getattr(DEFAULT_PARAMETERS, n))) for n in DIMENSIONLESS}
    texts.update({n: _fmt(getattr(DEFAULT_PHYSICAL, n)) for n in PHYSICAL})
    texts.update({"L0": "1", "t_max": "20", "ks": "auto"})
    return texts


def read_point(texts: Mapping[str, object], source: str = "dimensionless") -> Point:
    """Read the page's fields (missing ones take their defaults); never raises on bad text."""
    if source not in ("dimensionless", "physical"):
        raise ValueError(f"source must be 'dimensionless' or 'physical', got {source!r}")
    texts = {**default_texts(), **texts}
    fields_ = {n: read_field(n, texts[n]) for n in DIMENSIONLESS + PHYSICAL}
    others = {n: read_other(n, texts[n]) for n in OTHER}
    fields_.update(others)
    params = physical = None
    message = ""
    if source == "physical":
        bad = [n for n in PHYSICAL if not fields_[n].ok]
        if not bad:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")  # the notes already say it, per field
                    physical = PhysicalParameters(**{n: fields_[n].value for n in PHYSICAL})
                    params = physical.to_dimensionless()
            except ValueError as exc:
                message = str(exc)
                physical = params = None
        else:
            message = "fix the physical value(s) " + ", ".join(bad)
        if params is not None:
            for n in DIMENSIONLESS:  # the groups shown are the converted ones
                fields_[n] = read_field(n, repr(float(getattr(params, n))))
    else:
        bad = [n for n in DIMENSIONLESS if not fields_[n].ok]
        if not bad:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    params = Parameters(**{n: fields_[n].value for n in DIMENSIONLESS})
            except ValueError as exc:
                message = str(exc)
        else:
            message = "fix the value(s) " + ", ".join(bad)
    ks_field = others["ks"]
    ks = ks_field.ks if isinstance(ks_field, KsField) and ks_field.ok else None
    bad_other = [n for n in OTHER if not others[n].ok]
    if bad_other and not message:
        message = "fix " + ", ".join(bad_other)
    return Point(
        source,
        fields_,
        params,
        physical,
        others["L0"].value,
        others["t_max"].value,
        ks,
        message,
    )


# --- units --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Units:
    """Physical units of one dimensionless length, time and velocity (um, h, um/h)."""

    length: float
    time: float
    velocity: float


def units(physical: PhysicalParameters | None) -> Units | None:
    """The scales of :class:`~monolayer.parameters.PhysicalParameters`, or ``None``."""
    if physical is None:
        return None
    return Units(physical.length_scale, physical.time_scale, physical.velocity_scale)


# --- omega(k) -----------------------------------------------------------------------------
@dataclass(frozen=True)
class Dispersion:
    """:math:`\\omega(k, L_0)` on a log grid with its maximum :math:`(k_{S,m}, \\omega_{S,m})`
    from :meth:`LinearStability.most_unstable`."""

    L0: float
    k: NDArray
    omega: NDArray
    k_max: float
    omega_max: float
    at_boundary: bool

    @property
    def wavelength(self) -> float:
        """Most amplified wavelength :math:`2\\pi/k_{S,m}`."""
        return 2.0 * math.pi / self.k_max

    @property
    def e_folding_time(self) -> float:
        """:math:`1/\\omega_{S,m}` (``inf`` unless the front is unstable)."""
        return 1.0 / self.omega_max if self.omega_max > 0 else math.inf


def dispersion(params: Parameters, L0: float = 1.0, n_k: int = 241) -> Dispersion:
    """:math:`\\omega(k)` at half-width ``L0`` and its maximum (raises ``ValueError``)."""
    ls = LinearStability(params, L0_initial=L0)
    best = ls.most_unstable()
    k_lo = min(1e-2, best.k / 10.0)
    k_hi = max(30.0, best.k * 10.0)
    k = np.geomspace(k_lo, k_hi, n_k)
    return Dispersion(float(L0), k, ls.growth_rate(k), best.k, best.omega, best.at_boundary)


# --- L0(t), edge speed, L1(t) -------------------------------------------------------------
@dataclass(frozen=True)
class Evolution:
    """Base-flow trajectory and perturbation amplitudes from one
    :func:`~monolayer.linear.amplitude.perturbation_amplitude` call, with the edge speed
    :math:`u_0(L_0(t))`, the critical contractility and the state of the front.

    ``state`` is ``"blow-up"`` (finite-time singularity), ``"retraction"`` (the front
    retracts, :math:`\\alpha < \\alpha_c`), ``"quiescent"`` (:math:`\\alpha = \\alpha_c`: the
    edge is at rest) or ``"spreading"``.
    """

    t: NDArray
    k: NDArray
    L0: NDArray
    u0: NDArray
    amplitude: NDArray
    status: str
    message: str
    t_end: float
    alpha_c: float
    wetting: str
    state: str
    alpha_grid: NDArray
    u0_alpha: NDArray
    L0_initial: float = 1.0
    t_singular: float | None = None


def evolution(
    params: Parameters, ks: tuple[float, ...], t_max: float = 20.0, L0: float = 1.0
) -> Evolution:
    """Everything the time plots show at one point (raises ``ValueError`` on bad input)."""
    t = np.linspace(0.0, t_max, N_T)
    p = params
    res = perturbation_amplitude(
        np.asarray(ks, dtype=float),
        t,
        p.Lambda,
        p.beta,
        p.alpha,
        p.Ca,
        L0_initial=L0,
        rtol=RTOL,
        atol=ATOL,
        L_max=L_MAX,
        L_min=L_MIN,
    )
    ok = np.isfinite(res.L0)
    u0 = np.full_like(res.L0, np.nan)
    u0[ok] = edge_speed(res.L0[ok], p.Lambda, p.beta, p.alpha)
    alpha_c = float(critical_alpha(p.Lambda, p.beta, L0))
    wetting = wetting_state(p, L0)
    if wetting == "critical":
        state = "quiescent"
    elif res.status == "blow-up":
        state = "blow-up"
    elif wetting == "retracting":
        state = "retraction"
    else:
        state = "spreading"
    t_singular = None
    if res.status == "blow-up":
        # The trajectory's own estimate (perturbation_amplitude reports the message only).
        from monolayer.baseflow import front_position

        front = front_position(
            [0.0, t_max],
            p.Lambda,
            p.beta,
            p.alpha,
            L0,
            L_max=L_MAX,
            L_min=L_MIN,
            rtol=RTOL,
            atol=ATOL,
        )
        t_singular = None if front.t_singular is None else float(front.t_singular)
    span = max(1.0, abs(alpha_c), abs(p.alpha - alpha_c) * 1.5)
    lo, hi = min(p.alpha, alpha_c) - 0.5 * span, max(p.alpha, alpha_c) + 0.5 * span
    alpha_grid = np.linspace(lo, hi, 101)
    u0_alpha = edge_speed(L0, p.Lambda, p.beta, alpha_grid)
    return Evolution(
        t=t,
        k=res.k,
        L0=res.L0,
        u0=u0,
        amplitude=res.amplitude,
        status=res.status,
        message=res.message,
        t_end=float(res.t_end),
        alpha_c=alpha_c,
        wetting=wetting,
        state=state,
        alpha_grid=alpha_grid,
        u0_alpha=np.asarray(u0_alpha, dtype=float),
        L0_initial=float(L0),
        t_singular=t_singular,
    )


def wavenumbers(ks: tuple[float, ...], k_max: float) -> tuple[float, ...]:
    """The L1(t) plot's wavenumbers: ``ks``, or :data:`AUTO_K_FACTORS` times k_S,m."""
    return ks if ks else tuple(f * k_max for f in AUTO_K_FACTORS)


# --- maps ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class Maps:
    """:math:`k_{S,m}`, :math:`\\omega_{S,m}` (at one ``alpha``, ``Ca``, ``L0``) and
    :math:`\\alpha_c` over the coarse (Lambda, beta) grid, each of shape (Lambda, beta)."""

    Lambda: NDArray
    beta: NDArray
    k_max: NDArray
    omega_max: NDArray
    alpha_c: NDArray
    alpha: float
    Ca: float
    L0: float


@functools.lru_cache(maxsize=64)
def _unstable_map(alpha: float, Ca: float, L0: float):
    ds = most_unstable_map(MAP_LAMBDA, MAP_BETA, alpha, Ca, L0=L0)
    return ds.k_max.values, ds.omega_max.values


@functools.lru_cache(maxsize=16)
def _alpha_c_map(L0: float) -> NDArray:
    return critical_alpha(MAP_LAMBDA[:, None], MAP_BETA[None, :], L0)


def maps(alpha: float, Ca: float = 0.0, L0: float = 1.0) -> Maps:
    """The three maps, computed once per ``(alpha, Ca, L0)`` and cached
    (:func:`~monolayer.linear.stability.most_unstable_map`,
    :func:`~monolayer.baseflow.critical_alpha`)."""
    k_max, omega_max = _unstable_map(float(alpha), float(Ca), float(L0))
    return Maps(MAP_LAMBDA, MAP_BETA, k_max, omega_max, _alpha_c_map(float(L0)), alpha, Ca, L0)


def map_cache_info() -> tuple[int, int]:
    """(hits, misses) of the map cache."""
    info = _unstable_map.cache_info()
    return info.hits, info.misses


# --- disc critical radius -----------------------------------------------------------------
@dataclass(frozen=True)
class RadialResult:
    """The disc's critical radius from ``monolayer.radial.critical_radius``."""

    R: float
    status: str
    message: str


def _radial_function():
    try:
        module = importlib.import_module("monolayer.radial")
    except ModuleNotFoundError as exc:
        if exc.name in ("monolayer.radial",):
            return None
        raise
    return getattr(module, "critical_radius", None)


def radial_available() -> bool:
    """Whether ``monolayer.radial.critical_radius`` exists (the panel is skipped if not)."""
    return _radial_function() is not None


def disc_critical_radius(params: Parameters) -> RadialResult | None:
    """``R_c`` of a disc at these parameters, or ``None`` without ``monolayer.radial``."""
    fn = _radial_function()
    if fn is None:
        return None
    res = fn(params.Lambda, params.beta, params.alpha, params.Ca)
    return RadialResult(float(res.R), str(res.status), str(res.message))
