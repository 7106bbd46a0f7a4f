"""Per-behaviour affordance learning (Algorithm 1's learning phase, sections 5.3.1-5.3.2): ReliefF
weights, a threshold tau chosen by cross-validated accuracy of a linear SVM on the features it
keeps (Figures 5.11, 6.3, 6.4), and the final linear SVM, with standardisation inside.

ReliefF is refitted on each cross-validation fold's training part, so the accuracy that picks tau
never saw the fold it is measured on. Behaviours learned together (learn_behaviours) share their
folds, and with them ReliefF's pairwise distances: one distance pass per fold for all seven.

An :class:`AffordanceModel` holds every behaviour's relevant features, scaler and SVM weights, and
is saved as JSON + npz (no pickle) with a schema version and the feature layout it was learned on.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from afford._core import (
    FeatureKind,
    FeatureLayout,
    RangeImage,
    Robot,
    ScannerConfig,
    extract_features,
    extract_grid_features,
)
from afford.feature_layout import layout_json
from afford.resources import Stages

SCHEMA = "afford.affordance-model"
SCHEMA_VERSION = 1


@dataclass
class BehaviourModel:
    """One behaviour's learned perception: which features, and the linear SVM on them."""

    behaviour: str
    tau: float
    relevant: npt.NDArray[np.int64]        # feature indices (FeatureLayout order), ascending
    mean: npt.NDArray[np.float64]          # standardisation of the relevant features
    scale: npt.NDArray[np.float64]
    coef: npt.NDArray[np.float64]          # linear SVM on the standardised relevant features
    intercept: float
    weights: npt.NDArray[np.float64]       # ReliefF weights of every feature (training split)
    cv_curve: list[dict[str, float]] = field(default_factory=list)  # tau, n_relevant, cv_accuracy

    def decision(self, features: npt.NDArray[Any]) -> npt.NDArray[np.float64]:
        """Signed distance to the SVM's hyperplane (> 0: afforded) for full feature vectors (n, d) or (d,)."""
        X = np.atleast_2d(np.asarray(features, dtype=np.float64))[:, self.relevant]
        return np.asarray(((X - self.mean) / self.scale) @ self.coef + self.intercept)

    def predict(self, features: npt.NDArray[Any]) -> npt.NDArray[np.bool_]:
        return np.asarray(self.decision(features) > 0)


#: Stopping tolerance of the SVMs that only score a tau on a fold (LinearSVC's default, 1e-4, for
#: the final model): their accuracies pick tau, and a tenth of the precision halves their time
#: while leaving the accuracies as they were (a checked fold: the same to 0.25 points at 214, 548
#: and 900 features).
SELECTION_TOL = 1e-3


def _svm(C: float, seed: int = 0, tol: float = 1e-4) -> Any:
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import LinearSVC

    return make_pipeline(StandardScaler(), LinearSVC(C=C, dual="auto", tol=tol, max_iter=20000, random_state=seed))


#: The largest share of the features a behaviour's model keeps: the thesis's (section 6.2: "at
#: most, 1.1% of the whole feature set is found to be relevant"). The tau grid stops there, which
#: also bounds the cost of the fits that choose tau.
MAX_SHARE = 0.011


