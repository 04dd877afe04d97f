"""Morphology classifier (synthetic edges), the ``morphology`` sweep kind and its diagram."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from monolayer.analysis.morphology import (
    HARMONIC,
    RETRACTING,
    TIP_SPLITTING,
    UNCLASSIFIED,
    classify,
    harmonic_ratio_history,
)
from monolayer.io.timeseries import timeseries_dataset
from monolayer.sweep.kinds import get_kind

K = 0.5
W = math.pi / K
HAS_NGSOLVE = importlib.util.find_spec("ngsolve") is not None


def edge(modes: dict[int, float], mean: float, n: int = 801) -> np.ndarray:
    """Points of ``y = mean + sum_m a_m cos(m k x)`` on the half-cell (an odd count: P2)."""
    x = np.linspace(0.0, W, n)
    y = mean + sum(a * np.cos(m * K * x) for m, a in modes.items())
    return np.column_stack([x, y])


def run(edges: list[np.ndarray], L_mean: list[float]) -> xr.Dataset:
    """A strip run's time series with these edges at t = 0, 1, 2, ..."""
    t = np.arange(len(edges), dtype=float)
    return timeseries_dataset(t, {"L_mean": L_mean}, edges, {"k": K, "h_edge": 0.1})


def growing(shapes: list[dict[int, float]], front: list[float]) -> xr.Dataset:
    return run([edge(s, L) for s, L in zip(shapes, front, strict=True)], front)


def test_growing_cosine_is_harmonic() -> None:
    ds = growing([{1: -a} for a in (0.05, 0.2, 0.6, 1.0)], [1.0, 2.0, 4.0, 6.0])
    m = classify(ds)
    assert m.code == HARMONIC and m.name == "harmonic"
    assert m.fingers == 1 and m.harmonic_ratio < 1e-8
    assert m.amplitude_growth == pytest.approx(20.0, rel=1e-6)
    assert m.front_change == pytest.approx(5.0) and m.t == 3.0


def test_cusped_single_finger_is_harmonic() -> None:
    """A flat crest over a cusped trough, |a_m| ~ m^-1.4 (R ~ 0.38), is one finger."""
    cusp = {m: -0.8 * m**-1.4 for m in range(1, 21)}
    ds = growing([{1: -0.05}, cusp, cusp], [1.0, 5.0, 9.0])
    m = classify(ds)
    assert m.code == HARMONIC and m.fingers == 1
    assert 0.3 < m.harmonic_ratio < 0.45


def test_split_crest_is_tip_splitting() -> None:
    """-cos x - 0.6 cos 2x: the crest at x = W splits into two lobes (R = 0.6 < 1)."""
    split = {1: -0.5, 2: -0.3}
    ds = growing([{1: -0.05}, {1: -0.3}, split, split], [1.0, 2.0, 3.0, 4.0])
    m = classify(ds)
    assert m.code == TIP_SPLITTING and m.fingers == 2
    assert m.harmonic_ratio == pytest.approx(0.6, rel=1e-6)
    assert "fingers per wavelength" in m.reason


def test_overtaking_harmonic_is_tip_splitting_even_without_deep_cols() -> None:
    """Mode 4 above the seeded one: R >= 1 decides, also where the count would not."""
    over = {1: -0.3, 4: -0.35}
    ds = growing([{1: -0.05}, over], [1.0, 3.0])
    m = classify(ds, prominence=0.99)  # no crest counts: the spectrum alone decides
    assert m.code == TIP_SPLITTING and m.harmonic_ratio == pytest.approx(35 / 30)
    assert "overtook" in m.reason
    assert classify(ds, overtake=1.5).code == HARMONIC


def test_a_split_at_the_last_time_only_does_not_count() -> None:
    ds = growing([{1: -0.05}, {1: -0.3}, {1: -0.5, 2: -0.3}], [1.0, 2.0, 3.0])
    assert classify(ds).code == HARMONIC
    assert classify(ds, persist=1).code == TIP_SPLITTING


