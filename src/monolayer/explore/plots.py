"""The plots of the ``monolayer explore`` page: built once, then redrawn from :mod:`.model`.

Functions of the page object (:class:`~monolayer.explore.app.ExplorePage`): they create its
figures and data sources and move computed values into them; nothing is computed here.
"""

from __future__ import annotations

import html
import math

import numpy as np
from bokeh.models import (
    BoxAnnotation,
    ColorBar,
    ColumnDataSource,
    HoverTool,
    LinearAxis,
    LinearColorMapper,
    Range1d,
    Span,
)
from bokeh.palettes import Category10_8, Viridis256
from bokeh.plotting import figure

from monolayer.explore import model

__all__ = ["build_plots", "draw_dispersion", "draw_evolution", "draw_maps", "draw_summary"]

WIDTH, HEIGHT = 400, 270


def _g(value: float, digits: int = 6) -> str:
    """A number for the page (``nan``/``inf`` spelled out)."""
    return f"{value:.{digits}g}" if math.isfinite(value) else str(value)


def build_plots(page) -> None:
    tools = "pan,wheel_zoom,box_zoom,reset,save"
    # omega(k) at L0
    page.disp_src = ColumnDataSource({"k": [], "omega": [], "wavelength": [], "wl_um": []})
    page.disp_best = ColumnDataSource({"k": [], "omega": []})
    f = figure(width=WIDTH, height=HEIGHT, x_axis_type="log", tools=tools)
    f.line("k", "omega", source=page.disp_src, line_width=2)
    f.scatter("k", "omega", source=page.disp_best, size=9, color="#d62728")
    page.disp_kmax = Span(
        location=1.0, dimension="height", line_dash="dashed", line_color="#d62728"
    )
    f.add_layout(page.disp_kmax)
    f.add_layout(Span(location=0.0, dimension="width", line_color="#888"))
    f.add_tools(
        HoverTool(
            tooltips=[
                ("k", "@k"),
                ("omega", "@omega"),
                ("2pi/k", "@wavelength"),
                ("2pi/k [um]", "@wl_um"),
            ]
        )
    )
    f.xaxis.axis_label, f.yaxis.axis_label = "k", "omega(k, L0)"
    page.fig_disp = f

    # L0(t), u0(t) and L1(t)/L10 share the time axis, with hours on top when physical.
    page.t_range = Range1d(0.0, 20.0)
    page.hours_range = Range1d(0.0, 1.0)

    def time_figure(**kw):
        g = figure(width=WIDTH, height=HEIGHT, x_range=page.t_range, tools=tools, **kw)
        g.extra_x_ranges = {"hours": page.hours_range}
        axis = LinearAxis(x_range_name="hours", axis_label="t [h]")
        g.add_layout(axis, "above")
        g.below[0].axis_label = "t"
        return g, axis

    page.front_src = ColumnDataSource({"t": [], "L0": [], "u0": []})
    page.fig_L0, ax1 = time_figure(y_axis_type="log")
    page.fig_L0.line("t", "L0", source=page.front_src, line_width=2)
    page.fig_L0.yaxis.axis_label = "L0(t)"
    page.singular = Span(
        location=0.0,
        dimension="height",
        line_dash="dashed",
        line_color="#d62728",
        visible=False,
    )
    page.fig_L0.add_layout(page.singular)

    page.fig_u0, ax2 = time_figure()
    page.fig_u0.line("t", "u0", source=page.front_src, line_width=2, color="#2ca02c")
    page.fig_u0.add_layout(Span(location=0.0, dimension="width", line_color="#888"))
    page.fig_u0.yaxis.axis_label = "edge speed u0 = dL0/dt"

    page.amp_src = ColumnDataSource({"xs": [], "ys": [], "label": [], "color": []})
    page.fig_amp, ax3 = time_figure(y_axis_type="log")
    page.fig_amp.multi_line(
        "xs", "ys", source=page.amp_src, color="color", legend_field="label", line_width=2
    )
    page.fig_amp.legend.location = "top_left"
    page.fig_amp.yaxis.axis_label = "L1(t)/L10"
    page.hour_axes = [ax1, ax2, ax3]

    # u0 against alpha at L0: the wetting-dewetting transition at alpha_c
    page.alpha_src = ColumnDataSource({"alpha": [], "u0": []})
    page.alpha_now = ColumnDataSource({"alpha": [], "u0": []})
    g = figure(width=WIDTH, height=HEIGHT, tools=tools)
    g.line("alpha", "u0", source=page.alpha_src, line_width=2, color="#2ca02c")
    g.scatter("alpha", "u0", source=page.alpha_now, size=9, color="#d62728")
    page.alpha_c_span = Span(location=0.0, dimension="height", line_dash="dashed")
    g.add_layout(page.alpha_c_span)
    g.add_layout(Span(location=0.0, dimension="width", line_color="#888"))
    g.xaxis.axis_label, g.yaxis.axis_label = "alpha", "u0(L0)"
    page.fig_alpha = g

    # maps over (Lambda, beta), the current point marked, Table 1's box drawn
    page.map_figs, page.map_srcs, page.map_mappers = {}, {}, {}
    page.map_point = ColumnDataSource({"Lambda": [], "beta": []})
    lam, bet = model.MAP_LAMBDA, model.MAP_BETA
    for key, label in (("k_max", "k_S,m"), ("omega_max", "omega_S,m"), ("alpha_c", "alpha_c")):
        mapper = LinearColorMapper(palette=Viridis256, nan_color="#dddddd")
        src = ColumnDataSource({"image": [np.zeros((bet.size, lam.size))]})
        m = figure(
            width=WIDTH,
            height=HEIGHT,
            tools=tools,
            title=label,
            x_range=Range1d(lam[0], lam[-1]),
            y_range=Range1d(bet[0], bet[-1]),
        )
        m.image(
            "image",
            source=src,
            x=lam[0],
            y=bet[0],
            dw=lam[-1] - lam[0],
            dh=bet[-1] - bet[0],
            color_mapper=mapper,
        )
        lo1, hi1 = model.TABLE1_DIMENSIONLESS["Lambda"]
        lo2, hi2 = model.TABLE1_DIMENSIONLESS["beta"]
        m.add_layout(
            BoxAnnotation(
                left=lo1,
                right=hi1,
                bottom=lo2,
                top=hi2,
                fill_alpha=0.0,
                line_color="white",
                line_dash="dashed",
                line_width=2,
            )
        )
        m.scatter(
            "Lambda",
            "beta",
            source=page.map_point,
            size=12,
            marker="x",
            line_width=3,
            color="#ff3b3b",
        )
        m.add_layout(ColorBar(color_mapper=mapper, width=10), "right")
        m.xaxis.axis_label, m.yaxis.axis_label = "Lambda", "beta"
        page.map_figs[key], page.map_srcs[key], page.map_mappers[key] = m, src, mapper


