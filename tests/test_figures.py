"""``monolayer figures``: every figure file produced and non-trivial; the run cache.

The full quick set is made once without nonlinear runs (the linear theory alone, with the
"nonlinear run unavailable" notes); the nonlinear path is exercised by one tiny quick
figure (Fig. 1: one free-boundary run), made twice to check that the second call reads the
cache instead of running the solver.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest

from monolayer.cli import main
from monolayer.figures import FIGURES, parse_only
from monolayer.figures.cache import RunCache
from monolayer.figures.runner import SOLVER_CALLS, RunRecord, RunSpec


def _check_png(path: Path) -> None:
    assert path.stat().st_size > 20_000, f"{path.name} is suspiciously small"
    img = mpimg.imread(path)
    grey = img[..., :3].mean(axis=2)
    # not blank: plenty of non-white pixels and real contrast
    assert (grey < 0.9).mean() > 0.01, f"{path.name} looks blank"
    assert grey.std() > 0.05


@pytest.fixture(scope="module")
def quick_linear(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("figures")
    code = main(
        [
            "figures",
            "--quick",
            "--no-nonlinear",
            "--out",
            str(out),
            "--cache",
            str(out / "cache"),
            "--gallery",
            str(out / "docs" / "gallery.md"),
        ]
    )
    assert code == 0
    return out


@pytest.mark.parametrize("name", FIGURES)
def test_every_figure_written(quick_linear: Path, name: str) -> None:
    png, pdf = quick_linear / f"{name}.png", quick_linear / f"{name}.pdf"
    assert png.exists() and pdf.exists()
    _check_png(png)
    assert pdf.stat().st_size > 5_000
    assert pdf.read_bytes()[:5] == b"%PDF-"


def test_gallery_page_links_every_figure(quick_linear: Path) -> None:
    """--gallery writes a page with every figure (links resolve), its caption, the runs'
    status and the statements table."""
    page = quick_linear / "docs" / "gallery.md"
    text = page.read_text()
    for name in FIGURES:
        link = f"](../{name}.png)"
        assert link in text, name
        assert (page.parent / f"../{name}.png").resolve().is_file()
    assert text.count("**The paper's figure.**") == len(FIGURES)
    assert "--gallery" in text and "quick mode" in text
    assert "unavailable" in text  # --no-nonlinear: the runs say so
    assert "| Fig. | The paper says |" in text and "alpha_c" in text


def test_summary_records_unavailable_runs(quick_linear: Path) -> None:
    import json

    summary = json.loads((quick_linear / "figures_summary.json").read_text())
    assert summary["mode"] == "quick" and summary["nonlinear"] is False
    assert set(summary["figures"]) == set(FIGURES)
    runs = summary["figures"]["fig4"]["runs"]
    assert runs and all("unavailable" in r for r in runs)


def test_nonlinear_run_then_cache_hit(tmp_path: Path) -> None:
    pytest.importorskip("ngsolve")
    pytest.importorskip("monolayer.freeboundary")
    args = [
        "figures",
        "--quick",
        "--only",
        "fig1",
        "--out",
        str(tmp_path / "f"),
        "--cache",
        str(tmp_path / "cache"),
    ]
    before = SOLVER_CALLS["count"]
    assert main(args) == 0
    first = SOLVER_CALLS["count"] - before
    assert first >= 1
    cached = sorted((tmp_path / "cache").glob("*.nc"))
    assert len(cached) == first
    assert not list((tmp_path / "cache").glob("*.tmp"))
    _check_png(tmp_path / "f" / "fig1.png")
    assert main(args) == 0
    assert SOLVER_CALLS["count"] - before == first  # second call: all from the cache


def test_cache_round_trip(tmp_path: Path) -> None:
    spec = RunSpec(1.0, 0.1, 0.0, k=0.5, amplitude=0.01, t_end=1.0, n_out=3, snapshots=(1.0,))
    calls = []

    def fake(s: RunSpec) -> RunRecord:
        calls.append(s)
        f = {n: np.arange(12.0).reshape(2, 6) + i for i, n in enumerate("xyup")}
        return RunRecord(
            s,
            "reached_end",
            "reached",
            t=np.array([0.0, 0.5, 1.0]),
            L1=np.array([0.01, 0.011, 0.012]),
            L1_cos=np.array([0.01, np.nan, 0.012]),
            L_mean=np.ones(3),
            edges={0.0: np.zeros((4, 2)), 1.0: np.ones((3, 2))},
            fields={1.0: f},
        )

    cache = RunCache(tmp_path, runner=fake)
    a = cache.run(spec)
    b = RunCache(tmp_path, runner=fake).run(spec)
    assert len(calls) == 1 and b.cached and not a.cached
    np.testing.assert_array_equal(b.L1_cos, a.L1_cos)
    assert b.edges[1.0].shape == (3, 2) and b.edges[0.0].shape == (4, 2)
    np.testing.assert_array_equal(b.fields[1.0]["p"], a.fields[1.0]["p"])
    np.testing.assert_allclose(b.amplitude_ratio(), [1.0, 1.1, 1.2])
    # a different input is a different entry
    other = RunSpec(1.0, 0.1, 0.0, k=0.5, amplitude=0.02, t_end=1.0, n_out=3)
    assert other.key() != spec.key()


def test_contact_mode_is_part_of_the_run() -> None:
    """A run through topology changes passes [contact] mode = "merge" to its config and has
    its own key; a run without a contact check keeps its dict (its cache key)."""
    from dataclasses import replace

    off = RunSpec(8.0, 1.5, -1.4, k=0.4, amplitude=0.01, t_end=1.0)
    merge = replace(off, contact="merge")
    assert "contact" not in off.to_dict() and "contact" not in off.config()
    assert merge.config()["contact"] == {"mode": "merge"}
    assert merge.key() != off.key() != replace(off, contact="stop").key()
    assert "topology" in merge.label()
    with pytest.raises(ValueError, match="contact"):
        replace(off, contact="merged")


def test_random_modes_are_part_of_the_run() -> None:
    """A run seeded with random modes passes them to the config and has its own key; a
    single-mode run's dict has no random-mode keys (its cache key does not change)."""
    from dataclasses import replace

    single = RunSpec(8.0, 1.5, -1.4, k=0.4, amplitude=0.01, t_end=1.0)
    noisy = replace(single, amplitude=0.0, random_modes=24, random_amplitude=1e-3, seed=1)
    assert (
        "random_modes" not in single.to_dict() and "random_modes" not in single.config()["initial"]
    )
    ini = noisy.config()["initial"]
    assert (ini["random_modes"], ini["random_amplitude"], ini["seed"]) == (24, 1e-3, 1)
    assert noisy.key() != single.key() != replace(noisy, seed=2).key()
    assert "random modes 1..24" in noisy.label()
    rec = RunRecord(
        noisy,
        "reached_end",
        "",
        t=np.array([0.0, 1.0]),
        L1=np.ones(2),
        L1_cos=np.ones(2),
        L_mean=np.ones(2),
    )
    assert np.all(np.isnan(rec.amplitude_ratio()))  # no single mode to compare with


