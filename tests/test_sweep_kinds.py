"""The physics kinds through the sweep layer, and the shipped example sweep files."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from monolayer.sweep import sweep
from monolayer.sweep.kinds import KINDS, get_kind
from monolayer.sweep.spec import Sweep, load_sweep

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("sweep_*.toml")), ids=lambda p: p.name)
def test_example_files_are_valid(path: Path) -> None:
    spec = load_sweep(path)
    assert spec.n_jobs >= 4
    expected = {
        "sweep_alpha_c.toml": {"alpha_c"},
        "sweep_kmax.toml": {"k_max", "omega_max"},
        "sweep_nonlinear_small.toml": {"L1", "L_mean", "area"},
    }.get(path.name, set())
    assert expected <= set(spec.kind_info.outputs)


def test_every_kind_has_checked_signature() -> None:
    for name in ("critical_alpha", "most_unstable", "growth_rate", "edge_speed", "simulation"):
        kind = KINDS[name]
        assert kind.outputs and kind.description
        for p in kind.parameters.values():
            assert p.type in (float, int, str, bool), (name, p.name)


def test_paper_maps_small(tmp_path: Path) -> None:
    """alpha_c and (k_S,m, omega_S,m) maps on a small grid agree with the library."""
    from monolayer.baseflow import critical_alpha
    from monolayer.linear.stability import LinearStability
    from monolayer.parameters import Parameters

    grid = {"Lambda": [1, 8], "beta": [0.04, 3.2]}
    ds = sweep("critical_alpha", swept=grid, serial=True, progress=False)
    np.testing.assert_allclose(
        ds.alpha_c.values, critical_alpha(np.array([[1.0], [8.0]]), np.array([0.04, 3.2]))
    )
    assert (ds.alpha_c < 0).all()  # contractility is needed to retract

    ds = sweep(
        "most_unstable",
        swept={**grid, "alpha": [0, -1]},
        out=tmp_path / "kmax",
        serial=True,
        progress=False,
    )
    assert ds.k_max.dims == ("Lambda", "beta", "alpha") and (tmp_path / "kmax/results.nc").exists()
    ref = LinearStability(Parameters(8.0, 3.2, -1.0)).most_unstable()
    point = ds.sel(Lambda=8.0, beta=3.2, alpha=-1.0)
    assert float(point.k_max) == pytest.approx(ref.k, rel=1e-12)
    assert float(point.omega_max) == pytest.approx(ref.omega, rel=1e-12)


def test_growth_rate_and_edge_speed_zip() -> None:
    from monolayer.baseflow import edge_speed
    from monolayer.linear.exact import growth_rate

    ds = sweep(
        "growth_rate",
        fixed={"Lambda": 1.0, "beta": 1.0, "alpha": -0.9},
        swept={"k": [0.1, 1, 3], "L0": [1, 1.5, 2]},
        combine="zip",
        serial=True,
        progress=False,
    )
    np.testing.assert_allclose(
        ds.omega.values, growth_rate(np.array([0.1, 1, 3]), np.array([1, 1.5, 2]), 1, 1, -0.9)
    )
    ds = sweep(
        "edge_speed",
        fixed={"beta": 0, "alpha": 0},
        swept={"Lambda": [0]},
        serial=True,
        progress=False,
    )
    assert float(ds.u0[0]) == pytest.approx(1 / 6, rel=1e-9)  # L0^2/6 in the limit
    assert float(ds.u0[0]) == pytest.approx(float(edge_speed(1.0, 0.0, 0.0, 0.0)))


def test_physics_error_is_caught_before_any_job() -> None:
    with pytest.raises(ValueError, match=r"swept\['beta'\].*'beta' must be >= 0"):
        Sweep.build("critical_alpha", {"Lambda": 1}, {"beta": [1, -1]})
    with pytest.raises(ValueError, match=r"'L0' must be > 0"):
        Sweep.build("edge_speed", {"Lambda": 1, "beta": 1, "L0": 0}, {"alpha": [-1]})


@pytest.mark.skipif(
    importlib.util.find_spec("ngsolve") is None, reason="free-boundary solver not installed"
)
def test_simulation_kind_tiny(tmp_path: Path) -> None:
    kind = get_kind("simulation")
    assert {"L1", "L_mean", "area", "fingers"} <= set(kind.outputs)
    ds = sweep(
        "simulation",
        fixed={
            "Lambda": 1.0,
            "beta": 0.0,
            "alpha": 0.0,
            "k": 1.0,
            "t_end": 0.05,
            "h_edge": 0.15,
            "h_bulk": 0.4,
            "max_steps": 3,
        },
        swept={"amplitude": [0.0, 0.01]},
        out=tmp_path,
        serial=True,
        progress=False,
    )
    assert (ds.status == "done").all(), ds.get("error")
    flat, bumpy = ds.L1.values
    assert abs(flat) < 1e-5 and bumpy > 0.009  # an unperturbed front stays flat (mesh noise)
    # the flat front moves as the base flow: u0 = 1/6 at Lambda = beta = alpha = 0
    assert float(ds.L_mean[0]) == pytest.approx(1 + 0.05 / 6, rel=2e-3)
