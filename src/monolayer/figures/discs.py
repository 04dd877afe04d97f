"""Discs: the critical radius, islands on both sides of it, and a fingering disc.

None: the paper's Figs. 0-8 are all of the strip. This one is ours: the theory of discs of
``docs/radial.md`` (:mod:`monolayer.radial`) and free-boundary runs of the disc examples.
(a, b) The critical radius :math:`R_c(\\Lambda, \\beta)` at :math:`\\alpha = -2` and
:math:`-1` (:func:`monolayer.radial.critical_radius_map`, sign changes of :math:`\\dot R`
searched on :math:`10^{-2} \\le R \\le 10^3`): smaller discs retract, larger ones spread;
hatched where :math:`\\dot R` changes sign a second time, at :math:`R_2 > R_c` (the discs
that spread stop at :math:`R_2`, larger ones retract); grey where every disc of the range
retracts. Dashed: the strip's front at :math:`L_0 = 10^3` at rest
(:func:`monolayer.edge_speed`), to whose left large discs spread and where :math:`R_c` or
:math:`R_2` leaves the range. Crosses: the example discs.
(c) :math:`R(t)` of ``examples/disc_spreading.toml`` (:math:`R_0 = 3`) and
``examples/disc_retracting.toml`` (:math:`R_0 = 1.6`) at :math:`\\Lambda = 1, \\beta = 0.5,
\\alpha = -2` (:math:`R_c = 2.07`): free-boundary runs (markers, ``R_mean``) against
:func:`monolayer.radial.radius` (lines). (d) :math:`|u|` on the whole fingering disc of
``examples/disc_fingering.toml`` (:math:`\\Lambda = 2, \\beta = 1, \\alpha = -2,
R_0 = 8`, seeded :math:`\\cos 12\\theta`, wedge :math:`\\pi/6` and its mirror images) at its
final time, the initial edge dashed. (e) Its mode-12 amplitude :math:`R_{12}(t)/R_{12}(0)`
(markers) against :func:`monolayer.radial.perturbation_amplitude` (line). (f) The relative
differences between the runs and the theory.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.tri import Triangulation
from numpy.typing import NDArray

import monolayer as ml
from monolayer import radial
from monolayer.figures.context import Context
from monolayer.figures.panels import note, panel_label
from monolayer.freeboundary.config import RunConfig, load_config
from monolayer.io.p2 import P2_POINTS, split_quadratic
from monolayer.plotting.discs import wedge_images, whole_curve
from monolayer.plotting.style import CMAP_SPEED, figure

TITLE = "Critical radius, islands on both sides of it, a fingering disc"
#: Heading of the figure (it is not one of the paper's numbered figures).
LABEL = "Discs"

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
#: The two islands on either side of R_c, and the fingering disc (example configurations).
SPREADING, RETRACTING, FINGERING = "disc_spreading", "disc_retracting", "disc_fingering"
#: The maps' contractilities and their beta ranges (each shows where R_c leaves the range).
ALPHAS = (-2.0, -1.0)
BETA_MAX = {-2.0: 2.5, -1.0: 7.0}
LAMBDA_MAX = 4.0
#: Where the map looks for sign changes of dR/dt (log grid, then Brent's method).
R_RANGE, N_GRID = (1e-2, 1e3), 41
#: The azimuthal mode the fingering disc is seeded with (its most unstable mode at R0 = 8).
MODE = 12
#: The linear regime of the fingering disc, as the strip's statements: R_12 below this.
LINEAR_R1 = 0.1
#: Final times of quick mode (five output times each; the example's own numerics).
QUICK_T = {SPREADING: 4.0, RETRACTING: 4.0, FINGERING: 6.0}


@dataclass
class DiscRun:
    """A free-boundary run of an example disc, reduced to what the panels draw.

    ``status`` is the run's status word (``"reached_end"``, ``"stopped"``, ``"failed"``) or
    ``"unavailable"`` (runs disabled, or it could not start); ``edges`` are packed wedge
    edges by time; ``fields`` holds ``x``, ``y``, ``u`` (:math:`|u|`) at the six P2 nodes of
    every element at ``t_fields`` (the last time).
    """

    name: str
    status: str
    message: str
    t: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    series: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    edges: dict[float, NDArray[np.float64]] = field(default_factory=dict)
    fields: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    t_fields: float = float("nan")
    t_end: float = float("nan")
    wall_time: float = 0.0

    @property
    def usable(self) -> bool:
        return self.status != "unavailable" and self.t.size >= 2

    def line(self) -> str:
        """One line for logs and notes: status, last time, wall time."""
        last = f"{self.t[-1]:.4g}" if self.t.size else "-"
        return (
            f"{self.name}: {self.status} (t_last={last} of {self.t_end:.4g}, "
            f"{self.wall_time:.1f} s) {self.message}"
        )


def example(name: str) -> RunConfig:
    """The configuration of ``examples/<name>.toml``."""
    return load_config(EXAMPLES / f"{name}.toml")


def _sample_speed(sim: Any) -> dict[str, NDArray[np.float64]]:
    """:math:`|u|` at the vertices and edge midpoints of every element of the wedge."""
    import ngsolve as ngs

    d = sim.disc
    rule = ngs.IntegrationRule([tuple(p) for p in P2_POINTS], [1.0] * len(P2_POINTS))
    pts = d.mesh.MapToAllElements(rule, ngs.VOL)
    n = len(P2_POINTS)
    return {
        "x": np.array(ngs.x(pts), dtype=float).reshape(-1, n),
        "y": np.array(ngs.y(pts), dtype=float).reshape(-1, n),
        "u": np.array(ngs.Norm(d.fields.u)(pts), dtype=float).reshape(-1, n),
    }


def run_example(ctx: Context, name: str, cfg: RunConfig, fields: bool = False) -> DiscRun:
    """Run ``cfg`` (the example ``name``) with :meth:`Simulation.from_config`.

    Quick mode stops at :data:`QUICK_T`; ``ctx.max_run_seconds`` is the run's wall-time
    limit. Never raises: a run that cannot start comes back ``"unavailable"`` or
    ``"failed"`` with the reason.
    """
    t_end = QUICK_T[name] if ctx.quick else cfg.t_end
    if not ctx.nonlinear:
        return DiscRun(name, "unavailable", "nonlinear runs disabled (--no-nonlinear)", t_end=t_end)
    times = np.linspace(0.0, t_end, 5) if ctx.quick else cfg.output_times()
    wall0 = time.perf_counter()
    try:
        from monolayer.freeboundary import Simulation
        from monolayer.freeboundary.result import status_name

        sim = Simulation.from_config(cfg, wall_time_limit=ctx.max_run_seconds)
        ctx.log(f"  running  {name} (R0 = {cfg.geometry.R0:g}, t_end = {t_end:g}) ...")
        res = sim.run(t_end, output_times=times)
    except Exception as exc:  # noqa: BLE001 - reported on the panel, never fatal
        msg = f"{type(exc).__name__}: {exc}".strip()
        return DiscRun(name, "failed", msg, t_end=t_end, wall_time=time.perf_counter() - wall0)
    ts = res.timeseries
    out = DiscRun(
        name,
        status_name(res.status),
        str(res.message),
        t=np.asarray(ts["t"].values, float),
        series={str(v): np.asarray(ts[v].values, float) for v in ts.data_vars},
        edges={float(t): np.asarray(e, float) for t, e in res.edges.items()},
        t_end=t_end,
    )
    if fields and out.t.size:
        try:
            if res.status < 0 and sim.disc is not None:
                sim.disc.rhs(sim.state.y)  # fields of the failed attempt: the last good state
            out.fields = _sample_speed(sim)
            out.t_fields = float(sim.t)
        except Exception:  # noqa: BLE001 - the panel says the fields are missing
            pass
    out.wall_time = time.perf_counter() - wall0
    ctx.log(f"           {out.line()}")
    return out


def _relative(fem: NDArray[np.float64], theory: NDArray[np.float64]) -> float:
    """Largest :math:`|f/g - 1|` where both are finite (NaN if nowhere)."""
    r = np.abs(fem / theory - 1.0)
    r = r[np.isfinite(r)]
    return float(r.max()) if r.size else float("nan")


def _map(ctx: Context, alpha: float) -> dict[str, NDArray[np.float64]]:
    lam = np.linspace(0.0, LAMBDA_MAX, ctx.pick(33, 9))
    beta = np.linspace(0.0, BETA_MAX[alpha], ctx.pick(33, 9))
    ds = radial.critical_radius_map(lam, beta, alpha, R_range=R_RANGE, n_grid=N_GRID)
    # the strip's front at L0 = R_RANGE[1]: where it is at rest, R_c leaves the range
    strip = ml.edge_speed(R_RANGE[1], lam[:, None], beta[None, :], alpha)
    return {
        "Lambda": lam,
        "beta": beta,
        "R_c": ds["R_c"].values,
        "n_roots": ds["n_roots"].values,
        "strip_speed": np.asarray(strip, float),
    }


def _trajectory(ctx: Context, name: str) -> dict[str, Any]:
    cfg = example(name)
    p, R0 = cfg.params, float(cfg.geometry.R0)
    run = run_example(ctx, name, cfg)
    t_end = run.t_end
    t = np.linspace(0.0, t_end, 201)
    out: dict[str, Any] = {
        "R0": R0,
        "params": p,
        "R_c": float(radial.critical_radius(p.Lambda, p.beta, p.alpha, p.Ca).R),
        "t": t,
        "R": radial.radius(t, R0, p.Lambda, p.beta, p.alpha, p.Ca).R,
        "run": run,
        "rel": np.zeros(0),
        "max_rel": float("nan"),
    }
    if run.usable:
        ref = radial.radius(run.t, R0, p.Lambda, p.beta, p.alpha, p.Ca).R
        out["rel"] = np.abs(run.series["R_mean"] / ref - 1.0)
        out["max_rel"] = _relative(run.series["R_mean"], ref)
    return out


def _fingering(ctx: Context) -> dict[str, Any]:
    cfg = example(FINGERING)
    p, R0, m = cfg.params, float(cfg.geometry.R0), cfg.geometry.m
    run = run_example(ctx, FINGERING, cfg, fields=True)
    t = np.linspace(0.0, run.t_end, 201)
    lin = radial.perturbation_amplitude(MODE, t, R0, p.Lambda, p.beta, p.alpha, p.Ca)
    out: dict[str, Any] = {
        "R0": R0,
        "params": p,
        "m": m,
        "t": t,
        "amp": lin.amplitude[:, 0],
        "most_unstable": int(radial.most_unstable_mode(R0, p.Lambda, p.beta, p.alpha, p.Ca).m),
        "run": run,
        "ratio": np.zeros(0),
        "rel": np.zeros(0),
        "max_rel_linear": float("nan"),
        "t_linear": float("nan"),
        "rel_final": float("nan"),
    }
    key = f"R{MODE // m}"  # the coefficient of cos(j m theta), j = MODE / m
    if run.usable and key in run.series:
        a = run.series[key]
        ref = radial.perturbation_amplitude(MODE, run.t, R0, p.Lambda, p.beta, p.alpha, p.Ca)
        ratio, th = a / a[0], ref.amplitude[:, 0]
        linear = np.abs(a) <= LINEAR_R1
        out.update(
            ratio=ratio,
            rel=np.abs(ratio / th - 1.0),
            max_rel_linear=_relative(ratio[linear], th[linear]),
            t_linear=float(run.t[linear][-1]) if linear.any() else float("nan"),
            rel_final=float(ratio[-1] / th[-1] - 1.0),
            R12_final=float(a[-1]),
            R_final=float(run.series["R_mean"][-1]),
            R_theory_final=float(
                radial.radius([run.t[-1]], R0, p.Lambda, p.beta, p.alpha, p.Ca).R[0]
            ),
            most_unstable_final=int(
                radial.most_unstable_mode(
                    float(run.series["R_mean"][-1]), p.Lambda, p.beta, p.alpha, p.Ca
                ).m
            ),
        )
    return out


def compute(ctx: Context) -> dict:
    """The maps, the two trajectories and the fingering disc (library and solver)."""
    points = []
    for name in (SPREADING, FINGERING):
        p = example(name).params
        Rc = radial.critical_radius(p.Lambda, p.beta, p.alpha, p.Ca).R
        points.append(
            {"name": name, "Lambda": p.Lambda, "beta": p.beta, "alpha": p.alpha, "R_c": float(Rc)}
        )
    return {
        "maps": {a: _map(ctx, a) for a in ALPHAS},
        "points": points,
        "trajectories": {n: _trajectory(ctx, n) for n in (SPREADING, RETRACTING)},
        "fingering": _fingering(ctx),
    }


def summary(d: dict) -> dict[str, float]:
    """The numbers the figure reports: the largest relative differences FEM vs theory
    (``spreading``, ``retracting``: :math:`R`; ``fingering_linear``: the mode-12 amplitude
    while :math:`R_{12} \\le` :data:`LINEAR_R1`, up to ``fingering_t_linear``;
    ``fingering_final``: signed, at the last time), and the ranges of the maps."""
    tr, fi = d["trajectories"], d["fingering"]
    maps = {}
    for a, mp in d["maps"].items():
        Rc = mp["R_c"]
        maps[f"R_c_min({a:g})"] = float(np.nanmin(Rc))
        maps[f"R_c_max({a:g})"] = float(np.nanmax(Rc))
        maps[f"two_roots_fraction({a:g})"] = float(np.mean(mp["n_roots"] >= 2))
        maps[f"none_fraction({a:g})"] = float(np.mean(np.isnan(Rc)))
    run = fi["run"]
    extra = {}
    if run.usable and "R_final" in fi:
        extra = {
            "fingering_t_final": float(run.t[-1]),
            "fingering_R12_over_R_final": fi["R12_final"] / fi["R_final"],
            "fingering_R_mean_vs_radius_final": fi["R_final"] / fi["R_theory_final"] - 1.0,
            "fingering_area_radius_vs_radius_final": float(
                np.sqrt(run.series["area"][-1] / np.pi) / fi["R_theory_final"] - 1.0
            ),
            "fingering_most_unstable_final": float(fi["most_unstable_final"]),
        }
    return {
        **maps,
        **extra,
        "R_c": d["points"][0]["R_c"],
        "spreading": tr[SPREADING]["max_rel"],
        "retracting": tr[RETRACTING]["max_rel"],
        "fingering_linear": fi["max_rel_linear"],
        "fingering_t_linear": fi["t_linear"],
        "fingering_final": fi["rel_final"],
    }


# --- drawing -------------------------------------------------------------------------------
def _draw_map(fig: Figure, ax: Axes, alpha: float, mp: dict, points: list[dict]) -> None:
    from matplotlib.colors import ListedColormap, LogNorm
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    lam, beta, Rc = mp["Lambda"], mp["beta"], mp["R_c"]
    none = np.where(np.isnan(Rc), 1.0, np.nan)
    ax.pcolormesh(beta, lam, none, shading="auto", cmap=ListedColormap(["0.82"]), rasterized=True)
    finite = Rc[np.isfinite(Rc)]
    handles: list[Any] = []
    if finite.size:
        lo, hi = float(finite.min()), float(max(finite.max(), 1.01 * finite.min()))
        im = ax.pcolormesh(
            beta, lam, Rc, shading="auto", cmap=CMAP_SPEED, norm=LogNorm(lo, hi), rasterized=True
        )
        cb = fig.colorbar(im, ax=ax, label="$R_c$")
        levels = [v for v in (0.8, 0.9, 1, 1.2, 1.5, 2, 3, 5, 10, 30, 100) if lo < v < hi]
        cb.minorticks_off()
        cb.set_ticks(levels or [lo, hi], labels=[f"{v:g}" for v in levels or [lo, hi]])
        if levels and finite.size > 3:
            cs = ax.contour(beta, lam, Rc, levels=levels, colors="w", linewidths=0.6)
            ax.clabel(cs, fontsize=6, fmt="%g")
    two = mp["n_roots"] >= 2
    if np.any(two):
        ax.contourf(
            beta, lam, two.astype(float), levels=[0.5, 1.5], colors="none", hatches=["////"]
        )
        handles.append(Patch(fc="none", hatch="////", label=r"a second root $R_2$: spread to it"))
    s = mp["strip_speed"]
    if np.nanmin(s) < 0 < np.nanmax(s):
        ax.contour(beta, lam, s, levels=[0.0], colors="k", linestyles="--", linewidths=0.9)
        handles.append(
            Line2D([], [], color="k", ls="--", lw=0.9, label=r"strip front at rest, $L_0 = 10^3$")
        )
    if np.any(np.isnan(Rc)):
        handles.append(Patch(fc="0.82", label=r"no $R_c \leq 10^3$: all discs retract"))
    for pt in points:
        if pt["alpha"] == alpha:
            ax.plot(pt["beta"], pt["Lambda"], "x", color="C3", ms=7, mew=1.8)
            ax.annotate(
                rf"$R_c = {pt['R_c']:.3g}$",
                (pt["beta"], pt["Lambda"]),
                xytext=(5, 4),
                textcoords="offset points",
                color="C3",
                fontsize=7,
                bbox={"boxstyle": "round,pad=0.15", "fc": "w", "ec": "none", "alpha": 0.8},
            )
    if handles:
        ax.legend(handles=handles, fontsize=6.5, loc="upper right", frameon=True, framealpha=0.85)
    ax.set_xlabel(r"$\beta$")
    ax.set_ylabel(r"$\Lambda$")
    ax.set_title(rf"critical radius $R_c(\Lambda, \beta)$, $\alpha = {alpha:g}$", fontsize=9)
    ax.grid(False)


def _draw_trajectories(ax: Axes, trs: dict) -> None:
    lines = []
    top = 0.0
    for i, (name, tr) in enumerate(trs.items()):
        run = tr["run"]
        ax.plot(tr["t"], tr["R"], color=f"C{i}", lw=1.2, label="radial.radius" if i == 0 else None)
        top = max(top, float(np.nanmax(tr["R"])))
        how = "spreads" if tr["R0"] > tr["R_c"] else "retracts"
        end = np.flatnonzero(np.isfinite(tr["R"]))[-1]
        ax.annotate(
            rf"$R_0 = {tr['R0']:g}$ {how}",
            (tr["t"][end], tr["R"][end]),
            xytext=(-4, 8 if how == "spreads" else -14),
            textcoords="offset points",
            ha="right",
            color=f"C{i}",
            fontsize=7.5,
        )
        if run.usable:
            ax.plot(
                run.t,
                run.series["R_mean"],
                "o",
                color=f"C{i}",
                ms=4,
                mec="k",
                mew=0.4,
                label="FEM, mean radius" if i == 0 else None,
                zorder=5,
            )
            lines.append(f"R0 = {tr['R0']:g}: max |R/R_th - 1| = {tr['max_rel']:.1e}")
        if run.status != "reached_end":
            lines.append(f"{name}: {run.status}: {run.message[:80]}")
    first = next(iter(trs.values()))
    p = first["params"]
    ax.axhline(first["R_c"], color="0.4", ls="--", lw=0.9, label=rf"$R_c = {first['R_c']:.4g}$")
    ax.set_ylim(0.0, 1.08 * top)
    ax.set_xlabel("$t$")
    ax.set_ylabel("$R$")
    ax.set_title(
        rf"discs on both sides of $R_c$: $\Lambda = {p.Lambda:g}$, $\beta = {p.beta:g}$, "
        rf"$\alpha = {p.alpha:g}$",
        fontsize=9,
    )
    ax.legend(fontsize=7, loc="upper left")
    if lines:
        note(ax, "; ".join(lines), loc="lower left", width=40)


def _draw_fingering_shape(fig: Figure, ax: Axes, fi: dict) -> None:
    from matplotlib.patches import Polygon

    from monolayer.freeboundary.curves import Boundary

    run, m = fi["run"], fi["m"]
    mirrors = (0.0, np.pi / m)

    def outer(packed: NDArray[np.float64]) -> NDArray[np.float64]:
        curves = list(Boundary.unpack(packed, mirrors).values())
        return whole_curve(curves[0].points, m)

    ax.set_aspect("equal")
    ax.grid(False)
    ax.set_xlabel("$x$")
    ax.set_ylabel("$y$")
    if run.fields:
        pts = np.column_stack([run.fields["x"].ravel(), run.fields["y"].ravel()])
        tri = split_quadratic(np.arange(len(pts)).reshape(-1, len(P2_POINTS)))
        images = wedge_images(pts, m)
        n = len(pts)
        xy = images.reshape(-1, 2)
        tris = np.concatenate([tri + i * n for i in range(len(images))])
        t = Triangulation(xy[:, 0], xy[:, 1], tris)
        vals = np.tile(run.fields["u"].ravel(), len(images))
        im = ax.tripcolor(t, vals, shading="gouraud", cmap=CMAP_SPEED, vmin=0.0, rasterized=True)
        fig.colorbar(im, ax=ax, label="$|u|$", fraction=0.046, pad=0.02)
    if run.edges:
        times = sorted(run.edges)
        last = outer(run.edges[times[-1]])
        ax.add_patch(Polygon(last[:-1], closed=True, fill=False, ec="k", lw=0.8))
        first = outer(run.edges[times[0]])
        ax.add_patch(Polygon(first[:-1], closed=True, fill=False, ec="w", lw=0.7, ls="--"))
        half = 1.05 * float(np.max(np.hypot(last[:, 0], last[:, 1])))
        ax.set_xlim(-half, half)
        ax.set_ylim(-half, half)
    p = fi["params"]
    shown = rf": $|u|$ at $t = {run.t_fields:.4g}$" if run.fields else ""
    ax.set_title(
        rf"fingering disc, $\Lambda = {p.Lambda:g}$, $\beta = {p.beta:g}$, "
        rf"$\alpha = {p.alpha:g}$, $R_0 = {fi['R0']:g}${shown}",
        fontsize=9,
    )
    if not run.fields:
        note(ax, f"{run.name}: {run.status}: {run.message[:120]}", loc="lower right")
        ax.set_xlim(-1.2 * fi["R0"], 1.2 * fi["R0"])
        ax.set_ylim(-1.2 * fi["R0"], 1.2 * fi["R0"])


def _plain_log_labels(ax: Axes) -> None:
    """Tick labels ``2``, ``10`` (not :math:`2\\times10^0`); minor ones only within a decade."""
    from matplotlib.ticker import FormatStrFormatter, NullFormatter

    ax.yaxis.set_major_formatter(FormatStrFormatter("%g"))
    lo, hi = ax.get_ylim()
    ax.yaxis.set_minor_formatter(FormatStrFormatter("%g") if hi / lo < 10 else NullFormatter())


def _draw_amplitude(ax: Axes, fi: dict) -> None:
    run = fi["run"]
    ax.semilogy(fi["t"], fi["amp"], color="C2", label=f"linear theory, m = {MODE}")
    if run.usable and fi["ratio"].size:
        ax.semilogy(
            run.t,
            np.abs(fi["ratio"]),
            "o",
            color="C2",
            ms=4,
            mec="k",
            mew=0.4,
            label=f"FEM, $R_{{{MODE}}}(t)/R_{{{MODE}}}(0)$",
            zorder=5,
        )
        text = (
            f"max |FEM/theory - 1| = {fi['max_rel_linear']:.1e} while R_{MODE} <= {LINEAR_R1:g} "
            f"(t <= {fi['t_linear']:.3g})"
        )
        if run.t[-1] > fi["t_linear"]:
            text += (
                f"; {100 * fi['rel_final']:+.0f} % at t = {run.t[-1]:.3g} "
                f"(R_{MODE}/R = {fi['R12_final'] / fi['R_final']:.2f}: nonlinear)"
            )
        note(ax, text, loc="lower right", width=50)
    else:
        note(ax, f"{run.name}: {run.status}: {run.message[:120]}", loc="lower right")
    _plain_log_labels(ax)
    ax.set_xlabel("$t$")
    ax.set_ylabel(f"$R_{{{MODE}}}/R_{{{MODE}}}(0)$")
    ax.set_title(
        rf"its mode ${MODE}$ (most unstable at $R_0$: $m^* = {fi['most_unstable']}$)",
        fontsize=9,
    )
    ax.legend(fontsize=7, loc="upper left")


def _draw_differences(ax: Axes, d: dict) -> None:
    drawn = False
    for i, tr in enumerate(d["trajectories"].values()):
        run = tr["run"]
        if run.usable:
            ok = tr["rel"] > 0
            ax.semilogy(
                run.t[ok],
                tr["rel"][ok],
                "-o",
                color=f"C{i}",
                ms=3,
                label=rf"$|R/R_{{th}} - 1|$, $R_0 = {tr['R0']:g}$",
            )
            drawn = True
    fi = d["fingering"]
    if fi["rel"].size:
        ok = fi["rel"] > 0
        ax.semilogy(
            fi["run"].t[ok],
            fi["rel"][ok],
            "-o",
            color="C2",
            ms=3,
            label=f"$|R_{{{MODE}}}$ ratio / theory $- 1|$, $R_0 = {fi['R0']:g}$",
        )
        drawn = True
    if drawn:
        ax.legend(fontsize=6.5, loc="lower right")
    else:
        note(ax, "no free-boundary runs: nothing to compare", loc="lower right")
    ax.set_xlabel("$t$")
    ax.set_ylabel("relative difference")
    ax.set_title("free-boundary runs vs radial theory", fontsize=9)


def plot(d: dict) -> Figure:
    fig, ax = figure(2, 3, figsize=(15, 9))
    for col, alpha in enumerate(ALPHAS):
        _draw_map(fig, ax[0, col], alpha, d["maps"][alpha], d["points"])
        panel_label(ax[0, col], "ab"[col])
    _draw_trajectories(ax[0, 2], d["trajectories"])
    panel_label(ax[0, 2], "c")
    _draw_fingering_shape(fig, ax[1, 0], d["fingering"])
    panel_label(ax[1, 0], "d")
    _draw_amplitude(ax[1, 1], d["fingering"])
    panel_label(ax[1, 1], "e")
    _draw_differences(ax[1, 2], d)
    panel_label(ax[1, 2], "f")
    return fig
