"""What ``afford learn`` runs: learning from an exploration store (``learn_repository``), its
diagnostics, and its report beside the thesis (Figure 6.2, Table 6.2, Figure 6.5): test accuracy
next to the majority baseline, tau and relevant features, relevant grids as an image."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from joblib import delayed

from afford import thesis
from afford._moved import moved
from afford.exploration import Repository
from afford.exploration.provenance import robot_from_plain
from afford.learning.model import AffordanceModel
from afford.learning.search import DEFAULT_KERNEL, SearchConfig, learn_behaviours, parallel_fits
from afford.learning.stored import StoredFeatures, held_rows, stream_weights, streamed
from afford.learning.svm import kernel_fit
from afford.learning.symmetry import Mirror, mirror_behaviour
from afford.perception.feature_layout import layout_json
from afford.resources import Stages

#: The classifier comparison trains on at most this many training trials (the lowest-numbered:
#: trials are independent draws, so any of them are a fair sample): libsvm's fits grow faster
#: than n^2, and the thesis learned from 2,000.
COMPARE_MAX_TRAIN = 2000

#: What learn_repository also asks of the held-out trials, and by default: the classifier
#: comparison (for these behaviours; True all, False none), the learning curve (fractions of the
#: training trials) and the noise ceiling (over the first N test trials).
CHECKS: dict[str, Any] = {"compare": ("move-forward",), "curve": (), "noise_trials": 0}


class Trials(NamedTuple):
    """The trials of one learning: the behaviours named and those read (with their twins, when
    learning from mirror images), the train and test trials, their features and outcomes."""

    names: list[str]
    read: list[str]
    train: np.ndarray
    test: np.ndarray
    X: Any  # the training trials' features: an array, or StoredFeatures left in the store
    ys: dict[str, np.ndarray]
    Xt: np.ndarray
    yts: dict[str, np.ndarray]


def learn_repository(repo: Repository, behaviours: Sequence[str] | None = None, *, n_train: int | None = None,
                     n_test: int | None = None, split: tuple[np.ndarray, np.ndarray] | None = None,
                     mirror: bool = True, clean: bool = True, progress: bool = False, stream: bool | None = None,
                     **options: Any
                     ) -> tuple[AffordanceModel, dict[str, Any]]:
    """Learns every (or the named) behaviour on a train split of the store and tests it on the rest.

    Why so many parameters: each is one of ``afford learn``'s choices (the split, the mirror images,
    the clean models, the bars, streaming), and the search's settings come as keywords besides.

    Parameters
    ----------
    n_train, n_test, split
        The train and test trials: ``split`` as two arrays of trial indices, or drawn by
        Repository.split (default two thirds to train, the rest to test).
    mirror
        Every behaviour also learns from the training trials' mirror images
        (afford.learning.symmetry), reading its twin's outcomes from the store where it was not
        named.
    clean
        With a store that records ``blocking_contact``, every behaviour also learns whether it
        stays clean (touches nothing that stays put), the same way (ReliefF, tau, C and penalty on
        the same folds, calibrated), tested on the same trials: the model's ``clean``.
    stream
        Leave the training trials' features in the store (StoredFeatures) instead of reading them
        into memory: ReliefF streams them (Algorithm 2's ``n_samples`` m, by default
        STREAM_SAMPLES, sampled among the training trials, their neighbours among all), the
        search holds only the trials it scores (the first ``search_trials``), and the final fits
        read only their columns. None (default): when the features would take more than
        STREAM_ABOVE_BYTES. The training trials are then taken in store order, and the learning
        curve (``curve``) is refused.
    options
        The search's settings, SearchConfig's fields by name (``cv``, ``Cs``, ``penalties``,
        ``n_samples``, ``max_share``, ``kernel``, ``rbf``, ``n_jobs``, ``seed``, ...; ``kernel``
        defaults to DEFAULT_KERNEL, the one that won on held-out trials, and with ``kernel="rbf"``
        the linear SVMs of the same search are tested too, each behaviour's results holding them
        as ``linear``); ``seed`` also draws the split. And what the held-out trials are also asked
        (CHECKS): ``compare``, the classifier comparison (compare_classifiers, on at most
        COMPARE_MAX_TRAIN training trials) for every behaviour (True), none (False) or the named
        ones (by default move-forward); ``curve``, fractions of the training trials to learn on
        too, for the learning curve; ``noise_trials`` N, the noise ceiling over the first N test
        trials.

    Returns
    -------
    The model, and the results: per behaviour its held-out accuracy, choices and diagnostics
    (afford.learning.diagnostics), and each stage's seconds and peak memory (``stages``).

    Raises
    ------
    ValueError
        When the store's feature layout is not this afford's, a behaviour is unknown, or a split
        or a behaviour's outcomes cannot be learned from (see learn_behaviours); with ``mirror``,
        when the store's scanner is not symmetric or a twin was not stored (Mirror.of).
    TypeError
        For an option that is neither a search setting nor one of CHECKS.
    """
    checks, config = _settings(options)
    names = _names(repo, behaviours)
    train, test = _split(repo, n_train, n_test, split, config.seed)
    config = dataclasses.replace(config, mirror=_mirror(repo, names) if mirror else None)
    read = list(config.mirror.twins) if config.mirror is not None else names
    stages = Stages()
    stream = streamed(stream, len(train) * int(repo.features().shape[1]) * 4, checks, config)
    with stages("read"):
        if stream:
            train = np.sort(train)
            trials = Trials(names, read, train, test, StoredFeatures(repo, train, held_rows(config)),
                            repo.successes(read, train), *repo.datasets(names, test))
        else:
            trials = Trials(names, read, train, test, *repo.datasets(read, train), *repo.datasets(names, test))
    if stream and clean and "blocking_contact" in repo.array_names():
        with stages("relieff_stream"):  # success and clean outcomes in one stream, kept for the searches
            stream_weights(repo, trials.X, trials.ys, trials.read, config, progress)
    t = time.perf_counter()
    linear: dict[str, Any] = {}
    models = learn_behaviours(trials.X, trials.ys, config, progress=progress, stages=stages,
                              linear_models=linear if config.kernel != "linear" else None)
    models = {name: models[name] for name in names}
    seconds = (time.perf_counter() - t) / len(names)  # learned together: the share of each
    results: dict[str, Any] = {"trials": len(repo), "train": int(len(train)), "test": int(len(test)),
                               "learning_s": time.perf_counter() - t, "n_samples": config.n_samples,
                               "max_share": config.max_share, "mirror": config.mirror is not None,
                               "kernel": config.kernel, "streamed": stream, "behaviours": {}}
    with stages("test"):
        predictions = {name: models[name].predict(trials.Xt) if len(test) else np.zeros(0, dtype=bool)
                       for name in names}
    held_out(results, trials, models, linear, predictions, seconds, config.mirror is not None)
    compared = checks["compare"]
    compared = [n for n in names if n in compared] if not isinstance(compared, bool) else names if compared else []
    if compared and len(test):
        with stages("comparison"):
            compare(results, trials, models, compared, config)
    clean_models = learn_clean(repo, trials, results, stages, config, progress) if clean else {}
    with stages("diagnostics"):
        diagnose(repo, trials, models, predictions, results)
    if checks["curve"] and len(test):
        with stages("curve"):
            learning_curve(results, trials, checks["curve"], config)
    if checks["noise_trials"] > 0 and len(test):
        with stages("noise_ceiling"):
            results["noise_ceiling"] = noise_of(repo, names, test[:checks["noise_trials"]], config.n_jobs)
    model = AffordanceModel(models, clean=clean_models, info=model_info(repo, train, test, config))
    for name in names:  # what each behaviour perceives
        results["behaviours"][name].update(relevant_kinds=model.relevant_kinds(name),
                                           relevant_grids=len(model.relevant_grids(name)),
                                           perceptual_economy=model.perceptual_economy(name),
                                           relevant_angles_deg=model.relevant_angles(name))
    if stream:  # reads of every training trial's features: ReliefF's three, and the fits' columns
        results["store_passes"] = trials.X.passes
    model.info["results"] = results_kept(results, config.kernel)
    results["stages"] = stages.as_json()
    results["peak_rss_mb"] = stages.peak_rss_mb()
    results["seconds"] = sum(r["seconds"] for r in results["stages"].values())
    return model, results


def _settings(options: dict[str, Any]) -> tuple[dict[str, Any], SearchConfig]:
    """learn_repository's options as the checks of the held-out trials and the search's settings."""
    checks = {**CHECKS, **{k: options.pop(k) for k in list(options) if k in CHECKS}}
    if "mirror" in options:
        raise TypeError("mirror is learn_repository's own (True or False), not a search setting")
    return checks, SearchConfig(**{"kernel": DEFAULT_KERNEL, **options})


def _names(repo: Repository, behaviours: Sequence[str] | None) -> list[str]:
    """The behaviours to learn (default every one the store holds), checked against the store and
    its feature layout against this afford's."""
    stored, want = repo.attrs.get("feature_layout"), layout_json()
    if stored != want:
        raise ValueError(f"the store's features have layout {stored}, this afford learns on {want}")
    names = list(behaviours) if behaviours else repo.behaviour_names
    for b in names:
        repo.behaviour_index(b)  # KeyError naming the known ones
    return names


