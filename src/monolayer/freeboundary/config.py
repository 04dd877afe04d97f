"""Typed TOML configuration of a free-boundary run (``monolayer simulate CONFIG.toml``).

One frozen dataclass per TOML table (:class:`InitialTable`, :class:`MeshTable`,
:class:`TimeTable`, :class:`SolverTable`, :class:`ContactTable`, :class:`OutputTable`; the
physics is ``[parameters]`` (:class:`~monolayer.parameters.Parameters`) or ``[physical]``
(:class:`~monolayer.parameters.PhysicalParameters`)). Each field carries its default, its
one-line documentation and its check, and is the single source of

* the defaults of :class:`~monolayer.freeboundary.Simulation` (its keyword defaults are these
  class attributes),
* the commented ``monolayer simulate --print-config`` text (:func:`default_config_text`),
* validation: :func:`parse_config` checks every key (name, type, range) before any mesh is
  built and raises one :class:`ValueError` naming the file, ``table.key`` and its line,
* the keyword arguments of a run (:meth:`RunConfig.simulation_kwargs`).

Paths: ``[initial] edge_file`` (an input) is relative to the config file; ``[output]
directory`` (an output) is relative to the working directory, like ``--out``.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from dataclasses import MISSING, dataclass, field, fields, replace
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from monolayer.freeboundary.discretisation import TANGENTIAL_MOTIONS
from monolayer.freeboundary.equations import LINEAR_SOLVERS
from monolayer.freeboundary.geometry import Geometry, GeometryError, Strip, geometry_from_table
from monolayer.freeboundary.mesh import MeshSpec, default_mesh
from monolayer.freeboundary.schema import (
    Table,
    Where,
    auto_or_positive,
    between,
    file_name,
    line,
    nonnegative,
    one_of,
    option,
    parse_table,
    positive,
    toml_literal,
)
from monolayer.freeboundary.stepping import ERROR_NORMS, STEPPERS
from monolayer.parameters import Parameters, PhysicalParameters

__all__ = [
    "RunConfig",
    "GeometryTable",
    "InitialTable",
    "MeshTable",
    "TimeTable",
    "SolverTable",
    "ContactTable",
    "OutputTable",
    "TABLES",
    "load_config",
    "parse_config",
    "default_config_text",
    "DEFAULT_CONFIG",
]


#: What a run does at an edge contact (``[contact] mode``).
CONTACT_MODES = ("merge", "stop", "record")

#: The shapes of ``[geometry] kind``.
GEOMETRY_KINDS = ("strip", "disc", "ring")

#: Most output times of a run (each one is a record of the time series and a field snapshot).
MAX_OUTPUTS = 100_000


# --- the tables ---------------------------------------------------------------------------
@dataclass(frozen=True)
class GeometryTable(Table):
    """``[geometry]``: the shape of the monolayer (:mod:`~monolayer.freeboundary.geometry`)."""

    name: ClassVar[str] = "geometry"
    comment: ClassVar[str] = (
        "the strip 0 <= x <= pi/k of the paper (default), a disc or a ring;\n"
        "# a disc or ring keeps the m-fold mirror symmetry (the wedge 0 <= theta <= pi/m)"
    )

    kind: str = option("strip", '"strip", "disc" or "ring"', one_of(GEOMETRY_KINDS))
    R0: float = option(0.0, "disc: initial radius (> 0)", nonnegative)
    R_in: float = option(0.0, "ring: initial radius of the hole (> 0)", nonnegative)
    R_out: float = option(0.0, "ring: initial outer radius (> R_in)", nonnegative)
    m: int = option(
        0, "disc, ring: mirror symmetry m; amplitude seeds cos(m theta); 0 = whole", nonnegative
    )

    def geometry(self, k: float) -> Geometry:
        """The :class:`Strip`, :class:`Disc` or :class:`Ring` of this table."""
        return geometry_from_table(self.to_dict(), k=k)


@dataclass(frozen=True)
class InitialTable(Table):
    """``[initial]``: the initial edge ``y = 1 - amplitude cos(k x) + sum_m a_m cos(m k x)``."""

    name: ClassVar[str] = "initial"
    comment: ClassVar[str] = (
        "edge y = 1 - amplitude cos(k x) + sum_m a_m cos(m k x), 0 <= x <= pi/k"
    )

    k: float = option(0.5, "wavenumber (> 0); the half-cell is 0 <= x <= pi/k", positive)
    amplitude: float = option(0.01, "L1(0), |L1(0)| < 0.5 (disc, ring: a of R0 + a cos(m theta))")
    modes: dict = option({}, 'extra cosine modes, e.g. {"2" = 1e-3, "3" = -5e-4}')
    random_modes: int = option(0, "number of random cosine modes m = 1..N added", nonnegative)
    random_amplitude: float = option(1e-3, "their standard deviation", nonnegative)
    seed: int = option(0, "random seed")
    edge_file: str = option(
        "",
        "file of x, y columns from x = 0 to pi/k (replaces the above; relative to here)",
        shown=False,
    )


@dataclass(frozen=True)
class MeshTable(Table):
    """``[mesh]``: mesh sizes, element order, remeshing and edge-node motion."""

    name: ClassVar[str] = "mesh"

    h_edge: float | str = option(
        "auto",
        'element size on the edge; "auto" = clip(0.25/Lambda, 0.01, 0.05)',
        auto_or_positive,
        types=(int, float, str),
    )
    h_bulk: float | str = option(
        "auto",
        'largest element size; "auto" = max(h_edge, min(0.1, 5 h_edge))',
        auto_or_positive,
        types=(int, float, str),
    )
    grading: float = option(0.3, "netgen grading in (0, 1]", between(0, 1, closed_high=True))
    bulk_growth: float = option(
        0.5, "on remeshing, h_bulk * max(1, mean height)^bulk_growth (0 = fixed)", nonnegative
    )
    order: int = option(
        2, "polynomial order (P2)", lambda o: None if 1 <= o <= 5 else "must be 1..5"
    )
    remesh_quality: float = option(
        0.45, "remesh from the edge curve when element quality drops below this", between(0, 1)
    )
    max_elements: int = option(
        2_000_000, "refuse a mesh estimated to have more triangles than this", positive
    )
    conserve_area: bool = option(
        True, "a remeshed domain keeps the old one's area (edge shifted normally by ~1e-7)"
    )
    area_warning: float = option(
        1e-3,
        "warn once when remeshing and changes of topology have changed the area by more\n"
        "# than this fraction of it (the area budget: area_numerical)",
        positive,
    )
    tangential: str = option(
        "lagrangian",
        'edge nodes move with u ("lagrangian"), or "vertical", "normal"',
        one_of(TANGENTIAL_MOTIONS),
    )


@dataclass(frozen=True)
class TimeTable(Table):
    """``[time]``: final time, integrator, tolerances and stop criteria (0 = off)."""

    name: ClassVar[str] = "time"

    t_end: float = option(
        10.0, "final time (dimensionless); or t_end_hours with [physical]", positive
    )
    t_end_hours: float = option(
        0.0, "final time in hours (needs [physical]; replaces t_end)", nonnegative, shown=False
    )
    stepper: str = option(
        "abm4",
        "abm4 (Adams PECE), rk45 (Dormand-Prince 5(4)), rk23, heun21, sbdf2, sbdf3 (IMEX BDF), "
        "si-euler, si-extrap2",
        one_of(tuple(STEPPERS)),
    )
    rtol: float = option(1e-5, "relative tolerance of the local error (edge positions)", positive)
    atol: float = option(1e-8, "absolute tolerance", positive)
    error_norm: str = option(
        "max",
        'norm of the scaled local error: "max" (every edge node) or "rms"',
        one_of(ERROR_NORMS),
    )
    dt_initial: float = option(0.0, "first trial step, 0 = automatic", nonnegative)
    dt_max: float = option(0.0, "largest step, 0 = unlimited", nonnegative)
    dt_min: float = option(0.0, "step-size collapse threshold, 0 = 1e-9 max(1, t)", nonnegative)
    max_steps: int = option(0, "stop after this many accepted steps, 0 = unlimited", nonnegative)
    wall_time_limit: float = option(0.0, "seconds, 0 = unlimited", nonnegative)
    L1_max: float = option(0.0, "stop when |L1| exceeds this, 0 = never", nonnegative)


@dataclass(frozen=True)
class SolverTable(Table):
    """``[solver]``: the sparse direct solver of the polarity and force-balance systems."""

    name: ClassVar[str] = "solver"

    linear: str = option(
        "reuse",
        '"reuse" (CG, one factorisation a step), "direct" = "auto" (refactorise every solve)',
        one_of(LINEAR_SOLVERS),
    )


@dataclass(frozen=True)
class ContactTable(Table):
    """``[contact]``: what to do when the edge touches itself or a mirror."""

    name: ClassVar[str] = "contact"
    comment: ClassVar[str] = (
        "edge self-contact: a sulcus closing, fingers touching, a trough meeting its\n"
        "# mirror image (monolayer.freeboundary.contact, .topology)"
    )

    mode: str = option(
        "merge",
        '"merge": go on through the topology change (holes), "stop", or "record"',
        one_of(CONTACT_MODES),
    )
    merge_distance: float = option(
        1.0, "merge: parts of the edge closer than this many local edge spacings", positive
    )
    rupture_height: float = option(
        0.0,
        "merge: the sheet splits where its edge comes this close to the midline y = 0\n"
        "# (a length of the model, e.g. a cell size; 0: at the merge distance)",
        nonnegative,
    )
    stop: bool = option(
        True, 'false: record contacts and go on (the same as mode = "record")', shown=False
    )
    rel_distance: float = option(
        2.0, "contact: non-neighbouring parts of the edge closer than this many h_edge", positive
    )
    max_turn: float = option(
        45.0,
        'a kink: the edge turns by more than this (degrees) at one point (not in "merge")',
        between(0, 180, closed_high=True),
    )


@dataclass(frozen=True)
class OutputTable(Table):
    """``[output]``: what ``monolayer simulate CONFIG.toml --out DIR`` writes into DIR."""

    name: ClassVar[str] = "output"
    comment: ClassVar[str] = "monolayer simulate CONFIG.toml --out DIR writes these into DIR"

    directory: str = option(
        "out", "default DIR (relative to the working directory); created if missing"
    )
    n_outputs: int = option(
        21,
        "output times linspace(0, t_end, n_outputs) ...",
        lambda n: None if 2 <= n <= MAX_OUTPUTS else f"must be in 2..{MAX_OUTPUTS}",
    )
    output_times: list = option([], "... unless listed here explicitly")
    timeseries: str = option(
        "timeseries.nc",
        "diagnostics and edge curves at the output times",
        lambda s: file_name(s) or (None if s else "must name a file (resume and pictures need it)"),
    )
    steps: str = option("steps.nc", 'diagnostics at every accepted step ("" = none)', file_name)
    edges: str = option(
        "", 'separate file of edge curves x(t, point), y(t, point) ("" = none)', file_name
    )
    vtk: str = option(
        "fields", 'ParaView series fields.pvd + fields_NNNNNN.vtu ("" = none)', file_name
    )
    checkpoint_every_steps: int = option(
        50, "checkpoint.npz every N accepted steps (0 = never) ...", nonnegative
    )
    checkpoint_every_seconds: float = option(
        600.0, "... and every M wall seconds (0 = never); resume with --resume", nonnegative
    )
    pictures: bool = option(True, "edges.png and snapshot_final.png after the run")
    movie: bool = option(True, "edges.mp4 and fields.mp4 after the run (GIF without ffmpeg)")
    progress: bool = option(True, "progress bar (on a terminal)")


#: The option tables in file order.
TABLES: tuple[type[Table], ...] = (
    GeometryTable,
    InitialTable,
    MeshTable,
    TimeTable,
    SolverTable,
    ContactTable,
    OutputTable,
)

_PARAMETER_DOCS = {
    "Lambda": "ell / L_c, >= 0",
    "beta": "xi ell^2 / mu, >= 0",
    "alpha": "zeta h / (ell T); contractile < 0",
    "Ca": "active capillary number gamma h / (ell^2 T), >= 0",
}
_PHYSICAL_EXAMPLE = (
    ("ell", "200.0", "um"),
    ("mu", "1e5", "Pa min"),
    ("h", "5.0", "um"),
    ("T", "0.2", "kPa"),
    ("Lc", "50.0", "um"),
    ("zeta", "-10.0", "kPa"),
    ("xi", "1.0", "Pa min um^-2"),
    ("gamma", "0.0", "mN/m"),
)
DEFAULT_PARAMETERS = Parameters(Lambda=1.0, beta=0.1, alpha=0.0, Ca=0.0)


# --- the template ---------------------------------------------------------------------
def default_config_text() -> str:
    """The commented default configuration (``monolayer simulate --print-config``)."""
    out = [
        "# monolayer simulate: configuration of a free-boundary (ALE finite-element) run.",
        "# Times and lengths are dimensionless (lengths / initial half-width ell, times /",
        "# mu h/(ell T)) unless a [physical] table is given, which replaces [parameters];",
        "# then t_end_hours may be used.",
        "",
        f"{'[parameters]':<24}# dimensionless groups of the paper (Sec. 2)",
    ]
    for key, value in DEFAULT_PARAMETERS.to_dict().items():
        out.append(line(key, toml_literal(float(value)), _PARAMETER_DOCS[key]))
    out += ["", f"{'# [physical]':<24}# alternative to [parameters], units of the paper's Table 1"]
    out += [line(k, v, unit, commented=True) for k, v, unit in _PHYSICAL_EXAMPLE]
    for table in TABLES:
        out.append("")
        head = f"[{table.name}]"
        comment = table.comment or (table.__doc__ or "").split(":", 1)[-1].strip().rstrip(".")
        first, *rest = comment.split("\n")
        out.append(f"{head:<24}# {first}")
        out += [f"{'':<24}{line}" for line in rest]
        for f in fields(table):
            meta = f.metadata
            default = f.default if f.default is not MISSING else f.default_factory()  # type: ignore[misc]
            out.append(line(f.name, toml_literal(default), meta["doc"], not meta["shown"]))
    return "\n".join(out) + "\n"


DEFAULT_CONFIG = default_config_text()


# --- the configuration --------------------------------------------------------------------
@dataclass(frozen=True)
class RunConfig:
    """A validated run configuration.

    Attributes
    ----------
    params : Parameters
        Dimensionless groups (from ``[parameters]``, or converted from ``[physical]``).
    physical : PhysicalParameters or None
        The physical values when the file gave ``[physical]``.
    geometry, initial, mesh, time, solver, contact, output : tables
        The option tables (every key filled in with its default).
    edge_points : (N, 2) array or None
        The curve of ``[initial] edge_file``.
    source : str
        Where the configuration came from (a file name, or ``"config"``).
    text : str
        The TOML text (stored in outputs and checkpoints; a resume must use the same).
    """

    params: Parameters = DEFAULT_PARAMETERS
    physical: PhysicalParameters | None = None
    geometry: GeometryTable = field(default_factory=GeometryTable)
    initial: InitialTable = field(default_factory=InitialTable)
    mesh: MeshTable = field(default_factory=MeshTable)
    time: TimeTable = field(default_factory=TimeTable)
    solver: SolverTable = field(default_factory=SolverTable)
    contact: ContactTable = field(default_factory=ContactTable)
    output: OutputTable = field(default_factory=OutputTable)
    edge_points: NDArray[np.float64] | None = None
    source: str = "config"
    text: str = ""

    @property
    def t_end(self) -> float:
        """Final time (``t_end_hours`` converted when given)."""
        if self.time.t_end_hours > 0 and self.physical is not None:
            return float(self.time.t_end_hours / self.physical.time_scale)
        return float(self.time.t_end)

    def output_times(self) -> NDArray[np.float64]:
        """``[output] output_times``, or ``linspace(0, t_end, n_outputs)``."""
        if self.output.output_times:
            return np.asarray(self.output.output_times, float)
        return np.linspace(0.0, self.t_end, self.output.n_outputs)

    @property
    def mesh_spec(self) -> MeshSpec:
        """The mesh resolution, ``"auto"`` sizes resolved by :func:`default_mesh`."""
        m = self.mesh
        return default_mesh(
            self.params.Lambda,
            int(m.order),
            h_edge=None if m.h_edge == "auto" else float(m.h_edge),
            h_bulk=None if m.h_bulk == "auto" else float(m.h_bulk),
            grading=float(m.grading),
            bulk_growth=float(m.bulk_growth),
        )

    def simulation_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of :class:`~monolayer.freeboundary.Simulation` (with ``params``)."""
        ini, tm = self.initial, self.time

        def opt(value: float) -> float | None:
            return float(value) if value > 0 else None

        shape = self.geometry.geometry(float(ini.k))
        where: dict[str, Any] = {"k": float(ini.k)}
        if not isinstance(shape, Strip):
            where = {"geometry": shape}
        kw: dict[str, Any] = {
            "params": self.params,
            **where,
            "amplitude": float(ini.amplitude),
            "modes": {int(m): float(a) for m, a in ini.modes.items()},
            "random_modes": int(ini.random_modes),
            "random_amplitude": float(ini.random_amplitude),
            "seed": int(ini.seed),
            "mesh": self.mesh_spec,
            "stepper": tm.stepper,
            "rtol": float(tm.rtol),
            "atol": float(tm.atol),
            "error_norm": tm.error_norm,
            "dt_initial": opt(tm.dt_initial),
            "dt_max": opt(tm.dt_max),
            "dt_min": opt(tm.dt_min),
            "remesh_quality": float(self.mesh.remesh_quality),
            "conserve_area": bool(self.mesh.conserve_area),
            "area_warning": float(self.mesh.area_warning),
            "tangential": self.mesh.tangential,
            "max_elements": int(self.mesh.max_elements),
            "linear_solver": self.solver.linear,
            "max_steps": int(tm.max_steps) or None,
            "wall_time_limit": opt(tm.wall_time_limit),
            "L1_max": opt(tm.L1_max),
        }
        if self.edge_points is not None:
            kw["edge"] = self.edge_points
        return kw

    def with_parameters(self, **groups: float) -> RunConfig:
        """A copy with some dimensionless groups replaced (``Ca=0.05``)."""
        return replace(self, params=replace(self.params, **groups), physical=None)


