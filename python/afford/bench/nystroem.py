"""``afford bench nystroem``: the RBF SVM's final fit, exact (libsvm) against Nystroem's
approximation (afford.learning.svm.fit_nystroem_svm) at several numbers of components, on the same
search's choices (relevant features, C, gamma) for every behaviour, tested on the same held-out
trials. Above EXACT_RBF_ROWS training rows `afford learn` can only fit the approximation, so this is
measured at a size where both fit: 8,000 training trials (16,000 rows with mirror images) of the
50,000-trial store the streamed learner learns from.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford.resources import machine

DEFAULT_STORE = "data/complex-50k-s7050.zarr"
N_TRAIN, N_TEST = 8000, 2000
COMPONENTS = (1000, 2000)


def run(store: str | Path = DEFAULT_STORE, n_train: int = N_TRAIN, n_test: int = N_TEST,
        components: Sequence[int] = COMPONENTS, jobs: int = -1, seed: int = 0, **settings: Any) -> dict[str, Any]:
    """Every behaviour learned with the RBF kernel (learn_behaviours, mirror images; ``settings``
    are its SearchConfig's) on a seeded split of the store; each learned behaviour's final fit
    again through Nystroem's approximation at each number of components, on the same rows; each
    behaviour's held-out accuracy, the twins through their mirror images."""
    from afford.exploration import Repository
    from afford.learning import search
    from afford.learning.runner import _mirror
    from afford.learning.svm import fit_nystroem_svm, rbf_kernel

    repo = Repository.open(store)
    if n_train + n_test > len(repo):
        raise ValueError(f"{store} holds {len(repo)} trials: too few for {n_train} training and {n_test} test trials")
    train, test = repo.split(n_train, n_test, seed=seed)
    names = repo.behaviour_names
    mirror = _mirror(repo, names)
    X, ys = repo.datasets(names, train)
    Xt, yts = repo.datasets(names, test)
    models = search.learn_behaviours(X, ys, kernel="rbf", mirror=mirror, n_jobs=jobs, seed=seed, **settings)
    out: dict[str, Any] = {"suite": "nystroem", "store": str(store), "store_trials": len(repo), "n_train": n_train,
                           "n_test": n_test, "split_seed": seed, "components": [int(c) for c in components],
                           "behaviours": {}}
    for name, m in models.items():
        if getattr(m, "mirror_of_", None):
            continue  # learned with its twin, below
        twin, rel = mirror.twins[name], m.relevant_
        A = np.concatenate([X[:, rel], mirror.features(X, rel)]).astype(np.float64)
        y = np.concatenate([ys[name], ys[twin]])
        tested = {name: Xt[:, rel].astype(np.float64), twin: mirror.features(Xt, rel).astype(np.float64)}
        for b in dict.fromkeys([name, twin]):
            out["behaviours"][b] = {"exact": float(np.mean(models[b].predict(Xt) == yts[b])),
                                    "n_support": int(m.support_vectors_.shape[0]), "C": m.C,
                                    "gamma_scale": m.gamma_scale, "n_relevant": int(rel.size), "nystroem": {}}
        for c in components:
            t = time.perf_counter()
            mean, scale, gamma, basis, dual, b0 = fit_nystroem_svm(A, y, m.C, m.gamma_scale, components=c, seed=seed)
            seconds = time.perf_counter() - t
            for b, At in tested.items():
                decision = rbf_kernel((At - mean) / scale, basis, gamma) @ dual + b0
                out["behaviours"][b]["nystroem"][str(c)] = {"accuracy": float(np.mean((decision > 0) == yts[b])),
                                                            "fit_s": seconds, "rows": int(len(A))}
    out["behaviours"] = {n: out["behaviours"][n] for n in names}
    out["machine"] = machine()
    return out


def means(r: dict[str, Any]) -> dict[str, float]:
    """The mean held-out accuracy over the behaviours: exact, and at each number of components."""
    b = r["behaviours"].values()
    return {"exact": float(np.mean([v["exact"] for v in b])),
            **{c: float(np.mean([v["nystroem"][c]["accuracy"] for v in b])) for c in map(str, r["components"])}}


def format_result(r: dict[str, Any]) -> str:
    m = means(r)
    return (f"nystroem: {r['n_train']} training trials of {r['store']}, tested on {r['n_test']}: exact RBF "
            f"{m['exact']:.2%}, " + ", ".join(f"Nystroem {c} components {m[str(c)]:.2%}" for c in r["components"]))


def markdown(r: dict[str, Any]) -> str:
    """The learning page's table: each behaviour's held-out accuracy, exact and approximated."""
    cs = [str(c) for c in r["components"]]
    lines = ["| behaviour | exact RBF SVM (support vectors) | " + " | ".join(
        f"Nystroem, {int(c):,} components" for c in cs) + " |", "| --- | --- | " + " | ".join("---" for _ in cs) + " |"]
    for name, b in r["behaviours"].items():
        lines.append(f"| {name} | {b['exact']:.2%} ({b['n_support']:,}) | "
                     + " | ".join(f"{b['nystroem'][c]['accuracy']:.2%}" for c in cs) + " |")
    m = means(r)
    lines.append("| mean | " + f"{m['exact']:.2%} | " + " | ".join(f"{m[c]:.2%} ({100 * (m[c] - m['exact']):+.2f} "
                                                                    "points)" for c in cs) + " |")
    fit = {c: np.mean([b["nystroem"][c]["fit_s"] for b in r["behaviours"].values()]) for c in cs}
    mc = r["machine"]
    lines += ["", f"*`afford bench nystroem` ({mc['date']}, {mc['cores']} cores, {mc['cpu']}): {r['n_train']:,} "
              f"training trials of `{r['store']}` and their mirror images ({2 * r['n_train']:,} rows), "
              f"{r['n_test']:,} held out; the same search's relevant features, C and γ for both fits; one "
              "approximate fit took " + ", ".join(f"{fit[c]:.0f} s at {int(c):,} components" for c in cs)
              + ". Results: `bench/results/nystroem.json`.*"]
    return "\n".join(lines)
