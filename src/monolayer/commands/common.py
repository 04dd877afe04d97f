"""Shared pieces of the CLI subcommands: parameter options, ranges, output."""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

import numpy as np

from monolayer.parameters import Parameters, PhysicalParameters, load_parameters


def add_parameter_options(
    parser: argparse.ArgumentParser, *, alpha: bool = True, ca: bool = True
) -> None:
    """``--Lambda --beta --alpha --Ca`` (dimensionless) or ``--physical FILE.toml``."""
    group = parser.add_argument_group("parameters (dimensionless, or --physical)")
    group.add_argument("--Lambda", type=float, help="ell / L_c (>= 0)")
    group.add_argument("--beta", type=float, help="xi ell^2 / mu (>= 0)")
    if alpha:
        group.add_argument(
            "--alpha", type=float, default=0.0, help="zeta h / (ell T); contractile < 0 (default 0)"
        )
    if ca:
        group.add_argument(
            "--Ca", type=float, default=0.0, help="gamma h / (ell^2 T) >= 0 (default 0)"
        )
    group.add_argument(
        "--physical",
        metavar="FILE.toml",
        help="read physical parameters ([physical] table) or a [parameters] "
        "table from a TOML file instead of the flags",
    )


def parameters_from_args(args: argparse.Namespace) -> tuple[Parameters, PhysicalParameters | None]:
    """Validated parameters from the options (ValueError with a clear message otherwise)."""
    if getattr(args, "physical", None):
        return load_parameters(args.physical)
    missing = [name for name in ("Lambda", "beta") if getattr(args, name) is None]
    if missing:
        raise ValueError(f"give --{' and --'.join(missing)} (or --physical FILE.toml)")
    return Parameters(
        args.Lambda, args.beta, getattr(args, "alpha", 0.0), getattr(args, "Ca", 0.0)
    ), None


def parse_range(
    text: str, *, log: bool = False, name: str = "range", positive: bool = False
) -> np.ndarray:
    """``START:STOP:NUM`` (linear, or log-spaced with ``log``), a comma list, or a number."""
    try:
        if ":" in text:
            parts = text.split(":")
            if len(parts) != 3:
                raise ValueError
            start, stop, num = float(parts[0]), float(parts[1]), int(parts[2])
            if num < 1:
                raise ValueError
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
