"""Shared pieces of the CLI subcommands: parameter options, ranges, output."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

from monolayer.numerics.limits import DEFAULT_MAX_POINTS, check_size, max_points
from monolayer.parameters import Parameters, PhysicalParameters, load_parameters

#: The flags ``--physical`` replaces (an explicit one next to it is a conflict).
PARAMETER_FLAGS = ("Lambda", "beta", "alpha", "Ca")


def add_parameter_options(
    parser: argparse.ArgumentParser, *, alpha: bool = True, ca: bool = True
) -> None:
    """``--Lambda --beta --alpha --Ca`` (dimensionless) or ``--physical FILE.toml``."""
    group = parser.add_argument_group("parameters (dimensionless, or --physical)")
    group.add_argument("--Lambda", type=float, help="ell / L_c (>= 0)")
    group.add_argument("--beta", type=float, help="xi ell^2 / mu (>= 0)")
    if alpha:
        group.add_argument(
            "--alpha",
            type=float,
            default=None,
            help="zeta h / (ell T); contractile < 0 (default 0)",
        )
    if ca:
        group.add_argument(
            "--Ca", type=float, default=None, help="gamma h / (ell^2 T) >= 0 (default 0)"
        )
    group.add_argument(
        "--physical",
        metavar="FILE.toml",
        help="read physical parameters ([physical] table) or a [parameters] "
        "table from a TOML file instead of the flags (not together with them)",
    )


def add_max_points_option(parser: argparse.ArgumentParser, what: str) -> None:
    """``--max-points N``: the size limit of the command's grid (see ``numerics.limits``)."""
    parser.add_argument(
        "--max-points",
        type=int,
        metavar="N",
        default=None,
        help=f"refuse {what} of more than N values before allocating them (default "
        f"$MONOLAYER_MAX_POINTS or {DEFAULT_MAX_POINTS:,})",
    )


def point_limit(args: argparse.Namespace) -> int:
    """The grid-size limit of this call: ``--max-points``, the environment or the default."""
    return max_points(getattr(args, "max_points", None))


def refuse_conflicts(args: argparse.Namespace, names: tuple[str, ...] = PARAMETER_FLAGS) -> None:
    """``--physical`` with an explicit parameter flag is refused, never silently resolved."""
    given = [f"--{n}" for n in names if getattr(args, n, None) is not None]
    if getattr(args, "physical", None) and given:
        raise ValueError(
            f"--physical {args.physical} and {', '.join(given)} both set the parameters; "
            "give one or the other"
        )


def parameters_from_args(args: argparse.Namespace) -> tuple[Parameters, PhysicalParameters | None]:
    """Validated parameters from the options (ValueError with a clear message otherwise)."""
    refuse_conflicts(args)
    if getattr(args, "physical", None) is not None:
        return load_parameters(args.physical)
    missing = [name for name in ("Lambda", "beta") if getattr(args, name) is None]
    if missing:
        raise ValueError(f"give --{' and --'.join(missing)} (or --physical FILE.toml)")
    alpha = getattr(args, "alpha", None)
    Ca = getattr(args, "Ca", None)
    return Parameters(
        args.Lambda, args.beta, 0.0 if alpha is None else alpha, 0.0 if Ca is None else Ca
    ), None


def check_output_file(path: str | None, option: str) -> Path | None:
    """Refuse an output file path that cannot be written, before any work is done.

    An empty string, an existing directory, a path below a regular file or in a folder
    that cannot be written is a ``ValueError`` naming the option and the path. Missing
    parent folders are fine (the writers create them).
    """
    if path is None:
        return None
    if not str(path).strip():
        raise ValueError(f"{option}: empty file name")
    target = Path(path)
    if target.is_dir():
        raise ValueError(f"{option} {str(target)!r} is a directory, expected a file name")
    _check_parent(target, option)
    return target


def check_output_dir(path: str | None, option: str) -> Path | None:
    """Like :func:`check_output_file` for an output folder (it must not be a file)."""
    if path is None:
        return None
    if not str(path).strip():
        raise ValueError(f"{option}: empty folder name")
    target = Path(path)
    if target.exists() and not target.is_dir():
        raise ValueError(f"{option} {str(target)!r} is a file, expected a folder")
    _check_parent(target, option)
    return target


def _check_parent(target: Path, option: str) -> None:
    parent = target.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise ValueError(f"{option} {str(target)!r}: {str(parent)!r} is a file, not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ValueError(f"{option} {str(target)!r}: folder {str(parent)!r} is not writable")


def parse_range(
    text: str,
    *,
    log: bool = False,
    name: str = "range",
    positive: bool = False,
    limit: int | None = None,
) -> np.ndarray:
    """``START:STOP:NUM`` (linear, or log-spaced with ``log``), a comma list, or a number.

    ``NUM`` above ``limit`` (default: :func:`~monolayer.numerics.limits.max_points`) is
    refused before anything is allocated.
    """
    limit = max_points() if limit is None else limit
    try:
        if ":" in text:
            parts = text.split(":")
            if len(parts) != 3:
                raise ValueError
            start, stop, num = float(parts[0]), float(parts[1]), int(parts[2])
            if num < 1:
                raise ValueError
            if not (math.isfinite(start) and math.isfinite(stop)):
                raise ValueError(f"--{name}: values must be finite, got {text!r}")
            check_size(f"--{name} {text}", (num,), limit)
            if log:
                if start <= 0 or stop <= 0:
                    raise ValueError(f"--{name}: a log range needs positive ends, got {text!r}")
                values = np.geomspace(start, stop, num)
            else:
                values = np.linspace(start, stop, num)
        else:
            values = np.array([float(v) for v in text.split(",")])
    except ValueError as exc:
        if str(exc).startswith("--"):
            raise
        raise ValueError(
            f"--{name}: expected START:STOP:NUM or a comma list, got {text!r}"
        ) from None
    if not np.all(np.isfinite(values)):
        raise ValueError(f"--{name}: values must be finite")
    if positive and np.any(values <= 0):
        raise ValueError(f"--{name}: values must be > 0")
    return values


def emit_json(payload: dict[str, Any]) -> None:
    """Print a JSON object (NaN/inf become null)."""

    def clean(v: Any) -> Any:
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        if isinstance(v, np.ndarray):
            return clean(v.tolist())
        if isinstance(v, (np.floating, float)):
            return None if not math.isfinite(float(v)) else float(v)
        if isinstance(v, np.integer):
            return int(v)
        return v

    json.dump(clean(payload), sys.stdout, indent=2)
    sys.stdout.write("\n")


def print_table(rows: list[tuple[str, Any, str]]) -> None:
    """Aligned ``name  value  unit`` lines."""
    width = max(len(r[0]) for r in rows)
    for name, value, unit in rows:
        if isinstance(value, float):
            text = "nan" if not math.isfinite(value) else f"{value:.10g}"
        else:
            text = str(value)
        print(f"{name:<{width}}  {text}{('  ' + unit) if unit else ''}")
