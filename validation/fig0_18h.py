"""What the Fig. 0 run (examples/fig0.toml) shows at 18 h, read from its output folder.

Run the case first (``monolayer simulate examples/fig0.toml --out DIR``), then
``python validation/fig0_18h.py DIR``: prints, and writes to
``validation/results/fig0_18h.json``, the time reached and the status, the changes of
topology by kind, the mean front against the flat front of the base flow, the fingers (a
robust count per wavelength 2 pi/k, their lengths as the prominences of the crests of the
edge profile, in um; their tilt from the front's normal y, in degrees), the same fingers
measured by ``monolayer.analysis.fingers.finger_statistics`` (key ``finger_statistics``:
lengths from the tip to the chord of the two troughs; not in results recorded before it was
added) and the edge speeds in um/h, at the output times of every 3 h.
"""

from __future__ import annotations

import json
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import xarray as xr

from monolayer.analysis.crests import periodic_prominences
from monolayer.analysis.finger_runs import sheet_pieces
from monolayer.analysis.fingers import finger_statistics
from monolayer.analysis.spectrum import (
    FINGER_PROMINENCE,
    finger_history,
    linear_most_amplified,
    mean_wavenumber,
    outer_edge,
    spectrum_history,
)
from monolayer.baseflow import front_position


def finger_lengths(profile: np.ndarray, threshold: float) -> np.ndarray:
    """Prominences of the crests of a profile's height above ``threshold`` (mirrored about
    x = 0 to one period, as :func:`~monolayer.analysis.crests.finger_count`)."""
    y = profile[:, 1]
    period = np.concatenate([y[::-1], y[1:-1]])
    prom = periodic_prominences(period)
    return np.sort(prom[prom > threshold])[::-1]


def _wall_crossing(pts: np.ndarray, start: int, step: int, level: float) -> np.ndarray | None:
    """Where the curve, walked from point ``start`` by ``step`` (+1 or -1), first goes below
    ``level`` (linear between the two points); ``None`` if it ends first."""
    j = start
    while 0 <= j + step < len(pts):
        a, b = pts[j], pts[j + step]
        if b[1] < level:
            f = (a[1] - level) / (a[1] - b[1])
            return a + f * (b - a)
        j += step
    return None


def finger_tilts(profile: np.ndarray, threshold: float) -> list[tuple[float, float, float]]:
    """``(prominence, width, tilt in degrees)`` of every crest of the outer edge that
    stands more than ``threshold`` above its cols and lies inside the half-cell (a crest on
    a mirror line is upright by the symmetry); the width is the distance between its walls
    at half its prominence.

    The finger's axis is the line through the midpoints of its two walls, at the levels from
    15 % to 70 % of its prominence below its tip (each wall found by walking along the edge
    from the tip, so overhanging walls count); the tilt is the angle of that axis from
    the y direction, the front's normal and the direction the fingers start in (positive:
    leaning towards x = W).
    """
    y = profile[:, 1]
    n = len(y)
    period = np.concatenate([y[::-1], y[1:-1]])
    prom_period = periodic_prominences(period)
    prom = np.append(prom_period[n - 1 : 2 * n - 2], prom_period[0])  # (profile index m)
    out = []
    for m in np.flatnonzero(prom > threshold):
        if m == 0 or m == n - 1:
            continue
        mids, widths = [], []
        for f in np.linspace(0.15, 0.7, 12):
            level = y[m] - f * prom[m]
            left = _wall_crossing(profile, m, -1, level)
            right = _wall_crossing(profile, m, +1, level)
            if left is None or right is None:  # (the finger's base reaches a mirror)
                break
            mids.append(0.5 * (left + right))
            widths.append(float(np.linalg.norm(right - left)))
        if len(mids) < 12:
            continue
        mids_arr = np.array(mids)
        slope = np.polyfit(mids_arr[:, 1], mids_arr[:, 0], 1)[0]  # dx/dy of the axis
        width = float(np.interp(0.5, np.linspace(0.15, 0.7, 12), widths))
        out.append((float(prom[m]), width, float(np.degrees(np.arctan(slope)))))
    return out


