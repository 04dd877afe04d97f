"""Fig. 0 (b, c): a spreading monolayer in physical units at :math:`\\tilde t = 18` h.

Physical parameters of the paper's Fig. 0 caption (:math:`\\xi = 1.5` Pa min µm⁻²,
:math:`\\zeta = -2.8` kPa, :math:`h = 5` µm, :math:`\\mu = 10^4` Pa min,
:math:`\\ell = 100` µm, :math:`L_c = 12.5` µm) with :math:`T = 0.1` kPa (the caption's
:math:`T = 1` kPa is a misprint, ``docs/model.md`` §5), i.e. :math:`\\Lambda = 8`,
:math:`\\beta = 1.5` and :math:`\\alpha = \\zeta h/(\\ell T) = -1.4`, as the paper states; the
time unit is 5 min, so 18 h is :math:`t = 216`. The paper gives no wavenumber: as in
``examples/fig0.toml`` the half-cell is :math:`\\pi/k` wide with :math:`k = 0.4` (785 µm,
about four wavelengths of the most amplified mode :math:`k_{S,m} = 3.25`), seeded with the
random cosine modes :math:`m = 1..24` of standard deviation :math:`10^{-3}` (seed 1).
(b) :math:`|\\tilde u|` in µm/h, (c) :math:`|p|`; axes in µm. Panel (a), a sketch, is not
reproduced.
"""

from __future__ import annotations

import warnings
from dataclasses import replace

import matplotlib.pyplot as plt
from matplotlib.figure import Figure

import monolayer as ml
from monolayer.figures.context import Context
from monolayer.figures.panels import draw_snapshot, note, panel_label
from monolayer.figures.runner import RunSpec

TITLE = "Spreading monolayer in physical units (Fig. 0 b, c)"
K = 0.4
T_HOURS = 18.0
#: The seed of the edge (``examples/fig0.toml``): random cosine modes m = 1..24 (wavenumbers
#: 0.4..9.6, the unstable band), standard deviation 1e-3, seed 1.
RANDOM_MODES, RANDOM_AMPLITUDE, SEED = 24, 1e-3, 1
#: Output times of ``examples/fig0.toml`` (every 6 time units = 30 min from 0 to 216).
N_OUTPUTS = 37
#: The time stepping of ``examples/fig0.toml``: rtol = 1e-4, at most 2 time units a step,
#: Dormand-Prince 5(4) with a factorisation at every solve (the method of the run quoted in
#: docs/paper_runs.md).
FULL_NUMERICS = {"rtol": 1e-4, "dt_max": 2.0, "stepper": "rk45", "linear_solver": "direct"}


def physical() -> ml.PhysicalParameters:
    """The caption's parameters with T = 0.1 kPa (L_c and zeta are outside Table 1's
    ranges: the range warning is silenced)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ml.ParameterRangeWarning)
        return ml.PhysicalParameters(ell=100, mu=1e4, h=5, T=0.1, Lc=12.5, zeta=-2.8, xi=1.5)


def run_spec(ctx: Context) -> RunSpec:
    """The Fig. 0 run: in full mode that of ``monolayer simulate examples/fig0.toml`` (its
    parameters, seed, mesh, time stepping, output times and ``[contact] mode = "merge"``)."""
    phys = physical()
    p = phys.to_dimensionless()
    t_end = T_HOURS / phys.time_scale
    # (full mode: the output times of examples/fig0.toml, every 30 min: the integrator steps
    # onto them, so the run is that of `monolayer simulate examples/fig0.toml`)
    n_out = None if ctx.quick else N_OUTPUTS
    spec = ctx.spec(
        p.Lambda, p.beta, p.alpha, K, t_end=t_end, t_end_quick=5.0, snapshots=True, n_out=n_out
    )
    return replace(
        spec,
        amplitude=0.0,
        random_modes=RANDOM_MODES,
        random_amplitude=RANDOM_AMPLITUDE,
        seed=SEED,
        # through the changes of topology (troughs sealed at the mirrors, sulci closing,
        # holes, the sheet split at its midline) to 18 h, with the time stepping of
        # examples/fig0.toml
        contact="merge",
        **({} if ctx.quick else FULL_NUMERICS),
    )


def compute(ctx: Context) -> dict:
    phys = physical()
    p = phys.to_dimensionless()
    t_end = T_HOURS / phys.time_scale
    spec = run_spec(ctx)
    rec = ctx.run(spec)
    return {
        "params": p,
        "length": phys.length_scale,
        "velocity": phys.velocity_scale,
        "time": phys.time_scale,
        "t_end": t_end,
        "run": rec,
    }


def plot(d: dict) -> Figure:
    fig, axes = plt.subplots(2, 1, figsize=(12, 4.8), layout="constrained")
    rec = d["run"]
    p = d["params"]
    for ax, name, letter in zip(axes, ("u", "p"), "bc", strict=True):
        draw_snapshot(
            ax,
            rec,
            fields=(name,),
            n_wavelengths=1,
            length_scale=d["length"],
            value_scale={"u": d["velocity"]},
            fig=fig,
            cbar_labels={"u": r"$|\tilde{\mathbf{u}}|$ (µm/h)", "p": r"$|\mathbf{p}|$"},
        )
        shown = rec.t_last * d["time"] if rec.usable else float("nan")
        ax.set_title(
            rf"$\Lambda = {p.Lambda:g}$, $\beta = {p.beta:g}$, "
            rf"$\alpha = {p.alpha:g}$, $k = {K:g}$ + random modes (ours), "
            rf"$\tilde t = {shown:.3g}$ h (paper: 18 h)",
            fontsize=8,
        )
        ax.set_xlabel(r"$\tilde x$ (µm)")
        ax.set_ylabel(r"$\tilde y$ (µm)")
        panel_label(ax, letter)
    # true-aspect panels are as tall as a row allows: the figure is made as wide as they
    # are (with the colour bar and labels), not wider (a 12-inch page left half of it blank)
    x0, x1 = axes[0].get_xlim()
    y0, y1 = axes[0].get_ylim()
    if y1 > y0:
        row_height = 1.75  # inches of axes per row at a 4.8-inch figure height
        fig.set_size_inches(min(12.0, max(6.0, row_height * (x1 - x0) / (y1 - y0) + 1.4)), 4.8)
    if rec.usable and rec.t_last < 0.99 * d["t_end"]:
        note(
            axes[0],
            f"run ends at t = {rec.t_last:.4g} (dimensionless), "
            f"paper's 18 h is t = {d['t_end']:.4g}",
            loc="upper right",
        )
    return fig
