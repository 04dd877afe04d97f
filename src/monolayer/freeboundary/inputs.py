"""The inputs of a :class:`~monolayer.freeboundary.Simulation`: argument checks, initial edge.

Every argument is checked before any mesh is built: a wrong type is a ``TypeError``, a value
out of range a ``ValueError`` naming the argument.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from monolayer.freeboundary.discretisation import TANGENTIAL_MOTIONS
from monolayer.freeboundary.edge import EdgeCurve
from monolayer.freeboundary.equations import LINEAR_SOLVERS
from monolayer.freeboundary.mesh import MeshSpec
from monolayer.freeboundary.stepping import ERROR_NORMS
from monolayer.parameters import Parameters

__all__ = [
    "check_arguments",
    "check_resolution",
    "estimated_elements",
    "initial_edge",
    "require_real",
    "require_count",
    "require_choice",
    "MAX_ELEMENTS",
]

#: Default limit of the estimated triangle count of a mesh (``[mesh] max_elements``). A P2
#: run of 2e6 triangles has about 1.6e7 unknowns: minutes per step and tens of GB here.
MAX_ELEMENTS = 2_000_000


def require_real(name: str, value: Any, *, low: float | None = 0.0, optional: bool = False) -> None:
    """Refuse a value that is not a finite real number ``> low`` (``None`` if optional)."""
    if value is None and optional:
        return
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a finite number, got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    if low is not None and not value > low:
        raise ValueError(f"{name} must be > {low:g}, got {value!r}")


def require_count(name: str, value: Any, *, low: int = 1, optional: bool = False) -> None:
    if value is None and optional:
        return
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {value!r}")
    if value < low:
        raise ValueError(f"{name} must be >= {low}, got {value!r}")


def require_choice(name: str, value: Any, choices: Sequence[str]) -> None:
    if value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(choices)}, got {value!r}")


def check_arguments(
    *,
    params: Any,
    k: Any,
    amplitude: Any,
    random_modes: Any,
    random_amplitude: Any,
    rtol: Any,
    atol: Any,
    dt_initial: Any,
    dt_max: Any,
    dt_min: Any,
    wall_time_limit: Any,
    L1_max: Any,
    max_steps: Any,
    tangential: Any,
    error_norm: Any,
    linear_solver: Any,
    remesh_quality: Any,
    mesh: Any,
) -> None:
    """Refuse arguments of :class:`~monolayer.freeboundary.Simulation` that cannot work."""
    if not isinstance(params, Parameters):
        raise TypeError("params must be a monolayer.Parameters")
    require_real("wavenumber k", k)
    require_real("amplitude", amplitude, low=None)
    require_count("random_modes", random_modes, low=0)
    require_real("random_amplitude", random_amplitude, low=None)
    require_real("rtol", rtol)
    require_real("atol", atol)
    for name, value in (("dt_initial", dt_initial), ("dt_max", dt_max), ("dt_min", dt_min)):
        require_real(name, value, optional=True)
    require_real("wall_time_limit", wall_time_limit, optional=True)
    require_real("L1_max", L1_max, optional=True)
    require_count("max_steps", max_steps, optional=True)
    require_choice("tangential", tangential, TANGENTIAL_MOTIONS)
    require_choice("error_norm", error_norm, ERROR_NORMS)
    require_choice("linear_solver", linear_solver, LINEAR_SOLVERS)
    if not (0 < remesh_quality < 1):
        raise ValueError(f"remesh_quality must be in (0, 1), got {remesh_quality!r}")
    if mesh is not None and not isinstance(mesh, MeshSpec):
        raise TypeError(f"mesh must be a MeshSpec, got {type(mesh).__name__}")


def initial_edge(
    k: float,
    amplitude: float,
    modes: Mapping[int, float] | None,
    random_modes: int,
    random_amplitude: float,
    seed: int | None,
    edge: EdgeCurve | ArrayLike | None,
) -> EdgeCurve:
    """The initial edge: a user curve, or :math:`1 - a\\cos kx + \\sum_m a_m\\cos mkx` plus
    random modes (standard deviation ``random_amplitude``, seed ``seed``)."""
    width = math.pi / k
    if edge is None:
        curve = EdgeCurve.cosine(k, amplitude, modes)
        if random_modes:
            rnd = EdgeCurve.random_modes(
                k, random_amplitude, random_modes, 0 if seed is None else seed
            )
            curve = EdgeCurve(np.column_stack([curve.x, curve.y + rnd.y - 1.0]), width)
    elif isinstance(edge, EdgeCurve):
        curve = edge
    else:
        points = np.asarray(edge, float)
        if points.ndim != 2 or points.shape[1:] != (2,) or len(points) < 3:
            raise ValueError(f"edge must be an (N >= 3, 2) array of points, got {points.shape}")
        if abs(points[0, 0]) > 1e-9 * width or abs(points[-1, 0] - width) > 1e-9 * width:
            raise ValueError(
                f"edge must run from x = 0 to x = pi/k = {width:.6g} (the half-cell width), "
                f"got x = {points[0, 0]:.6g} .. {points[-1, 0]:.6g}"
            )
        curve = EdgeCurve(points, width)
    if abs(curve.width - width) > 1e-12 * width:
        raise ValueError(f"edge width {curve.width} differs from pi/k = {width}")
    return curve


def estimated_elements(width: float, height: float, edge_length: float, spec: MeshSpec) -> float:
    """Upper estimate of the triangle count of the mesh of a half-cell.

    Equilateral bulk triangles of size ``h_bulk`` fill the area ``width * height``
    (:math:`A / (\\sqrt 3 h^2/4)`), and the grading from ``h_edge`` on the edge to ``h_bulk``
    adds about four layers of edge triangles per factor ``1 + grading`` of size. On the
    paper's Fig. 4(e) mesh (``k = 0.25``, 3.6e3 triangles) it gives 6.6e3; measured ratios
    estimate/actual 1.8-4 over ``h_edge = 0.01..0.15``.
    """
    bulk = width * height / (math.sqrt(3) / 4 * spec.h_bulk**2)
    layers = 1.0 + math.log(max(spec.h_bulk / spec.h_edge, 1.0)) / math.log(1.0 + spec.grading)
    return bulk + 4.0 * edge_length / spec.h_edge * layers


def check_resolution(spec: MeshSpec, curve: EdgeCurve, max_elements: float = MAX_ELEMENTS) -> None:
    """Refuse mesh sizes that cannot resolve the domain, or that would make a huge mesh.

    ``h_edge`` must be at most half the width :math:`\\pi/k` and half the mean height of
    the domain (two elements across it), and the estimated triangle count
    (:func:`estimated_elements`) at most ``max_elements``.
    """
    width = curve.width
    height = (
        float(np.trapezoid(curve.y, curve.x)) / width if curve.is_graph() else float(curve.y.mean())
    )
    length = float(np.sum(np.linalg.norm(np.diff(curve.points, axis=0), axis=1)))
    if not height > 0:
        raise ValueError(f"the initial domain has no area (mean height {height:g})")
    smallest = min(width, height)
    if spec.h_edge > 0.5 * smallest:
        raise ValueError(
            f"h_edge = {spec.h_edge:g} does not resolve the domain (width pi/k = {width:.4g}, "
            f"mean height {height:.4g}): it must be <= {0.5 * smallest:.4g}"
        )
    n = estimated_elements(width, height, length, spec)
    if n > max_elements:
        raise ValueError(
            f"the mesh would have about {n:.2g} triangles (h_edge = {spec.h_edge:g}, "
            f"h_bulk = {spec.h_bulk:g}, width {width:.4g}), more than max_elements = "
            f"{max_elements:.3g}; coarsen the mesh or raise [mesh] max_elements"
        )