def test_receding_front_is_retracting_whatever_its_shape() -> None:
    ds = growing([{1: -0.05}, {1: -0.5, 2: -0.3}, {1: -0.5, 2: -0.3}], [1.0, 0.8, 0.6])
    m = classify(ds)
    assert m.code == RETRACTING and m.front_change == pytest.approx(-0.4)
    # within the tolerance the front is quiescent and the shape decides
    quiet = growing([{1: -0.05}, {1: -0.2}, {1: -0.3}], [1.0, 1.0, 1.0 - 5e-4])
    assert classify(quiet).code == HARMONIC


def test_decayed_perturbation_on_a_spreading_front_is_harmonic() -> None:
    """Ripples on a flattened front are noise, not fingers (relief below its start)."""
    ds = growing([{1: -0.05}, {1: -0.01, 5: 1e-3}, {1: -0.005, 5: 1e-3}], [1.0, 2.0, 3.0])
    m = classify(ds)
    assert m.code == HARMONIC and m.relief_growth < 1 and "decayed" in m.reason


def test_holes_after_nan_rows_are_left_out() -> None:
    split = edge({1: -0.5, 2: -0.3}, 3.0)
    hole = np.column_stack([0.5 + 0.1 * np.cos(np.arange(20)), 1.0 + 0.1 * np.sin(np.arange(20))])
    with_hole = np.vstack([split, [[np.nan, np.nan]], hole])
    ds = run([edge({1: -0.05}, 1.0), with_hole, with_hole], [1.0, 2.0, 3.0])
    m = classify(ds)
    assert m.code == TIP_SPLITTING and m.fingers == 2


def test_edge_that_does_not_span_the_half_cell_is_unclassified() -> None:
    piece = edge({1: -0.3}, 2.0)[:300]  # ends inside the half-cell (e.g. on the midline)
    ds = run([piece, piece], [1.0, 2.0])
    m = classify(ds)
    assert m.code == UNCLASSIFIED and math.isnan(m.fingers)
    # a receding front is retracting all the same
    assert classify(run([piece, piece], [1.0, 0.5])).code == RETRACTING


def test_seeded_mode_two() -> None:
    two = growing([{2: -0.05}, {2: -0.5}, {2: -0.5}], [1.0, 2.0, 3.0])
    assert classify(two, seeded_mode=2).code == HARMONIC
    assert classify(two).code == TIP_SPLITTING  # two fingers where one was seeded
    R = harmonic_ratio_history(two, seeded_mode=2)
    assert R.dims == ("t",) and float(R[-1]) < 1e-8


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [({"seeded_mode": 0}, "seeded_mode"), ({"persist": 0}, "persist")],
)
def test_classify_rejects_bad_arguments(kwargs: dict, message: str) -> None:
    ds = growing([{1: -0.05}, {1: -0.1}], [1.0, 2.0])
    with pytest.raises(ValueError, match=message):
        classify(ds, **kwargs)


def test_classify_rejects_incomplete_datasets() -> None:
    ds = growing([{1: -0.05}, {1: -0.1}], [1.0, 2.0])
    with pytest.raises(ValueError, match="L_mean"):
        classify(ds.drop_vars("L_mean"))
    with pytest.raises(ValueError, match="two output times"):
        classify(ds.isel(t=slice(0, 1)))
    ds.attrs["geometry_kind"] = "disc"
    with pytest.raises(ValueError, match="disc"):
        classify(ds)


# --- the sweep kind -------------------------------------------------------------------------


def test_kind_is_registered_with_typed_parameters() -> None:
    kind = get_kind("morphology")
    assert {"morphology", "L1_growth", "fingers", "harmonic_ratio", "t_final", "run_status"} <= set(
        kind.outputs
    )
    assert all(p.type in (float, int, str, bool) for p in kind.parameters.values())
    assert [p.name for p in kind.parameters.values() if p.required] == ["Lambda", "beta", "alpha"]


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"Lambda": -1.0}, "Lambda"),
        ({"noise": -1e-3}, "noise"),
        ({"n_outputs": 2}, "n_outputs"),
        ({"L_max": 1.01}, "L_max"),
        ({"amplitude": 0.7}, "amplitude"),
        ({"stepper": "euler"}, "stepper"),
        ({"k": 4.0}, "h_edge"),
        ({"t_end": -1.0}, "t_end"),
    ],
)
def test_kind_check_rejects_bad_points(change: dict, message: str) -> None:
    kind = get_kind("morphology")
    point = kind.complete({"Lambda": 1.0, "beta": 0.5, "alpha": -0.5, **change})
    with pytest.raises(ValueError, match=message):
        kind.validate_point(point)


