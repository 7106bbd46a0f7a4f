"""Generalisation over object categories (thesis 6.3, Table 6.4): on the simple environment (one
object ahead), 16 models for move-forward, one per subset of the four categories they are trained
on, each tested on every category alone.

Each category's trials are split once, at random, into a training half and a test half, so no
trial is ever both (the thesis: "same sample is not allowed to be placed in both sets"). A
training set whose trials all succeeded or all failed (one class; the empty set has none) cannot
train an SVM: its model answers that one outcome everywhere, and the empty set's answers "not
afforded", the cautious default that the thesis's case 1 row shows.
"""

from __future__ import annotations

from itertools import combinations
from typing import Any

import numpy as np
import numpy.typing as npt

from afford import thesis
from afford._moved import moved
from afford.exploration import CATEGORIES, Repository
from afford.learning import learn_behaviour


def training_cases() -> list[tuple[str, ...]]:
    """The 16 subsets of the four categories in Table 6.4's order: by size, then in CATEGORIES' order."""
    return [c for k in range(len(CATEGORIES) + 1) for c in combinations(CATEGORIES, k)]


def category_halves(repo: Repository, seed: int = 0) -> dict[str, tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]]:
    """Per category, (train, test) trial indices: a seeded random half each of its committed
    single-object trials.

    Raises
    ------
    ValueError
        When a trial holds more or fewer than one object (not a simple environment).
    """
    trials = repo.committed()
    cats = np.asarray(repo.read("categories", trials))  # verified against the commits' digests
    if any("," in str(c) or not c for c in cats):
        raise ValueError(f"{repo.path} is not a simple-environment store: the generalisation experiment needs one "
                         f"object per trial (afford explore --env simple)")
    rng = np.random.default_rng(seed)
    out = {}
    for c in CATEGORIES:
        idx = rng.permutation(trials[cats == c])
        half = len(idx) // 2
        out[c] = (np.sort(idx[:half]), np.sort(idx[half:]))
    return out


def run(repo: Repository, behaviour: str = "move-forward", seed: int = 0, cv: int = 5, n_jobs: int = 1,
        progress: bool = False) -> dict[str, Any]:
    """Table 6.4: every training case's accuracy (0-1) on each category's test half."""
    from tqdm import tqdm

    halves = category_halves(repo, seed)
    X, y = repo.dataset(behaviour)
    row = {int(t): k for k, t in enumerate(repo.committed())}
    test = {c: ([row[int(t)] for t in halves[c][1]]) for c in CATEGORIES}
    cases = []
    for case in tqdm(training_cases(), desc="generalisation", unit="case", disable=not progress):
        rows = [row[int(t)] for c in case for t in halves[c][0]]
        ys = y[rows]
        entry: dict[str, Any] = {"train": list(case), "n_train": len(rows)}
        acc: dict[str, float | None]
        if len(rows) == 0 or ys.all() or not ys.any():
            constant = bool(len(rows) and ys.all())
            entry["model"] = f"constant: {'afforded' if constant else 'not afforded'}"
            acc = {c: float(np.mean(y[test[c]] == constant)) for c in CATEGORIES}
        else:
            try:
                m = learn_behaviour(X[rows], ys, behaviour, cv=cv, n_jobs=n_jobs, seed=seed)
            except ValueError as e:  # too few of one outcome for the neighbours and folds
                entry["model"] = f"not learned: {e}"
                acc = {c: None for c in CATEGORIES}
            else:
                entry["model"] = f"linear SVM on {m.relevant_.size} features (tau {m.tau:.3g})"
                acc = {c: float(np.mean(m.predict(X[test[c]]) == y[test[c]])) for c in CATEGORIES}
        entry["accuracy"] = acc
        cases.append(entry)
    return {"behaviour": behaviour, "categories": list(CATEGORIES), "store": str(repo.path),
            "test_sizes": {c: len(test[c]) for c in CATEGORIES},
            "success_rate": {c: float(np.mean(y[test[c]])) for c in CATEGORIES}, "cases": cases,
            "thesis": thesis.TABLE_6_4}


def accuracy_grid(result: dict[str, Any]) -> npt.NDArray[np.float64]:
    """(16, 4) accuracies in percent, rows in Table 6.4's order; NaN for a case that could not be learned."""
    return np.array([[np.nan if c["accuracy"][k] is None else 100 * c["accuracy"][k] for k in result["categories"]]
                     for c in result["cases"]])


#: The reports moved to afford.report.experiments (reports report; this module runs), importable from
#: here for one more release, with a DeprecationWarning.
_MOVED = {"format_table": "format_generalisation", "save_picture": "save_generalisation_picture"}
__getattr__ = moved(__name__, {old: f"afford.report.experiments:{new}" for old, new in _MOVED.items()})
