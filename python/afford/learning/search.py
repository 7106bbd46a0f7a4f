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

:class:`~afford.learning.learner.AffordanceLearner` is this search as a scikit-learn estimator.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

from afford.learning.classifier import AffordanceClassifier

# The search's settings, grid and scoring (re-exported: the search's defaults are named from here).
from afford.learning.grid import DEFAULT_CS as DEFAULT_CS
from afford.learning.grid import DEFAULT_KERNEL as DEFAULT_KERNEL
from afford.learning.grid import DEFAULT_PENALTIES as DEFAULT_PENALTIES
from afford.learning.grid import DEFAULT_RBF as DEFAULT_RBF
from afford.learning.grid import SEARCH_TRIALS as SEARCH_TRIALS
from afford.learning.grid import RBFGrid as RBFGrid
from afford.learning.grid import SearchConfig as SearchConfig
from afford.learning.grid import candidates as candidates
from afford.learning.grid import final_fit, fold_scores, kernel_fold_scores
from afford.learning.relieff import relieff_folds_shown
from afford.learning.stored import StoredFeatures
from afford.learning.svm import default_taus, fit_rbf_svm, kept, kernel_fit, platt_scaling, svm_parts
from afford.learning.symmetry import Mirror
from afford.resources import Stages

#: A chosen candidate: its hyper-parameters, the features it keeps on all the trials, and the
#: calibration its held-out decisions give.
Choice = tuple[dict[str, Any], npt.NDArray[np.intp], tuple[float, float]]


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


def learn_behaviour(X: npt.NDArray[Any], y: npt.NDArray[Any], behaviour: str, config: SearchConfig | None = None,
                    **settings: Any) -> AffordanceClassifier:
    """Learns one behaviour from (X, y): ReliefF, tau, C and penalty (with the RBF kernel also
    gamma) by cross-validation, the final SVM and its calibration. ``settings`` are
    SearchConfig's; raises as learn_behaviours."""
    return learn_behaviours(X, {behaviour: y}, config, **settings)[behaviour]


