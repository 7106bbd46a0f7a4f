"""``afford bench relieff-sampling``: how much of ReliefF's choice survives when it looks at fewer
trials, the question a learner of 50,000 trials must answer before it can stream.

On the training trials of a store (the split ``afford learn`` draws), every behaviour's ReliefF
weights on all of them (each trial once) are the reference; its choice is the top MAX_SHARE of
the features (1.1%, what tau keeps at most). Two cheaper ways are set beside it, each at a few
sizes, with the share of the reference's choice each keeps and its seconds:

* **Algorithm 2's m**: m trials sampled, their nearest hits and misses searched among all the
  trials (``ReliefF(n_samples=m)``). Its distances cost m x n, and its neighbours come from
  every trial.
* **a subset of the trials**: ReliefF on the first n of them alone, every one once, its
  neighbours among those n. This is what learning from a sample of the store would give.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from afford.learning.svm import MAX_SHARE

#: The store the committed figures were measured on, and its split (afford learn's defaults there).
DEFAULT_STORE = "data/complex-10k-s7010.zarr"
N_TRAIN, N_TEST = 8000, 2000
SIZES = (1000, 2000, 4000)


def top(weights: npt.NDArray[np.float64], k: int) -> npt.NDArray[np.intp]:
    """The k highest-weighted features, highest first (ties: the lower index first)."""
    return np.asarray(np.argsort(-weights, kind="stable")[:k])


def overlap(a: npt.NDArray[np.intp], b: npt.NDArray[np.intp]) -> float:
    """The share of b's features that a holds too (same sizes: the share both hold)."""
    return len(np.intersect1d(a, b)) / len(b)


def run(store: str | Path = DEFAULT_STORE, n_train: int = N_TRAIN, n_test: int = N_TEST,
        samples: Sequence[int] = SIZES, subsets: Sequence[int] = SIZES, n_neighbors: int = 10,
        jobs: int = 2, seed: int = 0) -> dict[str, Any]:
    """The reference, then each m of ``samples`` and each n of ``subsets``, on the training trials
    of ``store``'s split (Repository.split(n_train, n_test, seed)).

    Raises
    ------
    ValueError
        For a size outside 2 .. n_train, or a store with fewer trials than the split.
    """
    from afford.exploration import Repository
    from afford.learning.relieff import relieff_folds, relieff_many

    for n in [*samples, *subsets]:
        if not 2 <= int(n) <= n_train:
            raise ValueError(f"relieff-sampling: every size must be 2 .. {n_train} (the training trials), got {n}")
    repo = Repository.open(store)
    train, _ = repo.split(n_train, n_test, seed=seed)
    X, ys = repo.datasets(None, np.sort(train))
    names = list(ys)
    Y = np.stack([ys[n] for n in names])
    k = int(round(MAX_SHARE * X.shape[1]))
    t = time.perf_counter()
    reference = [top(w, k) for w in relieff_many(X, Y, n_neighbors, jobs)]
    out: dict[str, Any] = {"suite": "relieff-sampling", "store": str(store), "store_trials": len(repo),
                           "n_train": int(len(train)), "split_seed": seed, "features": int(X.shape[1]), "top": k,
                           "n_neighbors": n_neighbors, "jobs": jobs, "behaviours": names,
                           "reference_s": time.perf_counter() - t, "samples": [], "subsets": []}

    def kept(weights: npt.NDArray[np.float64]) -> dict[str, float]:
        return {name: overlap(top(w, k), ref) for name, w, ref in zip(names, weights, reference, strict=True)}

    for m in samples:
        t = time.perf_counter()
        W, _ = relieff_folds(X, Y, [], n_neighbors, int(m), seed, jobs)
        out["samples"].append({"m": int(m), "seconds": time.perf_counter() - t, "kept": kept(W)})
    for n in subsets:
        t = time.perf_counter()
        W = relieff_many(X[:n], Y[:, :n], n_neighbors, jobs)
        out["subsets"].append({"n": int(n), "seconds": time.perf_counter() - t, "kept": kept(W)})
    return out


def _span(kept: dict[str, float]) -> str:
    values = list(kept.values())
    return f"{min(values):.1%}–{max(values):.1%} (mean {np.mean(values):.1%})"


def markdown(r: dict[str, Any]) -> str:
    """The learning page's block: each way's share of the reference's choice, and its time."""
    lines = [f"| ReliefF on the {r['n_train']:,} training trials of `{r['store']}` | trials | seconds | "
             f"share of the reference's top {r['top']} features kept, over the {len(r['behaviours'])} behaviours |",
             "| --- | --- | --- | --- |",
             f"| reference: every trial once | {r['n_train']:,} | {r['reference_s']:.0f} | 100% |"]
    lines += [f"| Algorithm 2's m: m sampled, neighbours among all | m = {s['m']:,} | {s['seconds']:.0f} | "
              f"{_span(s['kept'])} |" for s in r["samples"]]
    lines += [f"| a subset: its trials alone, neighbours among them | n = {s['n']:,} | {s['seconds']:.0f} | "
              f"{_span(s['kept'])} |" for s in r["subsets"]]
    m = r.get("machine") or {}
    if m:
        lines.append("")
        lines.append(f"*{r['jobs']} threads of an {m['cpu']} ({m['date']}); k = {r['n_neighbors']}.*")
    return "\n".join(lines)


def format_result(r: dict[str, Any]) -> str:
    return "relieff-sampling:\n" + markdown(r)
