"""Reliability: every bad input is one clear stderr line and exit code 2, or a right answer.

The CLI cases call :func:`monolayer.cli.main` in-process. Each must return 2, print exactly
one non-empty line on stderr naming the problem, no traceback, and create nothing in the
working directory. The huge-grid cases return only because they are refused before any
allocation (a peak bound of tracemalloc checks it too).
"""

import math
import os
import tracemalloc

import numpy as np
import pytest

from monolayer import (
    Parameters,
    PhysicalParameters,
    critical_alpha,
    edge_speed,
    front_position,
    growth_rate,
)
from monolayer.baseflow import _coefficients, wetting_state
from monolayer.cli import main
from monolayer.numerics.scalar import T_divided1

PHYSICAL = """[physical]
ell = 100.0
mu = 1.0e4
h = 5.0
T = 1.0
Lc = 12.5
zeta = -2.8
xi = 1.5
"""

FILES = {
    "ok.toml": PHYSICAL,
    "no_lc.toml": PHYSICAL.replace("Lc = 12.5\n", ""),
    "empty_table.toml": "[physical]\n",
    "empty.toml": "",
    "both.toml": PHYSICAL + "[parameters]\nLambda = 1.0\nbeta = 1.0\nalpha = 0.0\n",
    "not_toml.toml": "this is = = not toml\n",
    "binary.toml": b"\xff\xfe\x00garbage\x80",
    "string_table.toml": 'physical = "ell"\n',
    "bad_value.toml": PHYSICAL.replace("mu = 1.0e4", 'mu = "a lot"'),
    "nan_value.toml": PHYSICAL.replace("mu = 1.0e4", "mu = nan"),
    "unknown.toml": "[parameters]\nLambda = 1.0\nbeta = 1.0\nalpha = 0.0\ncolour = 1\n",
    "missing_alpha.toml": "[parameters]\nLambda = 1.0\nbeta = 1.0\n",
    "extra_key.toml": PHYSICAL + "Lambda = 3\n",
    "plain.txt": "hello",
    "big_sweep.toml": 'kind = "critical_alpha"\n[swept]\nLambda = {start = 0, stop = 1, '
    "num = 100000}\nbeta = {start = 0, stop = 1, num = 100000}\n",
    "huge_range.toml": 'kind = "critical_alpha"\n[fixed]\nbeta = 1.0\n[swept]\n'
    "Lambda = {start = 0, stop = 1, num = 1000000000000}\n",
    "step_range.toml": 'kind = "critical_alpha"\n[fixed]\nbeta = 1.0\n[swept]\n'
    "Lambda = {start = 0, stop = 1e15, step = 1}\n",
    "bad_point.toml": 'kind = "critical_alpha"\n[fixed]\nbeta = 1.0\n[swept]\n'
    "Lambda = [1.0, -2.0]\n",
    "sim_amplitude.toml": 'kind = "simulation"\n[fixed]\nLambda = 1.0\nbeta = 1.0\n'
    "alpha = 0.0\nk = 1.0\nt_end = 0.1\namplitude = 5\n",
    "sim_stepper.toml": 'kind = "simulation"\n[fixed]\nLambda = 1.0\nbeta = 1.0\n'
    'alpha = 0.0\nk = 1.0\nt_end = 0.1\nstepper = "euler"\n',
}

D = ["dispersion", "--Lambda", "0", "--beta", "0", "--k", "0.1:1:3"]
A = ["amplitude", "--Lambda", "1", "--beta", "1", "--k", "1", "--t", "0:1:3"]
B = ["base-flow", "--Lambda", "1", "--beta", "1"]

