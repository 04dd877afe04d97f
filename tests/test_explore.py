"""``monolayer explore``: the page's model against the library, its bad-input messages, the
simulate config it writes, and the page itself in a real headless browser.

The browser test needs Debian's chromium and chromium-driver (``make test`` installs them
when it runs as root) and selenium (the ``dev``/``test`` extras). Without a browser it
fails with a message saying so; ``MONOLAYER_NO_BROWSER=1`` turns that into a skip.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

import monolayer as ml
from monolayer.baseflow import critical_alpha, edge_speed, wetting_state
from monolayer.explore import model
from monolayer.explore.runconfig import simulate_config
from monolayer.linear.stability import LinearStability, most_unstable_map
from monolayer.parameters import Parameters, PhysicalParameters

ROOT = Path(__file__).resolve().parents[1]
SCREENSHOT = ROOT / "docs" / "img" / "explore.png"
CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"


# --- the model: every number is the library's ---------------------------------------------
def test_default_point_is_the_physical_example_converted():
    point = model.read_point(model.default_texts(), "physical")
    assert point.ok and point.physical == model.DEFAULT_PHYSICAL
    assert point.params == model.DEFAULT_PHYSICAL.to_dimensionless()
    for name in model.DIMENSIONLESS:  # the groups shown are the converted ones
        assert point.fields[name].value == getattr(point.params, name)
    assert all(not f.error and not f.note for f in point.fields.values())


def test_editing_a_physical_value_updates_the_groups():
    point = model.read_point({"Lc": "25", "xi": "2"}, "physical")
    expected = PhysicalParameters(
        ell=200.0, mu=1e5, h=5.0, T=0.2, Lc=25.0, zeta=-10.0, xi=2.0
    ).to_dimensionless()
    assert point.params == expected
    assert point.fields["Lambda"].value == expected.Lambda == 8.0


def test_dimensionless_source_ignores_the_physical_fields():
    point = model.read_point({"Lambda": "2", "beta": "0.5", "alpha": "-1", "mu": "-1"})
    assert point.ok and point.physical is None
    assert point.params == Parameters(2.0, 0.5, -1.0, 0.0)
    assert "mu" not in point.errors()
    assert point.fields["mu"].error  # still shown next to the field


@pytest.mark.parametrize(
    "params", [Parameters(4.0, 0.4, -1.25), Parameters(0.0, 0.0, 0.0), Parameters(1, 0.1, -3, 0.01)]
)
def test_dispersion_equals_linear_stability(params):
    d = model.dispersion(params, L0=1.3)
    ls = LinearStability(params, L0_initial=1.3)
    best = ls.most_unstable()
    assert (d.k_max, d.omega_max, d.at_boundary) == (best.k, best.omega, best.at_boundary)
    np.testing.assert_array_equal(d.omega, ml.growth_rate(d.k, 1.3, *params.to_dict().values()))
    assert d.wavelength == 2 * np.pi / best.k


def test_evolution_equals_perturbation_amplitude_and_base_flow():
    p = Parameters(1.0, 0.1, -0.5, 0.002)
    ks = (0.5, 1.0, 2.0)
    e = model.evolution(p, ks, t_max=15.0, L0=1.0)
    res = ml.perturbation_amplitude(
        ks, np.linspace(0, 15, model.N_T), 1.0, 0.1, -0.5, 0.002,
        rtol=model.RTOL, atol=model.ATOL, L_max=model.L_MAX, L_min=model.L_MIN,
    )  # fmt: skip
    np.testing.assert_array_equal(e.L0, res.L0)
    np.testing.assert_array_equal(e.amplitude, res.amplitude)
    np.testing.assert_array_equal(e.u0, edge_speed(res.L0, 1.0, 0.1, -0.5))
    assert e.alpha_c == float(critical_alpha(1.0, 0.1))
    assert e.wetting == wetting_state(p) == "spreading" and e.state == "spreading"
    np.testing.assert_array_equal(e.u0_alpha, edge_speed(1.0, 1.0, 0.1, e.alpha_grid))
    assert e.alpha_grid.min() < e.alpha_c < e.alpha_grid.max()


def test_states_blow_up_retraction_quiescent():
    blow = model.evolution(Parameters(0, 0, 0), (1.0,), 10.0)
    assert blow.state == "blow-up" and abs(blow.t_singular - 6.0) < 1e-3
    ac = float(critical_alpha(1.0, 1.0))
    back = model.evolution(Parameters(1.0, 1.0, ac - 1.0), (1.0,), 10.0)
    assert back.state == "retraction" and back.u0[0] < 0
    rest = model.evolution(Parameters(1.0, 1.0, ac), (1.0,), 10.0)
    assert rest.state == "quiescent" and rest.wetting == "critical"


def test_maps_equal_most_unstable_map_and_are_cached():
    m = model.maps(-0.7, 0.0, 1.0)
    ds = most_unstable_map(model.MAP_LAMBDA, model.MAP_BETA, -0.7, 0.0, L0=1.0)
    np.testing.assert_array_equal(m.k_max, ds.k_max.values)
    np.testing.assert_array_equal(m.omega_max, ds.omega_max.values)
    np.testing.assert_array_equal(
        m.alpha_c, critical_alpha(model.MAP_LAMBDA[:, None], model.MAP_BETA[None, :])
    )
    hits, misses = model.map_cache_info()
    model.maps(-0.7, 0.0, 1.0)
    assert model.map_cache_info() == (hits + 1, misses)


def test_units_are_the_physical_scales():
    u = model.units(model.DEFAULT_PHYSICAL)
    ph = model.DEFAULT_PHYSICAL
    assert (u.length, u.time, u.velocity) == (ph.length_scale, ph.time_scale, ph.velocity_scale)
    assert model.units(None) is None


def test_disc_critical_radius_is_the_radial_modules(monkeypatch):
    p = Parameters(1.0, 0.1, -0.5)
    if model.radial_available():
        from monolayer.radial import critical_radius

        assert model.disc_critical_radius(p).R == critical_radius(1.0, 0.1, -0.5, 0.0).R

    def missing(name, *args):
        raise ModuleNotFoundError(f"No module named {name!r}", name=name)

    monkeypatch.setattr(model.importlib, "import_module", missing)
    assert not model.radial_available() and model.disc_critical_radius(p) is None


# --- bad input: a message, never an exception ---------------------------------------------
@pytest.mark.parametrize(
    "source, texts, field, words",
    [
        ("physical", {"mu": "-1"}, "mu", "must be > 0 Pa min"),
        ("physical", {"mu": "abc"}, "mu", "not a number: 'abc'"),
        ("physical", {"ell": ""}, "ell", "empty"),
        ("physical", {"T": "nan"}, "T", "finite"),
        ("physical", {"xi": "-0.1"}, "xi", "must be >= 0"),
        ("dimensionless", {"Lambda": "-1"}, "Lambda", "must be >= 0"),
        ("dimensionless", {"beta": "1,5"}, "beta", "not a number"),
        ("dimensionless", {"Ca": "inf"}, "Ca", "finite"),
        ("dimensionless", {"L0": "0"}, "L0", "> 0"),
        ("dimensionless", {"t_max": "1e9"}, "t_max", "<= 1000"),
        ("dimensionless", {"ks": "0.5, x"}, "ks", "not a number"),
        ("dimensionless", {"ks": "-1"}, "ks", "> 0"),
    ],
)
def test_bad_input_is_a_message(source, texts, field, words):
    point = model.read_point(texts, source)
    assert not point.ok
    assert words in point.errors()[field]
    assert point.message


def test_values_outside_table1_are_flagged():
    point = model.read_point({"ell": "50", "Lc": "100"}, "physical")
    assert point.ok  # valid, only flagged
    assert "outside the paper's Table 1 range [100, 400] um" in point.fields["ell"].note
    assert point.fields["Lambda"].note == "outside Table 1 [1, 8]"  # 50/100 = 0.5
    dimless = model.read_point({"Lambda": "20", "alpha": "0.5", "Ca": "0"})
    assert dimless.fields["Lambda"].note and dimless.fields["alpha"].note
    assert dimless.fields["Ca"].note == ""  # no edge tension is the paper's default
    assert model.read_point({"Ca": "0.01"}).fields["Ca"].note == ""


# --- the simulate configuration -----------------------------------------------------------
def test_simulate_config_validates_and_follows_the_linear_theory():
    from monolayer.freeboundary.config import load_config
    from monolayer.freeboundary.mesh import default_edge_h

    p = Parameters(1.0, 0.1, -0.5)
    sc = simulate_config(p)
    cfg = load_config(sc.text)
    best = LinearStability(p).most_unstable()
    assert cfg.params == p and cfg.physical is None
    assert cfg.initial.k == best.k == sc.k
    assert cfg.t_end == pytest.approx(3.0 / best.omega, rel=1e-3)
    assert cfg.mesh.h_edge == sc.h_edge <= default_edge_h(p.Lambda)
    assert 0 < cfg.time.dt_max <= cfg.t_end / 20

    ph = model.DEFAULT_PHYSICAL
    cfg = load_config(simulate_config(ph.to_dimensionless(), ph).text)
    assert cfg.physical == ph and cfg.params == ph.to_dimensionless()

    blow = load_config(simulate_config(Parameters(0, 0, 0)).text)  # blows up at t = 6
    assert blow.t_end < 6.0


# --- the page without a browser -----------------------------------------------------------
def test_page_updates_and_reports_bad_input(tmp_path):
    from bokeh.document import Document

    from monolayer.explore.app import make_document

    page = make_document(Document(), config_path=str(tmp_path / "run.toml"))
    assert f'data-value="{model.dispersion(page.point.params).k_max!r}"' in page.summary.text
    page.set_text("mu", "-1")
    assert "must be &gt; 0" in page.messages["mu"].text and "last valid" in page.status.text
    page.set_text("mu", "abc")
    assert "not a number" in page.messages["mu"].text
    page.move_slider("beta", 1.2)  # back to a usable point, from the groups
    p = page.point.params
    assert page.source == "dimensionless" and p.beta == 1.2
    assert f'data-value="{float(critical_alpha(p.Lambda, p.beta))!r}"' in page.summary.text
    assert set(page.timings) >= {"dispersion", "evolution", "maps", "total"}
    page._on_write_config()
    from monolayer.freeboundary.config import load_config

    assert load_config(tmp_path / "run.toml").params == p


def test_cli_explore_refuses_a_bad_port(capsys):
    from monolayer.cli import main

    assert main(["explore", "--port", "0", "--no-browser"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--port" in err[0]


# --- the page in a real browser -----------------------------------------------------------
_FIND = """
const find = (root, sel) => {
  const r = root.querySelector(sel); if (r) return r;
  for (const el of root.querySelectorAll('*')) {
    if (el.shadowRoot) { const f = find(el.shadowRoot, sel); if (f) return f; }
  }
  return null;
};
"""


def _need_browser() -> None:
    """Fail loudly without a browser (skip only on the explicit opt-out)."""
    missing = [p for p in (CHROMIUM, CHROMEDRIVER) if not os.access(p, os.X_OK)]
    try:
        import selenium  # noqa: F401
    except ImportError:
        missing.append("selenium (pip install -e '.[dev]')")
    if not missing:
        return
    reason = (
        f"the browser test of monolayer explore needs {', '.join(missing)}: "
        "`make test` installs chromium and chromium-driver with apt-get when run as root "
        "(`apt-get install -y --no-install-recommends chromium chromium-driver`)"
    )
    if os.environ.get("MONOLAYER_NO_BROWSER") == "1":
        pytest.skip(f"MONOLAYER_NO_BROWSER=1: {reason}")
    pytest.fail(f"{reason}; set MONOLAYER_NO_BROWSER=1 to skip it", pytrace=False)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def server(tmp_path):
    _need_browser()
    port = _free_port()
    log = open(tmp_path / "server.log", "w+")  # noqa: SIM115
    proc = subprocess.Popen(
        [sys.executable, "-m", "monolayer", "explore", "--port", str(port), "--no-browser"],
        cwd=tmp_path,
        stdout=log,
        stderr=subprocess.STDOUT,
    )
    url = f"http://localhost:{port}/"
    deadline = time.monotonic() + 60
    while True:
        try:
            with urllib.request.urlopen(url, timeout=5) as r:
                if r.status == 200:
                    break
        except OSError:
            pass
        if proc.poll() is not None or time.monotonic() > deadline:
            log.seek(0)
            proc.kill()
            pytest.fail(f"monolayer explore did not start:\n{log.read()}", pytrace=False)
        time.sleep(0.3)
    try:
        yield url, tmp_path
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
        log.close()


@pytest.fixture
def browser():
    _need_browser()
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    profile = tempfile.mkdtemp(prefix="explore-chromium-")
    for arg in (
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-dev-shm-usage",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--window-size=1720,1260",
        f"--user-data-dir={profile}",
    ):
        options.add_argument(arg)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    driver.set_script_timeout(20)
    try:
        yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


class _Page:
    """The served page, reached through Bokeh's shadow DOM."""

    def __init__(self, driver):
        self.d = driver

    def element(self, host: str, inner: str):
        js = _FIND + (
            "const h = find(document, arguments[0]); if (!h) return null;"
            "return find(h.shadowRoot || h, arguments[1]);"
        )
        return self.d.execute_script(js, host, inner)

    def value(self, key: str) -> str | None:
        js = _FIND + "const e = find(document, '#v-' + arguments[0]);"
        return self.d.execute_script(js + "return e ? e.getAttribute('data-value') : null;", key)

    def message(self, name: str) -> str:
        js = _FIND + (
            "const h = find(document, '.ml-msg-' + arguments[0]);"
            "const e = h && find(h.shadowRoot || h, '.ml-error, .ml-note');"
            "return e ? e.textContent : '';"
        )
        return self.d.execute_script(js, name)

    def wait(self, condition, what: str, timeout: float = 15.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            result = condition()
            if result:
                return result
            time.sleep(0.05)
        raise AssertionError(f"timed out waiting for {what}")

    def type(self, name: str, text: str) -> None:
        from selenium.webdriver.common.keys import Keys

        box = self.element(f".ml-input-{name}", "input")
        old = box.get_attribute("value") or ""
        # delete the old text key by key (clear() would send an empty value first)
        box.send_keys(Keys.END + Keys.BACKSPACE * len(old) + text + Keys.ENTER)

    def params(self) -> Parameters:
        return Parameters(*(float(self.value(n)) for n in model.DIMENSIONLESS))

    def check_library_values(self) -> Parameters:
        """The displayed k_S,m and alpha_c are the library's at the displayed point."""
        p = self.params()
        assert self.value("k_Sm") == repr(LinearStability(p).most_unstable().k)
        assert self.value("alpha_c") == repr(float(critical_alpha(p.Lambda, p.beta)))
        return p


def test_explore_page_in_a_headless_browser(server, browser):
    from selenium.webdriver.common.action_chains import ActionChains

    url, cwd = server
    browser.get(url)
    page = _Page(browser)
    page.wait(lambda: page.value("k_Sm"), "the first summary", timeout=30)
    assert page.check_library_values() == model.DEFAULT_PARAMETERS

    # type a physical value: the groups follow PhysicalParameters.to_dimensionless()
    page.type("Lc", "25")
    page.wait(lambda: page.value("Lambda") == repr(8.0), "Lambda = ell/Lc = 8")
    p = page.check_library_values()
    assert (
        p
        == PhysicalParameters(
            ell=200.0, mu=1e5, h=5.0, T=0.2, Lc=25.0, zeta=-10.0, xi=1.0
        ).to_dimensionless()
    )
    k_before, ac_before = page.value("k_Sm"), page.value("alpha_c")

    # drag the beta slider: the page switches to the groups and recomputes
    handle = page.element(".ml-slider-beta", ".noUi-handle")
    ActionChains(browser).drag_and_drop_by_offset(handle, 60, 0).perform()
    page.wait(lambda: page.value("beta") != repr(p.beta), "a new beta from the slider")
    page.wait(lambda: page.value("k_Sm") != k_before, "a new k_S,m")
    p = page.check_library_values()
    assert p.beta > 0.4 and page.value("alpha_c") != ac_before

    # bad input: the message appears next to the field and the page keeps working
    page.type("mu", "abc")
    page.wait(lambda: "not a number: 'abc'" in page.message("mu"), "the non-number message")
    page.type("mu", "-1")
    page.wait(lambda: "must be > 0 Pa min" in page.message("mu"), "the negative-mu message")
    page.type("mu", "1e5")
    page.wait(lambda: page.message("mu") == "", "the message to go")
    page.wait(lambda: page.value("Lambda") == repr(8.0), "the physical point back")
    page.type("Lc", "50")
    page.wait(lambda: page.value("Lambda") == repr(4.0), "the default point back")
    assert page.check_library_values() == model.DEFAULT_PARAMETERS

    # the config button writes a validated monolayer simulate configuration
    page.element(".ml-config-button", "button").click()
    written = cwd / "explore_simulate.toml"
    page.wait(written.exists, "the config file")
    from monolayer.freeboundary.config import load_config

    cfg = load_config(written)
    assert cfg.physical == model.DEFAULT_PHYSICAL
    assert cfg.initial.k == LinearStability(cfg.params).most_unstable().k
    time.sleep(0.5)  # let the last redraw land
    SCREENSHOT.parent.mkdir(parents=True, exist_ok=True)
    assert browser.save_screenshot(str(SCREENSHOT))
