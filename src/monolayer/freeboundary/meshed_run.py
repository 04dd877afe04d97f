"""The discretised state of a running simulation: mesh, displacement, records, remeshing.

:class:`MeshedRun` is the part of :class:`~monolayer.freeboundary.Simulation` that keeps its
:class:`~monolayer.freeboundary.runstate.RunState` consistent with the ALE mesh: building a
discretisation on an edge (:meth:`_discretise`, :meth:`_install`), rebuilding it when the
mesh degrades (:meth:`_remesh_if_needed`, :meth:`_remesh`), rebuilding it from a checkpoint
(:meth:`_restore`), and recording the diagnostics of accepted states (:meth:`_record`).
"""

from __future__ import annotations

import json
import math
import time
import warnings
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import xarray as xr
from numpy.typing import NDArray

from monolayer._version import __version__
from monolayer.freeboundary import diagnostics as diag
from monolayer.freeboundary.area_budget import QUADRATURE_POINTS, AreaBudget
from monolayer.freeboundary.curves import Boundary
from monolayer.freeboundary.discretisation import Discretisation, InvalidMeshError
from monolayer.freeboundary.edge import EdgeCurve
from monolayer.freeboundary.geometry import Strip
from monolayer.freeboundary.motion import rate_transfer
from monolayer.freeboundary.remeshing import (
    EdgeProblem,
    edge_problem,
    problem_kind,
    rebuild,
    remesh_reason,
)
from monolayer.freeboundary.result import (
    DIAGNOSTICS,
    RunStatus,
    SimulationError,
    diagnostics_dataset,
)
from monolayer.freeboundary.runstate import RunState
from monolayer.freeboundary.shaped import (
    SHAPED_DIAGNOSTICS,
    ShapedDiscretisation,
    boundary_problem,
    shaped_diagnostics,
    shaped_error_scale,
    unresolved,
)
from monolayer.freeboundary.stepping import hermite_interpolant
from monolayer.freeboundary.topology import StripBoundary, strip_boundary_problem

if TYPE_CHECKING:
    from monolayer.freeboundary.mesh import MeshSpec
    from monolayer.parameters import Parameters

__all__ = ["MeshedRun", "error_scale", "TOPOLOGY_STEP_FACTOR"]

#: The trial step after a change of topology, relative to the one before it.
TOPOLOGY_STEP_FACTOR = 0.25


def error_scale(points: NDArray[np.float64]) -> float:
    """Length scale of the local error test: the largest edge height, at least 1.

    Not the width pi/k: x up to pi/k would loosen the tolerance by 1/k on wide cells (31x at
    k = 0.1).
    """
    return max(1.0, float(np.max(np.abs(points[:, 1]))))


#: Meshes made with the polygon mesher first after OCC failed (then OCC is tried again).
POLYGON_BUILDS = 10


