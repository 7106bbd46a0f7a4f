"""The SVM with its kernel (learn_behaviours(kernel="rbf")): the saved support vectors and dual
coefficients decide as scikit-learn's SVC does, the search's folds score as SVC on the same folds
does, a problem no hyperplane separates is learned, and a model file round-trips, mirrors and
refuses damaged kernels by name."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from afford.learning import AffordanceClassifier, AffordanceModel, Mirror, learn_behaviours, search, svm
from afford.learning.svm import rbf_kernel, squared_distances


def ring(n: int, d: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Afforded inside a ring of two features (0 and 1; the others noise): no hyperplane
    separates it, a Gaussian kernel does."""
    rng = np.random.default_rng(seed)
    X = rng.random((n, d), dtype=np.float32).astype(np.float64)  # float32 values, as a store holds
    y = (X[:, 0] - 0.5) ** 2 + (X[:, 1] - 0.5) ** 2 < 0.1
    return X, y


def test_support_vectors_decide_as_scikit_learns_svc_does() -> None:
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import SVC

    X, y = ring(300, 6, 0)
    Xt, _ = ring(50, 6, 1)
    mean, scale, gamma, support, dual, intercept = svm.fit_rbf_svm(X, y, C=4.0, gamma_scale=1.0)
    assert gamma == pytest.approx(1.0 / 6)  # 1/n_relevant: scikit-learn's "scale" on standardised features
    m = AffordanceClassifier.fitted_from({"behaviour": "b", "tau": 0.0, "kernel": "rbf"}, relevant_=np.arange(6),
                                         mean_=mean, scale_=scale, coef_=np.zeros(0), intercept_=intercept,
                                         feature_importances_=np.zeros(6), gamma_=gamma, support_vectors_=support,
                                         dual_coef_=dual)
    reference = make_pipeline(StandardScaler(), SVC(C=4.0, kernel="rbf", gamma=1.0 / 6)).fit(X, y)
    np.testing.assert_allclose(m.decision_function(Xt), reference.decision_function(Xt), atol=1e-6)
    assert m.n_support_ == reference[-1].n_support_.sum()
    # The kernel matrix precomputed (below PRECOMPUTED_ROWS) and computed by libsvm agree.
    np.testing.assert_allclose(rbf_kernel(support[:3], support, gamma),
                               np.exp(-gamma * ((support[:3, None] - support[None]) ** 2).sum(-1)), atol=1e-12)
    assert squared_distances(support, support).min() >= 0.0


def test_the_fits_on_features_equal_the_precomputed_ones(monkeypatch: pytest.MonkeyPatch) -> None:
    X, y = ring(200, 4, 2)
    a = svm.fit_rbf_svm(X, y, C=1.0, gamma_scale=2.0)
    monkeypatch.setattr(svm, "PRECOMPUTED_ROWS", 0)
    b = svm.fit_rbf_svm(X, y, C=1.0, gamma_scale=2.0)
    Z = (X - a[0]) / a[1]
    np.testing.assert_allclose(rbf_kernel(Z, a[3], a[2]) @ a[4] + a[5], rbf_kernel(Z, b[3], b[2]) @ b[4] + b[5],
                               atol=1e-5)


def test_the_precomputed_kernel_is_the_fits_one_rows_by_rows_array() -> None:
    """Up to PRECOMPUTED_ROWS (16,384: 2.1 GB) the final fit holds one (rows x rows) array, the
    kernel written in place: np.exp(-gamma * d2), as it was at 12,000 rows, doubles the peak (4.3 GB
    per fit at 16,384 rows)."""
    import tracemalloc

    X, y = ring(1500, 4, 3)
    matrix = X.shape[0] ** 2 * 8  # bytes of one (rows x rows) float64 array: 18 MB
    tracemalloc.start()
    try:
        svm.fit_rbf_svm(X, y, C=1.0, gamma_scale=1.0)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert matrix <= peak < 1.3 * matrix
    assert svm.PRECOMPUTED_ROWS ** 2 * 8 < 2.2e9


@pytest.mark.parametrize("sets", [[[0, 1], [0, 1, 2, 3, 4]],  # nested: the distances grow by the new columns
                                  [[0, 1, 2, 3, 4], [1], [1, 3]],  # nested, given largest first
                                  [[0, 1, 2], [1, 3, 4]],  # not nested: each set's distances afresh
                                  [[0, 1], [0, 1], [0, 1, 2, 3, 4]]])  # two taus keeping the same features
