"""Free-boundary simulation of the spreading monolayer (paper Secs. 2 and 4).

:class:`Simulation` integrates the edge of the half-cell :math:`0\\le x\\le\\pi/k` in time:
at every stage the polarity :math:`\\nabla^2 p = \\Lambda^2 p` (:math:`p = n` on the edge) and
the force balance :math:`\\nabla\\cdot\\sigma + f = 0` (:math:`\\sigma n = -\\mathrm{Ca}\\,
\\kappa n`) are solved on the current domain by P2 finite elements on a curved ALE mesh, and
the edge moves with the kinematic condition :math:`(\\partial_t x_s - u)\\cdot n = 0`.
Time stepping is adaptive (Adams PECE by default) on the edge coefficients; the mesh is
rebuilt from the edge curve when its quality drops (:mod:`~monolayer.freeboundary.remeshing`).

The run loop (:meth:`Simulation.run`, :meth:`Simulation.step`) owns stop criteria (end time,
step count, wall time, amplitude, user stops), callbacks and writers on schedules, and a
built-in validity check: a tangled mesh, a NaN or a collapsing step size stops the run with a
diagnosis, keeping the last good state. Its state is a
:class:`~monolayer.freeboundary.runstate.RunState`: exactly what a checkpoint stores.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from monolayer.freeboundary.config import (
    InitialTable,
    MeshTable,
    RunConfig,
    SolverTable,
    TimeTable,
    load_config,
)
from monolayer.freeboundary.curves import Boundary
from monolayer.freeboundary.discretisation import (
    TANGENTIAL_MOTIONS,
    Discretisation,
    InvalidMeshError,
)
from monolayer.freeboundary.edge import EdgeCurve
from monolayer.freeboundary.geometry import Disc, Geometry, Ring, Strip
from monolayer.freeboundary.inputs import (
    check_arguments,
    check_resolution,
    check_seeded_modes,
    check_shaped_modes,
    check_time_span,
    initial_edge,
    require_real,
)
from monolayer.freeboundary.mesh import MeshSpec, default_mesh
from monolayer.freeboundary.meshed_run import MeshedRun
from monolayer.freeboundary.result import (
    DIAGNOSTICS,
    RunStatus,
    SimulationError,
    SimulationResult,
    diagnostics_dataset,
)
from monolayer.freeboundary.runstate import RunState
from monolayer.freeboundary.schedules import AtEnd, AtOutputTimes, IterationInterval, Schedule
from monolayer.freeboundary.shaped import check_shaped_input, initial_boundary
from monolayer.freeboundary.stepping import StepOutcome, get_stepper
from monolayer.parameters import Parameters

__all__ = [
    "Simulation",
    "SimulationResult",
    "SimulationError",
    "RunStatus",
    "DIAGNOSTICS",
    "TANGENTIAL_MOTIONS",
]

#: Smallest step (relative to max(1, t)) tried again after a step whose edge crossed itself.
_GEOMETRIC_DT_MIN = 1e-5

#: Keyword arguments of :meth:`Simulation.from_config` that override the configuration's
#: dimensionless groups and mesh sizes (besides the keyword arguments of Simulation).
_GROUP_OVERRIDES = ("Lambda", "beta", "alpha", "Ca")
_MESH_OVERRIDES = ("h_edge", "h_bulk", "grading", "bulk_growth")


def _resolve_geometry(k: float | None, geometry: Geometry | None) -> Geometry:
    """The run's geometry from ``k`` (the strip's shorthand) or ``geometry``."""
    if geometry is None:
        if k is None:
            raise TypeError("give the wavenumber k (the strip) or geometry=Disc(...)/Ring(...)")
        require_real("wavenumber k", k)
        return Strip(k)
    if not isinstance(geometry, Strip | Disc | Ring):
        raise TypeError(f"geometry must be a Strip, Disc or Ring, got {type(geometry).__name__}")
    if k is not None and not (isinstance(geometry, Strip) and k == geometry.k):
        raise ValueError(f"give k or geometry, not both (k = {k!r}, geometry = {geometry})")
    return geometry


def _contact_condition(cfg: RunConfig, shaped: bool) -> Callable[[Simulation], bool | str]:
    """The ``[contact]`` table's stop condition: merge (strip), stop or record."""
    from monolayer.freeboundary.contact import ContactStop
    from monolayer.freeboundary.shaped_contact import ShapedContactStop
    from monolayer.freeboundary.topology import MergeOnContact

    table = cfg.contact
    mode = table.mode if table.stop else "record"
    if mode == "merge" and not shaped:
        # no kink stop: a sharpening sulcus is resolved by the curvature-graded remesh until
        # its walls merge (Fig. 4f: a 92-degree kink at t = 109.65, then sealed from 111.1)
        return MergeOnContact(
            merge_distance=float(table.merge_distance),
            max_turn=None,
            rupture_height=float(table.rupture_height),
        )
    # (discs and rings stop at a contact: their topology changes are not implemented)
    return (ShapedContactStop if shaped else ContactStop)(
        rel_distance=float(table.rel_distance),
        continue_on_contact=mode == "record",
        options={"max_turn": float(table.max_turn)},
    )