def _edge_file(ini: InitialTable, base: Path | None, where: Where) -> NDArray[np.float64] | None:
    if not ini.edge_file:
        return None
    path = Path(ini.edge_file)
    if base is not None and not path.is_absolute():
        path = base / path
    try:
        points = np.loadtxt(path, delimiter="," if path.suffix == ".csv" else None, ndmin=2)
    except (OSError, ValueError) as exc:
        raise where.error("initial", "edge_file", f"{str(path)!r} cannot be read: {exc}") from None
    if points.shape[1] != 2 or len(points) < 3 or not np.all(np.isfinite(points)):
        raise where.error("initial", "edge_file", "must have two columns x, y and >= 3 rows")
    width = math.pi / ini.k
    if abs(points[0, 0]) > 1e-6 or abs(points[-1, 0] - width) > 1e-6 * width:
        raise where.error("initial", "edge_file", f"must run from x = 0 to x = pi/k = {width:g}")
    return points


def _parameters(
    data: Mapping[str, Any], where: Where
) -> tuple[Parameters, PhysicalParameters | None]:
    if "physical" in data and "parameters" in data:
        raise where.error("physical", None, "give either [parameters] or [physical], not both")
    table = "physical" if "physical" in data else "parameters"
    raw = data.get(table, DEFAULT_PARAMETERS.to_dict())
    if not isinstance(raw, dict):
        raise where.error(table, None, "must be a table")
    try:
        if table == "physical":
            physical = PhysicalParameters.from_dict(raw)
            return physical.to_dimensionless(), physical
        return Parameters.from_dict(raw), None
    except (TypeError, ValueError) as exc:
        raise where.error(table, None, str(exc)) from None