def test_a_fold_of_the_kernel_search_scores_as_svc_on_that_fold(sets: list[list[int]]) -> None:
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import SVC

    from afford.learning.grid import kernel_fold_scores

    X, y = ring(240, 5, 3)
    train, test = np.arange(180), np.arange(180, 240)
    keeps = [np.array(k) for k in sets]
    grid = [{"C": C, "gamma_scale": g, "tau": 0.1 * (j + 1)} for C in (1.0, 4.0) for g in (0.5, 2.0)
            for j in range(len(keeps))]
    keep_of = [int(round(c["tau"] / 0.1)) - 1 for c in grid]
    scores, decisions = kernel_fold_scores(X, y, train, test, keeps, grid, keep_of)
    for k, c in enumerate(grid):
        cols = keeps[keep_of[k]]
        ref = make_pipeline(StandardScaler(), SVC(C=c["C"], gamma=c["gamma_scale"] / cols.size,
                                                  tol=svm.SELECTION_TOL)).fit(X[np.ix_(train, cols)], y[train])
        np.testing.assert_allclose(decisions[k], ref.decision_function(X[np.ix_(test, cols)]), atol=1e-3)
        assert scores[k] == pytest.approx(np.mean(ref.predict(X[np.ix_(test, cols)]) == y[test]), abs=1 / 60)


def embedded(small: AffordanceClassifier, name: str, seed: int, **extra: object) -> AffordanceClassifier:
    """The ring's kernel model as behaviour ``name`` of the full feature layout: its relevant
    features at random indices (the model file and the mirror check them against the layout)."""
    from afford._core import FeatureLayout

    d = FeatureLayout().size
    rng = np.random.default_rng(seed)
    cols = np.sort(rng.choice(d, small.relevant_.size, replace=False))
    return AffordanceClassifier.fitted_from(
        {"behaviour": name, "tau": small.tau, "kernel": "rbf", "C": small.C}, relevant_=cols, mean_=small.mean_,
        scale_=small.scale_, coef_=np.zeros(0), intercept_=small.intercept_, feature_importances_=rng.random(d),
        gamma_=small.gamma_, support_vectors_=small.support_vectors_, dual_coef_=small.dual_coef_, **extra)


@pytest.fixture(scope="module")
def ring_models() -> tuple[dict[str, AffordanceClassifier], dict[str, AffordanceClassifier], np.ndarray, np.ndarray]:
    X, y = ring(400, 40, 4)
    linear: dict[str, AffordanceClassifier] = {}
    models = learn_behaviours(X, {"move-forward": y}, cv=3, kernel="rbf", linear_models=linear, max_share=0.1,
                              rbf=search.RBFGrid(Cs=(1.0, 4.0), gammas=(1.0,)))
    return models, linear, *ring(400, 40, 5)


def test_a_ring_no_hyperplane_separates_is_learned_with_the_kernel(ring_models) -> None:  # type: ignore[no-untyped-def]
    models, linear, Xt, yt = ring_models
    m, lin = models["move-forward"], linear["move-forward"]
    assert m.kernel == "rbf" and lin.kernel == "linear" and m.n_support_ > 0
    assert {0, 1} <= set(m.relevant_.tolist())  # ReliefF finds the ring's features (it sees interactions)
    majority = max(yt.mean(), 1 - yt.mean())
    assert np.mean(m.predict(Xt) == yt) > 0.93 > majority + 0.1
    assert np.mean(lin.predict(Xt) == yt) < majority + 0.05  # a hyperplane does no better than the majority
    # Both kinds of candidate were scored on the same folds; the linear curve is the thesis's figure.
    kinds = {c.get("kernel", "linear") for c in m.cv_curve_}
    assert kinds == {"linear", "rbf"} and all("gamma_scale" not in c for c in m.curve())
    best = max((c for c in m.cv_curve_ if c.get("kernel") == "rbf"), key=lambda c: c["cv_accuracy"])
    assert (m.C, m.tau) == (best["C"], best["tau"]) and m.gamma_ == pytest.approx(1.0 / m.relevant_.size)
    # Calibrated on held-out folds: afforded scenes get the higher probabilities.
    p = m.predict_proba(Xt)[:, 1]
    assert p[yt].mean() > 0.7 > 0.3 > p[~yt].mean()