def test_unavailable_runs_are_not_cached(tmp_path: Path) -> None:
    spec = RunSpec(0.0, 0.0, 0.0, k=1.0, amplitude=0.01, t_end=0.1)
    cache = RunCache(tmp_path, runner=lambda s: RunRecord(s, "unavailable", "no solver"))
    assert cache.run(spec).status == "unavailable"
    assert not list(tmp_path.glob("*.nc"))


def test_parse_only() -> None:
    assert parse_only(["fig4"]) == ["fig4"]
    assert parse_only(["fig4,fig1", "2"]) == ["fig1", "fig2", "fig4"]
    assert parse_only(None) == list(FIGURES)
    with pytest.raises(ValueError, match="unknown figure"):
        parse_only(["fig9"])


@pytest.mark.parametrize("bad", ["fig9", "figX", ","])
def test_bad_only_rejected(bad: str, tmp_path: Path, capsys) -> None:
    code = main(["figures", "--only", bad, "--out", str(tmp_path)])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "error" in err[0]
    assert not list(tmp_path.glob("*.png"))


def test_nonlinear_statements_and_table() -> None:
    import monolayer as ml
    from monolayer.figures.statements import (
        nonlinear_statements,
        printed_alpha_c,
        statements_markdown,
    )

    spec = RunSpec(1.0, 0.0, 0.0, k=0.5, amplitude=0.01, t_end=2.0, n_out=3)
    t = np.array([0.0, 1.0, 2.0])
    lin = ml.perturbation_amplitude([0.5], t, 1.0, 0.0, 0.0).amplitude[:, 0]
    rec = RunRecord(
        spec,
        "reached_end",
        "reached",
        t=t,
        L1=0.01 * lin,
        L1_cos=0.01 * lin * 1.001,
        L_mean=np.ones(3),
    )
    rows = nonlinear_statements([("fig2", rec)], "quick")
    assert len(rows) == 1 and rows[0]["verdict"] == "agree"
    assert rows[0]["figure"].startswith("2")
    assert "1.00e-03" in rows[0]["ours"]
    md = statements_markdown(rows)
    assert md.count("\n") == 3 and "**agree**" in md
    # the printed closed form of alpha_c is minus ours (the erratum the gallery reports)
    assert printed_alpha_c(1.0, 1.0) == pytest.approx(-float(ml.critical_alpha(1.0, 1.0)))


