"""``monolayer disc``: edge speeds, radius trajectories and the critical radius of discs
and rings (:mod:`monolayer.radial`)."""

from __future__ import annotations

import argparse
import math

import numpy as np

from monolayer.commands.common import (
    add_parameter_options,
    emit_json,
    parameters_from_args,
    parse_range,
    print_table,
)


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "disc",
        help="axisymmetric discs and rings: edge speed, R(t), critical radius",
        description="Axisymmetric monolayers (docs/radial.md). --R: edge speed dR/dt of discs "
        "of radius R (with --R-in: the two edge speeds of rings R_in < r < R); --R0 with --t: "
        "the radius trajectory R(t); --critical: the radius where dR/dt changes sign; --modes "
        "with --R: growth rates of azimuthal edge modes.",
    )
    add_parameter_options(p)
    p.add_argument(
        "--R", metavar="R", help="disc (outer) radii: a number, a comma list or START:STOP:NUM"
    )
    p.add_argument("--R-in", dest="R_in", type=float, help="hole radius (rings, with --R)")
    p.add_argument("--R0", type=float, help="initial radius of the trajectory (with --t)")
    p.add_argument("--t", metavar="T", help="output times for --R0: comma list or START:STOP:NUM")
    p.add_argument("--critical", action="store_true", help="the critical radius R_c")
    p.add_argument(
        "--modes",
        metavar="M",
        help="azimuthal modes, e.g. 2,3,4: growth rates omega_m of the edge modes "
        "R + R1 cos(m theta) at each --R (disc only)",
    )
    p.add_argument("--json", action="store_true", help="print a JSON object")
    p.set_defaults(func=run_disc)


def _positive(name: str, value: float) -> float:
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"--{name} must be a finite number > 0, got {value!r}")
    return value


def _modes(text: str) -> np.ndarray:
    from monolayer.radial.stability import M_MAX

    try:
        modes = np.array([int(v) for v in text.split(",")], dtype=int)
    except ValueError:
        raise ValueError(f"--modes must be a comma list of integers, got {text!r}") from None
    if np.any(modes < 0) or np.any(modes > M_MAX):
        raise ValueError(f"--modes must lie in [0, {M_MAX}]")
    return modes


def run_disc(args: argparse.Namespace) -> int:
    from monolayer import radial

    params, physical = parameters_from_args(args)
    if args.R is None and args.R0 is None and not args.critical:
        raise ValueError("give --R (edge speeds), --R0 with --t (trajectory) or --critical")
    if (args.R0 is None) != (args.t is None):
        raise ValueError("--R0 and --t go together")
    if args.R_in is not None and args.R is None:
        raise ValueError("--R-in needs --R (the outer radius)")
    modes = _modes(args.modes) if args.modes is not None else None
    if modes is not None and (args.R is None or args.R_in is not None):
        raise ValueError("--modes needs --R (a disc, without --R-in)")
    P = (params.Lambda, params.beta, params.alpha, params.Ca)
    out: dict = {"Lambda": P[0], "beta": P[1], "alpha": P[2], "Ca": P[3]}
    rows: list[tuple[str, object, str]] = [
        ("Lambda", P[0], ""),
        ("beta", P[1], ""),
        ("alpha", P[2], ""),
        ("Ca", P[3], ""),
    ]
    vs = physical.velocity_scale if physical is not None else None
    if args.R is not None:
        R = parse_range(args.R, name="R", positive=True)
        if args.R_in is not None:
            R_in = _positive("R-in", args.R_in)
            if np.any(R <= R_in):
                raise ValueError(f"--R must exceed --R-in = {R_in:g} (need R_in < R_out)")
            u_in, u_out = radial.ring_speeds(R_in, R, *P)
            out.update({"R_in": R_in, "R_out": R, "dR_in_dt": u_in, "dR_out_dt": u_out})
            for Ri, a, b in zip(R, np.atleast_1d(u_in), np.atleast_1d(u_out), strict=True):
                rows.append(
                    (
                        f"R_in={R_in:g} R_out={Ri:g}",
                        float(b),
                        f"dR_out/dt  (dR_in/dt = {float(a):.10g})",
                    )
                )
        else:
            u = radial.edge_speed(R, *P)
            out.update({"R": R, "edge_speed": u})
            if vs is not None:
                out["edge_speed_um_per_h"] = u * vs
            for Ri, ui in zip(R, np.atleast_1d(u), strict=True):
                rows.append((f"dR/dt at R={Ri:g}", float(ui), ""))
            if modes is not None:
                w = radial.growth_rate(modes[None, :], np.atleast_1d(R)[:, None], *P)
                out.update({"m": modes, "omega_m": w})
                for Ri, wi in zip(np.atleast_1d(R), w, strict=True):
                    for mi, wm in zip(modes, wi, strict=True):
                        rows.append((f"omega_m at R={Ri:g} m={mi}", float(wm), "d ln R1/dt"))
    if args.R0 is not None:
        R0 = _positive("R0", args.R0)
        t = parse_range(args.t, name="t")
        if np.any(t < 0) or np.any(np.diff(t) < 0):
            raise ValueError("--t must be >= 0 and non-decreasing")
        traj = radial.radius(t, R0, *P)
        out.update(
            {"R0": R0, "t": t, "radius": traj.R, "status": traj.status, "message": traj.message}
        )
        for ti, Ri in zip(t, traj.R, strict=True):
            rows.append((f"R(t={ti:g})", float(Ri), ""))
        rows.append(("status", traj.status, traj.message))
    if args.critical:
        crit = radial.critical_radius(*P)
        out.update(
            {"R_c": crit.R, "critical_status": crit.status, "critical_message": crit.message}
        )
        rows.append(("critical radius R_c", float(crit.R), crit.message))
        if physical is not None:
            out["R_c_um"] = crit.R * physical.ell
            rows.append(("R_c", crit.R * physical.ell, "um"))
    if physical is not None:
        out.update(
            {
                "time_scale_h": physical.time_scale,
                "velocity_scale_um_per_h": vs,
                "length_scale_um": physical.ell,
            }
        )
        rows += [
            ("length scale", physical.ell, "um"),
            ("time scale", physical.time_scale, "h"),
            ("velocity scale", vs, "um/h"),
        ]
    if args.json:
        emit_json(out)
    else:
        print_table(rows)
    return 0