def test_example_sweeps_check_every_point() -> None:
    from monolayer.sweep.spec import load_sweep

    root = Path(__file__).resolve().parents[1] / "examples"
    for name, dims in (("lambda_beta", ("Lambda", "beta")), ("alpha_beta", ("alpha", "beta"))):
        spec = load_sweep(root / f"sweep_morphology_{name}.toml")
        assert spec.kind_info.name == "morphology" and tuple(spec.swept) == dims


@pytest.mark.skipif(not HAS_NGSOLVE, reason="free-boundary solver not installed")
def test_tiny_real_jobs(tmp_path: Path) -> None:
    """Two real runs of a few seconds: strong contractility retracts, none spreads."""
    from monolayer.sweep import sweep

    ds = sweep(
        "morphology",
        fixed={
            "Lambda": 1.0,
            "beta": 1.0,
            "k": 1.0,
            "amplitude": 0.1,
            "noise": 0.0,
            "t_end": 1.0,
            "n_outputs": 3,
            "h_edge": 0.2,
            "h_bulk": 0.5,
        },
        swept={"alpha": [-2.0, 0.0]},
        out=tmp_path,
        serial=True,
        progress=False,
    )
    assert (ds.status == "done").all(), ds.get("error")
    retracting, spreading = (ds.sel(alpha=a) for a in (-2.0, 0.0))
    assert int(retracting.morphology) == RETRACTING and float(retracting.front_change) < 0
    assert int(spreading.morphology) == HARMONIC and float(spreading.front_change) > 0
    assert float(spreading.fingers) == 1 and float(spreading.L1_growth) > 1
    assert float(spreading.t_final) == 1.0 and int(spreading.run_status) == 0
    assert int(spreading.midline_splits) == 0 and int(spreading.topology_events) >= 0
    assert float(ds.alpha_c[0]) == pytest.approx(-0.964, abs=1e-3)  # paper, Sec. 4


# --- the diagram ----------------------------------------------------------------------------


def fake_results(x: str, xs: list[float], fixed: dict[str, float]) -> xr.Dataset:
    beta = [0.0, 0.5, 1.0, 2.0]
    codes = np.array([[1, 1, 2, 2], [1, 2, 2, 0], [0, 0, 0, np.nan]])[: len(xs)]
    fingers = np.where(codes == 2, 4.0, 1.0)
    t_final = np.full(codes.shape, 30.0)
    t_final[0, 0] = 12.0
    dims = (x, "beta")
    return xr.Dataset(
        {
            "morphology": (dims, codes),
            "fingers": (dims, fingers),
            "t_final": (dims, t_final),
            "midline_splits": (dims, np.where(codes == 0, 1, 0)),
        },
        coords={x: xs, "beta": beta},
        attrs={**fixed, "k": 0.5, "t_end": 30.0, "amplitude": 0.05, "noise": 2e-3},
    )


def test_diagrams_are_drawn(tmp_path: Path) -> None:
    from monolayer.plotting.morphology import plot_morphology

    ab = fake_results("alpha", [-0.5, -1.0, -1.5], {"Lambda": 2.0})
    out = plot_morphology(ab, tmp_path / "ab.png")
    assert out.stat().st_size > 10_000
    lb = fake_results("Lambda", [1.0, 2.0, 4.0], {"alpha": -1.0})
    lb.to_netcdf(tmp_path / "results.nc")
    assert plot_morphology(tmp_path / "results.nc", tmp_path / "lb.png").exists()
    with pytest.raises(ValueError, match="two swept"):
        plot_morphology(ab.isel(alpha=0), tmp_path / "bad.png")
