"""``monolayer base-flow`` and ``monolayer critical-alpha``."""

from __future__ import annotations

import argparse

import numpy as np

from monolayer.baseflow import critical_alpha, edge_speed, long_time_speed, wetting_state
from monolayer.commands.common import (
    add_parameter_options,
    emit_json,
    parameters_from_args,
    print_table,
)


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "base-flow",
        help="flat-front edge speed, critical contractility, wetting state",
        description="Flat-front base flow at half-width L0: edge speed u0(L0), alpha_c, "
        "spreading/retracting, and the long-time speed for alpha = 0.",
    )
    add_parameter_options(p, ca=False)
    p.add_argument("--L0", type=float, default=1.0, help="front half-width (default 1)")
    p.add_argument("--json", action="store_true", help="print a JSON object")
    p.set_defaults(func=run_base_flow)

    c = subparsers.add_parser(
        "critical-alpha",
        help="critical contractility alpha_c(Lambda, beta)",
        description="alpha at which the flat front is at rest, u0(L0) = 0 (default L0 = 1).",
    )
    add_parameter_options(c, alpha=False, ca=False)
    c.add_argument("--L0", type=float, default=1.0, help="front half-width (default 1)")
    c.add_argument("--json", action="store_true", help="print a JSON object")
    c.set_defaults(func=run_critical_alpha)


def _check_L0(L0: float) -> None:
    if not (np.isfinite(L0) and L0 > 0):
        raise ValueError(f"--L0 must be a finite number > 0, got {L0!r}")


def run_base_flow(args: argparse.Namespace) -> int:
    params, physical = parameters_from_args(args)
    _check_L0(args.L0)
    u0 = float(edge_speed(args.L0, params.Lambda, params.beta, params.alpha))
    ac = float(critical_alpha(params.Lambda, params.beta, args.L0))
    state = wetting_state(params, args.L0)
    V = float(long_time_speed(params.Lambda, params.beta)) if params.alpha == 0 else np.nan
    out = {
        "Lambda": params.Lambda,
        "beta": params.beta,
        "alpha": params.alpha,
        "L0": args.L0,
        "edge_speed": u0,
        "alpha_c": ac,
        "state": state,
        "long_time_speed": V,
    }
    rows = [
        ("Lambda", params.Lambda, ""),
        ("beta", params.beta, ""),
        ("alpha", params.alpha, ""),
        ("L0", args.L0, "(units of ell)"),
        ("edge speed u0(L0)", u0, ""),
        ("alpha_c", ac, ""),
        ("state", state, ""),
    ]
    if params.alpha == 0:
        rows.append(("long-time speed V", V, "= 1/(beta + sqrt(2 beta) Lambda)"))
    if physical is not None:
        vs = physical.velocity_scale
        out.update(
            {
                "edge_speed_um_per_h": u0 * vs,
                "long_time_speed_um_per_h": V * vs,
                "zeta_c_kPa": ac * physical.ell * physical.T / physical.h,
                "time_scale_h": physical.time_scale,
                "velocity_scale_um_per_h": vs,
            }
        )
        rows += [
            ("edge speed", u0 * vs, "um/h"),
            ("zeta_c", ac * physical.ell * physical.T / physical.h, "kPa"),
            ("time scale", physical.time_scale, "h"),
            ("velocity scale", vs, "um/h"),
        ]
        if params.alpha == 0:
            rows.append(("long-time speed", V * vs, "um/h"))
    if args.json:
        emit_json(out)
    else:
        print_table(rows)
    return 0


def run_critical_alpha(args: argparse.Namespace) -> int:
    params, physical = parameters_from_args(args)
    _check_L0(args.L0)
    ac = float(critical_alpha(params.Lambda, params.beta, args.L0))
    out = {"Lambda": params.Lambda, "beta": params.beta, "L0": args.L0, "alpha_c": ac}
    rows = [("Lambda", params.Lambda, ""), ("beta", params.beta, ""), ("alpha_c", ac, "")]
    if physical is not None:
        zeta_c = ac * physical.ell * physical.T / physical.h
        out["zeta_c_kPa"] = zeta_c
        rows.append(("zeta_c", zeta_c, "kPa (retracts for zeta < zeta_c)"))
    if args.json:
        emit_json(out)
    else:
        print_table(rows)
    return 0