def _hook(obj: Any, *names: str) -> Callable[..., Any] | None:
    """The first of ``obj``'s methods ``names`` (writers may lack ``initialize``)."""
    for name in names:
        method = getattr(obj, name, None)
        if callable(method):
            return method
    return None


class Simulation(MeshedRun):
    """Free-boundary simulation of the monolayer edge.

    The keyword defaults are those of the TOML configuration (:mod:`~monolayer.freeboundary.
    config`, ``monolayer simulate --print-config``); :meth:`from_config` builds a run from a
    configuration.

    Parameters
    ----------
    params : Parameters
        Dimensionless groups :math:`(\\Lambda, \\beta, \\alpha, \\mathrm{Ca})`.
    k : float
        Wavenumber; the domain is :math:`0 \\le x \\le \\pi/k` (shorthand for
        ``geometry=Strip(k)``).
    amplitude : float
        :math:`L_{1,0}` of the initial edge :math:`y = 1 - L_{1,0}\\cos kx` (0: flat front);
        for a :class:`~monolayer.freeboundary.geometry.Disc` or ``Ring`` with symmetry ``m``,
        :math:`a` of the outer edge :math:`R_0 + a\\cos m\\theta` (0: axisymmetric).
        Default 0.01 (the configuration's), 0 for a disc or ring without symmetry.
    geometry : Strip, Disc or Ring, optional
        The shape of the monolayer (:mod:`~monolayer.freeboundary.geometry`); default
        ``Strip(k)``.
    modes : mapping of int to float, optional
        Extra initial cosine modes ``{m: a_m}`` added as :math:`a_m\\cos(mkx)` (a disc or
        ring: :math:`a_j\\cos(jm\\theta)`, or :math:`a_n\\cos n\\theta` without symmetry).
    random_modes : int, optional
        Add this many random modes (standard deviation ``random_amplitude``, seed ``seed``).
    random_amplitude, seed : float, int
        See ``random_modes``.
    edge : EdgeCurve or (N, 2) array, optional
        A user initial edge (overrides ``amplitude``/``modes``); must span ``x = 0..pi/k``.
    mesh : MeshSpec, optional
        Mesh sizes and order. Default :func:`~monolayer.freeboundary.mesh.default_mesh`:
        ``h_edge = clip(0.25/Lambda, 0.01, 0.05)``, ``h_bulk = max(h_edge, min(0.1, 5 h_edge))``.
    order : int
        Element order when ``mesh`` is not given.
    stepper : str
        Time integrator from :data:`monolayer.freeboundary.stepping.STEPPERS` (``[time]
        stepper``): default ``"abm4"`` (Adams PECE); ``"rk45"`` is the earlier default.
    rtol, atol : float
        Tolerances of the local error estimate on the edge coefficients.
    error_norm : {"max", "rms"}
        Norm of the scaled local error: ``"max"`` (default) bounds every edge coefficient;
        ``"rms"`` (SciPy's) lets a local defect reach ``sqrt(N)`` times the tolerance.
    dt_initial, dt_max, dt_min : float, optional
        Step-size limits (``dt_min`` defaults to ``1e-9 * max(1, t)``, below which the step
        size has collapsed).
    remesh_quality : float
        Remesh when the smallest element quality drops below this.
    conserve_area : bool
        Give each remeshed domain (no change of topology) the area of the one it replaces,
        by a uniform normal displacement of its edges far below the discretisation error
        (``[mesh] conserve_area``, default true). Without it a remesh adds or removes about
        1e-7 of the area (the resampled edge is a spline through the old edge's points).
    area_warning : float
        Warn once when remeshing and changes of topology have changed the tissue's area by
        more than this fraction of it (``area_numerical`` of the area budget,
        :mod:`~monolayer.freeboundary.area_budget`). Default ``1e-3``.
    tangential : {"lagrangian", "vertical", "normal"}
        Tangential motion of the edge nodes (the normal speed is always :math:`u\\cdot n`):
        with the material velocity (default: nodes are material points of the edge); vertical
        where the edge is a moderate graph, blending to normal where steep; or pure normal.
        The Lagrangian default is the only one free of grid-scale (odd-even) growth of the
        edge nodes in strongly nonlinear runs (docs/freeboundary.md, *Edge node motion*).
    interpolate_outputs : bool, optional
        Read the run's output times (``timeseries``, ``edges``) off each step's cubic
        Hermite interpolant instead of landing on them (order 4; the speeds from the
        interpolated edge rate, without a field solve). Default: where the stepper has
        dense output (``abm4``). Writers and callbacks added to the run still see only
        accepted steps, and the integrator lands on the times of writers' schedules.
    linear_solver : str
        Solver of the field systems, from
        :data:`~monolayer.freeboundary.equations.LINEAR_SOLVERS` (``[solver] linear``):
        default ``"reuse"`` (one factorisation per step attempt, CG at the other solves);
        ``"direct"`` refactorises at every solve (the earlier default).
    max_elements : int
        Refuse a mesh estimated to have more triangles than this
        (:func:`~monolayer.freeboundary.inputs.check_resolution`; ``h_edge`` must also be at
        most half the width and the mean height of the domain).
    max_steps, wall_time_limit, L1_max : optional
        Stop criteria (accepted steps; seconds; stop when :math:`|L_1|` exceeds it).
    metadata : mapping, optional
        Extra attributes of the output datasets (e.g. physical parameters and scales).
    """

    def __init__(
        self,
        params: Parameters,
        k: float | None = None,
        amplitude: float | None = None,
        *,
        geometry: Geometry | None = None,
        modes: Mapping[int, float] | None = None,
        random_modes: int = InitialTable.random_modes,
        random_amplitude: float = InitialTable.random_amplitude,
        seed: int | None = InitialTable.seed,
        edge: EdgeCurve | ArrayLike | None = None,
        mesh: MeshSpec | None = None,
        order: int = MeshTable.order,
        stepper: str = TimeTable.stepper,
        rtol: float = TimeTable.rtol,
        atol: float = TimeTable.atol,
        error_norm: str = TimeTable.error_norm,
        dt_initial: float | None = None,
        dt_max: float | None = None,
        dt_min: float | None = None,
        remesh_quality: float = MeshTable.remesh_quality,
        conserve_area: bool = MeshTable.conserve_area,
        area_warning: float = MeshTable.area_warning,
        tangential: str = MeshTable.tangential,
        linear_solver: str = SolverTable.linear,
        interpolate_outputs: bool | None = None,
        max_elements: int = MeshTable.max_elements,
        max_steps: int | None = None,
        wall_time_limit: float | None = None,
        L1_max: float | None = None,
        metadata: Mapping[str, Any] | None = None,
    ) -> None:
        geometry = _resolve_geometry(k, geometry)
        strip = isinstance(geometry, Strip)
        if amplitude is None:  # a whole disc or ring has no mode cos(m theta) to seed
            whole = not strip and geometry.m is None  # type: ignore[union-attr]
            amplitude = 0.0 if whole else InitialTable.amplitude
        check_arguments(
            params=params,
            k=geometry.k if strip else 1.0,
            amplitude=amplitude,
            random_modes=random_modes,
            random_amplitude=random_amplitude,
            rtol=rtol,
            atol=atol,
            dt_initial=dt_initial,
            dt_max=dt_max,
            dt_min=dt_min,
            wall_time_limit=wall_time_limit,
            L1_max=L1_max,
            max_steps=max_steps,
            tangential=tangential,
            error_norm=error_norm,
            linear_solver=linear_solver,
            remesh_quality=remesh_quality,
            mesh=mesh,
        )
        self.params = params
        self.geometry = geometry
        self.k = float(geometry.k) if strip else math.nan
        self.width = math.pi / self.k if strip else math.nan
        self.mesh_spec = mesh if mesh is not None else default_mesh(params.Lambda, order)
        self.stepper = get_stepper(stepper)
        self.stepper.norm = error_norm
        if hasattr(self.stepper, "implicit"):  # an IMEX stepper: the tension is implicit
            self.stepper.implicit = params.Ca > 0
        self.rtol, self.atol = float(rtol), float(atol)
        self.dt_initial, self.dt_max, self.dt_min = dt_initial, dt_max, dt_min
        self.remesh_quality = float(remesh_quality)
        require_real("area_warning", area_warning)
        self.area_warning = float(area_warning)
        if not isinstance(conserve_area, bool):
            raise TypeError(f"conserve_area must be true or false, got {conserve_area!r}")
        self.conserve_area = conserve_area
        self.tangential = tangential
        self.linear_solver = linear_solver
        dense = bool(getattr(self.stepper, "dense_output", False))
        if interpolate_outputs and not dense:
            raise ValueError(
                f"interpolate_outputs needs a stepper with dense output (abm4), not "
                f"{self.stepper.name!r}"
            )
        #: Whether output times are interpolated within steps (see ``interpolate_outputs``).
        self.interpolate_outputs = dense if interpolate_outputs is None else interpolate_outputs
        self.max_steps, self.wall_time_limit, self.L1_max = max_steps, wall_time_limit, L1_max
        self.metadata = dict(metadata or {})
        self.max_elements = max_elements
        self.initial_edge: EdgeCurve | Boundary
        if strip:
            self.initial_edge = initial_edge(
                self.k, amplitude, modes, random_modes, random_amplitude, seed, edge
            )
            check_resolution(self.mesh_spec, self.initial_edge, max_elements)
            if edge is None:
                h = self.mesh_spec.h_edge
                check_seeded_modes(self.k, modes, random_modes, h, random_amplitude)
        else:
            if edge is not None:
                raise ValueError("edge= gives the strip's initial edge; discs and rings take modes")
            if tangential != "lagrangian":
                raise ValueError(
                    f"tangential = {tangential!r} is defined for the strip only; discs and "
                    "rings move their edge nodes with u (lagrangian)"
                )
            perturbation = geometry.perturbation(
                amplitude, modes, random_modes, random_amplitude, seed
            )
            check_shaped_input(geometry, params, perturbation, self.mesh_spec, max_elements)
            h = self.mesh_spec.h_edge
            check_shaped_modes(geometry, modes, random_modes, h, random_amplitude)
            self.initial_edge = initial_boundary(geometry, perturbation, self.mesh_spec)
        self.callbacks: dict[str, tuple[Callable[[Simulation], Any], Schedule]] = {}
        self.stop_conditions: dict[str, Callable[[Simulation], bool | str]] = {}
        self.writers: dict[str, tuple[Any, Schedule]] = {}
        #: The configuration this run was made from (:meth:`from_config`), or None.
        self.config: RunConfig | None = None
        # run state (see run()): the live state, the last accepted one, and the loop's context
        self.state = RunState(stepper=self.stepper.name)
        self.disc: Discretisation | None = None
        self._accepted: tuple[Discretisation, RunState] | None = None
        self._good: tuple[EdgeCurve, float] | None = None
        self._q_fresh = 1.0
        self._t_end = math.inf
        self._outs: AtOutputTimes | None = None  # the run's own output times
        self._progress: Callable[[float, float], Any] | None = None
        self._wall0 = 0.0
        self._retrying = False  # the last attempt was rejected

    @classmethod
    def from_config(
        cls,
        config: str | Path | Mapping[str, Any] | RunConfig,
        *,
        output_dir: str | Path | None = None,
        **overrides: Any,
    ) -> Simulation:
        """The run a configuration describes: the only way settings become a run.

        Parameters
        ----------
        config : path, TOML text, mapping or RunConfig
            See :func:`~monolayer.freeboundary.config.load_config`.
        output_dir : str or Path, optional
            Attach the configuration's writers (``[output]``: time series, fields, steps,
            edges, checkpoints) writing into this directory. Without it nothing is written.
        **overrides
            :class:`Simulation` keyword arguments (``amplitude=1e-2``, ``rtol=1e-5``,
            ``mesh=MeshSpec(...)``), the dimensionless groups ``Lambda``, ``beta``,
            ``alpha``, ``Ca``, the mesh sizes ``h_edge``, ``h_bulk``, ``grading``,
            ``bulk_growth``, and ``contact`` (``False``: no edge-contact check; ``True`` or
            a ``[contact]`` mapping: that check; default: the configuration's).

        Notes
        -----
        The ``[contact]`` check is attached as the stop condition ``"contact"``;
        :meth:`run` without arguments runs to the configuration's ``t_end`` with its output
        times.
        """
        import dataclasses

        from monolayer.freeboundary.config import ContactTable

        cfg = load_config(config)
        groups = {k: overrides.pop(k) for k in _GROUP_OVERRIDES if k in overrides}
        if groups:
            cfg = cfg.with_parameters(**groups)
        sizes = {k: overrides.pop(k) for k in _MESH_OVERRIDES if k in overrides}
        if sizes:
            cfg = dataclasses.replace(cfg, mesh=dataclasses.replace(cfg.mesh, **sizes))
        contact = overrides.pop("contact", None)
        if isinstance(contact, Mapping):
            merged = {**cfg.contact.to_dict(), **contact}
            cfg = dataclasses.replace(cfg, contact=ContactTable(**merged))
        kwargs = cfg.simulation_kwargs()
        import inspect

        allowed = set(inspect.signature(cls.__init__).parameters) - {"self"}
        unknown = sorted(set(overrides) - allowed)
        if unknown:
            raise TypeError(f"from_config() got unknown override(s) {', '.join(unknown)}")
        kwargs.update(overrides)
        sim = cls(**kwargs)
        sim.config = cfg
        if contact is not False:
            sim.add_stop_condition("contact", _contact_condition(cfg, sim.shaped))
        if output_dir is not None:
            from monolayer.io.outputs import attach_config_outputs

            attach_config_outputs(sim, output_dir)
        return sim

    # --- configuration --------------------------------------------------------------------
    def add_callback(
        self, name: str, func: Callable[[Simulation], Any], schedule: Schedule | None = None
    ) -> None:
        """Call ``func(sim)`` after accepted steps when ``schedule(sim)`` (default: every step)."""
        self.callbacks[name] = (func, schedule or IterationInterval(1))

    def add_writer(self, name: str, writer: Any, schedule: Schedule | None = None) -> None:
        """Add a :class:`~monolayer.freeboundary.schedules.Writer` on a schedule.

        ``writer.write(sim)`` fires at ``t = 0`` of a fresh run and after accepted steps when
        ``schedule(sim)``; ``initialize(sim)`` (optional) at the start and ``finalize(sim,
        result)`` (or ``close``) at the end. A schedule with ``next_time`` (such as
        :class:`~monolayer.freeboundary.schedules.AtOutputTimes`) makes the stepper land on
        its times.
        """
        if not callable(getattr(writer, "write", None)):
            raise TypeError(f"writer {name!r} has no write(sim) method")
        self.writers[name] = (writer, schedule or AtEnd())

    def add_stop_condition(self, name: str, func: Callable[[Simulation], bool | str]) -> None:
        """Stop when ``func(sim)`` is truthy (a string is used as the message)."""
        self.stop_conditions[name] = func

    # --- observation ------------------------------------------------------------------------
    @property
    def t(self) -> float:
        """Model time of the current state."""
        return self.state.t

    @property
    def n_steps(self) -> int:
        """Accepted steps so far."""
        return self.state.n_steps

    @property
    def edge(self) -> EdgeCurve:
        """Current edge curve."""
        if self.disc is None:
            return self.initial_edge
        return self._disc.edge_curve()

    # --- the run --------------------------------------------------------------------------
    def run(
        self,
        t_end: float | None = None,
        output_times: Sequence[float] | NDArray[np.float64] | None = None,
        progress: Callable[[float, float], Any] | None = None,
        resume: Mapping[str, Any] | None = None,
        *,
        restart: Mapping[str, Any] | None = None,
    ) -> SimulationResult:
        """Integrate from ``t = 0`` (or a checkpoint) to ``t_end`` or a stop criterion.

        Writers fire once at ``t = 0`` after the initial solve, then after accepted steps
        when their schedules say so; callbacks fire after accepted steps only.

        Parameters
        ----------
        t_end : float, optional
            Final time (default: the configuration's, for a run made by :meth:`from_config`).
        output_times : array, optional
            Times at which ``timeseries`` and ``edges`` are recorded. With
            ``interpolate_outputs`` (the default of ``abm4``) they are read off the cubic
            Hermite interpolant of the step that contains them; otherwise the integrator
            steps onto them exactly. It always lands on the times of writers' schedules
            (:meth:`add_writer`). Default: the configuration's, else every accepted step.
        progress : callable, optional
            ``progress(t, t_end)`` after every accepted step (e.g. a tqdm update).
        resume : mapping, optional
            A :meth:`checkpoint_state` of an earlier run of this simulation (same
            parameters, numerics and output times): continue from it exactly. The mesh is
            rebuilt from its reference edge; the loop re-enters at the remesh check.
        restart : mapping, optional
            Same as ``resume``.
        """
        self._targets(t_end, output_times)
        self._progress = progress
        self._wall0 = time.perf_counter()
        resume = resume if resume is not None else restart
        self._start(resume)
        status, message = int(RunStatus.REACHED_END), f"reached t_end = {self._t_end:g}"
        try:
            outcome = self._remesh_if_needed() if resume is not None else None
            while outcome is None and self.t < self._t_end * (1 - 1e-14):
                outcome = self.step()
            if outcome is not None:
                status, message = outcome
        except KeyboardInterrupt:
            status = int(RunStatus.STOPPED)
            message = f"interrupted at t = {self.t:.6g}; last good state kept"
        return self._finish(status, message)

    def step(self) -> tuple[int, str] | None:
        """Attempt one step: ``None`` to go on, or ``(status, message)`` to stop the run."""
        st, disc = self.state, self._disc
        dt_try, clipped, t_target = self._trial_step()
        dt_min = self.dt_min if self.dt_min is not None else 1e-9 * max(1.0, st.t)
        if dt_try < dt_min:
            return RunStatus.FAILED, (
                f"step size collapsed to {dt_try:.3g} at t = {st.t:.6g} "
                "(stiffness, a singular edge or an invalid mesh); last good state kept"
            )
        y_old = st.y
        disc.begin_step()  # the linear solver's kept factorisation depends on y_old only
        out = self.stepper.step(disc.rhs, y_old, st.f, dt_try, self.rtol, self.atol, st.scale)
        st.evaluations += out.evaluations
        if not out.accepted:
            return self._reject(out, y_old)
        # a step whose edge crosses itself or a mirror is rejected like a failed stage: near
        # a forming cusp a smaller step may still be fine; when it is not, the step size
        # collapses and the run stops with this diagnosis
        disc.set_state(out.y, check=False)
        curve = disc.edge_curve()
        problem = self._edge_problem(curve)
        if problem is None:
            return self._accept(out, dt_try, clipped, t_target, curve)
        undo = getattr(self.stepper, "undo", None)  # a multistep history takes it back
        if callable(undo):
            undo()
        if dt_try < _GEOMETRIC_DT_MIN * max(1.0, st.t):
            disc.set_state(y_old, check=False)
            changed = self._merge_now()
            if changed is not None:  # the walls in contact merged: go on in the new domain
                return None if changed is True else (RunStatus.STOPPED, changed)
            return RunStatus.FAILED, (
                f"{problem} at t = {st.t + dt_try:.6g} for every step down to dt = "
                f"{dt_try:.3g}: the edge is singular (e.g. a cusp or a closing sulcus); "
                "last good state kept"
            )
        return self._reject(StepOutcome(y_old, None, np.inf, False, 0.5 * dt_try, 0), y_old)

    def _merge_now(self, unmeshable: bool = False) -> bool | str | None:
        """Try the ``[contact] mode = "merge"`` change of topology at the current state (the
        walls are already touching when every step crosses them: a resumed run, or a contact
        faster than one step; with ``unmeshable``, the current edge could not be remeshed:
        :meth:`~monolayer.freeboundary.topology.MergeOnContact.resolve_unmeshable`). ``True``
        if the domain changed, a message if the merge failed, ``None`` if there is no merge
        condition or nothing to merge."""
        from monolayer.freeboundary.topology import MergeOnContact

        merge = self.stop_conditions.get("contact")
        if not isinstance(merge, MergeOnContact):
            return None
        before = len(self.state.events)
        out = merge.resolve_unmeshable(self) if unmeshable else merge(self)
        if isinstance(out, str):
            return out
        return True if len(self.state.events) > before else None

    def _trial_step(self) -> tuple[float, bool, float]:
        """The step to try, whether it was clipped, and the time it must not pass."""
        st = self.state
        t_target = self._t_end
        schedules = [schedule for _, schedule in self.writers.values()]
        own = () if self.interpolate_outputs else (self._outs,)  # (interpolated: not landed on)
        for schedule in (*own, *schedules):
            landing = getattr(schedule, "next_time", None)
            t_next = landing(st.t) if callable(landing) else None
            if t_next is not None:
                t_target = min(t_target, t_next)
        dt_try = min(st.dt, t_target - st.t)
        if self.dt_max is not None:
            dt_try = min(dt_try, self.dt_max)
        clipped = dt_try < st.dt
        remaining = t_target - st.t
        if remaining - dt_try < 1e-3 * dt_try:  # near the target, avoid a sliver step
            dt_try = remaining
        elif getattr(self.stepper, "smooth_landing", False) and remaining < 2.0 * dt_try:
            # a multistep method: no step of a fraction of the last before a target (its
            # formulas are those of the actual steps; the next step would grow by the
            # inverse fraction): stretch the step by up to 25 % (not right after a rejected
            # step), else take two equal ones
            stretch = remaining <= 1.25 * dt_try and not self._retrying
            stretch = stretch and (self.dt_max is None or remaining <= self.dt_max)
            dt_try = remaining if stretch else 0.5 * remaining
            clipped = dt_try < st.dt
        return dt_try, clipped, t_target

    def _reject(self, out: StepOutcome, y_old: NDArray[np.float64]) -> tuple[int, str] | None:
        """Back to the accepted state with a smaller step; remesh if the mesh tangled."""
        st = self.state
        st.rejected += 1
        st.dt = out.dt_next
        self._retrying = True
        self._disc.set_state(y_old, check=False)  # the mesh is at the last stage: move it back
        if not np.isfinite(out.error) and self._disc.min_quality() < 2 * self.remesh_quality:
            try:
                self._remesh()
            except Exception as exc:  # noqa: BLE001 - netgen raises its own NgException
                return RunStatus.FAILED, (
                    f"remeshing failed at t = {st.t:.6g}: {exc}; last good state kept"
                )
        return None

    def _accept(
        self,
        out: StepOutcome,
        dt_try: float,
        clipped: bool,
        t_target: float,
        curve: EdgeCurve,
    ) -> tuple[int, str] | None:
        """Take the step: record, check stops, fire callbacks and writers, remesh if needed."""
        st = self.state
        self._retrying = False
        t_old, y_old, f_old = st.t, st.y, st.f
        st.t = st.t + dt_try if t_target - st.t - dt_try > 1e-12 else t_target
        st.y = out.y
        if out.f_new is None:
            st.f = self._disc.rhs(st.y)
            st.evaluations += 1
        else:
            st.f = out.f_new
        st.n_steps += 1
        st.dt = out.dt_next if not clipped else max(out.dt_next, st.dt)
        if not np.all(np.isfinite(st.y)):
            return RunStatus.FAILED, f"NaN in the edge state at t = {st.t:.6g}"
        if self.interpolate_outputs:
            self._record_between(t_old, y_old, f_old, dt_try)
        self._record(dt_try)
        self._good = (curve, st.t)  # checked by edge_problem before acceptance
        if self._progress is not None:
            self._progress(st.t, self._t_end)
        stop = self._check_stops(st.rows[-1])
        self._keep()
        for func, schedule in self.callbacks.values():
            if schedule(self):
                func(self)
        # an interrupt (Ctrl-C, SIGTERM) during a writer: that writer finishes the outputs of
        # this accepted state (the checkpoint already holds it: a resume starts after it and
        # would never write them), the others follow, then the run stops
        interrupted: KeyboardInterrupt | None = None
        for writer, schedule in self.writers.values():
            if schedule(self):
                try:
                    writer.write(self)
                except KeyboardInterrupt as exc:
                    interrupted = exc
                    writer.write(self)
        if interrupted is not None:
            raise interrupted
        if stop:
            return RunStatus.STOPPED, stop
        return self._remesh_if_needed()

    # --- run set-up and tear-down ---------------------------------------------------------
    def _targets(self, t_end: float | None, output_times: ArrayLike | None) -> None:
        cfg = self.config
        if t_end is None:
            if cfg is None:
                raise ValueError("give t_end (this simulation has no configuration)")
            t_end = cfg.t_end
        require_real("t_end", t_end)
        outs = None
        if output_times is not None:
            outs = np.unique(np.asarray(output_times, float))
            if outs.size and (outs[0] < 0 or outs[-1] > t_end * (1 + 1e-12)):
                raise ValueError("output_times must lie in [0, t_end]")
        elif cfg is not None:
            outs = cfg.output_times()
            outs = outs[outs <= t_end * (1 + 1e-12)]
        check_time_span(float(t_end), [] if outs is None else outs, self.dt_min, self.dt_max)
        self._t_end = float(t_end)
        self._outs = None if outs is None else AtOutputTimes(outs)

    def _start(self, resume: Mapping[str, Any] | None) -> None:
        """Build the mesh and the state (fresh, or restored from a checkpoint)."""
        if resume is None:
            reset = getattr(self.stepper, "reset", None)  # a multistep method's history
            if callable(reset):
                reset()
            self.state = st = RunState(stepper=self.stepper.name)
            try:
                self._install(self._discretise(self.initial_edge))
            except InvalidMeshError as exc:
                raise SimulationError(f"initial mesh is invalid: {exc}") from None
            st.evaluations += 1
            self._record(0.0)
            if self._outs is None:
                st.edges[0.0] = self._disc.edge_curve().points
            st.scale = self._error_scale(self.initial_edge.points)
            st.dt = self._initial_dt(st.scale)
        else:
            self._restore(resume)
        self._keep()
        self._good = (self._disc.edge_curve(), self.t)
        for writer, _ in self.writers.values():
            init = _hook(writer, "initialize")
            if init is not None:
                init(self)
        if resume is None:  # writers see the initial state (fields solved on the initial mesh)
            for writer, schedule in self.writers.values():
                if schedule(self):
                    writer.write(self)

    def _finish(self, status: int, message: str) -> SimulationResult:
        st, disc = self.state, self._disc
        if self._outs is None and st.t not in st.edges:
            st.edges[float(st.t)] = disc.edge_curve().points
        self._accumulate_timings(disc)
        assert self._good is not None
        stats = {
            "steps": st.n_steps,
            "rejected": st.rejected,
            "evaluations": st.evaluations,
            "remeshes": st.remeshes,
            "wall_time": time.perf_counter() - self._wall0,
            "n_nodes_final": disc.n_nodes,
            "timings": {**st.timings, "meshing": st.mesh_time},
            "stepper": self.stepper.name,
            **self.area_stats(),
        }
        attrs = self.attrs()
        result = SimulationResult(
            timeseries=diagnostics_dataset(st.out_rows, attrs),
            steps=diagnostics_dataset(st.rows, attrs),
            edges=st.edges,
            status=int(status),
            message=message,
            edge=self._good[0],
            t=self._good[1],
            stats=stats,
        )
        for writer, _ in self.writers.values():
            finalize = _hook(writer, "finalize", "close")
            if finalize is not None:
                finalize(self, result)
        return result

    def __repr__(self) -> str:
        m = self.mesh_spec
        where = f"k={self.k:g}" if self.shaped is False else f"geometry={self.geometry}"
        return (
            f"Simulation({self.params}, {where}, h_edge={m.h_edge:g}, "
            f"h_bulk={m.h_bulk:g}, P{m.order}, {self.stepper.name}, rtol={self.rtol:g})"
        )
