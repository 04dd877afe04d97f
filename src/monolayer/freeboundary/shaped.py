"""Discs and rings in the free-boundary solver: meshes, conditions, edges and diagnostics.

The equations are those of the strip (:mod:`~monolayer.freeboundary.equations`): on every
free edge, outer or a hole's, :math:`p = n` with the domain's outward normal (it points
into the hole on a hole's edge) and :math:`\\sigma n = -\\mathrm{Ca}\\,\\kappa n`; on the
mirror lines of the symmetry wedge :math:`0 \\le \\theta \\le \\pi/m` the normal components of
:math:`p`, :math:`u` and of the mesh displacement vanish
(:class:`~monolayer.freeboundary.layout.BoundaryLayout`). The edge moves with
:math:`\\dot x_s = u` (Lagrangian edge nodes), as the strip's default.

The boundary names of a mesh: ``edge`` (outer free edge), ``hole`` (a ring's inner free
edge), ``bottom`` (the mirror line :math:`\\theta = 0`, and :math:`\\theta = \\pi` for
``m = 1``), ``left`` (:math:`\\theta = \\pi/2` for ``m = 2``), ``mirror``
(:math:`\\theta = \\pi/m` for ``m >= 3``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from monolayer.freeboundary.area_budget import AREA_DIAGNOSTICS
from monolayer.freeboundary.curves import (
    Boundary,
    BoundaryCurve,
    mean_radius,
    polar_modes,
)
from monolayer.freeboundary.discretisation import Discretisation
from monolayer.freeboundary.equations import FieldSolver
from monolayer.freeboundary.geometry import Disc, GeometryError, Ring
from monolayer.freeboundary.inputs import estimated_elements
from monolayer.freeboundary.layout import BoundaryLayout
from monolayer.freeboundary.mesh import MeshSpec, _native_stdout_captured, occ_points, occ_spline
from monolayer.freeboundary.motion import ALEMotion
from monolayer.freeboundary.remeshing import EdgeProblem
from monolayer.parameters import Parameters

__all__ = [
    "SHAPED_DIAGNOSTICS",
    "unresolved",
    "ShapedDiscretisation",
    "boundary_problem",
    "build_shaped_mesh",
    "check_shaped_input",
    "initial_boundary",
    "layout_of",
    "shaped_diagnostics",
]

Round = Disc | Ring

#: Diagnostics of disc and ring runs, with their descriptions.
SHAPED_DIAGNOSTICS = {
    "dt": "accepted step size",
    "R_mean": "angular mean radius of the outer edge (NaN if not star-shaped)",
    "R_in_mean": "angular mean radius of the hole's edge (NaN without a hole)",
    "area": "area of the whole monolayer (all wedges)",
    "R1": "amplitude of mode m of the outer edge, a_m (whole disc: mode 1, |c_1|)",
    "R2": "amplitude of mode 2m of the outer edge (whole disc: mode 2)",
    "R3": "amplitude of mode 3m of the outer edge (whole disc: mode 3)",
    "speed_min": "smallest edge normal speed u.n",
    "speed_max": "largest edge normal speed u.n",
    "min_quality": "smallest element shape quality (1 equilateral, <= 0 inverted)",
    "n_nodes": "mesh vertices",
    "remeshes": "remeshes so far",
    **AREA_DIAGNOSTICS,
}

#: Points of an initial edge per element length h_edge (the mesher resamples finer curves).
_POINTS_PER_H = 2.0


def layout_of(geometry: Round) -> BoundaryLayout:
    """The boundary conditions of a disc's or ring's mesh by boundary name."""
    free = ("edge", "hole") if isinstance(geometry, Ring) else ("edge",)
    m = geometry.m
    if m is None:
        return BoundaryLayout(free=free, mirror_x=(), mirror_y=(), polar=True)
    if m == 1:
        return BoundaryLayout(free=free, mirror_x=(), mirror_y=("bottom",), polar=True)
    if m == 2:
        return BoundaryLayout(free=free, mirror_x=("left",), mirror_y=("bottom",), polar=True)
    phi = math.pi / m
    return BoundaryLayout(
        free=free,
        mirror_x=(),
        mirror_y=("bottom",),
        oblique=(("mirror", (-math.sin(phi), math.cos(phi))),),
        polar=True,
    )


def check_shaped_input(
    geometry: Round,
    params: Parameters,
    perturbation,  # noqa: ANN001 - delta R(theta)
    spec: MeshSpec,
    max_elements: float,
) -> None:
    """Refuse a disc or ring that cannot be run, before any meshing."""
    theta = np.linspace(0.0, geometry.sector, 2001)
    dr = perturbation(theta)
    size = float(np.max(np.abs(dr)))
    if isinstance(geometry, Disc):
        room, what = geometry.R0, f"R0 = {geometry.R0:g}"
    else:
        room, what = (
            geometry.R_out - geometry.R_in,
            f"R_out - R_in = {geometry.R_out - geometry.R_in:g}",
        )
    if size >= 0.5 * room:
        raise GeometryError(
            f"the initial perturbation (largest |delta R| = {size:.3g}) is too large for the "
            f"{geometry.kind}: it must stay below half of {what}"
        )
    if params.beta == 0 and (geometry.m is None or geometry.m == 1):
        raise GeometryError(
            "beta = 0 (no friction) leaves a free island's rigid translation undetermined: "
            "the force balance on a disc or ring without friction needs the mirror lines of "
            "m >= 2 to hold it; use m >= 2 or beta > 0"
        )
    R_out = geometry.R0 if isinstance(geometry, Disc) else geometry.R_out
    if spec.h_edge > 0.5 * min(room, R_out * geometry.sector):
        raise GeometryError(
            f"h_edge = {spec.h_edge:g} does not resolve the {geometry.kind} ({what}): it must "
            f"be <= {0.5 * min(room, R_out * geometry.sector):.4g}"
        )
    area = (
        0.5 * geometry.sector * (R_out**2 - (geometry.R_in**2 if isinstance(geometry, Ring) else 0))
    )
    length = geometry.sector * (R_out + (geometry.R_in if isinstance(geometry, Ring) else 0.0))
    n = estimated_elements(area, 1.0, length, spec)
    if n > max_elements:
        raise GeometryError(
            f"the mesh would have about {n:.2g} triangles (h_edge = {spec.h_edge:g}, "
            f"h_bulk = {spec.h_bulk:g}), more than max_elements = {max_elements:.3g}; "
            "coarsen the mesh, use a symmetry m, or raise [mesh] max_elements"
        )


def initial_boundary(geometry: Round, perturbation, spec: MeshSpec) -> Boundary:  # noqa: ANN001
    """The initial free edges: :math:`R_0 + \\delta R(\\theta)` outside, a circular hole."""
    mirrors = geometry.mirror_angles
    R_out = geometry.R0 if isinstance(geometry, Disc) else geometry.R_out

    def count(R: float) -> int:
        return max(33, int(math.ceil(_POINTS_PER_H * R * geometry.sector / spec.h_edge)) + 1)

    curves = {
        "edge": BoundaryCurve.polar(lambda th: R_out + perturbation(th), mirrors, count(R_out))
    }
    if isinstance(geometry, Ring):
        R_in = geometry.R_in
        curves["hole"] = BoundaryCurve.polar(lambda th: R_in + 0 * th, mirrors, count(R_in))
    return Boundary(curves)


def build_shaped_mesh(boundary: Boundary, geometry: Round, spec: MeshSpec):  # noqa: ANN201
    """Mesh the disc wedge (or the ring's) bounded by ``boundary``; a curved NGSolve mesh.

    The free edges are OCC splines through their points (resampled to ``h_edge/2`` when
    coarser), the mirror lines straight segments; element size ``h_edge`` on the free
    edges, graded to the bulk size.
    """
    import ngsolve as ngs
    from netgen.occ import Face, OCCGeometry, Segment, Wire, gp_Pnt

    curves = {}
    for name, c in boundary.items():
        if np.max(c.segments()) > spec.h_edge:
            c = c.resampled(spacing=0.5 * spec.h_edge)
        curves[name] = c
    outer = curves["edge"]
    hole = curves.get("hole")
    outer_spline = occ_spline(outer)
    hole_spline = occ_spline(hole, reverse=True) if hole is not None else None
    if outer.closed:
        face = Face(Wire([outer_spline]))
        if hole_spline is not None:
            face = face - Face(Wire([hole_spline]))
    else:
        o0, o1 = occ_points(outer.points[[0, -1]])
        if hole is None:
            origin = gp_Pnt(0.0, 0.0, 0.0)
            if geometry.m == 1:
                pieces = [outer_spline, Segment(o1, o0)]
            else:
                pieces = [Segment(origin, o0), outer_spline, Segment(o1, origin)]
        else:
            h0, h1 = occ_points(hole.points[[0, -1]])
            pieces = [Segment(h0, o0), outer_spline, Segment(o1, h1), hole_spline]
        face = Face(Wire(pieces))
    _name_edges(face, curves, geometry, spec)
    geo = OCCGeometry(face, dim=2)
    R = float(np.max(outer.radius))
    with _native_stdout_captured() as said:
        ngmesh = geo.GenerateMesh(maxh=spec.bulk_size(max(1.0, 0.25 * R)), grading=spec.grading)
    mesh = ngs.Mesh(ngmesh)
    # the curved mesh against the area the splines bound: a straight mesh falls short of it
    # by the chords' segments, about (h/R)^2/6 of a disc of radius R (1.2e-3 at R = 0.6,
    # h_edge = 0.05), which would fail a small disc that netgen meshed whole
    mesh.Curve(int(spec.order))
    area = float(ngs.Integrate(ngs.CoefficientFunction(1.0), mesh)) if mesh.ne else 0.0
    expected = _spline_swept_area(outer_spline, outer) - (
        _spline_swept_area(hole_spline, hole) if hole is not None else 0.0
    )
    if not (mesh.ne and abs(area - expected) <= 1e-3 * expected):
        told = " ".join(line.strip() for line in said() if line.strip())
        raise RuntimeError(
            f"netgen did not mesh the whole {geometry.kind} ({mesh.ne} elements, area "
            f"{area:.6g} of {expected:.6g})" + (f"; netgen: {told[:200]}" if told else "")
        )
    layout = layout_of(geometry)
    wanted = set(layout.free) | set(layout.mirror_x) | set(layout.mirror_y)
    wanted |= {name for name, _ in layout.oblique}
    if set(mesh.GetBoundaries()) != wanted:
        raise RuntimeError(f"meshing lost boundary names: {sorted(set(mesh.GetBoundaries()))}")
    # NGSolve's boundary normal follows the orientation of the segments: it must be the
    # domain's outward normal (p = n), away from the centre on the outer edge and towards
    # it on a hole's edge
    n = ngs.specialcf.normal(2)
    for name, sign in (("edge", 1.0), ("hole", -1.0)):
        if name in curves:
            flux = ngs.Integrate((n[0] * ngs.x + n[1] * ngs.y) * ngs.ds(name), mesh)
            if not sign * flux > 0:
                raise RuntimeError(f"the mesh's normal on {name!r} points into the domain")
    return mesh


def _spline_swept_area(spline, curve: BoundaryCurve) -> float:  # noqa: ANN001 - an OCC edge
    """The area the OCC ``spline`` through ``curve``'s points sweeps about the origin
    (:meth:`BoundaryCurve.swept_area` of a polyline 16 times finer than the points)."""
    a, b = spline.parameter_interval
    n = 16 * len(curve.points) + 64
    u = np.linspace(a, b, n, endpoint=not curve.closed)
    q = np.array([[v.x, v.y] for v in map(spline.Value, u)])
    if np.linalg.norm(q[0] - curve.points[0]) > np.linalg.norm(q[-1] - curve.points[0]):
        q = q[::-1]  # (a spline made reversed: the curve's own direction)
    return BoundaryCurve(q, curve.mirrors).swept_area()


def _name_edges(face, curves: Mapping[str, BoundaryCurve], geometry: Round, spec: MeshSpec) -> None:  # noqa: ANN001
    """Name the face's edges by position: mirror lines by their angle, free edges by the
    curve they are nearest to (names given before building the face are lost)."""
    R = max(float(np.max(c.radius)) for c in curves.values())
    tol = 1e-7 * max(1.0, R)
    lines = []
    if geometry.m is not None:
        names = {1: ("bottom", "bottom"), 2: ("bottom", "left")}.get(
            geometry.m, ("bottom", "mirror")
        )
        for angle, name in zip(geometry.mirror_angles, names, strict=True):  # type: ignore[arg-type]
            lines.append((np.array([-math.sin(angle), math.cos(angle)]), name))
    for e in face.edges:
        ends = [np.array([p.x, p.y]) for p in (e.start, e.end, e.center)]
        for normal, name in lines:
            if all(abs(float(p @ normal)) < tol for p in ends):
                e.name = name
                break
        else:
            on = ends[:2]  # (the centre of mass of a curved edge is off the curve)
            nearest = min(
                curves,
                key=lambda k: sum(
                    float(np.min(np.linalg.norm(curves[k].points - p, axis=1))) for p in on
                ),
            )
            e.name = nearest
            e.maxh = spec.h_edge


class ShapedDiscretisation(Discretisation):
    """Fields, ALE motion and the edge ODE on the mesh of a disc or ring.

    As :class:`~monolayer.freeboundary.discretisation.Discretisation`; the state is the
    displacement of every free edge, :meth:`edge_curve` a :class:`Boundary`.
    """

    def __init__(  # noqa: PLR0913
        self,
        boundary: Boundary,
        geometry: Round,
        params: Parameters,
        spec: MeshSpec,
        tangential: str = "lagrangian",
        linear_solver: str = "auto",
    ) -> None:
        if tangential != "lagrangian":
            raise ValueError(
                f"tangential = {tangential!r} is defined for the strip only; discs and rings "
                "move their edge nodes with u (lagrangian)"
            )
        t0 = time.perf_counter()
        self.geometry = geometry
        self.layout = layout_of(geometry)
        self.edge0 = boundary
        self.params = params
        self.spec = spec
        self.width = float("nan")
        self.mesh = build_shaped_mesh(boundary, geometry, spec)
        t1 = time.perf_counter()
        self.motion = ALEMotion(self.mesh, spec.order, self.layout)
        self.fields = FieldSolver(
            self.mesh, params, spec.order, inverse=linear_solver, layout=self.layout
        )
        self.tangential = tangential
        self._un = self.fields.u * self.fields.normal
        self._velocity = self.fields.u
        self.timings = {"mesh": t1 - t0, "motion": time.perf_counter() - t1, "evaluations": 0}
        self.capillary_dt = 0.0
        self._current = None
        self._moves = 0  # mesh positions set so far (the cached edge curve's key)
        self._solved = -1  # the mesh position of the last field solve
        self._curve: tuple[int, Any] | None = None

    def _sample_edges(self) -> Boundary:  # type: ignore[override]
        mirrors = self.geometry.mirror_angles
        return Boundary(
            {
                name: BoundaryCurve(self.motion.edge_points(name), mirrors)
                for name in self.layout.free
            }
        )

    def edge_points(self) -> NDArray[np.float64]:
        """All free edges' points (vertices and midpoints), packed as :class:`Boundary`."""
        return self.edge_curve().points

    def normal_speed(self, rate: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """:math:`u\\cdot n` on every free edge: of the solved fields, or of a state ``rate``."""
        if rate is not None:
            return np.concatenate(
                [self.motion.normal_rate(rate, name) for name in self.layout.free]
            )
        return np.concatenate(
            [self.motion.edge_values(self._un, name) for name in self.layout.free]
        )

    def edge_spacing(self) -> tuple[float, float]:
        seg = np.concatenate([_vertex_segments(c) for c in self.edge_curve().values()])
        return float(seg.min()), float(seg.max())

    def turn_points(self) -> list[NDArray[np.float64]]:
        """The free edges' points, each closed curve with its first point repeated."""
        return [c.loop() for c in self.edge_curve().values()]


def _vertex_segments(curve: BoundaryCurve) -> NDArray[np.float64]:
    """Vertex-to-vertex segment lengths of a P2 edge sample (vertices at even positions)."""
    v = curve.points[::2]
    if curve.closed:
        v = np.vstack([v, v[:1]])
    return np.linalg.norm(np.diff(v, axis=0), axis=1)


def boundary_problem(boundary: Boundary) -> str | None:
    """Diagnosis of free edges the solver cannot continue with, or ``None``."""
    for name, c in boundary.items():
        what = "the outer edge" if name == "edge" else "the hole's edge"
        if not c.in_wedge():
            return EdgeProblem(f"{what} crossed a mirror line", "mirror")
        if c.self_intersects():
            return EdgeProblem(f"{what} intersects itself (fingers or a sulcus touching)", "self")
    if "hole" in boundary:
        inner, outer = boundary["hole"], boundary["edge"]
        if np.max(inner.radius) >= np.min(outer.radius) and _crossing(outer.loop(), inner.loop()):
            return "the hole's edge touched the outer edge"
        if inner.swept_area() <= 0:
            return "the hole closed"
    return None


def unresolved(boundary: Boundary, h_edge: float, sector: float) -> str | None:
    """Why a disc or ring has become too small for its mesh, or ``None``.

    A free edge (the outer edge, a ring's hole) whose radius of the equal-area circle falls
    below ``h_edge``, or a ring whose width ``R_out - R_in`` does: below it the edge has a
    handful of elements and the radius leaves the radial theory by more than 1e-3 (measured:
    the retracting disc with tension, Lambda = 4, beta = 0.5, alpha = -1, Ca = 0.05,
    h_edge = 0.05, follows ``radial.radius`` to 1.2e-3 down to R = 0.041). ``sector`` is
    the angle of the meshed wedge (``2 pi`` for the whole shape).
    """

    def radius(c: BoundaryCurve) -> float:  # of the equal-area circle (any shape)
        return math.sqrt(2.0 * abs(c.swept_area()) / sector)

    R_out = radius(boundary["edge"])
    if R_out < h_edge:
        return (
            f"the outer edge's radius {R_out:.3g} is below h_edge = {h_edge:g}: too small to "
            "resolve (refine [mesh] h_edge to follow it further)"
        )
    if "hole" in boundary:
        R_in = radius(boundary["hole"])
        if R_in < h_edge:
            return (
                f"the hole's radius {R_in:.3g} is below h_edge = {h_edge:g}: too small to "
                "resolve (it is about to close: a change of topology this engine does not "
                "follow; refine [mesh] h_edge to follow it further)"
            )
        if R_out - R_in < h_edge:
            return (
                f"the ring's width {R_out - R_in:.3g} is below h_edge = {h_edge:g}: too thin "
                "to resolve (refine [mesh] h_edge to follow it further)"
            )
    return None


def _crossing(a: NDArray[np.float64], b: NDArray[np.float64]) -> bool:
    """Whether a segment of polyline ``a`` crosses one of polyline ``b``."""
    from monolayer.freeboundary.edge import _cross

    p, q = a[:-1], a[1:]
    for i in range(len(b) - 1):
        c, d = b[i], b[i + 1]
        d1 = _cross(q - p, c - p)
        d2 = _cross(q - p, d - p)
        d3 = _cross(d - c, p - c)
        d4 = _cross(d - c, q - c)
        if np.any((d1 * d2 < 0) & (d3 * d4 < 0)):
            return True
    return False


def shaped_diagnostics(
    disc: ShapedDiscretisation, remeshes: int, rate: NDArray[np.float64] | None = None
) -> dict[str, float]:
    """The :data:`SHAPED_DIAGNOSTICS` (but ``dt``) of the current (solved) state, or of the
    current geometry with the edge rate ``rate`` (an interpolated output)."""
    geometry = disc.geometry
    boundary = disc.edge_curve()
    outer = boundary["edge"]
    base = geometry.m or 1
    un = disc.normal_speed(rate)
    return {
        "R_mean": mean_radius(outer),
        "R_in_mean": mean_radius(boundary["hole"]) if "hole" in boundary else float("nan"),
        "area": disc.area() * geometry.copies,
        "R1": polar_modes(outer, base),
        "R2": polar_modes(outer, 2 * base),
        "R3": polar_modes(outer, 3 * base),
        "speed_min": float(np.min(un)),
        "speed_max": float(np.max(un)),
        "min_quality": disc.min_quality(),
        "n_nodes": float(disc.n_nodes),
        "remeshes": float(remeshes),
    }


def shaped_error_scale(points: NDArray[np.float64]) -> float:
    """Length scale of the local error test: the largest radius, at least 1."""
    return max(1.0, float(np.nanmax(np.hypot(points[:, 0], points[:, 1]))))
