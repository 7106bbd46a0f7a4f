"""``afford bench kernels``: the thesis's linear SVM and the SVM with a Gaussian (RBF) kernel,
learned in one run (`afford learn --kernel rbf` scores and fits both on the same folds) on the
thesis's protocol of 2,000 training and 1,000 held-out trials, on several 3,000-trial complex
stores: the held-out accuracy of each per behaviour, the time the kernel adds to learning as a
ratio to the linear pipeline's own stages in the same run, and the time to decide one behaviour
from one scan's features through its model.

The stores are the shipped model's (run seed 2026), one on whose training folds the kernel's
grid was chosen (7001) and one nothing was chosen on (7002); each is explored first if missing.
Which kernel wins on them decides afford.learning.search.DEFAULT_KERNEL (a test holds the two
together).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford.resources import machine

#: (store, run seed): the shipped model's store; one whose training folds chose RBFGrid's values
#: (its held-out trials untouched); and one nothing chose anything on.
DEFAULT_STORES: tuple[tuple[str, int], ...] = (("data/complex-3000.zarr", 2026), ("data/complex-3000-s7001.zarr", 7001),
                                               ("data/complex-3000-s7002.zarr", 7002))
STORE_TRIALS = 3000
N_TRAIN, N_TEST = 2000, 1000
#: The kernel's goals at 3,000 trials: every behaviour >= 89% and the mean >= 90% held out; its
#: learning <= 2x the linear pipeline's; one behaviour decided in <= 2 ms.
GOALS = {"every_accuracy": 0.89, "mean_accuracy": 0.90, "time_ratio": 2.0, "decide_ms": 2.0}
#: The stages of `afford learn` that only the kernel adds (learn_behaviours' stages).
KERNEL_STAGES = ("kernel_search", "kernel_final_fit")


def _store(path: str | Path, run_seed: int, progress: bool) -> Any:
    from afford.exploration import Repository, TrialConfig, run_trials

    path = Path(path)
    if not path.exists():
        print(f"bench kernels: exploring {STORE_TRIALS} complex trials (run seed {run_seed}) into {path} first")
        run_trials(TrialConfig(), STORE_TRIALS, seed=run_seed, out=path, progress=progress)
    return Repository.open(path)


def decide_ms(model: Any, features: np.ndarray, name: str) -> float:
    """The median milliseconds of deciding ``name`` from one scan's feature vector (its relevant
    features picked, standardised, the SVM and the calibration), over the given scans."""
    m = model.behaviours[name]
    times = []
    for x in features:
        t = time.perf_counter()
        m.predict_proba(x[None])
        times.append(time.perf_counter() - t)
    return float(np.median(times) * 1e3)


def one(path: str | Path, run_seed: int, jobs: int = -1, progress: bool = False) -> dict[str, Any]:
    """One store learned with the RBF kernel, its linear SVMs beside it, in one run."""
    from afford.learning.runner import learn_repository

    repo = _store(path, run_seed, progress)
    train, test = repo.split(N_TRAIN, N_TEST, seed=0)
    model, r = learn_repository(repo, split=(train, test), n_jobs=jobs, kernel="rbf", clean=False, compare=False,
                                curve=(), noise_trials=0, progress=progress)
    stages = {k: v["seconds"] for k, v in r["stages"].items()}
    linear_s = sum(v for k, v in stages.items() if k not in KERNEL_STAGES)
    features = repo.read("features", test[:200])
    behaviours = {name: {"rbf": b["test_accuracy"], "linear": b["linear"]["test_accuracy"],
                         "majority_baseline": b["majority_baseline"], "C": b["C"],
                         "gamma_scale": b["gamma"] * b["n_relevant"], "n_relevant": b["n_relevant"],
                         "linear_n_relevant": b["linear"]["n_relevant"], "n_support": b["n_support"],
                         "decide_ms": decide_ms(model, features, name)}
                  for name, b in r["behaviours"].items()}
    env = repo.attrs["trial_config"]["environment"].get("name")
    return {"store": str(path), "run_seed": run_seed,
            "store_command": f"afford explore --env {env} --trials {repo.n_trials} --seed {run_seed} --out {path}",
            "n_train": len(train), "n_test": len(test), "behaviours": behaviours,
            "mean": {k: float(np.mean([b[k] for b in behaviours.values()])) for k in ("rbf", "linear")},
            "seconds": {"linear": linear_s, "rbf": sum(stages.values())},
            "time_ratio": sum(stages.values()) / linear_s, "stages": stages, "peak_rss_mb": r["peak_rss_mb"]}


def run(stores: Sequence[tuple[str, int]] = DEFAULT_STORES, jobs: int = -1, progress: bool = False) -> dict[str, Any]:
    out: dict[str, Any] = {"suite": "kernels", "machine": machine(), "goals": GOALS, "stores": []}
    for path, seed in stores:
        out["stores"].append(one(path, seed, jobs, progress))
        print(format_store(out["stores"][-1]), flush=True)
    means = {k: [s["mean"][k] for s in out["stores"]] for k in ("rbf", "linear")}
    out["winner"] = "rbf" if np.mean(means["rbf"]) > np.mean(means["linear"]) else "linear"
    return out


def format_store(s: dict[str, Any]) -> str:
    return (f"{s['store']} (seed {s['run_seed']}): held-out mean RBF {s['mean']['rbf']:.1%}, linear "
            f"{s['mean']['linear']:.1%}; learning {s['seconds']['rbf']:.0f} s against the linear pipeline's "
            f"{s['seconds']['linear']:.0f} s in the same run ({s['time_ratio']:.2f}x)")


def format_result(r: dict[str, Any]) -> str:
    return "\n".join([format_store(s) for s in r["stores"]] + [f"winner on held-out accuracy: {r['winner']}"])


def markdown(r: dict[str, Any]) -> str:
    """The README's table: per behaviour and store, the two kernels' held-out accuracy."""
    stores = r["stores"]
    head = "| behaviour | " + " | ".join(f"seed {s['run_seed']}: RBF | linear" for s in stores) + " |"
    lines = [head, "| --- |" + " --- | --- |" * len(stores)]
    for name in stores[0]["behaviours"]:
        cells = [f"{s['behaviours'][name]['rbf']:.1%} | {s['behaviours'][name]['linear']:.1%}" for s in stores]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines.append("| **mean** | " + " | ".join(f"**{s['mean']['rbf']:.1%}** | {s['mean']['linear']:.1%}"
                                              for s in stores) + " |")
    g = r["goals"]
    notes = "; ".join(
        f"seed {s['run_seed']}: learning {s['seconds']['rbf']:.0f} s with the kernel, {s['time_ratio']:.2f}x the "
        f"linear pipeline's {s['seconds']['linear']:.0f} s in the same run; deciding one behaviour "
        f"{max(b['decide_ms'] for b in s['behaviours'].values()):.2f} ms at most "
        f"({max(b['n_support'] for b in s['behaviours'].values()):,} support vectors)" for s in stores)
    commands = ", ".join(f"`{s['store_command']}`" for s in stores)
    lines += ["", f"*{N_TRAIN:,} training and {N_TEST:,} held-out trials of each 3,000-trial store "
              f"({commands}), both kernels learned in one run "
              f"of `afford bench kernels` on {r['machine']['cores']} cores ({r['machine']['cpu']}). {notes}. "
              f"Goals: every behaviour >= {g['every_accuracy']:.0%} and mean >= {g['mean_accuracy']:.0%}, "
              f"<= {g['time_ratio']:g}x, <= {g['decide_ms']:g} ms. Winner on held-out accuracy, and so "
              f"`afford learn`'s default: **{r['winner']}**.*"]
    return "\n".join(lines)
