"""Benchmark of the ``monolayer explore`` page: the time one update takes, per plot.

Measures, in one run:
  (a) server side: an :class:`~monolayer.explore.app.ExplorePage` in a Bokeh document (no
      browser) driven through the same callbacks as the browser's slider and fields, over
      a sequence of moves (Lambda, beta, alpha, a physical value, the blow-up corner
      Lambda = beta = alpha = 0); each part of the update is timed: reading the fields,
      omega(k) with k_S,m, the trajectory (L0(t), edge speed, L1(t): one integration),
      the maps (new alpha: computed; an alpha seen before: cached), the disc's critical
      radius and the summary;
  (b) end to end, when Debian's chromium and chromium-driver are installed: the server in
      a subprocess, a value typed into a field of the page in headless chromium, and the
      wall time until the displayed k_S,m changes.
Writes benchmarks/results/explore.json and prints a summary.

Run: .venv/bin/python benchmarks/bench_explore.py   (about half a minute)
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

from bokeh.document import Document

import monolayer
from monolayer.explore.app import make_document

RESULTS = Path(__file__).parent / "results" / "explore.json"
ROOT = Path(__file__).resolve().parents[1]

# (kind, field, value): slider moves of the groups and typed physical values.
MOVES = [
    ("slider", "Lambda", 2.0),
    ("slider", "beta", 1.0),
    ("slider", "alpha", -2.0),  # new alpha: maps computed
    ("slider", "alpha", -0.5),
    ("slider", "alpha", -2.0),  # alpha seen before: maps cached
    ("slider", "Lambda", 6.0),
    ("text", "Lc", "25"),
    ("text", "xi", "2"),
    ("text", "zeta", "-5"),
    ("slider", "Lambda", 0.0),
    ("slider", "beta", 0.0),
    ("slider", "alpha", 0.0),  # blow-up at t = 6: the slowest trajectory
    ("slider", "alpha", -3.0),  # retraction
]
REPEATS = 3


def server_side() -> dict:
    page = make_document(Document(), config_path=os.devnull)
    records = []
    for _ in range(REPEATS):
        for kind, name, value in MOVES:
            if kind == "slider":
                page.move_slider(name, value)
            else:
                page.set_text(name, value)
            records.append({"move": f"{name} = {value}", **page.timings})
    parts = [k for k in records[0] if k != "move"]
    summary = {}
    for part in parts:
        ms = [1e3 * r[part] for r in records if part in r]
        summary[part] = {
            "median_ms": round(statistics.median(ms), 2),
            "max_ms": round(max(ms), 2),
        }
    slowest = max(records, key=lambda r: r["total"])
    return {
        "moves": len(records),
        "per_part": summary,
        "slowest_move": {k: (round(1e3 * v, 2) if k != "move" else v) for k, v in slowest.items()},
    }


def end_to_end() -> dict | None:
    """Typed value -> displayed k_S,m, in headless chromium (None without a browser)."""
    if not (
        os.access("/usr/bin/chromium", os.X_OK) and os.access("/usr/bin/chromedriver", os.X_OK)
    ):
        return None
    sys.path.insert(0, str(ROOT / "tests"))
    import tempfile

    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    from test_explore import _free_port, _Page

    port = _free_port()
    cwd = tempfile.mkdtemp(prefix="bench-explore-")
    proc = subprocess.Popen(
        [sys.executable, "-m", "monolayer", "explore", "--port", str(port), "--no-browser"],
        cwd=cwd,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    for arg in (
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-dev-shm-usage",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        "--window-size=1720,1260",
        f"--user-data-dir={tempfile.mkdtemp(prefix='bench-chromium-')}",
    ):
        options.add_argument(arg)
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                driver.get(f"http://localhost:{port}/")
                break
            except Exception:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.5)
        page = _Page(driver)
        page.wait(lambda: page.value("k_Sm"), "the first summary", timeout=60)
        times = []
        for Lc in ("25", "50", "30", "80", "40", "50"):
            before = page.value("k_Sm")
            t0 = time.perf_counter()
            page.type("Lc", Lc)
            page.wait(lambda b=before: page.value("k_Sm") != b, "a new k_S,m")
            times.append(1e3 * (time.perf_counter() - t0))
        return {
            "what": "type L_c + Enter in chromium until the displayed k_S,m changes",
            "median_ms": round(statistics.median(times), 1),
            "max_ms": round(max(times), 1),
            "samples_ms": [round(t, 1) for t in times],
        }
    finally:
        driver.quit()
        proc.terminate()
        proc.wait(10)


def main() -> None:
    result = {
        "benchmark": "monolayer explore: update time after a slider move or a typed value",
        "monolayer": monolayer.__version__,
        "python": platform.python_version(),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "server_side": server_side(),
        "end_to_end": end_to_end(),
    }
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {RESULTS}")
    for part, s in result["server_side"]["per_part"].items():
        print(f"  {part:16s} median {s['median_ms']:8.2f} ms   max {s['max_ms']:8.2f} ms")
    if result["end_to_end"]:
        e = result["end_to_end"]
        print(f"  browser round trip median {e['median_ms']} ms, max {e['max_ms']} ms")
    else:
        print("  (no chromium: end-to-end timing skipped)")


if __name__ == "__main__":
    main()