def parse_config(
    data: Mapping[str, Any],
    where: str = "config",
    base: Path | None = None,
    text: str = "",
    locate: bool = True,
) -> RunConfig:
    """Validate a configuration mapping (as read from TOML) into a :class:`RunConfig`.

    Parameters
    ----------
    data : mapping
        The TOML tables.
    where : str
        Name of the source in error messages (the file name).
    base : Path, optional
        Directory of the config file (``[initial] edge_file`` is relative to it).
    text : str
        The TOML text, for line numbers in error messages and for the outputs.
    locate : bool
        Give line numbers of ``text`` in error messages (not for a mapping made in code).
    """
    loc = Where(where, text if locate else None)
    known = ["parameters", "physical", *(t.name for t in TABLES)]
    unknown = sorted(set(data) - set(known))
    if unknown:
        raise loc.error(
            unknown[0], None, f"is an unknown table; allowed: {', '.join(sorted(known))}"
        )
    params, physical = _parameters(data, loc)
    tables = {t.name: parse_table(t, data.get(t.name), loc) for t in TABLES}
    ini: InitialTable = tables["initial"]  # type: ignore[assignment]
    for m, a in ini.modes.items():
        try:
            mi = int(m)
        except ValueError:
            raise loc.error("initial", "modes", f"keys must be integers, got {m!r}") from None
        if mi < 1 or not isinstance(a, int | float) or isinstance(a, bool):
            raise loc.error(
                "initial", "modes", f"needs integer m >= 1 and numeric a_m, got {m}={a!r}"
            )
    tm: TimeTable = tables["time"]  # type: ignore[assignment]
    if tm.t_end_hours > 0 and physical is None:
        raise loc.error("time", "t_end_hours", "needs a [physical] table")
    out: OutputTable = tables["output"]  # type: ignore[assignment]
    t_end = tm.t_end_hours / physical.time_scale if tm.t_end_hours > 0 else tm.t_end  # type: ignore[union-attr]
    if out.output_times:
        times = out.output_times
        if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in times):
            raise loc.error("output", "output_times", "must be a list of numbers")
        if len(times) > MAX_OUTPUTS:
            raise loc.error("output", "output_times", f"has more than {MAX_OUTPUTS} times")
        if min(times) < 0 or max(times) > t_end * (1 + 1e-12):
            raise loc.error("output", "output_times", f"must lie in [0, t_end = {t_end:g}]")
    _refuse_conflicts(data, loc)
    _distinct_outputs(out, loc)
    _check_steps(tm, out, t_end, loc)
    cfg = RunConfig(
        params=params,
        physical=physical,
        edge_points=_edge_file(ini, base, loc),
        source=where,
        text=text,
        **tables,  # type: ignore[arg-type]
    )
    from monolayer.freeboundary.inputs import check_resolution, check_seeded_modes, initial_edge

    geo: GeometryTable = tables["geometry"]  # type: ignore[assignment]
    if geo.kind == "strip":
        for key in ("R0", "R_in", "R_out", "m"):
            if getattr(geo, key):
                raise loc.error("geometry", key, 'is for a disc or ring (kind = "strip")')
    try:
        shape = geo.geometry(float(ini.k))
    except GeometryError as exc:
        raise loc.error("geometry", None, str(exc)) from None
    if not isinstance(shape, Strip):
        if shape.m is None and "amplitude" not in (data.get("initial") or {}):
            # the whole shape has no mode cos(m theta): the default amplitude seeds nothing
            cfg = replace(cfg, initial=replace(ini, amplitude=0.0))
        _check_shaped(cfg, shape, loc)
        return cfg
    if abs(ini.amplitude) >= 0.5:
        raise loc.error("initial", "amplitude", f"must be |L1(0)| < 0.5, got {ini.amplitude!r}")
    try:
        spec = cfg.mesh_spec  # validates the resolved sizes (h_bulk >= h_edge)
        curve = initial_edge(
            float(ini.k),
            float(ini.amplitude),
            {int(m): float(a) for m, a in ini.modes.items()},
            int(ini.random_modes),
            float(ini.random_amplitude),
            int(ini.seed),
            cfg.edge_points,
        )
        check_resolution(spec, curve, cfg.mesh.max_elements)
    except ValueError as exc:
        raise loc.error("mesh", None, str(exc)) from None
    _check_layer(cfg, loc)
    if cfg.edge_points is None:
        try:
            check_seeded_modes(
                float(ini.k),
                {int(m): float(a) for m, a in ini.modes.items()},
                int(ini.random_modes),
                spec.h_edge,
                float(ini.random_amplitude),
            )
        except ValueError as exc:
            raise loc.error("initial", None, str(exc)) from None
    return cfg


