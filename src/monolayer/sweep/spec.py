"""Sweep specifications: parse and validate a sweep file (TOML) or the API's arguments.

A sweep file names the job kind, the fixed parameters and the swept ones::

    kind = "most_unstable"          # any registered kind (monolayer sweep --list-kinds)
    combine = "grid"                # "grid" (outer product, default) or "zip"

    [fixed]
    Ca = 0.0

    [swept]
    Lambda = [1, 2, 4, 8]                          # a list of values
    beta = {start = 0, stop = 3.2, num = 9}        # linspace, both ends included
    alpha = {start = 0, stop = -1, step = -0.5}    # arange, stop included
    # {start = 0.1, stop = 10, num = 5, scale = "log"} gives log-spaced values

Everything is checked before any job starts: unknown keys and parameters, empty ranges,
wrong types, an unknown kind, a parameter both fixed and swept, zip lists of unequal
length, and the kind's own check of every point (e.g. ``Lambda >= 0``). The first problem
found raises :class:`SweepSpecError`, whose message names the file and line.
"""

from __future__ import annotations

import itertools
import math
import numbers
import os
import re
import tomllib
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from monolayer.numerics.limits import check_size, max_points
from monolayer.numerics.limits import max_jobs as job_limit
from monolayer.sweep.kinds import Kind, get_kind

__all__ = ["Sweep", "SweepSpecError", "check_sweep", "load_sweep", "expand_range"]

TOP_LEVEL_KEYS = ("kind", "combine", "format", "description", "fixed", "swept")
COMBINE = ("grid", "zip")
FORMATS = ("netcdf", "zarr")
RANGE_KEYS = ("start", "stop", "num", "step", "scale")


class SweepSpecError(ValueError):
    """A sweep file or sweep arguments are invalid; the message names the line or key."""


@dataclass(frozen=True)
class Sweep:
    """A validated sweep: a kind, fixed inputs and swept values.

    Build with :func:`load_sweep` (file) or :meth:`Sweep.build` (Python values).

    Attributes
    ----------
    kind : str
        Registered kind name.
    fixed : dict
        Fixed inputs as given (coerced to the kind's types).
    swept : dict of str to tuple
        Swept values per parameter, in file order (the dataset's dimension order).
    combine : {"grid", "zip"}
        Outer product of the swept lists, or element-wise pairing.
    format : {"netcdf", "zarr"}
        Format of the assembled dataset.
    description : str
        Free text copied to the dataset's attributes.
    source : str
        The sweep file's content (generated TOML for API sweeps).
    path : str or None
        The sweep file, if any.
    """

    kind: str
    fixed: dict[str, Any]
    swept: dict[str, tuple[Any, ...]]
    combine: str = "grid"
    format: str = "netcdf"
    description: str = ""
    source: str = field(default="", compare=False)
    path: str | None = field(default=None, compare=False)

    def __repr__(self) -> str:
        swept = ", ".join(f"{k}[{len(v)}]" for k, v in self.swept.items())
        return f"Sweep({self.kind!r}, {self.combine}: {swept}; {self.n_jobs} jobs)"

    # -- construction ------------------------------------------------------------------

    @classmethod
    def build(
        cls,
        kind: str,
        fixed: Mapping[str, Any] | None = None,
        swept: Mapping[str, Any] | None = None,
        *,
        combine: str = "grid",
        format: str = "netcdf",
        description: str = "",
        max_jobs: int | None = None,
    ) -> Sweep:
        """Validate Python values (as the TOML tables would hold them) into a sweep.

        ``swept`` values are sequences, NumPy arrays or range dicts
        (``{"start": 0, "stop": 3.2, "num": 9}``).
        """
        table: dict[str, Any] = {"kind": kind, "combine": combine, "format": format}
        if description:
            table["description"] = description
        table["fixed"] = dict(fixed or {})
        table["swept"] = {name: _plain(values) for name, values in (swept or {}).items()}
        return _validate(table, _Locator(None, None), max_jobs=max_jobs)

    # -- points ------------------------------------------------------------------------

    @property
    def kind_info(self) -> Kind:
        return get_kind(self.kind)

    @property
    def dims(self) -> tuple[str, ...]:
        """Dataset dimensions: the swept names (grid) or ``("point",)`` (zip)."""
        return tuple(self.swept) if self.combine == "grid" else ("point",)

    @property
    def shape(self) -> tuple[int, ...]:
        lengths = [len(v) for v in self.swept.values()]
        if self.combine == "grid":
            return tuple(lengths)
        return (lengths[0] if lengths else 1,)

    @property
    def n_jobs(self) -> int:
        return math.prod(self.shape)

    @property
    def inputs(self) -> dict[str, Any]:
        """Every non-swept input of the kind: the fixed ones and the defaults."""
        info = self.kind_info
        out = {p.name: p.default for p in info.parameters.values() if not p.required}
        out.update(self.fixed)
        return {name: value for name, value in out.items() if name not in self.swept}

    def swept_points(self) -> Iterator[dict[str, Any]]:
        """The swept values of each job, in C order of :attr:`shape`."""
        names = list(self.swept)
        if self.combine == "grid":
            combos: Iterator[tuple[Any, ...]] = itertools.product(*self.swept.values())
        else:
            combos = zip(*self.swept.values(), strict=True)
        for values in combos:
            yield dict(zip(names, values, strict=True))

    def points(self) -> Iterator[dict[str, Any]]:
        """The complete input of each job (fixed, swept and defaults), in C order."""
        info = self.kind_info
        for swept in self.swept_points():
            yield info.complete({**self.fixed, **swept})


