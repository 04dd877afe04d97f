"""The gallery's discs figure (``monolayer figures --only discs``): quick-mode compute, the
agreement of the free-boundary disc runs with the radial theory it reports, the plot, and
its registration among the figures.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest

from monolayer import radial
from monolayer.cli import main
from monolayer.figures import FIGURES, PAPER_FIGURES, discs, figure_label, parse_only
from monolayer.figures.cache import RunCache
from monolayer.figures.context import Context


@pytest.fixture(scope="module")
def quick(tmp_path_factory) -> dict:
    pytest.importorskip("ngsolve")
    cache = RunCache(tmp_path_factory.mktemp("discs_cache"))
    return discs.compute(Context(quick=True, nonlinear=True, cache=cache, log=lambda _m: None))


def test_runs_reach_their_final_times(quick: dict) -> None:
    runs = [tr["run"] for tr in quick["trajectories"].values()] + [quick["fingering"]["run"]]
    for run in runs:
        assert run.status == "reached_end", run.line()
        assert run.t[-1] == pytest.approx(discs.QUICK_T[run.name])
    assert quick["fingering"]["run"].fields["u"].shape[1] == 6  # P2 nodes of every element


def test_fem_follows_the_radial_theory(quick: dict) -> None:
    """What panels (c), (e), (f) report: R(t) within 1e-3 of radial.radius (measured 3e-8
    and 7e-7 in quick mode, 1e-7 and 8e-6 in full); the mode-12 amplitude of the fingering
    disc within 1e-2 of perturbation_amplitude in the linear regime (measured 1.8e-3)."""
    s = discs.summary(quick)
    assert 0 < s["spreading"] < 1e-3
    assert 0 < s["retracting"] < 1e-3
    assert s["fingering_t_linear"] == pytest.approx(discs.QUICK_T[discs.FINGERING])
    assert 0 < s["fingering_linear"] < 1e-2
    # the runs move: the comparison is of dynamics, not of a standing disc
    spread, retract = (quick["trajectories"][n]["run"] for n in (discs.SPREADING, discs.RETRACTING))
    assert spread.series["R_mean"][-1] > 1.15 * spread.series["R_mean"][0]
    assert retract.series["R_mean"][-1] < 0.85 * retract.series["R_mean"][0]
    assert quick["fingering"]["ratio"][-1] > 1.5


def test_the_examples_lie_on_both_sides_of_the_critical_radius(quick: dict) -> None:
    trs = quick["trajectories"]
    Rc = trs[discs.SPREADING]["R_c"]
    assert Rc == pytest.approx(2.070, abs=1e-3)  # the examples' comment
    assert trs[discs.RETRACTING]["R0"] < Rc < trs[discs.SPREADING]["R0"]
    for pt in quick["points"]:
        ref = radial.critical_radius(pt["Lambda"], pt["beta"], pt["alpha"]).R
        assert pt["R_c"] == pytest.approx(ref, rel=1e-12)


def test_maps(quick: dict) -> None:
    """R_c on the map is a sign change of dR/dt; it grows with beta at Lambda = 0 and equals
    the closed form -alpha at Lambda = beta = 0."""
    for alpha, mp in quick["maps"].items():
        Rc = mp["R_c"]
        assert Rc[0, 0] == pytest.approx(-alpha, rel=1e-9)  # (R^2 + alpha R)/8 = 0
        row = Rc[0][np.isfinite(Rc[0])]
        assert np.all(np.diff(row) > 0)
        i, j = 4, 1
        assert math.isfinite(Rc[i, j])
        lam, b = mp["Lambda"][i], mp["beta"][j]
        du = radial.edge_speed(np.array([0.999, 1.001]) * Rc[i, j], lam, b, alpha)
        assert du[0] < 0 < du[1]
        assert np.any(np.isnan(Rc)) and np.any(mp["n_roots"] >= 2)


def test_plot_draws_every_panel(quick: dict, tmp_path: Path) -> None:
    import matplotlib.pyplot as plt

    fig = discs.plot(quick)
    assert len([a for a in fig.axes if a.get_label() != "<colorbar>"]) >= 6
    path = tmp_path / "discs.png"
    fig.savefig(path, dpi=60)
    plt.close(fig)
    grey = mpimg.imread(path)[..., :3].mean(axis=2)
    assert (grey < 0.9).mean() > 0.05 and grey.std() > 0.05


def test_without_nonlinear_runs_the_panels_say_so(quick: dict, tmp_path: Path) -> None:
    """--no-nonlinear: nothing is run, the theory is drawn alone and the panels say why."""
    import matplotlib.pyplot as plt

    ctx = Context(quick=True, nonlinear=False, cache=RunCache(tmp_path), log=lambda _m: None)
    off = {
        "maps": quick["maps"],  # the maps do not depend on the runs
        "points": quick["points"],
        "trajectories": {n: discs._trajectory(ctx, n) for n in (discs.SPREADING, discs.RETRACTING)},
        "fingering": discs._fingering(ctx),
    }
    runs = [tr["run"] for tr in off["trajectories"].values()] + [off["fingering"]["run"]]
    assert all(r.status == "unavailable" and "--no-nonlinear" in r.message for r in runs)
    s = discs.summary(off)
    assert math.isnan(s["spreading"]) and math.isnan(s["fingering_linear"])
    assert np.all(np.isfinite(off["trajectories"][discs.SPREADING]["R"]))  # theory alone
    fig = discs.plot(off)
    texts = [t.get_text() for a in fig.axes for t in a.texts]
    assert sum("--no-nonlinear" in t for t in texts) >= 3
    plt.close(fig)


def test_registered_after_the_paper_figures(tmp_path: Path, capsys) -> None:
    assert FIGURES == (*PAPER_FIGURES, "discs")
    assert parse_only(None)[-2:] == ["fig8", "discs"]
    assert parse_only(["discs,fig2", "4"]) == ["fig2", "fig4", "discs"]
    assert figure_label("discs") == "Discs" and figure_label("fig4") == "Fig. 4"
    with pytest.raises(ValueError, match="discs"):
        parse_only(["disc"])
    assert main(["figures", "--only", "disk", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "unknown figure 'disk'" in err and "discs" in err
    assert not list(tmp_path.glob("*.png"))