# (id, argv, words the stderr line must contain)
BAD_CLI = [
    # 1. size limits
    ("dispersion-huge-k", D[:-1] + ["0.01:10:1000000000"], ["1,000,000,000", "limit"]),
    ("dispersion-grid", D[:-1] + ["0.1:1:100000", "--L0", "1:2:1000"], ["k x L0", "limit"]),
    ("dispersion-max-points", D + ["--max-points", "2"], ["3 points", "limit of 2"]),
    ("dispersion-max-points-0", D + ["--max-points", "0"], ["--max-points"]),
    ("map-huge-beta", ["map", "--beta", "0:1:100000000"], ["100,000,000", "MAX_POINTS"]),
    ("map-grid", ["map", "--Lambda", "0:1:1000", "--beta", "0:1:1000"], ["41", "limit"]),
    ("amplitude-huge-t", A[:-1] + ["0:1:1000000000"], ["--t", "limit"]),
    ("amplitude-grid", A[:-3] + ["0.1:1:10000", "--t", "0:1:10000"], ["t x k", "limit"]),
    ("sweep-grid", ["sweep", "{big_sweep.toml}", "--serial"], ["10,000,000,000", "--max-jobs"]),
    ("sweep-range", ["sweep", "{huge_range.toml}", "--serial"], ["range", "limit"]),
    ("sweep-step-range", ["sweep", "{step_range.toml}", "--serial"], ["range", "limit"]),
    ("sweep-max-jobs", ["sweep", "{bad_point.toml}", "--max-jobs", "1"], ["2 jobs", "limit"]),
    # 2. output paths and OS errors
    ("dispersion-out-empty", D + ["--out", ""], ["--out", "empty"]),
    ("dispersion-out-dir", D + ["--out", "{dir}"], ["directory"]),
    ("dispersion-out-under-file", D + ["--out", "{plain.txt}/x.nc"], ["is a file"]),
    ("dispersion-plot-dir", D + ["--plot", "{dir}"], ["--plot", "directory"]),
    ("amplitude-out-dir", A + ["--out", "{dir}"], ["directory"]),
    ("map-out-under-file", ["map", "--out", "{plain.txt}/sub/m.nc"], ["is a file"]),
    ("figures-gallery-dir", ["figures", "--gallery", "{dir}", "--out", "{new}"], ["--gallery"]),
    ("figures-out-file", ["figures", "--out", "{plain.txt}"], ["--out", "is a file"]),
    ("figures-cache-file", ["figures", "--cache", "{plain.txt}", "--out", "{new}"], ["--cache"]),
    ("sweep-out-file", ["sweep", "{bad_point.toml}", "--out", "{plain.txt}"], ["is a file"]),
    ("sweep-file-dir", ["sweep", "{dir}"], ["directory"]),
    ("sweep-file-missing", ["sweep", "{new}.toml"], ["does not exist"]),
    ("sweep-file-binary", ["sweep", "{binary.toml}"], ["UTF-8"]),
    # 3. --physical files and conflicts
    ("physical-missing-key", B[:1] + ["--physical", "{no_lc.toml}"], ["'Lc'", "no_lc.toml"]),
    ("physical-empty-table", B[:1] + ["--physical", "{empty_table.toml}"], ["missing", "ell"]),
    ("physical-empty-file", B[:1] + ["--physical", "{empty.toml}"], ["empty", "empty.toml"]),
    ("physical-directory", B[:1] + ["--physical", "{dir}"], ["directory"]),
    ("physical-not-toml", B[:1] + ["--physical", "{not_toml.toml}"], ["not valid TOML"]),
    ("physical-binary", B[:1] + ["--physical", "{binary.toml}"], ["UTF-8"]),
    ("physical-missing-file", B[:1] + ["--physical", "{new}.toml"], ["does not exist"]),
    ("physical-string-table", B[:1] + ["--physical", "{string_table.toml}"], ["table"]),
    ("physical-bad-value", B[:1] + ["--physical", "{bad_value.toml}"], ["'mu'", "real"]),
    ("physical-nan-value", B[:1] + ["--physical", "{nan_value.toml}"], ["'mu'", "finite"]),
    ("physical-unknown-key", B[:1] + ["--physical", "{unknown.toml}"], ["colour"]),
    ("physical-missing-alpha", B[:1] + ["--physical", "{missing_alpha.toml}"], ["'alpha'"]),
    ("physical-extra-key", B[:1] + ["--physical", "{extra_key.toml}"], ["Lambda"]),
    ("physical-and-params", B[:1] + ["--physical", "{both.toml}"], ["both", "[physical]"]),
    ("physical-and-Lambda", B[:1] + ["--physical", "{ok.toml}", "--Lambda", "1"], ["--Lambda"]),
    (
        "physical-and-alpha",
        ["critical-alpha", "--physical", "{ok.toml}", "--beta", "1"],
        ["--beta", "one or the other"],
    ),
    (
        "dispersion-physical-and-Ca",
        ["dispersion", "--physical", "{ok.toml}", "--Ca", "0.1"],
        ["--Ca"],
    ),
    ("map-physical-and-alpha", ["map", "--physical", "{ok.toml}", "--alpha", "-1"], ["--alpha"]),
    # 4. extreme and non-finite values
    ("base-flow-nan-Lambda", ["base-flow", "--Lambda", "nan", "--beta", "1"], ["finite"]),
    ("base-flow-inf-beta", ["base-flow", "--Lambda", "1", "--beta", "inf"], ["finite"]),
    ("base-flow-inf-L0", B + ["--L0", "inf"], ["--L0"]),
    ("base-flow-negative-L0", B + ["--L0", "-1"], ["--L0"]),
    ("base-flow-tiny-L0", B + ["--L0", "1e-300"], ["L0", "1e-100"]),
    (
        "base-flow-overflow",
        ["base-flow", "--Lambda", "0", "--beta", "0", "--L0", "1e200"],
        ["overflows"],
    ),
    ("critical-alpha-negative", ["critical-alpha", "--Lambda", "-1", "--beta", "1"], [">= 0"]),
    ("critical-alpha-nan", ["critical-alpha", "--Lambda", "1", "--beta", "nan"], ["finite"]),
    ("dispersion-k-nan", D[:-1] + ["nan"], ["--k"]),
    ("dispersion-k-inf-range", D[:-1] + ["0.1:inf:3"], ["finite"]),
    ("dispersion-k-zero", D[:-1] + ["0,1"], ["> 0"]),
    ("dispersion-k-garbage", D[:-1] + ["a:b"], ["START:STOP:NUM"]),
    ("dispersion-huge-Lambda", ["dispersion", "--Lambda", "1e308", "--beta", "0"], ["Lambda"]),
    ("dispersion-Lambda-1e7", ["dispersion", "--Lambda", "1e7", "--beta", "1"], ["accuracy"]),
    ("dispersion-missing", ["dispersion", "--Lambda", "1"], ["--beta"]),
    ("amplitude-t-decreasing", A[:-1] + ["3,2,1"], ["non-decreasing"]),
    ("amplitude-t-negative", A[:-2] + ["--t=-1:1:3"], [">= 0"]),
    ("usage-error", ["dispersion", "--bogus"], ["unrecognized", "--help"]),
    ("usage-no-value", A[:-1], ["--t", "expected one argument"]),
    ("map-Lambda-negative", ["map", "--Lambda", "-1:1:3"], ["Lambda"]),
    ("map-Ca-nan", ["map", "--Ca", "nan"], ["finite"]),
    # 5. sweep points checked before any job
    ("sweep-bad-point", ["sweep", "{bad_point.toml}", "--serial"], ["Lambda = -2.0"]),
    ("sweep-sim-amplitude", ["sweep", "{sim_amplitude.toml}", "--serial"], ["amplitude"]),
    ("sweep-sim-stepper", ["sweep", "{sim_stepper.toml}", "--serial"], ["stepper"]),
]


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """A folder with the input files; the test runs inside it."""
    inputs = tmp_path / "inputs"
    inputs.mkdir()
    for name, text in FILES.items():
        path = inputs / name
        if isinstance(text, bytes):
            path.write_bytes(text)
        else:
            path.write_text(text)
    (inputs / "dir").mkdir()
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("MONOLAYER_MAX_POINTS", raising=False)
    monkeypatch.delenv("MONOLAYER_MAX_JOBS", raising=False)
    return tmp_path


