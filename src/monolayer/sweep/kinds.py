"""Registry of sweep job kinds: pure functions of one parameter point.

A *kind* is a function of keyword arguments (the parameters of one point) that returns a
``dict`` of scalars (the outputs). It is registered by name with :func:`register_kind`;
the parameters, their types and defaults are read from the function's signature, so
adding a kind is one decorated function::

    @register_kind(outputs={"u0": "edge speed u_0(L_0)"})
    def edge_speed(*, Lambda: float, beta: float, alpha: float, L0: float = 1.0) -> dict:
        from monolayer.baseflow import edge_speed

        return {"u0": edge_speed(L0, Lambda, beta, alpha)}

The built-in kinds call the library lazily (inside the function), so importing this module
costs nothing and a kind whose solver is missing fails only when it is used.
"""

from __future__ import annotations

import inspect
import math
import numbers
import typing
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "Kind",
    "KindParameter",
    "KINDS",
    "available_kinds",
    "get_kind",
    "register_kind",
]

Scalar = float | int | str | bool

#: Marks a parameter without a default (it must be fixed or swept).
REQUIRED: Any = inspect.Parameter.empty

_TYPE_NAMES = {float: "a real number", int: "an integer", str: "a string", bool: "a boolean"}


@dataclass(frozen=True)
class KindParameter:
    """One input of a kind: name, scalar type and default (``REQUIRED`` if none)."""

    name: str
    type: type | None = None
    default: Any = REQUIRED

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def coerce(self, value: Any) -> Any:
        """Return ``value`` converted to this parameter's type or raise ``ValueError``.

        ``float`` accepts integers (``Lambda = 1`` means 1.0) but not booleans or strings;
        ``int`` accepts integral numbers only.
        """
        if not isinstance(value, str | bool | numbers.Real):
            raise ValueError(f"must be a scalar, got {type(value).__name__} {value!r}")
        if self.type is None:
            return value
        if self.type is float:
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ValueError(f"must be a real number, got {type(value).__name__} {value!r}")
            value = float(value)
            if not math.isfinite(value):
                raise ValueError(f"must be finite, got {value!r}")
            return value
        if self.type is int:
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ValueError(f"must be an integer, got {type(value).__name__} {value!r}")
            if float(value) != int(value):  # type: ignore[call-overload]
                raise ValueError(f"must be an integer, got {value!r}")
            return int(value)  # type: ignore[call-overload]
        if not isinstance(value, self.type) or (self.type is not bool and isinstance(value, bool)):
            raise ValueError(
                f"must be {_TYPE_NAMES.get(self.type, self.type.__name__)}, "
                f"got {type(value).__name__} {value!r}"
            )
        return value


@dataclass(frozen=True)
class Kind:
    """A registered job kind.

    Attributes
    ----------
    name : str
        Name used in sweep files (``kind = "..."``).
    func : callable
        ``func(**point) -> dict[str, scalar]``; must be a pure function of its inputs.
    parameters : dict of str to KindParameter
        Inputs in signature order.
    outputs : dict of str to str
        Output names (dataset variables) and their descriptions (``long_name``).
    check : callable or None
        ``check(point)`` raises ``ValueError`` for a point that cannot run; called on every
        point before any job starts.
    description : str
        First line of the function's docstring.
    """

    name: str
    func: Callable[..., Mapping[str, Any]]
    parameters: dict[str, KindParameter]
    outputs: dict[str, str]
    check: Callable[[dict[str, Any]], None] | None = None
    description: str = ""
    extra: bool = field(default=False)

    def __repr__(self) -> str:
        params = ", ".join(
            p.name if p.required else f"{p.name}={p.default!r}" for p in self.parameters.values()
        )
        return f"Kind({self.name!r}: ({params}) -> {', '.join(self.outputs)})"

    def complete(self, given: Mapping[str, Any]) -> dict[str, Any]:
        """Return the full input of one point: ``given`` coerced, defaults filled in.

        Raises
        ------
        ValueError
            For an unknown or missing parameter, or a value of the wrong type.
        """
        unknown = [name for name in given if name not in self.parameters]
        if unknown and not self.extra:
            raise ValueError(
                f"unknown parameter {unknown[0]!r} for kind {self.name!r}; "
                f"it takes {', '.join(self.parameters)}"
            )
        missing = [p.name for p in self.parameters.values() if p.required and p.name not in given]
        if missing:
            raise ValueError(
                f"kind {self.name!r} needs parameter(s) {', '.join(map(repr, missing))}, "
                "fixed or swept"
            )
        point: dict[str, Any] = {}
        for p in self.parameters.values():
            if p.name in given:
                try:
                    point[p.name] = p.coerce(given[p.name])
                except ValueError as exc:
                    raise ValueError(f"parameter {p.name!r} {exc}") from None
            else:
                point[p.name] = p.default
        for name in unknown:
            point[name] = KindParameter(name).coerce(given[name])
        return point

    def validate_point(self, point: dict[str, Any]) -> None:
        """Run the kind's own check (for example physical ranges) on a complete point."""
        if self.check is not None:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                self.check(point)