def default_taus(weights: npt.NDArray[np.float64], count: int = 12, max_features: int | None = None
                 ) -> npt.NDArray[np.float64]:
    """Thresholds from keeping the top ~5 features to the top 10% of those with positive weight,
    and to no more than max_features of them."""
    positive = np.sort(weights[weights > 0])[::-1]
    if positive.size == 0:
        return np.array([float(np.max(weights))])
    top = max(1, positive.size // 10 or positive.size)
    if max_features is not None:
        top = max(1, min(top, int(max_features)))
    keep = np.unique(np.geomspace(min(5, top), top, count).round().astype(int))
    return np.asarray([positive[min(k, positive.size) - 1] for k in keep], dtype=np.float64)


def _kept(weights: npt.NDArray[np.float64], tau: float) -> npt.NDArray[np.intp]:
    """The features of weight >= tau; the best one alone when none is."""
    keep = np.flatnonzero(weights >= tau)
    return keep if keep.size else np.array([int(np.argmax(weights))])


def _fold_scores(A: npt.NDArray[Any], y: npt.NDArray[np.bool_], train: npt.NDArray[np.intp],
                 test: npt.NDArray[np.intp], keeps: list[npt.NDArray[np.intp]], C: float, seed: int) -> list[float]:
    """Test accuracies on one fold of the SVMs trained on its training part, one per column subset
    of A (the features some tau keeps)."""
    out = []
    for keep in keeps:
        model = _svm(C, seed, SELECTION_TOL).fit(A[np.ix_(train, keep)], y[train])
        out.append(float(model.score(A[np.ix_(test, keep)], y[test])))
    return out


def _final_fit(A: npt.NDArray[Any], y: npt.NDArray[np.bool_], C: float, seed: int) -> Any:
    return _svm(C, seed).fit(A, y)


def _check_outcomes(y: npt.NDArray[np.bool_], behaviour: str, n_neighbors: int, cv: int) -> None:
    counts = np.bincount(y.astype(int), minlength=2)
    if counts.min() == 0:
        raise ValueError(f"{behaviour}: every training trial {'succeeded' if y.all() else 'failed'}; "
                         "learning needs both outcomes")
    need = max(n_neighbors + 1, cv)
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
                    taus: npt.ArrayLike | None = None, cv: int = 5, C: float = 1.0, n_jobs: int = 1,
                    seed: int = 0, n_samples: int | None = None, max_share: float | None = MAX_SHARE
                    ) -> BehaviourModel:
    """Learns one behaviour from (X, y): ReliefF, tau by cross-validation, the final SVM.

    Raises
    ------
    ValueError
        When y holds one class only, a class has fewer instances than n_neighbors + 1 or than
        the folds, or X holds NaN or infinite values.
    """
    return learn_behaviours(X, {behaviour: y}, n_neighbors=n_neighbors, taus=taus, cv=cv, C=C, n_jobs=n_jobs,
                            seed=seed, n_samples=n_samples, max_share=max_share)[behaviour]