def test_a_kernel_model_round_trips_and_a_damaged_one_is_named(ring_models, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from afford._core import FeatureLayout

    models, _, _, _ = ring_models
    small = models["move-forward"]
    d = FeatureLayout().size
    m = embedded(small, "move-forward", 0, calibration_=small.calibration_, cv_curve_=small.cv_curve_)
    model = AffordanceModel({"move-forward": m})
    F = np.random.default_rng(1).random((5, d))
    model.save(tmp_path / "m")
    back = AffordanceModel.load(tmp_path / "m")
    np.testing.assert_array_equal(back.behaviours["move-forward"].decision_function(F), m.decision_function(F))
    assert json.loads((tmp_path / "m" / "model.json").read_text())["behaviours"]["move-forward"]["kernel"] == "rbf"

    def damaged(what: str, value: object, match: str) -> None:
        model.save(tmp_path / "m")
        meta = json.loads((tmp_path / "m" / "model.json").read_text())
        if what.startswith("b0_"):
            arrays = dict(np.load(tmp_path / "m" / "model.npz"))
            arrays[what] = value
            np.savez(tmp_path / "m" / "model.npz", **arrays)
        else:
            meta["behaviours"]["move-forward"][what] = value
            (tmp_path / "m" / "model.json").write_text(json.dumps(meta))
        with pytest.raises(ValueError, match=match):
            AffordanceModel.load(tmp_path / "m")

    damaged("kernel", "poly", "expected kernel one of linear, rbf, got 'poly'")
    damaged("gamma", -1.0, "a positive finite gamma; .* gamma -1.0")
    damaged("b0_support", m.support_vectors_[:, :-1], r"support vectors \(m, \d+\)")
    damaged("b0_dual", m.dual_coef_[:-1], "dual coefficients")
    damaged("b0_support", np.full_like(m.support_vectors_, np.nan), "finite values")


def test_the_twin_of_a_kernel_model_decides_on_the_mirrored_scene(ring_models) -> None:  # type: ignore[no-untyped-def]
    from afford._core import FeatureLayout

    models, _, _, _ = ring_models
    d = FeatureLayout().size
    mirror = Mirror.of(["turn-left", "turn-right"])
    left = embedded(models["move-forward"], "turn-left", 2)
    right = mirror.model(left)
    F = np.random.default_rng(4).random((6, d))
    assert right.behaviour == "turn-right" and right.kernel == "rbf"
    np.testing.assert_allclose(right.decision_function(mirror.features(F)), left.decision_function(F), atol=1e-12)


def test_an_unknown_kernel_or_grid_is_refused() -> None:
    X, y = ring(60, 5, 6)
    with pytest.raises(ValueError, match="kernel must be one of linear, rbf, got 'poly'"):
        learn_behaviours(X, {"move-forward": y}, cv=3, kernel="poly")
    with pytest.raises(ValueError, match="positive finite numbers"):
        search.RBFGrid(gammas=(float("nan"),))
    with pytest.raises(ValueError, match="at least one C"):
        search.RBFGrid(Cs=())


def test_the_default_kernel_is_the_one_that_won_on_held_out_trials() -> None:
    """afford bench kernels' committed results decide DEFAULT_KERNEL: the kernel of the higher mean
    held-out accuracy over its stores, recounted from the per-behaviour figures, and among them a
    store no choice was made on."""
    from afford.bench import kernels

    r = json.loads((Path(__file__).resolve().parents[2] / "bench" / "results" / "kernels.json").read_text())
    means = {k: np.mean([np.mean([b[k] for b in s["behaviours"].values()]) for s in r["stores"]])
             for k in ("rbf", "linear")}
    assert r["winner"] == max(means, key=lambda k: means[k]) == search.DEFAULT_KERNEL
    assert {s["run_seed"] for s in r["stores"]} == {seed for _, seed in kernels.DEFAULT_STORES}
    for s in r["stores"]:
        assert s["mean"]["rbf"] == pytest.approx(np.mean([b["rbf"] for b in s["behaviours"].values()]))
        assert s["time_ratio"] == pytest.approx(s["seconds"]["rbf"] / s["seconds"]["linear"])
        assert s["n_train"] == kernels.N_TRAIN and s["n_test"] == kernels.N_TEST


def test_a_twin_is_saved_as_the_mirror_image_it_is_and_loaded_as_one(ring_models, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from afford._core import FeatureLayout

    models, _, _, _ = ring_models
    d = FeatureLayout().size
    mirror = Mirror.of(["turn-left", "turn-right"])
    left = embedded(models["move-forward"], "turn-left", 5, calibration_=(-1.0, 0.0))
    model = AffordanceModel({"turn-left": left, "turn-right": mirror.model(left)})
    folder = model.save(tmp_path / "m")
    meta = json.loads((folder / "model.json").read_text())
    assert meta["behaviours"]["turn-right"]["mirror_of"] == "turn-left"
    assert not any(k.startswith("b1_") for k in np.load(folder / "model.npz").files)  # no arrays of its own
    back = AffordanceModel.load(folder)
    F = np.random.default_rng(7).random((4, d))
    np.testing.assert_array_equal(back.behaviours["turn-right"].decision_function(F),
                                  model.behaviours["turn-right"].decision_function(F))
    # A twin with corrections of its own (online experience) keeps its arrays.
    twin = model.behaviours["turn-right"]
    twin.update(F[0], afforded=bool(twin.decision_function(F[:1])[0] <= 0))  # the other answer: corrected
    assert twin.corrections_ is not None
    assert "mirror_of" not in json.loads((model.save(tmp_path / "c") / "model.json").read_text())["behaviours"][
        "turn-right"]
    model = AffordanceModel({"turn-left": left, "turn-right": mirror.model(left)})
    model.save(folder)
    for edit, match in [(lambda e: e.__setitem__("mirror_of", "turn-sharp-left"), "which the file does not hold"),
                        (lambda e: e.__setitem__("intercept", e["intercept"] + 1), "does not match the mirror image")]:
        entry = json.loads((folder / "model.json").read_text())
        edit(entry["behaviours"]["turn-right"])
        (folder / "model.json").write_text(json.dumps(entry))
        with pytest.raises(ValueError, match=match):
            AffordanceModel.load(folder)
        model.save(folder)


def test_the_estimator_learns_the_ring_with_its_kernel_and_not_without() -> None:
    from afford.learning import AffordanceClassifier

    X, y = ring(400, 40, 8)
    Xt, yt = ring(400, 40, 9)
    rbf = AffordanceClassifier(tau=None, max_share=0.1, kernel="rbf", C=4.0).fit(X, y)
    linear = AffordanceClassifier(tau=None, max_share=0.1, C=4.0).fit(X, y)
    majority = max(yt.mean(), 1 - yt.mean())
    assert rbf.score(Xt, yt) > 0.93 and linear.score(Xt, yt) < majority + 0.05
    assert rbf.support_vectors_.shape[1] == rbf.relevant_.size and rbf.gamma_ == pytest.approx(1 / rbf.relevant_.size)
    p = rbf.predict_proba(Xt)[:, 1]
    assert p[yt].mean() > 0.7 > 0.3 > p[~yt].mean()
    with pytest.raises(ValueError, match="kernel must be 'linear' or 'rbf'"):
        AffordanceClassifier(kernel="poly").fit(X, y)
    with pytest.raises(ValueError, match="gamma_scale must be a positive finite number"):
        AffordanceClassifier(kernel="rbf", gamma_scale=0.0).fit(X, y)


def test_nystroem_parts_decide_as_its_own_features_and_come_close_to_the_exact_kernel(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """fit_nystroem_svm's parts (components as support vectors, K_BB^(-1/2) w as dual
    coefficients) decide as scikit-learn's Nystroem features with the same components under a
    linear SVM; on the ring, its held-out accuracy is within 2 points of the exact RBF SVM's; and
    fit_rbf_svm takes it above EXACT_RBF_ROWS rows."""
    from sklearn.kernel_approximation import Nystroem
    from sklearn.svm import LinearSVC

    X, y = ring(3000, 6, 3)
    Xt, yt = ring(3000, 6, 4)
    mean, scale, gamma, B, dual, b = parts = svm.fit_nystroem_svm(X, y, 2.0, 1.0, components=600, seed=1)
    assert B.shape == (600, 6) and dual.shape == (600,) and gamma == pytest.approx(1.0 / 6)

    def decide(p: tuple, A: np.ndarray) -> np.ndarray:  # type: ignore[type-arg]
        return rbf_kernel((A - p[0]) / p[1], p[3], p[2]) @ p[4] + p[5]

    Z, Zt = (X - mean) / scale, (Xt - mean) / scale
    features = Nystroem(kernel="rbf", gamma=gamma, n_components=600, random_state=0).fit(B)  # B, reordered
    ref = LinearSVC(C=2.0, dual=False, intercept_scaling=10.0, tol=1e-6, max_iter=5000).fit(features.transform(Z), y)
    np.testing.assert_allclose(decide(parts, Xt), ref.decision_function(features.transform(Zt)), atol=2e-2)
    exact = svm.fit_rbf_svm(X, y, 2.0, 1.0)
    accuracy = {name: np.mean((decide(p, Xt) > 0) == yt) for name, p in (("nystroem", parts), ("exact", exact))}
    assert accuracy["exact"] > 0.95 and accuracy["nystroem"] >= accuracy["exact"] - 0.02, accuracy
    monkeypatch.setattr(svm, "EXACT_RBF_ROWS", 1000)
    assert svm.fit_rbf_svm(X, y, 2.0, 1.0)[3].shape == (svm.NYSTROEM_COMPONENTS, 6)
