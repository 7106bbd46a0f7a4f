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


def format_table(result: dict[str, Any]) -> str:
    """The accuracy grid beside the thesis's, cell by cell (afford / thesis, %)."""
    short = {"box": "box", "sphere": "sphere", "upright-cylinder": "upright", "lying-cylinder": "lying"}
    cats = result["categories"]
    lines = [f"{'case':>4s}  {'trained on':34s}" + "".join(f"{short[c]:>15s}" for c in cats)]
    grid = accuracy_grid(result)
    for k, (case, theirs) in enumerate(zip(result["cases"], result["thesis"], strict=True)):
        names = ", ".join(short[c] for c in case["train"]) or "(nothing)"
        ours = [f"{v:.1f}" if np.isfinite(v) else "-" for v in grid[k]]
        cells = "".join(f"{f'{ours[j]} / {theirs[j]:g}':>15s}" for j in range(len(cats)))
        lines.append(f"{k + 1:>4d}  {names:34s}{cells}")
    lines.append("cells: afford / thesis accuracy (%)")
    return "\n".join(lines)


def save_picture(path: Any, result: dict[str, Any]) -> Any:
    """The accuracy grid as a heat map beside the thesis's Table 6.4."""
    from afford.pictures.figures import save_figure, subplots

    short = ["box", "sphere", "upright", "lying"]
    fig, axes = subplots(1, 2, figsize=(9, 6.2), dpi=120, sharey=True)
    labels = [", ".join(s[:3] for s in c["train"]) or "-" for c in result["cases"]]
    for ax, grid, title in ((axes[0], accuracy_grid(result), "afford"),
                            (axes[1], np.asarray(result["thesis"], dtype=float), "thesis, Table 6.4")):
        ax.imshow(grid, cmap="RdYlGn", vmin=0, vmax=100, aspect="auto")
        for i in range(grid.shape[0]):
            for j in range(grid.shape[1]):
                ax.text(j, i, f"{grid[i, j]:.0f}" if np.isfinite(grid[i, j]) else "-", ha="center", va="center",
                        fontsize=7)
        ax.set_xticks(range(4), short, fontsize=8)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("test objects")
    axes[0].set_yticks(range(len(labels)), [f"{k + 1}: {s}" for k, s in enumerate(labels)], fontsize=7)
    axes[0].set_ylabel("training objects")
    fig.suptitle(f"Generalisation of {result['behaviour']}: accuracy (%) on each category", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)
