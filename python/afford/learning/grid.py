"""What the search of afford.learning.search tries and how it scores one candidate: its settings
(SearchConfig), the default C values, penalties and kernel, the RBF kernel's grid, the candidates
of tau, C and penalty, and the scores of one fold's SVM fits (linear and RBF) on the columns a
candidate keeps."""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from afford.learning.relieff import check_n_neighbors
from afford.learning.svm import (
    KERNELS,
    MAX_SHARE,
    NEWTON_MAX_FEATURES,
    SELECTION_TOL,
    check_C,
    check_svm_grid,
    linear_svm,
    squared_distances,
    squared_hinge_svm,
    standardisation,
)

if TYPE_CHECKING:
    from afford.learning.symmetry import Mirror

#: The SVM's C values the search tries by default, strongest regularisation first (ties go to it):
#: C = 1 on standardised features over-fits the sharp turns (100% training accuracy).
DEFAULT_CS = (0.003, 0.01, 0.03, 0.1)


DEFAULT_PENALTIES = ("l2",)


#: The cross-validation that chooses tau, C and the penalty scores them on at most this many of the
#: training trials (the first ones; trials are independent draws). Its cost grows faster than the
#: trials (the SVM fits), while ReliefF's weights and the final SVM, which use every trial, are
#: where more trials pay (bench learn: 8,000 trials with mirror images, this against all of them).
SEARCH_TRIALS = 4000


#: The kernel `afford learn`, the shipped model and the reproduction use: the one of KERNELS that
#: won on held-out trials (bench/results/kernels.json, afford bench kernels).
DEFAULT_KERNEL = "rbf"


@dataclass(frozen=True)
class RBFGrid:
    """The candidates of the RBF-kernel SVM: C, gamma and tau scored together on the search's folds.

    The RBF kernel ``exp(-gamma * |z - z'|**2)`` acts on the standardised relevant features z, so gamma
    is given in units of 1 / n_relevant (``gammas`` 1 is scikit-learn's gamma="scale" there). Its
    taus are the linear search's best tau and ``neighbours`` on each side of it in the tau grid:
    the linear SVMs score the whole grid cheaply first, and the kernel's fits, each of which costs
    more than a linear one, go where the relevant features are best.
    """

    # Scored on the training folds of the seed-7001 store (C 1-16, gamma 0.5-4 per 1/n): C = 1
    # trailed everywhere, C above 4 and gamma 4 gained nothing.
    Cs: tuple[float, ...] = (2.0, 4.0)
    gammas: tuple[float, ...] = (1.0, 2.0)
    neighbours: int = 1

    def __post_init__(self) -> None:
        if not self.Cs or not self.gammas:
            raise ValueError("an RBF grid needs at least one C and one gamma")
        for C in self.Cs:
            check_C(C)
        for g in self.gammas:
            if not (isinstance(g, (int, float)) and not isinstance(g, bool) and np.isfinite(g) and 0 < g <= 1e6):
                raise ValueError(f"an RBF grid's gamma values must be positive finite numbers up to 1e6, got {g!r}")
        if not isinstance(self.neighbours, int) or isinstance(self.neighbours, bool) or self.neighbours < 0:
            raise ValueError(f"neighbours must be a non-negative int, got {self.neighbours!r}")

    def candidates(self, taus: npt.NDArray[np.float64]) -> list[dict[str, Any]]:
        """The kernel's candidates over these taus, in ParameterGrid's order of {"C", "gamma_scale",
        "tau"} (C slowest): the first best is GridSearchCV's."""
        return [{"kernel": "rbf", "C": float(C), "gamma_scale": float(g), "tau": float(t)}
                for C, g, t in itertools.product(self.Cs, self.gammas, taus)]


#: The RBF search's default candidates.
DEFAULT_RBF = RBFGrid()