def learn_behaviours(X: npt.NDArray[Any], outcomes: Mapping[str, npt.ArrayLike], config: SearchConfig | None = None,
                     *, progress: bool = False, stages: Stages | None = None,
                     linear_models: dict[str, AffordanceClassifier] | None = None, **settings: Any
                     ) -> dict[str, AffordanceClassifier]:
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
    config
        The search's settings (SearchConfig: the thresholds, C values, penalties, kernel, folds,
        mirror, jobs and seed); ``settings`` replace some of them by name, e.g. ``cv=3``.
        With a Mirror, every behaviour's training trials are the trials and their mirror images,
        labelled by its twin's outcomes; a trial and its mirror image always fall in the same fold.
        ReliefF runs on the trials alone, and a behaviour's weights are the mean of its own and its
        twin's mirrored. Of each pair of twins the first named is learned, and the other is its
        mirror image (Mirror.model). Every behaviour's twin must be among the outcomes. With the
        RBF kernel the linear candidates stay in each model's ``cv_curve_``.
    progress
        Show the stages' progress bars.
    stages
        Where to record the seconds and peak memory of the stages ``relieff``, ``search``,
        ``final_fit`` (the linear SVMs) and, with the RBF kernel, ``kernel_search`` and
        ``kernel_final_fit``: the linear pipeline's time is that of the others.
    linear_models
        With the RBF kernel, a dict to receive the linear SVMs of the same search too (each at its
        best linear candidate, refitted and calibrated the same way): the thesis's form, beside.

    Raises
    ------
    ValueError
        Naming the behaviour: when its outcomes are not one per row of X or hold one class, or a
        class has fewer trials than n_neighbors + 1 or than the folds; or X holds NaN or infinite
        values; or a setting is out of its range.
    TypeError
        For a setting SearchConfig does not have.
    """
    if config is not None and not isinstance(config, SearchConfig):
        raise TypeError(f"config must be a SearchConfig, got {type(config).__name__} (the settings are keywords: "
                        "learn_behaviours(X, outcomes, cv=3, ...))")
    config = dataclasses.replace(config if config is not None else SearchConfig(), **settings)
    X, ys = _checked(X, outcomes, config)
    names = list(ys)
    folds, scored = _folds(ys, X.shape[0], config, X.head_rows if isinstance(X, StoredFeatures) else None)
    # A behaviour left without one outcome in some fold's training part is learned on folds of its own.
    # (With mirror images, a behaviour and its twin together.)
    mirror = config.mirror
    alone = [n for n in names if any(len(np.unique(ys[n][train])) < 2 for train, _ in folds)]
    if mirror is not None:
        alone = [n for n in names if n in alone or mirror.twins[n] in alone]
    models: dict[str, AffordanceClassifier] = {}
    for name in alone:
        if name not in models:
            group = [name] if mirror is None else list(dict.fromkeys([name, mirror.twins[name]]))
            models.update(learn_behaviours(X, {n: ys[n] for n in group}, config, progress=progress, stages=stages,
                                           linear_models=linear_models))
    shared = [n for n in names if n not in alone]
    if shared:
        search = _Search(X, ys, shared, folds, scored, config, stages if stages is not None else Stages(), progress)
        search.run(models, linear_models)
    return {name: models[name] for name in names}


def _checked(X: npt.NDArray[Any], outcomes: Mapping[str, npt.ArrayLike], config: SearchConfig
             ) -> tuple[npt.NDArray[Any], dict[str, npt.NDArray[np.bool_]]]:
    """X, contiguous, and each behaviour's outcomes as booleans, checked against each other and
    the settings."""
    stored = isinstance(X, StoredFeatures)  # finiteness: checked as ReliefF streams them
    if not stored:
        X = np.ascontiguousarray(X)
    if X.ndim != 2:
        raise ValueError(f"X must be 2-D (trials, features), got shape {X.shape}")
    if not outcomes:
        raise ValueError("no behaviour to learn: outcomes is empty")
    names = list(outcomes)
    ys = {name: np.asarray(outcomes[name], dtype=bool) for name in names}
    for name, y in ys.items():
        if y.shape != (X.shape[0],):
            raise ValueError(f"{name}: outcomes must be one per trial, shape ({X.shape[0]},), got {y.shape}")
    if not stored and not np.isfinite(X).all():
        raise ValueError(f"{', '.join(names)}: the features hold NaN or infinite values")
    for name, y in ys.items():
        _check_outcomes(y, name, config.n_neighbors, config.cv)
    mirror = config.mirror
    if mirror is not None:
        missing = [mirror.twins.get(n, n) for n in names if mirror.twins.get(n) not in ys]
        if missing:
            raise ValueError(f"learning from mirror images needs each behaviour's twin: no outcomes for "
                             f"{', '.join(sorted(set(missing)))}")
        if X.shape[1] != mirror.permutation.size:
            raise ValueError(f"learning from mirror images needs trials of {mirror.permutation.size} features (the "
                             f"layout mirrored), got X of shape {X.shape}")
    return X, ys


def _folds(ys: dict[str, npt.NDArray[np.bool_]], n: int, config: SearchConfig, held: int | None = None
           ) -> tuple[list[tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]], int]:
    """The shared folds over the first ``scored`` trials (search_trials, or every trial when too
    few of an outcome are among the first ones), stratified on the behaviour with the fewest
    trials of its rarer outcome; and ``scored``, at most ``held`` (the trials in memory, when the
    rest are left in a store)."""
    from sklearn.model_selection import StratifiedKFold

    cv = config.cv
    names = list(ys)
    rarest = names[int(np.argmin([min(y.sum(), (~y).sum()) for y in ys.values()]))]
    scored = n if config.search_trials is None else min(n, int(config.search_trials))
    if scored < 2 * cv:
        raise ValueError(f"search_trials must leave at least {2 * cv} trials for {cv} folds, got "
                         f"{config.search_trials}")
    need = _outcomes_needed(config.n_neighbors, cv)
    if any(min(y[:scored].sum(), (~y[:scored]).sum()) < need for y in ys.values()):
        scored = n  # too few of an outcome among the first ones: the search scores every trial
    if held is not None and scored > held:
        raise ValueError(f"the search scores its candidates on the first {scored} trials, and only {held} are held in "
                         "memory: too few of an outcome among them")
    folds = list(StratifiedKFold(n_splits=cv, shuffle=True, random_state=config.seed).split(np.zeros(scored),
                                                                                            ys[rarest][:scored]))
    return folds, scored


def _curve(grid: list[dict[str, Any]], sizes: npt.NDArray[np.float64], scores: npt.NDArray[np.float64]
           ) -> list[dict[str, Any]]:
    """Each candidate with its mean relevant count and cross-validated accuracy over the folds."""
    return [{**g, "n_relevant": float(s), "cv_accuracy": float(a)}
            for g, s, a in zip(grid, sizes.mean(axis=0), scores.mean(axis=0), strict=True)]


class _Search:
    """The search over the behaviours that share the folds: their ReliefF weights on all the trials
    and on each fold, the linear candidates (and the kernel's) scored on every fold, and the final
    SVMs. One instance learns once (run).

    The candidates are scored on the first ``scored`` trials (``Xs``, ``Ys``: their features, and
    their outcomes with their mirror images'); ReliefF's weights and the final SVMs use every
    trial (``X``, ``Y``), which may be left in a store (StoredFeatures: its weights streamed, its
    columns read when the finals need them)."""

    def __init__(self, X: npt.NDArray[Any] | StoredFeatures, ys: dict[str, npt.NDArray[np.bool_]], shared: list[str],
                 folds: list[tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]], scored: int, config: SearchConfig,
                 stages: Stages, progress: bool) -> None:
        self.X, self.ys, self.shared, self.folds, self.config = X, ys, shared, folds, config
        self.stages, self.progress = stages, progress
        self.mirror = config.mirror
        self.Xs: npt.NDArray[Any] = X.head[:scored] if isinstance(X, StoredFeatures) else X

    def run(self, models: dict[str, AffordanceClassifier],
            linear_models: dict[str, AffordanceClassifier] | None) -> None:
        """Learns the shared behaviours into ``models`` (and their linear SVMs into
        ``linear_models``, with the RBF kernel)."""
        self._weights()
        self._grids()
        chosen, self.curves = self._linear_search()
        linear_chosen = list(chosen)
        if self.config.kernel == "rbf":
            chosen = self._kernel_search(chosen)
        rbf = self.config.kernel == "rbf"
        linear = self._linear_finals(linear_chosen if not rbf or linear_models is not None else [])
        kernel = self._kernel_finals(chosen) if rbf else []
        outputs = [(models, chosen if rbf else linear_chosen, kernel if rbf else linear)]
        if rbf and linear_models is not None:
            outputs.append((linear_models, linear_chosen, linear))
        for into, picks, finals in outputs:
            for b, name in enumerate(self.learned):
                into[name] = self._model(b, name, picks[b], finals[b])
                if self.mirror is not None and self.mirror.twins[name] != name:
                    into[self.mirror.twins[name]] = self.mirror.model(into[name])

    def _weights(self) -> None:
        """ReliefF's weights of the shared behaviours on all the trials and on each fold's training
        part; with a mirror, of the behaviours learned (one of each pair of twins) from the trials
        and their mirror images, their outcomes (2n) and folds (a trial and its image together)."""
        X, shared, mirror, cfg = self.X, self.shared, self.mirror, self.config
        Y = np.stack([self.ys[name] for name in shared])
        n, ns = X.shape[0], self.Xs.shape[0]
        with self.stages("relieff"):
            subsets = [np.sort(train) for train, _ in self.folds]
            if isinstance(X, StoredFeatures):  # every trial's weights streamed, the folds' on the scored trials
                weights = X.relieff(Y, cfg.n_neighbors, cfg.n_samples, cfg.seed, cfg.n_jobs, self.progress,
                                    f"ReliefF: {n} trials streamed, {len(shared)} behaviours")
                fold_weights = relieff_folds_shown(self.Xs, Y[:, :ns], subsets, dataclasses.replace(
                    cfg, n_samples=None), self.progress, f"ReliefF: {cfg.cv} folds of {ns} trials")[1]
            else:
                weights, fold_weights = relieff_folds_shown(
                    X, Y, subsets, cfg, self.progress,
                    f"ReliefF: {n} trials and {cfg.cv} folds, {len(shared)} behaviours")
        if mirror is not None:
            # Weights from the trials and their mirror images; the search learns one of each pair of
            # twins, on both, a trial and its mirror image in the same fold.
            def symmetric(w: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
                by_name = dict(zip(shared, w, strict=True))
                return np.stack([mirror.weights(by_name, name) for name in shared])

            weights, fold_weights = symmetric(weights), [symmetric(w) for w in fold_weights]
            self.learned = mirror.leaders(shared)
            rows = [shared.index(name) for name in self.learned]
            weights, fold_weights = weights[rows], [w[rows] for w in fold_weights]
            Y = np.stack([np.concatenate([self.ys[name], self.ys[mirror.twins[name]]]) for name in self.learned])
            Ys = np.stack([np.concatenate([self.ys[name][:ns], self.ys[mirror.twins[name]][:ns]])
                           for name in self.learned])
            self.folds = [(np.concatenate([tr, tr + ns]), np.concatenate([te, te + ns])) for tr, te in self.folds]
        else:
            self.learned = shared
            Ys = Y[:, :ns]
        self.weights, self.fold_weights, self.Y, self.Ys = weights, fold_weights, Y, Ys

    def _grids(self) -> None:
        """Each learned behaviour's taus (descending: fewest features first) and linear candidates;
        each (behaviour, fold) task's kept features per tau and the columns they need."""
        cfg, cv = self.config, self.config.cv
        max_features = None if cfg.max_share is None else max(1, int(cfg.max_share * self.X.shape[1]))
        self.tau_grids = [np.unique(np.asarray(cfg.taus if cfg.taus is not None
                                               else default_taus(w, max_features=max_features),
                                               dtype=np.float64))[::-1] for w in self.weights]
        self.grids = [candidates(t, cfg.Cs, cfg.penalties) for t in self.tau_grids]
        self.keep_of = [self._tau_index(b, g) for b, g in enumerate(self.grids)]
        self.keeps = [[kept(self.fold_weights[f][b], tau) for tau in self.tau_grids[b]]
                      for b in range(len(self.learned)) for f in range(cv)]
        self.columns = [np.unique(np.concatenate(k)) for k in self.keeps]
        self.tasks = [(b, f) for b in range(len(self.learned)) for f in range(cv)]
        self.rows_scored = np.sort(np.concatenate([test for _, test in self.folds]))  # every fold's held-out rows

    def _tau_index(self, b: int, grid: list[dict[str, Any]]) -> list[int]:
        """Where each candidate's tau is in behaviour b's tau grid."""
        return [int(np.flatnonzero(self.tau_grids[b] == c["tau"])[0]) for c in grid]

    def _scored(self, score: Any, grids: list[list[dict[str, Any]]], keep_of: list[list[int]], desc: str,
                *extra: Any) -> list[Any]:
        """Every (behaviour, fold) task's scores and held-out decisions for all its candidates, on
        the processes; each task carries only the columns its largest feature set needs."""
        from joblib import delayed
        from tqdm.auto import tqdm

        bar = tqdm(total=len(self.tasks), desc=desc, unit="fold", disable=not self.progress, leave=False)
        results = []
        for r in parallel_fits(self.config.n_jobs, len(self.tasks), return_as="generator")(
                delayed(score)(_columns(self.Xs, self.columns[i], self.mirror), self.Ys[b], self.folds[f][0],
                               self.folds[f][1], [np.searchsorted(self.columns[i], k) for k in self.keeps[i]],
                               grids[b], keep_of[b], *extra)
                for i, (b, f) in enumerate(self.tasks)):
            results.append(r)
            bar.update(1)
        bar.close()
        return results

    def _best(self, b: int, grid: list[dict[str, Any]], results: list[Any], keep_of: list[int]
              ) -> tuple[Choice, list[dict[str, Any]]]:
        """Behaviour b's first best candidate of ``grid`` (GridSearchCV's), calibrated on its
        held-out decisions, and the grid's curve."""
        cv = self.config.cv
        scores, sizes = np.zeros((cv, len(grid))), np.zeros((cv, len(grid)))
        held_out = np.zeros((len(grid), self.Ys.shape[1]))  # every candidate's held-out decisions
        for i, (bb, f) in enumerate(self.tasks):
            if bb == b:
                scores[f], held_out[:, self.folds[f][1]] = results[i]
                sizes[f] = [self.keeps[i][k].size for k in keep_of]
        best = int(np.argmax(np.mean(scores, axis=0)))  # the first best, as GridSearchCV's
        c = grid[best]
        rows = self.rows_scored
        return (c, kept(self.weights[b], c["tau"]), platt_scaling(held_out[best][rows], self.Ys[b][rows])), \
            _curve(grid, sizes, scores)

    def _linear_search(self) -> tuple[list[Choice], list[list[dict[str, Any]]]]:
        n_fits = sum(len(self.grids[b]) for b, _ in self.tasks)
        with self.stages("search"):
            results = self._scored(fold_scores, self.grids, self.keep_of,
                                   f"search: {n_fits} SVM fits for tau, C and penalty", self.config.seed)
        picks = [self._best(b, self.grids[b], results, self.keep_of[b]) for b in range(len(self.learned))]
        return [c for c, _ in picks], [curve for _, curve in picks]

    def _kernel_search(self, chosen: list[Choice]) -> list[Choice]:
        """The kernel's candidates at the linear best tau and its neighbours in the grid, on the
        same folds and columns; the best of them replaces the linear choice, and the curves gain
        them."""
        rbf = self.config.rbf
        k_grids = []
        for b, (c, _, _) in enumerate(chosen):
            at = int(np.flatnonzero(self.tau_grids[b] == c["tau"])[0])
            k_grids.append(rbf.candidates(self.tau_grids[b][max(0, at - rbf.neighbours):at + rbf.neighbours + 1]))
        k_keep_of = [self._tau_index(b, g) for b, g in enumerate(k_grids)]
        n_fits = sum(len(k_grids[b]) for b, _ in self.tasks)
        with self.stages("kernel_search"):
            results = self._scored(kernel_fold_scores, k_grids, k_keep_of,
                                   f"kernel search: {n_fits} RBF SVM fits for tau, C and gamma")
        out = []
        for b in range(len(self.learned)):
            choice, curve = self._best(b, k_grids[b], results, k_keep_of[b])
            out.append(choice)
            self.curves[b] += curve
        return out

    def _prefetch(self, chosen: list[Choice]) -> None:
        """With the trials left in a store, every final fit's columns read in one pass."""
        if isinstance(self.X, StoredFeatures) and chosen:
            columns = np.concatenate([relevant for _, relevant, _ in chosen])
            if self.mirror is not None:
                columns = np.concatenate([columns, self.mirror.permutation[columns]])
            self.X.prefetch(columns)

    def _linear_finals(self, chosen: list[Choice]) -> list[Any]:
        from joblib import delayed

        self._prefetch(chosen)
        with self.stages("final_fit"):
            return [svm_parts(f) for f in parallel_fits(self.config.n_jobs, len(chosen))(
                delayed(final_fit)(_columns(self.X, relevant, self.mirror), self.Y[b], c["C"], c["penalty"],
                                   self.config.seed)
                for b, (c, relevant, _) in enumerate(chosen))]

    def _kernel_finals(self, chosen: list[Choice]) -> list[Any]:
        from joblib import delayed

        self._prefetch(chosen)
        # Nystroem's fits hold 2.3 GB each at 96,000 rows (fit_nystroem_svm): one at a time.
        jobs = 1 if kernel_fit("rbf", self.Y.shape[1]) == "nystroem" else self.config.n_jobs
        with self.stages("kernel_final_fit"):
            return list(parallel_fits(jobs, len(chosen))(
                delayed(fit_rbf_svm)(_columns(self.X, relevant, self.mirror), self.Y[b], c["C"], c["gamma_scale"])
                for b, (c, relevant, _) in enumerate(chosen)))

    def _model(self, b: int, name: str, choice: Choice, final: Any) -> AffordanceClassifier:
        """Behaviour b's fitted classifier: the chosen candidate's hyper-parameters, refitted on
        every trial, with its calibration, the ReliefF weights and the curve of every candidate."""
        c, relevant, calibration = choice
        cfg = self.config
        params = dict(behaviour=name, tau=c["tau"], C=c["C"], n_neighbors=cfg.n_neighbors, n_samples=cfg.n_samples,
                      random_state=cfg.seed, n_jobs=cfg.n_jobs)
        state = dict(relevant_=relevant.astype(np.int64), feature_importances_=np.asarray(self.weights[b],
                                                                                          dtype=np.float64),
                     calibration_=calibration, cv_curve_=self.curves[b])
        if c.get("kernel") == "rbf":
            mean, scale, gamma, support, dual, intercept = final
            return AffordanceClassifier.fitted_from(
                {**params, "kernel": "rbf", "gamma_scale": c["gamma_scale"]}, mean_=mean, scale_=scale,
                coef_=np.zeros(0), intercept_=intercept, gamma_=gamma, support_vectors_=support, dual_coef_=dual,
                **state)
        mean, scale, coef, intercept = final
        return AffordanceClassifier.fitted_from({**params, "penalty": c["penalty"]}, mean_=mean, scale_=scale,
                                                coef_=coef, intercept_=intercept, **state)


def _columns(X: npt.NDArray[Any] | StoredFeatures, columns: npt.NDArray[np.intp], mirror: Mirror | None
             ) -> npt.NDArray[Any]:
    """The columns of the trials' features, and with a mirror under them the same columns of the
    trials' mirror images (2n rows)."""
    if mirror is None:
        return np.asarray(X[:, columns])
    if isinstance(X, StoredFeatures):
        return np.concatenate([X[:, columns], X[:, mirror.permutation[columns]]])
    return np.concatenate([X[:, columns], mirror.features(X, columns)])