def test_snapshot_panel_true_aspect_zoom_with_inset() -> None:
    """A snapshot of a tall layer with small fingers: equal aspect, zoomed on the edge, and
    an inset of the whole domain."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from monolayer.figures.panels import draw_snapshot

    k, height = 0.5, 20.0
    width = np.pi / k
    xs = np.linspace(0.0, width, 9)
    ys = np.linspace(0.0, height, 11)
    # two triangles per cell, six nodes each (vertices, then edge midpoints)
    elems = []
    for i in range(len(xs) - 1):
        for j in range(len(ys) - 1):
            a, b = (xs[i], ys[j]), (xs[i + 1], ys[j])
            c, d = (xs[i + 1], ys[j + 1]), (xs[i], ys[j + 1])
            for p, q, r in ((a, b, c), (a, c, d)):
                mid = [np.add(p, q) / 2, np.add(q, r) / 2, np.add(r, p) / 2]
                elems.append([p, q, r, *mid])
    nodes = np.asarray(elems)  # (n_el, 6, 2)
    f = {"x": nodes[..., 0], "y": nodes[..., 1]}
    f["u"] = f["y"] / height
    f["p"] = 1.0 - f["u"]
    xe = np.linspace(0.0, width, 50)
    edge = np.column_stack([xe, height + 0.5 * np.cos(k * xe)])
    spec = RunSpec(1.0, 0.1, 0.0, k=k, amplitude=0.01, t_end=1.0, n_out=2, snapshots=(1.0,))
    rec = RunRecord(
        spec,
        "reached_end",
        "reached",
        t=np.array([0.0, 1.0]),
        L1=np.array([0.01, 0.5]),
        L1_cos=np.array([0.01, 0.5]),
        L_mean=np.full(2, height),
        edges={1.0: edge},
        fields={1.0: f},
    )
    fig, ax = plt.subplots(layout="constrained")
    assert draw_snapshot(ax, rec, fields=("u", "p"), n_wavelengths=2, fig=fig) == "fields"
    fig.canvas.draw()
    assert ax.get_aspect() == 1.0
    y0, y1 = ax.get_ylim()
    assert y0 > 0.5 * height and y1 < height + 1.5  # zoomed on the edge
    x0, x1 = ax.get_xlim()
    assert 2 * width - 1e-9 <= x1 - x0 <= 4 * width + 1e-9
    insets = [c for c in ax.child_axes]
    assert len(insets) == 1
    ins = insets[0]
    assert ins.get_aspect() == 1.0
    assert ins.get_ylim()[0] == 0.0 and ins.get_ylim()[1] >= height
    assert len(ins.patches) == 1  # the rectangle marking the zoom
    plt.close(fig)


def test_fig0_gallery_run_is_the_example_run(tmp_path) -> None:
    """One source for Fig. 0: in full mode the gallery's run has the configuration of
    ``monolayer simulate examples/fig0.toml`` (parameters, seed, mesh, stepping, output
    times, merge through the changes of topology), so both stop at the same time."""
    from monolayer.figures import fig0
    from monolayer.figures.context import Context
    from monolayer.freeboundary.config import load_config

    example = load_config(Path(__file__).parents[1] / "examples" / "fig0.toml")
    spec = fig0.run_spec(Context(quick=False, nonlinear=True, cache=RunCache(tmp_path)))
    mine = load_config(spec.config())
    for key in ("Lambda", "beta", "alpha", "Ca"):
        assert getattr(mine.params, key) == pytest.approx(getattr(example.params, key)), key
    assert (mine.initial.k, mine.initial.amplitude) == (example.initial.k, 0.0)
    for key in ("random_modes", "random_amplitude", "seed"):
        assert getattr(mine.initial, key) == getattr(example.initial, key), key
    assert mine.mesh_spec == example.mesh_spec
    for key in ("rtol", "atol", "dt_max", "stepper"):
        assert getattr(mine.time, key) == getattr(example.time, key), key
    assert mine.solver.linear == example.solver.linear
    assert spec.t_end == pytest.approx(example.t_end, rel=1e-12)
    np.testing.assert_allclose(spec.output_times, example.output_times(), rtol=1e-12)
    assert (mine.contact.mode, mine.contact.merge_distance) == (
        example.contact.mode,
        example.contact.merge_distance,
    )


def _cosine_record(k: float = 0.5, n: int = 201, t_end: float = 2.0, modes=None) -> RunRecord:
    """A record whose edges are sums of cosines y = 2 + sum_m b_m(t) cos(m k x) on the P2
    point layout (vertex, midpoint, ...), b_m(t) = b_m(0) exp(t)."""
    modes = modes or {1: -0.05, 3: 0.002}
    width = np.pi / k
    x = np.linspace(0.0, width, n)
    ts = np.linspace(0.0, t_end, 5)
    edges = {}
    for t in ts:
        y = 2.0 + sum(b * np.exp(t) * np.cos(m * k * x) for m, b in modes.items())
        edges[float(t)] = np.column_stack([x, y])
    a1 = -modes[1] * np.exp(ts)
    spec = RunSpec(1.0, 0.1, 0.0, k=k, amplitude=-modes[1], t_end=t_end, n_out=5)
    return RunRecord(
        spec, "reached_end", "", t=ts, L1=a1, L1_cos=a1, L_mean=np.full(5, 2.0), edges=edges
    )


def test_harmonic_summary_reads_the_cosine_modes() -> None:
    """The spectrum of the record's edges recovers the seeded mode and its third harmonic,
    the largest harmonic is m = 3, the ratio is b_3/b_1 and a single crest per period is
    one finger."""
    from monolayer.figures.harmonics import harmonic_summary, mode_gains

    rec = _cosine_record()
    h = harmonic_summary(rec)
    assert h is not None
    np.testing.assert_allclose(h.a1, 0.05 * np.exp(h.t), rtol=1e-6)
    np.testing.assert_allclose(h.amplitudes[:, 3], 0.002 * np.exp(h.t), rtol=1e-5)
    assert np.all(h.harmonic_m == 3)
    np.testing.assert_allclose(h.ratio, 0.04, rtol=1e-4)
    assert np.all(h.fingers == 1)
    last = h.last()
    assert last["t"] == 2.0 and last["m"] == 3
    gains = mode_gains(rec, h, [1, 3], 0.0, 2.0)
    np.testing.assert_allclose(gains[3][0], np.exp(2.0), rtol=1e-5)  # measured
    assert gains[1][1] > 1.0  # the linear amplification of k = 0.5 over [0, 2]


def test_catch_up_projects_the_harmonics_at_their_linear_rates() -> None:
    """A harmonic near k_S,m at a tenth of the seeded mode k = 0.1 overtakes it at the linear
    rates (Lambda = 1, beta = 0.1: the k = 0.1 mode plateaus, k = 1.6 grows on); one at
    1e-12 of it does not by t = 30."""
    from monolayer.figures.harmonics import catch_up, harmonic_summary

    for b16, reaches in ((-0.005, True), (-5e-14, False)):
        rec = _cosine_record(k=0.1, n=801, modes={1: -0.05, 16: b16})
        h = harmonic_summary(rec)
        cu = catch_up(rec, h, t_max=30.0)
        assert cu is not None and cu.m == 16
        assert np.isfinite(cu.t) == reaches
        assert (cu.ratio >= 1.0) == reaches


def test_cache_keeps_holes_and_events(tmp_path: Path) -> None:
    """Edges after changes of topology (curves after rows of NaN) and the topology events
    survive the cache; a record that kept no events reads back as None."""
    spec = RunSpec(1.0, 0.1, 0.0, k=0.5, amplitude=0.01, t_end=1.0, n_out=2, contact="merge")
    packed = np.vstack([np.ones((5, 2)), np.full((1, 2), np.nan), np.zeros((4, 2))])
    events = [{"t": 0.5, "kind": "sulcus sealed", "x": 1.0, "y": 2.0, "area": 0.01}]

    def fake(s: RunSpec) -> RunRecord:
        return RunRecord(
            s, "reached_end", "", t=np.array([0.0, 1.0]), L1=np.ones(2), L1_cos=np.ones(2),
            L_mean=np.ones(2), edges={0.0: np.ones((3, 2)), 1.0: packed}, events=events,
        )  # fmt: skip

    RunCache(tmp_path, runner=fake).run(spec)
    back = RunCache(tmp_path, runner=fake).get(spec)
    assert back is not None and back.cached
    assert back.edges[1.0].shape == (10, 2) and np.isnan(back.edges[1.0][5]).all()
    assert back.edges[0.0].shape == (3, 2)
    assert back.events == events and back.event_counts() == {"sulcus sealed": 1}
    assert back.first_event() == 0.5
    none = RunRecord(spec, "reached_end", "", events=None)
    assert none.event_counts() == {} and np.isnan(none.first_event())


def test_run_movie_writes_every_output_time(tmp_path: Path) -> None:
    """One frame per stored edge, named by the run's inputs."""
    pytest.importorskip("imageio")
    from monolayer.figures.movies import movie_name, run_movie

    rec = _cosine_record()
    name = movie_name(rec)
    assert name.startswith("Lambda1_beta0.1_alpha0_k0.5") and name.endswith(".mp4")
    path = run_movie(rec, tmp_path / name)
    assert path is not None and path.is_file() and path.stat().st_size > 1000
    import imageio.v3 as iio

    frames = iio.imread(path, index=None)
    assert len(frames) == len(rec.edges)
    assert run_movie(RunRecord(rec.spec, "unavailable", "none"), tmp_path / "x.mp4") is None