def _split(repo: Repository, n_train: int | None, n_test: int | None, split: tuple[np.ndarray, np.ndarray] | None,
           seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The train and test trials: the given split (checked not to overlap), or Repository.split's."""
    if split is not None:
        train, test = (np.asarray(s, dtype=np.int64) for s in split)
        if np.intersect1d(train, test).size:
            raise ValueError("the train and test trials overlap")
        return train, test
    return repo.split(n_train if n_train is not None else int(round(len(repo) * 2 / 3)), n_test, seed=seed)


def _mirror(repo: Repository, names: Sequence[str]) -> Mirror:
    """The mirror of the store's trials for these behaviours and their twins (which it must store)."""
    stored = repo.behaviour_names
    twins = [mirror_behaviour(b) for b in names]
    absent = sorted({t for t in twins if t not in stored})
    if absent:
        raise ValueError(f"learning from mirror images needs the twins' outcomes, and {repo.path} stores none "
                         f"for {', '.join(absent)}: pass --no-mirror to learn from the trials alone")
    try:
        return Mirror.of(dict.fromkeys([*names, *twins]), scanner=repo.attrs.get("scanner"))
    except ValueError as e:
        raise ValueError(f"{repo.path}: {e}; pass --no-mirror to learn from the trials alone") from None


def held_out(results: dict[str, Any], trials: Trials, models: dict[str, Any], linear: dict[str, Any],
             predictions: dict[str, np.ndarray], seconds: float, mirrored: bool = True) -> None:
    """Each behaviour's held-out accuracy beside the majority baseline and the thesis's choice,
    its own choices, and with the RBF kernel its linear SVM's accuracy, into results["behaviours"]."""
    X, test = trials.X, trials.test
    for name in trials.names:
        m, y, yt = models[name], trials.ys[name], trials.yts[name]
        pred = predictions[name]
        majority = bool(y.mean() >= 0.5)
        results["behaviours"][name] = {
            "test_accuracy": float(np.mean(pred == yt)) if len(test) else None,
            "majority_baseline": float(np.mean(yt == majority)) if len(test) else None,
            "tau": m.tau, "C": m.C, "penalty": m.penalty, "n_relevant": int(m.relevant_.size),
            "kernel": m.kernel, "gamma": getattr(m, "gamma_", None), "n_support": m.n_support_,
            "kernel_fit": kernel_fit(m.kernel, len(trials.train) * (2 if mirrored else 1)),
            "share_of_features": float(m.relevant_.size / X.shape[1]),
            "train_success_rate": float(y.mean()), "seconds": seconds,
            "thesis_tau": thesis.TABLE_6_2.get(name, (None, None))[0],
            "thesis_n_relevant": thesis.TABLE_6_2.get(name, (None, None))[1],
        }
    if linear and len(test):
        for name in trials.names:
            lm = linear[name]
            results["behaviours"][name]["linear"] = {
                "test_accuracy": float(np.mean(lm.predict(trials.Xt) == trials.yts[name])), "tau": lm.tau,
                "C": lm.C, "n_relevant": int(lm.relevant_.size)}


def compare(results: dict[str, Any], trials: Trials, models: dict[str, Any], compared: list[str],
            config: SearchConfig) -> None:
    """The classifier comparison of these behaviours (compare_classifiers on their relevant
    features, at most COMPARE_MAX_TRAIN training trials), into results["svm_comparison"]."""
    few = slice(0, min(len(trials.train), COMPARE_MAX_TRAIN))
    t = time.perf_counter()
    results["svm_comparison"] = dict(zip(compared, parallel_fits(config.n_jobs, len(compared))(
        delayed(compare_classifiers)(trials.X[few], trials.ys[name][few], trials.Xt, trials.yts[name],
                                     models[name].relevant_, config.seed)
        for name in compared), strict=True))
    results["comparison_s"] = time.perf_counter() - t
    results["comparison_train"] = few.stop


def learning_curve(results: dict[str, Any], trials: Trials, fractions: Sequence[float], config: SearchConfig) -> None:
    """Each behaviour's held-out accuracy learned on these fractions of the training trials (the
    first ones) and on all of them, into results["behaviours"][name]["learning_curve"]; a size
    with too few of an outcome is skipped, saying why (results["curve_skipped"])."""
    names, train = trials.names, trials.train
    for fraction in fractions:
        k = max(2 * config.cv, int(round(len(train) * fraction)))
        if k >= len(train):
            continue
        try:
            smaller = learn_behaviours(trials.X[:k], {n: trials.ys[n][:k] for n in trials.read}, config)
        except ValueError as e:  # too few of an outcome at this size: no point of the curve
            results.setdefault("curve_skipped", []).append({"train": k, "why": str(e)})
            continue
        for name in names:
            results["behaviours"][name].setdefault("learning_curve", []).append(
                {"train": k, "test_accuracy": float(np.mean(smaller[name].predict(trials.Xt) == trials.yts[name]))})
    for name in names:
        results["behaviours"][name].setdefault("learning_curve", []).append(
            {"train": int(len(train)), "test_accuracy": results["behaviours"][name]["test_accuracy"]})


def model_info(repo: Repository, train: np.ndarray, test: np.ndarray, config: SearchConfig) -> dict[str, Any]:
    """How the model was made, kept with it: the store, the split, its run and robot."""
    attrs = repo.attrs
    return {
        "store": str(repo.path), "train": train.tolist(), "test": test.tolist(), "seed": config.seed,
        # Whether the training trials' mirror images were learned from too (afford.learning.symmetry).
        "mirror": config.mirror is not None,
        # The store's run, enough to make it again (afford explore --env ENV --trials N --seed S).
        "store_run": {"environment": attrs["trial_config"]["environment"].get("name"), "n_trials": attrs["n_trials"],
                      "run_seed": attrs["run_seed"], "afford_version": attrs.get("afford_version")},
        # The robot and scanner the trials were made with: a model refuses to drive or perceive for others.
        "robot": attrs.get("robot"), "scanner": attrs.get("scanner")}


def results_kept(results: dict[str, Any], kernel: str) -> dict[str, Any]:
    """What the held-out trials said of the model, kept with it (the README's learning table)."""
    noise = results.get("noise_ceiling") or {}
    return {"train": results["train"], "test": results["test"], "behaviours": {
        name: {**{k: r[k] for k in ("test_accuracy", "majority_baseline", "tau", "C", "penalty", "n_relevant",
                                    "share_of_features", "relevant_kinds", "perceptual_economy")},
               **({k: r.get(k) for k in ("kernel", "gamma", "n_support", "kernel_fit")} if kernel != "linear" else {}),
               **({"linear": r["linear"]} if "linear" in r else {}),
               # Why the accuracy is what it is (the README's diagnostics table).
               "borderline": r.get("diagnostics", {}).get("borderline"),
               "borderline_error_share": r.get("diagnostics", {}).get("borderline_error_share"),
               "calibration_error": r.get("diagnostics", {}).get("calibration_error"),
               "noise_ceiling": (noise.get("ceiling") or {}).get(name),
               "learning_curve": r.get("learning_curve")}
        for name, r in results["behaviours"].items()}, "noise_trials": noise.get("trials", 0),
        "clean": results.get("clean")}


def learn_clean(repo: Repository, trials: Trials, results: dict[str, Any], stages: Stages, config: SearchConfig,
                progress: bool) -> dict[str, Any]:
    """The clean models: each behaviour's chance of touching nothing that stays put, learned from
    the store's ``blocking_contact`` like success (learn_behaviours with the same settings and
    mirror images) and tested on the test trials; results["clean"] says what was learned, or why
    nothing was (a store without the outcome, or too few of one of its values)."""
    if "blocking_contact" not in repo.array_names():
        results["clean"] = {"learned": False, "why": f"{repo.path} records no blocking_contact (made before it was "
                                                     "recorded): explore a new store for clean models"}
        return {}
    names, test, Xt = trials.names, trials.test, trials.Xt
    blocking, blocking_t = repo.read("blocking_contact", trials.train), repo.read("blocking_contact", test)
    ys = {n: ~blocking[:, repo.behaviour_index(n)] for n in trials.read}
    with stages("clean"):
        t = time.perf_counter()
        try:
            learned = learn_behaviours(trials.X, ys, config, progress=progress)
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
            "n_relevant": int(m.relevant_.size)}
    results["clean"] = out
    return {n: learned[n] for n in names}


