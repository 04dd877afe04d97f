"""TOML configuration of a free-boundary run (``monolayer simulate CONFIG.toml``).

Every key is checked (names, types, ranges) when the file is read, before any mesh is built;
a bad file raises one :class:`ValueError` naming the table and key. See
:data:`DEFAULT_CONFIG` (``monolayer simulate --print-config``) for the commented defaults.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from monolayer.freeboundary.mesh import MeshSpec, default_edge_h
from monolayer.freeboundary.stepping import STEPPERS
from monolayer.parameters import Parameters, PhysicalParameters

__all__ = ["RunConfig", "load_config", "DEFAULT_CONFIG"]

DEFAULT_CONFIG = """\
# monolayer simulate: configuration of a free-boundary (ALE finite-element) run.
# Times and lengths are dimensionless (lengths / initial half-width ell, times / mu h/(ell T))
# unless a [physical] table is given, which replaces [parameters]; then t_end_hours may be used.

[parameters]            # dimensionless groups of the paper (Sec. 2)
Lambda = 1.0            # ell / L_c, >= 0
beta = 0.1              # xi ell^2 / mu, >= 0
alpha = 0.0             # zeta h / (ell T); contractile < 0
Ca = 0.0                # active capillary number gamma h / (ell^2 T), >= 0

# [physical]            # alternative to [parameters], units of the paper's Table 1
# ell = 200.0           # um
# mu = 1e5              # Pa min
# h = 5.0               # um
# T = 0.2               # kPa
# Lc = 50.0             # um
# zeta = -10.0          # kPa
# xi = 1.0              # Pa min um^-2
# gamma = 0.0           # mN/m

[initial]               # edge y = 1 - amplitude cos(k x) + sum_m a_m cos(m k x), 0 <= x <= pi/k
k = 0.5                 # wavenumber (> 0)
amplitude = 0.01        # L1(0)
modes = {}              # extra cosine modes, e.g. {"2" = 1e-3, "3" = -5e-4}
random_modes = 0        # number of random cosine modes m = 1..N added
random_amplitude = 1e-3 # their standard deviation
seed = 0                # random seed
# edge_file = "edge.csv" # user curve: two columns x, y from x = 0 to x = pi/k (replaces the above)

[mesh]
h_edge = "auto"         # element size on the edge; "auto" = clip(0.25/Lambda, 0.01, 0.05)
h_bulk = "auto"         # largest element size; "auto" = min(0.1, 5 h_edge)
grading = 0.3           # netgen grading in (0, 1]
bulk_growth = 0.5       # on remeshing, h_bulk * max(1, mean height)^bulk_growth (0 = fixed)
order = 2               # polynomial order (P2)
remesh_quality = 0.45   # remesh from the edge curve when element quality drops below this
tangential = "lagrangian"  # edge nodes move with u ("lagrangian"), or "vertical", "normal"

[time]
t_end = 10.0            # final time (dimensionless); or t_end_hours with [physical]
stepper = "rk45"        # rk45 (Dormand-Prince 5(4)), rk23 (Bogacki-Shampine 3(2)), heun21
rtol = 1e-5             # relative tolerance of the local error (edge positions)
atol = 1e-8             # absolute tolerance
dt_initial = 0.0        # 0 = automatic
dt_max = 0.0            # 0 = unlimited
max_steps = 0           # 0 = unlimited
wall_time_limit = 0.0   # seconds, 0 = unlimited
L1_max = 0.0            # stop when |L1| exceeds this, 0 = never

[contact]               # edge self-contact: a sulcus closing, fingers touching, an unresolved
                        # corner (monolayer.freeboundary.contact); topology change is not modelled
stop = true             # stop with a diagnosis at the first contact (false: record it and go on)
rel_distance = 2.0      # contact: non-neighbouring parts of the edge closer than this many h_edge
max_turn = 45.0         # a kink: the edge turns by more than this (degrees) at one point