class MeshedRun:
    """Mesh and state bookkeeping of a run (mixed into :class:`Simulation`)."""

    params: Parameters
    geometry: Any
    k: float
    width: float
    mesh_spec: MeshSpec
    tangential: str
    linear_solver: str
    remesh_quality: float
    area_warning: float
    conserve_area: bool
    rtol: float
    atol: float
    dt_initial: float | None
    dt_max: float | None
    max_steps: int | None
    wall_time_limit: float | None
    L1_max: float | None
    state: RunState
    disc: Discretisation | None
    stepper: Any
    stop_conditions: dict[str, Any]
    _accepted: tuple[Discretisation, RunState] | None
    _q_fresh: float
    _outs: Any  # AtOutputTimes or None
    _merge_now: Any  # (Simulation._merge_now)
    _wall0: float
    metadata: dict[str, Any]

    @property
    def _disc(self) -> Discretisation:
        if self.disc is None:
            raise RuntimeError("the simulation has not been started (call run)")
        return self.disc

    @property
    def shaped(self) -> bool:
        """Whether the run is a disc or a ring (not the strip)."""
        return not isinstance(self.geometry, Strip)

    @property
    def diagnostic_descriptions(self) -> dict[str, str]:
        """The diagnostics this run records (with ``dt``) and their descriptions."""
        return dict(SHAPED_DIAGNOSTICS if self.shaped else DIAGNOSTICS)

    def diagnostics(self, rate: NDArray[np.float64] | None = None) -> dict[str, float]:
        """Diagnostics (:data:`DIAGNOSTICS`, or :data:`SHAPED_DIAGNOSTICS` for discs and
        rings, but ``dt``) of the current (solved) state; with ``rate``, of the current
        geometry with that edge rate (the speeds), without a field solve."""
        d = self._disc
        if self.shaped:
            return shaped_diagnostics(d, self.state.remeshes, rate)  # type: ignore[arg-type]
        pts = d.edge_points()
        un = d.normal_speed(rate)
        area = d.area()
        curve = d.edge_curve()
        split = isinstance(curve, StripBoundary)
        holes = curve.hole_areas() if split else np.zeros(0)
        islands = curve.island_areas() if split else np.zeros(0)
        # the amplitudes and the finger count are those of an edge from x = 0 to pi/k: NaN
        # once the sheet has split at its midline
        spans = not (split and curve.pieces) and (not split or curve.edge.spans)
        nan = float("nan")
        fingers = diag.finger_count(pts, prominence=1e-3 * self.mesh_spec.h_edge) if spans else nan
        return {
            "L1": diag.amplitude_L1(pts) if spans else nan,
            "L1_cos": diag.cosine_amplitude(pts, self.k) if spans else nan,
            "L_mean": (area + float(holes.sum()) - float(islands.sum())) / self.width,
            "area": area,
            "speed_min": float(np.min(un)),
            "speed_max": float(np.max(un)),
            "fingers": float(fingers),
            "min_quality": d.min_quality(),
            "n_nodes": float(d.n_nodes),
            "remeshes": float(self.state.remeshes),
            "n_holes": float(len(holes)),
            "hole_area": float(holes.sum()),
            "n_islands": float(len(islands)),
            "island_area": float(islands.sum()),
            "n_pieces": float(len(curve.sheets) if split else 1),
        }

    def timeseries_so_far(self) -> xr.Dataset:
        """Diagnostics of every accepted step of the current run so far."""
        return diagnostics_dataset(self.state.rows, self.attrs())

    def last_record(self) -> dict[str, float]:
        """Diagnostics row (``t``, ``dt`` and :data:`DIAGNOSTICS`) of the last accepted step."""
        if not self.state.rows:
            raise RuntimeError("no step recorded yet (call run)")
        return dict(self.state.rows[-1])

    def checkpoint_state(self) -> dict[str, Any]:
        """The last accepted :class:`RunState` as a checkpoint mapping.

        Valid inside callbacks and writers (and after :meth:`run` returns); pass it back as
        ``run(..., resume=state)`` to continue exactly.
        """
        if self._accepted is None:
            raise RuntimeError("checkpoint_state() needs a started run")
        disc, accepted = self._accepted
        state = accepted.to_checkpoint()
        state["edge_ref"] = np.array(disc.edge0.points, dtype=float)
        state["timings"] = {k: float(v) for k, v in self.state.timings.items()}
        state["mesh_time"] = float(self.state.mesh_time)
        return state

    def attrs(self) -> dict[str, Any]:
        """Attributes of the output datasets: parameters, geometry, numerics, version."""
        shape = {"k": self.k}
        if self.shaped:  # NetCDF attributes hold no None: m = 0 is the whole shape
            shape = {
                f"geometry_{k}": (0 if v is None else v) for k, v in self.geometry.to_dict().items()
            }
        return {
            **{f"param_{k}": v for k, v in self.params.to_dict().items()},
            **shape,
            "h_edge": self.mesh_spec.h_edge,
            "h_bulk": self.mesh_spec.h_bulk,
            "order": self.mesh_spec.order,
            "stepper": self.stepper.name,
            "rtol": self.rtol,
            "atol": self.atol,
            "monolayer_version": __version__,
            "tangential": self.tangential,
            "error_norm": self.stepper.norm,
            "linear_solver": self.linear_solver,
            "remesh_quality": self.remesh_quality,
            "bulk_growth": self.mesh_spec.bulk_growth,
            "topology_events": json.dumps(self.state.events),
            **self.metadata,
        }

    def _restore(self, resume: Mapping[str, Any]) -> None:
        try:
            st = RunState.from_checkpoint(resume)
        except ValueError as exc:
            raise SimulationError(str(exc)) from None
        if st.stepper and st.stepper != self.stepper.name:
            raise SimulationError(
                f"checkpoint of stepper {st.stepper!r}, not {self.stepper.name!r}"
            )
        y, f = st.y, st.f
        self.state = st
        try:
            # (with the mesher that made the checkpoint's mesh: the same mesh again; the
            # mesher state stays the checkpoint's, as if the run had not stopped)
            saved = (st.mesher, st.polygon_builds)
            polygon = st.mesher == "polygon"
            self._install(self._discretise(self._curve_of(st.edge_ref), polygon_first=polygon))
            st.mesher, st.polygon_builds = saved
        except InvalidMeshError as exc:
            raise SimulationError(f"restart mesh is invalid: {exc}") from None
        if y.shape != (self._disc.size,):
            raise SimulationError(
                f"restart state has {y.size} unknowns, the rebuilt mesh {self._disc.size}"
            )
        # the rebuilt mesh must be the checkpoint's: F(y) agrees to the linear solver's
        # tolerance (the stored f, not this one, is used, so the continuation is exact)
        f_check = self._disc.rhs(y)  # also leaves the fields solved at y
        gap = float(np.max(np.abs(f_check - f))) if f.size else 0.0
        if gap > 1e-8 * max(1.0, float(np.max(np.abs(f))) if f.size else 1.0):
            warnings.warn(
                f"the rebuilt mesh differs from the checkpoint's: F(y) differs by {gap:.3g}",
                RuntimeWarning,
                stacklevel=3,
            )
        st.y, st.f = y, f
        if st.area_budget is None:  # (a checkpoint without one: the budget starts here)
            area = self._disc.area() * self._copies
            st.area_budget = AreaBudget.started(
                st.t, area, self._edge_flux(), self._quadrature_points
            )
        restore = getattr(self.stepper, "set_state", None)
        if callable(restore) and st.stepper_state:
            restore(st.stepper_state)

    # --- state helpers ----------------------------------------------------------------------
    def _curve_of(self, points: NDArray[np.float64]) -> EdgeCurve | Boundary:
        """The edge (strip) or free edges (disc, ring) stored as ``points``."""
        if self.shaped:
            return Boundary.unpack(points, self.geometry.mirror_angles)
        if np.any(np.isnan(points[:, 0])):
            return StripBoundary.unpack(points, self.width)
        edge = EdgeCurve.between_mirrors(points, self.width)
        return edge if edge.spans else StripBoundary(edge)

    def _edge_problem(self, curve: EdgeCurve | Boundary) -> str | None:
        """Why the solver cannot go on with this edge, or ``None``."""
        if self.shaped:
            return boundary_problem(curve)  # type: ignore[arg-type]
        if isinstance(curve, StripBoundary):
            return strip_boundary_problem(curve, self.mesh_spec.h_edge)
        return edge_problem(curve)

    def _error_scale(self, points: NDArray[np.float64]) -> float:
        return shaped_error_scale(points) if self.shaped else error_scale(points)

    def _discretise(
        self, edge: EdgeCurve | Boundary | StripBoundary, polygon_first: bool | None = None
    ) -> tuple[Discretisation, NDArray[np.float64]]:
        """Mesh the domain bounded by ``edge`` and solve at zero displacement: (disc, F(0)).

        ``polygon_first`` (default: while ``state.polygon_builds > 0``) tries netgen's
        polygon mesher before OCC."""
        if polygon_first is None:
            polygon_first = self.state.polygon_builds > 0
        if self.shaped:
            disc: Discretisation = ShapedDiscretisation(
                edge,  # type: ignore[arg-type]
                self.geometry,
                self.params,
                self.mesh_spec,
                self.tangential,
                self.linear_solver,
            )
        elif isinstance(edge, StripBoundary):
            disc = Discretisation(
                edge.edge,
                self.params,
                self.mesh_spec,
                self.tangential,
                self.linear_solver,
                holes=edge.holes,
                islands=edge.islands,
                pieces=edge.pieces,
                polygon_first=polygon_first,
            )
        else:
            disc = Discretisation(
                edge,  # type: ignore[arg-type]
                self.params,
                self.mesh_spec,
                self.tangential,
                self.linear_solver,
                polygon_first=polygon_first,
            )
        return disc, disc.rhs(np.zeros(disc.size))

    def _install(self, built: tuple[Discretisation, NDArray[np.float64]]) -> None:
        disc, f = built
        self.disc = disc
        st = self.state
        # where OCC failed and the polygon mesher made the mesh, the next POLYGON_BUILDS
        # meshes try the polygon first (each failing OCC grading costs seconds)
        mesher = getattr(disc, "mesher", "occ")
        if mesher == "polygon":
            first = st.polygon_builds > 0
            st.polygon_builds = st.polygon_builds - 1 if first else POLYGON_BUILDS
        else:
            st.polygon_builds = 0
        st.mesher = mesher
        st.y, st.f = np.zeros(disc.size), f
        st.edge_ref = np.array(disc.edge0.points, dtype=float)
        st.mesh_time += disc.timings["mesh"]
        self._q_fresh = disc.min_quality()

    def _keep(self) -> None:
        """Remember the accepted state a checkpoint continues from (consistent even if an
        interrupt arrives in the middle of a step or a remesh)."""
        snap = self.state.snapshot()
        history = getattr(self.stepper, "state", None)  # a multistep method's past steps
        snap.stepper_state = history() if callable(history) else {}
        self._accepted = (self._disc, snap)

    # --- the area budget (area_budget.py) --------------------------------------------------
    @property
    def _copies(self) -> int:
        """Copies of the meshed domain in the whole monolayer (the wedges of a disc)."""
        return int(self.geometry.copies) if self.shaped else 1

    @property
    def _quadrature_points(self) -> int:
        """Points of the flux quadrature: its order is at least the stepper's."""
        return max(QUADRATURE_POINTS, int(getattr(self.stepper, "order", QUADRATURE_POINTS)))

    def _edge_flux(self, disc: Discretisation | None = None) -> float:
        """:math:`\\oint u\\cdot n\\,ds` of the solved fields, in the units of ``area``
        (once per solve: an accepted step's interpolated outputs and its record share it)."""
        d = disc or self._disc
        state = (d._solved, d._moves)
        cached = getattr(self, "_flux_cache", None)
        if cached is None or cached[0] is not d or cached[1] != state:
            cached = (d, state, d.edge_flux() * self._copies)
            self._flux_cache = cached
        return cached[2]

    def _budget_row(self, row: dict[str, float], flux: float | None = None) -> dict[str, float]:
        """``row`` with the area budget's diagnostics added (``flux``: the flux integral of an
        interpolated output; default, the last accepted state's)."""
        budget = self.state.area_budget
        assert budget is not None
        return {**row, **budget.row(row["area"], flux)}

    def _advance_budget(self) -> None:
        """Take the accepted state into the area budget (or start it)."""
        st = self.state
        Q = self._edge_flux()
        if st.area_budget is None:
            area = self._disc.area() * self._copies
            st.area_budget = AreaBudget.started(st.t, area, Q, self._quadrature_points)
        else:
            st.area_budget.advance(st.t, Q)

    def area_stats(self) -> dict[str, Any]:
        """The run's area budget in its statistics: the largest ``|area_numerical|`` and
        ``|area_residual|`` over the accepted steps and outputs, relative to the area, and
        the area changed by each operation."""
        rows = [*self.state.rows, *self.state.out_rows]

        def largest(key: str) -> float:
            rel = [abs(r[key]) / abs(r["area"]) for r in rows if key in r and r["area"]]
            rel = [v for v in rel if math.isfinite(v)]
            return max(rel) if rel else 0.0

        budget = self.state.area_budget
        return {
            "area_numerical_max": largest("area_numerical"),
            "area_residual_max": largest("area_residual"),
            "area_by_operation": dict(budget.by_operation) if budget is not None else {},
            "area_conserved": dict(budget.conserved) if budget is not None else {},
        }

    def _record(self, dt: float) -> None:
        st = self.state
        self._advance_budget()
        row = self._budget_row({"t": st.t, "dt": dt, **self.diagnostics()})
        st.area_budget.warn_if_large(row["area"], self.area_warning, st.t)  # type: ignore[union-attr]
        st.rows.append(row)
        outs = self._outs
        if outs is None or outs.matches(st.t):
            st.out_rows.append(row)
            if outs is not None:
                st.edges[float(st.t)] = self._disc.edge_curve().points

    def _record_between(
        self, t_old: float, y_old: NDArray[np.float64], f_old: NDArray[np.float64], dt: float
    ) -> None:
        """Record the output times strictly inside the step just accepted (from ``t_old``,
        ``y_old`` with rate ``f_old`` to the current state) off its cubic Hermite
        interpolant: geometry at the interpolated state, speeds from the interpolated rate."""
        st = self.state
        if self._outs is None:
            return
        d = self._disc
        times = list(map(float, self._outs.between(t_old, st.t)))
        budget = st.area_budget
        Q_new = self._edge_flux() if times else 0.0  # (the fields are solved at the new state)
        for t_out in times:
            y, rate = hermite_interpolant(y_old, f_old, st.y, st.f, dt, (t_out - t_old) / dt)
            flux = budget.flux_at(st.t, Q_new, t_out)  # type: ignore[union-attr]
            with d.displaced(y):
                row = {"t": t_out, "dt": dt, **self.diagnostics(rate)}
                st.out_rows.append(self._budget_row(row, flux))
                st.edges[t_out] = d.edge_curve().points

    def _remesh_if_needed(self) -> tuple[int, str] | None:
        """Remesh when the mesh needs it; a failure stops the run (``(status, message)``)."""
        d = self._disc
        reason = remesh_reason(
            d.min_quality(),
            self._q_fresh,
            d.edge_spacing(),
            d.turn_points(),
            self.mesh_spec.h_edge,
            self.remesh_quality,
        )
        if reason is None:
            return None
        try:
            self._remesh()
        except Exception as exc:  # noqa: BLE001 - netgen raises its own NgException
            # parts of the edge closer than the new mesh resolves: a change of topology
            changed = self._merge_now(unmeshable=True)
            if changed is True:
                return None
            return RunStatus.FAILED, (
                f"remeshing ({reason}) failed at t = {self.t:.6g}: {exc}; last good state kept"
            )
        self._keep()
        return None

    def _remesh(
        self,
        curve: EdgeCurve | Boundary | StripBoundary | None = None,
        operation: str = "remesh",
    ) -> tuple[float, float]:
        """A new mesh from the current edge (or from ``curve``: a change of topology, of kind
        ``operation``); the displacement restarts at zero. Returns the area before and after,
        which the area budget books under ``operation``."""
        old, y_old = self._disc, self.state.y
        area_before = old.area_at(y_old) * self._copies
        try:
            built = rebuild(
                old.edge_curve() if curve is None else curve,
                self.mesh_spec.h_edge,
                self._discretise,
                lambda b: b[0].edge_curve(),
                problem=self._edge_problem,
            )
        except Exception:
            old.set_state(y_old, check=False)  # keep the last good state on the old mesh
            raise
        self._accumulate_timings(old)
        self._install(built)
        remap = getattr(self.stepper, "remap", None)  # a multistep history goes on if it can
        if callable(remap):
            same_edge = curve is None and self.tangential == "lagrangian" and not self.shaped
            remap(rate_transfer(old.motion, self._disc.motion) if same_edge else None)
        st = self.state
        st.remeshes += 1
        st.evaluations += 1
        st.scale = self._error_scale(self._disc.edge0.points)
        area_after = self._disc.area() * self._copies
        if curve is None and self.conserve_area:
            area_after = self._conserve_area(area_before, area_after)
        if st.area_budget is not None:
            st.area_budget.mesh_changed(
                operation, area_before, area_after, self._edge_flux(), topology=curve is not None
            )
            st.area_budget.warn_if_large(area_after, self.area_warning, st.t)
        return area_before, area_after

    def _conserve_area(self, area_before: float, area_after: float) -> float:
        """Give the new mesh the old one's area: its edges start displaced by
        :math:`\\delta\\,n`, :math:`\\delta = (A_{before} - A_{after})/P` (:math:`P` the free
        edges' length), far below the discretisation error (the resampled edge is a spline
        through points of the old one). Returns the new area; the change made is summed in
        ``st.area_budget.by_operation["remesh (conserved)"]`` (booked as zero change)."""
        d, st = self._disc, self.state
        perimeter = d.perimeter() * self._copies
        delta = (area_before - area_after) / perimeter
        if delta == 0.0:
            return area_after
        y = d.motion.normal_state(delta)
        # a second (Newton) correction: the interpolated normal of a curved edge moves the
        # area by delta * P only to about 1e-4 relative (Fig. 0: 1.6e-8 a remesh left)
        d.set_state(y, check=False)
        y = y + d.motion.normal_state((area_before - d.area() * self._copies) / perimeter)
        st.y, st.f = y, d.rhs(y)
        st.evaluations += 1
        if st.area_budget is not None:
            book = st.area_budget.conserved
            book["remesh"] = book.get("remesh", 0.0) + (area_before - area_after)
        return d.area() * self._copies

    def change_topology(
        self,
        new: StripBoundary,
        event: dict[str, Any],
        earlier: Sequence[dict[str, Any]] = (),
    ) -> str | None:
        """Go on in the domain ``new`` (a merge of the edge): mesh it, record ``event``
        (after the ``earlier`` events of the same step that led to it).

        Returns ``None``, or why the new domain could not be meshed (an
        :class:`~monolayer.freeboundary.remeshing.EdgeProblem` of the failure's kind; the run
        then stops with the last good state kept).
        """
        try:
            before, after = self._remesh(new, operation=str(event["kind"]))
        except Exception as exc:  # noqa: BLE001 - netgen raises its own NgException
            kinds = " then ".join(e["kind"] for e in [*earlier, event])
            text = f"{kinds} at t = {self.t:.6g}: meshing the new domain failed: {exc}"
            return EdgeProblem(text, problem_kind(exc))
        # the events of one step share one new mesh: each carries that mesh's area change
        # (booked in the budget under the last one's kind) and how many events shared it
        area = {
            "area_before": before,
            "area_after": after,
            "area_change": after - before,
            "events_in_step": len(earlier) + 1,
        }
        group = [{**e, **area} for e in [*earlier, event]]
        self.state.events = [*self.state.events, *group]
        # the new edge has a fresh corner where it was reconnected: a step of the size that
        # suited the old one is rejected about twice; a quarter of it is not (measured on the
        # k = 1 pinch of validation/topology_convergence.py: 22 -> 5 rejected steps at
        # h_edge = 0.1 and 35 -> 4 at 0.05, wall time 5.7 -> 2.7 s and 21 -> 7 s)
        self.state.dt *= TOPOLOGY_STEP_FACTOR
        self._keep()
        return None

    def _accumulate_timings(self, d: Discretisation) -> None:
        timings = self.state.timings
        for key, val in d.fields.timings.items():
            timings[key] = timings.get(key, 0.0) + val
        timings["motion"] = timings.get("motion", 0.0) + d.timings["motion"]

    def _initial_dt(self, scale: float) -> float:
        if self.dt_initial is not None:
            return float(self.dt_initial)
        speed = float(np.max(np.abs(self.state.f))) or 1.0
        sc = self.atol + self.rtol * scale
        q = self.stepper.error_order
        # the error of a step ~ (dt * speed / scale)^(q+1) * scale; aim at a tenth of sc
        dt = 0.1 * (0.1 * sc / scale) ** (1.0 / (q + 1)) * scale / speed
        if self.dt_max is not None:
            dt = min(dt, self.dt_max)
        return float(dt)

    def _check_stops(self, row: Mapping[str, float]) -> str | None:
        if self.max_steps is not None and self.n_steps >= self.max_steps:
            return f"reached max_steps = {self.max_steps}"
        wall = time.perf_counter() - self._wall0
        if self.wall_time_limit is not None and wall > self.wall_time_limit:
            return f"reached wall_time_limit = {self.wall_time_limit:g} s"
        if self.shaped:
            boundary = self._disc.edge_curve()
            small = unresolved(boundary, self.mesh_spec.h_edge, self.geometry.sector)  # type: ignore[arg-type]
            if small is not None:
                return f"{small} at t = {self.t:.6g}"
        amp = "R1" if self.shaped else "L1"
        if self.L1_max is not None and abs(row[amp]) > self.L1_max:
            return f"|{amp}| = {abs(row[amp]):.4g} exceeded L1_max = {self.L1_max:g}"
        for name, func in self.stop_conditions.items():
            res = func(self)
            if res:
                return res if isinstance(res, str) else f"stop condition {name!r}"
        return None