def load_sweep(path: str | os.PathLike[str], *, max_jobs: int | None = None) -> Sweep:
    """Read and validate a sweep file.

    A sweep of more than ``max_jobs`` jobs (default ``$MONOLAYER_MAX_JOBS`` or 100 000) or
    with a range of more than ``$MONOLAYER_MAX_POINTS`` values is refused before any point
    is built.

    Raises
    ------
    SweepSpecError
        For any problem, with ``FILE:LINE:`` in the message where the line is known.
    FileNotFoundError
        If the file does not exist.
    """
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        found = re.search(r"line (\d+)", str(exc))
        line = found.group(1) if found else None
        if line is None and "end of document" in str(exc):
            line = str(max(1, len(text.splitlines())))
        where = f"{path}:{line}" if line else str(path)
        raise SweepSpecError(f"{where}: not valid TOML: {exc}") from None
    sweep = _validate(table, _Locator(str(path), text), max_jobs=max_jobs)
    return _replace(sweep, source=text, path=str(path))


def expand_range(spec: Mapping[str, Any], *, limit: int | None = None) -> list[float | int]:
    """Values of a range table ``{start, stop, num | step[, scale]}``; both ends included.

    A range of more than ``limit`` values (default
    :func:`~monolayer.numerics.limits.max_points`) is refused before it is built.

    Raises
    ------
    ValueError
        For a missing or unknown key, a wrong type, or a range with no values.
    """
    unknown = [k for k in spec if k not in RANGE_KEYS]
    if unknown:
        raise ValueError(
            f"unknown range key {unknown[0]!r} (allowed: start, stop, num or step, scale)"
        )
    for key in ("start", "stop"):
        if key not in spec:
            raise ValueError(f"range needs {key!r} (and 'num' or 'step')")
        if not _is_real(spec[key]):
            raise ValueError(f"range {key!r} must be a number, got {spec[key]!r}")
        if not math.isfinite(spec[key]):
            raise ValueError(f"range {key!r} must be finite, got {spec[key]!r}")
    if ("num" in spec) == ("step" in spec):
        raise ValueError("range needs exactly one of 'num' and 'step'")
    scale = spec.get("scale", "linear")
    if scale not in ("linear", "log"):
        raise ValueError(f'range \'scale\' must be "linear" or "log", got {scale!r}')
    start, stop = spec["start"], spec["stop"]
    if "num" in spec:
        num = spec["num"]
        if isinstance(num, bool) or not isinstance(num, int):
            raise ValueError(f"range 'num' must be an integer, got {num!r}")
        if num < 1:
            raise ValueError(f"empty range: 'num' = {num}")
        check_size("the range", (num,), max_points(limit))
        if num == 1:
            return [start]
        if scale == "log":
            if start <= 0 or stop <= 0:
                raise ValueError("a log range needs start > 0 and stop > 0")
            a, b = math.log(start), math.log(stop)
            return [_round(math.exp(a + (b - a) * i / (num - 1))) for i in range(num)]
        return [_round(start + (stop - start) * i / (num - 1)) for i in range(num)]
    step = spec["step"]
    if scale == "log":
        raise ValueError("a log range takes 'num', not 'step'")
    if not _is_real(step):
        raise ValueError(f"range 'step' must be a number, got {step!r}")
    if step == 0:
        raise ValueError("range 'step' must not be 0")
    for key, value in (("start", start), ("stop", stop), ("step", step)):
        if not math.isfinite(value):
            raise ValueError(f"range {key!r} must be finite, got {value!r}")
    count = math.floor((stop - start) / step + 1e-9) + 1
    if count < 1:
        raise ValueError(f"empty range: no values from {start} to {stop} by {step}")
    check_size("the range", (count,), max_points(limit))
    integral = all(isinstance(v, int) for v in (start, stop, step))
    return [start + i * step if integral else _round(start + i * step) for i in range(count)]