def learn_behaviours(X: npt.NDArray[Any], outcomes: Mapping[str, npt.ArrayLike], n_neighbors: int = 10,
                     taus: npt.ArrayLike | None = None, cv: int = 5, C: float = 1.0, n_jobs: int = 1,
                     seed: int = 0, progress: bool = False, n_samples: int | None = None,
                     max_share: float | None = MAX_SHARE, stages: Stages | None = None) -> dict[str, BehaviourModel]:
    """Learns every behaviour whose outcomes on the trials X are given (ReliefF, tau by
    cross-validation, the final SVM, as learn_behaviour), with the cross-validation folds shared by
    all behaviours.

    The folds are stratified on the behaviour with the fewest trials of its rarer outcome (one
    behaviour alone: on its own outcomes). A behaviour left without one outcome in some fold's
    training part is learned on folds of its own. ReliefF is refitted on each fold's training part,
    so the accuracy that picks tau never saw the fold it is measured on; one pass of distances
    serves all the trials, every fold and every behaviour (relieff_folds), and no fold's features
    are copied. The SVM fits run on n_jobs processes.

    Parameters
    ----------
    n_samples
        Algorithm 2's m, the trials ReliefF samples (None: all of them, each once); each fold
        samples those it holds.
    max_share
        The largest share of the features tau may keep (default the thesis's 1.1%; None: the
        top 10% of the positively weighted ones).
    stages
        Where to record the seconds and peak memory of the stages ``relieff``, ``tau_search`` and
        ``final_fit``.

    Raises
    ------
    ValueError
        As learn_behaviour, naming the behaviour; or when an outcome array is not one per row of X.
    """
    from sklearn.model_selection import StratifiedKFold

    from afford.learning.relieff import relieff_folds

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
    if not np.isfinite(X).all():
        raise ValueError(f"{', '.join(names)}: the features hold NaN or infinite values")
    for name, y in ys.items():
        _check_outcomes(y, name, n_neighbors, cv)
    stages = stages if stages is not None else Stages()
    Y = np.stack([ys[name] for name in names])
    rarest = names[int(np.argmin([min(y.sum(), (~y).sum()) for y in Y]))]
    folds = list(StratifiedKFold(n_splits=cv, shuffle=True, random_state=seed).split(X, ys[rarest]))
    # A behaviour left without one outcome in some fold's training part is learned on folds of its own.
    alone = [n for n in names if any(len(np.unique(ys[n][train])) < 2 for train, _ in folds)]
    shared = [n for n in names if n not in alone]
    models: dict[str, BehaviourModel] = {}
    for name in alone:
        models.update(learn_behaviours(X, {name: ys[name]}, n_neighbors, taus, cv, C, n_jobs, seed, progress,
                                       n_samples, max_share, stages))
    if not shared:
        return {name: models[name] for name in names}
    Y = np.stack([ys[name] for name in shared])

    with stages("relieff"):
        weights, fold_weights = _relieff_with_progress(
            relieff_folds, X, Y, [np.sort(train) for train, _ in folds], n_neighbors, n_samples, seed, n_jobs,
            progress, f"ReliefF: {X.shape[0]} trials and {cv} folds, {len(shared)} behaviours")
    max_features = None if max_share is None else max(1, int(max_share * X.shape[1]))
    grids = [np.asarray(taus, dtype=np.float64) if taus is not None else default_taus(w, max_features=max_features)
             for w in weights]

    from joblib import delayed
    from tqdm.auto import tqdm

    # Every (behaviour, fold) with its taus' fits, on n_jobs processes; each task carries only the
    # columns its largest feature set needs.
    with stages("tau_search"):
        keeps = [[_kept(fold_weights[f][b], tau) for tau in grids[b]] for b in range(len(shared)) for f in range(cv)]
        columns = [np.unique(np.concatenate(k)) for k in keeps]
        tasks = [(b, f) for b in range(len(shared)) for f in range(cv)]
        bar = tqdm(total=len(tasks), desc="tau search: SVM fits per behaviour and fold", unit="fold",
                   disable=not progress, leave=False)
        results = []
        for r in parallel_fits(n_jobs, len(tasks), return_as="generator")(
                delayed(_fold_scores)(X[:, columns[i]], Y[b], folds[f][0], folds[f][1],
                                      [np.searchsorted(columns[i], k) for k in keeps[i]], C, seed)
                for i, (b, f) in enumerate(tasks)):
            results.append(r)
            bar.update(1)
        bar.close()
    scores = [np.zeros((cv, g.size)) for g in grids]
    sizes = [np.zeros((cv, g.size)) for g in grids]
    for i, (b, f) in enumerate(tasks):
        scores[b][f] = results[i]
        sizes[b][f] = [k.size for k in keeps[i]]
    chosen = []
    for b in range(len(shared)):
        mean = scores[b].mean(axis=0)
        best = int(np.flatnonzero(mean == mean.max())[np.argmax(grids[b][mean == mean.max()])])  # ties: larger tau
        chosen.append((float(grids[b][best]), _kept(weights[b], float(grids[b][best]))))
    with stages("final_fit"):
        finals = parallel_fits(n_jobs, len(chosen))(delayed(_final_fit)(X[:, relevant], Y[b], C, seed)
                                                    for b, (_, relevant) in enumerate(chosen))
    for b, name in enumerate(shared):
        tau, relevant = chosen[b]
        scaler, svm = finals[b].steps[0][1], finals[b].steps[1][1]
        models[name] = BehaviourModel(
            behaviour=name, tau=tau, relevant=relevant.astype(np.int64),
            mean=np.asarray(scaler.mean_, dtype=np.float64), scale=np.asarray(scaler.scale_, dtype=np.float64),
            coef=np.asarray(svm.coef_[0], dtype=np.float64), intercept=float(svm.intercept_[0]),
            weights=np.asarray(weights[b], dtype=np.float64),
            cv_curve=[{"tau": float(t), "n_relevant": float(s), "cv_accuracy": float(a)}
                      for t, s, a in zip(grids[b], sizes[b].mean(axis=0), scores[b].mean(axis=0), strict=True)])
    return {name: models[name] for name in names}


