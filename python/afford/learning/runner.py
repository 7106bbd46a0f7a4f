"""What ``afford learn`` runs: learning from an exploration store (``learn_repository``), its
diagnostics, and its report beside the thesis (Figure 6.2, Table 6.2, Figure 6.5): test accuracy
next to the majority baseline, tau and relevant features, relevant grids as an image."""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from joblib import delayed

from afford import thesis
from afford.exploration import Repository
from afford.exploration.provenance import robot_from_plain
from afford.feature_layout import layout_json
from afford.figures import save_figure, subplots
from afford.learning.classifier import MAX_SHARE
from afford.learning.model import AffordanceModel
from afford.learning.search import (
    DEFAULT_CS,
    DEFAULT_KERNEL,
    DEFAULT_PENALTIES,
    DEFAULT_RBF,
    RBFGrid,
    learn_behaviours,
    parallel_fits,
)
from afford.learning.symmetry import Mirror, mirror_behaviour
from afford.resources import Stages

#: The classifier comparison trains on at most this many training trials (the lowest-numbered:
#: trials are independent draws, so any of them are a fair sample): libsvm's fits grow faster
#: than n^2, and the thesis learned from 2,000.
COMPARE_MAX_TRAIN = 2000


def learn_repository(repo: Repository, behaviours: Sequence[str] | None = None, n_train: int | None = None,
                     n_test: int | None = None, n_jobs: int = 1, seed: int = 0, cv: int = 5,
                     compare: bool | Sequence[str] = ("move-forward",), progress: bool = False,
                     n_samples: int | None = None, max_share: float | None = MAX_SHARE,
                     split: tuple[np.ndarray, np.ndarray] | None = None, Cs: Sequence[float] = DEFAULT_CS,
                     penalties: Sequence[str] = DEFAULT_PENALTIES, curve: Sequence[float] = (),
                     noise_trials: int = 0, mirror: bool = True, clean: bool = True,
                     kernel: str = DEFAULT_KERNEL, rbf: RBFGrid = DEFAULT_RBF
                     ) -> tuple[AffordanceModel, dict[str, Any]]:
    """Learns every (or the named) behaviour on a train split of the store and tests it on the rest;
    ``compare`` adds the classifier comparison (compare_classifiers, on at most COMPARE_MAX_TRAIN
    training trials) for every behaviour (True), none (False) or the named ones (by default
    move-forward). ``n_samples``, ``max_share``, ``Cs`` and ``penalties`` are learn_behaviours'. The results hold the
    seconds and peak memory of each stage (``stages``), and per behaviour its diagnostics
    (afford.learning.diagnostics): borderline shares, error anatomy and reliability on the test
    trials; with ``curve`` (fractions of the training trials) the learning curve; with
    ``noise_trials`` N the noise ceiling over the first N test trials. With ``mirror`` (the
    default) every behaviour also learns from the training trials' mirror images
    (afford.learning.symmetry), reading its twin's outcomes from the store where it was not named.
    With ``clean`` (the default) and a store that records ``blocking_contact``, every behaviour
    also learns whether it stays clean (touches nothing that stays put), the same way (ReliefF, tau,
    C and penalty on the same folds, calibrated), tested on the same trials: the model's ``clean``.
    ``kernel`` (default DEFAULT_KERNEL, the one that won on held-out trials) and ``rbf`` are
    learn_behaviours': with ``kernel="rbf"`` the linear SVMs of the same search are tested too, and
    each behaviour's results hold them as ``linear`` (the thesis's form).

    Raises
    ------
    ValueError
        When the store's feature layout is not this afford's, a behaviour is unknown, or a split
        or a behaviour's outcomes cannot be learned from (see learn_behaviours); with ``mirror``,
        when the store's scanner is not symmetric or a twin was not stored (Mirror.of).
    """
    stored, want = repo.attrs.get("feature_layout"), layout_json()
    if stored != want:
        raise ValueError(f"the store's features have layout {stored}, this afford learns on {want}")
    names = list(behaviours) if behaviours else repo.behaviour_names
    for b in names:
        repo.behaviour_index(b)  # KeyError naming the known ones
    total = len(repo)
    if split is not None:
        train, test = (np.asarray(s, dtype=np.int64) for s in split)
        if np.intersect1d(train, test).size:
            raise ValueError("the train and test trials overlap")
    else:
        train, test = repo.split(n_train if n_train is not None else int(round(total * 2 / 3)), n_test, seed=seed)
    symmetry = None
    if mirror:
        stored = repo.behaviour_names
        twins = [mirror_behaviour(b) for b in names]
        absent = sorted({t for t in twins if t not in stored})
        if absent:
            raise ValueError(f"learning from mirror images needs the twins' outcomes, and {repo.path} stores none "
                             f"for {', '.join(absent)}: pass --no-mirror to learn from the trials alone")
        try:
            symmetry = Mirror.of(dict.fromkeys([*names, *twins]), scanner=repo.attrs.get("scanner"))
        except ValueError as e:
            raise ValueError(f"{repo.path}: {e}; pass --no-mirror to learn from the trials alone") from None
    read = list(symmetry.twins) if symmetry is not None else names
    stages = Stages()
    with stages("read"):
        X, ys = repo.datasets(read, train)
        Xt, yts = repo.datasets(names, test)
    t = time.perf_counter()
    linear: dict[str, Any] = {}
    models = learn_behaviours(X, ys, n_jobs=n_jobs, seed=seed, cv=cv, progress=progress, n_samples=n_samples,
                              max_share=max_share, stages=stages, Cs=Cs, penalties=penalties, mirror=symmetry,
                              kernel=kernel, rbf=rbf, linear_models=linear if kernel != "linear" else None)
    models = {name: models[name] for name in names}
    seconds = (time.perf_counter() - t) / len(names)  # learned together: the share of each
    results: dict[str, Any] = {"trials": total, "train": int(len(train)), "test": int(len(test)),
                               "learning_s": time.perf_counter() - t, "n_samples": n_samples,
                               "max_share": max_share, "mirror": symmetry is not None, "kernel": kernel,
                               "behaviours": {}}
    with stages("test"):
        predictions = {name: models[name].predict(Xt) if len(test) else np.zeros(0, dtype=bool) for name in names}
    for name in names:
        m, y, yt = models[name], ys[name], yts[name]
        pred = predictions[name]
        majority = bool(y.mean() >= 0.5)
        results["behaviours"][name] = {
            "test_accuracy": float(np.mean(pred == yt)) if len(test) else None,
            "majority_baseline": float(np.mean(yt == majority)) if len(test) else None,
            "tau": m.tau, "C": m.C, "penalty": m.penalty, "n_relevant": int(m.relevant.size),
            "kernel": m.kernel, "gamma": m.gamma, "n_support": m.n_support,
            "share_of_features": float(m.relevant.size / X.shape[1]),
            "train_success_rate": float(y.mean()), "seconds": seconds,
            "thesis_tau": thesis.TABLE_6_2.get(name, (None, None))[0],
            "thesis_n_relevant": thesis.TABLE_6_2.get(name, (None, None))[1],
        }
    if linear and len(test):
        for name in names:
            lm = linear[name]
            results["behaviours"][name]["linear"] = {
                "test_accuracy": float(np.mean(lm.predict(Xt) == yts[name])), "tau": lm.tau, "C": lm.C,
                "n_relevant": int(lm.relevant.size)}
    compared = [n for n in names if n in compare] if not isinstance(compare, bool) else names if compare else []
    if compared and len(test):
        few = slice(0, min(len(train), COMPARE_MAX_TRAIN))
        with stages("comparison"):
            t = time.perf_counter()
            results["svm_comparison"] = dict(zip(compared, parallel_fits(n_jobs, len(compared))(
                delayed(compare_classifiers)(X[few], ys[name][few], Xt, yts[name], models[name].relevant, seed)
                for name in compared), strict=True))
            results["comparison_s"] = time.perf_counter() - t
            results["comparison_train"] = few.stop
    clean_models = learn_clean(repo, names, read, train, test, X, Xt, results, stages, symmetry,
                               n_jobs=n_jobs, seed=seed, cv=cv, progress=progress, n_samples=n_samples,
                               max_share=max_share, Cs=Cs, penalties=penalties, kernel=kernel,
                               rbf=rbf) if clean else {}
    with stages("diagnostics"):
        diagnose(repo, names, models, Xt, yts, predictions, test, results)
    if curve and len(test):
        with stages("curve"):
            for fraction in curve:
                k = max(2 * cv, int(round(len(train) * fraction)))
                if k >= len(train):
                    continue
                try:
                    smaller = learn_behaviours(X[:k], {n: ys[n][:k] for n in read}, n_jobs=n_jobs, seed=seed,
                                               cv=cv, n_samples=n_samples, max_share=max_share, Cs=Cs,
                                               penalties=penalties, mirror=symmetry, kernel=kernel, rbf=rbf)
                except ValueError as e:  # too few of an outcome at this size: no point of the curve
                    results.setdefault("curve_skipped", []).append({"train": k, "why": str(e)})
                    continue
                for name in names:
                    results["behaviours"][name].setdefault("learning_curve", []).append(
                        {"train": k, "test_accuracy": float(np.mean(smaller[name].predict(Xt) == yts[name]))})
            for name in names:
                results["behaviours"][name].setdefault("learning_curve", []).append(
                    {"train": int(len(train)), "test_accuracy": results["behaviours"][name]["test_accuracy"]})
    if noise_trials > 0 and len(test):
        with stages("noise_ceiling"):
            results["noise_ceiling"] = noise_of(repo, names, test[:noise_trials], n_jobs)
    attrs = repo.attrs
    model = AffordanceModel(models, clean=clean_models, info={
        "store": str(repo.path), "train": train.tolist(), "test": test.tolist(), "seed": seed,
        # Whether the training trials' mirror images were learned from too (afford.learning.symmetry).
        "mirror": symmetry is not None,
        # The store's run, enough to make it again (afford explore --env ENV --trials N --seed S).
        "store_run": {"environment": attrs["trial_config"]["environment"].get("name"), "n_trials": attrs["n_trials"],
                      "run_seed": attrs["run_seed"], "afford_version": attrs.get("afford_version")},
        # The robot and scanner the trials were made with: a model refuses to drive or perceive for others.
        "robot": attrs.get("robot"), "scanner": attrs.get("scanner")})
    for name in names:
        results["behaviours"][name]["relevant_kinds"] = model.relevant_kinds(name)
        results["behaviours"][name]["relevant_grids"] = len(model.relevant_grids(name))
        results["behaviours"][name]["perceptual_economy"] = model.perceptual_economy(name)
        results["behaviours"][name]["relevant_angles_deg"] = model.relevant_angles(name)
    # What the held-out trials said of the model, kept with it (the README's learning table).
    noise = results.get("noise_ceiling") or {}
    model.info["results"] = {"train": results["train"], "test": results["test"], "behaviours": {
        name: {**{k: r[k] for k in ("test_accuracy", "majority_baseline", "tau", "C", "penalty", "n_relevant",
                                    "share_of_features", "relevant_kinds", "perceptual_economy")},
               **({k: r[k] for k in ("kernel", "gamma", "n_support")} if kernel != "linear" else {}),
               **({"linear": r["linear"]} if "linear" in r else {}),
               # Why the accuracy is what it is (the README's diagnostics table).
               "borderline": r.get("diagnostics", {}).get("borderline"),
               "borderline_error_share": r.get("diagnostics", {}).get("borderline_error_share"),
               "calibration_error": r.get("diagnostics", {}).get("calibration_error"),
               "noise_ceiling": (noise.get("ceiling") or {}).get(name),
               "learning_curve": r.get("learning_curve")}
        for name, r in results["behaviours"].items()}, "noise_trials": noise.get("trials", 0),
        "clean": results.get("clean")}
    results["stages"] = stages.as_json()
    results["peak_rss_mb"] = stages.peak_rss_mb()
    results["seconds"] = sum(r["seconds"] for r in results["stages"].values())
    return model, results