def _range_length(spec: Mapping[str, Any]) -> int:
    """The number of values of a range table, without building them (0 where the table is
    malformed: :func:`expand_range` then says what is wrong)."""
    start, stop = spec.get("start"), spec.get("stop")
    if not (_is_real(start) and _is_real(stop) and math.isfinite(start) and math.isfinite(stop)):
        return 0
    num, step = spec.get("num"), spec.get("step")
    if isinstance(num, int) and not isinstance(num, bool) and step is None:
        return max(num, 0)
    if _is_real(step) and num is None and step != 0 and math.isfinite(step):
        return max(math.floor((stop - start) / step + 1e-9) + 1, 0)
    return 0


# ---------------------------------------------------------------------------------------


def _is_real(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _round(value: float) -> float:
    """Drop floating-point noise (0.30000000000000004 -> 0.3): 12 significant digits."""
    return float(f"{value:.12g}")


def _plain(values: Any) -> Any:
    """API values to TOML-like ones: arrays and tuples to lists, NumPy scalars to Python."""
    if isinstance(values, Mapping):
        return {k: _plain(v) for k, v in values.items()}
    if hasattr(values, "tolist"):
        return values.tolist()
    if isinstance(values, tuple | range):
        return list(values)
    return values


def _replace(sweep: Sweep, **changes: Any) -> Sweep:
    from dataclasses import replace

    return replace(sweep, **changes)


class _Locator:
    """Finds the line of a key in the sweep file text, to prefix error messages."""

    def __init__(self, path: str | None, text: str | None) -> None:
        self.path = path
        self.lines = text.splitlines() if text is not None else None

    def line(self, table: str | None, key: str | None = None) -> int | None:
        if self.lines is None:
            return None
        current: str | None = None
        header = re.compile(r"^\s*\[\s*([A-Za-z0-9_.\"' -]+?)\s*\]\s*(#.*)?$")
        for number, raw in enumerate(self.lines, start=1):
            m = header.match(raw)
            if m:
                current = m.group(1).replace('"', "").replace("'", "")
                if key is None and current == table:
                    return number
                if table is not None and key is not None and current == f"{table}.{key}":
                    return number
                continue
            if key is None:
                continue
            name = re.escape(key)
            if current == table and re.match(rf"^\s*[\"']?{name}[\"']?\s*=", raw):
                return number
            if current is None and table is not None:
                if re.match(rf"^\s*{re.escape(table)}\s*\.\s*[\"']?{name}[\"']?\s*=", raw):
                    return number
        if key is not None and table is not None:
            return self.line(table)  # the table's header, if the key is not found
        return None

    def error(self, message: str, table: str | None, key: str | None = None) -> SweepSpecError:
        if self.lines is None:  # API: name the argument
            if table is None:
                where = f"{key}" if key else "sweep"
            else:
                where = f"{table}[{key!r}]" if key else table
            return SweepSpecError(f"{where}: {message}")
        line = self.line(table, key)
        return SweepSpecError(
            f"{self.path}:{line}: {message}" if line else f"{self.path}: {message}"
        )


def _validate(table: dict[str, Any], loc: _Locator, *, max_jobs: int | None = None) -> Sweep:
    for key in table:
        if key not in TOP_LEVEL_KEYS:
            raise loc.error(
                f"unknown key {key!r} (allowed: {', '.join(TOP_LEVEL_KEYS)})",
                None if not isinstance(table[key], dict) else key,
                None if isinstance(table[key], dict) else key,
            )
    if "kind" not in table:
        raise loc.error('missing key "kind" (the job kind, e.g. kind = "critical_alpha")', None)
    kind_name = table["kind"]
    if not isinstance(kind_name, str):
        raise loc.error(f"'kind' must be a string, got {kind_name!r}", None, "kind")
    try:
        kind = get_kind(kind_name)
    except ValueError as exc:
        raise loc.error(str(exc), None, "kind") from None
    combine = table.get("combine", "grid")
    if combine not in COMBINE:
        raise loc.error(f'\'combine\' must be "grid" or "zip", got {combine!r}', None, "combine")
    fmt = table.get("format", "netcdf")
    if fmt not in FORMATS:
        raise loc.error(f'\'format\' must be "netcdf" or "zarr", got {fmt!r}', None, "format")
    description = table.get("description", "")
    if not isinstance(description, str):
        raise loc.error("'description' must be a string", None, "description")
    raw_fixed = table.get("fixed", {})
    raw_swept = table.get("swept", {})
    for name, value in (("fixed", raw_fixed), ("swept", raw_swept)):
        if not isinstance(value, dict):
            raise loc.error(f"'{name}' must be a table ([{name}]), got {value!r}", None, name)

    def check_name(name: str, where: str) -> None:
        if name not in kind.parameters and not kind.extra:
            raise loc.error(
                f"unknown parameter {name!r} for kind {kind.name!r} "
                f"(it takes {', '.join(kind.parameters)})",
                where,
                name,
            )

    def coerce(name: str, value: Any, where: str, what: str) -> Any:
        param = kind.parameters.get(name)
        try:
            if param is None:
                from monolayer.sweep.kinds import KindParameter

                return KindParameter(name).coerce(value)
            return param.coerce(value)
        except ValueError as exc:
            raise loc.error(f"{what} {name!r} {exc}", where, name) from None

    fixed: dict[str, Any] = {}
    for name, value in raw_fixed.items():
        check_name(name, "fixed")
        fixed[name] = coerce(name, value, "fixed", "fixed parameter")

    swept: dict[str, tuple[Any, ...]] = {}
    for name, spec in raw_swept.items():
        check_name(name, "swept")
        if name in fixed:
            raise loc.error(f"parameter {name!r} is both fixed and swept", "swept", name)
        if isinstance(spec, dict):
            try:
                # every value of a range is at least one job: a range longer than the job
                # limit is refused before its values are built (1e7 of them take ~20 s)
                check_size(
                    "the range (a job per value)",
                    (_range_length(spec),),
                    job_limit(max_jobs),
                    option="--max-jobs",
                )
                values = expand_range(spec)
            except ValueError as exc:
                raise loc.error(f"swept parameter {name!r}: {exc}", "swept", name) from None
        elif isinstance(spec, list):
            values = spec
            if not values:
                raise loc.error(f"swept parameter {name!r}: empty list", "swept", name)
        else:
            raise loc.error(
                f"swept parameter {name!r} must be a list or a range table "
                f"{{start, stop, num}}, got {spec!r}",
                "swept",
                name,
            )
        try:
            check_size(f"swept parameter {name!r}", (len(values),), max_points())
        except ValueError as exc:
            raise loc.error(str(exc), "swept", name) from None
        coerced = tuple(coerce(name, v, "swept", "swept parameter") for v in values)
        if combine == "grid" and len(set(coerced)) != len(coerced):
            dup = next(v for v in coerced if coerced.count(v) > 1)
            raise loc.error(f"swept parameter {name!r}: value {dup!r} repeats", "swept", name)
        swept[name] = coerced

    missing = [
        p.name
        for p in kind.parameters.values()
        if p.required and p.name not in fixed and p.name not in swept
    ]
    if missing:
        raise loc.error(
            f"kind {kind.name!r} needs parameter(s) {', '.join(map(repr, missing))}: "
            "give them under [fixed] or [swept]",
            None,
            "kind",
        )
    if combine == "zip":
        lengths = {name: len(v) for name, v in swept.items()}
        if len(set(lengths.values())) > 1:
            detail = ", ".join(f"{k}: {n}" for k, n in lengths.items())
            raise loc.error(
                f'combine = "zip" needs swept lists of equal length, got {detail}',
                None,
                "combine",
            )
        rows = list(zip(*swept.values(), strict=True))
        if len(set(rows)) != len(rows):
            raise loc.error('combine = "zip": a point repeats', None, "combine")

    sweep = Sweep(kind.name, fixed, swept, combine, fmt, description)
    try:  # before any point is built: a 10^5 x 10^5 grid is refused at once
        check_size("the sweep", sweep.shape, job_limit(max_jobs), option="--max-jobs")
    except ValueError as exc:
        raise loc.error(str(exc), None, "combine" if "combine" in table else None) from None
    _check_points(sweep, kind, loc)
    if loc.lines is None:
        sweep = _replace(sweep, source=_to_toml(sweep))
    return sweep


def check_sweep(sweep: Sweep, *, max_jobs: int | None = None) -> None:
    """Check a sweep up front: its size, then the kind's check of every point.

    :func:`load_sweep` and :meth:`Sweep.build` already do this; the runner calls it again
    before any job starts (a :class:`Sweep` may also be built directly). The first bad
    point raises :class:`SweepSpecError` naming the point and the parameter.
    """
    loc = _Locator(sweep.path, sweep.source if sweep.path else None)
    try:
        check_size("the sweep", sweep.shape, job_limit(max_jobs), option="--max-jobs")
    except ValueError as exc:
        raise loc.error(str(exc), None, None) from None
    _check_points(sweep, get_kind(sweep.kind), loc)


def _check_points(sweep: Sweep, kind: Kind, loc: _Locator) -> None:
    """Run the kind's check on every point; point at the parameter the error names."""
    if kind.check is None:
        return
    for point in sweep.points():
        try:
            kind.validate_point(point)
        except ValueError as exc:
            m = re.search(r"parameter '(\w+)'", str(exc))
            name = m.group(1) if m else None
            where = "swept" if name in sweep.swept else "fixed" if name in sweep.fixed else None
            swept = ", ".join(f"{k} = {point[k]!r}" for k in sweep.swept)
            at = f" at {swept}" if swept else ""
            raise loc.error(f"invalid point{at}: {exc}", where, name if where else "kind") from None


def _to_toml(sweep: Sweep) -> str:
    """The sweep as TOML text (provenance of sweeps built from Python)."""
    import tomli_w

    doc: dict[str, Any] = {"kind": sweep.kind, "combine": sweep.combine}
    if sweep.format != "netcdf":
        doc["format"] = sweep.format
    if sweep.description:
        doc["description"] = sweep.description
    doc["fixed"] = dict(sweep.fixed)
    doc["swept"] = {k: list(v) for k, v in sweep.swept.items()}
    return tomli_w.dumps(doc)