def _relieff_with_progress(relieff_folds: Any, X: npt.NDArray[Any], Y: npt.NDArray[Any],
                           subsets: list[npt.NDArray[np.intp]], n_neighbors: int, n_samples: int | None, seed: int,
                           n_jobs: int, progress: bool, desc: str
                           ) -> tuple[npt.NDArray[np.float64], list[npt.NDArray[np.float64]]]:
    """relieff_folds, with a bar (share of the work done, and the time left) fed by the kernel's
    own counter from another thread while it runs."""
    if not progress:
        return relieff_folds(X, Y, subsets, n_neighbors, n_samples, seed, n_jobs)  # type: ignore[no-any-return]
    import threading

    from tqdm.auto import tqdm

    from afford._core import ReliefFProgress

    counter = ReliefFProgress()
    stop = threading.Event()
    bar = tqdm(total=1000, desc=desc, unit="‰", leave=False, bar_format="{desc}: {percentage:3.0f}%|{bar}| "
               "[{elapsed}<{remaining}]")

    def poll() -> None:
        while not stop.wait(0.25):
            if counter.total:
                bar.n = min(1000, int(1000 * counter.done / counter.total))
                bar.refresh()

    watcher = threading.Thread(target=poll, daemon=True)
    watcher.start()
    try:
        return relieff_folds(X, Y, subsets, n_neighbors, n_samples, seed, n_jobs,  # type: ignore[no-any-return]
                             progress=counter)
    finally:
        stop.set()
        watcher.join()
        bar.close()


