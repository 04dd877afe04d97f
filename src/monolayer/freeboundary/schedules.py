"""When callbacks and writers fire: one schedule type per notion of "every".

A schedule is called after each accepted step with the simulation and answers whether its
callback fires now. ``IterationInterval(n)``: every n-th step. ``TimeInterval(dt)``: every
``dt`` of model time (fires at the first step at or after each multiple). ``WallTimeInterval
(seconds)``: every ``seconds`` of wall-clock time. ``AtEnd()``: once, when the run stops.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Protocol

__all__ = ["Schedule", "IterationInterval", "TimeInterval", "WallTimeInterval", "AtEnd"]


class Schedule(Protocol):
    def __call__(self, sim: Any) -> bool: ...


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