def learn_clean(repo: Repository, names: Sequence[str], read: Sequence[str], train: np.ndarray, test: np.ndarray,
                X: np.ndarray, Xt: np.ndarray, results: dict[str, Any], stages: Stages, symmetry: Mirror | None,
                **options: Any) -> dict[str, Any]:
    """The clean models: each behaviour's chance of touching nothing that stays put, learned from
    the store's ``blocking_contact`` like success (learn_behaviours with ``options``, the same
    mirror images) and tested on the test trials; results["clean"] says what was learned, or why
    nothing was (a store without the outcome, or too few of one of its values)."""
    if "blocking_contact" not in repo.array_names():
        results["clean"] = {"learned": False, "why": f"{repo.path} records no blocking_contact (made before it was "
                                                     "recorded): explore a new store for clean models"}
        return {}
    blocking, blocking_t = repo.read("blocking_contact", train), repo.read("blocking_contact", test)
    ys = {n: ~blocking[:, repo.behaviour_index(n)] for n in read}
    with stages("clean"):
        t = time.perf_counter()
        try:
            learned = learn_behaviours(X, ys, mirror=symmetry, **options)
        except ValueError as e:
            results["clean"] = {"learned": False, "why": str(e)}
            return {}
    out: dict[str, Any] = {"learned": True, "seconds": time.perf_counter() - t, "behaviours": {}}
    for n in names:
        m, y = learned[n], ys[n]
        yt = ~blocking_t[:, repo.behaviour_index(n)]
        out["behaviours"][n] = {
            "test_accuracy": float(np.mean(m.predict(Xt) == yt)) if len(test) else None,
            "majority_baseline": float(np.mean(yt == bool(y.mean() >= 0.5))) if len(test) else None,
            "train_clean_rate": float(y.mean()), "tau": m.tau, "C": m.C, "penalty": m.penalty,
            "n_relevant": int(m.relevant.size)}
    results["clean"] = out
    return {n: learned[n] for n in names}


