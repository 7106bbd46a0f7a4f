"""Per-behaviour learning: tau chosen by cross-validation keeps the informative features, the
model round-trips through JSON + npz and refuses foreign or damaged files, and `afford learn`
writes its report and names what it cannot learn from."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from afford._core import FeatureKind, FeatureLayout, FeatureLocation
from afford.cli import main
from afford.exploration import EnvironmentConfig, Repository, TrialConfig, run_trials
from afford.learning import (
    AffordanceClassifier,
    AffordanceModel,
    ReliefF,
    learn_behaviour,
    learn_behaviours,
    relieff_many,
)


def afford_location(row: int, col: int, kind: str, b: int) -> FeatureLocation:
    return FeatureLocation(row, col, getattr(FeatureKind, kind), b)

D = FeatureLayout().size


INFORMATIVE = [100, 2000, 5000, 9000, 12000, 20000, 30000, 35000]


def synthetic(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Full-size feature vectors of which eight follow the outcome (half signal, half noise)."""
    rng = np.random.default_rng(seed)
    X = rng.random((n, D), dtype=np.float32)
    y = rng.random(n) < 0.5
    X[:, INFORMATIVE] = 0.5 * y[:, None] + 0.5 * X[:, INFORMATIVE]
    return X, y


@pytest.fixture(scope="module")
def learned() -> tuple[AffordanceModel, np.ndarray, np.ndarray]:
    X, y = synthetic(160, 0)
    m = learn_behaviour(X, y, "move-forward", cv=3)
    return AffordanceModel({"move-forward": m}), *synthetic(200, 1)


def test_tau_keeps_the_deciding_features_and_predicts(learned) -> None:  # type: ignore[no-untyped-def]
    model, Xt, yt = learned
    m = model.behaviours["move-forward"]
    assert set(np.argsort(-m.feature_importances_)[:8].tolist()) == set(INFORMATIVE)  # ReliefF ranks them first
    # tau keeps few features, mostly the informative ones (ties in accuracy go to the larger tau).
    assert len(set(INFORMATIVE) & set(m.relevant_.tolist())) >= 4 and m.relevant_.size <= 50
    assert len(m.cv_curve_) >= 3 and max(c["cv_accuracy"] for c in m.cv_curve_) > 0.8
    assert np.mean(model.predict(Xt)["move-forward"] == yt) > 0.9
    g = model.relevant_grids("move-forward")
    assert FeatureLayout().locate(100).grid_row * 30 + FeatureLayout().locate(100).grid_col in g


def same_model(a: AffordanceClassifier, b: AffordanceClassifier) -> bool:
    return (a.tau == b.tau and np.array_equal(a.relevant_, b.relevant_) and np.array_equal(a.coef_, b.coef_)
            and a.intercept_ == b.intercept_ and np.array_equal(a.feature_importances_, b.feature_importances_))