[output]                # monolayer simulate CONFIG.toml --out DIR writes these into DIR
directory = "out"       # default DIR (relative to the config file); created if missing
n_outputs = 21          # output times linspace(0, t_end, n_outputs) ...
output_times = []       # ... unless listed here explicitly
timeseries = "timeseries.nc"   # diagnostics and edge curves at the output times
steps = "steps.nc"      # diagnostics at every accepted step ("" = none)
edges = ""              # separate file of edge curves x(t, point), y(t, point) ("" = none)
vtk = "fields"          # ParaView series fields.pvd + fields_NNNNNN.vtu ("" = none)
checkpoint_every_steps = 50      # checkpoint.npz every N accepted steps (0 = never) ...
checkpoint_every_seconds = 600.0 # ... and every M wall seconds (0 = never); resume with --resume
pictures = true         # edges.png and snapshot_final.png after the run
movie = true            # edges.mp4 and fields.mp4 after the run (GIF without ffmpeg)
progress = true         # tqdm progress bar
"""

_SCHEMA: dict[str, dict[str, tuple[type | tuple[type, ...], Any]]] = {
    "initial": {
        "k": ((int, float), 0.5),
        "amplitude": ((int, float), 0.01),
        "modes": (dict, {}),
        "random_modes": (int, 0),
        "random_amplitude": ((int, float), 1e-3),
        "seed": (int, 0),
        "edge_file": (str, ""),
    },
    "mesh": {
        "h_edge": ((int, float, str), "auto"),
        "h_bulk": ((int, float, str), "auto"),
        "grading": ((int, float), 0.3),
        "bulk_growth": ((int, float), 0.5),
        "order": (int, 2),
        "remesh_quality": ((int, float), 0.45),
        "tangential": (str, "lagrangian"),
    },
    "time": {
        "t_end": ((int, float), 10.0),
        "t_end_hours": ((int, float), 0.0),
        "stepper": (str, "rk45"),
        "rtol": ((int, float), 1e-5),
        "atol": ((int, float), 1e-8),
        "dt_initial": ((int, float), 0.0),
        "dt_max": ((int, float), 0.0),
        "max_steps": (int, 0),
        "wall_time_limit": ((int, float), 0.0),
        "L1_max": ((int, float), 0.0),
    },
    "contact": {
        "stop": (bool, True),
        "rel_distance": ((int, float), 2.0),
        "max_turn": ((int, float), 45.0),
    },
    "output": {
        "directory": (str, "out"),
        "n_outputs": (int, 21),
        "output_times": (list, []),
        "timeseries": (str, "timeseries.nc"),
        "steps": (str, "steps.nc"),
        "edges": (str, ""),
        "vtk": (str, "fields"),
        "checkpoint_every_steps": (int, 50),
        "checkpoint_every_seconds": ((int, float), 600.0),
        "pictures": (bool, True),
        "movie": (bool, True),
        "progress": (bool, True),
    },
}


@dataclass
class RunConfig:
    """A validated run configuration (see :data:`DEFAULT_CONFIG` for the meaning of keys)."""

    params: Parameters
    physical: PhysicalParameters | None
    initial: dict[str, Any]
    mesh: MeshSpec
    remesh_quality: float
    time: dict[str, Any]
    output: dict[str, Any]
    edge_points: np.ndarray | None = None
    source: str = ""
    extra: dict[str, Any] = field(default_factory=dict)
    tangential: str = _SCHEMA["mesh"]["tangential"][1]
    contact: dict[str, Any] = field(
        default_factory=lambda: {key: default for key, (_, default) in _SCHEMA["contact"].items()}
    )

    @property
    def t_end(self) -> float:
        return float(self.time["t_end"])

    def output_times(self) -> np.ndarray:
        times = self.output["output_times"]
        if times:
            return np.asarray(times, float)
        return np.linspace(0.0, self.t_end, self.output["n_outputs"])

    def simulation_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of :class:`~monolayer.freeboundary.Simulation`."""
        tm = self.time
        ini = self.initial

        def opt(value: float) -> float | None:
            return float(value) if value > 0 else None

        kw: dict[str, Any] = {
            "k": float(ini["k"]),
            "amplitude": float(ini["amplitude"]),
            "modes": {int(m): float(a) for m, a in ini["modes"].items()},
            "random_modes": int(ini["random_modes"]),
            "random_amplitude": float(ini["random_amplitude"]),
            "seed": int(ini["seed"]),
            "mesh": self.mesh,
            "stepper": tm["stepper"],
            "rtol": float(tm["rtol"]),
            "atol": float(tm["atol"]),
            "dt_initial": opt(tm["dt_initial"]),
            "dt_max": opt(tm["dt_max"]),
            "remesh_quality": self.remesh_quality,
            "tangential": self.tangential,
            "max_steps": int(tm["max_steps"]) or None,
            "wall_time_limit": opt(tm["wall_time_limit"]),
            "L1_max": opt(tm["L1_max"]),
        }
        if self.edge_points is not None:
            kw["edge"] = self.edge_points
        return kw