def diagnose(repo: Repository, names: Sequence[str], models: dict[str, Any], Xt: np.ndarray,
             yts: dict[str, np.ndarray], predictions: dict[str, np.ndarray], test: np.ndarray,
             results: dict[str, Any]) -> None:
    """Each behaviour's borderline shares, error anatomy and reliability on the test trials (whose
    predictions are given), into results["behaviours"][name]["diagnostics"]."""
    from afford.learning import diagnostics as dg

    if not len(test):
        return
    robot = robot_from_plain(repo.attrs.get("robot"))
    crit = dg.criteria(robot, names) if robot is not None else {}
    arrays = {a: repo.read(a, test) for a in ("longitudinal", "lateral", "touched")}
    reach = repo.read("remaining_reach", test) if "remaining_reach" in repo.array_names() else None
    for name in names:
        k = repo.behaviour_index(name)
        y, pred = yts[name], predictions[name]
        cut = reach[:, k] > 0 if reach is not None else np.zeros(len(test), dtype=bool)
        out: dict[str, Any] = {}
        margin = (dg.margins(arrays["longitudinal"][:, k], arrays["lateral"][:, k], crit[name]) if name in crit
                  else np.full(len(test), np.inf))
        anatomy = out["error_anatomy"] = dg.error_anatomy(y, pred, arrays["touched"][:, k], margin, cut)
        if name in crit:
            out["borderline"] = dg.borderline(margin, cut)
            errors = sum(v["errors"] for v in anatomy.values())  # the kinds partition the trials
            out["borderline_error_share"] = (sum(v["errors_near_threshold"] for v in anatomy.values()) / errors
                                             if errors else 0.0)
        if models[name].calibration is not None:
            points = dg.reliability(models[name].probability(Xt), y)
            out["reliability"] = points
            out["calibration_error"] = dg.expected_calibration_error(points)
        results["behaviours"][name]["diagnostics"] = out