def test_behaviours_learned_together_share_folds_and_distances() -> None:
    from sklearn.model_selection import StratifiedKFold

    X, y = synthetic(100, 3)
    rng = np.random.default_rng(4)
    rare = np.zeros(100, dtype=bool)
    rare[rng.choice(100, 12, replace=False)] = True  # the rarest outcome: the shared folds follow it
    X[:, 7] = rare + 0.3 * X[:, 7]
    # A behaviour whose 20 successes are exactly the first shared fold's test part: that fold's
    # training part has none, so it must be learned on folds of its own.
    folds = list(StratifiedKFold(n_splits=3, shuffle=True, random_state=0).split(X, rare))
    lopsided = np.zeros(100, dtype=bool)
    lopsided[folds[0][1][:20]] = True
    outcomes = {"move-forward": y, "turn-left": rare, "turn-right": lopsided}
    together = learn_behaviours(X, outcomes, cv=3, n_jobs=2)
    assert list(together) == list(outcomes)
    # ReliefF's weights on all trials do not depend on the folds: each behaviour's own, bit for bit.
    W = relieff_many(X, np.stack(list(outcomes.values())), n_jobs=2)
    for k, (name, labels) in enumerate(outcomes.items()):
        alone = ReliefF(n_jobs=1).fit(X, labels).feature_importances_
        np.testing.assert_array_equal(W[k], alone)
        np.testing.assert_array_equal(together[name].feature_importances_, alone)
    # The rarest behaviour's folds are its own stratified ones, and the lopsided one is learned
    # alone: both equal learn_behaviour's models exactly.
    for name in ("turn-left", "turn-right"):
        assert same_model(together[name], learn_behaviour(X, outcomes[name], name, cv=3)), name
    assert 7 in together["turn-left"].relevant_
    # The other shares the rarest's folds: its curve is measured on them, with the same taus.
    mf = learn_behaviour(X, y, "move-forward", cv=3)
    assert [c["tau"] for c in together["move-forward"].cv_curve_] == [c["tau"] for c in mf.cv_curve_]
    with pytest.raises(ValueError, match="turn-left: outcomes must be one per trial"):
        learn_behaviours(X, {"turn-left": rare[:50]})
    with pytest.raises(ValueError, match="turn-right: every training trial failed"):
        learn_behaviours(X, {"turn-left": rare, "turn-right": np.zeros(100, dtype=bool)})
    with pytest.raises(ValueError, match="Y must be"):
        relieff_many(X, rare)