def _check_layer(cfg: RunConfig, loc: Where) -> None:
    """The polarity layer 1/Lambda against h_edge (:func:`~.inputs.check_polarity_layer`)."""
    from monolayer.freeboundary.inputs import check_polarity_layer

    h_edge = cfg.mesh_spec.h_edge
    where = "h_edge" if cfg.mesh.h_edge != "auto" else 'h_edge ("auto")'
    try:
        check_polarity_layer(cfg.params.Lambda, h_edge, where)
    except ValueError as exc:
        raise loc.error("mesh", None, str(exc)) from None


def _check_steps(tm: TimeTable, out: OutputTable, t_end: float, loc: Where) -> None:
    """Step bounds against each other, and the run's time span against the step floor."""
    from monolayer.freeboundary.inputs import check_step_bounds, check_time_span

    def opt(value: float) -> float | None:
        return float(value) if value > 0 else None

    dt_initial, dt_max, dt_min = opt(tm.dt_initial), opt(tm.dt_max), opt(tm.dt_min)
    try:
        check_step_bounds(dt_initial, dt_max, dt_min)
    except ValueError as exc:
        raise loc.error("time", None, str(exc)) from None
    times = out.output_times or np.linspace(0.0, t_end, out.n_outputs)
    try:
        check_time_span(float(t_end), times, dt_min, dt_max)
    except ValueError as exc:
        raise loc.error("time", None, str(exc)) from None


