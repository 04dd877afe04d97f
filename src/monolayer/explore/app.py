"""The ``monolayer explore`` page: Bokeh widgets and plots around :mod:`.model`.

Layout: the parameter panels on the left (dimensionless groups with sliders, physical
values, the page's own inputs, the summary of the current point and the button that writes
a ``monolayer simulate`` configuration), the plots on the right (omega(k), L0(t), the edge
speed along the trajectory and against alpha, L1(t)/L10, and the (Lambda, beta) maps).

Every number shown is computed in :mod:`monolayer.explore.model` (which calls the library)
and :mod:`monolayer.explore.runconfig`; this module only moves them into Bokeh models. Each
part of an update is timed (:attr:`ExplorePage.timings`, seconds), and a part that fails
shows its message in place of its plot's title, never a traceback.
"""

from __future__ import annotations

import html
import math
import time
import webbrowser
from pathlib import Path

from bokeh.layouts import column, gridplot, row
from bokeh.models import (
    Button,
    ColumnDataSource,
    CustomJS,
    Div,
    RadioButtonGroup,
    Slider,
    TextInput,
)

from monolayer.explore import model, plots
from monolayer.explore.plots import _g
from monolayer.explore.runconfig import simulate_config

__all__ = ["ExplorePage", "make_document", "serve"]

LABELS = {
    "Lambda": "Λ = ℓ/L_c",
    "beta": "β = ξℓ²/μ",
    "alpha": "α = ζh/(ℓT)",
    "Ca": "Ca = γh/(ℓ²T)",
    "ell": "ℓ [µm]",
    "mu": "μ [Pa min]",
    "h": "h [µm]",
    "T": "T [kPa]",
    "Lc": "L_c [µm]",
    "zeta": "ζ [kPa]",
    "xi": "ξ [Pa min µm⁻²]",
    "gamma": "γ [mN/m]",
    "L0": "L0 (half-width of omega(k); trajectories start there)",
    "t_max": "t_max (end of the time axes)",
    "ks": "k of L1(t): 'auto' (k_S,m × 0.5, 1, 2) or a list",
}
#: Slider (start, end, step) of the dimensionless groups; typed values beyond widen them.
SLIDERS = {
    "Lambda": (0.0, 12.0, 0.05),
    "beta": (0.0, 5.0, 0.01),
    "alpha": (-12.0, 1.0, 0.01),
    "Ca": (0.0, 0.1, 0.0005),
}
IN_RANGE, OUT_OF_RANGE = "#3a8f5c", "#d9622b"
PANEL = 380


def _message(text: str, kind: str) -> str:
    color = {"error": "#c0392b", "note": OUT_OF_RANGE, "info": "#555"}[kind]
    return (
        f'<span class="ml-{kind}" style="color:{color};font-size:12px">{html.escape(text)}</span>'
    )