def test_model_round_trips_and_refuses_foreign_files(learned, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    model, Xt, _ = learned
    model.save(tmp_path / "m")
    back = AffordanceModel.load(tmp_path / "m")
    np.testing.assert_array_equal(back.behaviours["move-forward"].decision_function(Xt),
                                  model.behaviours["move-forward"].decision_function(Xt))
    with pytest.raises(ValueError, match="learned on feature layout"):
        AffordanceModel.load(tmp_path / "m", FeatureLayout(grid_rows=20))
    with pytest.raises(FileNotFoundError, match="no model.json"):
        AffordanceModel.load(tmp_path)
    meta = json.loads((tmp_path / "m" / "model.json").read_text())
    meta["schema_version"] = 99
    (tmp_path / "m" / "model.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="schema_version is 99; this afford reads the integers 1, 2, 3 and 4"):
        AffordanceModel.load(tmp_path / "m")
    model.save(tmp_path / "m")
    # Damaged arrays: an index out of the layout; an object array (pickle) instead of numbers.
    arrays = dict(np.load(tmp_path / "m" / "model.npz"))
    arrays["b0_relevant"] = arrays["b0_relevant"] + D
    np.savez(tmp_path / "m" / "model.npz", **arrays)
    with pytest.raises(ValueError, match="do not form a model"):
        AffordanceModel.load(tmp_path / "m")
    arrays["b0_relevant"] = np.array([object()], dtype=object)
    np.savez(tmp_path / "m" / "model.npz", **arrays)
    with pytest.raises(ValueError, match="not a numpy archive of plain arrays|do not form a model"):
        AffordanceModel.load(tmp_path / "m")
    with pytest.raises(ValueError, match="35100 values"):
        model.predict(np.zeros((1, 10)))


def test_perceiving_only_the_relevant_part_gives_the_full_answer(learned) -> None:  # type: ignore[no-untyped-def]
    import afford

    model, _, _ = learned
    world = afford.load_world("complex_arena")
    cfg = afford.ScannerConfig()
    cfg.seed = 4
    full = model.predict_image(world.robot.scan(cfg))
    fast = model.predict_scan(world.robot, cfg)
    assert fast == full
    band = model.scan_band()
    m = model.behaviours["move-forward"]
    rows = {int(i) // 39 // 30 for i in m.relevant_}
    assert band == (min(rows) * 24, (max(rows) + 1) * 24)
    e = model.perceptual_economy("move-forward")
    assert e["scan_saved"] == pytest.approx(1 - (band[1] - band[0]) / 720)
    grids = len(model.relevant_grids("move-forward"))
    assert e["features_saved"] == pytest.approx(1 - m.relevant_.size / (grids * 39))


def test_relevant_angles_merge_adjacent_bins() -> None:
    layout = FeatureLayout()
    phi = [layout.index(afford_location(0, 0, "PHI", b)) for b in (8, 9, 10, 17)]
    theta = [layout.index(afford_location(0, 0, "THETA", b)) for b in (8, 9)]
    m = AffordanceClassifier.fitted_from({"behaviour": "b", "tau": 0.1},
                                         relevant_=np.array(sorted(phi + theta + [0]), dtype=np.int64),
                                         mean_=np.zeros(7), scale_=np.ones(7), coef_=np.zeros(7), intercept_=0.0,
                                         feature_importances_=np.zeros(D))
    angles = AffordanceModel({"b": m}).relevant_angles("b")
    assert angles == {"phi": [[80.0, 110.0], [170.0, 180.0]], "theta": [[-20.0, 20.0]]}


def test_what_cannot_be_learned_is_named() -> None:
    X, y = synthetic(60, 2)
    with pytest.raises(ValueError, match="every training trial succeeded"):
        learn_behaviour(X, np.ones(60, dtype=bool), "turn-left")
    few = np.zeros(60, dtype=bool)
    few[:5] = True
    with pytest.raises(ValueError, match="only 5 training trials succeeded; n_neighbors = 10"):
        learn_behaviour(X, few, "turn-left")
    X[3, 7] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        learn_behaviour(X, y, "turn-left")


def test_learn_command_on_an_exploration_store(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    store = tmp_path / "simple.zarr"
    run_trials(TrialConfig(EnvironmentConfig.simple()), 64, seed=1, out=store, workers=2, chunk=16, progress=False)
    out_json = tmp_path / "learn.json"
    assert main(["learn", str(store), "--out", str(tmp_path / "model"), "--behaviours", "move-forward",
                 "--train", "44", "--json", str(out_json)]) == 0
    results = json.loads(out_json.read_text())
    r = results["behaviours"]["move-forward"]
    assert {"test_accuracy", "majority_baseline", "tau", "n_relevant", "C", "penalty"} <= set(r)
    # Each stage's seconds and peak memory: the learning stages at least hold the 44 training
    # trials' features (44 x 35,100 float32, 6 MB) beside the interpreter.
    stages = results["stages"]
    assert list(stages) == ["read", "relieff", "search", "kernel_search", "final_fit", "kernel_final_fit", "test",
                            "comparison", "clean", "diagnostics", "curve", "noise_ceiling"]  # the RBF kernel's too
    assert all(v["seconds"] > 0 and v["peak_rss_mb"] > 44 * D * 4 / 2**20 for v in stages.values())
    assert results["seconds"] == pytest.approx(sum(v["seconds"] for v in stages.values()))
    assert results["peak_rss_mb"] == max(v["peak_rss_mb"] for v in stages.values())
    assert results["comparison_train"] == 44
    assert r["test_accuracy"] >= r["majority_baseline"]
    assert results["mirror"] is True  # move-forward is its own twin: it learned from mirror images too
    assert "learned from the trials and their mirror images" in capsys.readouterr().out
    comparison = json.loads(out_json.read_text())["svm_comparison"]["move-forward"]
    assert len(comparison) == 6 and all(0 <= c["test_accuracy"] <= 1 for c in comparison.values())
    assert comparison["LinearSVC, all features (no selection)"]["features"] == 35100
    # Why the accuracy is what it is: every test trial is in one bin of the error anatomy, the
    # reliability bins hold every test trial, and the noise ceiling re-simulated the 20 test trials.
    d = r["diagnostics"]
    assert sum(v["of"] for v in d["error_anatomy"].values()) == results["test"] == 20
    assert sum(v["errors"] for v in d["error_anatomy"].values()) == round((1 - r["test_accuracy"]) * 20)
    assert sum(p["n"] for p in d["reliability"]) == 20 and 0 <= d["calibration_error"] <= 1
    assert results["noise_ceiling"]["trials"] == 20 and 0 <= results["noise_ceiling"]["ceiling"]["move-forward"] <= 1
    assert r["learning_curve"][-1] == {"train": 44, "test_accuracy": r["test_accuracy"]}
    assert "## Why the accuracy is what it is" in (tmp_path / "model" / "report.md").read_text()
    for f in ("report.md", "relevant_grids.png", "tau_curves.png", "diagnostics.png"):
        assert (tmp_path / "model" / f).is_file(), f
    model = AffordanceModel.load(tmp_path / "model" / "model")
    # The folder afford learn --out wrote is a model folder too (afford navigate MODEL takes it).
    assert AffordanceModel.resolve(tmp_path / "model") == tmp_path / "model" / "model"
    repo = Repository.open(store)
    X, y = repo.dataset("move-forward")
    # The reported accuracy and baseline are the saved model's on the 20 held-out trials, recounted.
    predicted = model.predict(X)["move-forward"]
    assert predicted.shape == y.shape
    train, test = repo.split(44, None, seed=0)
    assert r["test_accuracy"] == pytest.approx(np.mean(predicted[test] == y[test]), abs=1e-12)
    # The baseline predicts the training trials' majority outcome for every held-out trial.
    assert r["majority_baseline"] == pytest.approx(np.mean(y[test] == (np.mean(y[train]) >= 0.5)), abs=1e-12)
    # The clean model learned beside it: the store's blocking_contact, negated, recounted on the
    # same held-out trials; saved and loaded with the model.
    clean = results["clean"]["behaviours"]["move-forward"]
    assert results["clean"]["learned"] and list(model.clean) == ["move-forward"]
    stays_clean = ~repo.read("blocking_contact")[:, repo.behaviour_index("move-forward")]
    said_clean = model.clean["move-forward"].predict(X)
    assert clean["test_accuracy"] == pytest.approx(np.mean(said_clean[test] == stays_clean[test]), abs=1e-12)
    assert 0 < clean["train_clean_rate"] < 1 and clean["test_accuracy"] >= clean["majority_baseline"] - 0.1
    p_clean = model.clean_proba(X[test])["move-forward"]
    assert p_clean.shape == (20,) and np.all((p_clean > 0) & (p_clean < 1))
    # Turning sharply succeeds in almost every simple trial: too few failures for k = 10.
    assert main(["learn", str(store), "--out", str(tmp_path / "m2"), "--behaviours", "turn-sharp-left"]) == 2
    assert "need at least 11 of each outcome" in capsys.readouterr().err
    assert main(["learn", str(store), "--out", str(tmp_path / "m3"), "--behaviours", "fly"]) == 2
    assert "no behaviour 'fly'" in capsys.readouterr().err
    assert main(["learn", str(store), "--out", str(tmp_path / "m5"), "--behaviours", "move-forward", "--train", "44",
                 "--no-mirror", "--no-compare", "--curve", "none", "--noise-trials", "0", "--no-clean",
                 "--json", str(out_json)]) == 0
    assert AffordanceModel.load(tmp_path / "m5" / "model").clean == {}
    assert json.loads(out_json.read_text())["mirror"] is False
    assert "learned from the trials alone, without their mirror images" in capsys.readouterr().out
    assert AffordanceModel.load(tmp_path / "m5" / "model").info["mirror"] is False
    assert model.info["mirror"] is True
    # Learning again into a folder that holds a model (DIR/model/model.json) is refused, not a
    # silent replacement; the RBF kernel learns with its linear SVMs tested beside it.
    assert main(["learn", str(store), "--out", str(tmp_path / "m5"), "--behaviours", "move-forward"]) == 2
    assert "holds a model already" in capsys.readouterr().err
    for flags, message in [(["--kernel", "poly"], "--kernel must be one of linear, rbf, got 'poly'"),
                           (["--kernel", "linear", "--gammas", "1"], "pass --kernel rbf with them"),
                           (["--kernel", "rbf", "--gammas", "x"], "are not comma-separated numbers"),
                           (["--kernel", "rbf", "--kernel-C", "-1"], "C must be a number in [1e-06, 10000], got -1.0"),
                           # C = 1e308 ran liblinear for over ten minutes; now it is refused before any work.
                           (["--C", "1e308"], "C must be a number in [1e-06, 10000], got 1e+308")]:
        assert main(["learn", str(store), "--out", str(tmp_path / "m7"), *flags]) == 2, flags
        err = capsys.readouterr().err
        assert message in err and len(err.strip().splitlines()) == 1, err
    assert main(["learn", str(store), "--out", str(tmp_path / "m7"), "--behaviours", "move-forward", "--train", "44",
                 "--kernel", "rbf", "--no-compare", "--curve", "none", "--noise-trials", "0", "--no-clean",
                 "--json", str(out_json)]) == 0
    rbf = json.loads(out_json.read_text())
    assert rbf["kernel"] == "rbf" and list(rbf["stages"])[:6] == ["read", "relieff", "search", "kernel_search",
                                                                  "final_fit", "kernel_final_fit"]
    r = rbf["behaviours"]["move-forward"]
    saved = AffordanceModel.load(tmp_path / "m7" / "model").behaviours["move-forward"]
    assert saved.kernel == r["kernel"] == "rbf" and saved.n_support_ == r["n_support"] > 0
    assert r["test_accuracy"] == pytest.approx(np.mean(saved.predict(X)[test] == y[test]), abs=1e-12)
    assert 0 <= r["linear"]["test_accuracy"] <= 1 and "linear SVM" in capsys.readouterr().out
    # Learning from mirror images needs the twin's outcomes: turn-left's are stored, turn-right's not.
    lefts = tmp_path / "lefts.zarr"
    run_trials(TrialConfig(EnvironmentConfig.complex(), behaviours=("turn-left",)), 4, seed=1, out=lefts, workers=1,
               chunk=4, progress=False)
    assert main(["learn", str(lefts), "--out", str(tmp_path / "m6")]) == 2
    err = capsys.readouterr().err
    assert "stores none for turn-right: pass --no-mirror" in err and len(err.strip().splitlines()) == 1
    # A store whose features were made on another layout: its indices would mean other features.
    import zarr

    group = zarr.open_group(str(store), mode="r+")
    group.attrs["feature_layout"] = {**group.attrs["feature_layout"], "grid_rows": 20}
    from afford.exploration.repository import provenance_digest  # as if made so, not edited

    group.attrs["provenance_digest"] = provenance_digest(dict(group.attrs))
    assert main(["learn", str(store), "--out", str(tmp_path / "m4"), "--behaviours", "move-forward"]) == 2
    assert "the store's features have layout" in capsys.readouterr().err


def test_fold_weights_from_one_distance_pass_equal_separate_passes() -> None:
    """relieff_folds: the weights on all trials are relieff_many's bit for bit, and each fold's
    training part's equal a pass on its own copy to float rounding, though its ranges differ."""
    from sklearn.model_selection import StratifiedKFold

    from afford.learning.relieff import relieff_folds

    X, y = synthetic(120, 5)
    X = X[:, :3000].copy()
    X[7, 11] = 40.0  # a range that the folds without trial 7 see narrower
    rng = np.random.default_rng(1)
    Y = np.stack([y, rng.random(120) < 0.3, X[:, 2] > 0.5])
    folds = [np.sort(train) for train, _ in StratifiedKFold(4, shuffle=True, random_state=0).split(X, y)]
    whole, per_fold = relieff_folds(X, Y, folds, n_jobs=2)
    np.testing.assert_array_equal(whole, relieff_many(X, Y, n_jobs=1))
    for train, W in zip(folds, per_fold, strict=True):
        own = relieff_many(X[train], Y[:, train], n_jobs=2)
        np.testing.assert_allclose(W, own, rtol=0, atol=2e-7)
        assert np.array_equal(np.argsort(-W[0])[:8], np.argsort(-own[0])[:8])
    with pytest.raises(ValueError, match="subset 1 must be ascending"):
        relieff_folds(X, Y, [folds[0], folds[1][::-1]])


def test_sampled_relieff_with_every_trial_equals_the_full_one_and_float32_agrees_with_float64() -> None:
    X, y = synthetic(150, 6)
    X = X[:, :2000]
    full = ReliefF(n_jobs=2).fit(X, y).feature_importances_
    np.testing.assert_array_equal(ReliefF(n_samples=150, n_jobs=2).fit(X, y).feature_importances_, full)
    # Sampling m < n computes only the sampled trials' distances: the weights of those m alone.
    half = ReliefF(n_samples=75, random_state=3, n_jobs=2).fit(X, y).feature_importances_
    assert not np.array_equal(half, full)
    assert set(np.argsort(-half)[:4]) <= set(np.argsort(-full)[:16])
    # The float32 pass (sums of max(a, b) in float lanes) against float64 (sums of |a - b|):
    # the same weights to 1e-6, far below the gaps between the informative weights.
    double = ReliefF(n_jobs=2).fit(X.astype(np.float64), y).feature_importances_
    np.testing.assert_allclose(full, double, rtol=0, atol=1e-6)


def test_tau_never_keeps_more_than_the_thesis_share() -> None:
    from afford.learning.svm import MAX_SHARE, default_taus

    w = np.random.default_rng(0).random(D)
    cap = int(MAX_SHARE * D)
    taus = default_taus(w, max_features=cap)
    assert int(np.sum(w >= taus.min())) == cap == 386
    assert int(np.sum(w >= default_taus(w).min())) == D // 10  # uncapped: the top 10% of the positive


def test_the_search_scores_the_first_search_trials_and_the_model_learns_from_all() -> None:
    """search_trials = m: the cross-validation is that of the first m trials alone (same folds,
    same scores), while ReliefF's weights and the final SVM are those of every trial."""
    X, y = synthetic(150, 9)
    X = X[:, :3000].copy()
    taus = np.array([0.02, 0.05, 0.1])
    capped = learn_behaviour(X, y, "move-forward", cv=3, taus=taus, search_trials=90)
    first = learn_behaviour(X[:90], y[:90], "move-forward", cv=3, taus=taus, search_trials=None)
    every = learn_behaviour(X, y, "move-forward", cv=3, taus=taus, search_trials=None)
    assert [c["cv_accuracy"] for c in capped.cv_curve_] == pytest.approx([c["cv_accuracy"] for c in first.cv_curve_],
                                                                         abs=1e-12)
    np.testing.assert_array_equal(capped.feature_importances_, every.feature_importances_)
    same = next(c for c in every.cv_curve_ if c["tau"] == capped.tau and c["C"] == capped.C)
    kept = np.flatnonzero(every.feature_importances_ >= capped.tau)
    assert same is not None and capped.relevant_.tolist() == kept.tolist()
    with pytest.raises(ValueError, match="at least 6 trials for 3 folds"):
        learn_behaviour(X, y, "move-forward", cv=3, search_trials=4)


def test_a_store_without_blocking_contact_learns_success_alone_and_says_why(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """A store made before blocking_contact was recorded (its array gone) is learned from as
    before: success models, no clean ones, and the results and the command say why."""
    import shutil

    store = tmp_path / "old.zarr"
    run_trials(TrialConfig(EnvironmentConfig.simple()), 48, seed=2, out=store, workers=1, chunk=16, progress=False)
    shutil.rmtree(store / "blocking_contact")
    # What such a store's commit records held: digests of the arrays it had.
    lines = [json.loads(line) for line in (store / "commits.log").read_text().splitlines()]
    for line in lines:
        del line["sums"]["blocking_contact"]
    (store / "commits.log").write_text("".join(json.dumps(line, sort_keys=True, separators=(",", ":")) + "\n"
                                               for line in lines))
    repo = Repository.open(store)
    assert "blocking_contact" not in repo.array_names() and repo.verify().sound
    assert main(["learn", str(store), "--out", str(tmp_path / "m"), "--behaviours", "move-forward", "--train", "32",
                 "--no-compare", "--curve", "none", "--noise-trials", "0", "--json", str(tmp_path / "r.json")]) == 0
    assert "no clean models:" in capsys.readouterr().out
    assert "records no blocking_contact" in json.loads((tmp_path / "r.json").read_text())["clean"]["why"]
    model = AffordanceModel.load(tmp_path / "m" / "model")
    assert model.clean == {} and list(model.behaviours) == ["move-forward"]
    # Extending the old store keeps it as it was made: the new chunks have no blocking_contact either.
    run_trials(TrialConfig(EnvironmentConfig.simple()), 64, seed=2, out=store, workers=1, chunk=16, progress=False)
    again = Repository.open(store)
    assert len(again) == 64 and "blocking_contact" not in again.array_names() and again.verify().sound


def test_clean_models_round_trip_and_a_damaged_one_is_named(learned, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    model, Xt, _ = learned
    m = model.behaviours["move-forward"]
    flipped = m.with_state(coef_=-m.coef_, intercept_=-m.intercept_)
    both = AffordanceModel(model.behaviours, model.layout, model.info, clean={"move-forward": flipped})
    both.save(tmp_path / "m")
    back = AffordanceModel.load(tmp_path / "m")
    np.testing.assert_array_equal(back.clean["move-forward"].decision_function(Xt), flipped.decision_function(Xt))
    np.testing.assert_array_equal(back.behaviours["move-forward"].decision_function(Xt), m.decision_function(Xt))
    assert back.clean_proba(Xt)["move-forward"].shape == (len(Xt),)
    with pytest.raises(ValueError, match="clean models for behaviours the model does not hold: turn-left"):
        AffordanceModel(model.behaviours, clean={"turn-left": flipped})
    arrays = dict(np.load(tmp_path / "m" / "model.npz"))
    arrays["c0_scale"] = -arrays["c0_scale"]
    np.savez(tmp_path / "m" / "model.npz", **arrays)
    with pytest.raises(ValueError, match="the clean model of 'move-forward'.*do not form a model"):
        AffordanceModel.load(tmp_path / "m")
    meta = json.loads((tmp_path / "m" / "model.json").read_text())
    meta["clean"] = ["move-forward"]
    (tmp_path / "m" / "model.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="expected 'clean', an object of one entry per behaviour, got list"):
        AffordanceModel.load(tmp_path / "m")


def test_a_model_file_edited_or_damaged_in_any_byte_is_refused_in_one_message(learned, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """Negated weights in model.npz used to load and flip every prediction; a flipped bit ended in
    zipfile.BadZipFile; an 'info' that is no object in an AttributeError."""
    import zipfile

    model, Xt, _ = learned
    folder = model.save(tmp_path / "m")
    meta = json.loads((folder / "model.json").read_text())
    assert len(meta["npz_sha256"]) == 64
    arrays = dict(np.load(folder / "model.npz"))
    arrays["b0_coef"] = -arrays["b0_coef"]  # of the right form: only the digest can tell
    np.savez(folder / "model.npz", **arrays)
    with pytest.raises(ValueError, match="is not the archive .*model.json was saved with"):
        AffordanceModel.load(folder)
    raw = bytearray((model.save(folder) / "model.npz").read_bytes())
    with zipfile.ZipFile(folder / "model.npz") as z:  # a bit inside the first member's data
        info = z.infolist()[0]
        offset = info.header_offset + 30 + len(info.filename) + len(info.extra) + 8
    for where in (offset, len(raw) // 2, len(raw) - 5):
        flipped = bytearray(raw)
        flipped[where] ^= 0x10
        (folder / "model.npz").write_bytes(bytes(flipped))
        with pytest.raises(ValueError) as caught:
            AffordanceModel.load(folder)
        assert "model.npz" in str(caught.value) and "\n" not in str(caught.value), where
    model.save(folder)
    meta = json.loads((folder / "model.json").read_text())
    meta["info"] = [1, 2]
    (folder / "model.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="expected 'info', an object"):
        AffordanceModel.load(folder)


class _Store:
    """A store's features in memory, read as Repository.read reads them (for StoredFeatures)."""

    def __init__(self, X: np.ndarray) -> None:
        self.X, self.path, self.reads = X, Path("memory.zarr"), 0

    def read(self, name: str, trials: np.ndarray) -> np.ndarray:
        assert name == "features"
        self.reads += 1
        return self.X[trials]


def test_features_left_in_the_store_learn_as_features_held(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """The search on StoredFeatures (ReliefF streamed, the scored trials held, the finals' columns
    read) chooses what it chooses on the same features held at once: the same tau, C, relevant
    features and SVM, linear and RBF."""
    from afford.learning import stored
    from afford.learning.stored import StoredFeatures

    monkeypatch.setattr(stored, "READ_ROWS", 32)  # several chunks a pass
    X, y = synthetic(150, 9)
    X = X[:, :3000].astype(np.float32)
    store = _Store(X)
    for kernel in ("linear", "rbf"):
        kw = dict(cv=3, taus=np.array([0.02, 0.05, 0.1]), search_trials=90, kernel=kernel)
        held = learn_behaviour(X, y, "move-forward", **kw)
        left = learn_behaviour(StoredFeatures(store, np.arange(150), head=90), y, "move-forward", **kw)
        assert (left.tau, left.C, left.relevant_.tolist()) == (held.tau, held.C, held.relevant_.tolist())
        np.testing.assert_allclose(left.feature_importances_, held.feature_importances_, rtol=1e-5, atol=1e-8)
        np.testing.assert_allclose(left.decision_function(X), held.decision_function(X), rtol=1e-6, atol=1e-6)
    # What the stand-in does and refuses.
    S = StoredFeatures(store, np.arange(150), head=90)
    with pytest.raises(TypeError, match=r"150 trials are left in memory.zarr .*\(X\[:, columns\]\)"):
        np.asarray(S)
    with pytest.raises(IndexError, match="only the first 90 of the 150 trials"):
        S[100]
    np.testing.assert_array_equal(S[:, [5, 2999]], X[:, [5, 2999]])
    np.testing.assert_array_equal(S[10:20], X[10:20])
    passes = S.passes
    S[:, [2999, 5]]  # held already: no pass over the store
    assert S.passes == passes == 1
    with pytest.raises(ValueError, match="ascending trial indices"):
        StoredFeatures(store, np.array([3, 1, 2]), head=2)


def test_learning_a_store_streamed_equals_learning_it_in_memory(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    from afford.learning.runner import learn_repository

    store = tmp_path / "simple.zarr"
    run_trials(TrialConfig(EnvironmentConfig.simple()), 64, seed=1, out=store, workers=2, chunk=16, progress=False)
    repo = Repository.open(store)
    kw = dict(behaviours=["move-forward"], n_train=44, compare=False, n_jobs=1)
    held, r_held = learn_repository(repo, stream=False, **kw)
    left, r_left = learn_repository(repo, stream=True, **kw)
    assert (r_held["streamed"], r_left["streamed"]) == (False, True)
    a, b = held.behaviours["move-forward"], left.behaviours["move-forward"]
    assert (b.tau, b.C, b.relevant_.tolist()) == (a.tau, a.C, a.relevant_.tolist())
    mf_held, mf_left = r_held["behaviours"]["move-forward"], r_left["behaviours"]["move-forward"]
    assert mf_left["test_accuracy"] == mf_held["test_accuracy"]
    assert r_left["clean"]["learned"]
    assert r_left["clean"]["behaviours"] == r_held["clean"]["behaviours"]  # the same clean model's figures
    # ReliefF streamed once for success and clean (3 reads), and at most one read for each of the
    # four final fits' columns (linear and RBF, success and clean).
    assert 3 < r_left["store_passes"] <= 3 + 4
    with pytest.raises(ValueError, match="the learning curve learns again"):
        learn_repository(repo, stream=True, curve=(0.5,), **kw)
    # The command says so in one line, before anything is learned.
    assert main(["learn", str(store), "--out", str(tmp_path / "m"), "--behaviours", "move-forward", "--stream",
                 "--curve", "0.5"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "the learning curve learns again on the first trials" in err, err
    assert "Traceback" not in err