def noise_of(repo: Repository, names: Sequence[str], trials: np.ndarray, n_jobs: int) -> dict[str, Any]:
    """The noise ceiling (diagnostics.noise_ceiling) over these trials, split over n_jobs processes."""
    from afford.learning import diagnostics as dg

    robot = robot_from_plain(repo.attrs.get("robot"))
    if robot is None:
        return {"trials": 0, "why": "the store's robot fields do not make a RobotDescription of this afford"}
    envs = [str(e) for e in repo.read("environments", trials)]
    seed = int(repo.attrs["trial_config"].get("physics_seed", 0))
    from afford.exploration.runner import default_workers

    k = default_workers() if n_jobs < 1 else n_jobs  # processes, each re-simulating every k-th trial
    parts = [envs[i::k] for i in range(k) if envs[i::k]]
    done = parallel_fits(n_jobs, len(parts))(delayed(dg.noise_ceiling)(p, names, robot, seed) for p in parts)
    n = sum(d["trials"] for d in done)
    flips = {name: sum(d["flips"][name] for d in done) / n for name in names}  # counts, summed exactly
    return {"trials": n, "shift_m": done[0]["shift_m"], "turn_deg": done[0]["turn_deg"], "flip_share": flips,
            "ceiling": {name: 1.0 - f for name, f in flips.items()}}