def test_gallery_keeps_the_sections_of_figures_not_made(tmp_path: Path) -> None:
    """A page written by a call with --only keeps the other figures' sections verbatim, in
    figure order, and says from which call they come; the new section lists measured
    numbers and movies."""
    from monolayer.figures import FigureReport
    from monolayer.figures.gallery import gallery_markdown, previous_sections

    before = (
        "# Gallery\n\n* command: `monolayer figures --old`\n* made: 2026-01-01, full mode\n\n"
        "## Fig. 0: Zero\n\n![fig0](img/fig0.png)\n\nold zero, t_last=62.64\n\n"
        "## Fig. 4: Four\n\n![fig4](img/fig4.png)\n\nold four\n\n"
        "## The paper's statements next to ours\n\n| old |\n"
    )
    kept, origin = previous_sections(before)
    assert set(kept) == {"fig0", "fig4"}
    assert origin["fig0"] == "`monolayer figures --old`, made 2026-01-01, full mode"
    rep = FigureReport(
        "fig4", [], 1.0, measured=["fingers: 3"], movies=[tmp_path / "movies" / "run.mp4"]
    )
    page = tmp_path / "g.md"
    text = gallery_markdown(
        [rep], "| new |", page=page, image_dir=tmp_path, mode="full", command="cmd",
        previous=before,
    )  # fmt: skip
    assert "old zero, t_last=62.64" in text and "old four" not in text
    assert text.index("## Fig. 0") < text.index("## Fig. 4") < text.index("| new |")
    assert "* kept (fig0) from `monolayer figures --old`, made 2026-01-01" in text
    assert "* fingers: 3" in text and "](movies/run.mp4)" in text
    # a page written from that one keeps fig0's origin, and names this call for fig4
    again = gallery_markdown(
        [], "| newer |", page=page, image_dir=tmp_path, mode="full", command="cmd2",
        previous=text,
    )  # fmt: skip
    origin2 = previous_sections(again)[1]
    assert origin2["fig0"].startswith("`monolayer figures --old`")
    assert "* kept (fig4) from `cmd`, made " in again and "old zero" in again