def _err(where: str, msg: str) -> ValueError:
    return ValueError(f"{where}: {msg}")


def _table(data: dict[str, Any], name: str, where: str) -> dict[str, Any]:
    schema = _SCHEMA[name]
    table = data.get(name, {})
    if not isinstance(table, dict):
        raise _err(where, f"[{name}] must be a table")
    unknown = sorted(set(table) - set(schema))
    if unknown:
        raise _err(
            where,
            f"unknown key(s) {', '.join(map(repr, unknown))} in [{name}]; "
            f"allowed: {', '.join(schema)}",
        )
    out = {}
    for key, (types, default) in schema.items():
        value = table.get(key, default)
        if isinstance(value, bool) and bool not in (
            types if isinstance(types, tuple) else (types,)
        ):
            raise _err(where, f"[{name}] {key} must be {_names(types)}, got a boolean")
        if not isinstance(value, types):
            raise _err(where, f"[{name}] {key} must be {_names(types)}, got {value!r}")
        if isinstance(value, float) and not math.isfinite(value):
            raise _err(where, f"[{name}] {key} must be finite, got {value!r}")
        out[key] = value
    return out


def _names(types: type | tuple[type, ...]) -> str:
    ts = types if isinstance(types, tuple) else (types,)
    names = {
        int: "a number",
        float: "a number",
        str: "a string",
        dict: "a table",
        list: "a list",
        bool: "true or false",
    }
    return " or ".join(sorted({names[t] for t in ts}))


def _positive(where: str, table: str, key: str, value: float, strict: bool = True) -> None:
    if (value <= 0) if strict else (value < 0):
        rel = "> 0" if strict else ">= 0"
        raise _err(where, f"[{table}] {key} must be {rel}, got {value!r}")


