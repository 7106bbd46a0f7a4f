"""Grid networks (afford.learning.network) learned on the trials of a learned SVM model and scored
beside it: what ``afford learn --networks`` adds to a model and what ``afford bench network`` measures.

Networks are trained on exactly the training trials of the model (its info's ``train``), each seed
on its own, and tested on the model's test trials: single networks, ensembles of the first k seeds
(their chances of success averaged), and each ensemble averaged with the SVM model's own calibrated
chances. Beside them, the model's held-out accuracy on the same trials, and the test set's standard
error of an accuracy near it, sqrt(p (1 - p) / n): issue 26's rule ships a network only where it
beats the kernel SVM at equal trials by more than that.

The store must be the model's run (the same environment and run seed; it may hold more trials,
the run extended), so that its trials are the model's.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from afford.resources import machine, own_peak_mb

#: The seeds of the networks learned when none are named: one network each.
DEFAULT_SEEDS = (0, 1, 2, 3)


def _check_store(repo: Any, info: dict[str, Any], model: str | Path) -> None:
    run, made = info.get("store_run") or {}, repo.attrs
    for key, attr in (("environment", "environment"), ("run_seed", "run_seed")):
        if key in run and attr in made and run[key] != made[attr]:
            raise ValueError(f"{repo.path} is not the run {model} learned from: its {attr} is {made[attr]!r}, the "
                             f"model's store had {run[key]!r}")
    need = max(max(info["train"]), max(info["test"])) + 1
    if len(repo) < need:
        raise ValueError(f"{repo.path} holds {len(repo)} trials; {model} learned and was tested on trials up to "
                         f"{need - 1}")


def learn_networks(store: str | Path, model: str | Path | None = None, seeds: Sequence[int] = DEFAULT_SEEDS,
                   config: Any = None, progress: bool = False, out: str | Path | None = None,
                   curve: tuple[str | Path, int] | None = None, outcome: str = "success") -> dict[str, Any]:
    """Trains one network per seed on the model's training trials and scores everything on its test
    trials; returns the JSON-ready figures. With ``out``, each network is saved there as
    ``network-<seed>.npz`` (GridNetwork.save), to drive with.

    ``outcome`` is what the networks learn: "success" (the thesis's criterion), or "clean" (touching
    nothing that stays put: the store's ``blocking_contact`` negated), compared then with the
    model's clean models; a learning curve records success alone, so "clean" needs a model.

    Without a model, ``curve`` is a learning curve's results (of this store) and one of its sizes
    (training trials, n_train): the first n_train and the last 2,000 trials of the seeded
    permutation ``afford bench curve`` uses, and the kernel SVM's figures of that size and split: a
    store no model was learned from (no ensemble with the SVM then, its chances not being kept).
    """
    from afford.exploration import Repository
    from afford.learning.network import OUTCOMES, NetworkConfig, band_columns, ensemble_proba, train_network
    from afford.learning.symmetry import mirror_behaviour

    if outcome not in OUTCOMES:
        raise ValueError(f"outcome must be one of {', '.join(OUTCOMES)}, got {outcome!r}")
    if outcome == "clean" and model is None:
        raise ValueError("networks of the clean outcome are compared with a model's clean models (--model): a "
                         "learning curve records success alone")
    config = config if config is not None else NetworkConfig()
    repo = Repository.open(store)
    svm, train, test, reference = _reference(repo, model, curve)
    names = list(svm.behaviours) if svm is not None else list(repo.behaviour_names)
    if outcome == "clean" and (svm is None or sorted(svm.clean) != sorted(names)):
        raise ValueError(f"{model}: the model has no clean model of every behaviour (learned with --no-clean, or "
                         "from a store without blocking_contact)")
    twins = [names.index(mirror_behaviour(n)) for n in names]
    t = time.perf_counter()
    band = band_columns()
    X = _band_features(repo, train, band)  # the band alone: 48,000 trials' whole features would be 6.7 GB
    Xt, yts = repo.datasets(names, test)
    Y, Yt = _labels(repo, names, train, test, outcome, yts)
    read_s = time.perf_counter() - t
    p_svm = None
    if svm is not None:
        models = svm.behaviours if outcome == "success" else svm.clean
        p_svm = np.stack([models[n].predict_proba(Xt)[:, 1] for n in names], 1)
        acc = {n: float(np.mean(models[n].predict(Xt) == Yt[:, k])) for k, n in enumerate(names)}
        reference = {"test_accuracy": acc, "mean": float(np.mean(list(acc.values()))), "kernel": _kernel(svm),
                     "calibrated": _accuracies(p_svm, Yt, names), "from": str(model)}
    networks, per_seed = [], []
    for seed in seeds:
        net = train_network(X, Y, names, twins, config, seed=seed,
                            progress=_bar(seed, config.epochs) if progress else None)
        if progress:
            print()
        networks.append(net)
        if out is not None:
            Path(out).mkdir(parents=True, exist_ok=True)
            net.info.update(store=str(store), model=str(model) if model is not None else None, outcome=outcome)
            net.save(Path(out) / f"network-{seed}.npz")
        per_seed.append({"seed": int(seed), "seconds": net.info["seconds"], "best_epoch": net.info["best_epoch"],
                         "test_accuracy": _accuracies(net.predict_proba(Xt[:, band]), Yt, names)})
    ensembles = []
    for k in range(1, len(networks) + 1):
        p = ensemble_proba(networks[:k], Xt[:, band])
        ensembles.append({"networks": k, "test_accuracy": _accuracies(p, Yt, names),
                          **({"with_svm": _accuracies(0.5 * (p + p_svm), Yt, names)} if p_svm is not None else {})})
    mean_svm = reference["mean"]
    return {"suite": "network", "outcome": outcome, "store": str(store), "store_run_seed": repo.attrs.get("run_seed"),
            "model": str(model) if model is not None else None, "kernel": reference["kernel"],
            "n_train": int(len(train)), "n_test": int(len(test)), "behaviours": names,
            "band_columns": [int(v) for v in band[[0, -1]]], "config": asdict(config), "seeds": [int(s) for s in seeds],
            "svm": reference, "standard_error": math.sqrt(mean_svm * (1 - mean_svm) / len(test)),
            "per_seed": per_seed, "ensembles": ensembles, "read_s": read_s,
            "decide_ms_per_scan": _decide_ms(networks[0], Xt[:1, band]),
            "wall_s": time.perf_counter() - t,  # the reads, the trainings and the scores
            "peak_rss_mb": own_peak_mb(), "machine": machine()}


def _labels(repo: Any, names: list[str], train: np.ndarray, test: np.ndarray, outcome: str,
            test_success: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The training and test trials' (n, behaviours) labels of the outcome: success, or clean (no
    touched object stayed put: ``blocking_contact`` negated)."""
    if outcome == "success":
        ys = repo.successes(names, train)
        return np.stack([ys[n] for n in names], 1), np.stack([test_success[n] for n in names], 1)
    if "blocking_contact" not in repo.array_names():
        raise ValueError(f"{repo.path} records no blocking_contact: no clean outcome to learn")
    cols = [repo.behaviour_index(n) for n in names]
    return ~repo.read("blocking_contact", train)[:, cols], ~repo.read("blocking_contact", test)[:, cols]


def _band_features(repo: Any, trials: np.ndarray, band: np.ndarray, batch: int = 2000) -> np.ndarray:
    """The band's columns of the trials' features (float32), read ``batch`` trials at a time in
    the store's order (each chunk decoded once, however the trials are shuffled), each read checked
    as Repository.read checks it."""
    out = np.empty((len(trials), band.size), dtype=np.float32)
    order = np.argsort(trials, kind="stable")
    for i in range(0, len(trials), batch):
        at = order[i:i + batch]
        out[at] = repo.read("features", trials[at])[:, band]
    return out


def _reference(repo: Any, model: str | Path | None, curve_size: tuple[str | Path, int] | None
               ) -> tuple[Any, np.ndarray, np.ndarray, dict[str, Any]]:
    """The SVM model (or None), the train and test trials, and (without a model) the curve's
    figures of that size."""
    from afford.learning import AffordanceModel

    if (model is None) == (curve_size is None):
        raise ValueError("afford bench network compares with a model (--model) or a learning curve's size "
                         "(--curve with --train), one of them")
    if model is not None:
        svm = AffordanceModel.load(model)
        info = svm.info
        if not info.get("train") or not info.get("test"):
            raise ValueError(f"{model}: the model records no train and test trials (learned before they were kept)")
        _check_store(repo, info, model)
        return svm, np.asarray(info["train"], dtype=np.int64), np.asarray(info["test"], dtype=np.int64), {}
    assert curve_size is not None  # one of the two, checked above
    curve, n_train = curve_size
    try:
        r = json.loads(Path(str(curve)).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ValueError(f"--curve {curve}: not a learning curve's results ({e})") from None
    if r.get("suite") != "curve" or r.get("store_run_seed") != repo.attrs.get("run_seed") or \
            r.get("store_trials") != len(repo.committed()):
        raise ValueError(f"{curve} is not a learning curve of {repo.path} (its run seed and trials: "
                         f"{r.get('store_run_seed')!r}, {r.get('store_trials')!r})")
    size = next((s for s in r["sizes"] if s["n_train"] == n_train), None)
    if size is None:
        raise ValueError(f"{curve} has no size of {n_train} training trials "
                         f"(it has {', '.join(str(s['n_train']) for s in r['sizes'])})")
    trials = np.random.default_rng(r["split_seed"]).permutation(repo.committed())  # the curve's split
    acc = dict(size["accuracy"]["rbf"])
    reference = {"test_accuracy": acc, "mean": float(np.mean(list(acc.values()))), "kernel": "rbf", "from": str(curve)}
    return None, np.sort(trials[:n_train]), np.sort(trials[-r["n_test"]:]), reference


def svm_source(r: dict[str, Any]) -> str:
    """Where the SVM's figures of a run came from: its model, or a learning curve's results."""
    return str(r["svm"].get("from") or r["model"])


def _kernel(svm: Any) -> str:
    kinds = {m.kernel for m in svm.behaviours.values()}
    return kinds.pop() if len(kinds) == 1 else "mixed"


def _accuracies(p: np.ndarray, Y: np.ndarray, names: list[str]) -> dict[str, float]:
    acc = {n: float(np.mean((p[:, k] > 0.5) == Y[:, k])) for k, n in enumerate(names)}
    return {**acc, "mean": float(np.mean(list(acc.values())))}


def _bar(seed: int, epochs: int) -> Any:
    def show(epoch: int, acc: float) -> None:
        done = (epoch + 1) * 30 // epochs
        print(f"\rnetwork seed {seed} [{'#' * done}{'.' * (30 - done)}] epoch {epoch + 1}/{epochs} "
              f"validation {acc:.3f}", end="", flush=True)
    return show


def _decide_ms(net: Any, x: np.ndarray, repeats: int = 20) -> float:
    """Milliseconds for every behaviour's chance from one scan's band features, numpy alone on one
    BLAS thread, as navigation decides (best of ``repeats``)."""
    from afford.resources import one_blas_thread

    best = math.inf
    with one_blas_thread():
        for _ in range(repeats):
            t = time.perf_counter()
            net.predict_proba(x)
            best = min(best, time.perf_counter() - t)
    return 1000.0 * best


def best_ensemble(r: dict[str, Any]) -> dict[str, Any]:
    """The ensemble of all the seeds (the most networks)."""
    last: dict[str, Any] = r["ensembles"][-1]
    return last


def earns_place(r: dict[str, Any]) -> bool:
    """Whether the networks of every seed, together, beat the SVM's mean held-out accuracy on the
    same trials by more than the test set's standard error (issue 26's rule)."""
    return bool(best_ensemble(r)["test_accuracy"]["mean"] - r["svm"]["mean"] > r["standard_error"])


def format_result(r: dict[str, Any]) -> str:
    lines = [f"network on {r['n_train']} training trials of {r['store']} (those of {svm_source(r)}), tested on "
             f"{r['n_test']}: {r['kernel']} SVM mean {100 * r['svm']['mean']:.2f}% "
             f"(standard error {100 * r['standard_error']:.2f} points)"]
    for s in r["per_seed"]:
        lines.append(f"  seed {s['seed']}: mean {100 * s['test_accuracy']['mean']:.2f}% "
                     f"({s['seconds']:.0f} s, best epoch {s['best_epoch'] + 1})")
    for e in r["ensembles"]:
        lines.append(f"  {e['networks']} network(s): mean {100 * e['test_accuracy']['mean']:.2f}%"
                     + (f", with the SVM {100 * e['with_svm']['mean']:.2f}%" if "with_svm" in e else ""))
    lines.append(f"  deciding every behaviour from one scan: {r['decide_ms_per_scan']:.1f} ms (numpy)")
    lines.append(f"  earns its place: {'yes' if earns_place(r) else 'no'}")
    return "\n".join(lines)
