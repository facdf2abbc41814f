"""How the benchmarks time things: wall and CPU time side by side, contestants
interleaved, ratios of CPU time.

On a shared machine the wall time of a measurement also counts whatever else runs; the
process's CPU time (``time.process_time``: every thread of this process, not its
children) counts only the work done here. A ratio of CPU times is therefore the
figure a benchmark reports, with the wall-time ratio beside it (for multithreaded
code CPU time exceeds wall time by the parallel speed-up; compare like with like).
Contestants take turns within each round (A B A B …) so that a change of load falls
on all of them, and each keeps its best round.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from typing import NamedTuple, TypeVar

T = TypeVar("T")


class Timing(NamedTuple):
    """Seconds of one measurement: wall clock and the process's CPU time."""

    wall: float
    cpu: float

    def best(self, other: Timing) -> Timing:
        """The better of two rounds (by CPU time, the figure the ratios use)."""
        return self if self.cpu <= other.cpu else other

    def per(self, count: float) -> Timing:
        """Both times divided by ``count`` (per step, per agent-step, …)."""
        return Timing(self.wall / count, self.cpu / count)


WORST = Timing(float("inf"), float("inf"))


def measured(call: Callable[[], T]) -> tuple[Timing, T]:
    """The wall and CPU seconds of one ``call()``, and what it returned."""
    wall, cpu = time.perf_counter(), time.process_time()
    value = call()
    return Timing(time.perf_counter() - wall, time.process_time() - cpu), value


def timed(call: Callable[[], object]) -> Timing:
    """The wall and CPU seconds of one ``call()``."""
    return measured(call)[0]


def interleaved(rounds: int, calls: Mapping[str, Callable[[], object]]) -> dict[str, Timing]:
    """The best round of each call over ``rounds`` rounds, the calls taking turns."""
    best = dict.fromkeys(calls, WORST)
    for _ in range(rounds):
        for name, call in calls.items():
            best[name] = best[name].best(timed(call))
    return best


def ratio(slow: Timing, fast: Timing) -> str:
    """``slow / fast`` as ``"3.10x CPU (2.95x wall)"``."""
    return f"{slow.cpu / fast.cpu:.2f}x CPU ({slow.wall / fast.wall:.2f}x wall)"


def per_call(call: Callable[[], object], seconds: float) -> Timing:
    """Seconds per ``call()`` over repeated calls for about ``seconds`` of wall time (at
    least one call)."""
    calls = 0
    wall, cpu = time.perf_counter(), time.process_time()
    while True:
        call()
        calls += 1
        elapsed = time.perf_counter() - wall
        if elapsed >= seconds:
            return Timing(elapsed / calls, (time.process_time() - cpu) / calls)


def interleaved_per_call(
    rounds: int, seconds: float, calls: Mapping[str, Callable[[], object]]
) -> dict[str, Timing]:
    """``per_call`` of each call, best of ``rounds`` rounds of ``seconds / rounds``
    each, the calls taking turns; every call is made once first (warm-up, untimed)."""
    for call in calls.values():
        call()
    best = dict.fromkeys(calls, WORST)
    for _ in range(rounds):
        for name, call in calls.items():
            best[name] = best[name].best(per_call(call, seconds / rounds))
    return best
