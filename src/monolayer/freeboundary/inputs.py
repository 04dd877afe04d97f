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
from monolayer.freeboundary.mesh import MeshSpec, default_edge_h
from monolayer.freeboundary.stepping import ERROR_NORMS
from monolayer.parameters import Parameters

__all__ = [
    "check_arguments",
    "check_resolution",
    "check_polarity_layer",
    "check_seeded_modes",
    "check_shaped_modes",
    "check_step_bounds",
    "check_time_span",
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

#: Largest ``h_edge * Lambda``: the polarity boundary layer of width ``1/Lambda`` must be at
#: least half an edge element wide. Measured flat-front speed against
#: :func:`monolayer.baseflow.edge_speed` (``beta = 0.5``, ``t = 0.1``, ``Lambda = 10, 30,
#: 100``): relative error 1e-4 at ``h_edge Lambda = 0.5``, 1e-3 at 1, 0.3-0.8% at 1.5,
#: 0.8-1.8% at 2, 2-4.6% at 3, 10% at 5 and 97% at 15 (twice the base-flow speed).
MAX_H_LAMBDA = 2.0

#: Fewest edge elements per wavelength ``2 pi / q`` of a seeded mode of wavenumber ``q``:
#: the same rule as the half-cell of the fundamental (``h_edge <= (pi/k)/2``). A coarser mode
#: is aliased by the edge nodes (mode ``m = 1e5`` at ``k = 1``, ``h_edge = 0.15``: a uniform
#: shift of the edge).
MIN_ELEMENTS_PER_WAVELENGTH = 4

#: Most time steps a run may need at its largest step ``dt_max`` (``t_end / dt_max``): at
#: 10 ms a step, the fastest here, 1e8 steps are eleven days.
MAX_STEPS_ESTIMATE = 1e8

#: The step floor when ``dt_min`` is not given: ``DT_FLOOR * max(1, t)`` (``Simulation``).
DT_FLOOR = 1e-9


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
    check_step_bounds(dt_initial, dt_max, dt_min)
    h_edge = mesh.h_edge if mesh is not None else default_edge_h(params.Lambda)
    check_polarity_layer(params.Lambda, h_edge, "mesh.h_edge" if mesh is not None else "h_edge")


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


def check_polarity_layer(Lambda: float, h_edge: float, where: str = "h_edge") -> None:
    """Refuse an edge element wider than the polarity boundary layer allows.

    The polarity decays from the edge over :math:`1/\\Lambda` (:math:`\\nabla^2 p =
    \\Lambda^2 p`); with ``h_edge * Lambda > MAX_H_LAMBDA`` the finite elements cannot
    represent the layer and the edge speed is wrong (:data:`MAX_H_LAMBDA`, measured).
    """
    if Lambda * h_edge > MAX_H_LAMBDA:
        raise ValueError(
            f"{where} = {h_edge:g} does not resolve the polarity layer of width 1/Lambda = "
            f"{1 / Lambda:.3g} (Lambda = {Lambda:g}): h_edge * Lambda must be <= "
            f"{MAX_H_LAMBDA:g}, i.e. h_edge <= {MAX_H_LAMBDA / Lambda:.3g} (a flat front at "
            f"h_edge * Lambda = 15 moves at twice the base-flow speed)"
        )


def check_seeded_modes(
    k: float,
    modes: Mapping[int, float] | None,
    random_modes: int,
    h_edge: float,
    random_amplitude: float = 1.0,
) -> None:
    """Refuse a seeded mode ``cos(m k x)`` whose wavelength spans fewer than
    :data:`MIN_ELEMENTS_PER_WAVELENGTH` edge elements (the mesh would alias it). Modes of
    zero amplitude (``random_amplitude = 0``: no random modes) seed nothing."""
    seeded = [int(m) for m, a in (modes or {}).items() if a != 0]
    if random_modes and random_amplitude != 0:
        seeded.append(int(random_modes))
    if not seeded:
        return
    m = max(seeded)
    wavelength = 2.0 * math.pi / (m * k)
    if wavelength < MIN_ELEMENTS_PER_WAVELENGTH * h_edge:
        which = "random_modes" if m == random_modes and m not in (modes or {}) else "modes"
        raise ValueError(
            f"{which}: mode m = {m} (wavenumber m k = {m * k:.4g}, wavelength "
            f"{wavelength:.3g}) is not resolved by h_edge = {h_edge:g}: it needs at least "
            f"{MIN_ELEMENTS_PER_WAVELENGTH} edge elements per wavelength, i.e. m <= "
            f"{math.floor(2.0 * math.pi / (MIN_ELEMENTS_PER_WAVELENGTH * h_edge * k))} or "
            f"h_edge <= {wavelength / MIN_ELEMENTS_PER_WAVELENGTH:.3g}"
        )


def check_shaped_modes(
    geometry: Any,
    modes: Mapping[int, float] | None,
    random_modes: int,
    h_edge: float,
    random_amplitude: float = 1.0,
) -> None:
    """:func:`check_seeded_modes` for a disc or ring: mode ``cos(n theta)`` of the outer edge
    has the wavelength ``2 pi R / n`` (``R = R0`` or ``R_out``; with an m-fold symmetry the
    seeded ``n`` are ``m`` times the mode numbers, as in ``perturbation`` of the shape)."""
    factor = 1 if geometry.m is None else int(geometry.m)
    seeded = [factor * int(j) for j, a in (modes or {}).items() if a != 0]
    if random_modes and random_amplitude != 0:
        seeded.append(factor * int(random_modes))
    if not seeded:
        return
    n = max(seeded)
    radius = float(getattr(geometry, "R_out", 0.0) or geometry.R0)
    wavelength = 2.0 * math.pi * radius / n
    if wavelength < MIN_ELEMENTS_PER_WAVELENGTH * h_edge:
        largest = math.floor(2.0 * math.pi * radius / (MIN_ELEMENTS_PER_WAVELENGTH * h_edge))
        raise ValueError(
            f"modes: the mode cos({n} theta) (wavelength {wavelength:.3g} on the edge of radius "
            f"{radius:g}) is not resolved by h_edge = {h_edge:g}: it needs at least "
            f"{MIN_ELEMENTS_PER_WAVELENGTH} edge elements per wavelength, i.e. n <= {largest} "
            f"or h_edge <= {wavelength / MIN_ELEMENTS_PER_WAVELENGTH:.3g}"
        )


def check_step_bounds(dt_initial: float | None, dt_max: float | None, dt_min: float | None) -> None:
    """Refuse step bounds that contradict each other or the default step floor.

    The run stops as failed when a step falls below ``dt_min`` (default
    ``DT_FLOOR * max(1, t)``), so ``dt_max`` and ``dt_initial`` below the floor, or
    ``dt_min > dt_max``, would end the first step in a "step size collapsed" failure.
    """
    floor = dt_min if dt_min is not None else DT_FLOOR
    what = "dt_min" if dt_min is not None else f"the step floor {DT_FLOOR:g} (dt_min unset)"
    if dt_max is not None and dt_max < floor:
        raise ValueError(
            f"dt_max = {dt_max:g} is below {what if dt_min is None else f'dt_min = {dt_min:g}'}"
            ": every step would count as a collapse"
        )
    if dt_initial is not None and dt_initial < floor:
        raise ValueError(
            f"dt_initial = {dt_initial:g} is below "
            f"{what if dt_min is None else f'dt_min = {dt_min:g}'}: the first step would "
            "count as a collapse"
        )
    if dt_initial is not None and dt_max is not None and dt_initial > dt_max:
        raise ValueError(f"dt_initial = {dt_initial:g} is above dt_max = {dt_max:g}")


def check_time_span(
    t_end: float,
    output_times: ArrayLike,
    dt_min: float | None,
    dt_max: float | None,
) -> None:
    """Refuse a run time that the step floor cannot reach.

    The integrator lands on the output times, so ``t_end`` and the shortest interval between
    two output times must be at least the step floor (``dt_min``, default
    ``DT_FLOOR * max(1, t)``, which ``dt_max`` must not fall below before ``t_end``); and
    ``t_end / dt_max`` must stay below :data:`MAX_STEPS_ESTIMATE` steps.
    """
    floor_end = dt_min if dt_min is not None else DT_FLOOR * max(1.0, t_end)
    if t_end < floor_end:
        floor = "dt_min" if dt_min is not None else f"the step floor {DT_FLOOR:g} max(1, t)"
        raise ValueError(
            f"t_end = {t_end:g} is shorter than {floor} = {floor_end:.3g}: its one step would "
            "count as a collapse"
        )
    if dt_min is None and dt_max is not None and dt_max < floor_end:
        raise ValueError(
            f"dt_max = {dt_max:g} is below the step floor {DT_FLOOR:g} max(1, t) = "
            f"{floor_end:.3g} at t_end = {t_end:g}: the steps would count as a collapse "
            "before t_end; set dt_min"
        )
    times = np.unique(np.concatenate([[0.0, t_end], np.asarray(output_times, float).ravel()]))
    times = times[times <= t_end * (1 + 1e-12)]
    gaps = np.diff(times)
    floors = dt_min if dt_min is not None else DT_FLOOR * np.maximum(1.0, times[1:])
    short = np.flatnonzero(gaps < floors)
    if short.size:
        i = int(short[0])
        span = f"the output times {times[i]:g} and {times[i + 1]:g}"
        floor = "dt_min" if dt_min is not None else f"the step floor {DT_FLOOR:g} max(1, t)"
        raise ValueError(
            f"{span}: an interval of {gaps[i]:.3g} is shorter than {floor} "
            f"= {float(np.broadcast_to(floors, gaps.shape)[i]):.3g}; a step that short counts "
            "as a collapse"
        )
    if dt_max is not None and t_end / dt_max > MAX_STEPS_ESTIMATE:
        raise ValueError(
            f"t_end / dt_max = {t_end:g} / {dt_max:g} = {t_end / dt_max:.3g} steps at least, "
            f"more than {MAX_STEPS_ESTIMATE:.0e} (days of computing): raise dt_max or lower "
            "t_end"
        )