class AffordanceModel:
    """Every behaviour's learned perception, and the feature layout it reads."""

    def __init__(self, behaviours: dict[str, BehaviourModel], layout: FeatureLayout | None = None,
                 info: dict[str, Any] | None = None) -> None:
        self.behaviours = behaviours
        self.layout = layout if layout is not None else FeatureLayout()
        self.info = info or {}

    def predict(self, features: npt.NDArray[Any]) -> dict[str, npt.NDArray[np.bool_]]:
        """Afforded or not, per behaviour, for feature vectors (n, d) or (d,).

        Raises
        ------
        ValueError
            When the vectors are not of the model's layout size, or hold NaN.
        """
        F = np.atleast_2d(np.asarray(features))
        if F.shape[1] != self.layout.size:
            raise ValueError(f"feature vectors must have {self.layout.size} values (the model's layout), "
                             f"got {F.shape[1]}")
        if not np.isfinite(F).all():
            raise ValueError("feature vectors hold NaN or infinite values")
        return {name: m.predict(F) for name, m in self.behaviours.items()}

    def predict_image(self, image: RangeImage) -> dict[str, bool]:
        """Afforded or not, per behaviour, from a range image."""
        out = self.predict(np.asarray(extract_features(image, self.layout)))
        return {name: bool(v[0]) for name, v in out.items()}

    def relevant_grids(self, behaviour: str) -> list[int]:
        """Grids (grid_row * grid_cols + grid_col) holding a relevant feature of the behaviour."""
        cols = self.layout.grid_cols
        return sorted({(loc.grid_row * cols + loc.grid_col) for loc in
                       (self.layout.locate(int(i)) for i in self.behaviours[behaviour].relevant)})

    def relevant_kinds(self, behaviour: str) -> dict[str, int]:
        """How many relevant features are distances, phi bins and theta bins."""
        kinds = {"distance": 0, "phi": 0, "theta": 0}
        for i in self.behaviours[behaviour].relevant:
            k = self.layout.locate(int(i)).kind
            kinds["phi" if k == FeatureKind.PHI else "theta" if k == FeatureKind.THETA else "distance"] += 1
        return kinds

    def relevant_angles(self, behaviour: str) -> dict[str, list[list[float]]]:
        """The angle intervals (degrees) that the behaviour's relevant histogram bins cover, per
        channel: runs of adjacent relevant bins merged, e.g. {"phi": [[80, 180]], "theta": [[-20, 20]]}."""
        out: dict[str, list[list[float]]] = {}
        for channel, kind, span in (("phi", FeatureKind.PHI, 180.0), ("theta", FeatureKind.THETA, 360.0)):
            width = span / self.layout.bins
            bins = sorted({loc.bin for loc in (self.layout.locate(int(i)) for i in self.behaviours[behaviour].relevant)
                           if loc.kind == kind})
            runs: list[list[float]] = []
            for b in bins:
                lo = self.layout.bin_low_deg(kind, b)
                if runs and abs(runs[-1][1] - lo) < 1e-9:
                    runs[-1][1] = lo + width
                else:
                    runs.append([lo, lo + width])
            out[channel] = runs
        return out

    # ------------------------------------------------------------------ perceiving only what matters

    def grids_needed(self, behaviours: list[str] | None = None) -> list[int]:
        """The union of the behaviours' relevant grids (all behaviours by default)."""
        names = behaviours if behaviours is not None else list(self.behaviours)
        return sorted(set().union(*(self.relevant_grids(b) for b in names)))

    def scan_band(self, behaviours: list[str] | None = None) -> tuple[int, int]:
        """The beam rows [begin, end) of a full scan that the behaviours' relevant grids need (each
        grid row spans 2 x pixels_per_grid beam rows): the scanner's vertical range (sensor level)."""
        rows = [g // self.layout.grid_cols for g in self.grids_needed(behaviours)]
        per = 2 * self.layout.pixels_per_grid
        return min(rows) * per, (max(rows) + 1) * per

    def perceptual_economy(self, behaviour: str) -> dict[str, float]:
        """What the behaviour's perception saves at the thesis's three levels (section 6.2): the scan
        rows outside its band, the grids of that band it need not compute, and the features of its
        grids that the SVM does not read."""
        begin, end = self.scan_band([behaviour])
        per = 2 * self.layout.pixels_per_grid
        total_rows = self.layout.grid_rows * per
        band_grids = (end - begin) // per * self.layout.grid_cols
        grids = len(self.relevant_grids(behaviour))
        on_grids = grids * self.layout.per_grid
        n = int(self.behaviours[behaviour].relevant.size)
        return {"scan_rows": end - begin, "scan_saved": 1 - (end - begin) / total_rows,
                "grids": grids, "band_grids": band_grids, "grids_saved": 1 - grids / band_grids,
                "features": n, "features_on_grids": on_grids, "features_saved": 1 - n / on_grids}

    def predict_scan(self, robot: Robot, config: ScannerConfig | None = None,
                     behaviours: list[str] | None = None) -> dict[str, bool]:
        """Afforded or not, perceiving only what was learned relevant: the scanner sweeps only the
        behaviours' band, features are computed only on their grids, and only relevant features
        reach each SVM. Gives exactly what a full scan and full features would (same noise seed).
        """
        names = behaviours if behaviours is not None else list(self.behaviours)
        cfg = copy.copy(config) if config is not None else ScannerConfig()  # theirs is left as it was
        begin, end = self.scan_band(names)
        cfg.row_begin, cfg.row_end = begin, end
        grids = self.grids_needed(names)
        image = robot.scan(cfg)
        values = np.asarray(extract_grid_features(image, grids, self.layout))
        per = self.layout.per_grid
        full = np.zeros(self.layout.size, dtype=np.float32)  # only the computed grids are filled
        for k, g in enumerate(grids):
            full[g * per:(g + 1) * per] = values[k * per:(k + 1) * per]
        return {name: bool(self.behaviours[name].predict(full)[0]) for name in names}

    # ------------------------------------------------------------------ files

    def save(self, folder: str | Path) -> Path:
        """Writes model.json and model.npz into folder; returns it."""
        import afford

        out = Path(folder)
        out.mkdir(parents=True, exist_ok=True)
        arrays: dict[str, npt.NDArray[Any]] = {}
        meta: dict[str, Any] = {"schema": SCHEMA, "schema_version": SCHEMA_VERSION,
                                "afford_version": afford.__version__, "layout": layout_json(self.layout),
                                "info": self.info, "behaviours": {}}
        for k, (name, m) in enumerate(self.behaviours.items()):
            meta["behaviours"][name] = {"index": k, "tau": m.tau, "intercept": m.intercept,
                                        "n_relevant": int(m.relevant.size), "cv_curve": m.cv_curve}
            for key in ("relevant", "mean", "scale", "coef", "weights"):
                arrays[f"b{k}_{key}"] = getattr(m, key)
        (out / "model.json").write_text(json.dumps(meta, indent=1))
        plain: dict[str, Any] = arrays  # numbers only: load() reads with allow_pickle=False
        np.savez(out / "model.npz", **plain)
        return out

    @staticmethod
    def shipped() -> dict[str, Path]:
        """The models installed with the package, by name: ``complex`` was learned from 2,000 trials
        of the complex environment (Table 6.1), as `afford learn` reports it in the README."""
        root = Path(__file__).resolve().parent.parent / "models"
        return {p.parent.name: p.parent for p in sorted(root.glob("*/model.json"))}

    @classmethod
    def resolve(cls, name: str | Path) -> Path:
        """A model folder: an existing folder, or the name of a shipped model.

        Raises
        ------
        FileNotFoundError
            Naming the shipped models, when ``name`` is neither.
        """
        path = Path(name)
        if path.is_dir():
            return path
        shipped = cls.shipped()
        if str(name) in shipped:
            return shipped[str(name)]
        raise FileNotFoundError(f"no model '{name}': expected a folder written by AffordanceModel.save or one of "
                                f"the shipped models: {', '.join(shipped) or 'none'}")

    @classmethod
    def load(cls, folder: str | Path, layout: FeatureLayout | None = None) -> AffordanceModel:
        """Reads a saved model and checks it completely.

        Raises
        ------
        FileNotFoundError
            When ``folder`` is neither a folder nor a shipped model's name (see resolve), or lacks
            model.json or model.npz.
        ValueError
            For another schema or version, a layout other than `layout` (default FeatureLayout()),
            or arrays of the wrong shape, type or values.
        """
        folder = cls.resolve(folder)
        for f in ("model.json", "model.npz"):
            if not (folder / f).is_file():
                raise FileNotFoundError(f"no {f} in {folder}: expected a folder written by AffordanceModel.save")
        try:
            meta = json.loads((folder / "model.json").read_text())
        except json.JSONDecodeError as e:
            raise ValueError(f"{folder / 'model.json'} is not JSON: {e}") from e
        if not isinstance(meta, dict) or meta.get("schema") != SCHEMA:
            raise ValueError(f"{folder} does not hold an afford affordance model (schema {SCHEMA!r} expected)")
        if meta.get("schema_version") != SCHEMA_VERSION:
            raise ValueError(f"{folder} holds model schema version {meta.get('schema_version')}, this afford "
                             f"reads version {SCHEMA_VERSION}")
        layout = layout if layout is not None else FeatureLayout()
        if meta.get("layout") != layout_json(layout):
            raise ValueError(f"the model was learned on feature layout {meta.get('layout')}, not "
                             f"{layout_json(layout)}: its feature indices would mean other features")
        d = layout.size
        try:
            npz = np.load(folder / "model.npz", allow_pickle=False)
        except Exception as e:
            raise ValueError(f"{folder / 'model.npz'} is not a numpy archive of plain arrays: {e}") from e
        behaviours: dict[str, BehaviourModel] = {}
        with npz:
            for name, b in meta["behaviours"].items():
                k = b["index"]
                try:
                    arr = {key: npz[f"b{k}_{key}"] for key in ("relevant", "mean", "scale", "coef", "weights")}
                except KeyError as e:
                    raise ValueError(f"model.npz lacks {e} for behaviour {name!r}") from e
                except ValueError as e:  # an object array: it would need pickle
                    raise ValueError(f"{folder / 'model.npz'} is not a numpy archive of plain arrays "
                                     f"(behaviour {name!r}: {e})") from e
                rel = arr["relevant"]
                n = rel.size
                ok = (rel.dtype.kind in "iu" and rel.ndim == 1 and n >= 1 and rel.min() >= 0 and rel.max() < d
                      and np.all(np.diff(rel) > 0) and n == b["n_relevant"]
                      and all(arr[key].shape == (n,) for key in ("mean", "scale", "coef"))
                      and arr["weights"].shape == (d,)
                      and all(np.isfinite(arr[key]).all() for key in ("mean", "scale", "coef", "weights"))
                      and np.all(arr["scale"] > 0) and np.isfinite(b["intercept"]) and np.isfinite(b["tau"]))
                if not ok:
                    raise ValueError(f"behaviour {name!r} in {folder}: the arrays do not form a model of {n} relevant "
                                     f"features of {d} (indices ascending in range, finite values, positive scales)")
                behaviours[name] = BehaviourModel(
                    behaviour=name, tau=float(b["tau"]), relevant=rel.astype(np.int64),
                    mean=arr["mean"].astype(np.float64), scale=arr["scale"].astype(np.float64),
                    coef=arr["coef"].astype(np.float64), intercept=float(b["intercept"]),
                    weights=arr["weights"].astype(np.float64), cv_curve=list(b.get("cv_curve", [])))
        return cls(behaviours, layout, meta.get("info", {}))