def _summary(stats, ell: float) -> dict | None:
    """The fingers of :func:`monolayer.analysis.fingers.finger_statistics` in um and degrees
    (lengths, widths at least as long as wide for the mean tilt, as above)."""
    if stats is None:
        return None
    long = stats.lengths >= stats.widths
    return {
        "count": stats.count,
        "count_per_2W": stats.count_per_period,
        "length_um": [round(float(v) * ell, 1) for v in stats.lengths],
        "width_um": [round(float(v) * ell, 1) for v in stats.widths],
        "tilt_deg": [round(float(v), 1) for v in stats.tilts],
        "length_um_median": float(np.median(stats.lengths)) * ell if stats.count else None,
        "length_um_max": float(np.max(stats.lengths)) * ell if stats.count else None,
        "spacing_um_mean": float(np.nanmean(stats.spacings)) * ell if stats.count else None,
        "tilt_deg_mean_abs_long": float(np.mean(np.abs(stats.tilts[long]))) if long.any() else None,
        "front_mean_um": stats.mean * ell,
        "roughness_um": stats.roughness * ell,
    }


def main(run_dir: str) -> dict:
    ds = xr.open_dataset(Path(run_dir) / "timeseries.nc")
    a = ds.attrs
    ell, hours = float(a["length_scale_um"]), float(a["time_scale_h"])
    W = np.pi / float(a["k"])
    t = ds["t"].values
    events = json.loads(a.get("topology_events", "[]"))
    flat = front_position(
        t, float(a["param_Lambda"]), float(a["param_beta"]), float(a["param_alpha"])
    ).L0
    fingers = finger_history(ds)
    spectrum = spectrum_history(ds)
    k_sm = linear_most_amplified(ds)
    k_mean = mean_wavenumber(spectrum, k_max=3 * k_sm)
    rows = []
    speed = np.gradient(ds["L_mean"].values, t) * ell / hours  # um/h
    for i in range(len(t)):
        if i and (t[i] * hours) % 3.0 > 1e-6 and i != len(t) - 1:
            continue
        n = int(ds["edge_n"].values[i])
        pts = np.column_stack([ds["edge_x"].values[i, :n], ds["edge_y"].values[i, :n]])
        profile = outer_edge(pts, W)
        relief = float(np.ptp(profile[:, 1])) if profile is not None else float("nan")
        lengths = (
            finger_lengths(profile, FINGER_PROMINENCE * relief) * ell
            if profile is not None
            else np.zeros(0)
        )
        # (a tilt is an axis's direction: measured on fingers at least as long as wide)
        inner = finger_tilts(profile, FINGER_PROMINENCE * relief) if profile is not None else []
        tilts = np.array([a for p, w, a in inner if p >= w])
        # the same fingers by monolayer.analysis.fingers (lengths to the chord of the two
        # troughs, widths at half length, tilts from the chord-parallel levels)
        pieces = sheet_pieces(pts, (0.0, W))
        stats = (
            finger_statistics(pieces, FINGER_PROMINENCE * relief, mirrors=(0.0, W))
            if pieces and np.isfinite(relief)
            else None
        )
        rows.append(
            {
                "t": float(t[i]),
                "hours": float(t[i] * hours),
                "L_mean_um": float(ds["L_mean"].values[i] * ell),
                "flat_front_um": float(flat[i] * ell),
                "front_speed_um_h": float(speed[i]),
                "fingers_per_2W": float(fingers.values[i]),
                "mean_wavenumber": float(k_mean.values[i]),
                "finger_length_um_median": float(np.median(lengths)) if lengths.size else None,
                "finger_length_um_max": float(lengths.max()) if lengths.size else None,
                "inner_fingers_length_width_um": [
                    [round(p * ell, 1), round(w * ell, 1)] for p, w, _ in inner
                ],
                "finger_tilt_deg": [round(float(a), 1) for a in tilts],
                "finger_tilt_deg_mean_abs": float(np.mean(np.abs(tilts))) if tilts.size else None,
                "finger_statistics": _summary(stats, ell),
                "n_holes": float(ds["n_holes"].values[i]),
                "n_pieces": float(ds["n_pieces"].values[i]) if "n_pieces" in ds else 1.0,
                "speed_max_um_h": float(ds["speed_max"].values[i] * ell / hours),
            }
        )
    out = {
        "status": a.get("status_name"),
        "message": a.get("message"),
        "t_reached": float(t[-1]),
        "hours_reached": float(t[-1] * hours),
        "k_S_m": k_sm,
        "events": dict(Counter(e["kind"] for e in events)),
        "n_events": len(events),
        "rows": rows,
    }
    return out


if __name__ == "__main__":
    result = main(sys.argv[1] if len(sys.argv) > 1 else "out_fig0")
    text = json.dumps(result, indent=1)
    print(text)
    target = Path(__file__).parent / "results" / "fig0_18h.json"
    target.write_text(text + "\n")