#: Files of the output folder that no ``[output]`` name may take.
_RESERVED_OUTPUTS = ("checkpoint.npz", ".monolayer.lock", "edges.png", "snapshot_final.png")


def _distinct_outputs(out: OutputTable, loc: Where) -> None:
    """Two outputs with one file name would overwrite each other: refuse it."""
    named = {"timeseries": out.timeseries, "steps": out.steps, "edges": out.edges}
    if out.vtk:
        named["vtk"] = f"{out.vtk}.pvd"
    seen: dict[str, str] = {}
    for key, name in named.items():
        if not name:
            continue
        if name in seen:
            raise loc.error(
                "output",
                key,
                f"= {name!r} is also output.{seen[name]}: two outputs would overwrite each "
                "other; give them different file names",
            )
        if name in _RESERVED_OUTPUTS:
            raise loc.error("output", key, f"= {name!r} is a file the run writes itself")
        seen[name] = key


#: Keys that replace others, refused together: ``(table, key, replaced keys, why)``.
_REPLACES = (
    ("time", "t_end_hours", ("t_end",), "t_end_hours replaces t_end"),
    ("output", "output_times", ("n_outputs",), "output_times replaces n_outputs"),
    (
        "initial",
        "edge_file",
        ("amplitude", "modes", "random_modes", "random_amplitude", "seed"),
        "edge_file replaces the cosine edge",
    ),
)