def test_merged_statement_rows_keep_other_figures() -> None:
    from monolayer.commands.figures import _merge_rows

    old = [
        {"figure": "1 (sim.)", "ours": "x (full mode, reached_end)"},
        {"figure": "4 (sim.)", "ours": "old (full mode, failed)"},
        {"figure": "2 (sim.)", "ours": "y (quick mode, reached_end)"},
    ]
    new = [{"figure": "4 (sim.)", "ours": "new (full mode, reached_end)"}]
    rows = _merge_rows(new, old, {"fig4"}, "full")
    assert [r["ours"] for r in rows] == ["x (full mode, reached_end)", new[0]["ours"]]


def _synthetic_run(spec: RunSpec) -> RunRecord:
    """A stand-in for the solver: a cosine edge growing with a third harmonic, the fields on
    a grid of six-node triangles at the final time, one change of topology."""
    width = np.pi / spec.k
    ts = spec.output_times
    x = np.linspace(0.0, width, 161)
    edges, L1 = {}, []
    for t in ts:
        a = spec.amplitude * np.exp(0.2 * t)
        y = 1.0 + 0.1 * t - a * np.cos(spec.k * x) + 0.1 * a * np.cos(3 * spec.k * x)
        edges[float(t)] = np.column_stack([x, y])
        L1.append(0.5 * (y[-1] - y[0]))
    xs, ys = np.linspace(0.0, width, 6), np.linspace(0.0, 1.0 + 0.1 * ts[-1], 4)
    elems = []
    for i in range(len(xs) - 1):
        for j in range(len(ys) - 1):
            a, b = (xs[i], ys[j]), (xs[i + 1], ys[j])
            c, d = (xs[i + 1], ys[j + 1]), (xs[i], ys[j + 1])
            for p, q, r in ((a, b, c), (a, c, d)):
                elems.append([p, q, r, np.add(p, q) / 2, np.add(q, r) / 2, np.add(r, p) / 2])
    nodes = np.asarray(elems)
    f = {"x": nodes[..., 0], "y": nodes[..., 1]}
    f["u"], f["p"] = 0.1 + f["y"] / ys[-1], f["y"] / ys[-1]
    return RunRecord(
        spec, "reached_end", "reached", t=ts, L1=np.array(L1), L1_cos=np.array(L1),
        L_mean=1.0 + 0.1 * ts, edges=edges, fields={float(ts[-1]): f},
        events=[{"t": float(ts[-1]), "kind": "sulcus sealed", "x": 0.0, "y": 1.0}],
    )  # fmt: skip


@pytest.mark.parametrize("name", ["fig4", "fig5", "fig7"])
def test_nonlinear_figures_draw_and_measure_their_runs(name: str, tmp_path: Path) -> None:
    """compute, plot and summary of the figures with harmonic panels on stand-in runs (no
    solver): every run goes through the changes of topology, the measured lines name the
    time reached, the changes of topology and the harmonics."""
    import importlib

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from monolayer.figures.context import Context

    module = importlib.import_module(f"monolayer.figures.{name}")
    ctx = Context(quick=True, nonlinear=True, cache=RunCache(tmp_path, runner=_synthetic_run))
    d = module.compute(ctx)
    assert ctx.records and all(r.spec.contact == "merge" for r in ctx.records)
    fig = module.plot(d)
    fig.savefig(tmp_path / f"{name}.png")
    plt.close(fig)
    _check_png(tmp_path / f"{name}.png")
    lines = module.summary(d)
    assert lines and any("changes of topology" in line for line in lines)
    assert any("harmonic" in line for line in lines)