class ExplorePage:
    """One browser tab's page: widgets, data sources and the update that links them.

    Parameters
    ----------
    config_path : str
        Default file name offered for the ``monolayer simulate`` configuration (relative to
        the server's working directory).
    """

    def __init__(self, config_path: str = "explore_simulate.toml") -> None:
        self.timings: dict[str, float] = {}
        # Values the server itself set on a widget: their change callbacks (which a
        # Document hold defers, and a browser may echo) are not user input.
        self._quiet: dict[tuple[str, str], object] = {}
        self.point: model.Point | None = None
        self.source = "physical"
        texts = model.default_texts()
        self.source_buttons = RadioButtonGroup(
            labels=["dimensionless", "physical"], active=1, css_classes=["ml-source"]
        )
        self.source_buttons.on_change("active", self._on_source)
        self.inputs: dict[str, TextInput] = {}
        self.messages: dict[str, Div] = {}
        self.sliders: dict[str, Slider] = {}
        for name in model.DIMENSIONLESS + model.PHYSICAL + model.OTHER:
            title = LABELS[name]
            if name in model.DIMENSIONLESS + model.PHYSICAL:
                low, high, _ = model.table1_range(name)
                title += (
                    f"  (Table 1: {low:g} to {high:g})"
                    if name in model.DIMENSIONLESS
                    else (f" (T1: {low:g} to {high:g})")
                )
            width = PANEL // 2 - 6 if name in model.PHYSICAL else PANEL
            w = TextInput(
                value=texts[name], title=title, width=width, css_classes=[f"ml-input-{name}"]
            )
            w.on_change("value", self._on_text(name))
            self.inputs[name] = w
            self.messages[name] = Div(text="", width=width, css_classes=[f"ml-msg-{name}"])
        for name, (start, end, step) in SLIDERS.items():
            s = Slider(
                start=start,
                end=end,
                step=step,
                value=float(texts[name]),
                title=None,
                show_value=False,
                width=PANEL,
                bar_color=IN_RANGE,
                css_classes=[f"ml-slider-{name}"],
            )
            s.on_change("value_throttled", self._on_slider(name))
            self.sliders[name] = s
        self.physical_status = Div(text="", width=PANEL, css_classes=["ml-physical-status"])
        self.status = Div(text="", width=PANEL, css_classes=["ml-status"])
        self.summary = Div(text="", width=PANEL, css_classes=["ml-summary"])
        self.radial_available = model.radial_available()
        self._build_config_widgets(config_path)
        self._build_plots()
        self.layout = self._build_layout()
        self.update()

    # --- widgets ----------------------------------------------------------------------
    def _build_config_widgets(self, config_path: str) -> None:
        self.config_path = TextInput(
            value=config_path,
            title="simulate config file",
            width=PANEL,
            css_classes=["ml-config-path"],
        )
        self.config_button = Button(
            label="Write monolayer simulate config",
            button_type="primary",
            width=PANEL,
            css_classes=["ml-config-button"],
        )
        self.config_button.on_click(self._on_write_config)
        self.config_status = Div(text="", width=PANEL, css_classes=["ml-config-status"])
        self.config_text = Div(text="", width=PANEL, css_classes=["ml-config-text"])
        self.config_source = ColumnDataSource({"text": [""]})
        self.download_button = Button(label="Download it", width=PANEL, disabled=True)
        self.download_button.js_on_click(
            CustomJS(
                args={"src": self.config_source, "path": self.config_path},
                code="""
                const text = src.data.text[0];
                const blob = new Blob([text], {type: 'application/toml'});
                const a = document.createElement('a');
                a.href = URL.createObjectURL(blob);
                a.download = path.value.split('/').pop() || 'explore_simulate.toml';
                a.click();
                """,
            )
        )

    def _build_plots(self) -> None:
        plots.build_plots(self)

    def _build_layout(self):
        def field(name: str):
            items = [self.inputs[name]]
            if name in self.sliders:
                items.append(self.sliders[name])
            return column(*items, self.messages[name], spacing=0)

        left = column(
            Div(
                text="<h2 style='margin:4px 0'>monolayer explore</h2>"
                "<div style='font-size:12px;color:#555'>linear theory of the flat front; "
                "Table 1 (T1) of the paper: in the field titles and the dashed white box "
                "of the maps; values outside it are flagged in orange</div>"
            ),
            Div(text="<b>parameters from</b>"),
            self.source_buttons,
            Div(text="<b>dimensionless groups</b>"),
            *(field(n) for n in model.DIMENSIONLESS),
            Div(text="<b>physical values</b>"),
            self.physical_status,
            *(
                row(field(a), field(b))
                for a, b in zip(model.PHYSICAL[::2], model.PHYSICAL[1::2], strict=True)
            ),
            Div(text="<b>page</b>"),
            *(field(n) for n in model.OTHER),
            width=PANEL + 20,
        )
        middle = column(
            self.status,
            self.summary,
            self.config_path,
            self.config_button,
            self.download_button,
            self.config_status,
            self.config_text,
            width=PANEL + 20,
        )
        for fig in (
            self.fig_disp,
            self.fig_amp,
            self.fig_L0,
            self.fig_u0,
            self.fig_alpha,
            *self.map_figs.values(),
        ):
            fig.title.text_font_size = "11px"
        plots = gridplot(
            [
                [self.fig_disp, self.fig_amp],
                [self.fig_L0, self.fig_u0],
                [self.fig_alpha, self.map_figs["alpha_c"]],
                [self.map_figs["k_max"], self.map_figs["omega_max"]],
            ],
            toolbar_location="right",
        )
        return row(left, middle, plots)

    # --- events -----------------------------------------------------------------------
    def _on_text(self, name: str):
        def callback(_attr, _old, new) -> None:
            if self._echo(self.inputs[name], "value", new):
                return
            if name in model.PHYSICAL:
                self._set_source("physical")
            elif name in model.DIMENSIONLESS:
                self._set_source("dimensionless")
                f = model.read_field(name, new)
                if f.ok:
                    self._set_slider(name, float(f.value))
            self.update()

        return callback

    def _on_slider(self, name: str):
        def callback(_attr, _old, new) -> None:
            if new is None:
                return
            shown = model.read_field(name, self.inputs[name].value)
            if shown.ok and float(new) == shown.value:
                return  # the browser echoing a value the server set: nothing moved
            self._set_source("dimensionless")
            self._quietly(self.inputs[name], "value", f"{float(new):.10g}")
            self.update()

        return callback

    def move_slider(self, name: str, value: float) -> None:
        """What the browser does when the slider is released at ``value``."""
        self.sliders[name].value = value
        self._on_slider(name)("value_throttled", None, value)

    def set_text(self, name: str, text: str) -> None:
        """What the browser does when ``text`` is typed into a field (and Enter pressed)."""
        self.inputs[name].value = text

    def _on_source(self, _attr, _old, new) -> None:
        source = "physical" if new == 1 else "dimensionless"
        if self._echo(self.source_buttons, "active", new) or source == self.source:
            return
        self.source = source
        self.update()

    def _set_source(self, source: str) -> None:
        self.source = source
        self._quietly(self.source_buttons, "active", 1 if source == "physical" else 0)

    def _set_slider(self, name: str, value: float) -> None:
        s = self.sliders[name]  # no callback on "value" (only on release: value_throttled)
        s.start, s.end = min(s.start, value), max(s.end, value)
        s.value = value

    def _quietly(self, widget, attr: str, value) -> None:
        """Set ``widget.attr`` from the server (its callback will ignore this value)."""
        if getattr(widget, attr) == value:
            return  # no change, no callback
        self._quiet[(widget.id, attr)] = value
        setattr(widget, attr, value)

    def _echo(self, widget, attr: str, new) -> bool:
        """Whether a change of ``widget.attr`` to ``new`` is the server's own."""
        key = (widget.id, attr)
        if key in self._quiet:
            return self._quiet.pop(key) == new
        return False

    def _on_write_config(self) -> None:
        if self.point is None or not self.point.ok:
            self.config_status.text = _message("fix the parameters first", "error")
            return
        try:
            sc = simulate_config(self.point.params, self.point.physical)
        except ValueError as exc:
            self.config_status.text = _message(f"no configuration: {exc}", "error")
            return
        path = Path(self.config_path.value.strip() or "explore_simulate.toml").expanduser()
        if path.suffix != ".toml":
            self.config_status.text = _message("the file name must end in .toml", "error")
            return
        try:
            from monolayer.io.atomic import atomic_write_text

            atomic_write_text(path, sc.text)
        except OSError as exc:
            self.config_status.text = _message(f"cannot write {path}: {exc}", "error")
            return
        self.config_source.data = {"text": [sc.text]}
        self.download_button.disabled = False
        where = html.escape(str(path))
        self.config_status.text = (
            '<div class="ml-config-ok" style="overflow-wrap:anywhere">'
            f"wrote <code>{where}</code> (validated by load_config); "
            f"run <code>monolayer simulate {where} --out DIR</code><br>"
            f"k = {_g(sc.k)}, t_end = {_g(sc.t_end)}, h_edge = {_g(sc.h_edge)}, "
            f"dt_max = {_g(sc.dt_max)}</div>"
        )
        self.config_text.text = (
            "<pre style='max-height:260px;overflow:auto;font-size:10px;background:#f6f6f6'>"
            f"{html.escape(sc.text)}</pre>"
        )

    # --- the update -------------------------------------------------------------------
    def texts(self) -> dict[str, str]:
        return {n: w.value for n, w in self.inputs.items()}

    def update(self) -> None:
        """Read the fields, recompute every part from the library and redraw it.

        The changes go to the browser as one message (``Document.hold("combine")``): sent
        one by one, each would make the browser lay the page out again.
        """
        doc = self.layout.document if hasattr(self, "layout") else None
        if doc is None:
            self._update()
            return
        doc.hold("combine")
        try:
            self._update()
        finally:
            doc.unhold()

    def _update(self) -> None:
        timings: dict[str, float] = {}
        t0 = time.perf_counter()
        point = model.read_point(self.texts(), self.source)
        self._show_fields(point)
        timings["fields"] = time.perf_counter() - t0
        if not point.ok:
            self.status.text = _message(
                f"{point.message} (plots show the last valid point)", "error"
            )
            self.timings = timings
            return
        self.point = point
        self.status.text = ""
        p, L0, u = point.params, point.L0, model.units(point.physical)
        rows: dict[str, tuple[str, float | str, str]] = {}

        t = time.perf_counter()
        disp = self._part(self.fig_disp, lambda: model.dispersion(p, L0))
        if disp is not None:
            self._draw_dispersion(disp, u, rows)
        timings["dispersion"] = time.perf_counter() - t

        t = time.perf_counter()
        ks = model.wavenumbers(point.ks, disp.k_max) if disp is not None else point.ks or (1.0,)
        evo = self._part(self.fig_L0, lambda: model.evolution(p, ks, point.t_max, L0))
        if evo is not None:
            self._draw_evolution(evo, p, u, rows)
        timings["evolution"] = time.perf_counter() - t

        t = time.perf_counter()
        maps = self._part(self.map_figs["k_max"], lambda: model.maps(p.alpha, p.Ca, L0))
        if maps is not None:
            self._draw_maps(maps, p)
        timings["maps"] = time.perf_counter() - t

        if self.radial_available:
            t = time.perf_counter()
            try:
                rad = model.disc_critical_radius(p)
            except ValueError as exc:
                rows["R_c"] = ("disc critical radius R_c", "error", str(exc))
            else:
                if rad is not None:
                    extra = f"{_g(rad.R * u.length, 4)} µm" if u and math.isfinite(rad.R) else ""
                    rows["R_c"] = ("disc critical radius R_c", rad.R, extra or rad.message)
            timings["critical_radius"] = time.perf_counter() - t

        t = time.perf_counter()
        self._draw_summary(point, rows)
        timings["summary"] = time.perf_counter() - t
        timings["total"] = time.perf_counter() - t0
        self.timings = timings

    def _part(self, fig, compute):
        """``compute()``, or ``None`` with its message as the plot's title."""
        try:
            result = compute()
        except (ValueError, RuntimeError) as exc:
            fig.title.text = f"not available: {exc}"[:120]
            fig.title.text_color = "#c0392b"
            return None
        fig.title.text_color = "#222"
        return result

    def _show_fields(self, point: model.Point) -> None:
        physical_used = point.source == "physical"
        for name, f in point.fields.items():
            used = name in model.OTHER or (name in model.PHYSICAL) == physical_used
            if f.error and (used or name in model.PHYSICAL):
                text = _message(f.error, "error")
            elif f.note:
                text = _message(f.note, "note")
            else:
                text = ""
            self.messages[name].text = text
            if name in self.sliders and f.ok:
                self.sliders[name].bar_color = OUT_OF_RANGE if f.note else IN_RANGE
        if physical_used and point.params is not None:
            for n in model.DIMENSIONLESS:  # the groups follow the physical values
                value = float(getattr(point.params, n))
                self._quietly(self.inputs[n], "value", f"{value:.10g}")
                self._set_slider(n, value)
        if physical_used:
            self.physical_status.text = _message(
                "in use: the groups above are PhysicalParameters.to_dimensionless()", "info"
            )
        else:
            self.physical_status.text = _message(
                "not in use (the groups were edited): edit a value or choose 'physical'",
                "info",
            )

    def _draw_dispersion(self, d: model.Dispersion, u, rows) -> None:
        plots.draw_dispersion(self, d, u, rows)

    def _draw_evolution(self, e: model.Evolution, p, u, rows) -> None:
        plots.draw_evolution(self, e, p, u, rows)

    def _draw_maps(self, m: model.Maps, p) -> None:
        plots.draw_maps(self, m, p)

    def _draw_summary(self, point: model.Point, rows) -> None:
        plots.draw_summary(self, point, rows)


def make_document(doc, config_path: str = "explore_simulate.toml") -> ExplorePage:
    """Fill a Bokeh document with a new page (one per browser tab that opens it)."""
    page = ExplorePage(config_path=config_path)
    doc.add_root(page.layout)
    doc.title = "monolayer explore"
    return page


def serve(port: int = 5006, *, open_browser: bool = True, address: str = "127.0.0.1") -> None:
    """Serve the page on ``http://address:port/`` until interrupted (Ctrl-C)."""
    from bokeh.application import Application
    from bokeh.application.handlers.function import FunctionHandler
    from bokeh.server.server import Server

    app = Application(FunctionHandler(make_document))
    origins = [f"localhost:{port}", f"127.0.0.1:{port}", f"{address}:{port}"]
    server = Server(
        {"/": app}, port=port, address=address, allow_websocket_origin=origins, num_procs=1
    )
    server.start()
    url = f"http://{'localhost' if address == '127.0.0.1' else address}:{port}/"
    print(f"monolayer explore: serving {url} (Ctrl-C to stop)", flush=True)
    if open_browser:
        server.io_loop.add_callback(lambda: webbrowser.open(url))
    try:
        server.io_loop.start()
    finally:
        server.stop()