#: All registered kinds by name.
KINDS: dict[str, Kind] = {}


def register_kind(
    name: str | None = None,
    *,
    outputs: Mapping[str, str] | typing.Sequence[str],
    check: Callable[[dict[str, Any]], None] | None = None,
    replace: bool = False,
) -> Callable[[Callable[..., Mapping[str, Any]]], Callable[..., Mapping[str, Any]]]:
    """Register a function of one point as a sweep kind (decorator).

    Parameters
    ----------
    name : str, optional
        Kind name; defaults to the function's name.
    outputs : mapping or sequence of str
        Names of the scalars the function returns (with descriptions if a mapping).
    check : callable, optional
        ``check(point)`` that raises ``ValueError`` for an invalid point; run before any job.
    replace : bool, default False
        Allow replacing an existing kind of the same name.

    Returns
    -------
    callable
        The decorator; it returns the function unchanged.
    """
    outs = dict(outputs) if isinstance(outputs, Mapping) else {o: o for o in outputs}

    def decorate(func: Callable[..., Mapping[str, Any]]) -> Callable[..., Mapping[str, Any]]:
        kind_name = name or func.__name__
        if kind_name in KINDS and not replace and KINDS[kind_name].func is not func:
            raise ValueError(f"sweep kind {kind_name!r} is already registered")
        try:
            hints = typing.get_type_hints(func)
        except Exception:  # unresolvable annotations: no type checks
            hints = {}
        params: dict[str, KindParameter] = {}
        extra = False
        for p in inspect.signature(func).parameters.values():
            if p.kind is inspect.Parameter.VAR_KEYWORD:
                extra = True
                continue
            if p.kind in (inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.POSITIONAL_ONLY):
                raise TypeError(f"sweep kind {kind_name!r}: parameters must be keywords")
            typ = hints.get(p.name)
            params[p.name] = KindParameter(p.name, typ if typ in _TYPE_NAMES else None, p.default)
        doc = inspect.getdoc(func) or ""
        KINDS[kind_name] = Kind(
            kind_name, func, params, outs, check, doc.splitlines()[0] if doc else "", extra
        )
        return func

    return decorate


def get_kind(name: str) -> Kind:
    """Return the kind registered as ``name`` or raise ``ValueError`` listing the known ones."""
    try:
        return KINDS[name]
    except KeyError:
        raise ValueError(
            f"unknown sweep kind {name!r}; available: {', '.join(sorted(KINDS))}"
        ) from None


def available_kinds() -> list[Kind]:
    """All registered kinds, sorted by name."""
    return [KINDS[name] for name in sorted(KINDS)]


# ---------------------------------------------------------------------------------------
# Built-in kinds. Each imports the library inside the function so that only the kinds used
# need their solver, and so that a worker process imports what it needs.
# ---------------------------------------------------------------------------------------


def _check_parameters(point: dict[str, Any]) -> None:
    from monolayer.parameters import Parameters

    Parameters(point["Lambda"], point["beta"], point.get("alpha", 0.0), point.get("Ca", 0.0))


def _check_parameters_L0(point: dict[str, Any]) -> None:
    _check_parameters(point)
    if point.get("L0", 1.0) <= 0:
        raise ValueError(f"parameter 'L0' must be > 0, got {point['L0']!r}")


def _scalar(value: Any) -> float:
    """A float from a float, a NumPy scalar or a 0-d/size-1 array."""
    return float(getattr(value, "item", lambda: value)())


