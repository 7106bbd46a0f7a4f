"""Timing for the benchmark suites."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any


def best_of(repeats: int, fn: Callable[[], Any]) -> float:
    """The shortest wall time (s) of `repeats` calls of fn: the least disturbed on a shared machine."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def cpu_counters(stat: str | None = None) -> tuple[int, int] | None:
    """(steal, total) CPU time of the whole machine so far, in clock ticks, from the first line of
    /proc/stat (or the text given): steal is the time the hypervisor gave this machine's CPUs to
    someone else while they had work. None where there is no /proc/stat (not Linux)."""
    if stat is None:
        try:
            with open("/proc/stat") as f:
                stat = f.readline()
        except OSError:
            return None
    fields = stat.split()
    if not fields or fields[0] != "cpu" or len(fields) < 9:
        return None
    user, nice, system, idle, iowait, irq, softirq, steal = (int(v) for v in fields[1:9])
    return steal, user + nice + system + idle + iowait + irq + softirq + steal


def stolen_share(before: tuple[int, int] | None, after: tuple[int, int] | None) -> float | None:
    """The share of the machine's CPU time between two cpu_counters() that the hypervisor stole."""
    if before is None or after is None or after[1] <= before[1]:
        return None
    return (after[0] - before[0]) / (after[1] - before[1])
