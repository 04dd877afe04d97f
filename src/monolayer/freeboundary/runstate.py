"""The state of a free-boundary run: exactly what a checkpoint stores and a resume restores.

:class:`RunState` holds the model time, the step-size controller (next trial step, error
scale), the counters, the reference edge of the current mesh with the edge displacement
``y`` on it and its derivative ``f = F(y)`` (first-same-as-last), and the histories
(diagnostics of every step, diagnostics and edges at the output times). The mesh itself is
not stored: it is rebuilt from ``edge_ref`` on resume, which continues bit-identically.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from monolayer.freeboundary.area_budget import AreaBudget

__all__ = ["RunState", "CHECKPOINT_KEYS"]

#: Entries of a checkpoint (:meth:`RunState.to_checkpoint`), besides optional extras.
CHECKPOINT_KEYS = (
    "t",
    "n_steps",
    "dt",
    "scale",
    "rejected",
    "evaluations",
    "remeshes",
    "edge_ref",
    "y",
    "f",
    "rows",
    "out_rows",
    "edges_t",
    "edges",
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


@dataclass
class RunState:
    """Everything a run needs to continue from an accepted step.

    Attributes
    ----------
    t : float
        Model time.
    n_steps, rejected, evaluations, remeshes : int
        Accepted steps, rejected steps, right-hand-side evaluations, remeshes.
    dt : float
        Next trial step of the controller.
    scale : float
        Length scale of the local error test (largest edge height of the current mesh).
    edge_ref : (N, 2) array
        Edge the current mesh was built from (the state ``y = 0``).
    y, f : arrays
        Edge displacement on the current mesh and ``F(y)``.
    rows, out_rows : lists of dict
        Diagnostics of every accepted step / at the output times.
    edges : dict of float to (M, 2) array
        Edge points at the output times.
    timings : dict
        Accumulated solver timings (seconds).
    mesh_time : float
        Seconds spent meshing.
    stepper : str
        Name of the integrator (a checkpoint of another stepper is refused).
    stepper_state : dict of arrays
        The integrator's own history (a multistep method's past steps; empty otherwise).
    events : list of dict
        The changes of topology so far.
    mesher : str
        The mesher of the current mesh (``"occ"`` or ``"polygon"``: a resume rebuilds it
        with the same one).
    polygon_builds : int
        How many more meshes to try with the polygon mesher first (after OCC failed).
    area_budget : AreaBudget or None
        The area budget (flux integral, area changed by mesh operations) to this state;
        ``None`` before the first record.
    """

    t: float = 0.0
    n_steps: int = 0
    dt: float = math.nan
    scale: float = 1.0
    rejected: int = 0
    evaluations: int = 0
    remeshes: int = 0
    edge_ref: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 2)))
    y: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    f: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    rows: list[dict[str, float]] = field(default_factory=list)
    out_rows: list[dict[str, float]] = field(default_factory=list)
    edges: dict[float, NDArray[np.float64]] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)
    mesh_time: float = 0.0
    stepper: str = ""
    stepper_state: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    events: list[dict[str, Any]] = field(default_factory=list)
    mesher: str = "occ"
    polygon_builds: int = 0
    area_budget: AreaBudget | None = None

    def snapshot(self) -> RunState:
        """A copy of the scalars with the arrays and histories shared (they are replaced,
        not mutated, by the run loop; the histories only grow); the area budget, which the
        run updates in place, is copied."""
        budget = None if self.area_budget is None else self.area_budget.copy()
        return replace(self, area_budget=budget)

    def to_checkpoint(self) -> dict[str, Any]:
        """The state as arrays, scalars, strings and dicts (for ``save_checkpoint``)."""
        times = sorted(self.edges)
        return {
            "resumable": True,
            "t": float(self.t),
            "n_steps": int(self.n_steps),
            "dt": float(self.dt),
            "scale": float(self.scale),
            "rejected": int(self.rejected),
            "evaluations": int(self.evaluations),
            "remeshes": int(self.remeshes),
            "edge_ref": np.array(self.edge_ref, dtype=float),
            "y": np.array(self.y, dtype=float),
            "f": np.array(self.f, dtype=float),
            "rows": _table(self.rows),
            "out_rows": _table(self.out_rows),
            "edges_t": np.array(times, dtype=float),
            "edges": [np.array(self.edges[t], dtype=float) for t in times],
            "timings": {k: float(v) for k, v in self.timings.items()},
            "mesh_time": float(self.mesh_time),
            "stepper": self.stepper,
            "stepper_state": {k: np.array(v, dtype=float) for k, v in self.stepper_state.items()},
            "events": json.dumps(self.events),
            "mesher": self.mesher,
            "polygon_builds": int(self.polygon_builds),
            **({} if self.area_budget is None else {"area_budget": self.area_budget.to_json()}),
        }

    @classmethod
    def from_checkpoint(cls, state: Mapping[str, Any]) -> RunState:
        """Validate a checkpoint mapping and rebuild the state (``ValueError`` if unusable)."""
        missing = [key for key in CHECKPOINT_KEYS if key not in state]
        if missing:
            raise ValueError(f"checkpoint lacks {', '.join(missing)}")
        try:
            run = cls(
                t=float(state["t"]),
                n_steps=int(state["n_steps"]),
                dt=float(state["dt"]),
                scale=float(state["scale"]),
                rejected=int(state["rejected"]),
                evaluations=int(state["evaluations"]),
                remeshes=int(state["remeshes"]),
                edge_ref=np.array(state["edge_ref"], dtype=float),
                y=np.array(state["y"], dtype=float),
                f=np.array(state["f"], dtype=float),
                rows=_untable(state["rows"]),
                out_rows=_untable(state["out_rows"]),
                edges={
                    float(t): np.asarray(e, dtype=float)
                    for t, e in zip(np.atleast_1d(state["edges_t"]), state["edges"], strict=True)
                },
                timings={k: float(v) for k, v in dict(state.get("timings", {})).items()},
                mesh_time=float(state.get("mesh_time", 0.0)),
                stepper=str(state.get("stepper", "")),
                stepper_state={
                    k: np.array(v, dtype=float)
                    for k, v in dict(state.get("stepper_state", {})).items()
                },
                events=list(json.loads(str(state.get("events", "[]")))),
                mesher=str(state.get("mesher", "occ")),
                polygon_builds=int(state.get("polygon_builds", 0)),
                # (a checkpoint written before the budget existed has none: it starts anew)
                area_budget=(
                    AreaBudget.from_json(str(state["area_budget"]))
                    if "area_budget" in state
                    else None
                ),
            )
        except (TypeError, ValueError, KeyError) as exc:
            raise ValueError(f"checkpoint is malformed: {exc}") from None
        problems = []
        if not (math.isfinite(run.t) and run.t >= 0):
            problems.append(f"t = {run.t!r}")
        if not (math.isfinite(run.dt) and run.dt > 0):
            problems.append(f"dt = {run.dt!r}")
        if not (math.isfinite(run.scale) and run.scale > 0):
            problems.append(f"scale = {run.scale!r}")
        if min(run.n_steps, run.rejected, run.evaluations, run.remeshes) < 0:
            problems.append("negative counters")
        if run.edge_ref.ndim != 2 or run.edge_ref.shape[1:] != (2,) or len(run.edge_ref) < 3:
            problems.append(f"edge_ref of shape {run.edge_ref.shape}")
        elif not np.all(np.isfinite(run.edge_ref[~np.all(np.isnan(run.edge_ref), axis=1)])):
            # (rows of NaN separate the free edges of a ring, curves.Boundary)
            problems.append("non-finite edge_ref")
        if run.y.shape != run.f.shape or not (
            np.all(np.isfinite(run.y)) and np.all(np.isfinite(run.f))
        ):
            problems.append("non-finite or mismatched y, f")
        if problems:
            raise ValueError(f"checkpoint holds an invalid state: {'; '.join(problems)}")
        return run
