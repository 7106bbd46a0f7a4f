"""``afford bench learn``: `afford learn` on 2,000, 4,000 and 8,000 training trials of one
complex store, every size tested on the same 2,000 held-out trials, with the seconds and peak
memory of each stage; and, side by side at the smaller sizes, the unscaled computation.

Beside each size's linear models, two references on the same trials (how much of an accuracy
goal is in reach at all): a non-linear learner (gradient-boosted trees) on each
behaviour's relevant features, and the same learner on the exact geometry of every trial's scene
(afford.learning.diagnostics.scene_descriptors), which is what perfect perception would give it.

The unscaled computation is the same learning without what bounds its cost: the same ReliefF
weights (to rounding; the shared distance pass is checked against separate passes by the tests)
and the same SVM candidates, with a tau grid reaching the top 10% of the positively weighted
features, as before this version, rather than stopping at the thesis's 1.1%, so that every fold
fits SVMs on up to a few thousand features.

The store is made if it is missing: 10,000 complex trials of run seed 2026; the figures name it
and the machine they were measured on.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford.resources import machine

DEFAULT_STORE = "data/complex-10k.zarr"
STORE_TRIALS = 10_000
STORE_SEED = 2026
GOALS = {"n_train": 8000, "seconds": 180.0, "peak_rss_mb": 4096.0, "accuracy_points": 0.5}





def _store(path: str | Path, progress: bool) -> Any:
    from afford.exploration import Repository, TrialConfig, run_trials

    path = Path(path)
    if not path.exists():
        print(f"bench learn: exploring {STORE_TRIALS} complex trials (run seed {STORE_SEED}) into {path} first")
        run_trials(TrialConfig(), STORE_TRIALS, seed=STORE_SEED, out=path, progress=progress)
    return Repository.open(path)


def _one(repo: Any, train: np.ndarray, test: np.ndarray, jobs: int, max_share: float | None,
         progress: bool) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """One size learned: its figures, and each behaviour's relevant features."""
    from afford.learning.runner import learn_repository

    model, r = learn_repository(repo, split=(train, test), n_jobs=jobs, max_share=max_share, progress=progress)
    acc = {name: b["test_accuracy"] for name, b in r["behaviours"].items()}
    return ({"n_train": int(len(train)), "n_test": int(len(test)), "seconds": r["seconds"],
             "peak_rss_mb": r["peak_rss_mb"], "mean_test_accuracy": float(np.mean(list(acc.values()))),
             "test_accuracy": acc, "n_relevant": {name: b["n_relevant"] for name, b in r["behaviours"].items()},
             "stages": r["stages"]}, {name: model.behaviours[name].relevant_ for name in acc})


def references(repo: Any, sizes: list[dict[str, Any]], trials: np.ndarray, test: np.ndarray,
               relevant: list[dict[str, np.ndarray]], seed: int = 0) -> None:
    """Adds to each size its references (diagnostics.reference_accuracies): gradient-boosted trees
    on each behaviour's relevant features, and on the scenes' exact geometry. Run after every size
    has learned, so that they add nothing to the seconds and memory measured; the features of the
    largest training set and the test trials are read once."""
    from afford.learning.diagnostics import reference_accuracies, scene_descriptors

    most = max(s["n_train"] for s in sizes)
    rows = np.sort(np.concatenate([trials[:most], test]))
    X, Y = repo.datasets(trials=rows)
    S = scene_descriptors(repo.read("environments", rows))
    tested = np.searchsorted(rows, test)  # rows is sorted and holds every trial asked for
    names = list(Y)
    for s, cols in zip(sizes, relevant, strict=True):
        train = np.searchsorted(rows, np.sort(trials[:s["n_train"]]))
        y = {b: Y[b][train] for b in names}
        yt = {b: Y[b][tested] for b in names}
        s["references"] = {
            "trees_relevant_features": reference_accuracies(X[train], y, X[tested], yt, cols, seed),
            "trees_exact_scene": reference_accuracies(S[train], y, S[tested], yt, None, seed)}
        print(f"{s['n_train']} references: " + ", ".join(
            f"{k} {np.mean(list(v.values())):.1%}" for k, v in s["references"].items()), flush=True)


