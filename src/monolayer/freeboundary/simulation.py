"""Free-boundary simulation of the spreading monolayer (paper Secs. 2 and 4).

:class:`Simulation` integrates the edge of the half-cell :math:`0\\le x\\le\\pi/k` in time:
at every stage the polarity :math:`\\nabla^2 p = \\Lambda^2 p` (:math:`p = n` on the edge) and
the force balance :math:`\\nabla\\cdot\\sigma + f = 0` (:math:`\\sigma n = -\\mathrm{Ca}\\,
\\kappa n`) are solved on the current domain by P2 finite elements on a curved ALE mesh, and
the edge moves with the kinematic condition :math:`(\\partial_t x_s - u)\\cdot n = 0`.
Time stepping is an adaptive embedded Runge-Kutta pair on the edge coefficients; the mesh is
rebuilt from the edge curve when its quality drops.

The run loop owns stop criteria (end time, step count, wall time, amplitude, user stops),
callbacks and writers on schedules, and a built-in validity check: a tangled mesh, a NaN or
a collapsing step size stops the run with a diagnosis, keeping the last good state.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import xarray as xr
from numpy.typing import ArrayLike, NDArray

from monolayer.freeboundary import diagnostics as diag
from monolayer.freeboundary.discretisation import Discretisation, InvalidMeshError
from monolayer.freeboundary.edge import EdgeCurve
from monolayer.freeboundary.mesh import MeshSpec, default_mesh
from monolayer.freeboundary.schedules import AtEnd, IterationInterval, Schedule
from monolayer.freeboundary.stepping import ERROR_NORMS, StepOutcome, get_stepper
from monolayer.parameters import Parameters

__all__ = ["Simulation", "SimulationResult", "SimulationError"]

DIAGNOSTICS = {
    "dt": "accepted step size",
    "L1": "(h(pi/k) - h(0))/2",
    "L1_cos": "-(2k/pi) int h cos(kx) dx (NaN when the edge is not a graph)",
    "L_mean": "mean front position, area k/pi",
    "area": "area of the half-cell domain",
    "speed_min": "smallest edge normal speed u.n",
    "speed_max": "largest edge normal speed u.n",
    "fingers": "crests of the edge per wavelength 2 pi/k",
    "min_quality": "smallest element shape quality (1 equilateral, <= 0 inverted)",
    "n_nodes": "mesh vertices",
    "remeshes": "remeshes so far",
}


#: Tangential motions of the edge nodes (see :class:`Discretisation`); the first is the default.
TANGENTIAL_MOTIONS = ("lagrangian", "vertical", "normal")

#: Remeshing grades the edge points by curvature: at most this turning (radians) between
#: neighbouring points, down to 1/_REMESH_REFINE of the spacing (EdgeCurve.resampled).
_REMESH_MAX_TURN = 0.1
_REMESH_REFINE = 4.0

#: Remesh when the edge turns by more than this (radians) at one point whose segments are
#: still longer than the finest graded spacing (a sharpening trough).
_REMESH_TURN = 0.35

#: Edge-point spacings (in h_edge) tried in turn when netgen fails to remesh.
_REMESH_SPACINGS = (0.5, 0.45, 0.55, 0.4)

#: Smallest step (relative to max(1, t)) tried again after a step whose edge crossed itself.
_GEOMETRIC_DT_MIN = 1e-5


def _largest_turn(points: NDArray[np.float64]) -> tuple[float, float]:
    """Largest turning angle between consecutive segments and the shorter segment there."""
    seg = np.diff(points, axis=0)
    length = np.linalg.norm(seg, axis=1)
    a, b = seg[:-1], seg[1:]
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = (a * b).sum(axis=1)
    turn = np.abs(np.arctan2(cross, dot))
    if not len(turn):
        return 0.0, 0.0
    i = int(np.argmax(turn))
    return float(turn[i]), float(min(length[i], length[i + 1]))


def _error_scale(points: NDArray[np.float64]) -> float:
    """Length scale of the local error test: the largest edge height, at least 1.

    Not the width pi/k: x up to pi/k would loosen the tolerance by 1/k on wide cells (31x at
    k = 0.1).
    """
    return max(1.0, float(np.max(np.abs(points[:, 1]))))


def _edge_problem(curve: EdgeCurve) -> str | None:
    """Diagnosis of an edge the solver cannot continue with, or ``None``."""
    tol = 1e-9 * curve.width
    x = curve.x
    if np.any(x < -tol) or np.any(x > curve.width + tol):
        return "the edge crossed a mirror line (a sulcus closing at the mirror)"
    if not curve.is_graph() and curve.self_intersects():
        return "the edge intersects itself (fingers or a sulcus touching)"
    return None


class SimulationError(RuntimeError):
    """A simulation could not continue (carries the diagnosis)."""


@dataclass
class SimulationResult:
    """Outcome of :meth:`Simulation.run`.

    Attributes
    ----------
    timeseries : xarray.Dataset
        Diagnostics on coordinate ``t`` (every accepted step, or exactly ``output_times``).
    steps : xarray.Dataset
        Diagnostics at every accepted step.
    edges : dict of float to (N, 2) array
        Edge points at the output times (or at the start and end).
    status : int
        0 reached ``t_end``; 1 stopped by a criterion; -1 failed (see ``message``).
    message : str
        Why the run stopped.
    edge : EdgeCurve
        Last good edge.
    stats : dict
        Steps, rejected steps, right-hand-side evaluations, remeshes and timings.
    """

    timeseries: xr.Dataset
    steps: xr.Dataset
    edges: dict[float, NDArray[np.float64]]
    status: int
    message: str
    edge: EdgeCurve
    t: float
    stats: dict[str, Any] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.status >= 0

    def __repr__(self) -> str:
        s = self.stats
        return (
            f"SimulationResult(status={self.status}, t={self.t:.6g}, "
            f"steps={s.get('steps')}, rejected={s.get('rejected')}, "
            f"remeshes={s.get('remeshes')}, message={self.message!r})"
        )


class Simulation:
    """Free-boundary simulation of the monolayer edge.

    Parameters
    ----------
    params : Parameters
        Dimensionless groups :math:`(\\Lambda, \\beta, \\alpha, \\mathrm{Ca})`.
    k : float
        Wavenumber; the domain is :math:`0 \\le x \\le \\pi/k`.
    amplitude : float
        :math:`L_{1,0}` of the initial edge :math:`y = 1 - L_{1,0}\\cos kx` (0: flat front).
    modes : mapping of int to float, optional
        Extra initial cosine modes ``{m: a_m}`` added as :math:`a_m\\cos(mkx)`.
    random_modes : int, optional
        Add this many random modes (standard deviation ``random_amplitude``, seed ``seed``).
    random_amplitude, seed : float, int
        See ``random_modes``.
    edge : EdgeCurve or (N, 2) array, optional
        A user initial edge (overrides ``amplitude``/``modes``); must span ``x = 0..pi/k``.
    mesh : MeshSpec, optional
        Mesh sizes and order. Default :func:`~monolayer.freeboundary.mesh.default_mesh`:
        ``h_edge = clip(0.25/Lambda, 0.01, 0.05)``, ``h_bulk = min(0.1, 5 h_edge)``, P2.
    order : int
        Element order when ``mesh`` is not given.
    stepper : str
        Time integrator from :data:`monolayer.freeboundary.stepping.STEPPERS`.
    rtol, atol : float
        Tolerances of the local error estimate on the edge coefficients.
    dt_initial, dt_max, dt_min : float, optional
        Step-size limits (``dt_min`` defaults to ``1e-9 * max(1, t)``, below which the step
        size has collapsed).
    remesh_quality : float
        Remesh when the smallest element quality drops below this.
    tangential : {"lagrangian", "vertical", "normal"}
        Tangential motion of the edge nodes (the normal speed is always :math:`u\\cdot n`):
        with the material velocity (default: nodes are material points of the edge); vertical
        where the edge is a moderate graph, blending to normal where steep; or pure normal.
        The Lagrangian default is the only one free of grid-scale (odd-even) growth of the
        edge nodes in strongly nonlinear runs (docs/freeboundary.md, *Edge node motion*).
    error_norm : {"max", "rms"}
        Norm of the scaled local error: ``"max"`` (default) bounds every edge coefficient;
        ``"rms"`` (SciPy's) lets a local defect reach ``sqrt(N)`` times the tolerance.
    capillary_implicit : bool
        Take surface tension at :math:`x + \\tau u` with :math:`\\tau` the stage offset
        (semi-implicit); only meaningful with ``Ca > 0``.
    max_steps, wall_time_limit, L1_max : optional
        Stop criteria (accepted steps; seconds; stop when :math:`|L_1|` exceeds it).
    metadata : mapping, optional
        Extra attributes of the output datasets (e.g. physical parameters and scales).
    """

    def __init__(
        self,
        params: Parameters,
        k: float,
        amplitude: float = 0.01,
        *,
        modes: Mapping[int, float] | None = None,
        random_modes: int = 0,
        random_amplitude: float = 1e-3,
        seed: int | None = None,
        edge: EdgeCurve | ArrayLike | None = None,
        mesh: MeshSpec | None = None,
        order: int = 2,
        stepper: str = "rk45",
        rtol: float = 1e-5,
        atol: float = 1e-8,
        dt_initial: float | None = None,
        dt_max: float | None = None,
        dt_min: float | None = None,
        remesh_quality: float = 0.45,
        tangential: str = "lagrangian",
        error_norm: str = "max",
        max_steps: int | None = None,
        wall_time_limit: float | None = None,
        L1_max: float | None = None,
        metadata: Mapping[str, Any] | None = None,
    ) -> None:
        if not isinstance(params, Parameters):
            raise TypeError("params must be a monolayer.Parameters")
        if not (isinstance(k, int | float) and k > 0 and math.isfinite(k)):
            raise ValueError(f"wavenumber k must be a finite number > 0, got {k!r}")
        if not (rtol > 0 and atol > 0):
            raise ValueError("rtol and atol must be > 0")
        if tangential not in TANGENTIAL_MOTIONS:
            raise ValueError(
                f"tangential must be one of {', '.join(TANGENTIAL_MOTIONS)}, got {tangential!r}"
            )
        if not (0 < remesh_quality < 1):
            raise ValueError("remesh_quality must be in (0, 1)")
        self.params = params
        self.k = float(k)
        self.width = math.pi / self.k
        if mesh is None:
            mesh = default_mesh(params.Lambda, order)
        self.mesh_spec = mesh
        self.stepper = get_stepper(stepper)
        if error_norm not in ERROR_NORMS:
            raise ValueError(
                f"error_norm must be one of {', '.join(ERROR_NORMS)}, got {error_norm!r}"
            )
        self.stepper.norm = error_norm
        self.rtol, self.atol = float(rtol), float(atol)
        self.dt_initial, self.dt_max, self.dt_min = dt_initial, dt_max, dt_min
        self.remesh_quality = remesh_quality
        self.tangential = tangential
        self.max_steps, self.wall_time_limit, self.L1_max = max_steps, wall_time_limit, L1_max
        self.metadata = dict(metadata or {})
        if edge is None:
            curve = EdgeCurve.cosine(self.k, amplitude, modes)
            if random_modes:
                rnd = EdgeCurve.random_modes(
                    self.k, random_amplitude, random_modes, 0 if seed is None else seed
                )
                curve = EdgeCurve(np.column_stack([curve.x, curve.y + rnd.y - 1.0]), self.width)
        elif isinstance(edge, EdgeCurve):
            curve = edge
        else:
            curve = EdgeCurve(np.asarray(edge, float), self.width)
        if abs(curve.width - self.width) > 1e-12 * self.width:
            raise ValueError(f"edge width {curve.width} differs from pi/k = {self.width}")
        self.initial_edge = curve
        self.callbacks: dict[str, tuple[Callable[[Simulation], Any], Schedule]] = {}
        self.stop_conditions: dict[str, Callable[[Simulation], bool | str]] = {}
        self.writers: dict[str, tuple[Any, Schedule]] = {}
        # run state
        self.t = 0.0
        self.n_steps = 0
        self.disc: Discretisation | None = None

    # --- configuration --------------------------------------------------------------------
    def add_callback(
        self, name: str, func: Callable[[Simulation], Any], schedule: Schedule | None = None
    ) -> None:
        """Call ``func(sim)`` after accepted steps when ``schedule(sim)`` (default: every step)."""
        self.callbacks[name] = (func, schedule or IterationInterval(1))

    def add_writer(self, name: str, writer: Any, schedule: Schedule | None = None) -> None:
        """Output writer with ``write(sim)`` and ``close(sim, result)`` methods on a schedule."""
        self.writers[name] = (writer, schedule or AtEnd())

    def add_stop_condition(self, name: str, func: Callable[[Simulation], bool | str]) -> None:
        """Stop when ``func(sim)`` is truthy (a string is used as the message)."""
        self.stop_conditions[name] = func

    # --- observation ------------------------------------------------------------------------
    @property
    def _disc(self) -> Discretisation:
        if self.disc is None:
            raise RuntimeError("the simulation has not been started (call run)")
        return self.disc

    @property
    def edge(self) -> EdgeCurve:
        """Current edge curve."""
        if self.disc is None:
            return self.initial_edge
        return self._disc.edge_curve()

    def diagnostics(self) -> dict[str, float]:
        """Diagnostics of the current (solved) state."""
        d = self.disc
        assert d is not None
        pts = d.edge_points()
        un = d.normal_speed()
        area = d.area()
        return {
            "L1": diag.amplitude_L1(pts),
            "L1_cos": diag.cosine_amplitude(pts, self.k),
            "L_mean": area / self.width,
            "area": area,
            "speed_min": float(np.min(un)),
            "speed_max": float(np.max(un)),
            "fingers": float(diag.finger_count(pts, prominence=1e-3 * self.mesh_spec.h_edge)),
            "min_quality": d.min_quality(),
            "n_nodes": float(d.n_nodes),
            "remeshes": float(self._remeshes),
        }

    def timeseries_so_far(self) -> xr.Dataset:
        """Diagnostics of every accepted step of the current run so far."""
        return self._dataset(getattr(self, "_rows", []))

    # --- the run --------------------------------------------------------------------------
    def _build(self, edge: EdgeCurve) -> None:
        self.disc = Discretisation(edge, self.params, self.mesh_spec, self.tangential)
        self._y = np.zeros(self._disc.size)
        self._f = self._disc.rhs(self._y)
        self._q_fresh = self._disc.min_quality()
        self._mesh_time += self._disc.timings["mesh"]

    def _needs_remesh(self) -> str | None:
        d = self.disc
        assert d is not None
        q = d.min_quality()
        # never chase a threshold a fresh mesh does not meet: also require a real drop
        if q < min(self.remesh_quality, 0.8 * self._q_fresh):
            return f"quality {q:.3f} < {self.remesh_quality}"
        smin, smax = d.edge_spacing()
        h = self.mesh_spec.h_edge
        if smax > 2.0 * h:
            return f"edge segment {smax:.3g} > 2 h_edge"
        if smin < 0.2 * h:
            return f"edge segment {smin:.3g} < 0.2 h_edge"
        turn, seg = _largest_turn(d.edge_points())
        finest = 0.5 * h / _REMESH_REFINE  # the graded spacing's floor
        if turn > _REMESH_TURN and seg > 1.5 * finest:
            return f"edge turns by {np.degrees(turn):.0f} degrees at one point"
        return None

    def _remesh_if_needed(self) -> tuple[bool, str | None]:
        """Remesh when :meth:`_needs_remesh` says so: ``(remeshed, failure message)``."""
        reason = self._needs_remesh()
        if reason is None:
            return False, None
        try:
            self._remesh()
        except Exception as exc:  # noqa: BLE001 - netgen raises its own NgException
            return False, (
                f"remeshing ({reason}) failed at t = {self.t:.6g}: {exc}; last good state kept"
            )
        return True, None

    def _remesh(self) -> None:
        assert self.disc is not None
        old = self.disc
        y_old, f_old = self._y, self._f
        # a smooth spline through the P2 edge points, equally spaced at h_edge/2; netgen
        # occasionally fails on one particular point set ("not all faces meshed", or a mesh
        # whose fields are NaN): then try slightly different spacings before giving up
        current = old.edge_curve()
        for attempt, factor in enumerate(_REMESH_SPACINGS):
            curve = current.resampled(
                spacing=factor * self.mesh_spec.h_edge,
                max_turn=_REMESH_MAX_TURN,
                refine=_REMESH_REFINE,
            )
            try:
                problem = _edge_problem(curve)
                if problem is not None:
                    raise RuntimeError(f"the resampled edge is invalid: {problem}")
                self._build(curve)
                # netgen places its own boundary vertices on the spline: check them too
                problem = _edge_problem(self._disc.edge_curve())
                if problem is not None:
                    raise RuntimeError(f"the new mesh's edge is invalid: {problem}")
                break
            except Exception:
                # keep the last good state on the old mesh
                self.disc, self._y, self._f = old, y_old, f_old
                old.set_state(y_old, check=False)
                if attempt == len(_REMESH_SPACINGS) - 1:
                    raise
        self._accumulate_timings(old)
        self._remeshes += 1

    def _accumulate_timings(self, d: Discretisation) -> None:
        for key, val in d.fields.timings.items():
            self._timings[key] = self._timings.get(key, 0.0) + val
        self._timings["motion"] = self._timings.get("motion", 0.0) + d.timings["motion"]

    def run(
        self,
        t_end: float,
        output_times: Sequence[float] | NDArray[np.float64] | None = None,
        progress: Callable[[float, float], Any] | None = None,
        restart: Mapping[str, Any] | None = None,
    ) -> SimulationResult:
        """Integrate from ``t = 0`` to ``t_end`` (or until a stop criterion).

        Writers fire once at ``t = 0`` after the initial solve, then after accepted steps
        when their schedules say so; callbacks fire after accepted steps only.

        Parameters
        ----------
        t_end : float
            Final time.
        output_times : array, optional
            Times at which ``timeseries`` and ``edges`` are recorded; the integrator steps
            onto them exactly. Default: every accepted step.
        progress : callable, optional
            ``progress(t, t_end)`` after every accepted step (e.g. a tqdm update).
        restart : mapping, optional
            A :meth:`checkpoint_state` of an earlier run of this simulation (same
            parameters, numerics and ``output_times``): continue from it exactly. The mesh
            is rebuilt from its reference edge (netgen is deterministic); the displacement,
            next trial step, FSAL derivative, counters and histories are restored, and the
            loop is re-entered where the writers returned (at the remesh check).
        """
        if not (t_end > 0 and math.isfinite(t_end)):
            raise ValueError(f"t_end must be a finite number > 0, got {t_end!r}")
        outs = None
        if output_times is not None:
            outs = np.unique(np.asarray(output_times, float))
            if outs.size and (outs[0] < 0 or outs[-1] > t_end * (1 + 1e-12)):
                raise ValueError("output_times must lie in [0, t_end]")
        if self.max_steps is None and self.wall_time_limit is None and not math.isfinite(t_end):
            raise ValueError("nothing would stop this run")
        wall0 = time.perf_counter()
        self._timings: dict[str, float] = {}
        self._mesh_time = 0.0
        self._remeshes = 0
        self.t, self.n_steps = 0.0, 0
        rejected = evaluations = 0
        status, message = 0, f"reached t_end = {t_end:g}"
        rows: list[dict[str, float]] = []
        out_rows: list[dict[str, float]] = []
        edges: dict[float, NDArray[np.float64]] = {}
        self._rows, self._out_rows, self._edges = rows, out_rows, edges
        if restart is not None:
            st = restart
            self.t, self.n_steps = float(st["t"]), int(st["n_steps"])
            rejected, evaluations = int(st["rejected"]), int(st["evaluations"])
            self._timings = {k: float(v) for k, v in dict(st.get("timings", {})).items()}
            self._mesh_time = float(st.get("mesh_time", 0.0))
            try:
                self._build(EdgeCurve(np.asarray(st["edge_ref"], dtype=float), self.width))
            except InvalidMeshError as exc:
                raise SimulationError(f"restart mesh is invalid: {exc}") from None
            y = np.array(st["y"], dtype=float)
            f = np.array(st["f"], dtype=float)
            if y.shape != (self._disc.size,) or f.shape != y.shape:
                raise SimulationError(
                    f"restart state has {y.size} unknowns, the rebuilt mesh {self._disc.size}"
                )
            f_check = self._disc.rhs(y)  # also leaves the fields solved at y
            if not np.array_equal(f_check, f):
                import warnings

                warnings.warn(
                    "restart is not bit-reproducible: F(y) differs from the checkpoint by "
                    f"{np.max(np.abs(f_check - f)):.3g}",
                    RuntimeWarning,
                    stacklevel=2,
                )
            self._y, self._f = y, f
            self._remeshes = int(st["remeshes"])
            rows[:] = _untable(st["rows"])
            out_rows[:] = _untable(st["out_rows"])
            edges.update(
                {
                    float(t): np.asarray(e, dtype=float)
                    for t, e in zip(np.atleast_1d(st["edges_t"]), st["edges"], strict=True)
                }
            )
        else:
            try:
                self._build(self.initial_edge)
            except InvalidMeshError as exc:
                raise SimulationError(f"initial mesh is invalid: {exc}") from None
            evaluations += 1

        def record(dt: float) -> None:
            row = {"t": self.t, "dt": dt, **self.diagnostics()}
            rows.append(row)
            if outs is None or np.any(np.abs(outs - self.t) <= 1e-12 * max(1.0, self.t)):
                out_rows.append(row)
                if outs is not None:
                    edges[float(self.t)] = self._disc.edge_points()

        def keep(dt: float, scale: float) -> None:
            # the accepted state a checkpoint continues from (consistent even if an
            # interrupt arrives in the middle of a step or a remesh)
            self._accepted = (self._disc, self._y, self._f)
            self._loop_state = {
                "dt": dt,
                "scale": scale,
                "rejected": rejected,
                "evaluations": evaluations,
            }

        if restart is None:
            record(0.0)
            if outs is None:
                edges[0.0] = self._disc.edge_points()
            scale = _error_scale(self.initial_edge.points)
            dt = self._initial_dt(scale)
            keep(dt, scale)
            # iteration 0: writers see the initial state (fields solved on the initial mesh)
            for writer, sched in self.writers.values():
                if sched(self):
                    writer.write(self)
        else:
            scale, dt = float(restart["scale"]), float(restart["dt"])
            keep(dt, scale)

        def remesh_if_needed() -> str | None:
            # remesh when needed; a fresh mesh restarts the displacement (new error scale)
            nonlocal evaluations, scale
            remeshed, failure = self._remesh_if_needed()
            if remeshed:
                evaluations += 1
                scale = _error_scale(self._disc.edge0.points)
                keep(dt, scale)
            return failure

        good = (self._disc.edge_curve(), self.t)
        # a restart enters the loop where the writers returned: at the remesh check
        pending = restart is not None
        try:
            while self.t < t_end * (1 - 1e-14):
                if pending:
                    pending = False
                    failure = remesh_if_needed()
                    if failure is not None:
                        status, message = -1, failure
                        break
                    continue
                t_target = t_end
                if outs is not None:
                    ahead = outs[outs > self.t * (1 + 1e-13) + 1e-14]
                    if ahead.size:
                        t_target = min(t_target, float(ahead[0]))
                dt_try = min(dt, t_target - self.t)
                if self.dt_max is not None:
                    dt_try = min(dt_try, self.dt_max)
                clipped = dt_try < dt
                # near the target, avoid a sliver step
                if t_target - self.t - dt_try < 1e-3 * dt_try:
                    dt_try = t_target - self.t
                dt_min = self.dt_min if self.dt_min is not None else 1e-9 * max(1.0, self.t)
                if dt_try < dt_min:
                    status, message = (
                        -1,
                        (
                            f"step size collapsed to {dt_try:.3g} at t = {self.t:.6g} "
                            "(stiffness, a singular edge or an invalid mesh); last good state kept"
                        ),
                    )
                    break
                y_old = self._y
                out = self.stepper.step(
                    self._disc.rhs, y_old, self._f, dt_try, self.rtol, self.atol, scale
                )
                evaluations += out.evaluations
                if out.accepted:
                    # a step whose edge crosses itself or a mirror is rejected like a failed
                    # stage: near a forming cusp a smaller step may still be fine; when it
                    # is not, the step size collapses and the run stops with this diagnosis
                    self._disc.set_state(out.y, check=False)
                    new_curve = self._disc.edge_curve()
                    geometric = _edge_problem(new_curve)
                    if geometric is not None:
                        out = StepOutcome(y_old, None, np.inf, False, 0.5 * dt_try, 0)
                        if dt_try < _GEOMETRIC_DT_MIN * max(1.0, self.t):
                            status, message = (
                                -1,
                                (
                                    f"{geometric} at t = {self.t + dt_try:.6g} for every step "
                                    f"down to dt = {dt_try:.3g}: the edge is singular (e.g. a "
                                    "cusp or a closing sulcus); last good state kept"
                                ),
                            )
                            self._disc.set_state(y_old, check=False)
                            break
                if not out.accepted:
                    rejected += 1
                    dt = out.dt_next
                    # the mesh is at the last stage: move it back to the accepted state
                    self._disc.set_state(y_old, check=False)
                    if not np.isfinite(out.error):
                        # invalid stage (tangled mesh, NaN): remesh if the mesh is the problem
                        if self._disc.min_quality() < 2 * self.remesh_quality:
                            try:
                                self._remesh()
                            except Exception as exc:  # noqa: BLE001 - netgen raises its own NgException
                                status, message = (
                                    -1,
                                    (
                                        f"remeshing failed at t = {self.t:.6g}: {exc}; "
                                        "last good state kept"
                                    ),
                                )
                                break
                            evaluations += 1
                    continue
                self.t = self.t + dt_try if t_target - self.t - dt_try > 1e-12 else t_target
                self._y = out.y
                if out.f_new is None:
                    self._f = self._disc.rhs(self._y)
                    evaluations += 1
                else:
                    self._f = out.f_new
                self.n_steps += 1
                dt = out.dt_next if not clipped else max(out.dt_next, dt)
                if not np.all(np.isfinite(self._y)):
                    status, message = -1, f"NaN in the edge state at t = {self.t:.6g}"
                    break
                record(dt_try)
                good = (new_curve, self.t)  # checked by _edge_problem before acceptance
                if progress is not None:
                    progress(self.t, t_end)
                stop = self._check_stops(rows[-1], wall0)
                keep(dt, scale)
                for func, sched in self.callbacks.values():
                    if sched(self):
                        func(self)
                for writer, sched in self.writers.values():
                    if sched(self):
                        writer.write(self)
                if stop:
                    status, message = 1, stop
                    break
                failure = remesh_if_needed()
                if failure is not None:
                    status, message = -1, failure
                    break
        except KeyboardInterrupt:
            status, message = 1, f"interrupted at t = {self.t:.6g}; last good state kept"
        if outs is None and self.t not in edges:
            edges[float(self.t)] = self._disc.edge_points()
        self._accumulate_timings(self._disc)
        wall = time.perf_counter() - wall0
        stats = {
            "steps": self.n_steps,
            "rejected": rejected,
            "evaluations": evaluations,
            "remeshes": self._remeshes,
            "wall_time": wall,
            "n_nodes_final": self._disc.n_nodes,
            "timings": {**self._timings, "meshing": self._mesh_time},
            "stepper": self.stepper.name,
        }
        result = SimulationResult(
            timeseries=self._dataset(out_rows),
            steps=self._dataset(rows),
            edges=edges,
            status=status,
            message=message,
            edge=good[0],
            t=good[1],
            stats=stats,
        )
        for writer, _ in self.writers.values():
            writer.close(self, result)
        return result

    def last_record(self) -> dict[str, float]:
        """Diagnostics row (``t``, ``dt`` and :data:`DIAGNOSTICS`) of the last accepted step."""
        rows = getattr(self, "_rows", None)
        if not rows:
            raise RuntimeError("no step recorded yet (call run)")
        return dict(rows[-1])

    def checkpoint_state(self) -> dict[str, Any]:
        """Everything :meth:`run` needs to continue exactly from the last accepted step.

        Valid inside callbacks and writers (and after :meth:`run` returns): ``t``,
        ``n_steps``, the next trial step ``dt``, the error ``scale``, the counters, the
        reference edge ``edge_ref`` of the current mesh with the displacement ``y`` on it
        and its FSAL derivative ``f = F(y)``, the diagnostic rows, the output edges and the
        timings. Arrays, scalars, strings, lists and dicts only, for
        :func:`monolayer.io.checkpoint.save_checkpoint`; pass it back as
        ``run(..., restart=state)``.
        """
        if self.disc is None or not hasattr(self, "_loop_state"):
            raise RuntimeError("checkpoint_state() needs a started run")
        disc, y, f = self._accepted
        loop = self._loop_state
        times = sorted(self._edges)
        return {
            "resumable": True,
            "t": float(self.t),
            "n_steps": int(self.n_steps),
            "dt": float(loop["dt"]),
            "scale": float(loop["scale"]),
            "rejected": int(loop["rejected"]),
            "evaluations": int(loop["evaluations"]),
            "remeshes": int(self._remeshes),
            "edge_ref": np.array(disc.edge0.points, dtype=float),
            "y": np.array(y, dtype=float),
            "f": np.array(f, dtype=float),
            "rows": _table(self._rows),
            "out_rows": _table(self._out_rows),
            "edges_t": np.array(times, dtype=float),
            "edges": [np.array(self._edges[t], dtype=float) for t in times],
            "timings": {k: float(v) for k, v in self._timings.items()},
            "mesh_time": float(self._mesh_time),
            "stepper": self.stepper.name,
        }

    def _initial_dt(self, scale: float) -> float:
        if self.dt_initial is not None:
            return float(self.dt_initial)
        speed = float(np.max(np.abs(self._f))) or 1.0
        sc = self.atol + self.rtol * scale
        q = self.stepper.error_order
        # the error of a step ~ (dt * speed / scale)^(q+1) * scale; aim at a tenth of sc
        dt = 0.1 * (0.1 * sc / scale) ** (1.0 / (q + 1)) * scale / speed
        if self.dt_max is not None:
            dt = min(dt, self.dt_max)
        return float(dt)

    def _check_stops(self, row: Mapping[str, float], wall0: float) -> str | None:
        if self.max_steps is not None and self.n_steps >= self.max_steps:
            return f"reached max_steps = {self.max_steps}"
        if self.wall_time_limit is not None and time.perf_counter() - wall0 > self.wall_time_limit:
            return f"reached wall_time_limit = {self.wall_time_limit:g} s"
        if self.L1_max is not None and abs(row["L1"]) > self.L1_max:
            return f"|L1| = {abs(row['L1']):.4g} exceeded L1_max = {self.L1_max:g}"
        for name, func in self.stop_conditions.items():
            res = func(self)
            if res:
                return res if isinstance(res, str) else f"stop condition {name!r}"
        return None

    def _dataset(self, rows: list[dict[str, float]]) -> xr.Dataset:
        from monolayer import __version__

        t = np.array([r["t"] for r in rows])
        data = {
            key: ("t", np.array([r[key] for r in rows]), {"long_name": desc})
            for key, desc in DIAGNOSTICS.items()
        }
        attrs = {
            **{f"param_{k}": v for k, v in self.params.to_dict().items()},
            "k": self.k,
            "h_edge": self.mesh_spec.h_edge,
            "h_bulk": self.mesh_spec.h_bulk,
            "order": self.mesh_spec.order,
            "stepper": self.stepper.name,
            "rtol": self.rtol,
            "atol": self.atol,
            "monolayer_version": __version__,
            "tangential": self.tangential,
            "error_norm": self.stepper.norm,
            "remesh_quality": self.remesh_quality,
            "bulk_growth": self.mesh_spec.bulk_growth,
            **self.metadata,
        }
        return xr.Dataset(data, coords={"t": t}, attrs=attrs)

    def __repr__(self) -> str:
        m = self.mesh_spec
        return (
            f"Simulation({self.params}, k={self.k:g}, h_edge={m.h_edge:g}, "
            f"h_bulk={m.h_bulk:g}, P{m.order}, {self.stepper.name}, rtol={self.rtol:g})"
        )


def _table(rows: list[dict[str, float]]) -> dict[str, NDArray[np.float64]]:
    """Rows of diagnostics as columns (one array per key)."""
    keys = list(rows[0]) if rows else []
    return {k: np.array([r[k] for r in rows], dtype=float) for k in keys}


def _untable(table: Mapping[str, Any]) -> list[dict[str, float]]:
    """Inverse of :func:`_table`."""
    keys = list(table)
    n = len(np.atleast_1d(table[keys[0]])) if keys else 0
    return [{k: float(np.atleast_1d(table[k])[i]) for k in keys} for i in range(n)]