@register_kind(
    outputs={"alpha_c": "critical contractile number alpha_c (u_y^0(L_0) = 0)"},
    check=_check_parameters_L0,
)
def critical_alpha(*, Lambda: float, beta: float, L0: float = 1.0) -> dict[str, float]:
    """Critical contractility alpha_c(Lambda, beta) of the flat front (paper Fig. 6)."""
    from monolayer.baseflow import critical_alpha

    return {"alpha_c": _scalar(critical_alpha(Lambda, beta, L0))}


@register_kind(
    outputs={
        "k_max": "most amplified short-time wavenumber k_S,m",
        "omega_max": "maximum short-time growth rate omega_S,m",
        "at_boundary": "1 where the maximum is at the smallest k searched (k_S,m -> 0)",
    },
    check=_check_parameters_L0,
)
def most_unstable(
    *, Lambda: float, beta: float, alpha: float, Ca: float = 0.0, L0: float = 1.0
) -> dict[str, float]:
    """Most unstable wavenumber k_S,m and growth rate omega_S,m (paper Figs. 4, 8)."""
    from monolayer.linear.stability import LinearStability
    from monolayer.parameters import Parameters

    result = LinearStability(Parameters(Lambda, beta, alpha, Ca), L0_initial=L0).most_unstable()
    return {
        "k_max": _scalar(result.k),
        "omega_max": _scalar(result.omega),
        "at_boundary": int(bool(getattr(result, "at_boundary", False))),
    }


@register_kind(outputs={"omega": "growth rate omega(k) at L_0"}, check=_check_parameters_L0)
def growth_rate(
    *, k: float, Lambda: float, beta: float, alpha: float, L0: float = 1.0, Ca: float = 0.0
) -> dict[str, float]:
    """Exponential growth rate omega(k; L0) of an edge perturbation of wavenumber k."""
    from monolayer.linear.exact import growth_rate

    return {"omega": _scalar(growth_rate(k, L0, Lambda, beta, alpha, Ca))}


@register_kind(outputs={"u0": "flat-front edge speed u_y^0(L_0)"}, check=_check_parameters_L0)
def edge_speed(*, Lambda: float, beta: float, alpha: float, L0: float = 1.0) -> dict[str, float]:
    """Flat-front edge speed u_0 = dL_0/dt at front position L0."""
    from monolayer.baseflow import edge_speed

    return {"u0": _scalar(edge_speed(L0, Lambda, beta, alpha))}


def _simulation_config(point: Mapping[str, Any]) -> dict[str, Any]:
    """A point of the ``simulation`` kind as a run configuration (0 means the default)."""
    return {
        "parameters": {name: point[name] for name in ("Lambda", "beta", "alpha", "Ca")},
        "initial": {"k": point["k"], "amplitude": point["amplitude"]},
        "mesh": {
            "h_edge": point["h_edge"] or "auto",
            "h_bulk": point["h_bulk"] or "auto",
            "order": point["order"],
        },
        "time": {
            name: point[name]
            for name in ("t_end", "stepper", "rtol", "atol", "max_steps", "wall_time_limit")
        },
        "output": {"n_outputs": 2},  # no intermediate output times for the stepper to land on
    }


def _check_simulation(point: dict[str, Any]) -> None:
    """The run configuration's own checks (:mod:`monolayer.freeboundary.config`), up front."""
    _check_parameters(point)
    from monolayer.freeboundary.config import load_config

    load_config(_simulation_config(point))


