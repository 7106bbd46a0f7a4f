"""Learning every behaviour's affordance at once (Algorithm 1's learning phase): for each, the
AffordanceClassifier whose tau, C and penalty score best in cross-validation on the training
trials, as GridSearchCV over them would choose, made fast; or, with ``kernel="rbf"``, the SVM
with a Gaussian (RBF) kernel, its C and gamma chosen jointly with tau on the same folds.

What makes it fast sits here, behind that choice: the behaviours share their folds, one ReliefF
distance pass serves all the trials, every fold and every behaviour (relieff_folds, no fold's
features copied), each fold's SVM fits for every candidate run together on worker processes with
only the columns they need, and the held-out decisions those fits make calibrate the chosen
model's probabilities (Platt scaling), so calibration costs no fit of its own. The candidates are
scored on at most SEARCH_TRIALS of the trials, and with a Mirror each pair of twins is learned
once, from the trials and their mirror images.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from afford.learning.classifier import (
    MAX_SHARE,
    check_svm_grid,
    default_taus,
    fit_rbf_svm,
    kept,
    platt_scaling,
    svm_parts,
)

# The search's grid and scoring (re-exported: the search's defaults are named from here).
from afford.learning.grid import DEFAULT_CS as DEFAULT_CS
from afford.learning.grid import DEFAULT_KERNEL as DEFAULT_KERNEL
from afford.learning.grid import DEFAULT_PENALTIES as DEFAULT_PENALTIES
from afford.learning.grid import DEFAULT_RBF as DEFAULT_RBF
from afford.learning.grid import SEARCH_TRIALS as SEARCH_TRIALS
from afford.learning.grid import RBFGrid as RBFGrid
from afford.learning.grid import candidates as candidates
from afford.learning.grid import final_fit, fold_scores, kernel_fold_scores
from afford.learning.model import KERNELS, BehaviourModel
from afford.learning.symmetry import Mirror
from afford.resources import Stages


def _outcomes_needed(n_neighbors: int, cv: int) -> int:
    """The fewest trials of each outcome ReliefF's k neighbours and the folds need."""
    return max(n_neighbors + 1, cv)


def _check_outcomes(y: npt.NDArray[np.bool_], behaviour: str, n_neighbors: int, cv: int) -> None:
    counts = np.bincount(y.astype(int), minlength=2)
    if counts.min() == 0:
        raise ValueError(f"{behaviour}: every training trial {'succeeded' if y.all() else 'failed'}; "
                         "learning needs both outcomes")
    need = _outcomes_needed(n_neighbors, cv)
    if counts.min() < need:
        raise ValueError(f"{behaviour}: only {counts.min()} training trials "
                         f"{'succeeded' if counts[1] < counts[0] else 'failed'}; n_neighbors = {n_neighbors} "
                         f"and {cv} folds need at least {need} of each outcome")


def parallel_fits(n_jobs: int, tasks: int, return_as: str = "list") -> Any:
    """Runs ``tasks`` SVM fits on processes (liblinear holds the GIL): n_jobs of them (-1 every
    core), never more than there are tasks; a single task runs here, its data not copied out.
    Arrays over 1 MB reach the processes memory-mapped, not copied (joblib's max_nbytes)."""
    import os

    from joblib import Parallel

    workers = (os.cpu_count() or 1) if n_jobs < 0 else max(1, n_jobs)
    return Parallel(n_jobs=min(workers, max(1, tasks)), prefer="processes", return_as=return_as, max_nbytes="1M")


def learn_behaviour(X: npt.NDArray[Any], y: npt.NDArray[Any], behaviour: str, n_neighbors: int = 10,
                    taus: npt.ArrayLike | None = None, cv: int = 5, Cs: Sequence[float] = DEFAULT_CS,
                    penalties: Sequence[str] = DEFAULT_PENALTIES, n_jobs: int = 1, seed: int = 0,
                    n_samples: int | None = None, max_share: float | None = MAX_SHARE,
                    search_trials: int | None = SEARCH_TRIALS, kernel: str = "linear",
                    rbf: RBFGrid = DEFAULT_RBF) -> BehaviourModel:
    """Learns one behaviour from (X, y): ReliefF, tau, C and penalty (with the RBF kernel also
    gamma) by cross-validation, the final SVM and its calibration. Raises as learn_behaviours."""
    return learn_behaviours(X, {behaviour: y}, n_neighbors=n_neighbors, taus=taus, cv=cv, Cs=Cs, penalties=penalties,
                            n_jobs=n_jobs, seed=seed, n_samples=n_samples, max_share=max_share,
                            search_trials=search_trials, kernel=kernel, rbf=rbf)[behaviour]