@dataclass(frozen=True, eq=False)
class SearchConfig:
    """How the search chooses each behaviour's classifier (learn_behaviours, AffordanceLearner):
    the settings of one learning, checked when made.

    Parameters
    ----------
    n_neighbors
        ReliefF's k.
    taus
        The thresholds tried (None: default_taus of each behaviour's weights on all the trials, up
        to max_share of the features).
    cv
        The folds of the cross-validation.
    Cs, penalties
        The linear SVM's C values and penalties tried.
    n_samples
        Algorithm 2's m, the trials ReliefF samples (None: all of them, each once); each fold
        samples those it holds.
    max_share
        The largest share of the features tau may keep (default the thesis's 1.1%; None: the
        top 10% of the positively weighted ones).
    search_trials
        The cross-validation runs on the first search_trials trials (None: all of them); ReliefF's
        weights on all trials and the final SVM use every one.
    kernel
        "linear" (the thesis's SVM) or "rbf": after the linear search, the RBF-kernel SVM's
        candidates ``rbf`` (C, gamma and the taus around the linear best) are scored on the same
        folds, and the best of them is the behaviour's model.
    rbf
        The RBF kernel's candidates.
    mirror
        Learn from each trial's mirror image too (afford.learning.symmetry), or None.
    n_jobs
        ReliefF's threads and the SVM fits' processes (-1: every core).
    seed
        Seeds the folds, ReliefF's sampling and the SVMs.
    """

    n_neighbors: int = 10
    taus: npt.ArrayLike | None = None
    cv: int = 5
    Cs: Sequence[float] = DEFAULT_CS
    penalties: Sequence[str] = DEFAULT_PENALTIES
    n_samples: int | None = None
    max_share: float | None = MAX_SHARE
    search_trials: int | None = SEARCH_TRIALS
    kernel: str = "linear"
    rbf: RBFGrid = DEFAULT_RBF
    mirror: Mirror | None = None
    n_jobs: int = 1
    seed: int = 0

    def __post_init__(self) -> None:
        check_n_neighbors(self.n_neighbors)
        if not isinstance(self.cv, int) or isinstance(self.cv, bool) or self.cv < 2:
            raise ValueError(f"cv must be an int >= 2, got {self.cv!r}")
        check_svm_grid(self.Cs, self.penalties)
        if self.kernel not in KERNELS:
            raise ValueError(f"kernel must be one of {', '.join(KERNELS)}, got {self.kernel!r}")
        if not isinstance(self.rbf, RBFGrid):
            raise ValueError(f"rbf must be an RBFGrid, got {type(self.rbf).__name__}")


def candidates(taus: npt.ArrayLike, Cs: Sequence[float], penalties: Sequence[str]) -> list[dict[str, Any]]:
    """The hyper-parameters scored, in the order of scikit-learn's ParameterGrid over {"C": Cs,
    "penalty": penalties, "tau": taus} (so that the first best is GridSearchCV's best_params_):
    C slowest, then the penalty, then tau, as given (descending: the fewest features first)."""
    return [{"C": float(C), "penalty": str(p), "tau": float(t)}
            for C, p, t in itertools.product(Cs, penalties, np.asarray(taus, dtype=np.float64))]


def fold_scores(A: npt.NDArray[Any], y: npt.NDArray[np.bool_], train: npt.NDArray[np.intp],
                test: npt.NDArray[np.intp], keeps: list[npt.NDArray[np.intp]], grid: list[dict[str, Any]],
                keep_of: list[int], seed: int) -> tuple[list[float], npt.NDArray[np.float64]]:
    """One fold: the held-out accuracy and decisions of the SVM of every candidate, trained on the
    fold's training part; candidate k keeps the columns keeps[keep_of[k]] of A.

    The L2 candidates are solved to their optimum (svm.squared_hinge_svm, what liblinear solves
    for linear_svm): the columns standardised once on the training part and their Gram matrix
    computed once, each feature set's C values in ascending order, each fit starting from the
    last's weights. L1 candidates, and feature sets beyond NEWTON_MAX_FEATURES, are liblinear's
    (linear_svm at SELECTION_TOL)."""
    decisions = np.empty((len(grid), test.size))
    newton = {k for k, c in enumerate(grid) if c["penalty"] == "l2" and keeps[keep_of[k]].size < NEWTON_MAX_FEATURES}
    if newton:
        cols = np.unique(np.concatenate([keeps[keep_of[k]] for k in newton]))
        Z = np.asarray(A[np.ix_(train, cols)], dtype=np.float64)
        mean, scale = standardisation(Z)
        Ztr = np.hstack([(Z - mean) / scale, np.ones((train.size, 1))])  # the bias: a column of ones
        Zte = np.hstack([(np.asarray(A[np.ix_(test, cols)], dtype=np.float64) - mean) / scale,
                         np.ones((test.size, 1))])
        G, signs = Ztr.T @ Ztr, np.where(y[train], 1.0, -1.0)
        last: dict[float, tuple[npt.NDArray[np.intp], npt.NDArray[np.float64]]] = {}  # by C: (columns, w)
        for j in sorted({keep_of[k] for k in newton}, key=lambda j: keeps[j].size):
            at = np.append(np.searchsorted(cols, keeps[j]), cols.size)
            Zj, Gj, Tj, w = np.ascontiguousarray(Ztr[:, at]), G[np.ix_(at, at)], Zte[:, at], None
            for k in sorted((k for k in newton if keep_of[k] == j), key=lambda k: grid[k]["C"]):
                C = grid[k]["C"]
                if C in last and np.isin(last[C][0], at).all():  # this C's last solution on fewer features
                    w = np.zeros(at.size)
                    w[np.searchsorted(at[:-1], last[C][0][:-1])], w[-1] = last[C][1][:-1], last[C][1][-1]
                w = squared_hinge_svm(Zj, signs, C, w, Gj)
                last[C] = (at, w)
                decisions[k] = Tj @ w
    for k, c in enumerate(grid):
        if k not in newton:
            keep = keeps[keep_of[k]]
            model = linear_svm(c["C"], c["penalty"], SELECTION_TOL, seed).fit(A[np.ix_(train, keep)], y[train])
            decisions[k] = model.decision_function(A[np.ix_(test, keep)])
    return [float(np.mean((d > 0) == y[test])) for d in decisions], decisions