@register_kind(
    outputs={
        "t_final": "time reached",
        "L1": "perturbation amplitude L_1 = (h(pi/k) - h(0))/2 at t_final",
        "L_mean": "mean front position at t_final",
        "area": "area of the half-cell domain at t_final",
        "fingers": "crests of the edge per wavelength at t_final",
        "run_status": "0 reached t_end, 1 stopped by a criterion",
        "steps": "accepted time steps",
        "remeshes": "remeshes",
    },
    check=_check_simulation,
)
def simulation(
    *,
    Lambda: float,
    beta: float,
    alpha: float,
    k: float,
    t_end: float,
    Ca: float = 0.0,
    amplitude: float = 0.01,
    h_edge: float = 0.0,
    h_bulk: float = 0.0,
    order: int = 2,
    stepper: str = "rk45",
    rtol: float = 1e-5,
    atol: float = 1e-8,
    max_steps: int = 0,
    wall_time_limit: float = 0.0,
) -> dict[str, Any]:
    """Free-boundary run to t_end; final L1, L_mean, area and finger count.

    ``h_edge = 0`` (``h_bulk = 0``) takes the solver's default mesh size
    (:func:`monolayer.freeboundary.mesh.default_mesh`); ``max_steps = 0`` and
    ``wall_time_limit = 0`` mean no limit. The run is
    :meth:`Simulation.from_config <monolayer.freeboundary.Simulation.from_config>` of the
    point (with the default ``[contact]`` check). A run that fails (status -1) raises, so the
    job is recorded as failed.
    """
    point = dict(locals())  # the keyword arguments of this point
    from monolayer.freeboundary import Simulation, SimulationError

    sim = Simulation.from_config(_simulation_config(point))
    result = sim.run(t_end)
    if result.status < 0:
        raise SimulationError(result.message)
    last = result.steps.isel(t=-1)  # the last accepted step
    return {
        "t_final": float(result.t),
        "L1": float(last["L1"]),
        "L_mean": float(last["L_mean"]),
        "area": float(last["area"]),
        "fingers": float(last["fingers"]) if "fingers" in last else float("nan"),
        "run_status": int(result.status),
        "steps": int(result.stats["steps"]),
        "remeshes": int(result.stats.get("remeshes", 0)),
    }


def _morphology_mesh(point: Mapping[str, Any]) -> tuple[float, float]:
    """``(h_edge, h_bulk)`` of a ``morphology`` point; 0 takes the coarse defaults
    ``h_edge = min(0.15, 0.6/Lambda)``, ``h_bulk = max(0.5, h_edge)``."""
    lam = float(point["Lambda"])
    h_edge = float(point["h_edge"]) or (min(0.15, 0.6 / lam) if lam > 0 else 0.15)
    h_bulk = float(point["h_bulk"]) or max(0.5, h_edge)
    return h_edge, h_bulk


def _morphology_config(point: Mapping[str, Any]) -> dict[str, Any]:
    """A point of the ``morphology`` kind as a run configuration (merging on contact)."""
    h_edge, h_bulk = _morphology_mesh(point)
    return {
        "parameters": {name: point[name] for name in ("Lambda", "beta", "alpha", "Ca")},
        "initial": {
            "k": point["k"],
            "amplitude": point["amplitude"],
            "random_modes": point["noise_modes"],
            "random_amplitude": point["noise"],
            "seed": point["seed"],
        },
        "mesh": {"h_edge": h_edge, "h_bulk": h_bulk, "order": 2},
        "time": {name: point[name] for name in ("t_end", "stepper", "rtol", "atol", "max_steps")},
        "contact": {"mode": "merge", "merge_distance": point["merge_distance"]},
        "output": {"n_outputs": point["n_outputs"]},
    }


def _check_morphology(point: dict[str, Any]) -> None:
    """Physics, the run configuration's checks and the classifier's needs, up front."""
    _check_parameters(point)
    for name in ("noise", "h_edge", "h_bulk", "L_max"):
        if point[name] < 0:
            raise ValueError(f"parameter {name!r} must be >= 0, got {point[name]!r}")
    if point["n_outputs"] < 3:
        raise ValueError(
            f"parameter 'n_outputs' must be >= 3 (the classifier compares the last two "
            f"output times with the first), got {point['n_outputs']!r}"
        )
    if point["L_max"] and point["L_max"] <= 1.0 + abs(point["amplitude"]):
        raise ValueError(
            f"parameter 'L_max' must be 0 (no limit) or beyond the initial front "
            f"(1 + |amplitude|), got {point['L_max']!r}"
        )
    h_edge, _ = _morphology_mesh(point)
    if h_edge > math.pi / point["k"] / 8:
        raise ValueError(
            f"h_edge = {h_edge:g} is coarser than an eighth of the half-cell pi/k = "
            f"{math.pi / point['k']:.4g}: take a smaller k or h_edge"
        )
    from monolayer.freeboundary.config import load_config

    load_config(_morphology_config(point))


#: The topology event of a sheet cut through at its midline.
_SPLIT = "sheet split at the midline"