def save_diagnostics(results: dict[str, Any], path: str | Path) -> Path | None:
    """The reliability diagram of every behaviour and, when measured, the learning curves."""
    rows = {n: r for n, r in results["behaviours"].items() if r.get("diagnostics", {}).get("reliability")}
    if not rows:
        return None
    curves = any(r.get("learning_curve") for r in results["behaviours"].values())
    fig, axes = subplots(1, 2 if curves else 1, figsize=(10 if curves else 5, 4), dpi=120, squeeze=False)
    ax = axes[0][0]
    ax.plot([0, 1], [0, 1], color="0.6", linestyle="--", linewidth=1)
    for name, r in rows.items():
        pts = r["diagnostics"]["reliability"]
        ax.plot([p["mean_probability"] for p in pts], [p["success_rate"] for p in pts], "o-", markersize=3,
                label=name, linewidth=1)
    ax.set_xlabel("predicted probability of success")
    ax.set_ylabel("share that succeeded (held-out)")
    ax.set_title("reliability of the calibrated probabilities", fontsize=9)
    ax.legend(fontsize=6)
    if curves:
        ax = axes[0][1]
        for name, r in results["behaviours"].items():
            c = r.get("learning_curve", [])
            ax.plot([p["train"] for p in c], [p["test_accuracy"] * 100 for p in c], "o-", markersize=3, label=name)
        ax.axhline(thesis.ACCURACY * 100, color="0.5", linestyle=":", label="thesis ~94%")
        ax.set_xlabel("training trials")
        ax.set_ylabel("held-out accuracy (%)")
        ax.set_title("learning curve", fontsize=9)
        ax.legend(fontsize=6)
    fig.tight_layout()
    return save_figure(fig, path)


def diagnostics_table(model: AffordanceModel) -> str:
    """The README's diagnostics table, from the results a model keeps: each behaviour's held-out
    accuracy beside its noise ceiling, borderline share, the share of its errors near the
    threshold, its calibration error and its learning curve."""
    r = model.info.get("results")
    if not r or not any(b.get("borderline") for b in r["behaviours"].values()):
        raise ValueError("the model keeps no diagnostics (learned before they were kept): relearn it")
    sizes: list[dict[str, Any]] = next((b["learning_curve"] for b in r["behaviours"].values()
                                        if b.get("learning_curve")), [])
    lines = ["| behaviour | held-out accuracy | noise ceiling | outcomes within 10% of the threshold | cut short | "
             "errors near the threshold | calibration error | " + " | ".join(f"{p['train']:,} trials"
                                                                             for p in sizes) + " |",
             "| --- | --- | --- | --- | --- | --- | --- |" + " --- |" * len(sizes)]
    for name, b in r["behaviours"].items():
        ceiling = b.get("noise_ceiling")
        curve = " | ".join(f"{p['test_accuracy']:.1%}" for p in b.get("learning_curve") or [])
        lines.append(f"| {name} | {b['test_accuracy']:.1%} | {f'{ceiling:.1%}' if ceiling is not None else '-'} | "
                     f"{b['borderline']['within_10pct']:.1%} | {b['borderline']['cut_short']:.1%} | "
                     f"{b['borderline_error_share']:.0%} | {b['calibration_error']:.3f} | {curve} |")
    lines += ["", f"Noise ceiling over {r.get('noise_trials', 0)} held-out trials; the last columns are the "
              "learning curve (held-out accuracy against training trials)."]
    return "\n".join(lines)


def svm_label(r: dict[str, Any]) -> str:
    """A behaviour's SVM as the reports name it, from its results: "L2, C = 0.003" (linear) or
    "RBF, C = 4, γ = 2/n" (gamma per 1/n, n its relevant features)."""
    if r.get("kernel", "linear") == "linear":
        return f"{r['penalty'].upper()}, C = {r['C']:g}"
    return f"RBF, C = {r['C']:g}, γ = {r['gamma'] * r['n_relevant']:.3g}/n"


def learning_table(model: AffordanceModel, alone: dict[str, Any] | None = None) -> str:
    """The README's learning table: each behaviour's held-out accuracy beside the majority class,
    its tau, SVM and relevant features beside Table 6.2, from the results a model keeps (those of
    learn_repository), and where the store came from. ``alone``: the results (afford learn
    --json) of learning from the same split without mirror images, shown beside."""
    return info_learning_table(model.info, alone)