def run(store: str | Path = DEFAULT_STORE, sizes: Sequence[int] = (2000, 4000, 8000), n_test: int = 2000,
        unscaled: Sequence[int] = (2000, 4000), jobs: int = -1, seed: int = 0, progress: bool = False,
        with_references: bool = True) -> dict[str, Any]:
    """Every size learned and tested on one split of the store's trials: a seeded permutation,
    the last n_test of it held out, the first n_train of the rest for training; with
    ``with_references``, each size's references (see references)."""
    from afford.learning.svm import MAX_SHARE

    repo = _store(store, progress)
    trials = np.random.default_rng(seed).permutation(repo.committed())
    if max(sizes) + n_test > len(trials):
        raise ValueError(f"{store} holds {len(trials)} trials: too few for {max(sizes)} training and {n_test} test "
                         "trials")
    test = np.sort(trials[-n_test:])
    env = repo.attrs["trial_config"]["environment"].get("name")
    out: dict[str, Any] = {"suite": "learn", "store": str(store), "store_trials": len(trials),
                           "store_run_seed": repo.attrs.get("run_seed"),
                           "store_command": f"afford explore --env {env} --trials {repo.n_trials} --seed "
                                            f"{repo.attrs.get('run_seed')} --out {store}",
                           "split_seed": seed, "n_test": n_test,
                           "jobs": jobs, "max_share": MAX_SHARE, "machine": machine(), "goals": GOALS,
                           "sizes": [], "unscaled": []}
    relevant = []
    for n in sizes:
        size, cols = _one(repo, np.sort(trials[:n]), test, jobs, MAX_SHARE, progress)
        out["sizes"].append(size)
        relevant.append(cols)
        print(format_size(size), flush=True)
    for n in unscaled:
        out["unscaled"].append(_one(repo, np.sort(trials[:n]), test, jobs, None, progress)[0])
        print("unscaled: " + format_size(out["unscaled"][-1]), flush=True)
    if with_references:
        references(repo, out["sizes"], trials, test, relevant, seed)
    return out


def format_size(s: dict[str, Any]) -> str:
    return (f"{s['n_train']} training trials: {s['seconds']:.0f} s, peak {s['peak_rss_mb']:,.0f} MB, mean held-out "
            f"accuracy {s['mean_test_accuracy']:.1%} (" + ", ".join(f"{k} {v:.0f} s" for k, v in
                                                                  ((k, r["seconds"]) for k, r in s["stages"].items()))
            + ")")


def side_by_side(r: dict[str, Any]) -> list[dict[str, Any]]:
    """Per size learned both ways: the scaled and unscaled seconds and mean accuracies, and the
    accuracy difference in points (scaled minus unscaled)."""
    scaled = {s["n_train"]: s for s in r["sizes"]}
    return [{"n_train": u["n_train"], "seconds": scaled[u["n_train"]]["seconds"], "unscaled_seconds": u["seconds"],
             "mean_test_accuracy": scaled[u["n_train"]]["mean_test_accuracy"],
             "unscaled_mean_test_accuracy": u["mean_test_accuracy"],
             "points": 100 * (scaled[u["n_train"]]["mean_test_accuracy"] - u["mean_test_accuracy"])}
            for u in r["unscaled"] if u["n_train"] in scaled]


def format_result(r: dict[str, Any]) -> str:
    m = r["machine"]
    lines = [f"learn: {r['store']} ({r['store_trials']} trials), tested on {r['n_test']}; {m['cores']} cores, "
             f"{m['cpu']}, {m['date']}"]
    lines += [format_size(s) for s in r["sizes"]]
    for row in side_by_side(r):
        lines.append(f"{row['n_train']} unscaled: {row['unscaled_seconds']:.0f} s, accuracy "
                     f"{row['unscaled_mean_test_accuracy']:.1%}; scaled {row['points']:+.2f} points")
    return "\n".join(lines)


