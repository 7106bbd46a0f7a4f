"""Running many trials on any ``concurrent.futures.Executor`` into a repository.

Workers receive only (index, run seed, configuration) and build their own simulator; results come
back as numpy arrays and are written by this process alone, a chunk at a time, each committed once
complete. Rerunning an interrupted run with the same arguments skips the committed chunks and
gives the same data as an uninterrupted run: every trial is a pure function of its arguments.
"""

from __future__ import annotations

import os
import pickle
import sys
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from contextlib import ExitStack
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from afford._core import RobotDescription, table_5_1
from afford.exploration.repository import Repository, StoreDamageError, check_size, writer_lock
from afford.exploration.trial import TrialConfig, TrialResult, run_trial
from afford.resources import default_workers as default_workers  # its home; importable from here as before
from afford.resources import die_with_parent
from afford.thesis import TABLE_6_3

#: Environment variable of the crash tests: "CHUNK:ARRAY" makes the writer kill its process group
#: right after writing ARRAY of chunk CHUNK (before the commit).
CRASH_HOOK = "AFFORD_TEST_CRASH_WRITING"


@dataclass
class RunSummary:
    """What a run did."""

    path: str | None
    trials: int                       # committed trials in the store (or returned) at the end
    ran: int                          # trials this call computed
    skipped: int                      # trials already committed before this call
    wall_s: float
    workers: int | None
    success_rate: dict[str, float]    # per behaviour, over the committed trials
    by_category: dict[str, dict[str, float]] = field(default_factory=dict)  # simple runs: category -> rate
    repaired: list[str] = field(default_factory=list)  # the damage --repair found (its chunks were run again)

    def to_json(self) -> dict[str, Any]:
        return {"path": self.path, "trials": self.trials, "ran": self.ran, "skipped": self.skipped,
                "wall_s": self.wall_s, "trials_per_s": self.ran / self.wall_s if self.wall_s > 0 else None,
                "workers": self.workers, "success_rate": self.success_rate, "by_category": self.by_category,
                "repaired": self.repaired}


def dask_client(address: str) -> Any:
    """A Dask client of the scheduler at `address`; its ``get_executor()`` runs trials on the cluster.

    Raises
    ------
    RuntimeError
        When Dask's distributed package is missing, naming the extra that installs it.
    """
    try:
        import distributed
    except ImportError as e:
        raise RuntimeError("a Dask scheduler needs the distributed package: pip install 'afford[dask]'") from e
    client_type: Any = distributed.Client  # untyped upstream
    try:
        return client_type(address)
    except OSError as e:  # TimeoutError among them
        raise OSError(f"cannot reach the Dask scheduler at {address}: {e}") from e


#: The most local worker processes a run may start per core: more only cost memory (each holds a
#: simulator and its scans).
MAX_WORKERS_PER_CORE = 4


def check_workers(workers: Any, what: str = "workers") -> None:
    """Raises ValueError unless ``workers`` is an int in 1 .. MAX_WORKERS_PER_CORE x the cores."""
    cores = default_workers()
    limit = MAX_WORKERS_PER_CORE * cores
    if not isinstance(workers, int) or isinstance(workers, bool) or not 1 <= workers <= limit:
        raise ValueError(f"{what} must be an integer 1 .. {limit} ({MAX_WORKERS_PER_CORE} per core of this machine's "
                         f"{cores}), got {workers!r}")


def _progress(total: int, initial: int, enabled: bool) -> Any:
    if not enabled:
        return None
    import tqdm as tqdm_module
    from tqdm import tqdm

    tqdm_module.tqdm.monitor_interval = 0  # no monitor thread: worker processes may be forked later
    return tqdm(total=total, initial=initial, unit="trial", desc="exploring", smoothing=0.05, file=sys.stderr,
                dynamic_ncols=True)


