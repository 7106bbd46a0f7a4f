"""``afford bench learn``: `afford learn` on 2,000, 4,000 and 8,000 training trials of one
complex store, every size tested on the same 2,000 held-out trials, with the seconds and peak
memory of each stage; and, side by side at the smaller sizes, the unscaled computation.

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
         progress: bool) -> dict[str, Any]:
    from afford.learning.runner import learn_repository

    _, r = learn_repository(repo, split=(train, test), n_jobs=jobs, max_share=max_share, progress=progress)
    acc = {name: b["test_accuracy"] for name, b in r["behaviours"].items()}
    return {"n_train": int(len(train)), "n_test": int(len(test)), "seconds": r["seconds"],
            "peak_rss_mb": r["peak_rss_mb"], "mean_test_accuracy": float(np.mean(list(acc.values()))),
            "test_accuracy": acc, "n_relevant": {name: b["n_relevant"] for name, b in r["behaviours"].items()},
            "stages": r["stages"]}


def run(store: str | Path = DEFAULT_STORE, sizes: Sequence[int] = (2000, 4000, 8000), n_test: int = 2000,
        unscaled: Sequence[int] = (2000, 4000), jobs: int = -1, seed: int = 0, progress: bool = False
        ) -> dict[str, Any]:
    """Every size learned and tested on one split of the store's trials: a seeded permutation,
    the last n_test of it held out, the first n_train of the rest for training."""
    from afford.learning.classifier import MAX_SHARE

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
    for n in sizes:
        out["sizes"].append(_one(repo, np.sort(trials[:n]), test, jobs, MAX_SHARE, progress))
        print(format_size(out["sizes"][-1]), flush=True)
    for n in unscaled:
        out["unscaled"].append(_one(repo, np.sort(trials[:n]), test, jobs, None, progress))
        print("unscaled: " + format_size(out["unscaled"][-1]), flush=True)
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
              "computation. Results: [`bench/results/learn.json`](bench/results/learn.json).*"]
    return "\n".join(lines)