def info_learning_table(info: dict[str, Any], alone: dict[str, Any] | None = None) -> str:
    """learning_table from a model's info (AffordanceModel.info) alone: the table of a model that
    is not shipped, from its info kept as a results file."""
    r = info.get("results")
    if not r:
        raise ValueError("the model keeps no learning results (learned before they were kept): relearn it")
    if alone is not None and (alone.get("mirror") or alone["train"] != r["train"] or alone["test"] != r["test"]):
        raise ValueError("the results beside the model must be learned from the same split without mirror images")
    run = info.get("store_run", {})
    mirrored = bool(info.get("mirror"))
    linear = all("linear" in b for b in r["behaviours"].values())
    side = (["linear SVM (the thesis's form)"] if linear else []) + (["from the trials alone"] if alone is not None
                                                                      else [])
    lines = ["| " + " | ".join(["behaviour", "held-out accuracy", *side, "majority baseline", "τ", "SVM",
                                "relevant features (thesis Table 6.2)", "share", "distance / φ / θ"]) + " |",
             "| " + " | ".join(["---"] * (8 + len(side))) + " |"]
    for name, b in r["behaviours"].items():
        k = b["relevant_kinds"]
        beside = ([f"{b['linear']['test_accuracy']:.1%}"] if linear else []) + (
            [f"{alone['behaviours'][name]['test_accuracy']:.1%}"] if alone is not None else [])
        lines.append("| " + " | ".join([
            name, f"{b['test_accuracy']:.1%}", *beside, f"{b['majority_baseline']:.1%}", f"{b['tau']:.3g}",
            svm_label(b),
            f"{b['n_relevant']} ({thesis.TABLE_6_2.get(name, (None, '-'))[1]})", f"{b['share_of_features']:.2%}",
            f"{k['distance']} / {k['phi']} / {k['theta']}"]) + " |")
    accs = [b["test_accuracy"] for b in r["behaviours"].values()]
    linear_mean = np.mean([b["linear"]["test_accuracy"] for b in r["behaviours"].values()]) if linear else None
    made = (f"`afford explore --env {run.get('environment')} --trials {run.get('n_trials')} --seed "
            f"{run.get('run_seed')} --out {info.get('store')}`")
    how = "from the trials and their mirror images" if mirrored else "from the trials alone"
    lines += ["", f"*{r['train']:,} training and {r['test']:,} held-out trials of the {run.get('n_trials', 0):,}-trial "
              f"store {made}, learned {how}; mean held-out accuracy {np.mean(accs):.1%} (thesis: "
              f"~{thesis.ACCURACY:.0%})"
              + (f", the linear SVMs of the same run {linear_mean:.1%}" if linear_mean is not None else "")
              + f"; learned by `{info.get('command', 'afford learn')}`."
              + (f" From the trials alone (`{alone.get('command', 'afford learn --no-mirror')}`): mean "
                 f"{np.mean([b['test_accuracy'] for b in alone['behaviours'].values()]):.1%}." if alone is not None
                 else "") + "*"]
    return "\n".join(lines)


def economy_table(model: AffordanceModel, behaviour: str = "move-forward") -> str:
    """The README's perceptual-economy table of one behaviour, beside the thesis's figures."""
    e = model.perceptual_economy(behaviour)
    L = model.layout
    rows = [("scanner rows", f"{e['scan_rows']} of {L.beam_rows}", e["scan_saved"],
             thesis.ECONOMY["scan_saved"]),
            ("grids computed", f"{e['grids']} of the {e['band_grids']} in that band", e["grids_saved"],
             thesis.ECONOMY["grids_saved"]),
            ("features read", f"{e['features']} of the {e['features_on_grids']} on those grids", e["features_saved"],
             thesis.ECONOMY["features_saved"])]
    return "\n".join(["| level | needed | saved | thesis |", "| --- | --- | --- | --- |"]
                     + [f"| {a} | {b} | {c:.1%} | {d:.1%} |" for a, b, c, d in rows])


def compare_classifiers(X: np.ndarray, y: np.ndarray, Xt: np.ndarray, yt: np.ndarray, relevant: np.ndarray,
                        seed: int = 0) -> dict[str, dict[str, float]]:
    """Test accuracy and fit / predict seconds of the classifiers a user would try, on the relevant
    features (standardised), and of the linear SVM on every feature without selection; the SVMs and
    the regression at their default C of 1, the trees as diagnostics.reference_learner."""
    from sklearn.linear_model import LogisticRegression
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import SVC, LinearSVC

    from afford.learning.diagnostics import reference_learner

    candidates = {
        "LinearSVC (liblinear), relevant features": (LinearSVC(dual="auto", max_iter=20000), relevant),
        "SVC linear kernel (libsvm, the thesis's), relevant features": (SVC(kernel="linear"), relevant),
        "SVC RBF kernel, relevant features": (SVC(kernel="rbf", gamma="scale"), relevant),
        "logistic regression, relevant features": (LogisticRegression(max_iter=5000), relevant),
        "gradient-boosted trees, relevant features": (reference_learner(seed), relevant),
        "LinearSVC, all features (no selection)": (LinearSVC(dual="auto", max_iter=20000), None),
    }
    out: dict[str, dict[str, float]] = {}
    for name, (clf, cols) in candidates.items():
        A, At = (X, Xt) if cols is None else (X[:, cols], Xt[:, cols])
        model = make_pipeline(StandardScaler(), clf)
        t = time.perf_counter()
        model.fit(A, y)
        fit_s = time.perf_counter() - t
        t = time.perf_counter()
        pred = model.predict(At)
        out[name] = {"test_accuracy": float(np.mean(pred == yt)), "fit_s": fit_s,
                     "predict_s": time.perf_counter() - t, "features": float(A.shape[1])}
    return out


