"""ReliefF as a scikit-learn feature selector, over the core's multithreaded kernel.

The weights are those of the thesis's Algorithm 2 (Kononenko's ReliefF for two classes): for m
sampled instances, the k nearest hits and k nearest misses under the Manhattan distance of
range-normalised features, and each feature's weight rises with its difference to the misses and
falls with its difference to the hits. With more classes, the misses of each other class C count
with weight P(C) / (1 - P(class)), as in Kononenko (1994); skrebate weighs them by their share of
the neighbour set instead, so the two agree exactly on two classes only. Parameter names follow skrebate's ``ReliefF``
(``n_neighbors``, ``n_features_to_select``, ``n_jobs``); ``tau`` is the thesis's threshold (as
in AffordanceClassifier; skrebate has none) and ``n_samples`` its m.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
from sklearn.base import BaseEstimator
from sklearn.feature_selection import SelectorMixin
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, validate_data

from afford._core import ReliefFProgress, ReliefFStream, relieff_weights, relieff_weights_subsets


def check_n_neighbors(k: Any) -> None:
    """Raises ValueError unless ReliefF's k is a positive int."""
    if not isinstance(k, (int, np.integer)) or k < 1:
        raise ValueError(f"n_neighbors must be a positive int, got {k!r}")


def checked_features(estimator: BaseEstimator, X: Any, y: Any = "no_validation", *, reset: bool = True,
                     **options: Any) -> Any:
    """X (with y, unless "no_validation") as afford's estimators take them, through scikit-learn's
    ``validate_data``: finite features, float64 or float32 (the store's float32 is not copied), and
    at least two trials to fit on (``reset``: fitting; otherwise X must have the fitted width)."""
    if reset:
        options.setdefault("ensure_min_samples", 2)
    return validate_data(estimator, X, y, dtype=[np.float64, np.float32], reset=reset, **options)


def _threads(n_jobs: int | None) -> int:
    jobs = n_jobs if n_jobs is not None else 1
    return (os.cpu_count() or 1) if jobs < 0 else max(1, int(jobs))


def _labelings(X: Any, Y: Any) -> tuple[npt.NDArray[Any], npt.NDArray[np.uint8]]:
    """X as a contiguous float array and Y (L, n_samples) as class codes 0 .. C-1 per labeling."""
    X = np.asarray(X)
    Y = np.asarray(Y)
    if X.ndim != 2:
        raise ValueError(f"X must be 2-D (n_samples, n_features), got shape {X.shape}")
    if Y.ndim != 2 or Y.shape[1] != X.shape[0]:
        raise ValueError(f"Y must be (n_labelings, n_samples) = (L, {X.shape[0]}), got shape {Y.shape}")
    if X.dtype not in (np.float32, np.float64):
        X = X.astype(np.float64)
    codes = np.empty(Y.shape, dtype=np.uint8)
    for row, labels in enumerate(Y):
        classes, codes[row] = np.unique(labels, return_inverse=True)
        if not 2 <= len(classes) <= 255:
            raise ValueError(f"labeling {row} holds {len(classes)} classes: ReliefF takes 2 to 255")
    return np.ascontiguousarray(X), codes


def relieff_many(X: Any, Y: Any, n_neighbors: int = 10, n_jobs: int = 1) -> npt.NDArray[np.float64]:
    """ReliefF weights of X's features for each of several labelings of its rows at once (e.g.
    every behaviour's outcomes on the same trials): Y of shape (L, n_samples), weights (L,
    n_features). Row l equals ``ReliefF(n_neighbors).fit(X, Y[l]).feature_importances_`` bit for
    bit; the pairwise distances, which do not depend on the labels, are computed once.

    Raises
    ------
    ValueError
        For X not 2-D, Y not (L, n_samples), NaN or infinite features, or a labeling with one class.
    """
    X, codes = _labelings(X, Y)
    return np.asarray(relieff_weights(X, codes, int(n_neighbors), -1, 0, _threads(n_jobs)), dtype=np.float64)


