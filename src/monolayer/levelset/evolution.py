"""Time stepping of the level-set engine: the edge moves with the tissue's velocity.

One evaluation of the right-hand side, :math:`\\phi \\mapsto \\mathbf w[\\phi]`, builds the
cut geometry of :math:`\\phi` (:class:`~monolayer.levelset.cutgeometry.CutGeometry`),
solves the polarity and the force balance on it
(:class:`~monolayer.levelset.fields.CutFieldSolver`) and extends the velocity over the
background (:func:`~monolayer.levelset.extension.extend_velocity`). A step of size
:math:`\\Delta t` is Heun's method around the semi-Lagrangian transport
(:func:`~monolayer.levelset.transport.semi_lagrangian_step`, :math:`SL(\\phi; \\mathbf w^a,
\\mathbf w^b, \\Delta t)`):

.. math::

    \\mathbf w^n = \\mathbf w[\\phi^n], \\quad
    \\phi^* = SL(\\phi^n; \\mathbf w^n, \\mathbf w^n, \\Delta t), \\quad
    \\mathbf w^* = \\mathbf w[\\phi^*], \\quad
    \\phi^{n+1} = SL(\\phi^n; \\mathbf w^n, \\mathbf w^*, \\Delta t),

two field solves per step, second order in :math:`\\Delta t` (the departure points integrate
the characteristic with the trapezoidal rule between :math:`\\mathbf w^n` and the predicted
:math:`\\mathbf w^{n+1}`). The step is fixed (its error is measured against the base flow
in ``docs/levelset.md``) or adaptive: the predictor is a first-order solution, and the
distance between its edge and the corrector's is the error estimate of an embedded
Heun-Euler pair (:meth:`LevelSetEvolution.attempt`), at no extra solve. Every
``redistance_every`` steps :math:`\\phi` is reset to the signed
distance to its zero level (:func:`~monolayer.levelset.redistance.redistance`).

A run stops at ``t_end`` (``status`` 0), when the tissue reaches a far side of the
background (1), or when a solve gives a non-finite edge speed (-1), like
:func:`scipy.integrate.solve_ivp`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from monolayer.freeboundary.area_budget import AREA_DIAGNOSTICS, AreaBudget
from monolayer.levelset.background import BackgroundMesh
from monolayer.levelset.cutgeometry import CutGeometry, OutsideBackgroundError
from monolayer.levelset.events import TissueShape, TopologyEvent, find_events, tissue_shape
from monolayer.levelset.extension import extend_harmonic, extend_velocity
from monolayer.levelset.fields import CutFields, CutFieldSolver, FieldReuse
from monolayer.levelset.redistance import redistance
from monolayer.levelset.topology import count_pieces
from monolayer.levelset.transport import NodalP2, semi_lagrangian_step
from monolayer.parameters import Parameters

if TYPE_CHECKING:
    from ngsolve import CoefficientFunction, GridFunction

__all__ = [
    "LevelSetEvolution",
    "EvolutionResult",
    "EXTENSIONS",
    "ERROR_BAND",
    "BAND",
    "BAND_MARGIN",
]

#: The error estimate of a step is taken over the nodes within this many mesh sizes of the
#: new edge.
ERROR_BAND = 1.5

#: Half-width of the band about the edge, in mesh sizes, to which the velocity extension,
#: the transport and the redistancing are restricted (``LevelSetEvolution.band``).
BAND = 8.0

#: A step needs the band to reach this many mesh sizes beyond the distance
#: :math:`\\Delta t \\max|\\mathbf w|` that the edge can travel; a step that would need more
#: is taken on the whole mesh (``LevelSetEvolution.attempt``).
BAND_MARGIN = 3.0

#: Velocity extensions by name (:mod:`~monolayer.levelset.extension`).
EXTENSIONS = ("closest-point", "harmonic")


@dataclass
class EvolutionResult:
    """Diagnostics of a level-set run at the end of every step (and at ``t = 0``).

    Attributes
    ----------
    t : ndarray
        Times.
    mean_position : ndarray
        :math:`L_0 = |\\Omega_h|/W`, the mean edge position of a strip (area over width).
    amplitude : ndarray
        :math:`L_1`, the :math:`\\cos(\\pi x/W)` coefficient of the edge
        (:meth:`CutGeometry.edge_mode`).
    area, edge_length : ndarray
        :math:`|\\Omega_h|` and :math:`|\\Gamma_h|` (any shape: for a quarter disc,
        :math:`R = \\sqrt{4|\\Omega_h|/\\pi}`).
    tissue_pieces, edge_pieces : ndarray of int
        Connected components of the tissue and of its edge
        (:func:`~monolayer.levelset.topology.count_pieces`): a change between two entries is a
        change of topology in that step.
    events : tuple of TopologyEvent
        The changes of topology between successive records, in time order
        (:func:`~monolayer.levelset.events.find_events`).
    status : int
        0 reached ``t_end``; 1 stopped (the tissue reached a far side); -1 failed.
    message : str
    solves : int
        Field solves (two per attempted step, and one for each recorded state).
    wall_time : float
        Seconds.
    rejected : int
        Rejected steps (adaptive stepping).
    area_flux, area_numerical, area_residual : ndarray
        The area budget (:mod:`monolayer.freeboundary.area_budget`): the trapezoidal
        integral of the edge flux :math:`\\oint_{\\Gamma_h} u\\cdot n\\,ds` (the order of
        Heun's method), the area changed by redistancing, and what neither explains,
        :math:`|\\Omega_h| - |\\Omega_h(0)|` less the two (the transport's error).
    """

    t: NDArray[np.float64]
    mean_position: NDArray[np.float64]
    amplitude: NDArray[np.float64]
    area: NDArray[np.float64]
    edge_length: NDArray[np.float64]
    tissue_pieces: NDArray[np.int_]
    edge_pieces: NDArray[np.int_]
    status: int = 0
    message: str = ""
    solves: int = 0
    wall_time: float = 0.0
    rejected: int = 0
    area_flux: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    area_numerical: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    area_residual: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    events: tuple[TopologyEvent, ...] = ()

    @property
    def success(self) -> bool:
        return self.status >= 0

    def __repr__(self) -> str:
        return (
            f"EvolutionResult(status={self.status}, t_end={self.t[-1]:g}, "
            f"{len(self.t) - 1} steps ({self.rejected} rejected), {self.solves} solves, "
            f"{len(self.events)} topology event(s), "
            f"{self.wall_time:.1f} s: "
            f"{self.message})"
        )


@dataclass(eq=False)
class LevelSetEvolution:
    """A tissue :math:`\\{\\phi < 0\\}` on a fixed background, advanced in time.

    Parameters
    ----------
    params : Parameters
    background : BackgroundMesh
    phi0 : ngsolve.CoefficientFunction
        Initial level-set function (interpolated into nodal P2).
    order : int
        Order of the fields and the geometry (the level set itself is P2).
    redistance_every : int
        Steps between redistancings (0: never). Every step by default: between
        redistancings the step's error estimate grows (measured on the Fig. 0 case at
        h = 0.04: ten times in four steps, a third of the adaptive steps rejected with
        ``redistance_every=5``, none with 1); a redistancing costs 10-20 % of a step, and
        on a curved edge each adds an :math:`O(h^3)` displacement.
    extension : str
        Velocity extension, one of :data:`EXTENSIONS`: ``"closest-point"`` (the default,
        :func:`~monolayer.levelset.extension.extend_velocity`) or ``"harmonic"``
        (:func:`~monolayer.levelset.extension.extend_harmonic`, first order in time: kept for
        comparison).
    redistance_predictor : bool
        Reset the predictor :math:`\\phi^*` to the signed distance to its edge before its
        field solve (one more geometry and redistancing per attempt). Off by default. With
        it, two islands growing into each other merge cleanly; without it the predictor's
        level set in the narrowing gap between them (a ridge of the distance, where
        :math:`|\\nabla\\phi_h|` falls to 0.25-0.5) gives a deformed geometry on which the
        polarity solve fails (``docs/levelset.md``).
    band : float or None
        Half-width, in mesh sizes, of the band about the edge to which the velocity
        extension, the transport and the redistancing are restricted (:data:`BAND`; None:
        the whole mesh). Outside the band :math:`\\phi` is the band's half-width with its
        sign and is not transported. Used only when ``redistance_every`` is 1 (the band is
        renewed by every redistancing). A step that could carry the edge farther than the
        band minus :data:`BAND_MARGIN` mesh sizes is taken on the whole mesh.
    """

    params: Parameters
    background: BackgroundMesh
    phi0: CoefficientFunction
    order: int = 2
    redistance_every: int = 1
    extension: str = "closest-point"
    redistance_predictor: bool = False
    band: float | None = BAND
    t: float = 0.0
    solves: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        if self.extension not in EXTENSIONS:
            raise ValueError(f"unknown extension {self.extension!r}; choose one of {EXTENSIONS}")
        if self.band is not None and not (self.band > BAND_MARGIN + 1):
            raise ValueError(f"band must be > {BAND_MARGIN + 1:g} mesh sizes, got {self.band!r}")
        self.nodal = NodalP2(self.background)
        #: Systems and factorisations kept between field solves (:class:`FieldReuse`).
        self.reuse = FieldReuse()
        #: Steps taken on the whole mesh because the edge could have left the band.
        self.unbanded = 0
        #: The band's half-width (a distance) while :math:`\\phi` is clipped to it, else None.
        self.reach: float | None = None
        if self.band is not None and self.redistance_every == 1:
            self.reach = float(self.band) * self.background.h
        phi = self.nodal.interpolate(self.phi0)
        # the closest-point extension needs a distance function: start from one
        self.phi = redistance(
            self.nodal, phi, CutGeometry(self.background, phi, self.order), clip=self.reach
        )
        self.steps = 0
        self._current: tuple[CutGeometry, CutFields, CoefficientFunction] | None = None
        #: The area budget (started at the first recorded state of :meth:`run`).
        self.budget: AreaBudget | None = None
        self._area_before_redistance: float | None = None

    def velocity(self, phi: GridFunction) -> tuple[CutGeometry, CutFields, CoefficientFunction]:
        """Geometry, fields and extended velocity :math:`\\mathbf w[\\phi]`."""
        geometry = CutGeometry(self.background, phi, self.order)
        fields = CutFieldSolver(geometry, self.params, reuse=self.reuse).solve()
        self.solves += 1
        speed = fields.mean_normal_velocity()
        if not math.isfinite(speed):
            raise FloatingPointError(f"non-finite edge speed at t = {self.t:g}")
        if self.extension == "harmonic":
            return geometry, fields, extend_harmonic(fields)
        return geometry, fields, extend_velocity(fields, self.nodal, phi, self.reach)

    @property
    def state(self) -> tuple[CutGeometry, CutFields, CoefficientFunction]:
        """Geometry, fields and extended velocity at the current :math:`\\phi`."""
        if self._current is None:
            self._current = self.velocity(self.phi)
        return self._current

    def attempt(self, dt: float) -> tuple[GridFunction, float]:
        """One Heun step of ``dt`` from the current state, not yet accepted.

        Returns :math:`\\phi^{n+1}` and the error estimate
        :math:`e = \\max |\\phi^* - \\phi^{n+1}|` over the nodes within
        :data:`ERROR_BAND` mesh sizes of the new edge: with :math:`\\phi` a distance, the
        distance between the edges of the predictor (first order in :math:`\\Delta t`: the
        velocity frozen at :math:`t_n`) and of the corrector (second order), the local
        error of the predictor, :math:`O(\\Delta t^2)`.
        """
        _, fields, w0 = self.state
        if self.reach is not None:
            # (an upper bound of |w|: the largest coefficient of u, hierarchical P2)
            speed = float(np.abs(fields.u.vec.FV().NumPy()).max())
            if dt * speed > self.reach - BAND_MARGIN * self.background.h:
                self._unclip()  # (the edge could leave the band: this step on the whole mesh)
                _, _, w0 = self.state
        band = self.reach
        predicted = semi_lagrangian_step(self.nodal, self.phi, w0, w0, dt, band)
        if self.redistance_predictor:
            geometry = CutGeometry(self.background, predicted, self.order)
            predicted = redistance(self.nodal, predicted, geometry, clip=band)
        _, _, w1 = self.velocity(predicted)
        phi = semi_lagrangian_step(self.nodal, self.phi, w0, w1, dt, band)
        band = np.abs(self.nodal.nodal_values(phi)) < ERROR_BAND * self.background.h
        diff = self.nodal.nodal_values(predicted) - self.nodal.nodal_values(phi)
        error = float(np.abs(diff[band]).max()) if band.any() else 0.0
        return phi, error

    def accept(self, phi: GridFunction, dt: float) -> None:
        """Make ``phi`` the state at :math:`t + \\Delta t` (redistanced on schedule)."""
        self.steps += 1
        if self.redistance_every and self.steps % self.redistance_every == 0:
            geometry = CutGeometry(self.background, phi, self.order)
            self._area_before_redistance = geometry.area()  # (booked by the area budget)
            if self.band is not None and self.redistance_every == 1:
                self.reach = float(self.band) * self.background.h
            phi = redistance(self.nodal, phi, geometry, clip=self.reach)
        self.phi = phi
        self.t += dt
        self._current = None

    def _unclip(self) -> None:
        """Extend :math:`\\phi` beyond the band as the distance to its edge (the values in
        the band kept), and drop the velocity of the current state."""
        geometry, _, _ = self.state
        values = self.nodal.nodal_values(self.phi)
        full = self.nodal.nodal_values(redistance(self.nodal, self.phi, geometry))
        keep = np.abs(values) < self.reach
        phi = self.nodal.interpolate(self.phi)  # (a copy)
        self.nodal.set(phi, np.where(keep, values, full))
        self.phi = phi
        self.reach = None
        self._current = None
        self.unbanded += 1

    def step(self, dt: float) -> None:
        """Advance by ``dt`` (Heun around the semi-Lagrangian step, module docstring)."""
        phi, _ = self.attempt(dt)
        self.accept(phi, dt)

    def run(self, t_end: float, dt: float, tol: float | None = None) -> EvolutionResult:
        """Advance to ``t_end``: fixed steps of ``dt``, or adaptive steps from ``dt``.

        Parameters
        ----------
        t_end : float
            Final time (the last step is shortened to land on it).
        dt : float
            The step (fixed), or the first step (adaptive).
        tol : float, optional
            Adaptive stepping: a step is accepted when its error estimate
            (:meth:`attempt`, a distance between edges) is at most ``tol``; the next step
            is :math:`\\Delta t \\min(2, \\max(0.2, 0.9\\sqrt{tol/e}))` (the estimate is
            :math:`O(\\Delta t^2)`), after a rejection at most the rejected one. Each
            attempt costs two field solves.
        """
        if not (dt > 0 and math.isfinite(dt)):
            raise ValueError(f"dt must be a finite number > 0, got {dt!r}")
        if tol is not None and not (tol > 0 and math.isfinite(tol)):
            raise ValueError(f"tol must be a finite number > 0, got {tol!r}")
        rejected = 0
        start = time.perf_counter()
        solves0 = self.solves
        W = self.background.width
        ts: list[float] = []
        L0: list[float] = []
        L1: list[float] = []
        areas: list[float] = []
        lengths: list[float] = []
        pieces: list[tuple[int, int]] = []
        events: list[TopologyEvent] = []
        shapes: list[TissueShape] = []
        budget_rows: list[dict[str, float]] = []
        status, message = 0, f"reached t_end = {t_end:g}"

        def record() -> None:
            g, fields, _ = self.state
            ts.append(self.t)
            areas.append(g.area())
            budget_rows.append(self._advance_budget(areas[-1], fields))
            lengths.append(g.edge_length())
            L0.append(areas[-1] / W)
            L1.append(g.edge_mode(1))
            top = count_pieces(g)
            pieces.append((top.tissue_pieces, top.edge_pieces))
            shapes.append(tissue_shape(g))
            if len(shapes) == 2:
                events.extend(find_events(shapes[0], shapes[1], ts[-2], ts[-1]))
                del shapes[0]

        try:
            record()
            while self.t < t_end - 1e-12 * max(1.0, abs(t_end)):
                step = min(dt, t_end - self.t)
                phi, error = self.attempt(step)
                if tol is None:
                    self.accept(phi, step)
                    record()
                    continue
                factor = 2.0 if error == 0 else min(2.0, max(0.2, 0.9 * math.sqrt(tol / error)))
                if error <= tol:
                    self.accept(phi, step)
                    record()
                    dt = step * factor
                else:
                    rejected += 1
                    dt = step * min(factor, 1.0)
        except OutsideBackgroundError as exc:
            status, message = 1, f"stopped at t = {self.t:g}: {exc}"
        except FloatingPointError as exc:
            status, message = -1, str(exc)
        return EvolutionResult(
            np.array(ts),
            np.array(L0),
            np.array(L1),
            np.array(areas),
            np.array(lengths),
            np.array([p[0] for p in pieces], dtype=int),
            np.array([p[1] for p in pieces], dtype=int),
            status,
            message,
            self.solves - solves0,
            time.perf_counter() - start,
            rejected,
            *(np.array([r[k] for r in budget_rows]) for k in AREA_DIAGNOSTICS),
            events=tuple(events),
        )

    def _advance_budget(self, area: float, fields: CutFields) -> dict[str, float]:
        """Take the current (recorded) state into the area budget; its row."""
        Q = fields.geometry.integrate(fields.normal_velocity, "edge")
        if self.budget is None:
            self.budget = AreaBudget.started(self.t, area, Q, points=2)  # (Heun: order 2)
        elif self.t > self.budget.history[-1][0]:
            self.budget.advance(self.t, Q)
            if self._area_before_redistance is not None:
                self.budget.mesh_changed(
                    "redistancing", self._area_before_redistance, area, Q, topology=False
                )
        self._area_before_redistance = None
        return self.budget.row(area)