def draw_dispersion(page, d: model.Dispersion, u, rows) -> None:
    wl = 2.0 * np.pi / d.k
    page.disp_src.data = {
        "k": d.k,
        "omega": d.omega,
        "wavelength": wl,
        "wl_um": wl * u.length if u else np.full_like(wl, np.nan),
    }
    page.disp_best.data = {"k": [d.k_max], "omega": [d.omega_max]}
    page.disp_kmax.location = d.k_max
    page.fig_disp.title.text = (
        f"omega(k) at L0 = {d.L0:g}: k_S,m = {_g(d.k_max, 4)}, omega_S,m = {_g(d.omega_max, 4)}"
    )
    rows["k_Sm"] = (
        "k_S,m (at L0)",
        d.k_max,
        "at the end of the k range" if d.at_boundary else "",
    )
    rows["omega_Sm"] = ("omega_S,m", d.omega_max, "")
    rows["wavelength"] = (
        "wavelength 2π/k_S,m",
        d.wavelength,
        f"{_g(d.wavelength * u.length, 4)} µm" if u else "",
    )
    te = d.e_folding_time
    rows["e_fold"] = (
        "e-folding time 1/omega_S,m",
        te,
        f"{_g(te * u.time, 4)} h" if u and math.isfinite(te) else "",
    )