def save_relevant_grids(model: AffordanceModel, path: str | Path) -> Path:
    """Figure 6.5: each behaviour's relevant grids (dark) on the 30 x 30 grid of the range image."""
    names = list(model.behaviours)
    fig, axes = subplots(1, len(names), figsize=(2.2 * len(names), 2.6), squeeze=False)
    L = model.layout
    for ax, name in zip(axes[0], names, strict=True):
        img = np.zeros((L.grid_rows, L.grid_cols))
        for g in model.relevant_grids(name):
            img[divmod(g, L.grid_cols)] = 1.0
        ax.imshow(img, cmap="Greys", vmin=0, vmax=1)
        ax.set_title(name, fontsize=8)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle("relevant grids per behaviour (dark), range image seen from the robot", fontsize=9)
    return save_figure(fig, path, dpi=110, bbox_inches="tight")


def save_tau_curves(model: AffordanceModel, path: str | Path) -> Path:
    """Figures 6.3 and 6.4: cross-validated accuracy and relevant-feature count against tau."""
    fig, (acc_ax, n_ax) = subplots(1, 2, figsize=(10, 3.6))
    for name, m in model.behaviours.items():
        curve = m.curve()
        taus = [c["tau"] for c in curve]
        line = acc_ax.plot(taus, [c["cv_accuracy"] for c in curve], marker=".", label=name)[0]
        acc_ax.axvline(m.tau, color=line.get_color(), linewidth=0.6, linestyle=":")
        n_ax.plot(taus, [c["n_relevant"] for c in curve], marker=".", color=line.get_color())
    acc_ax.set_xlabel("tau (ReliefF weight threshold)")
    acc_ax.set_ylabel("cross-validated accuracy")
    acc_ax.legend(fontsize=7)
    n_ax.set_xlabel("tau")
    n_ax.set_ylabel("relevant features (mean over folds)")
    n_ax.set_yscale("log")
    fig.suptitle("choosing tau per behaviour (dotted: chosen), cf. Figures 6.3 and 6.4", fontsize=9)
    return save_figure(fig, path, dpi=110, bbox_inches="tight")


