"""Shared helpers of the free-boundary validation scripts (linear-theory references)."""

from __future__ import annotations

import json
import platform
import time
from pathlib import Path

import numpy as np

import monolayer
from monolayer import Parameters

OUT = Path(__file__).with_name("output")


def linear_amplitude(k: float, t: np.ndarray, p: Parameters) -> np.ndarray:
    """L1(t)/L1(0) from the project's linear theory (``perturbation_amplitude``)."""
    from monolayer.linear.amplitude import perturbation_amplitude

    res = perturbation_amplitude(k, t, p.Lambda, p.beta, p.alpha, Ca=p.Ca)
    return np.asarray(res.amplitude).reshape(len(t), -1)[:, 0]


def front(t: np.ndarray, p: Parameters) -> np.ndarray:
    """Flat-front L0(t) from ``monolayer.front_position``."""
    return np.asarray(monolayer.front_position(t, p.Lambda, p.beta, p.alpha).L0)


def save(name: str, payload: dict) -> Path:
    """Write ``payload`` (plus provenance) to ``validation/output/<name>.json``."""
    OUT.mkdir(exist_ok=True)
    payload = {
        "script": name,
        "monolayer_version": monolayer.__version__,
        "date_utc": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime()),
        "machine": platform.platform(),
        **payload,
    }
    path = OUT / f"{name}.json"
    path.write_text(json.dumps(payload, indent=2, default=float))
    return path
