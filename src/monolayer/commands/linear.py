"""``monolayer dispersion``, ``monolayer amplitude`` and ``monolayer map``."""

from __future__ import annotations

import argparse

import numpy as np

from monolayer.commands.common import (
    add_max_points_option,
    add_parameter_options,
    check_output_file,
    emit_json,
    parameters_from_args,
    parse_range,
    point_limit,
    print_table,
    refuse_conflicts,
)
from monolayer.io.netcdf import save_dataset
from monolayer.linear.stability import LinearStability, most_unstable_map
from monolayer.numerics.limits import check_size
from monolayer.parameters import Parameters, load_parameters

#: Trial wavenumbers per (Lambda, beta) point of the map's search (its largest array).
MAP_K_GRID = 41


def _outputs(p: argparse.ArgumentParser, grid: str) -> None:
    p.add_argument("--out", metavar="FILE.nc", help="write the result as NetCDF")
    p.add_argument("--plot", metavar="FILE.png", help="write a figure (PNG or PDF)")
    p.add_argument("--json", action="store_true", help="print scalar answers as JSON")
    add_max_points_option(p, grid)


def _check_outputs(args: argparse.Namespace) -> None:
    """Output paths are checked before any computation."""
    check_output_file(args.out, "--out")
    check_output_file(args.plot, "--plot")


def register(subparsers: argparse._SubParsersAction) -> None:
    d = subparsers.add_parser(
        "dispersion",
        help="growth rate omega(k, L0) of edge modes on the flat front",
        description="omega(k, L0) with the most amplified short-time mode (k_S,m, omega_S,m). "
        "Ranges: START:STOP:NUM (log-spaced with --log) or a comma list.",
    )
    add_parameter_options(d)
    d.add_argument("--k", default="0.01:10:200", help="wavenumbers (default 0.01:10:200)")
    d.add_argument("--log", action="store_true", help="log-spaced --k range")
    d.add_argument("--L0", default="1", help="front half-width(s) (default 1)")
    _outputs(d, "a k x L0 grid")
    d.set_defaults(func=run_dispersion)

    a = subparsers.add_parser(
        "amplitude",
        help="perturbation amplitude L1(t)/L1(0) along the moving front",
        description="L1(t)/L1(0) = exp(int omega(k, L0(t)) dt) and omega_inst(t).",
    )
    add_parameter_options(a)
    a.add_argument("--k", default="0.1,0.5,1,2", help="wavenumbers (default 0.1,0.5,1,2)")
    a.add_argument("--log", action="store_true", help="log-spaced --k range")
    a.add_argument("--t", default="0:10:201", help="output times (default 0:10:201)")
    _outputs(a, "a t x k grid")
    a.set_defaults(func=run_amplitude)

    m = subparsers.add_parser(
        "map",
        help="maps of k_S,m and omega_S,m over (Lambda, beta)",
        description="Most amplified short-time wavenumber and growth rate over a "
        "(Lambda, beta) grid at fixed alpha (paper Figs. 3, 8).",
    )
    m.add_argument("--Lambda", default="0:8:41", help="Lambda range (default 0:8:41)")
    m.add_argument("--beta", default="0:3.2:41", help="beta range (default 0:3.2:41)")
    m.add_argument("--alpha", type=float, default=None, help="contractility (default 0)")
    m.add_argument("--Ca", type=float, default=None, help="capillary number (default 0)")
    m.add_argument(
        "--physical",
        metavar="FILE.toml",
        help="take alpha and Ca from physical parameters in a TOML file (not with --alpha/--Ca)",
    )
    _outputs(m, f"a Lambda x beta x {MAP_K_GRID} (trial k) grid")
    m.set_defaults(func=run_map)


def run_dispersion(args: argparse.Namespace) -> int:
    _check_outputs(args)
    params, _ = parameters_from_args(args)
    limit = point_limit(args)
    k = parse_range(args.k, log=args.log, name="k", positive=True, limit=limit)
    L0 = parse_range(args.L0, name="L0", positive=True, limit=limit)
    check_size("the k x L0 grid", (k.size, L0.size), limit)
    ls = LinearStability(params, L0_initial=float(L0[0]))
    ds = ls.dispersion(k, L0)
    best = ls.most_unstable()
    ds.attrs.update({"k_S_m": best.k, "omega_S_m": best.omega})
    if args.out:
        save_dataset(ds, args.out)
    if args.plot:
        from monolayer.plotting.linear import plot_dispersion

        plot_dispersion(ds, args.plot, log=args.log)
    out = {
        "parameters": params.to_dict(),
        "L0": float(L0[0]),
        "k_max": best.k,
        "omega_max": best.omega,
        "k_max_at_boundary": best.at_boundary,
    }
    if args.json:
        out["k"] = k
        out["omega"] = ds.omega.values[:, 0]
        emit_json(out)
    else:
        print_table(
            [
                ("parameters", str(params), ""),
                ("L0", float(L0[0]), ""),
                ("k_S,m", best.k, ""),
                ("omega_S,m", best.omega, ""),
            ]
        )
        print(f"{'k':>14}{'omega':>18}")
        for kk, w in zip(k, ds.omega.values[:, 0], strict=True):
            print(f"{kk:14.6g}{w:18.10g}")
    return 0


