"""When callbacks and writers fire: one schedule type per notion of "every".

A schedule is called after each accepted step with the simulation and answers whether its
callback fires now. ``IterationInterval(n)``: every n-th step. ``TimeInterval(dt)``: every
``dt`` of model time (fires at the first step at or after each multiple). ``WallTimeInterval
(seconds)``: every ``seconds`` of wall-clock time. ``AtEnd()``: once, when the run stops.
``AtOutputTimes(times)``: at the given model times; it has ``next_time(t)``, so the stepper
lands on them exactly (a schedule with ``next_time`` is a landing schedule: output times are
given once, to the writer's schedule).

A writer (:class:`Writer`) is told when the run starts (``initialize``), writes on its
schedule (``write``) and is told the result when the run stops (``finalize``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "Schedule",
    "Writer",
    "IterationInterval",
    "TimeInterval",
    "WallTimeInterval",
    "AtEnd",
    "AtOutputTimes",
]


class Schedule(Protocol):
    """Answers after an accepted step whether its callback or writer fires now."""

    def __call__(self, sim: Any) -> bool: ...


class Writer(Protocol):
    """An output of a run: ``initialize`` at the start (fresh or resumed), ``write`` when its
    schedule fires (and at ``t = 0`` of a fresh run), ``finalize`` with the result."""

    def initialize(self, sim: Any) -> None: ...

    def write(self, sim: Any) -> None: ...

    def finalize(self, sim: Any, result: Any) -> None: ...


@dataclass
class IterationInterval:
    """Fire every ``n`` accepted steps."""

    n: int

    def __post_init__(self) -> None:
        if int(self.n) != self.n or self.n < 1:
            raise ValueError(f"IterationInterval needs an integer n >= 1, got {self.n!r}")

    def __call__(self, sim: Any) -> bool:
        return sim.n_steps % int(self.n) == 0


@dataclass
class TimeInterval:
    """Fire at the first step at or after each multiple of ``interval`` of model time."""

    interval: float
    _next: float = field(default=0.0, init=False)

    def __post_init__(self) -> None:
        if not self.interval > 0:
            raise ValueError(f"TimeInterval needs interval > 0, got {self.interval!r}")
        self._next = self.interval

    def __call__(self, sim: Any) -> bool:
        if sim.t >= self._next * (1 - 1e-12):
            while self._next <= sim.t * (1 + 1e-12):
                self._next += self.interval
            return True
        return False


@dataclass
class WallTimeInterval:
    """Fire every ``seconds`` of wall-clock time."""

    seconds: float
    _last: float = field(default_factory=time.perf_counter, init=False)

    def __call__(self, sim: Any) -> bool:
        now = time.perf_counter()
        if now - self._last >= self.seconds:
            self._last = now
            return True
        return False


@dataclass
class AtEnd:
    """Fire only once the run has stopped (checked by the simulation, never per step)."""

    def __call__(self, sim: Any) -> bool:
        return False


class AtOutputTimes:
    """Fire when the model time is one of ``times``; the stepper lands on them exactly.

    Parameters
    ----------
    times : array
        Output times (sorted and made unique).
    """

    def __init__(self, times: ArrayLike) -> None:
        self.times: NDArray[np.float64] = np.unique(np.asarray(times, dtype=float))

    def matches(self, t: float) -> bool:
        """Whether ``t`` is one of the output times (to round-off)."""
        return bool(np.any(np.abs(self.times - t) <= 1e-12 * max(1.0, abs(t))))

    def between(self, t0: float, t1: float) -> NDArray[np.float64]:
        """The output times after ``t0`` and before ``t1`` (one matching ``t1`` excluded)."""
        inside = (self.times > t0 * (1 + 1e-13) + 1e-14) & (self.times < t1)
        inside &= np.abs(self.times - t1) > 1e-12 * max(1.0, abs(t1))
        return self.times[inside]

    def next_time(self, t: float) -> float | None:
        """The first output time after ``t`` (``None`` after the last)."""
        ahead = self.times[self.times > t * (1 + 1e-13) + 1e-14]
        return float(ahead[0]) if ahead.size else None

    def __call__(self, sim: Any) -> bool:
        return self.matches(float(sim.t))

    def __repr__(self) -> str:
        if not self.times.size:
            return "AtOutputTimes([])"
        return f"AtOutputTimes({self.times.size} times in [{self.times[0]:g}, {self.times[-1]:g}])"