@register_kind(
    outputs={
        "morphology": "class: -1 unclassified, 0 retracting, 1 harmonic, 2 tip-splitting",
        "L1_growth": "|a_1(t)|/|a_1(0)|, growth of the seeded cosine amplitude",
        "fingers": "fingers per wavelength 2 pi/k (prominence 0.1 of the relief)",
        "harmonic_ratio": "max |a_m|/|a_1| over m >= 2, k_m <= 10",
        "front_change": "L_mean(t_final) - L_mean(0)",
        "L_mean": "mean front position at t_final",
        "t_final": "time reached",
        "run_status": "-1 failed, 0 reached t_end, 1 stopped (L_max, contact, max_steps)",
        "midline_splits": "times the sheet split at its midline (a sulcus reaching y = 0)",
        "topology_events": "changes of topology (merges, holes, splits) during the run",
        "alpha_c": "linear-theory critical contractility alpha_c(Lambda, beta) at L_0 = 1",
    },
    check=_check_morphology,
)
def morphology(
    *,
    Lambda: float,
    beta: float,
    alpha: float,
    k: float = 0.5,
    t_end: float = 30.0,
    Ca: float = 0.0,
    amplitude: float = 0.05,
    noise: float = 2e-3,
    noise_modes: int = 12,
    seed: int = 0,
    h_edge: float = 0.0,
    h_bulk: float = 0.0,
    stepper: str = "rk45",
    rtol: float = 1e-3,
    atol: float = 1e-6,
    merge_distance: float = 2.0,
    n_outputs: int = 16,
    L_max: float = 0.0,
    max_steps: int = 0,
) -> dict[str, Any]:
    """Morphology of a seeded strip run: retracting, harmonic or tip-splitting (Sec. 4).

    One free-boundary run (:meth:`Simulation.from_config
    <monolayer.freeboundary.Simulation.from_config>`, ``[contact] mode = "merge"``: the run
    goes on through changes of topology) of the edge
    :math:`y = 1 - A\\cos kx + \\sum_{m=1}^{M} \\epsilon_m \\cos mkx` on the half-cell
    :math:`0 \\le x \\le \\pi/k`, with :math:`A` = ``amplitude`` and the
    :math:`\\epsilon_m` normal random numbers of standard deviation ``noise``
    (:math:`M` = ``noise_modes``, ``seed``): the seed of the secondary modes, which the
    discretisation alone provides at a mesh-dependent :math:`10^{-8}`-:math:`10^{-4}`. It
    runs to ``t_end``, or until the mean front passes ``L_max`` (0: no limit), and its
    stored edges are classified by :func:`monolayer.analysis.morphology.classify`.

    Coarse numerics, chosen so that a job takes seconds to a minute: ``h_edge = 0`` is
    :math:`\\min(0.15, 0.6/\\Lambda)` (the polarity boundary layer is :math:`1/\\Lambda`
    wide), ``h_bulk = 0`` is :math:`\\max(0.5, h_{edge})`, ``rtol = 1e-3``, contacts merged
    at 2 edge spacings. A run that fails (status -1) or stops early is classified on the
    state it reached; it is ``unclassified`` (-1) when it ended before half of ``t_end``
    without reaching ``L_max`` and without receding.
    """
    point = dict(locals())
    from monolayer.analysis.morphology import (
        RETRACTING,
        UNCLASSIFIED,
        classify,
        result_timeseries,
    )
    from monolayer.baseflow import critical_alpha
    from monolayer.freeboundary import Simulation

    sim = Simulation.from_config(_morphology_config(point))
    limit = f"the mean front passed L_max = {L_max:g}"
    if L_max:
        sim.add_stop_condition(
            "L_max", lambda s: limit if s.last_record()["L_mean"] > L_max else False
        )
    result = sim.run(t_end)
    found = classify(result_timeseries(result))
    code = found.code
    early = float(result.t) < 0.5 * t_end and result.message != limit
    if result.status != 0 and early and code != RETRACTING:
        code = UNCLASSIFIED
    last = result.steps.isel(t=-1)
    events = [dict(e) for e in sim.state.events]
    return {
        "morphology": int(code),
        "L1_growth": float(found.amplitude_growth),
        "fingers": float(found.fingers),
        "harmonic_ratio": float(found.harmonic_ratio),
        "front_change": float(found.front_change),
        "L_mean": float(last["L_mean"]),
        "t_final": float(result.t),
        "run_status": int(result.status),
        "midline_splits": sum(e.get("kind") == _SPLIT for e in events),
        "topology_events": len(events),
        "alpha_c": _scalar(critical_alpha(Lambda, beta, 1.0)),
    }