def run_trials(config: TrialConfig, n_trials: int, seed: int = 0, out: str | Path | None = None,
               executor: Executor | None = None, workers: int | None = None, chunk: int = 16,
               robot: RobotDescription | None = None, progress: bool = True,
               on_result: Callable[[TrialResult], None] | None = None, repair: bool = False) -> RunSummary:
    """Runs trials 0 .. n_trials - 1 of the run seeded `seed`.

    Why so many parameters: what the trials are (config, n_trials, seed, robot), where they go
    (out, chunk, repair), where they run (executor, workers) and who watches (progress,
    on_result): each independent, all but the first two with defaults, as ``afford explore`` and
    a Dask script pass them.

    Parameters
    ----------
    out
        A repository path: created, resumed when it holds this same run, or extended when it holds
        fewer trials of it (see Repository.resume). An existing store is verified first. Without it
        nothing is stored; `on_result` sees every result.
    executor
        Any concurrent.futures executor (a Dask ``Client.get_executor()`` for a cluster); by default
        a local process pool of `workers` processes (every core).
    chunk
        Trials written and committed together.
    repair
        Recompute the chunks of a damaged store (see Repository.repair) instead of refusing it.

    Raises
    ------
    ValueError
        For a bad count, or a store at `out` of another configuration.
    StoreDamageError
        When the store at `out` is damaged and `repair` is not set, with what is wrong.
    """
    check_size(n_trials, chunk)
    if executor is None and workers is not None:
        check_workers(workers)
    # What every task carries must cross to the workers: fail here, naming it, rather than in a
    # pool's feeder thread (which leaves the pool waiting).
    try:
        pickle.dumps((config, robot))
    except Exception as e:
        raise ValueError(f"the trial config and robot must be picklable to reach worker processes: {e}") from e
    run = _Run(config, n_trials, seed, robot, chunk)
    with ExitStack() as held:  # the store's writer lock, for the whole run
        repo, repaired = _open_store(held, out, run, repair, progress) if out is not None else (None, [])
        done_chunks = repo.committed_chunks() if repo is not None else set()
        todo = [c for c in range(-(-n_trials // chunk)) if c not in done_chunks]
        skipped = n_trials - sum(len(run.rows(c)) for c in todo)
        own = executor is None
        n_workers = workers if workers is not None else (default_workers() if own else None)
        pool: Executor = (ProcessPoolExecutor(max_workers=n_workers, initializer=die_with_parent,  # type: ignore[assignment]
                                          initargs=(os.getpid(),)) if own else executor)
        t0 = time.perf_counter()
        try:
            ran = _dispatch(pool, run, todo, repo, max(4 * chunk, 8 * (n_workers or 8)),
                            lambda: _progress(n_trials, skipped, progress), on_result)
        finally:
            if own:
                pool.shutdown(wait=True, cancel_futures=True)
        wall = time.perf_counter() - t0
        summary = RunSummary(path=str(out) if out is not None else None, trials=len(repo) if repo else ran, ran=ran,
                             skipped=skipped, wall_s=wall, workers=n_workers, success_rate={}, repaired=repaired)
        if repo is not None:
            summarise(repo, summary)
        return summary


@dataclass(frozen=True)
class _Run:
    """What one run's trials are: its configuration, count, seed, robot and chunk size."""

    config: TrialConfig
    n_trials: int
    seed: int
    robot: RobotDescription | None
    chunk: int

    def rows(self, c: int) -> range:
        """The trials of chunk c."""
        return range(c * self.chunk, min(self.n_trials, (c + 1) * self.chunk))


def _open_store(held: ExitStack, out: str | Path, run: _Run, repair: bool, progress: bool
                ) -> tuple[Repository, list[str]]:
    """The store at ``out`` for this run, its writer lock held by ``held``: created, or resumed and
    verified (or repaired, with ``repair``: the chunks recomputed are returned)."""
    existed = Path(out).exists()
    if existed:
        held.enter_context(writer_lock(out))
    repo = Repository.resume(out, run.config, run.n_trials, run.seed, run.robot, run.chunk)
    if not existed:
        held.enter_context(writer_lock(out))
        return repo, []
    repaired = repo.repair() if repair else []
    damage = [] if repair else repo.verify(progress=progress).problems
    if damage:
        raise StoreDamageError(f"{out} is damaged: {damage[0]}"
                               + (f" (and {len(damage) - 1} more; afford verify lists them)" if len(damage) > 1
                                  else "")
                               + "; rerun with --repair to compute the damaged chunks again")
    return repo, repaired


def _dispatch(pool: Executor, run: _Run, todo: list[int], repo: Repository | None, window: int,
              bar_of: Callable[[], Any], on_result: Callable[[TrialResult], None] | None) -> int:
    """Runs the trials of the chunks ``todo`` on the pool, writing each chunk to the store once all
    its trials are back; returns how many ran. Tasks are submitted a window at a time, in chunk
    order, so that memory stays bounded by the window (results wait only for the rest of their
    chunk), whatever the trial count. The progress bar (``bar_of()``) starts once the workers do."""
    crash = os.environ.get(CRASH_HOOK)
    crash_chunk, crash_array = (int(crash.split(":")[0]), crash.split(":")[1]) if crash else (-1, None)
    tasks = ((c, i) for c in todo for i in run.rows(c))
    pending: dict[int, list[TrialResult]] = {}
    futures: dict[Future[TrialResult], int] = {}
    ran = 0

    def submit() -> None:
        for c, i in tasks:
            futures[pool.submit(run_trial, i, run.seed, run.config, run.robot)] = c
            if len(futures) >= window:
                return

    submit()
    bar = bar_of()  # after the workers exist
    try:
        while futures:
            done, _ = wait(futures, return_when=FIRST_COMPLETED)
            for fut in done:
                c = futures.pop(fut)
                result = fut.result()
                ran += 1
                if on_result is not None:
                    on_result(result)
                if repo is not None:
                    pending.setdefault(c, []).append(result)
                    if len(pending[c]) == len(run.rows(c)):
                        repo.write_chunk(c, pending.pop(c), crash_array if c == crash_chunk else None)
                if bar is not None:
                    bar.update(1)
            submit()
    finally:
        if bar is not None:
            bar.close()
    return ran


def summarise(repo: Repository, summary: RunSummary) -> None:
    """Success rate per behaviour over the committed trials and, for one-object runs, the
    move-forward success per category (Table 6.3)."""
    idx = repo.committed()
    if idx.size == 0:
        return
    success = repo.read("success", idx)
    for k, name in enumerate(repo.behaviour_names):
        summary.success_rate[name] = float(np.mean(success[:, k]))
    if repo.attrs["trial_config"]["environment"]["n_objects"] == 1 and "move-forward" in repo.behaviour_names:
        cats = repo.read("categories", idx)
        forward = repo.behaviour_index("move-forward")
        for cat in sorted(set(cats.tolist())):
            mask = np.asarray(cats == cat)
            summary.by_category[cat] = {"move_forward_success": float(np.mean(success[mask, forward])),
                                        "trials": int(mask.sum())}




def format_summary(s: RunSummary) -> str:
    lines = [f"repaired: {p}" for p in s.repaired]
    lines += [f"{s.trials} trials in {s.path or '(not stored)'}: {s.ran} run now in {s.wall_s:.1f} s"
             + (f" ({s.ran / s.wall_s:.1f} trials/s on {s.workers or '?'} workers)" if s.ran and s.wall_s > 0 else "")
             + (f", {s.skipped} already committed" if s.skipped else "")]
    if s.success_rate:
        lines.append(f"{'behaviour':20s} {'success':>8s}")
        for b in table_5_1():
            if b.name in s.success_rate:
                lines.append(f"{b.name:20s} {s.success_rate[b.name]:8.1%}")
    if s.by_category:
        lines.append("move-forward success per category, beside the thesis's Table 6.3:")
        lines.append(f"{'category':20s} {'afford':>8s} {'thesis':>8s} {'trials':>7s}")
        for cat, row in s.by_category.items():
            thesis = TABLE_6_3.get(cat)
            lines.append(f"{cat:20s} {row['move_forward_success']:8.0%} "
                         f"{(f'{thesis:.0%}' if thesis is not None else '-'):>8s} {row['trials']:7d}")
    return "\n".join(lines)