def diagnostics_lines(results: dict[str, Any]) -> list[str]:
    """The report's section on why each accuracy is what it is (see afford.learning.diagnostics)."""
    rows = results["behaviours"]
    if not any(r.get("diagnostics") for r in rows.values()):
        return []
    noise = results.get("noise_ceiling") or {}
    lines = ["## Why the accuracy is what it is (held-out trials)", "",
             "Borderline: outcomes within 5% and 10% of the success threshold (of those simulated to the end), and "
             "the share a shortcut cut short. Noise ceiling: 1 - the share of trials whose outcome flips when "
             f"every object moves {noise.get('shift_m', 0.001) * 1000:g} mm, the robot turns "
             f"{noise.get('turn_deg', 0.1):g} degrees or the solver gets another seed "
             f"({noise.get('trials', 0)} test trials; - when not measured).", "",
             "| behaviour | accuracy | noise ceiling | within 5% | within 10% | cut short | errors near the "
             "threshold | errors: touched nothing / blocked / pushed through | calibration error |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for name, r in rows.items():
        d = r.get("diagnostics", {})
        b = d.get("borderline", {})
        a = d.get("error_anatomy", {})
        ceiling = (noise.get("ceiling") or {}).get(name)
        anatomy = " / ".join(f"{a[k]['errors']} of {a[k]['of']}" for k in ("touched nothing", "blocked",
                                                                             "pushed through") if k in a)
        lines.append(f"| {name} | {r['test_accuracy']:.1%} | {f'{ceiling:.1%}' if ceiling is not None else '-'} | "
                     f"{b.get('within_5pct', float('nan')):.1%} | {b.get('within_10pct', float('nan')):.1%} | "
                     f"{b.get('cut_short', float('nan')):.1%} | {d.get('borderline_error_share', float('nan')):.0%} | "
                     f"{anatomy} | {d.get('calibration_error', float('nan')):.3f} |")
    if any(r.get("learning_curve") for r in rows.values()):
        sizes = [p["train"] for p in next(r["learning_curve"] for r in rows.values() if r.get("learning_curve"))]
        lines += ["", "Learning curve (held-out accuracy against training trials):", "",
                  "| behaviour | " + " | ".join(f"{n:,}" for n in sizes) + " |",
                  "| --- |" + " --- |" * len(sizes)]
        for name, r in rows.items():
            lines.append(f"| {name} | " + " | ".join(f"{p['test_accuracy']:.1%}" for p in r.get("learning_curve", []))
                         + " |")
    lines += ["", "![reliability and learning curve](diagnostics.png)", ""]
    return lines


def write_report(model: AffordanceModel, results: dict[str, Any], folder: str | Path) -> Path:
    """model/, report.md, relevant_grids.png, tau_curves.png and results.json in folder."""
    out = Path(folder)
    model.save(out / "model")
    save_relevant_grids(model, out / "relevant_grids.png")
    save_tau_curves(model, out / "tau_curves.png")
    save_diagnostics(results, out / "diagnostics.png")
    (out / "results.json").write_text(json.dumps(results, indent=1))
    lines = [f"# Learning report: {results['trials']} trials ({results['train']} train, {results['test']} test)", "",
             "| behaviour | test accuracy | majority baseline | thesis (Fig. 6.2) | tau | thesis tau | SVM | relevant "
             "features | thesis (Table 6.2) | share | distance / phi / theta |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for name, r in results["behaviours"].items():
        acc = f"{r['test_accuracy']:.1%}" if r["test_accuracy"] is not None else "-"
        base = f"{r['majority_baseline']:.1%}" if r["majority_baseline"] is not None else "-"
        k = r["relevant_kinds"]
        lines.append(f"| {name} | {acc} | {base} | ~{thesis.ACCURACY:.0%} | {r['tau']:.4g} | {r['thesis_tau']} | "
                     f"{svm_label(r)} | "
                     f"{r['n_relevant']} | {r['thesis_n_relevant']} | {r['share_of_features']:.2%} | "
                     f"{k['distance']} / {k['phi']} / {k['theta']} |")
    lines += ["", "![relevant grids](relevant_grids.png)", "", "![tau curves](tau_curves.png)", "",
              "## Relevant angle intervals (degrees; thesis, move-forward: phi [80, 180], theta [-20, 20])", "",
              "| behaviour | phi | theta |", "| --- | --- | --- |"]
    for name, r in results["behaviours"].items():
        a = r["relevant_angles_deg"]

        def fmt(runs: list[list[float]]) -> str:
            return ", ".join(f"[{lo:g}, {hi:g}]" for lo, hi in runs) or "-"

        lines.append(f"| {name} | {fmt(a['phi'])} | {fmt(a['theta'])} |")
    lines += ["",
              "## Perceptual economy (section 6.2; thesis for move-forward: "
              f"{thesis.ECONOMY['scan_saved']:.1%} of scanning, {thesis.ECONOMY['grids_saved']:.0%} of grids, "
              f"{thesis.ECONOMY['features_saved']:.0%} of features saved)", "",
              "| behaviour | scan rows | scanning saved | grids / in band | grids saved | features / on grids | "
              "features saved |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for name, r in results["behaviours"].items():
        e = r["perceptual_economy"]
        lines.append(f"| {name} | {e['scan_rows']} | {e['scan_saved']:.1%} | {e['grids']} / {e['band_grids']} | "
                     f"{e['grids_saved']:.1%} | {e['features']} / {e['features_on_grids']} | "
                     f"{e['features_saved']:.1%} |")
    lines.append("")
    lines += diagnostics_lines(results)
    if results.get("stages"):
        lines += ["## Stages (seconds; peak resident memory of this process and its workers)", "",
                  "| stage | seconds | peak memory |", "| --- | --- | --- |"]
        for stage, r in results["stages"].items():
            lines.append(f"| {stage} | {r['seconds']:.1f} | {r['peak_rss_mb']:,.0f} MB |")
        lines.append("")
    if results.get("svm_comparison"):
        lines += [f"## Classifiers compared (test accuracy; fit / predict seconds; trained on "
                  f"{results.get('comparison_train', results['train'])} of the training trials)", ""]
        for name, rows in results["svm_comparison"].items():
            lines += [f"### {name}", "", "| classifier | features | test accuracy | fit s | predict s |",
                      "| --- | --- | --- | --- | --- |"]
            for clf, r in rows.items():
                lines.append(f"| {clf} | {int(r['features'])} | {r['test_accuracy']:.1%} | {r['fit_s']:.3f} | "
                             f"{r['predict_s']:.4f} |")
            lines.append("")
    (out / "report.md").write_text("\n".join(lines))
    return out
