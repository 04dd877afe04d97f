"""Flagship demo (``monolayer demo``, ``make demo``): a finger grows on a spreading front,
against linear theory.

Writes to ``--out`` (default ``out/`` in the current folder):

* ``demo_run/``: a free-boundary simulation of the example ``demo.toml`` (Lambda = 1,
  beta = 0.1, k = 0.5, L1(0) = 0.02 to t = 9) run through ``monolayer simulate --out``:
  ``timeseries.nc``, ``fields.pvd``, pictures and the movie;
* ``nonlinear_vs_linear.png``: L1(t) of the simulation against the linear theory
  ``perturbation_amplitude`` (and the mean front against ``front_position``);
* ``baseflow.png``: L0(t) for the paper's cases, the flat-front velocity u0(y) around the
  critical contractility, and the map of alpha_c(Lambda, beta) (Figs. 1a, 5a-c, 6a);
* ``dispersion.png``: omega_S(k) for the cases of Fig. 3a and the (k_S,m, omega_S,m) points;
* ``summary.json``: the numbers printed on screen.

Runs in one to a few minutes on two cores (``--no-simulation``: a few seconds). The
configuration ships with the package (:mod:`monolayer.examples`), so the demo runs from an
installed wheel in any folder.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from monolayer._version import __version__
from monolayer.baseflow import base_flow, critical_alpha, front_position
from monolayer.linear.exact import growth_rate
from monolayer.linear.stability import LinearStability
from monolayer.parameters import Parameters

DESCRIPTION = "a finger grows on a spreading front, against linear theory (figures in --out)"


def run_simulation(out: Path, config: Path, summary: dict) -> None:
    """The nonlinear run, through the CLI contract, and its comparison with linear theory."""
    import xarray as xr

    from monolayer.cli import main as cli_main
    from monolayer.linear.amplitude import perturbation_amplitude
    from monolayer.plotting.style import figure, save

    run_dir = out / "demo_run"
    code = cli_main(["simulate", str(config), "--out", str(run_dir), "--overwrite"])
    summary["simulation_exit_code"] = code
    ts_path = run_dir / "timeseries.nc"
    if not ts_path.is_file():
        summary["simulation"] = "no time series written"
        return
    with xr.open_dataset(ts_path, engine="h5netcdf") as ds:
        ds = ds.load()
    params = Parameters(
        float(ds.attrs.get("Lambda", ds.attrs.get("param_Lambda"))),
        float(ds.attrs.get("beta", ds.attrs.get("param_beta"))),
        float(ds.attrs.get("alpha", ds.attrs.get("param_alpha"))),
        float(ds.attrs.get("Ca", ds.attrs.get("param_Ca", 0.0))),
    )
    k = float(ds.attrs["k"])
    t = ds.t.values
    L10 = float(ds.L1.values[0])
    lin = perturbation_amplitude([k], t, params.Lambda, params.beta, params.alpha, params.Ca)
    front = front_position(t, params.Lambda, params.beta, params.alpha)
    fig, ax = figure(1, 2, figsize=(10, 3.8))
    ax[0].semilogy(t, ds.L1.values, "o", label="simulation (FEM)")
    ax[0].semilogy(t, L10 * lin.amplitude[:, 0], "-", label="linear theory")
    ax[0].set_xlabel("$t$")
    ax[0].set_ylabel("$L_1(t)$")
    ax[0].set_title(f"{params}, k = {k:g}")
    ax[0].legend()
    ax[1].plot(t, ds.L_mean.values, "o", label="simulation: mean front")
    ax[1].plot(t, front.L0, "-", label="flat front $L_0(t)$")
    ax[1].set_xlabel("$t$")
    ax[1].set_ylabel("front position")
    ax[1].legend()
    save(fig, out / "nonlinear_vs_linear.png")
    summary["simulation"] = {
        "t_final": float(t[-1]),
        "L1_initial": L10,
        "L1_final": float(ds.L1.values[-1]),
        "L1_linear_theory_final": float(L10 * lin.amplitude[-1, 0]),
        "L_mean_final": float(ds.L_mean.values[-1]),
        "L0_flat_final": float(front.L0[-1]),
        "files": sorted(p.name for p in run_dir.iterdir()),
    }


def run(out: Path, simulate: bool = True, config: Path | None = None) -> dict:
    """Run the demo into ``out``; returns the summary (also ``out/summary.json``).

    ``config`` defaults to the example ``demo.toml`` (:func:`monolayer.examples.example_path`).
    """
    from monolayer.examples import example_path
    from monolayer.plotting.style import figure, save

    config = example_path("demo") if config is None else Path(config)
    out.mkdir(parents=True, exist_ok=True)
    summary: dict = {"monolayer_version": __version__}
    if simulate:
        run_simulation(out, config, summary)

    # Analysis: base flow
    t = np.linspace(0, 20, 401)
    cases = {
        r"$\Lambda=\beta=\alpha=0$": (0, 0, 0),
        r"$\Lambda=1$": (1, 0, 0),
        r"$\Lambda=1,\beta=0.1$": (1, 0.1, 0),
        r"$\Lambda=1,\beta=1,\alpha=-0.9$": (1, 1, -0.9),
        r"$\Lambda=1,\beta=1,\alpha=-1$": (1, 1, -1.0),
    }
    fronts = {lab: front_position(t, *c, L_max=50.0) for lab, c in cases.items()}
    ac = float(critical_alpha(1.0, 1.0))
    summary["alpha_c(Lambda=1,beta=1)"] = ac
    summary["blow_up_time(Lambda=beta=alpha=0)"] = front_position([0, 7], 0, 0, 0).t_singular
    Lg = np.linspace(0.05, 8, 120)
    Bg = np.linspace(0.0, 3.2, 120)
    AC = critical_alpha(Lg[:, None], Bg[None, :])

    fig, ax = figure(1, 3, figsize=(13, 3.8))
    for lab, fr in fronts.items():
        ax[0].plot(fr.t, fr.L0, label=lab)
    ax[0].set_yscale("log")
    ax[0].set_xlabel("$t$")
    ax[0].set_ylabel("$L_0(t)$")
    ax[0].legend(fontsize=7)
    y = np.linspace(0, 1, 200)
    for alpha in (-0.9, ac, -1.0):
        ax[1].plot(y, base_flow(y, 1.0, 1.0, 1.0, alpha)[1], label=rf"$\alpha = {alpha:.3f}$")
    ax[1].axhline(0, color="k", lw=0.6)
    ax[1].set_xlabel("$y$")
    ax[1].set_ylabel(r"$u_y^0(y)$ at $L_0 = 1$ ($\Lambda=\beta=1$)")
    ax[1].legend(fontsize=8)
    mesh = ax[2].contourf(Bg, Lg, AC, levels=20, cmap="viridis")
    fig.colorbar(mesh, ax=ax[2], label=r"$\alpha_c$")
    ax[2].set_xlabel(r"$\beta$")
    ax[2].set_ylabel(r"$\Lambda$")
    ax[2].set_title("critical contractility (retracts below)")
    save(fig, out / "baseflow.png")

    # Analysis: short-time dispersion (Fig. 3a style)
    k = np.geomspace(1e-2, 30, 400)
    fig, ax = figure(figsize=(5.5, 3.8))
    summary["most_unstable"] = {}
    for lam, beta, alpha in [
        (0, 0, 0),
        (1, 0, 0),
        (8, 0, 0),
        (1, 0.1, 0),
        (8, 0.1, 0),
        (1, 1, -0.9),
    ]:
        p = Parameters(lam, beta, alpha)
        w = growth_rate(k, 1.0, lam, beta, alpha)
        (line,) = ax.plot(k, w, label=rf"$\Lambda={lam},\beta={beta},\alpha={alpha}$")
        mu = LinearStability(p).most_unstable()
        ax.plot(mu.k, mu.omega, "o", color=line.get_color())
        summary["most_unstable"][str(p)] = {"k_S_m": mu.k, "omega_S_m": mu.omega}
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xscale("log")
    ax.set_xlabel("$k$")
    ax.set_ylabel(r"$\omega_S(k)$")
    ax.legend(fontsize=7)
    save(fig, out / "dispersion.png")

    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


def _add_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="out", help="output folder (default out/)")
    parser.add_argument(
        "--no-simulation",
        action="store_true",
        help="skip the free-boundary run (linear figures only)",
    )
    parser.add_argument(
        "--config", default=None, help="simulation config (default: the example demo.toml)"
    )


def register(subparsers: argparse._SubParsersAction) -> None:
    """The ``monolayer demo`` subcommand."""
    parser = subparsers.add_parser(
        "demo", help=DESCRIPTION, description=__doc__.split("\n\n")[0].replace("``", "")
    )
    _add_options(parser)
    parser.set_defaults(func=_command)


def _command(args: argparse.Namespace) -> int:
    summary = run(Path(args.out), simulate=not args.no_simulation, config=args.config)
    _report(summary, args.out)
    return 0


def main(argv: list[str] | None = None) -> int:
    """``python -m monolayer.demo`` (what ``make demo`` runs): the same as ``monolayer demo``."""
    parser = argparse.ArgumentParser(description=DESCRIPTION)
    _add_options(parser)
    args = parser.parse_args(argv)
    return _command(args)


def _report(summary: dict, out: str) -> None:
    """The numbers of the summary, on screen."""
    if isinstance(summary.get("simulation"), dict):
        s = summary["simulation"]
        print(
            f"simulation: L1 {s['L1_initial']:.3g} -> {s['L1_final']:.4g} at t = "
            f"{s['t_final']:g} (linear theory {s['L1_linear_theory_final']:.4g}); "
            f"files in {out}/demo_run/"
        )
    print(f"alpha_c(Lambda=1, beta=1) = {summary['alpha_c(Lambda=1,beta=1)']:.6f}")
    print(
        f"blow-up time (Lambda=beta=alpha=0) = {summary['blow_up_time(Lambda=beta=alpha=0)']:.6f}"
    )
    for name, v in summary["most_unstable"].items():
        print(f"{name}: k_S,m = {v['k_S_m']:.4f}, omega_S,m = {v['omega_S_m']:.5f}")
    print(f"figures and summary.json written to {out}/")


if __name__ == "__main__":
    raise SystemExit(main())
