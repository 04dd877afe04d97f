"""Size limits: refuse grids and sweeps too large to compute, before allocating them.

A command that builds a grid estimates its size first and refuses it, with the size, the
limit and how to raise it, instead of allocating until the machine runs out of memory.

* ``MONOLAYER_MAX_POINTS`` (default 10 000 000): the most values in one array a command
  builds (``dispersion``: k x L0, ``amplitude``: t x k, ``map``: Lambda x beta x the 41
  trial wavenumbers of the search, one range of a sweep file). 10^7 float64 values are 80 MB
  per array; the commands hold a few such arrays at once.
* ``MONOLAYER_MAX_JOBS`` (default 100 000): the most jobs of one sweep (each job is one
  record file).

Both can be raised (or lowered) by the environment variable, and per call by the commands'
``--max-points`` / ``--max-jobs`` options.
"""

from __future__ import annotations

import math
import os

__all__ = ["DEFAULT_MAX_POINTS", "DEFAULT_MAX_JOBS", "max_points", "max_jobs", "check_size"]

DEFAULT_MAX_POINTS = 10_000_000
DEFAULT_MAX_JOBS = 100_000


def _from_env(name: str, default: int) -> int:
    text = os.environ.get(name, "").strip()
    if not text:
        return default
    try:
        value = int(float(text)) if text.lower() not in ("inf", "nan") else -1
    except ValueError:
        value = -1
    if value < 1:
        raise ValueError(f"environment variable {name} must be a positive integer, got {text!r}")
    return value


def max_points(override: int | None = None) -> int:
    """``override``, else ``$MONOLAYER_MAX_POINTS``, else :data:`DEFAULT_MAX_POINTS`."""
    if override is not None:
        if override < 1:
            raise ValueError(f"--max-points must be >= 1, got {override}")
        return int(override)
    return _from_env("MONOLAYER_MAX_POINTS", DEFAULT_MAX_POINTS)


def max_jobs(override: int | None = None) -> int:
    """``override``, else ``$MONOLAYER_MAX_JOBS``, else :data:`DEFAULT_MAX_JOBS`."""
    if override is not None:
        if override < 1:
            raise ValueError(f"--max-jobs must be >= 1, got {override}")
        return int(override)
    return _from_env("MONOLAYER_MAX_JOBS", DEFAULT_MAX_JOBS)


def check_size(
    what: str, sizes: tuple[int, ...], limit: int, *, option: str = "--max-points"
) -> int:
    """The product of ``sizes``; ``ValueError`` naming size, limit and override if too big."""
    n = math.prod(int(s) for s in sizes)
    if n > limit:
        dims = " x ".join(f"{int(s):,}" for s in sizes)
        shown = f"{dims} = {n:,}" if len(sizes) > 1 else f"{n:,}"
        env = "MONOLAYER_MAX_JOBS" if option == "--max-jobs" else "MONOLAYER_MAX_POINTS"
        unit = "jobs" if option == "--max-jobs" else "points"
        raise ValueError(
            f"{what} has {shown} {unit}, above the limit of {limit:,} "
            f"(raise it with {option} N or the environment variable {env})"
        )
    return n