def relieff_folds(X: Any, Y: Any, subsets: Sequence[npt.ArrayLike], n_neighbors: int = 10,
                  n_samples: int | None = None, random_state: int = 0, n_jobs: int = 1,
                  progress: ReliefFProgress | None = None
                  ) -> tuple[npt.NDArray[np.float64], list[npt.NDArray[np.float64]]]:
    """ReliefF weights of several labelings Y (L, n_samples) on all of X's rows and on each subset
    of them (e.g. the training parts of cross-validation folds), from one pass of distances:
    (weights on all rows (L, n_features), [weights on each subset (L, n_features)]).

    The weights on all rows equal :func:`relieff_many`'s (``ReliefF(n_samples=...)``'s, with
    sampling) bit for bit. A subset's equal ``relieff_many(X[subset], Y[:, subset])`` to rounding:
    its distances are those of all rows, corrected for the features whose range is narrower on
    the subset, so no copy of X[subset] is made. With ``n_samples`` = m < n, m rows are sampled
    (Algorithm 2's m; only their distances are computed) and each subset samples those it holds.
    ``progress`` (a ``ReliefFProgress``) counts the work done, for another thread to read.

    Raises
    ------
    ValueError
        As relieff_many; or for a subset that is not ascending row indices, or on which a labeling
        has one class.
    """
    X, codes = _labelings(X, Y)
    sets = [np.asarray(s, dtype=np.int64) for s in subsets]
    for k, s in enumerate(sets):
        if s.ndim != 1 or s.size < 2 or s.min() < 0 or s.max() >= X.shape[0] or np.any(np.diff(s) <= 0):
            raise ValueError(f"subset {k} must be ascending row indices of X in [0, {X.shape[0]}) without repeats, "
                             "at least 2 of them")
    m = -1 if n_samples is None else int(n_samples)
    args = (X, codes, [s.tolist() for s in sets], int(n_neighbors), m, int(random_state), _threads(n_jobs))
    W = np.asarray(relieff_weights_subsets(*args) if progress is None else relieff_weights_subsets(*args, progress),
                   dtype=np.float64)
    return W[0], list(W[1:])


def relieff_folds_shown(X: npt.NDArray[Any], Y: npt.NDArray[Any], subsets: list[npt.NDArray[np.intp]], cfg: Any,
                        progress: bool, desc: str) -> tuple[npt.NDArray[np.float64], list[npt.NDArray[np.float64]]]:
    """relieff_folds with the settings of ``cfg`` (a SearchConfig), with a bar (share of the work
    done, and the time left) fed by the kernel's own counter from another thread while it runs."""
    if not progress:
        return relieff_folds(X, Y, subsets, cfg.n_neighbors, cfg.n_samples, cfg.seed, cfg.n_jobs)
    import threading

    from tqdm.auto import tqdm

    counter = ReliefFProgress()
    stop = threading.Event()
    bar = tqdm(total=1000, desc=desc, leave=False,
               bar_format="{desc}: {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}]")

    def poll() -> None:
        while not stop.wait(0.25):
            if counter.total:
                bar.n = min(1000, int(1000 * counter.done / counter.total))
                bar.refresh()

    watcher = threading.Thread(target=poll, daemon=True)
    watcher.start()
    try:
        return relieff_folds(X, Y, subsets, cfg.n_neighbors, cfg.n_samples, cfg.seed, cfg.n_jobs,
                             progress=counter)
    finally:
        stop.set()
        watcher.join()
        bar.close()


#: What relieff_stream reads: a callable that yields the instances' features chunk by chunk, in
#: instance order, as (index of the chunk's first instance, float32 array (rows, d)); called once a pass.
Chunks = Callable[[], Iterable[tuple[int, npt.NDArray[np.float32]]]]


def relieff_stream(chunks: Chunks, shape: tuple[int, int], Y: Any, n_neighbors: int = 10,
                   n_samples: int | None = 2000, random_state: int = 0, n_jobs: int = 1,
                   progress: Callable[[int], object] | None = None) -> npt.NDArray[np.float64]:
    """ReliefF weights (L, d) of several labelings Y (L, n) of n instances of d features (``shape``
    (n, d)) too many to hold at once (a store of tens of thousands of trials), read three times in
    chunks (``chunks``): Algorithm 2's
    m = ``n_samples`` sampled instances, their k nearest hits and misses among all n. Equal, to
    rounding, to :func:`relieff_many` with the same m on the instances held at once (the same
    instances sampled and the same neighbours found); memory m x d plus a chunk. ``progress(rows)``,
    if given, is called after each chunk of each pass (3 n rows in all).

    Raises
    ------
    ValueError
        As relieff_many; for chunks out of order, of the wrong width or not float32, or not covering
        the n instances, naming the instance expected.
    """
    n, d = shape
    Y = np.asarray(Y)
    if Y.ndim != 2 or Y.shape[1] != n:
        raise ValueError(f"Y must be (n_labelings, n_samples) = (L, {n}), got shape {Y.shape}")
    _, codes = _labelings(np.zeros((n, 1)), Y)
    m = -1 if n_samples is None or n_samples >= n else int(n_samples)
    stream = ReliefFStream(int(n), int(d), codes, int(n_neighbors), m, int(random_state), _threads(n_jobs))
    for done, add in enumerate((stream.add_ranges, stream.add_neighbours, stream.add_differences), start=2):
        for first, X in chunks():
            add(np.ascontiguousarray(X), int(first))
            if progress is not None:
                progress(len(X))
        if stream.pass_ != done:
            raise ValueError(f"the chunks of a pass ended at instance {stream.next_instance} of {n}: every pass must "
                             "read every instance")
    return np.asarray(stream.weights(), dtype=np.float64)


