"""Nonlinear (free-boundary) runs behind the paper's figures.

A :class:`RunSpec` names one simulation completely: the dimensionless groups, the
wavenumber ``k`` of the half-cell :math:`0 \\le x \\le \\pi/k`, the initial amplitude
:math:`L_{1,0}` of the edge :math:`y = 1 - L_{1,0}\\cos kx` (plus, optionally, random
cosine modes :math:`m k`), the final time, the output times and the numerics.
:func:`run_simulation` runs it with :class:`monolayer.freeboundary.Simulation` and returns a
:class:`RunRecord`: the diagnostics (:math:`L_1`, mean front), the edge curves at the output
times and, at the snapshot times, :math:`|u|` and :math:`|p|` sampled at the vertices and
edge midpoints of every (curved, deformed) element.

Nothing here plots, and nothing raises for a failed run: a run that cannot be done (the
solver is missing, the initial mesh is invalid, the integration breaks down) comes back with
``status`` ``"unavailable"`` or ``"failed"`` and a ``message``, keeping whatever it computed
before the failure, so a figure can draw the linear theory alone and say why.
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from monolayer._version import __version__

# Reference-triangle points at which fields are sampled (vertices, then edge midpoints), and
# the four sub-triangles they span (P2 fields are drawn piecewise linearly on them).
from monolayer.io.p2 import P2_POINTS as SUBDIVISION_POINTS
from monolayer.io.p2 import P2_SUBTRIANGLES as SUBDIVISION_TRIANGLES  # noqa: F401
from monolayer.parameters import Parameters

__all__ = ["RunSpec", "RunRecord", "run_simulation", "solver_fingerprint", "SOLVER_CALLS"]

#: Version of the stored record layout and of this runner; part of every cache key.
RECORD_VERSION = 4

#: Number of simulations actually run in this process (cache hits do not count).
SOLVER_CALLS = {"count": 0}


#: ``RunSpec.contact`` values.
CONTACT_MODES = ("off", "merge", "stop")


@dataclass(frozen=True)
class RunSpec:
    """Inputs of one free-boundary run (everything that changes its result).

    Parameters
    ----------
    Lambda, beta, alpha, Ca : float
        Dimensionless groups.
    k : float
        Wavenumber; the half-cell is :math:`0 \\le x \\le \\pi/k`.
    amplitude : float
        Initial perturbation :math:`L_{1,0}`.
    t_end : float
        Final (dimensionless) time.
    n_out : int
        Number of equally spaced output times on :math:`[0, t_{end}]` (diagnostics, edges).
    snapshots : tuple of float
        Times at which the fields :math:`|u|, |p|` are sampled (the final time is always
        sampled as well).
    h_edge, h_bulk : float
        Mesh sizes on the edge and in the bulk.
    order : int
        Finite-element order.
    rtol : float
        Relative tolerance of the adaptive time integrator.
    dt_max : float or None
        Largest time step.
    wall_time_limit : float or None
        Seconds after which the run stops (status ``"stopped"``, last state kept).
    random_modes : int
        Add the cosine modes :math:`m = 1..` ``random_modes`` (wavenumbers :math:`mk`) with
        normal random amplitudes of standard deviation ``random_amplitude`` drawn with
        ``seed`` (the ``[initial]`` keys of a configuration); 0: the single mode only.
    random_amplitude : float
    seed : int
    contact : {"off", "merge", "stop"}
        The ``[contact]`` mode: ``"off"`` runs until the solver's own checks stop it;
        ``"merge"`` goes on through the changes of topology (holes, islands, the sheet
        split at its midline); ``"stop"`` stops at the first contact.
    stepper, linear_solver : str
        ``[time] stepper`` and ``[solver] linear``; empty: the solver's defaults.
    """

    Lambda: float
    beta: float
    alpha: float
    k: float
    amplitude: float
    t_end: float
    Ca: float = 0.0
    n_out: int = 21
    snapshots: tuple[float, ...] = ()
    h_edge: float = 0.05
    h_bulk: float = 0.25
    order: int = 2
    rtol: float = 1e-5
    dt_max: float | None = None
    wall_time_limit: float | None = None
    random_modes: int = 0
    random_amplitude: float = 0.0
    seed: int = 0
    contact: str = "off"
    stepper: str = ""
    linear_solver: str = ""

    def __post_init__(self) -> None:
        if self.contact not in CONTACT_MODES:
            raise ValueError(f"contact must be one of {CONTACT_MODES}, got {self.contact!r}")

    @property
    def params(self) -> Parameters:
        return Parameters(self.Lambda, self.beta, self.alpha, self.Ca)

    @property
    def output_times(self) -> NDArray[np.float64]:
        return np.linspace(0.0, self.t_end, self.n_out)

    def config(self) -> dict[str, Any]:
        """The run as a configuration mapping (for :meth:`Simulation.from_config`)."""
        return {
            "parameters": {
                "Lambda": self.Lambda,
                "beta": self.beta,
                "alpha": self.alpha,
                "Ca": self.Ca,
            },
            "initial": {"k": self.k, "amplitude": self.amplitude, **self._random()},
            "mesh": {"h_edge": self.h_edge, "h_bulk": self.h_bulk, "order": self.order},
            "time": {
                "t_end": self.t_end,
                "rtol": self.rtol,
                "dt_max": self.dt_max or 0.0,
                "wall_time_limit": self.wall_time_limit or 0.0,
                **({"stepper": self.stepper} if self.stepper else {}),
            },
            **({"solver": {"linear": self.linear_solver}} if self.linear_solver else {}),
            "output": {"n_outputs": self.n_out},
            **({"contact": {"mode": self.contact}} if self.contact != "off" else {}),
        }

    def _random(self) -> dict[str, Any]:
        """The random-mode keys of ``[initial]`` (none for a single-mode run)."""
        if not self.random_modes:
            return {}
        return {
            "random_modes": int(self.random_modes),
            "random_amplitude": float(self.random_amplitude),
            "seed": int(self.seed),
        }

    def to_dict(self) -> dict[str, Any]:
        """The inputs as a JSON-ready dict (the random-mode keys only when there are modes,
        so single-mode runs keep their cache keys)."""
        d = asdict(self)
        d["snapshots"] = [float(s) for s in self.snapshots]
        for name in ("random_modes", "random_amplitude", "seed"):
            d.pop(name)
        d.update(self._random())
        if self.contact == "off":  # (the runs without a contact check keep their keys)
            d.pop("contact")
        for name in ("stepper", "linear_solver"):  # (so do runs with the default method)
            if not d[name]:
                d.pop(name)
        return d

    def key(self) -> str:
        """Hash of the inputs, the package version and the solver's source fingerprint."""
        blob = json.dumps(
            {
                "spec": self.to_dict(),
                "version": __version__,
                "solver": solver_fingerprint(),
                "record": RECORD_VERSION,
            },
            sort_keys=True,
        )
        return hashlib.sha256(blob.encode()).hexdigest()[:20]

    def label(self) -> str:
        noise = (
            f", random modes 1..{self.random_modes} of {self.random_amplitude:g} (seed {self.seed})"
            if self.random_modes
            else ""
        )
        merge = ", through topology changes" if self.contact == "merge" else ""
        return (
            f"Lambda={self.Lambda:g}, beta={self.beta:g}, alpha={self.alpha:g}, k={self.k:g}"
            f"{noise}, t_end={self.t_end:g}{merge}"
        )