def _expand(arg: str, inputs) -> str:
    if arg.startswith("{") and "}" in arg:
        name, rest = arg[1:].split("}", 1)
        target = {"dir": inputs / "dir", "new": inputs / "new"}.get(name, inputs / name)
        return str(target) + rest
    return arg


def _snapshot(root) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")}


@pytest.mark.parametrize(("argv", "words"), [c[1:] for c in BAD_CLI], ids=[c[0] for c in BAD_CLI])
def test_bad_cli_input(workdir, capsys, argv, words):
    inputs = workdir / "inputs"
    argv = [_expand(a, inputs) for a in argv]
    before = _snapshot(workdir)
    tracemalloc.start()
    try:
        code = main(argv)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    out = capsys.readouterr()
    lines = [line for line in out.err.splitlines() if line.strip()]
    assert code == 2, out.err
    assert len(lines) == 1, out.err
    assert "error:" in lines[0] and "Traceback" not in out.err
    for word in words:
        assert word in lines[0], lines[0]
    assert _snapshot(workdir) == before, "a file or folder was created"
    assert peak < 200e6, f"{peak / 1e6:.0f} MB allocated before refusing"


def test_max_points_environment(workdir, capsys, monkeypatch):
    monkeypatch.setenv("MONOLAYER_MAX_POINTS", "2")
    assert main(D) == 2
    assert "limit of 2" in capsys.readouterr().err
    monkeypatch.setenv("MONOLAYER_MAX_POINTS", "many")
    assert main(D) == 2
    assert "MONOLAYER_MAX_POINTS" in capsys.readouterr().err
    monkeypatch.setenv("MONOLAYER_MAX_POINTS", "3")
    assert main(D) == 0  # exactly at the limit