def diagnose(repo: Repository, trials: Trials, models: dict[str, Any], predictions: dict[str, np.ndarray],
             results: dict[str, Any]) -> None:
    """Each behaviour's borderline shares, error anatomy and reliability on the test trials (whose
    predictions are given), into results["behaviours"][name]["diagnostics"]."""
    from afford.learning import diagnostics as dg

    names, Xt, yts, test = trials.names, trials.Xt, trials.yts, trials.test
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
        if models[name].calibration_ is not None:
            points = dg.reliability(models[name].predict_proba(Xt)[:, 1], y)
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
    from afford.resources import default_workers

    k = default_workers() if n_jobs < 1 else n_jobs  # processes, each re-simulating every k-th trial
    parts = [envs[i::k] for i in range(k) if envs[i::k]]
    done = parallel_fits(n_jobs, len(parts))(delayed(dg.noise_ceiling)(p, names, robot, seed) for p in parts)
    n = sum(d["trials"] for d in done)
    flips = {name: sum(d["flips"][name] for d in done) / n for name in names}  # counts, summed exactly
    return {"trials": n, "shift_m": done[0]["shift_m"], "turn_deg": done[0]["turn_deg"], "flip_share": flips,
            "ceiling": {name: 1.0 - f for name, f in flips.items()}}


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


#: The names moved to afford.report.learning (reports report; this module runs), importable from here
#: for one more release, with a DeprecationWarning.
_MOVED = (
    "save_diagnostics", "diagnostics_table", "svm_label", "learning_table", "info_learning_table",
    "economy_table", "save_relevant_grids", "save_tau_curves", "diagnostics_lines", "write_report",
)
__getattr__ = moved(__name__, dict.fromkeys(_MOVED, "afford.report.learning"))