@dataclass
class RunRecord:
    """Result of one run, as stored in the cache.

    Attributes
    ----------
    spec : RunSpec
    status : str
        :func:`~monolayer.freeboundary.result.status_name` of the run's status:
        ``"reached_end"`` (reached ``t_end``), ``"stopped"`` (a stop criterion), ``"failed"`` (the
        solver broke down; data up to the last good state) or ``"unavailable"`` (no data).
    message : str
    t : ndarray
        Output times reached.
    L1, L1_cos, L_mean : ndarray
        Diagnostics at ``t`` (mirror heights, first cosine coefficient, mean front).
    edges : dict of float to (N, 2) array
        Edge points of the half-cell at output times.
    fields : dict of float to dict of arrays
        ``{"x", "y", "u", "p"}``: coordinates and :math:`|u|`, :math:`|p|` at the
        :data:`SUBDIVISION_POINTS` of every element (arrays of shape ``(n_el, 6)``).
    wall_time : float
        Seconds the run took.
    cached : bool
        True when the record was read from the cache.
    events : list of dict or None
        Changes of topology (``contact="merge"``): time, kind, position, distance, area of
        each, as in ``sim.state.events``; None for a record that did not keep them.
    """

    spec: RunSpec
    status: str
    message: str
    t: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    L1: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    L1_cos: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    L_mean: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    edges: dict[float, NDArray[np.float64]] = field(default_factory=dict)
    fields: dict[float, dict[str, NDArray[np.float64]]] = field(default_factory=dict)
    wall_time: float = 0.0
    cached: bool = False
    events: list[dict[str, Any]] | None = field(default_factory=list)

    @property
    def usable(self) -> bool:
        """At least two output times were computed."""
        return self.status != "unavailable" and self.t.size >= 2

    @property
    def t_last(self) -> float:
        return float(self.t[-1]) if self.t.size else 0.0

    def amplitude_ratio(self) -> NDArray[np.float64]:
        """:math:`L_1(t)/L_1(0)` from the cosine coefficient (mirror heights where NaN);
        NaN for a run without a seeded single mode (``amplitude = 0``)."""
        a = np.where(np.isfinite(self.L1_cos), self.L1_cos, self.L1)
        if self.spec.amplitude == 0:
            return np.full_like(a, np.nan)
        return a / self.spec.amplitude

    def event_counts(self) -> dict[str, int]:
        """Number of changes of topology of each kind (e.g. ``"sulcus sealed"``)."""
        counts: dict[str, int] = {}
        for ev in self.events or []:
            kind = str(ev.get("kind", "?"))
            counts[kind] = counts.get(kind, 0) + 1
        return counts

    def first_event(self) -> float:
        """Time of the first change of topology (NaN if none)."""
        times = [float(ev["t"]) for ev in self.events or [] if "t" in ev]
        return min(times) if times else float("nan")

    def __repr__(self) -> str:
        return (
            f"RunRecord({self.spec.label()}, status={self.status!r}, t_last={self.t_last:.4g}, "
            f"snapshots={sorted(self.fields)}, "
            f"events={'?' if self.events is None else len(self.events)}, "
            f"wall={self.wall_time:.1f}s, cached={self.cached})"
        )