def test_good_output_is_written_without_temporaries(workdir, capsys):
    out = workdir / "new" / "d.nc"
    assert main(D + ["--out", str(out)]) == 0
    assert out.is_file()
    assert not list(out.parent.glob(".*tmp"))


def test_amplitude_prints_no_numba_warning(workdir, capsys):
    assert main(A) == 0
    assert "warning" not in capsys.readouterr().err


# --- API cases: ValueError / TypeError with clear messages ------------------------------
BAD_API = [
    ("growth_rate-nan-k", lambda: growth_rate(np.nan, 1, 1, 1, 0), "finite"),
    ("growth_rate-k-zero", lambda: growth_rate(0.0, 1, 1, 1, 0), "k must be > 0"),
    ("growth_rate-inf-L0", lambda: growth_rate(1, np.inf, 1, 1, 0), "finite"),
    ("growth_rate-Lambda-1e308", lambda: growth_rate(1, 1, 1e308, 1, 0), "Lambda"),
    ("growth_rate-Lambda-1e6", lambda: growth_rate(1, 1, 1e6, 1, -0.5), "accuracy"),
    ("growth_rate-negative-Ca", lambda: growth_rate(1, 1, 1, 1, 0, -1), ">= 0"),
    ("growth_rate-tiny-L0", lambda: growth_rate(1, 1e-300, 1, 1, 0), "1e-100"),
    ("critical_alpha-nan", lambda: critical_alpha(np.nan, 1), "finite"),
    ("critical_alpha-inf", lambda: critical_alpha(np.inf, 1), "finite"),
    ("critical_alpha-negative-beta", lambda: critical_alpha(1, -1), ">= 0"),
    ("critical_alpha-L0-zero", lambda: critical_alpha(1, 1, 0.0), "> 0"),
    ("edge_speed-nan-alpha", lambda: edge_speed(1, 1, 1, np.nan), "finite"),
    ("edge_speed-overflow", lambda: edge_speed(1e200, 0, 0, 0), "overflows"),
    ("front_position-nan-t", lambda: front_position([0, np.nan], 1, 1, 0), "finite"),
    ("front_position-decreasing", lambda: front_position([2, 1], 1, 1, 0), "non-decreasing"),
    ("front_position-bad-L0", lambda: front_position([1], 1, 1, 0, np.inf), "L0_initial"),
    ("Parameters-nan", lambda: Parameters(np.nan, 1, 0), "finite"),
    ("Parameters-inf", lambda: Parameters(1, np.inf, 0), "finite"),
    ("Parameters-str", lambda: Parameters("1", 1, 0), "real number"),
    ("Parameters-bool", lambda: Parameters(True, 1, 0), "real number"),
    ("Parameters-negative", lambda: Parameters(-1, 1, 0), "'Lambda' must be >= 0"),
    ("Parameters-from_dict-missing", lambda: Parameters.from_dict({"Lambda": 1}), "'beta'"),
    ("Physical-nan", lambda: PhysicalParameters(100, np.nan, 5, 1, 10, -1, 1), "'mu'"),
    ("Physical-zero-ell", lambda: PhysicalParameters(0, 1e4, 5, 1, 10, -1, 1), "'ell' must be >"),
    ("Physical-from_dict-missing", lambda: PhysicalParameters.from_dict({"ell": 1}), "'Lc'"),
    ("Physical-from_dict-unknown", lambda: PhysicalParameters.from_dict({"x": 1}), "'x'"),
]


@pytest.mark.parametrize(("call", "words"), [c[1:] for c in BAD_API], ids=[c[0] for c in BAD_API])
def test_bad_api_input(call, words):
    with pytest.raises((ValueError, TypeError), match=None) as info:
        call()
    assert words in str(info.value)


