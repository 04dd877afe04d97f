"""What a figure module gets: the mode (quick or full), the run cache and the numerics.

The numerics of the nonlinear runs depend on the mode only through :meth:`Context.spec`:
full mode uses the solver's default resolution (:func:`monolayer.freeboundary.mesh.
default_mesh`), ``rtol = 1e-5`` and the paper's times; quick mode uses a coarse mesh, a
loose tolerance and short times, so the whole set runs in a few minutes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TypeVar

from monolayer.figures.cache import RunCache
from monolayer.figures.runner import RunRecord, RunSpec

__all__ = ["Context"]

T = TypeVar("T")


def _default_mesh(Lambda: float) -> tuple[float, float]:
    """The solver's default sizes (:func:`monolayer.freeboundary.mesh.default_mesh`)."""
    from monolayer.freeboundary.mesh import default_mesh

    m = default_mesh(Lambda)
    return float(m.h_edge), float(m.h_bulk)


@dataclass
class Context:
    """Settings shared by all figure modules.

    Parameters
    ----------
    quick : bool
        Reduced resolution and short times.
    nonlinear : bool
        Run (or read from the cache) the free-boundary simulations; if False the nonlinear
        panels show the linear theory alone with a note.
    cache : RunCache
    log : callable
        One-line progress messages.
    max_run_seconds : float, optional
        Wall-time limit of each nonlinear run (it then stops early, status ``"stopped"``,
        and the panel says so); part of the cache key.
    """

    quick: bool
    nonlinear: bool
    cache: RunCache
    log: Callable[[str], object] = print
    max_run_seconds: float | None = None
    records: list[RunRecord] = field(default_factory=list)

    @property
    def mode(self) -> str:
        return "quick" if self.quick else "full"

    @property
    def tolerance(self) -> dict[str, float]:
        """Integrator tolerances of the linear-theory curves (library defaults in full mode)."""
        return {"rtol": 1e-6, "atol": 1e-9} if self.quick else {}

    def pick(self, full: T, quick: T) -> T:
        """``quick`` in quick mode, else ``full``."""
        return quick if self.quick else full

    def spec(
        self,
        Lambda: float,
        beta: float,
        alpha: float,
        k: float,
        t_end: float,
        t_end_quick: float,
        snapshots: bool = False,
        n_out: int | None = None,
        amplitude: float = 0.01,
    ) -> RunSpec:
        """The run for a panel, with the numerics of the current mode.

        ``snapshots=True`` samples the fields at the final time (the "last computed time"
        of the paper's snapshots). ``amplitude`` is the initial ``L1`` of the full-quality
        run (the quick run always starts from 0.02).
        """
        if self.quick:
            h_edge, h_bulk = (0.25 if Lambda < 2 else 0.1), 0.5
            t, amplitude, n_out, rtol, min_steps = t_end_quick, 0.02, n_out or 5, 1e-3, 4
        else:
            h_edge, h_bulk = _default_mesh(Lambda)
            t, n_out, rtol, min_steps = t_end, n_out or 21, 1e-5, 50
        return RunSpec(
            Lambda,
            beta,
            alpha,
            k,
            amplitude=amplitude,
            t_end=t,
            n_out=n_out,
            snapshots=(t,) if snapshots else (),
            h_edge=h_edge,
            h_bulk=h_bulk,
            rtol=rtol,
            dt_max=t / min_steps,
            wall_time_limit=self.max_run_seconds,
        )

    def run(self, spec: RunSpec) -> RunRecord:
        """The record for ``spec`` (cached, fresh, or ``"unavailable"`` without nonlinear)."""
        if not self.nonlinear:
            rec = RunRecord(spec, "unavailable", "nonlinear runs disabled (--no-nonlinear)")
        else:
            rec = self.cache.run(spec)
        self.records.append(rec)
        return rec