_FINGERPRINT: dict[str, str] = {}


def solver_fingerprint() -> str:
    """Hash of the free-boundary solver's source files ("none" if it is not installed).

    Part of every cache key, so a change of the solver invalidates cached runs.
    """
    if "value" not in _FINGERPRINT:
        h = hashlib.sha256()
        try:
            import monolayer.freeboundary as fb

            folder = Path(fb.__file__).parent
            for path in sorted(folder.glob("*.py")):
                h.update(path.name.encode())
                h.update(path.read_bytes())
            _FINGERPRINT["value"] = h.hexdigest()[:16]
        except Exception:  # noqa: BLE001 - any import failure means "no solver"
            _FINGERPRINT["value"] = "none"
    return _FINGERPRINT["value"]


def _sample_fields(sim: Any) -> dict[str, NDArray[np.float64]]:
    """|u| and |p| at the vertices of every element of the current deformed mesh."""
    import ngsolve as ngs

    d = sim.disc
    rule = ngs.IntegrationRule([tuple(p) for p in SUBDIVISION_POINTS], [1.0] * 6)
    pts = d.mesh.MapToAllElements(rule, ngs.VOL)
    out = {
        "x": np.asarray(ngs.x(pts)).reshape(-1, 6),
        "y": np.asarray(ngs.y(pts)).reshape(-1, 6),
        "u": np.asarray(ngs.Norm(d.fields.u)(pts)).reshape(-1, 6),
        "p": np.asarray(ngs.Norm(d.fields.p)(pts)).reshape(-1, 6),
    }
    return {k: np.array(v, dtype=float) for k, v in out.items()}