BEGIN, END = "<!-- bench-learn:begin -->", "<!-- bench-learn:end -->"


def markdown(r: dict[str, Any]) -> str:
    """The README's scaling table: each size's time, peak memory and mean held-out accuracy, the
    unscaled computation beside it where it ran, and where the figures come from."""
    unscaled = {row["n_train"]: row for row in side_by_side(r)}
    m, g = r["machine"], r["goals"]
    lines = ["| training trials | seconds | peak memory | mean held-out accuracy | unscaled: seconds | unscaled: "
             "accuracy | difference |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for s in r["sizes"]:
        u = unscaled.get(s["n_train"])
        lines.append(f"| {s['n_train']:,} | {s['seconds']:.0f} | {s['peak_rss_mb'] / 1024:.1f} GB | "
                     f"{s['mean_test_accuracy']:.1%} | " + (f"{u['unscaled_seconds']:.0f} | "
                                                             f"{u['unscaled_mean_test_accuracy']:.1%} | "
                                                             f"{u['points']:+.2f} points |" if u else "- | - | - |"))
    lines += ["", f"*`afford bench learn` ({m['date']}, {m['cores']} cores, {m['cpu']}): "
              f"`afford learn` on the {r['store_trials']:,} trials of `{r['store_command']}`, every size "
              f"tested on the same {r['n_test']:,}; goals: {g['n_train']:,} training trials in {g['seconds']:.0f} s "
              f"and {g['peak_rss_mb'] / 1024:.0f} GB, within {g['accuracy_points']} points of the unscaled "
              "computation. Results: `bench/results/learn.json`.*"]
    return "\n".join(lines)


REFERENCES_BEGIN, REFERENCES_END = "<!-- bench-learn-references:begin -->", "<!-- bench-learn-references:end -->"


def references_payload(r: dict[str, Any]) -> dict[str, Any]:
    """What of a run the references file keeps: the store, the split and the machine, and per size
    the linear SVMs' held-out accuracies beside the references'. Accuracies do not depend on how
    busy the machine was, so this file can come from a run whose seconds the timing file does not
    keep."""
    keep = ("store", "store_trials", "store_run_seed", "store_command", "split_seed", "n_test", "machine")
    sizes = [{"n_train": s["n_train"], "test_accuracy": s["test_accuracy"], "references": s["references"]}
             for s in r["sizes"] if s.get("references")]
    if not sizes:
        raise ValueError("the run computed no references (with_references=False)")
    return {"suite": "learn-references", **{k: r[k] for k in keep}, "sizes": sizes}


def references_markdown(r: dict[str, Any]) -> str:
    """The README's table of each size's linear SVMs beside the two references, per behaviour."""
    names = list(r["sizes"][0]["test_accuracy"])
    lines = ["| training trials | held-out accuracy of | " + " | ".join(names) + " | mean |",
             "| --- | --- | " + " | ".join("---" for _ in names) + " | --- |"]
    for s in r["sizes"]:
        for label, acc in (("linear SVMs (`afford learn`)", s["test_accuracy"]),
                           ("trees, on the same features", s["references"]["trees_relevant_features"]),
                           ("trees, on the exact scene", s["references"]["trees_exact_scene"])):
            lines.append(f"| {s['n_train']:,} | {label} | " + " | ".join(f"{acc[n]:.1%}" for n in names)
                         + f" | {np.mean([acc[n] for n in names]):.1%} |")
    m = r["machine"]
    lines += ["", f"*`afford bench learn` ({m['date']}): the sizes, trials and tests of the table above. Each "
              "behaviour's linear SVM, and two references: gradient-boosted trees (scikit-learn's "
              "HistGradientBoostingClassifier) on the SVM's relevant features, and on the exact geometry of each "
              "trial's scene, every shape's kind, size, pose and mass (`afford.learning.diagnostics.scene_descriptors`"
              "): perfect perception, as a list of shapes in which the learner must find the spatial relations "
              "itself. Results: `bench/results/learn-references.json`.*"]
    return "\n".join(lines)
