"""AffordanceClassifier: scikit-learn's estimator checks, grid search and cross-validation on it,
the fast search of learn_behaviours making the plain grid search's choice, and probabilities
calibrated by Platt scaling."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from sklearn.model_selection import GridSearchCV, StratifiedKFold, cross_val_score
from sklearn.utils.estimator_checks import parametrize_with_checks

from afford import thesis
from afford._core import FeatureLayout
from afford.learning import AffordanceClassifier, AffordanceModel, learn_behaviours
from afford.learning.search import candidates
from afford.learning.svm import SELECTION_TOL, platt_scaling, sigmoid_probability


def data(n: int, d: int, seed: int, flip: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    """Six of d columns follow the outcome (half signal, half noise), and a share `flip` of the
    outcomes is then flipped: noise no classifier can learn."""
    rng = np.random.default_rng(seed)
    X = rng.random((n, d), dtype=np.float32)
    y = rng.random(n) < 0.5
    X[:, :6] = 0.5 * y[:, None] + 0.5 * X[:, :6] * (1 + np.arange(6))[None, :] / 3
    return X, y ^ (rng.random(n) < flip)


@parametrize_with_checks([AffordanceClassifier(n_neighbors=3, calibration_cv=2, max_share=0.5),
                          AffordanceClassifier(n_neighbors=3, calibration_cv=2, max_share=0.5, kernel="rbf")])
def test_scikit_learn_estimator_checks(estimator, check) -> None:  # type: ignore[no-untyped-def]
    check(estimator)


def test_the_fast_search_makes_the_grid_searchs_choice() -> None:
    """learn_behaviours scores every (C, penalty, tau) on shared folds with one ReliefF pass; a
    GridSearchCV over AffordanceClassifier refits ReliefF on each fold's copy. Same folds: the same
    accuracies for every candidate, so the same choice. (The search solves the L2 SVMs to their
    optimum by Newton's method, and the grid's liblinear runs them to tol 1e-10: at LinearSVC's
    default tol some accuracies differ by a trial. L1 is liblinear's in both, at SELECTION_TOL.)"""
    X, y = data(180, 1500, 0)
    taus = np.array([0.02, 0.012, 0.008, 0.005])
    Cs, penalties = (0.01, 1.0), ("l2", "l1")
    fast = learn_behaviours(X, {"move-forward": y}, taus=taus, Cs=Cs, penalties=penalties, cv=3, seed=4,
                            n_jobs=2)["move-forward"]
    folds = list(StratifiedKFold(n_splits=3, shuffle=True, random_state=4).split(X, y))
    grids = {p: GridSearchCV(AffordanceClassifier(tol=1e-10 if p == "l2" else SELECTION_TOL, random_state=4),
                             {"tau": list(taus), "C": list(Cs), "penalty": [p]}, cv=folds).fit(X, y)
             for p in penalties}
    scored = {(d["C"], d["penalty"], d["tau"]): a for g in grids.values()
              for d, a in zip(g.cv_results_["params"], g.cv_results_["mean_test_score"], strict=True)}
    order = candidates(np.sort(taus)[::-1], Cs, penalties)
    assert [(c["C"], c["penalty"], c["tau"]) for c in fast.cv_curve_] == [(c["C"], c["penalty"], c["tau"])
                                                                          for c in order]
    expected = [scored[(c["C"], c["penalty"], c["tau"])] for c in order]
    np.testing.assert_array_equal([c["cv_accuracy"] for c in fast.cv_curve_], expected)
    best = order[int(np.argmax(expected))]  # the first best, as one GridSearchCV over all of them
    assert best == {"C": fast.C, "penalty": fast.penalty, "tau": fast.tau}
    assert len({round(c["cv_accuracy"], 6) for c in fast.cv_curve_}) > 3  # the candidates do differ
    # The refitted best estimator keeps the fast path's final features.
    np.testing.assert_array_equal(AffordanceClassifier(tau=fast.tau, C=fast.C, penalty=fast.penalty)
                                  .fit(X, y).relevant_, fast.relevant_)


@pytest.mark.parametrize("flip, C", [(0.0, 1.0), (0.1, 0.003), (0.3, 0.1)])
def test_newtons_svm_is_liblinears_optimum(flip: float, C: float) -> None:
    """squared_hinge_svm's weights are those LinearSVC (squared hinge, L2, its bias penalised as a
    weight) reaches at tol 1e-10, from a cold start and from another C's solution; separable data
    (few trials inside the margin) and noisy data (most of them) take both ways of its Gram."""
    from sklearn.svm import LinearSVC

    from afford.learning.svm import squared_hinge_svm

    X, y = data(900, 40, 3, flip)
    Z = (X - X.mean(axis=0)) / X.std(axis=0)
    Zb, signs = np.hstack([Z, np.ones((len(Z), 1))]), np.where(y, 1.0, -1.0)
    ref = LinearSVC(C=C, dual=False, tol=1e-10, max_iter=100_000).fit(Z, y)
    expected = np.append(ref.coef_[0], ref.intercept_[0])
    for start in (None, squared_hinge_svm(Zb, signs, 10 * C)):
        w = squared_hinge_svm(Zb, signs, C, start, Zb.T @ Zb)
        np.testing.assert_allclose(w, expected, atol=1e-6 * np.abs(expected).max())

    def objective(v: np.ndarray) -> float:
        return float(0.5 * v @ v + C * np.sum(np.maximum(0.0, 1.0 - signs * (Zb @ v)) ** 2))

    loose = LinearSVC(C=C, dual=False, tol=SELECTION_TOL).fit(Z, y)  # the search's old fits
    assert objective(w) <= objective(np.append(loose.coef_[0], loose.intercept_[0]))


def test_grid_search_and_cross_validation_work_on_it() -> None:
    X, y = data(240, 800, 1)
    scores = cross_val_score(AffordanceClassifier(C=0.1), X, y, cv=3)
    assert scores.mean() > 0.8  # of at most 0.9: a tenth of the outcomes are flipped
    clf = AffordanceClassifier(tau=0.01, C=0.1).fit(X, y)
    assert set(range(6)) <= set(clf.relevant_.tolist())  # ReliefF keeps the informative columns
    assert clf.predict(X).dtype == y.dtype and set(np.unique(clf.predict(X))) <= {False, True}
    p = clf.predict_proba(X)
    np.testing.assert_allclose(p.sum(axis=1), 1.0)
    assert np.mean(np.abs(p[:, 1] - y)) < 0.35
    with pytest.raises(ValueError, match="binary"):
        AffordanceClassifier().fit(X, np.arange(240) % 3)
    with pytest.raises(ValueError, match="penalty must be one of"):
        AffordanceClassifier(penalty="l3").fit(X, y)


def test_platt_scaling_recovers_a_known_sigmoid() -> None:
    rng = np.random.default_rng(2)
    f = rng.standard_normal(40_000)
    a, b = -2.0, 0.5
    y = rng.random(f.size) < sigmoid_probability(f, a, b)
    fa, fb = platt_scaling(f, y)
    assert fa == pytest.approx(a, abs=0.06) and fb == pytest.approx(b, abs=0.04)


def test_learned_probabilities_are_calibrated_and_saved(tmp_path: Path) -> None:
    """With a quarter of the outcomes flipped, no prediction is surer than about 75%: calibrated
    probabilities say so, where the SVM's decisions alone would not."""
    layout = FeatureLayout(grid_rows=2, grid_cols=5)  # 390 features
    X, y = data(900, layout.size, 3, flip=0.25)
    Xt, yt = data(4000, layout.size, 4, flip=0.25)
    m = learn_behaviours(X, {"move-forward": y}, cv=3, n_jobs=2)["move-forward"]
    assert m.calibration_ is not None and m.C in (0.003, 0.01, 0.03, 0.1, 1.0) and m.penalty == "l2"
    p = m.predict_proba(Xt)[:, 1]
    # Reliability: in each fifth of the predicted probabilities, the share afforded is near the
    # mean predicted probability.
    for part in np.array_split(np.argsort(p), 5):
        assert abs(p[part].mean() - yt[part].mean()) < 0.06, (p[part].mean(), yt[part].mean())
    assert 0.6 < np.percentile(p, 90) < 0.85
    model = AffordanceModel({"move-forward": m}, layout=layout)
    model.save(tmp_path / "m")
    back = AffordanceModel.load(tmp_path / "m", layout)
    np.testing.assert_array_equal(back.afforded_proba(Xt)["move-forward"], p)
    meta = json.loads((tmp_path / "m" / "model.json").read_text())
    entry = meta["behaviours"]["move-forward"]
    assert entry["C"] == m.C and entry["penalty"] == "l2" and entry["calibration"] == list(m.calibration_)
    # A damaged calibration is named.
    entry["calibration"] = ["x", 1]
    (tmp_path / "m" / "model.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="calibration"):
        AffordanceModel.load(tmp_path / "m", layout)


def test_a_model_of_schema_version_1_predicts_but_has_no_probabilities(tmp_path: Path) -> None:
    """A model written before calibration (schema version 1: no penalty, C or calibration) loads
    and predicts as before, and says why it has no probabilities."""
    model = AffordanceModel.load("complex")
    model.save(tmp_path / "v1")
    meta = json.loads((tmp_path / "v1" / "model.json").read_text())
    meta["schema_version"] = 1
    for entry in meta["behaviours"].values():
        for key in ("penalty", "C", "calibration"):
            del entry[key]
    (tmp_path / "v1" / "model.json").write_text(json.dumps(meta))
    old = AffordanceModel.load(tmp_path / "v1")
    X = np.random.default_rng(0).random((3, model.layout.size), dtype=np.float32)
    assert {k: v.tolist() for k, v in old.predict(X).items()} == {k: v.tolist() for k, v in model.predict(X).items()}
    assert all(0 <= p.min() and p.max() <= 1 for p in model.afforded_proba(X).values())
    with pytest.raises(ValueError, match="schema version 1"):
        old.predict_proba(X)
    meta["schema_version"] = "2"
    (tmp_path / "v1" / "model.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="schema_version is the str '2'; this afford reads the integers 1, 2, 3 and 4"):
        AffordanceModel.load(tmp_path / "v1")


def test_the_shipped_model_is_what_the_current_code_learns_from_a_stated_store() -> None:
    """Its metadata names the store's run (afford explore --env complex --trials 3000 --seed 2026)
    and the command that learned it, no temporary path, and the held-out figures of the README."""
    folder = AffordanceModel.resolve("complex")
    text = (folder / "model.json").read_text()
    meta = json.loads(text)
    info = meta["info"]
    assert meta["schema_version"] == 4
    assert info["store_run"] == {"environment": "complex", "n_trials": 3000, "run_seed": 2026,
                                 "afford_version": meta["afford_version"]}
    assert info["command"] == ("afford learn data/complex-3000.zarr --out runs/complex-model --train 2000 "
                               "--test 1000 --json runs/complex-learn.json --quiet --noise-trials 100 --overwrite")
    assert "/tmp" not in text and "/work" not in text and info["store"] == "data/complex-3000.zarr"
    assert len(info["train"]) == 2000 and len(info["test"]) == 1000 and not set(info["train"]) & set(info["test"])
    model = AffordanceModel.load("complex")
    from afford.learning import DEFAULT_KERNEL

    for name, m in model.behaviours.items():
        assert m.calibration_ is not None and m.relevant_.size <= thesis.MAX_SHARE * model.layout.size, name
        assert info["results"]["behaviours"][name]["n_relevant"] == m.relevant_.size
        # Learned with the default kernel, as its recorded command (no --kernel) says.
        assert m.kernel == info["results"]["behaviours"][name]["kernel"] == DEFAULT_KERNEL, name