def parse_config(
    data: dict[str, Any], where: str = "config", base: Path | None = None
) -> RunConfig:
    """Validate a configuration mapping (as read from TOML)."""
    known = {"parameters", "physical", *_SCHEMA}
    unknown = sorted(set(data) - known)
    if unknown:
        raise _err(
            where,
            f"unknown table(s) {', '.join(map(repr, unknown))}; "
            f"allowed: {', '.join(sorted(known))}",
        )
    physical = None
    try:
        if "physical" in data:
            if "parameters" in data:
                raise _err(where, "give either [parameters] or [physical], not both")
            physical = PhysicalParameters.from_dict(data["physical"])
            params = physical.to_dimensionless()
        else:
            params = Parameters.from_dict(
                data.get("parameters", {"Lambda": 1.0, "beta": 0.1, "alpha": 0.0})
            )
    except TypeError as exc:
        raise _err(where, f"parameters: {exc}") from None
    except ValueError as exc:
        raise _err(where, str(exc)) from None
    ini = _table(data, "initial", where)
    msh = _table(data, "mesh", where)
    tm = _table(data, "time", where)
    out = _table(data, "output", where)
    contact = _table(data, "contact", where)
    _positive(where, "contact", "rel_distance", contact["rel_distance"])
    if not (0 < contact["max_turn"] <= 180):
        raise _err(
            where, f"[contact] max_turn must be in (0, 180] degrees, got {contact['max_turn']}"
        )

    _positive(where, "initial", "k", ini["k"])
    for m, a in ini["modes"].items():
        try:
            mi = int(m)
        except ValueError:
            raise _err(where, f"[initial] modes keys must be integers, got {m!r}") from None
        if mi < 1 or not isinstance(a, int | float) or isinstance(a, bool):
            raise _err(
                where, f"[initial] modes needs integer m >= 1 and numeric a_m, got {m}={a!r}"
            )
    _positive(where, "initial", "random_modes", ini["random_modes"], strict=False)
    if abs(ini["amplitude"]) >= 0.5:
        raise _err(where, f"[initial] amplitude must be |L1(0)| < 0.5, got {ini['amplitude']!r}")
    edge_points = None
    if ini["edge_file"]:
        path = Path(ini["edge_file"])
        if base is not None and not path.is_absolute():
            path = base / path
        try:
            edge_points = np.loadtxt(
                path, delimiter=None if path.suffix != ".csv" else ",", ndmin=2
            )
        except OSError:
            raise _err(where, f"[initial] edge_file {str(path)!r} cannot be read") from None
        if edge_points.shape[1] != 2 or len(edge_points) < 3:
            raise _err(where, "[initial] edge_file must have two columns x, y and >= 3 rows")
        width = math.pi / ini["k"]
        if abs(edge_points[0, 0]) > 1e-6 or abs(edge_points[-1, 0] - width) > 1e-6 * width:
            raise _err(where, f"[initial] edge_file must run from x = 0 to x = pi/k = {width:g}")

    h_edge = msh["h_edge"]
    if isinstance(h_edge, str):
        if h_edge != "auto":
            raise _err(where, f'[mesh] h_edge must be a number or "auto", got {h_edge!r}')
        h_edge = default_edge_h(params.Lambda)
    h_bulk = msh["h_bulk"]
    if isinstance(h_bulk, str):
        if h_bulk != "auto":
            raise _err(where, f'[mesh] h_bulk must be a number or "auto", got {h_bulk!r}')
        h_bulk = max(float(h_edge), min(0.1, 5.0 * float(h_edge)))  # as mesh.default_mesh
    try:
        spec = MeshSpec(
            float(h_edge),
            float(h_bulk),
            float(msh["grading"]),
            int(msh["order"]),
            bulk_growth=float(msh["bulk_growth"]),
        )
    except ValueError as exc:
        raise _err(where, f"[mesh] {exc}") from None
    if not (0 < msh["remesh_quality"] < 1):
        raise _err(where, f"[mesh] remesh_quality must be in (0, 1), got {msh['remesh_quality']}")
    from monolayer.freeboundary.simulation import TANGENTIAL_MOTIONS

    if msh["tangential"] not in TANGENTIAL_MOTIONS:
        raise _err(
            where,
            f"[mesh] tangential must be one of {', '.join(TANGENTIAL_MOTIONS)}, "
            f"got {msh['tangential']!r}",
        )

    if tm["t_end_hours"] > 0:
        if physical is None:
            raise _err(where, "[time] t_end_hours needs a [physical] table")
        tm["t_end"] = tm["t_end_hours"] / physical.time_scale
    _positive(where, "time", "t_end", tm["t_end"])
    if tm["stepper"] not in STEPPERS:
        raise _err(
            where, f"[time] stepper must be one of {', '.join(STEPPERS)}, got {tm['stepper']!r}"
        )
    for key in ("rtol", "atol"):
        _positive(where, "time", key, tm[key])
    for key in ("dt_initial", "dt_max", "max_steps", "wall_time_limit", "L1_max"):
        _positive(where, "time", key, tm[key], strict=False)

    for key in ("checkpoint_every_steps", "checkpoint_every_seconds"):
        _positive(where, "output", key, out[key], strict=False)
    for key in ("timeseries", "steps", "edges", "vtk"):
        name = out[key]
        if name and (Path(name).name != name or name in (".", "..")):
            raise _err(where, f"[output] {key} must be a file name in the directory, got {name!r}")
    if not out["timeseries"]:
        raise _err(where, "[output] timeseries must name a file (resume and pictures need it)")
    if out["n_outputs"] < 2:
        raise _err(where, "[output] n_outputs must be >= 2")
    times = out["output_times"]
    if times:
        if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in times):
            raise _err(where, "[output] output_times must be a list of numbers")
        if min(times) < 0 or max(times) > tm["t_end"] * (1 + 1e-12):
            raise _err(where, "[output] output_times must lie in [0, t_end]")
    return RunConfig(
        params,
        physical,
        ini,
        spec,
        float(msh["remesh_quality"]),
        tm,
        out,
        edge_points,
        where,
        tangential=msh["tangential"],
        contact=contact,
    )


def load_config(path: str | Path) -> RunConfig:
    """Read and validate a TOML run configuration (raises ``ValueError`` on any problem)."""
    path = Path(path)
    try:
        with path.open("rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise ValueError(f"config file {str(path)!r} does not exist") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"config file {str(path)!r} is not valid TOML: {exc}") from None
    return parse_config(data, where=str(path), base=path.parent)
