"""Training trials too many to hold in memory (a store of 50,000 trials holds about 7 GB of
features): :class:`StoredFeatures` stands in for their (n, 35,100) feature matrix where the search
needs it, reading the store chunk by chunk. It holds the first ``head`` trials whole (the search
scores its candidates on them, afford.learning.grid.SEARCH_TRIALS), computes ReliefF's weights on
all of them by streaming (relieff_stream: Algorithm 2's m sampled trials, their neighbours among
all), and reads only the columns the final fits ask for, several at a time."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from afford.learning.grid import SEARCH_TRIALS
from afford.learning.relieff import relieff_stream

#: ReliefF's m when learning from a store streamed: the bench (afford bench relieff-sampling) found
#: that 2,000 sampled trials with their neighbours among 8,000 keep 95.7% of the full computation's
#: top 1.1% of the features, 4,000 keep 97.8%.
STREAM_SAMPLES = 2000

#: afford.learning.runner.learn_repository leaves the training trials' features in the store (StoredFeatures) when they
#: would take more than this (4 GB: some 28,000 trials), so that 50,000 trials learn in 8 GB.
STREAM_ABOVE_BYTES = 4 * 10**9

#: The goals of learning from 50,000 trials on two cores (48,000 trained on): minutes and memory.
STREAM_GOALS = {"n_train": 48_000, "seconds": 20 * 60.0, "peak_rss_mb": 8 * 1024.0}

#: Trials read together (rows of features, float32: 1,000 trials are 140 MB).
READ_ROWS = 1000


class StoredFeatures:
    """The features of some trials of a store (ascending indices), read when asked for.

    Parameters
    ----------
    repo
        The exploration Repository.
    trials
        The trials, ascending store indices; their order is the rows' order.
    head
        How many of the first trials to hold whole (the search's scored trials).

    Only what learning asks of the matrix works: ``shape``, ``X[rows]`` for rows among the held
    ones (``head``), ``X[:, columns]`` (read from the store, the columns kept for later asks) and
    :meth:`relieff`. Anything else (``np.asarray(X)``) raises TypeError.
    """

    ndim = 2
    dtype = np.dtype(np.float32)

    def __init__(self, repo: Any, trials: npt.ArrayLike, head: int) -> None:
        self.repo = repo
        self.trials = np.asarray(trials, dtype=np.int64)
        if self.trials.ndim != 1 or np.any(np.diff(self.trials) <= 0):
            raise ValueError("StoredFeatures needs ascending trial indices without repeats")
        self.head_rows = int(min(head, self.trials.size))
        self.head = np.asarray(repo.read("features", self.trials[:self.head_rows]), dtype=np.float32)
        self.shape = (int(self.trials.size), int(self.head.shape[1]))
        self._columns: dict[int, npt.NDArray[np.float32]] = {}
        self._weights: dict[tuple[bytes, int, int | None, int], npt.NDArray[np.float64]] = {}  # by labeling
        self.passes = 0  # reads of every trial so far

    def __array__(self, *args: Any, **kwargs: Any) -> Any:
        raise TypeError(f"the features of {self.shape[0]} trials are left in {self.repo.path} (about "
                        f"{self.shape[0] * self.shape[1] * 4 / 1e9:.1f} GB): read columns (X[:, columns]) or the "
                        f"first {self.head_rows} trials (X[rows])")

    def chunks(self) -> Any:
        """The trials' features, READ_ROWS at a time: (first row, float32 array)."""
        self.passes += 1
        for a in range(0, self.shape[0], READ_ROWS):
            yield a, np.asarray(self.repo.read("features", self.trials[a:a + READ_ROWS]), dtype=np.float32)

    def prefetch(self, columns: npt.ArrayLike) -> None:
        """Reads the given columns of every trial in one pass, for the asks to come."""
        want = np.setdiff1d(np.unique(np.asarray(columns, dtype=np.int64)), np.fromiter(self._columns, np.int64))
        if not want.size:
            return
        out = np.empty((want.size, self.shape[0]), dtype=np.float32)
        for a, X in self.chunks():
            out[:, a:a + len(X)] = X[:, want].T
        self._columns.update(zip(want.tolist(), out, strict=True))

    def __getitem__(self, key: Any) -> npt.NDArray[np.float32]:
        if isinstance(key, tuple) and len(key) == 2 and isinstance(key[0], slice) and key[0] == slice(None):
            columns = np.asarray(key[1], dtype=np.int64).reshape(-1)
            self.prefetch(columns)
            return np.stack([self._columns[int(c)] for c in columns], axis=1) if columns.size else \
                np.zeros((self.shape[0], 0), dtype=np.float32)
        rows = np.arange(self.shape[0])[key]
        if np.ndim(rows) == 0 or (np.size(rows) and int(np.max(rows)) >= self.head_rows):
            raise IndexError(f"only the first {self.head_rows} of the {self.shape[0]} trials are held; read columns "
                             "of all of them with X[:, columns]")
        return np.asarray(self.head[rows])

    def relieff(self, Y: npt.ArrayLike, n_neighbors: int, n_samples: int | None, seed: int, n_jobs: int,
                progress: bool = False, desc: str = "ReliefF") -> npt.NDArray[np.float64]:
        """ReliefF's weights (L, d) of labelings Y (L, n, booleans) of every trial, streamed
        (relieff_stream) with m = ``n_samples`` (None: STREAM_SAMPLES) sampled trials; a
        non-finite feature is named by its store trial. The weights are kept by labeling: asked
        again for labelings computed before (e.g. success and clean outcomes streamed together),
        with the same settings, they are not computed again."""
        from tqdm.auto import tqdm

        m = STREAM_SAMPLES if n_samples is None else n_samples
        Y = np.asarray(Y, dtype=bool)
        keys = [(np.packbits(y).tobytes(), int(n_neighbors), m, int(seed)) for y in Y]
        if all(k in self._weights for k in keys):  # computed together with these labelings before
            return np.stack([self._weights[k] for k in keys])
        with tqdm(total=3 * self.shape[0], desc=desc, unit="trial", disable=not progress, leave=False) as bar:
            try:
                W = relieff_stream(self.chunks, self.shape, Y, n_neighbors, m, seed, n_jobs,
                                   progress=bar.update)
            except ValueError as e:
                message = str(e)
                if " of instance " in message:  # name the store's trial, not the row
                    head, _, tail = message.partition(" of instance ")
                    row, _, rest = tail.partition(" ")
                    message = f"{head} of trial {int(self.trials[int(row)])} in {self.repo.path} {rest}"
                raise ValueError(message) from None
        self._weights.update(zip(keys, W, strict=True))
        return W


def held_rows(config: Any) -> int:
    """How many of the training trials a streamed learning holds whole: those the search scores."""
    return int(config.search_trials) if config.search_trials is not None else SEARCH_TRIALS


def streamed(stream: bool | None, nbytes: int, checks: dict[str, Any], config: Any) -> bool:
    """Whether the training trials' features (``nbytes``) are left in the store (``stream``; None:
    when they would take more than STREAM_ABOVE_BYTES), checked against what a streamed learning
    can do."""
    if stream is None:
        stream = nbytes > STREAM_ABOVE_BYTES
    if stream:
        if config.search_trials is None:
            raise ValueError("a streamed learning scores its candidates on the first search_trials training trials, "
                             "which must be a number (not None: every trial)")
        if checks["curve"]:
            raise ValueError(f"the learning curve learns again on the first trials, and a streamed learning holds only "
                             f"the first {held_rows(config)}: use afford bench learn --sizes for the curve")
    return bool(stream)


def stream_weights(repo: Any, X: StoredFeatures, ys: dict[str, npt.NDArray[np.bool_]], names: Sequence[str],
                   config: Any, progress: bool) -> None:
    """ReliefF's weights of every outcome the searches will ask of the streamed trials (success and
    clean of each behaviour read, those with both values), in one stream: StoredFeatures keeps them."""
    blocking = repo.read("blocking_contact", X.trials)
    Y = [ys[n] for n in names] + [~blocking[:, repo.behaviour_index(n)] for n in names]
    Y = [y for y in Y if 0 < y.sum() < y.size]
    X.relieff(np.stack(Y), config.n_neighbors, config.n_samples, config.seed, config.n_jobs, progress,
              f"ReliefF: {X.shape[0]} trials streamed, {len(Y)} outcomes")
