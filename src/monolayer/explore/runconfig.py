"""A ``monolayer simulate`` configuration for the page's current point.

The run is sized from the linear theory at the simulation's initial half-width
:math:`L_0 = 1`:

* ``[initial] k`` is :math:`k_{S,m}` (:meth:`LinearStability.most_unstable`), the most
  amplified wavenumber, so one finger grows per wavelength;
* ``[time] t_end`` is :data:`E_FOLDS` e-folding times :math:`1/\\omega_{S,m}` (the
  amplitude grows about :math:`e^3 \\approx 20`-fold), cut to 90 % of the time at which the
  base flow blows up or retracts (:func:`~monolayer.baseflow.front_position`);
* ``[time] dt_max`` resolves one e-folding time with :data:`STEPS_PER_EFOLD` steps;
* ``[mesh] h_edge`` is :func:`~monolayer.freeboundary.mesh.default_edge_h` (the polarity
  layer), refined if needed to :data:`ELEMENTS_PER_HALF_WAVE` elements on the half cell
  :math:`\\pi/k`.

The text is the commented default of ``monolayer simulate --print-config``
(:func:`~monolayer.freeboundary.config.default_config_text`) with those values filled in,
and it is validated with :func:`~monolayer.freeboundary.config.load_config` before it is
offered.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from monolayer.baseflow import front_position
from monolayer.linear.stability import LinearStability
from monolayer.parameters import Parameters, PhysicalParameters

__all__ = ["SimulateConfig", "simulate_config", "E_FOLDS"]

E_FOLDS = 3.0
STEPS_PER_EFOLD = 20
ELEMENTS_PER_HALF_WAVE = 20
#: k_S,m is searched on (1e-3, 1e3); a run needs a half cell pi/k of modest size.
K_RANGE = (0.05, 50.0)
#: t_end when omega_S,m is ~0 (no e-folding time).
T_END_NEUTRAL = 20.0
OUTPUT_DIRECTORY = "out/explore_run"


@dataclass(frozen=True)
class SimulateConfig:
    """The TOML text of a run with the values chosen for it; ``config`` is the validated
    :class:`~monolayer.freeboundary.config.RunConfig`."""

    text: str
    k: float
    t_end: float
    h_edge: float
    dt_max: float
    notes: tuple[str, ...]
    config: object


_KEY = re.compile(r"^(?P<hash>#\s*)?(?P<key>[A-Za-z_][A-Za-z0-9_]*)\s*=\s*(?P<rest>.*)$")
_HEADER = re.compile(r"^(?P<hash>#\s*)?\[(?P<name>[A-Za-z_]+)\](?P<rest>.*)$")


def _doc(rest: str) -> str:
    """The comment after a value (values in the default text hold no '#')."""
    return rest.split("#", 1)[1].strip() if "#" in rest else ""


def fill_config(
    text: str, values: dict[str, dict[str, object]], comment_out: tuple[str, ...] = ()
) -> str:
    """``text`` with ``values[table][key]`` set (commented keys and tables uncommented),
    and the tables of ``comment_out`` commented."""
    from monolayer.freeboundary.schema import line, toml_literal

    out, table, seen = [], None, set()
    for raw in text.splitlines():
        header = _HEADER.match(raw)
        if header:
            table = header.group("name")
            if table in comment_out:
                head = f"# [{table}]"
                raw = (
                    f"{head:<24}{header.group('rest').strip()}" if not header.group("hash") else raw
                )
            elif table in values and header.group("hash"):
                head = f"[{table}]"
                raw = f"{head:<24}{header.group('rest').strip()}"
            out.append(raw)
            continue
        key = _KEY.match(raw)
        if key and table in comment_out and not key.group("hash"):
            k, rest = key.group("key"), key.group("rest")
            value, doc = rest.split("#", 1) if "#" in rest else (rest, "")
            if k in values.get(table, {}):
                value = toml_literal(values[table][k])
                seen.add((table, k))
            raw = line(k, value.strip(), doc.strip(), commented=True)
        elif key and table in values and key.group("key") in values[table]:
            k = key.group("key")
            raw = line(k, toml_literal(values[table][k]), _doc(key.group("rest")))
            seen.add((table, k))
        out.append(raw)
    missing = [f"{t}.{k}" for t, kv in values.items() for k in kv if (t, k) not in seen]
    if missing:
        raise ValueError(f"the default configuration has no key(s) {', '.join(missing)}")
    return "\n".join(out) + "\n"


def simulate_config(
    params: Parameters,
    physical: PhysicalParameters | None = None,
    *,
    directory: str = OUTPUT_DIRECTORY,
) -> SimulateConfig:
    """A validated ``monolayer simulate`` configuration for ``params`` (see the module).

    With ``physical`` the file has a ``[physical]`` table (and outputs in physical units)
    in place of ``[parameters]``. Raises ``ValueError`` when no valid run can be written.
    """
    from monolayer.freeboundary.config import default_config_text, load_config
    from monolayer.freeboundary.mesh import default_edge_h

    if physical is not None and physical.to_dimensionless() != params:
        raise ValueError("the physical values do not give these dimensionless parameters")
    best = LinearStability(params).most_unstable()
    notes = []
    k = min(max(best.k, K_RANGE[0]), K_RANGE[1])
    if k != best.k:
        notes.append(f"k_S,m = {best.k:.4g} is outside {K_RANGE}: k = {k:g}")
    rate = abs(best.omega)
    t_end = E_FOLDS / rate if rate > 1.0 / T_END_NEUTRAL else T_END_NEUTRAL
    if best.omega <= 0:
        notes.append(f"omega_S,m = {best.omega:.4g} <= 0: every mode decays")
    front = front_position([0.0, t_end], params.Lambda, params.beta, params.alpha)
    if front.status != "completed":
        t_end = 0.9 * front.t_end
        notes.append(f"t_end = 0.9 x the base flow's end ({front.message})")
    t_end = float(f"{t_end:.4g}")
    dt_max = float(f"{min(1.0 / max(rate, 1e-3) / STEPS_PER_EFOLD, t_end / 20.0):.3g}")
    h_edge = min(default_edge_h(params.Lambda), math.pi / k / ELEMENTS_PER_HALF_WAVE)
    h_edge = float(f"{h_edge:.3g}")
    values: dict[str, dict[str, object]] = {
        "initial": {"k": float(k)},
        "mesh": {"h_edge": h_edge},
        "time": {"t_end": t_end, "dt_max": dt_max},
        "output": {"directory": directory},
    }
    comment_out: tuple[str, ...] = ()
    values["parameters"] = {n: float(v) for n, v in params.to_dict().items()}
    hours = ""
    if physical is not None:  # [physical] in force, the groups it gives left as comments
        values["physical"] = {n: float(v) for n, v in physical.to_dict().items()}
        comment_out = ("parameters",)
        hours = f" (= {t_end * physical.time_scale:.4g} h)"
    head = [
        "# Written by `monolayer explore` from the linear theory at L0 = 1:",
        f"# k = k_S,m = {best.k:.6g} (omega_S,m = {best.omega:.6g}); t_end = {E_FOLDS:g} "
        "e-folding times 1/omega_S,m;",
        f"# dt_max = 1/({STEPS_PER_EFOLD} omega_S,m); "
        f"h_edge = min(default_edge_h(Lambda), pi/k / {ELEMENTS_PER_HALF_WAVE}); "
        f"t_end = {t_end:g}{hours}.",
        *(f"# note: {n}" for n in notes),
        "# Run: monolayer simulate THIS_FILE.toml --out DIR",
        "",
    ]
    text = "\n".join(head) + fill_config(default_config_text(), values, comment_out)
    cfg = load_config(text)  # raises ValueError with table.key and line on any problem
    if cfg.params != params or (physical is not None and cfg.physical != physical):
        raise ValueError("the written configuration does not hold the page's parameters")
    return SimulateConfig(text, float(k), t_end, h_edge, dt_max, tuple(notes), cfg)