class ReliefF(SelectorMixin, BaseEstimator):  # type: ignore[misc]
    """Selects features by their ReliefF weight.

    Parameters
    ----------
    n_neighbors : int, default 10
        k, the nearest hits and nearest misses of each sampled instance.
    n_features_to_select : int, default 10
        How many of the highest-weighted features to keep, when ``tau`` is None.
    tau : float or None, default None
        The thesis's threshold: keep every feature whose weight is at least tau (instead of a
        count), as AffordanceClassifier's ``tau`` does.
    n_samples : int or None, default None
        m, the instances sampled (None: every instance once).
    n_jobs : int, default 1
        Threads of the kernel (-1: every core); the weights do not depend on it.
    random_state : int, default 0
        Which m instances are sampled when m < n.
    threshold : deprecated
        ``tau``'s name in afford 0.2; it goes in the next release.

    Attributes
    ----------
    feature_importances_ : ndarray of shape (n_features,)
        The ReliefF weights (0 for a feature constant over the training data).
    top_features_ : ndarray of shape (n_features,)
        Feature indices by decreasing weight.
    classes_ : ndarray of shape (n_classes,)
        The labels, sorted.

    Examples
    --------
    >>> import numpy as np
    >>> from afford.learning import ReliefF
    >>> X = np.random.default_rng(0).random((100, 8))
    >>> y = X[:, 2] > 0.5                              # only feature 2 tells the classes apart
    >>> relief = ReliefF(n_neighbors=5, n_features_to_select=1).fit(X, y)
    >>> int(relief.top_features_[0]), relief.transform(X).shape
    (2, (100, 1))
    """

    def __init__(self, n_neighbors: int = 10, n_features_to_select: int = 10, tau: float | None = None,
                 n_samples: int | None = None, n_jobs: int = 1, random_state: int = 0,
                 threshold: float | None | str = "deprecated") -> None:
        self.n_neighbors = n_neighbors
        self.n_features_to_select = n_features_to_select
        self.tau = tau
        self.threshold = threshold
        self.n_samples = n_samples
        self.n_jobs = n_jobs
        self.random_state = random_state

    def fit(self, X: Any, y: Any) -> ReliefF:
        """Computes the weights.

        Raises
        ------
        ValueError
            For NaN or infinite features, fewer than 2 or more than 255 classes, or bad parameters.
        """
        check_n_neighbors(self.n_neighbors)
        X, y = checked_features(self, X, y)
        check_classification_targets(y)
        self.classes_, codes = np.unique(y, return_inverse=True)
        if len(self.classes_) < 2:
            raise ValueError("ReliefF needs at least 2 classes in y, got 1 class")
        if len(self.classes_) > 255:
            raise ValueError(f"ReliefF takes at most 255 classes, got {len(self.classes_)}")
        threads = _threads(self.n_jobs)
        m = -1 if self.n_samples is None else int(self.n_samples)
        self.feature_importances_ = np.asarray(
            relieff_weights(np.ascontiguousarray(X), np.ascontiguousarray(codes, dtype=np.uint8), int(self.n_neighbors),
                            m, int(self.random_state), threads), dtype=np.float64)
        self.top_features_ = np.argsort(-self.feature_importances_, kind="stable")
        return self

    def _get_support_mask(self) -> npt.NDArray[np.bool_]:
        check_is_fitted(self, "feature_importances_")
        w = self.feature_importances_
        tau: Any = self.tau
        if not (isinstance(self.threshold, str) and self.threshold == "deprecated"):
            import warnings

            warnings.warn("ReliefF(threshold=...) is ReliefF(tau=...) now, as AffordanceClassifier names it; the old "
                          "name goes in the next release", DeprecationWarning, stacklevel=2)
            tau = self.threshold if tau is None else tau
        if tau is not None:
            return np.asarray(w >= tau)
        n = int(self.n_features_to_select)
        if n < 1:
            raise ValueError(f"n_features_to_select must be >= 1, got {n}")
        mask = np.zeros(w.shape[0], dtype=bool)
        mask[self.top_features_[:n]] = True
        return mask

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.target_tags.required = True
        return tags