def _refuse_conflicts(data: Mapping[str, Any], loc: Where) -> None:
    """Two keys given that cannot both hold: say which and why, never pick one silently."""
    for table, key, others, why in _REPLACES:
        raw = data.get(table) or {}
        if not isinstance(raw, dict) or not raw.get(key):
            continue  # absent, or its default ("", [], 0: it replaces nothing)
        given = [o for o in others if o in raw]
        if given:
            raise loc.error(
                table, key, f"and {table}.{given[0]} are both given ({why}); keep one of them"
            )
    contact = data.get("contact") or {}
    if isinstance(contact, dict) and "stop" in contact and "mode" in contact:
        mode, stop = contact["mode"], contact["stop"]
        if (stop is False and mode != "record") or (stop is True and mode == "record"):
            raise loc.error(
                "contact",
                "stop",
                f"= {str(stop).lower()} contradicts contact.mode = {mode!r} (stop = false "
                'means mode = "record"); keep mode only',
            )


def _check_shaped(cfg: RunConfig, shape: Geometry, loc: Where) -> None:
    """A disc's or ring's initial edge and mesh sizes (before any meshing)."""
    from monolayer.freeboundary.shaped import check_shaped_input

    ini = cfg.initial
    if ini.edge_file:
        raise loc.error(
            "initial", "edge_file", "gives the strip's edge; discs and rings take modes"
        )
    if cfg.mesh.tangential != "lagrangian":
        raise loc.error("mesh", "tangential", "discs and rings move their edge nodes with u")
    try:
        perturbation = shape.perturbation(  # type: ignore[union-attr]
            float(ini.amplitude),
            {int(m): float(a) for m, a in ini.modes.items()},
            int(ini.random_modes),
            float(ini.random_amplitude),
            int(ini.seed),
        )
        check_shaped_input(shape, cfg.params, perturbation, cfg.mesh_spec, cfg.mesh.max_elements)  # type: ignore[arg-type]
    except GeometryError as exc:
        raise loc.error("geometry", None, str(exc)) from None
    except ValueError as exc:
        raise loc.error("mesh", None, str(exc)) from None
    _check_layer(cfg, loc)
    from monolayer.freeboundary.inputs import check_shaped_modes

    try:
        check_shaped_modes(
            shape,
            {int(m): float(a) for m, a in ini.modes.items()},
            int(ini.random_modes),
            cfg.mesh_spec.h_edge,
            float(ini.random_amplitude),
        )
    except ValueError as exc:
        raise loc.error("initial", None, str(exc)) from None


