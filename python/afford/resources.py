"""The time and peak memory of the stages of a long computation (`afford learn`'s JSON and
report: ``stages.<name>.{seconds, peak_rss_mb}``).

Peak memory is that of this process and every process it started (the SVM fits run on worker
processes): this process's own high-water mark since the stage began (Linux's VmHWM, reset at
each stage through /proc/self/clear_refs), plus the largest resident size its child processes
reached together, sampled every 50 ms. Pages the children share with one another or with this
process (joblib's memory-mapped arrays) count once per process, so the figure errs high, never low.

The processes a run starts die with the process that started them (die_with_parent): worker
pools, and the command's supervised child (afford.cli.supervise).
"""

from __future__ import annotations

import datetime
import os
import platform
import resource
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

_PROC = Path("/proc")


def _status_kb(pid: int | str, key: str) -> int | None:
    """A field of /proc/PID/status in kB (VmRSS, VmHWM), or None where there is none."""
    try:
        for line in (_PROC / str(pid) / "status").read_text().splitlines():
            if line.startswith(key + ":"):
                return int(line.split()[1])
    except (OSError, ValueError, IndexError):
        return None
    return None


def _descendants(pid: int) -> list[int]:
    """The processes started by pid, and theirs, from /proc/PID/task/*/children."""
    out: list[int] = []
    todo = [pid]
    while todo:
        p = todo.pop()
        try:
            tasks = list((_PROC / str(p) / "task").iterdir())
        except OSError:
            continue
        for task in tasks:
            try:
                children = [int(c) for c in (task / "children").read_text().split()]
            except (OSError, ValueError):
                continue
            out.extend(children)
            todo.extend(children)
    return out


def children_rss_mb() -> float:
    """The resident memory of every process this one started, together (MB)."""
    return sum(_status_kb(c, "VmRSS") or 0 for c in _descendants(os.getpid())) / 1024


def own_peak_mb() -> float:
    """This process's resident high-water mark (MB): since the last reset_own_peak where Linux
    allows it, else over its whole life."""
    hwm = _status_kb("self", "VmHWM")
    if hwm is not None:
        return hwm / 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def reset_own_peak() -> bool:
    """Resets this process's VmHWM to its current resident size (Linux >= 4.0); False where it cannot."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


class Stages:
    """Seconds and peak resident memory (MB) of named stages, in the order they ran.

    >>> stages = Stages()
    >>> with stages("relieff"):
    ...     pass
    >>> sorted(stages.as_json()["relieff"])
    ['peak_rss_mb', 'seconds']
    """

    def __init__(self) -> None:
        self.records: dict[str, dict[str, float]] = {}

    @contextmanager
    def __call__(self, name: str) -> Iterator[None]:
        reset_own_peak()
        peak_children = [children_rss_mb()]
        stop = threading.Event()

        def sample() -> None:
            while not stop.wait(0.05):
                peak_children[0] = max(peak_children[0], children_rss_mb())

        sampler = threading.Thread(target=sample, name=f"afford-stage-{name}", daemon=True)
        sampler.start()
        t0 = time.perf_counter()
        try:
            yield
        finally:
            seconds = time.perf_counter() - t0
            stop.set()
            sampler.join()
            previous = self.records.get(name, {"seconds": 0.0, "peak_rss_mb": 0.0})
            self.records[name] = {"seconds": previous["seconds"] + seconds,
                                  "peak_rss_mb": max(previous["peak_rss_mb"], own_peak_mb() + peak_children[0])}

    def as_json(self) -> dict[str, dict[str, float]]:
        return {name: dict(r) for name, r in self.records.items()}

    def peak_rss_mb(self) -> float:
        """The largest of the stages' peaks."""
        return max((r["peak_rss_mb"] for r in self.records.values()), default=0.0)


def machine() -> dict[str, Any]:
    """What the figures were measured on: cores, CPU model, Python, date."""
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cores": default_workers(), "cpu": model, "python": platform.python_version(),
            "date": datetime.date.today().isoformat()}


def die_with_parent(parent: int) -> None:
    """A worker process's initializer: the kernel kills the worker when the process that started
    it dies (Linux's PR_SET_PDEATHSIG), so that a killed run leaves no worker behind; elsewhere it
    does nothing."""
    import ctypes
    import signal

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL))  # 1 = PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    if os.getppid() != parent:  # the parent died before the request took hold
        os._exit(1)


@contextmanager
def one_blas_thread() -> Iterator[None]:
    """NumPy's BLAS on one thread while the block runs. For loops of small products (a scan's
    decisions: one row against some thousand support vectors, a tenth of a millisecond), where
    more threads only wait on one another; and on a machine whose cores are all taken (the
    evaluation's worker processes, one per core) they wait on the others' work too: a navigation
    step took two to three times as long (measured on this project's two-core machines)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1, user_api="blas"):
        yield


def default_workers() -> int:
    """The cores this process may run on (its CPU affinity; elsewhere every core): the default
    number of worker processes, and the unit of the bounds on --workers and --jobs."""
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1))
