"""The spatially discrete free-boundary problem on one reference mesh.

:class:`Discretisation` ties a mesh to its :class:`~monolayer.freeboundary.equations.FieldSolver`
and :class:`~monolayer.freeboundary.motion.ALEMotion` and exposes the edge ODE

.. math::

    \\dot{\\mathbf d} = F(\\mathbf d) = \\Pi_{\\text{edge}}\\big[(\\mathbf u\\cdot\\mathbf n)
    \\mathbf n\\big],

where :math:`\\mathbf u` solves the force balance on the domain whose edge is displaced by
:math:`\\mathbf d` (polarity first, then velocity) and :math:`\\Pi_{\\text{edge}}` is the
interpolation into the trace of the displacement space.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any

import numpy as np
from numpy.typing import NDArray

from monolayer.freeboundary.curves import BoundaryCurve
from monolayer.freeboundary.edge import EdgeCurve
from monolayer.freeboundary.equations import FieldSolver
from monolayer.freeboundary.layout import STRIP_LAYOUT, BoundaryLayout
from monolayer.freeboundary.mesh import LAST_MESHER, MeshSpec, build_mesh
from monolayer.freeboundary.motion import ALEMotion
from monolayer.freeboundary.stepping import StageFailure
from monolayer.freeboundary.topology import StripBoundary, hole_mirrors
from monolayer.parameters import Parameters

__all__ = ["Discretisation", "InvalidMeshError", "TANGENTIAL_MOTIONS"]

#: Tangential motions of the edge nodes; the first is the default.
TANGENTIAL_MOTIONS = ("lagrangian", "vertical", "normal")


class InvalidMeshError(StageFailure):
    """The displaced mesh has inverted (or degenerate) elements."""


class Discretisation:
    """Fields, ALE motion and the edge ODE right-hand side on one reference mesh.

    Parameters
    ----------
    edge : EdgeCurve
        Edge of the reference domain (the state ``d = 0``).
    params : Parameters
        Dimensionless groups.
    spec : MeshSpec
        Mesh sizes and element order.
    tangential : {"lagrangian", "vertical", "normal"}
        Tangential motion of the edge nodes: ``"lagrangian"`` (default) with :math:`u`;
        ``"vertical"`` moves them vertically where the edge is a moderate graph (node spacing
        kept) and normally where it is steep; ``"normal"`` with :math:`(u\\cdot n)n`.
    linear_solver : str
        Sparse direct solver of the field systems
        (:data:`~monolayer.freeboundary.equations.LINEAR_SOLVERS`).
    holes, islands, pieces : sequences of curves
        The further free edges of a strip domain after changes of topology.
    polygon_first : bool
        Try netgen's polygon mesher before OCC (:func:`~monolayer.freeboundary.mesh.build_mesh`).
    """

    def __init__(
        self,
        edge: EdgeCurve,
        params: Parameters,
        spec: MeshSpec,
        tangential: str = "lagrangian",
        linear_solver: str = "auto",
        holes: Sequence[BoundaryCurve] = (),
        islands: Sequence[BoundaryCurve] = (),
        pieces: Sequence[EdgeCurve] = (),
        polygon_first: bool = False,
    ) -> None:
        t0 = time.perf_counter()
        # (a StripBoundary also for one piece of a sheet split at its midline: its ends)
        shaped = bool(holes) or bool(islands) or bool(pieces) or not edge.spans
        self.edge0 = (
            StripBoundary(edge, tuple(holes), tuple(islands), tuple(pieces)) if shaped else edge
        )
        self.holes0 = self.edge0.holes if shaped else ()  # (clockwise)
        self.islands0 = self.edge0.islands if shaped else ()  # (counterclockwise)
        self.pieces0 = self.edge0.pieces if shaped else ()  # (the sheet split at y = 0)
        self.params = params
        self.spec = spec
        self.width = edge.width
        self.hole_names = tuple(f"hole{i + 1}" for i in range(len(self.holes0)))
        self.island_names = tuple(f"island{i + 1}" for i in range(len(self.islands0)))
        self.piece_names = tuple(f"piece{i + 1}" for i in range(len(self.pieces0)))
        free = ("edge", *self.piece_names, *self.hole_names, *self.island_names)
        self.layout = BoundaryLayout(free=free) if shaped else STRIP_LAYOUT
        first = self.edge0.edge if shaped else edge
        self.mesh = (
            build_mesh(
                first,
                spec,
                self.holes0,
                self.islands0,
                pieces=self.pieces0,
                polygon_first=polygon_first,
            )
            if shaped
            else build_mesh(edge, spec, polygon_first=polygon_first)
        )
        #: ``"occ"`` or ``"polygon"``: the mesher that made the mesh (mesh.LAST_MESHER)
        self.mesher = LAST_MESHER["name"]
        t1 = time.perf_counter()
        self.motion = ALEMotion(self.mesh, spec.order, self.layout)
        self.fields = FieldSolver(
            self.mesh, params, spec.order, inverse=linear_solver, layout=self.layout
        )
        self.tangential = tangential
        n = self.fields.normal
        u = self.fields.u
        self._un = u * n
        import ngsolve as ngs

        t = ngs.CoefficientFunction((-n[1], n[0]))
        if tangential == "lagrangian":
            self._velocity = u
        else:
            # V = (u.n)(n + w (n_x/n_y) t): the normal speed is always u.n (kinematic
            # condition); the tangential part is free. w = 1 moves the node vertically
            # (x fixed, so a graph keeps its node spacing and the corner nodes slide along
            # the mirrors); w = 0 is pure normal motion.
            if tangential == "vertical":
                # vertical where the edge is a moderate graph (n_y > 0.7), blending to
                # normal motion where it is steep (n_y < 0.3) or overhangs
                ny = n[1]
                w = ngs.IfPos(ny - 0.7, 1.0, ngs.IfPos(ny - 0.3, (ny - 0.3) / 0.4, 0.0))
            else:
                # normal motion, vertical only next to the mirrors
                delta = 2.0 * spec.h_edge
                w = ngs.exp(-((ngs.x / delta) ** 2)) + ngs.exp(
                    -(((self.width - ngs.x) / delta) ** 2)
                )
            gamma = ngs.IfPos(n[1] - 0.1, w * n[0] / n[1], 0.0)
            self._velocity = self._un * (n + gamma * t)
        self.timings = {"mesh": t1 - t0, "motion": time.perf_counter() - t1, "evaluations": 0}
        self.capillary_dt = 0.0
        self._current: NDArray[np.float64] | None = None
        self._moves = 0  # mesh positions set so far (the cached edge curve's key)
        self._solved = -1  # the mesh position of the last field solve
        self._curve: tuple[int, Any] | None = None

    @property
    def size(self) -> int:
        return self.motion.size

    @property
    def n_nodes(self) -> int:
        return self.mesh.nv

    def set_state(self, y: NDArray[np.float64], check: bool = True) -> None:
        """Move the mesh to state ``y``; raise :class:`InvalidMeshError` if it tangles."""
        t0 = time.perf_counter()
        self.motion.set_state(y)
        self._moves += 1  # (the cached edge curve is stale)
        self.timings["motion"] += time.perf_counter() - t0
        if check:
            q = self.motion.quality()
            if not (np.all(np.isfinite(q)) and q.min() > 0.0):
                self._current = None
                raise InvalidMeshError("displaced mesh has inverted elements")
        self._current = np.array(y, copy=True)

    @contextmanager
    def displaced(self, y: NDArray[np.float64]) -> Iterator[None]:
        """The mesh at state ``y`` for the block (nothing solved there), then back exactly
        as it was: its deformation, cached edge curve and solved fields stay valid."""
        m = self.motion
        saved = m.d.vec.FV().NumPy().copy()
        kept = (m.state, self._moves, self._solved, self._curve, self._current)
        try:
            self.set_state(y, check=False)
            yield
        finally:
            m.d.vec.FV().NumPy()[:] = saved
            self.mesh.SetDeformation(m.d)
            m.state, self._moves, self._solved, self._curve, self._current = kept

    def begin_step(self) -> None:
        """A step attempt starts: the field solver factorises at its next solve."""
        self.fields.refresh()

    def solve(self) -> None:
        """Polarity and velocity on the current geometry."""
        self.fields.solve(self.capillary_dt)

    def rhs(
        self,
        y: NDArray[np.float64],
        capillary_dt: float = 0.0,
        shift: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """:math:`F(y)`: edge displacement rate at state ``y``.

        ``capillary_dt = tau > 0`` takes the edge tension at :math:`x + \\tau u`
        (semi-implicit; used by the ``si-euler`` and ``sbdf`` steppers), ``shift = z`` (an
        edge displacement, like ``y``) at :math:`x + z + \\tau u`. At the state of the last
        solve the polarity is not solved again (with a direct linear solver).
        """
        same = self._solved == self._moves and self._current is not None
        same = same and np.array_equal(y, self._current)
        if not same:
            self.set_state(y)
        full = None
        if shift is not None:
            full = np.zeros(self.motion.ndof)
            full[self.motion.state_index] = shift
        # (with CG the kept p is the previous solve's, not reproducible from a checkpoint)
        self.fields.solve(capillary_dt, shift=full, polarity=not same or self.fields.reuse)
        self._solved = self._moves
        t0 = time.perf_counter()
        rate = self.motion.edge_rate(self._velocity)
        self.timings["motion"] += time.perf_counter() - t0
        self.timings["evaluations"] += 1
        if not np.all(np.isfinite(rate)):
            raise FloatingPointError("non-finite edge velocity")
        return rate

    # --- observations at the current state -------------------------------------------------
    def edge_points(self) -> NDArray[np.float64]:
        """Ordered edge points (vertices and midpoints) of the current domain."""
        return self.motion.edge_points()

    def edge_curve(self) -> EdgeCurve | StripBoundary:  # type: ignore[override]
        """The current edge, with the holes' and islands' edges when there are any.

        Sampled once per mesh position (the step check, the diagnostics, the records and the
        contact check of an accepted step all ask for it)."""
        cached = self._curve
        if cached is None or cached[0] != self._moves:
            cached = (self._moves, self._sample_edges())
            self._curve = cached
        return cached[1]

    def _sample_edges(self) -> EdgeCurve | StripBoundary:
        edge0 = self.edge0
        if not isinstance(edge0, StripBoundary):
            return EdgeCurve(self.edge_points(), self.width)
        edge = EdgeCurve(self.edge_points(), self.width, edge0.edge.ends)
        pieces = tuple(
            EdgeCurve(self.motion.edge_points(name), self.width, piece.ends)
            for name, piece in zip(self.piece_names, edge0.pieces, strict=True)
        )
        holes = []
        for name in self.hole_names:
            pts = self.motion.edge_points(name)
            holes.append(BoundaryCurve(pts, hole_mirrors(pts, self.width)))
        islands = tuple(BoundaryCurve(self.motion.edge_points(n), None) for n in self.island_names)
        return StripBoundary(edge, tuple(holes), islands, pieces)

    def turn_points(self) -> list[NDArray[np.float64]]:
        """Points of every free edge (a closed one with its first point repeated)."""
        curve = self.edge_curve()
        if isinstance(curve, EdgeCurve):
            return [curve.points]
        loops = [h.loop() if h.closed else h.points for h in (*curve.holes, *curve.islands)]
        return [*(e.points for e in curve.sheets), *loops]

    def normal_speed(self, rate: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """:math:`u\\cdot n` at the ordered edge points: of the solved fields, or the normal
        component of a state ``rate`` (an interpolated one, at an output time between steps)."""
        if rate is not None:
            return self.motion.normal_rate(rate)
        return self.motion.edge_values(self._un)

    def area(self) -> float:
        import ngsolve as ngs

        return float(ngs.Integrate(ngs.CoefficientFunction(1.0), self.mesh))

    def edge_flux(self) -> float:
        """:math:`Q = \\oint_\\Gamma u\\cdot n\\,ds` over the free edges of the solved
        fields on the current mesh: the rate of change of the area (the mirror lines carry
        no flux, :math:`u\\cdot n = 0` there)."""
        import ngsolve as ngs

        free = self.mesh.Boundaries(self.layout.free_names)
        return float(ngs.Integrate(self._un * ngs.ds(definedon=free), self.mesh))

    def perimeter(self) -> float:
        """Length of the free edges of the current domain."""
        import ngsolve as ngs

        free = self.mesh.Boundaries(self.layout.free_names)
        return float(
            ngs.Integrate(ngs.CoefficientFunction(1.0) * ngs.ds(definedon=free), self.mesh)
        )

    def area_at(self, y: NDArray[np.float64]) -> float:
        """The area of the domain at state ``y`` (the mesh is left as it was)."""
        if self._current is not None and np.array_equal(y, self._current):
            return self.area()
        with self.displaced(y):
            return self.area()

    def min_quality(self) -> float:
        return float(self.motion.quality().min())

    def edge_spacing(self) -> tuple[float, float]:
        """Smallest and largest edge segment (vertex-to-vertex) length."""
        seg = []
        for name in self.layout.free:
            v = self.motion.edge_points(name)[::2]
            if name != "edge" and len(self.motion.edge_points(name)) % 2 == 0:
                v = np.vstack([v, v[:1]])  # a closed hole
            seg.append(np.linalg.norm(np.diff(v, axis=0), axis=1))
        s = np.concatenate(seg)
        return float(s.min()), float(s.max())