class _Grab:
    """A writer calling ``func(sim)`` (the snapshot sampler of :func:`run_simulation`)."""

    def __init__(self, func: Callable[[Any], None]) -> None:
        self.write = func


def run_simulation(spec: RunSpec) -> RunRecord:
    """Run one free-boundary simulation; never raises for a failed or impossible run.

    Parameters
    ----------
    spec : RunSpec

    Returns
    -------
    RunRecord
    """
    try:
        from monolayer.freeboundary import Simulation
    except Exception as exc:  # noqa: BLE001
        return RunRecord(spec, "unavailable", f"free-boundary solver not importable: {exc}")
    SOLVER_CALLS["count"] += 1
    wall0 = time.perf_counter()
    fields: dict[float, dict[str, NDArray[np.float64]]] = {}
    snaps = np.asarray(sorted(set(spec.snapshots)), float)

    def grab(sim: Any) -> None:
        if snaps.size and np.any(np.abs(snaps - sim.t) <= 1e-9 * max(1.0, sim.t)):
            try:
                fields[float(sim.t)] = _sample_fields(sim)
            except Exception:  # noqa: BLE001 - fields are optional
                pass

    try:
        sim = Simulation.from_config(
            spec.config(), contact=False if spec.contact == "off" else None
        )
        if snaps.size:  # a writer: the integrator lands on its times (fields are solved there)
            from monolayer.freeboundary.schedules import AtOutputTimes

            sim.add_writer("figure-fields", _Grab(grab), AtOutputTimes(snaps))
        outs = np.union1d(spec.output_times, snaps[(snaps > 0) & (snaps <= spec.t_end)])
        res = sim.run(spec.t_end, output_times=outs)
    except Exception as exc:  # noqa: BLE001 - reported on the panel, never fatal
        msg = f"{type(exc).__name__}: {exc}".strip()
        return RunRecord(spec, "failed", msg, wall_time=time.perf_counter() - wall0)
    ts = res.timeseries
    t = np.asarray(ts["t"].values, float)
    if res.status == 0 and t.size and float(t[-1]) not in fields and spec.snapshots:
        try:  # the final state
            fields[float(t[-1])] = _sample_fields(sim)
        except Exception:  # noqa: BLE001
            pass
    from monolayer.freeboundary.result import status_name

    status = status_name(res.status)  # the run-status words: reached_end, stopped, failed
    # keep only the requested output times (snapshots are in fields/edges)
    keep = np.array([np.any(np.abs(spec.output_times - ti) <= 1e-9 * max(1.0, ti)) for ti in t])
    if t.size and not keep[-1]:
        keep[-1] = True
    series = {name: np.asarray(ts[name].values, float)[keep] for name in ("L1", "L1_cos", "L_mean")}
    t = t[keep]
    edges = {float(k): np.asarray(v, float) for k, v in res.edges.items()}
    if res.status != 0:
        # a run that stopped between output times: add its last accepted (good) state
        steps = res.steps
        t_good = float(res.t)
        if steps.sizes.get("t", 0) and (t.size == 0 or t_good > t[-1] * (1 + 1e-12)):
            row = steps.sel(t=t_good, method="nearest")
            t = np.append(t, float(row["t"]))
            for name in series:
                series[name] = np.append(series[name], float(row[name]))
        if t.size:
            edges[float(t[-1])] = np.asarray(res.edge.points, float)
        if t.size and float(t[-1]) not in fields and spec.snapshots:
            try:
                if res.status < 0:
                    # a failure leaves the mesh at the last good state but the fields at the
                    # attempt that failed: solve them again at the last good state
                    sim.disc.rhs(sim.state.y)
                fields[float(t[-1])] = _sample_fields(sim)
            except Exception:  # noqa: BLE001 - fields are optional
                pass
    events = [dict(ev) for ev in getattr(getattr(sim, "state", None), "events", []) or []]
    return RunRecord(
        spec=spec,
        status=status,
        message=str(res.message),
        t=t,
        edges=edges,
        fields=fields,
        wall_time=time.perf_counter() - wall0,
        events=json.loads(json.dumps(events, default=float)),
        **series,
    )