def learn_behaviours(X: npt.NDArray[Any], outcomes: Mapping[str, npt.ArrayLike], n_neighbors: int = 10,
                     taus: npt.ArrayLike | None = None, cv: int = 5, Cs: Sequence[float] = DEFAULT_CS,
                     penalties: Sequence[str] = DEFAULT_PENALTIES, n_jobs: int = 1, seed: int = 0,
                     progress: bool = False, n_samples: int | None = None, max_share: float | None = MAX_SHARE,
                     stages: Stages | None = None, mirror: Mirror | None = None,
                     search_trials: int | None = SEARCH_TRIALS, kernel: str = "linear",
                     rbf: RBFGrid = DEFAULT_RBF, linear_models: dict[str, BehaviourModel] | None = None
                     ) -> dict[str, BehaviourModel]:
    """Learns every behaviour whose outcomes on the trials X are given: the AffordanceClassifier
    whose (tau, C, penalty) scores best in cross-validation, as GridSearchCV over
    ``candidates(taus, Cs, penalties)`` with the same folds would choose (ties: the first, so the
    larger tau and the smaller C), refitted on all of X and calibrated on the folds' held-out
    decisions.

    The folds are shared by all behaviours, stratified on the behaviour with the fewest trials of
    its rarer outcome (one behaviour alone: on its own outcomes); a behaviour left without one
    outcome in some fold's training part is learned on folds of its own. ReliefF is refitted on
    each fold's training part, so the accuracy that picks the candidate never saw the fold it is
    measured on.

    Parameters
    ----------
    taus
        The thresholds tried (default: default_taus of each behaviour's weights on all of X, up
        to max_share of the features).
    Cs, penalties
        The SVM's C values and penalties tried.
    n_samples
        Algorithm 2's m, the trials ReliefF samples (None: all of them, each once); each fold
        samples those it holds.
    max_share
        The largest share of the features tau may keep (default the thesis's 1.1%; None: the
        top 10% of the positively weighted ones).
    mirror
        Learn from each trial's mirror image too (afford.learning.symmetry): every behaviour's
        training trials are the trials and their mirror images, labelled by its twin's outcomes;
        a trial and its mirror image always fall in the same fold. ReliefF runs on the trials
        alone, and a behaviour's weights are the mean of its own and its twin's mirrored. Of each
        pair of twins the first named is learned, and the other is its mirror image
        (Mirror.model). Every behaviour's twin must be among the outcomes.
    search_trials
        The cross-validation runs on the first search_trials trials (None: all of them); ReliefF's
        weights on all trials and the final SVM use every one.
    kernel
        "linear" (the thesis's SVM) or "rbf": after the linear search, the RBF-kernel SVM's
        candidates ``rbf`` (C, gamma and the taus around the linear best) are scored on the same
        folds, and the best of them is the behaviour's model, calibrated on its held-out
        decisions. The linear candidates stay in each model's cv_curve.
    linear_models
        With the RBF kernel, a dict to receive the linear SVMs of the same search too (each at its
        best linear candidate, refitted and calibrated the same way): the thesis's form, beside.
    stages
        Where to record the seconds and peak memory of the stages ``relieff``, ``search``,
        ``final_fit`` (the linear SVMs) and, with the RBF kernel, ``kernel_search`` and
        ``kernel_final_fit``: the linear pipeline's time is that of the others.

    Raises
    ------
    ValueError
        Naming the behaviour: when its outcomes are not one per row of X or hold one class, or a
        class has fewer trials than n_neighbors + 1 or than the folds; or X holds NaN or infinite
        values.
    """
    from sklearn.model_selection import StratifiedKFold

    X = np.ascontiguousarray(X)
    if X.ndim != 2:
        raise ValueError(f"X must be 2-D (trials, features), got shape {X.shape}")
    if not outcomes:
        raise ValueError("no behaviour to learn: outcomes is empty")
    check_svm_grid(Cs, penalties)
    if kernel not in KERNELS:
        raise ValueError(f"kernel must be one of {', '.join(KERNELS)}, got {kernel!r}")
    names = list(outcomes)
    ys = {name: np.asarray(outcomes[name], dtype=bool) for name in names}
    for name, y in ys.items():
        if y.shape != (X.shape[0],):
            raise ValueError(f"{name}: outcomes must be one per trial, shape ({X.shape[0]},), got {y.shape}")
    if not np.isfinite(X).all():
        raise ValueError(f"{', '.join(names)}: the features hold NaN or infinite values")
    for name, y in ys.items():
        _check_outcomes(y, name, n_neighbors, cv)
    if mirror is not None:
        missing = [mirror.twins.get(n, n) for n in names if mirror.twins.get(n) not in ys]
        if missing:
            raise ValueError(f"learning from mirror images needs each behaviour's twin: no outcomes for "
                             f"{', '.join(sorted(set(missing)))}")
        if X.shape[1] != mirror.permutation.size:
            raise ValueError(f"learning from mirror images needs trials of {mirror.permutation.size} features (the "
                             f"layout mirrored), got X of shape {X.shape}")
    stages = stages if stages is not None else Stages()
    Y = np.stack([ys[name] for name in names])
    rarest = names[int(np.argmin([min(y.sum(), (~y).sum()) for y in Y]))]
    scored = X.shape[0] if search_trials is None else min(X.shape[0], int(search_trials))
    if scored < 2 * cv:
        raise ValueError(f"search_trials must leave at least {2 * cv} trials for {cv} folds, got {search_trials}")
    need = _outcomes_needed(n_neighbors, cv)
    if any(min(y[:scored].sum(), (~y[:scored]).sum()) < need for y in ys.values()):
        scored = X.shape[0]  # too few of an outcome among the first ones: the search scores every trial
    folds = list(StratifiedKFold(n_splits=cv, shuffle=True, random_state=seed).split(np.zeros(scored),
                                                                                     ys[rarest][:scored]))
    # A behaviour left without one outcome in some fold's training part is learned on folds of its own.
    # (With mirror images, a behaviour and its twin together.)
    alone = [n for n in names if any(len(np.unique(ys[n][train])) < 2 for train, _ in folds)]
    if mirror is not None:
        alone = [n for n in names if n in alone or mirror.twins[n] in alone]
    shared = [n for n in names if n not in alone]
    models: dict[str, BehaviourModel] = {}
    for name in alone:
        if name not in models:
            group = [name] if mirror is None else list(dict.fromkeys([name, mirror.twins[name]]))
            models.update(learn_behaviours(X, {n: ys[n] for n in group}, n_neighbors, taus, cv, Cs, penalties,
                                           n_jobs, seed, progress, n_samples, max_share, stages, mirror,
                                           search_trials, kernel, rbf, linear_models))
    if not shared:
        return {name: models[name] for name in names}
    Y = np.stack([ys[name] for name in shared])

    with stages("relieff"):
        weights, fold_weights = _relieff_with_progress(
            X, Y, [np.sort(train) for train, _ in folds], n_neighbors, n_samples, seed, n_jobs,
            progress, f"ReliefF: {X.shape[0]} trials and {cv} folds, {len(shared)} behaviours")
    n = X.shape[0]
    if mirror is not None:
        # Weights from the trials and their mirror images; the search learns one of each pair of
        # twins, on both, a trial and its mirror image in the same fold.
        def symmetric(w: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
            by_name = dict(zip(shared, w, strict=True))
            return np.stack([mirror.weights(by_name, name) for name in shared])

        weights, fold_weights = symmetric(weights), [symmetric(w) for w in fold_weights]
        learned = mirror.leaders(shared)
        rows = [shared.index(name) for name in learned]
        weights, fold_weights = weights[rows], [w[rows] for w in fold_weights]
        Y = np.stack([np.concatenate([ys[name], ys[mirror.twins[name]]]) for name in learned])
        folds = [(np.concatenate([tr, tr + n]), np.concatenate([te, te + n])) for tr, te in folds]
    else:
        learned = shared
    max_features = None if max_share is None else max(1, int(max_share * X.shape[1]))
    tau_grids = [np.unique(np.asarray(taus if taus is not None else default_taus(w, max_features=max_features),
                                      dtype=np.float64))[::-1] for w in weights]  # descending: fewest features first
    grids = [candidates(t, Cs, penalties) for t in tau_grids]
    keep_of = [[int(np.flatnonzero(t == c["tau"])[0]) for c in g] for t, g in zip(tau_grids, grids, strict=True)]

    from joblib import delayed
    from tqdm.auto import tqdm

    # Every (behaviour, fold) with all its candidates' fits, on n_jobs processes; each task
    # carries only the columns its largest feature set needs.
    with stages("search"):
        keeps = [[kept(fold_weights[f][b], tau) for tau in tau_grids[b]] for b in range(len(learned))
                 for f in range(cv)]
        columns = [np.unique(np.concatenate(k)) for k in keeps]
        tasks = [(b, f) for b in range(len(learned)) for f in range(cv)]
        n_fits = sum(len(grids[b]) for b, _ in tasks)
        bar = tqdm(total=len(tasks), desc=f"search: {n_fits} SVM fits for tau, C and penalty", unit="fold",
                   disable=not progress, leave=False)
        results = []
        for r in parallel_fits(n_jobs, len(tasks), return_as="generator")(
                delayed(fold_scores)(_columns(X, columns[i], mirror), Y[b], folds[f][0], folds[f][1],
                                      [np.searchsorted(columns[i], k) for k in keeps[i]], grids[b], keep_of[b],
                                      seed)
                for i, (b, f) in enumerate(tasks)):
            results.append(r)
            bar.update(1)
        bar.close()
    rows_scored = np.sort(np.concatenate([test for _, test in folds]))  # every fold's held-out rows
    scores = [np.zeros((cv, len(g))) for g in grids]
    sizes = [np.zeros((cv, len(g))) for g in grids]
    held_out = [np.zeros((len(g), Y.shape[1])) for g in grids]  # every candidate's held-out decisions
    for i, (b, f) in enumerate(tasks):
        scores[b][f], held_out[b][:, folds[f][1]] = results[i]
        sizes[b][f] = [keeps[i][k].size for k in keep_of[b]]
    chosen = []
    for b in range(len(learned)):
        mean = np.mean(scores[b], axis=0)
        best = int(np.argmax(mean))  # the first best, as GridSearchCV's
        c = grids[b][best]
        chosen.append((c, kept(weights[b], c["tau"]), platt_scaling(held_out[b][best][rows_scored],
                                                                   Y[b][rows_scored])))
    curves = [[{**g, "n_relevant": float(s), "cv_accuracy": float(a)}
               for g, s, a in zip(grids[b], sizes[b].mean(axis=0), scores[b].mean(axis=0), strict=True)]
              for b in range(len(learned))]
    linear_chosen = list(chosen)
    if kernel == "rbf":
        # The kernel's candidates at the linear best tau and its neighbours in the grid, on the same
        # folds and columns; the best of them replaces the linear choice.
        k_taus = []
        for b, (c, _, _) in enumerate(chosen):
            at = int(np.flatnonzero(tau_grids[b] == c["tau"])[0])
            k_taus.append(tau_grids[b][max(0, at - rbf.neighbours):at + rbf.neighbours + 1])
        k_grids = [rbf.candidates(t) for t in k_taus]
        k_keep_of = [[int(np.flatnonzero(tau_grids[b] == c["tau"])[0]) for c in g] for b, g in enumerate(k_grids)]
        with stages("kernel_search"):
            bar = tqdm(total=len(tasks), desc=f"kernel search: {sum(len(k_grids[b]) for b, _ in tasks)} RBF SVM "
                       "fits for tau, C and gamma", unit="fold", disable=not progress, leave=False)
            k_results = []
            for r in parallel_fits(n_jobs, len(tasks), return_as="generator")(
                    delayed(kernel_fold_scores)(_columns(X, columns[i], mirror), Y[b], folds[f][0], folds[f][1],
                                                 [np.searchsorted(columns[i], k) for k in keeps[i]], k_grids[b],
                                                 k_keep_of[b])
                    for i, (b, f) in enumerate(tasks)):
                k_results.append(r)
                bar.update(1)
            bar.close()
        for b in range(len(learned)):
            k_scores, k_sizes = np.zeros((cv, len(k_grids[b]))), np.zeros((cv, len(k_grids[b])))
            k_held = np.zeros((len(k_grids[b]), Y.shape[1]))
            for i, (bb, f) in enumerate(tasks):
                if bb == b:
                    k_scores[f], k_held[:, folds[f][1]] = k_results[i]
                    k_sizes[f] = [keeps[i][k].size for k in k_keep_of[b]]
            best = int(np.argmax(k_scores.mean(axis=0)))
            c = k_grids[b][best]
            chosen[b] = (c, kept(weights[b], c["tau"]), platt_scaling(k_held[best][rows_scored], Y[b][rows_scored]))
            curves[b] += [{**g, "n_relevant": float(s), "cv_accuracy": float(a)}
                          for g, s, a in zip(k_grids[b], k_sizes.mean(axis=0), k_scores.mean(axis=0), strict=True)]
    with stages("final_fit"):
        linear = linear_chosen if kernel == "linear" or linear_models is not None else []
        linear_finals = [svm_parts(f) for f in parallel_fits(n_jobs, len(linear))(
            delayed(final_fit)(_columns(X, relevant, mirror), Y[b], c["C"], c["penalty"], seed)
            for b, (c, relevant, _) in enumerate(linear))]
    if kernel == "rbf":
        with stages("kernel_final_fit"):
            kernel_finals = parallel_fits(n_jobs, len(chosen))(
                delayed(fit_rbf_svm)(_columns(X, relevant, mirror), Y[b], c["C"], c["gamma_scale"])
                for b, (c, relevant, _) in enumerate(chosen))

    def model(b: int, name: str, rbf_model: bool) -> BehaviourModel:
        c, relevant, calibration = chosen[b] if rbf_model else linear_chosen[b]
        common = dict(behaviour=name, tau=c["tau"], relevant=relevant.astype(np.int64),
                      weights=np.asarray(weights[b], dtype=np.float64), C=c["C"], calibration=calibration,
                      cv_curve=curves[b])
        if rbf_model:
            mean, scale, gamma, support, dual, intercept = kernel_finals[b]
            return BehaviourModel(mean=mean, scale=scale, coef=np.zeros(0), intercept=intercept, kernel="rbf",
                                  gamma=gamma, support=support, dual=dual, **common)
        mean, scale, coef, intercept = linear_finals[b]
        return BehaviourModel(mean=mean, scale=scale, coef=coef, intercept=intercept, penalty=c["penalty"],
                              **common)

    outputs = [(models, kernel == "rbf")]
    if kernel == "rbf" and linear_models is not None:
        outputs.append((linear_models, False))
    for into, rbf_model in outputs:
        for b, name in enumerate(learned):
            into[name] = model(b, name, rbf_model)
            if mirror is not None and mirror.twins[name] != name:
                into[mirror.twins[name]] = mirror.model(into[name])
    return {name: models[name] for name in names}


def _columns(X: npt.NDArray[Any], columns: npt.NDArray[np.intp], mirror: Mirror | None) -> npt.NDArray[Any]:
    """The columns of the trials' features, and with a mirror under them the same columns of the
    trials' mirror images (2n rows)."""
    if mirror is None:
        return np.asarray(X[:, columns])
    return np.concatenate([X[:, columns], mirror.features(X, columns)])


def _relieff_with_progress(X: npt.NDArray[Any], Y: npt.NDArray[Any],
                           subsets: list[npt.NDArray[np.intp]], n_neighbors: int, n_samples: int | None, seed: int,
                           n_jobs: int, progress: bool, desc: str
                           ) -> tuple[npt.NDArray[np.float64], list[npt.NDArray[np.float64]]]:
    """relieff_folds, with a bar (share of the work done, and the time left) fed by the kernel's
    own counter from another thread while it runs."""
    from afford.learning.relieff import relieff_folds

    if not progress:
        return relieff_folds(X, Y, subsets, n_neighbors, n_samples, seed, n_jobs)
    import threading

    from tqdm.auto import tqdm

    from afford._core import ReliefFProgress

    counter = ReliefFProgress()
    stop = threading.Event()
    bar = tqdm(total=1000, desc=desc, leave=False,
               bar_format="{desc}: {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}]")

    def poll() -> None:
        while not stop.wait(0.25):
            if counter.total:
                bar.n = min(1000, int(1000 * counter.done / counter.total))
                bar.refresh()

    watcher = threading.Thread(target=poll, daemon=True)
    watcher.start()
    try:
        return relieff_folds(X, Y, subsets, n_neighbors, n_samples, seed, n_jobs,
                             progress=counter)
    finally:
        stop.set()
        watcher.join()
        bar.close()