def _nonempty(data: Mapping[str, Any], where: str) -> None:
    """A configuration file that sets nothing is a mistake (an empty or wrong file)."""
    if not data:
        raise ValueError(
            f"{where}: the configuration sets nothing (an empty file?); "
            "start from `monolayer simulate --print-config`"
        )


def load_config(source: str | Path | Mapping[str, Any] | RunConfig) -> RunConfig:
    """Read and validate a run configuration (raises ``ValueError`` on any problem).

    Parameters
    ----------
    source : path, TOML text, mapping or RunConfig
        A TOML file; a TOML string (anything containing a newline or ``=``); a mapping of
        tables; or an already validated :class:`RunConfig` (returned as is).
    """
    if isinstance(source, RunConfig):
        return source
    if isinstance(source, Mapping):
        import tomli_w

        return parse_config(source, text=tomli_w.dumps(dict(source)), locate=False)
    if isinstance(source, str) and ("\n" in source or "=" in source):
        try:
            data = tomllib.loads(source)
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"config: not valid TOML: {exc}") from None
        _nonempty(data, "config")
        return parse_config(data, text=source)
    path = Path(source)
    if path.is_dir():
        raise ValueError(f"config {str(path)!r} is a directory, not a TOML file")
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ValueError(f"config file {str(path)!r} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"config file {str(path)!r} cannot be read: {exc}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"config file {str(path)!r} is not valid TOML: {exc}") from None
    _nonempty(data, str(path))
    return parse_config(data, where=str(path), base=path.parent, text=text)