def draw_evolution(page, e: model.Evolution, p, u, rows) -> None:
    ok = np.isfinite(e.L0)
    page.front_src.data = {"t": e.t[ok], "L0": e.L0[ok], "u0": e.u0[ok]}
    colors = Category10_8
    amp_ok = [np.isfinite(e.amplitude[:, j]) for j in range(e.k.size)]
    page.amp_src.data = {
        "xs": [e.t[m] for m in amp_ok],
        "ys": [e.amplitude[m, j] for j, m in enumerate(amp_ok)],
        "label": [f"k = {k:.3g}" for k in e.k],
        "color": [colors[j % len(colors)] for j in range(e.k.size)],
    }
    t_max = float(e.t[-1])
    page.t_range.start, page.t_range.end = 0.0, t_max
    for ax in page.hour_axes:
        ax.visible = u is not None
    if u is not None:
        page.hours_range.start, page.hours_range.end = 0.0, t_max * u.time
    page.singular.visible = e.t_singular is not None
    if e.t_singular is not None:
        page.singular.location = e.t_singular
    page.fig_L0.title.text = f"L0(t): {e.state} ({e.message})"[:110]
    page.fig_u0.title.text = f"edge speed u0(L0(t)): {e.state}"
    page.fig_amp.title.text = "L1(t)/L10 = exp ∫ omega(k, L0(t)) dt"
    page.alpha_src.data = {"alpha": e.alpha_grid, "u0": e.u0_alpha}
    u_now = float(np.interp(p.alpha, e.alpha_grid, e.u0_alpha))
    page.alpha_now.data = {"alpha": [p.alpha], "u0": [u_now]}
    page.alpha_c_span.location = e.alpha_c
    page.fig_alpha.title.text = (
        f"u0(L0 = {e.L0_initial:g}) vs alpha: at rest at alpha_c = {_g(e.alpha_c, 5)}"
    )
    rows["alpha_c"] = ("alpha_c (at L0)", e.alpha_c, "")
    rows["state"] = ("state", e.state, e.wetting)
    if u is not None:
        rows["speed"] = (
            "edge speed u0(L0)",
            float(e.u0[0]),
            f"{_g(e.u0[0] * u.velocity, 4)} µm/h",
        )
        rows["time_unit"] = ("time unit", u.time, "h")
    else:
        rows["speed"] = ("edge speed u0(L0)", float(e.u0[0]), "")
    if e.t_singular is not None:
        extra = f"{_g(e.t_singular * u.time, 4)} h" if u else ""
        rows["t_singular"] = ("blow-up time t*", e.t_singular, extra)


def draw_maps(page, m: model.Maps, p) -> None:
    for key, values in (("k_max", m.k_max), ("omega_max", m.omega_max), ("alpha_c", m.alpha_c)):
        img = np.asarray(values, dtype=float).T  # rows are beta, columns Lambda
        page.map_srcs[key].data = {"image": [img]}
        finite = img[np.isfinite(img)]
        if finite.size:
            lo, hi = float(finite.min()), float(finite.max())
            page.map_mappers[key].low, page.map_mappers[key].high = lo, max(hi, lo + 1e-12)
    page.map_point.data = {"Lambda": [p.Lambda], "beta": [p.beta]}
    page.map_figs["k_max"].title.text = f"k_S,m over (Lambda, beta), alpha = {_g(m.alpha, 4)}"
    page.map_figs[
        "omega_max"
    ].title.text = f"omega_S,m over (Lambda, beta), alpha = {_g(m.alpha, 4)}"
    page.map_figs["alpha_c"].title.text = "alpha_c over (Lambda, beta)"


def draw_summary(page, point: model.Point, rows) -> None:
    p = point.params
    head = [
        ("Lambda", "Λ", p.Lambda, ""),
        ("beta", "β", p.beta, ""),
        ("alpha", "α", p.alpha, ""),
        ("Ca", "Ca", p.Ca, ""),
    ]
    out = ['<table class="ml-summary-table" style="font-size:13px">']
    for key, label, value, extra in head + [(k, *v) for k, v in rows.items()]:
        if isinstance(value, float):
            shown, data = _g(value), repr(value)
        else:
            shown, data = html.escape(str(value)), html.escape(str(value))
        out.append(
            f'<tr><td>{html.escape(label)}</td><td><span id="v-{key}" '
            f'data-value="{data}"><b>{shown}</b></span></td>'
            f"<td>{html.escape(str(extra))}</td></tr>"
        )
    out.append("</table>")
    page.summary.text = "\n".join(out)