def run_amplitude(args: argparse.Namespace) -> int:
    _check_outputs(args)
    params, _ = parameters_from_args(args)
    limit = point_limit(args)
    k = parse_range(args.k, log=args.log, name="k", positive=True, limit=limit)
    t = parse_range(args.t, name="t", limit=limit)
    check_size("the t x k grid", (t.size, k.size), limit)
    if np.any(t < 0) or np.any(np.diff(t) < 0):
        raise ValueError("--t: times must be >= 0 and non-decreasing")
    res = LinearStability(params).amplitude(k, t)
    ds = res.to_dataset()
    if args.out:
        save_dataset(ds, args.out)
    if args.plot:
        from monolayer.plotting.linear import plot_amplitude

        plot_amplitude(ds, args.plot)
    last = np.where(np.isfinite(res.L0))[0][-1]
    out = {
        "parameters": params.to_dict(),
        "status": res.status,
        "message": res.message,
        "t_end": res.t_end,
        "t_last": float(t[last]),
        "L0_last": float(res.L0[last]),
        "k": k,
        "amplitude_last": res.amplitude[last],
        "omega_inst_last": res.omega_inst[last],
    }
    if args.json:
        emit_json(out)
    else:
        print_table(
            [
                ("parameters", str(params), ""),
                ("status", res.status, res.message),
                ("t (last finite)", float(t[last]), ""),
                ("L0", float(res.L0[last]), ""),
            ]
        )
        print(f"{'k':>12}{'L1/L1(0)':>18}{'omega_inst':>16}")
        for kk, amp, w in zip(k, res.amplitude[last], res.omega_inst[last], strict=True):
            print(f"{kk:12.6g}{amp:18.10g}{w:16.8g}")
    return 0


def run_map(args: argparse.Namespace) -> int:
    _check_outputs(args)
    refuse_conflicts(args, ("alpha", "Ca"))
    alpha = 0.0 if args.alpha is None else args.alpha
    Ca = 0.0 if args.Ca is None else args.Ca
    if args.physical is not None:
        params, _ = load_parameters(args.physical)
        alpha, Ca = params.alpha, params.Ca
    limit = point_limit(args)
    Lambda = parse_range(args.Lambda, name="Lambda", limit=limit)
    beta = parse_range(args.beta, name="beta", limit=limit)
    check_size(
        f"the Lambda x beta x {MAP_K_GRID} (trial k) grid",
        (Lambda.size, beta.size, MAP_K_GRID),
        limit,
    )
    Parameters(float(Lambda.min()), float(beta.min()), alpha, Ca)  # clear errors first
    ds = most_unstable_map(Lambda, beta, alpha, Ca, n_grid=MAP_K_GRID)
    if args.out:
        save_dataset(ds, args.out)
    if args.plot:
        from monolayer.plotting.linear import plot_map

        plot_map(ds, args.plot)
    i = np.unravel_index(int(np.argmax(ds.omega_max.values)), ds.omega_max.shape)
    out = {
        "alpha": alpha,
        "Ca": Ca,
        "n_Lambda": Lambda.size,
        "n_beta": beta.size,
        "omega_max_overall": float(ds.omega_max.values[i]),
        "at": {
            "Lambda": float(Lambda[i[0]]),
            "beta": float(beta[i[1]]),
            "k_max": float(ds.k_max.values[i]),
        },
    }
    if args.json:
        emit_json(out)
    else:
        print_table(
            [
                ("alpha", alpha, ""),
                ("Ca", Ca, ""),
                ("grid", f"{Lambda.size} x {beta.size}", "(Lambda x beta)"),
                (
                    "largest omega_S,m",
                    out["omega_max_overall"],
                    f"at Lambda={out['at']['Lambda']:g}, beta={out['at']['beta']:g}",
                ),
            ]
        )
        if not args.out:
            print("(use --out FILE.nc for the full map)")
    return 0