def test_physical_from_toml_names_file(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text("[physical]\nell = 100.0\n")
    with pytest.raises(ValueError, match=r"'mu'.*p\.toml|p\.toml.*'mu'"):
        PhysicalParameters.from_toml(path)


# --- correct answers at extreme values ---------------------------------------------------
def _old_parts(L, Lambda, beta):
    """The divided-difference closed form (module docstring of baseflow), as printed."""
    lam_coth, c2 = _coefficients(np.float64(L), np.float64(Lambda))
    q2 = 0.5 * beta
    E0 = -0.5 * lam_coth * T_divided1(Lambda**2, q2, L)
    E1 = 0.5 * np.tanh(math.sqrt(q2) * L) / math.sqrt(q2) + c2 * T_divided1(4 * Lambda**2, q2, L)
    return E0, E1


@pytest.mark.parametrize("Lambda", [1.5, 3.0, 10.0, 1e2, 1e3])
@pytest.mark.parametrize("beta", [0.1, 1.0, 2.0])
def test_rearranged_base_flow_matches_closed_form(Lambda, beta):
    """For Lambda L0 >= 1 the rearranged form equals the divided-difference form where the
    latter still has its digits (it loses ~ log10(2 Lambda T(q^2)) to cancellation)."""
    E0, E1 = _old_parts(1.0, Lambda, beta)
    assert float(edge_speed(1.0, Lambda, beta, 0.0)) == pytest.approx(E0, rel=1e-12)
    assert float(edge_speed(1.0, Lambda, beta, -1.0)) == pytest.approx(E0 - E1, rel=1e-11)
    assert float(critical_alpha(Lambda, beta)) == pytest.approx(-E0 / E1, rel=1e-11)


def _alpha_c_large(Lambda, beta, L0=1.0):
    """alpha_c = -2 T(q^2) + (2 - tanh^2(q L0))/Lambda + O(1/Lambda^2), T = tanh(qL0)/q."""
    q = math.sqrt(beta / 2)
    th = math.tanh(q * L0)
    T = th / q if q > 0 else L0
    return -2 * T + (2 - th**2) / Lambda


@pytest.mark.parametrize("Lambda", [1e3, 1e4, 1e5, 1e6])
@pytest.mark.parametrize("beta", [0.0, 1.0, 3.2])
def test_critical_alpha_large_Lambda_asymptote(Lambda, beta):
    """Two-term asymptote, error O(1/Lambda^2): relative 1e-6 at 1e3 and 1e-12 at 1e6."""
    exact = float(critical_alpha(Lambda, beta))
    assert exact == pytest.approx(_alpha_c_large(Lambda, beta), rel=2.0 / Lambda**2)


@pytest.mark.parametrize("Lambda", [1e16, 1e18, 1e100, 1e308])
def test_critical_alpha_huge_Lambda(Lambda):
    """The boundary-layer limit -2 tanh(q L0)/q, no nan and no cancellation."""
    assert float(critical_alpha(Lambda, 1.0)) == pytest.approx(_alpha_c_large(Lambda, 1.0), 1e-14)


def test_edge_speed_huge_Lambda_is_one_over_4_Lambda_per_alpha():
    """u0 = T(q^2)/(2 Lambda) + alpha/(4 Lambda) + O(1/Lambda^2)."""
    Lambda, beta, alpha = 1e12, 1.0, -0.5
    q = math.sqrt(beta / 2)
    expected = (math.tanh(q) / q / 2 + alpha / 4) / Lambda
    assert float(edge_speed(1.0, Lambda, beta, alpha)) == pytest.approx(expected, rel=1e-11)


def test_edge_speed_huge_L0_is_long_time_speed():
    """L0 = 1e308: u0 -> 1/(beta + sqrt(2 beta) Lambda); spreading for alpha = 0."""
    assert float(edge_speed(1e308, 1.0, 1.0, 0.0)) == pytest.approx(1 / (1 + math.sqrt(2)), 1e-14)
    assert wetting_state(Parameters(1.0, 1.0, 0.0), 1e308) == "spreading"
    assert float(critical_alpha(1.0, 1.0, 1e308)) < 0


def test_growth_rate_scales_as_one_over_Lambda():
    """omega ~ Omega(k)/Lambda: Lambda omega changes by O(1/Lambda) from 1e3 to 1e4."""
    k = np.array([0.1, 1.0, 3.0])
    w3 = 1e3 * growth_rate(k, 1.0, 1e3, 1.0, -0.5)
    w4 = 1e4 * growth_rate(k, 1.0, 1e4, 1.0, -0.5)
    np.testing.assert_allclose(w4, w3, rtol=3e-3)
    assert np.all(np.isfinite(w4))


def test_growth_rate_large_L0_allowed():
    """Large L0 alone is no reason to refuse (amplitude runs reach L_max = 1e5)."""
    w = growth_rate([0.1, 1.0], 1e5, 8.0, 0.1, 0.0)
    assert np.all(np.isfinite(w))


def test_no_readonly_broadcast_reaches_numba(recwarn):
    growth_rate(np.array([1.0]), 1.0, 1.0, 1.0, 0.0)
    edge_speed(np.linspace(1, 2, 3), 1.0, 1.0, 0.0)
    assert not [w for w in recwarn if "broadcast" in str(w.message)]


def test_env_limits_are_documented():
    from monolayer.cli import build_parser

    help_text = build_parser()._subparsers._group_actions[0].choices["dispersion"].format_help()
    assert "MONOLAYER_MAX_POINTS" in help_text and "--max-points" in help_text
    assert os.environ.get("MONOLAYER_MAX_POINTS") is None or True