def final_fit(A: npt.NDArray[Any], y: npt.NDArray[np.bool_], C: float, penalty: str, seed: int) -> Any:
    return linear_svm(C, penalty, seed=seed).fit(A, y)


def kernel_fold_scores(A: npt.NDArray[Any], y: npt.NDArray[np.bool_], train: npt.NDArray[np.intp],
                        test: npt.NDArray[np.intp], keeps: list[npt.NDArray[np.intp]], grid: list[dict[str, Any]],
                        keep_of: list[int]) -> tuple[list[float], npt.NDArray[np.float64]]:
    """One fold of the RBF search: the held-out accuracy and decisions of the kernel SVM of every
    candidate, trained on the fold's training part. Each feature set's squared distances are
    computed once (standardised on the training part) and serve every gamma, and each gamma's kernel
    every C.

    The (train x train) matrices are written into buffers made once per fold: a fresh array of
    that size (80 MB at 3,200 rows) costs more in page faults than the exponentials it holds."""
    from sklearn.svm import SVC

    scores, decisions = [0.0] * len(grid), np.empty((len(grid), test.size))
    D_tr, K_tr = np.empty((train.size, train.size)), np.empty((train.size, train.size))
    D_te, K_te = np.empty((test.size, train.size)), np.empty((test.size, train.size))
    previous = np.zeros(0, dtype=np.intp)  # the columns D_tr and D_te hold the distances over
    for j in sorted(set(keep_of), key=lambda j: keeps[j].size):
        keep = keeps[j]
        # The feature sets of a fold are nested (ReliefF's weights above each tau): the distances
        # over the last set, plus those over the columns this one adds (standardised per column).
        nested = previous.size > 0 and np.isin(previous, keep).all()
        new = np.setdiff1d(keep, previous) if nested else keep
        if new.size:  # (a set the same as the last needs nothing more)
            Z = np.asarray(A[:, new], dtype=np.float64)
            mean, scale = standardisation(Z[train])
            Ztr, Zte = (Z[train] - mean) / scale, (Z[test] - mean) / scale
            for D, K, rows in ((D_tr, K_tr, Ztr), (D_te, K_te, Zte)):
                if nested:
                    D += squared_distances(rows, Ztr, out=K)
                else:
                    squared_distances(rows, Ztr, out=D)
        previous = keep
        mine = [k for k in range(len(grid)) if keep_of[k] == j]
        for scale in sorted({grid[k]["gamma_scale"] for k in mine}):  # each gamma's kernel once, for every C
            gamma = scale / keep.size
            for D, K in ((D_tr, K_tr), (D_te, K_te)):
                np.multiply(D, -gamma, out=K)
                np.exp(K, out=K)
            for k in (k for k in mine if grid[k]["gamma_scale"] == scale):
                model = SVC(C=grid[k]["C"], kernel="precomputed", tol=SELECTION_TOL).fit(K_tr, y[train])
                decisions[k] = model.decision_function(K_te)
                scores[k] = float(np.mean((decisions[k] > 0) == y[test]))
    return scores, decisions
