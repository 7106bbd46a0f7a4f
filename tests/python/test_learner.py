"""One learned-behaviour type and scikit-learn's vocabulary: AffordanceLearner (the search as a
meta-estimator) passes scikit-learn's estimator checks, its results are fitted
AffordanceClassifiers that the model file saves and loads as they were, today's code learns what
the afford before this type learned (tests/python/data/learned_reference.json), and every old
name still answers, with a warning."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.utils.estimator_checks import parametrize_with_checks

from afford._core import FeatureLayout
from afford.learning import AffordanceClassifier, AffordanceLearner, AffordanceModel, SearchConfig, learn_behaviours

DATA = Path(__file__).resolve().parent / "data"
sys.path.insert(0, str(DATA))
import learned_reference  # noqa: E402  (the reference's own generator)

#: Why one of scikit-learn's checks cannot pass, and must fail as it does (the test after the checks
#: shows that nothing else fails). With ReliefF's k = 1 and two folds, even check_fit2d_1feature's ten
#: trials can be learned from.
EXPECTED_FAILURES = {
    "check_classifier_multioutput": "predict is the SVM's sign (the thesis's rule) and predict_proba Platt's "
                                    "sigmoid of it, fitted on held-out folds, which may disagree near the "
                                    "boundary (as SVC(probability=True)); and the check indexes the list of "
                                    "(n, 2) arrays predict_proba returns for several behaviours as one array",
}


@parametrize_with_checks(
    [AffordanceLearner(n_neighbors=1, cv=2, Cs=(0.1,), max_share=0.5, search_trials=None),
     AffordanceLearner(n_neighbors=1, cv=2, Cs=(0.1,), max_share=0.5, search_trials=None, kernel="rbf")],
    expected_failed_checks=lambda est: EXPECTED_FAILURES)
def test_scikit_learn_estimator_checks(estimator, check) -> None:  # type: ignore[no-untyped-def]
    check(estimator)


def test_the_expected_failure_does_fail_for_the_reason_given() -> None:
    """check_classifier_multioutput fails for its two reasons and no other.

    - It wants round(P) == predict. predict is the SVM's sign, the rule behind every accuracy
      afford reports, and P Platt's sigmoid 1 / (1 + exp(a f + b)), whose 0.5 lies at f = -b / a,
      not at 0: they disagree exactly on the trials whose decision lies between.
    - Its last block indexes ``predict_proba(X)[:, i]``, one (n, k) array, while the learner gives
      scikit-learn's other form for several outputs, a list of (n, 2) arrays (MultiOutputClassifier's,
      and AffordanceModel's).

    A learner whose decision were Platt's log-odds fails only the indexing, with the list; with the
    SVM's sign each form fails on the agreement, on the trials between the two zeros. And with
    ReliefF's k = 3 the ten trials of check_fit2d_1feature are too few, which the learner names."""
    from sklearn.datasets import make_multilabel_classification
    from sklearn.utils.estimator_checks import check_classifier_multioutput, check_fit2d_1feature

    from afford.learning.svm import sigmoid_probability

    settings = dict(n_neighbors=1, cv=2, Cs=(0.1,), max_share=0.5, search_trials=None, kernel="rbf")

    class Stacked(AffordanceLearner):  # P(afforded) as one (n, k) array
        def predict_proba(self, X: Any) -> Any:
            return np.column_stack([p[:, 1] for p in super().predict_proba(X)])

    class LogOdds(AffordanceLearner):  # predict by Platt's 0.5, not by the SVM's sign
        def decision_function(self, X: Any) -> Any:
            return np.column_stack([-(m.calibration_[0] * m.decision_function(X) + m.calibration_[1])
                                    for m in self.estimators_])

        def predict(self, X: Any) -> Any:
            return (self.decision_function(X) > 0).astype(int)

    with pytest.raises(TypeError, match="list indices must be integers"):
        check_classifier_multioutput("LogOdds", LogOdds(**settings))
    with pytest.raises(AssertionError, match=r"Mismatched elements: [1-9]\d* / 126"):
        check_classifier_multioutput("Stacked", Stacked(**settings))
    with pytest.raises(AssertionError, match=r"Mismatched elements: [1-9]\d* / 42"):
        check_classifier_multioutput("AffordanceLearner", AffordanceLearner(**settings))
    X, Y = make_multilabel_classification(random_state=42, n_samples=42, n_labels=5, n_classes=3)
    learner = AffordanceLearner(**settings).fit(X, Y)
    f, label = learner.decision_function(X), learner.predict(X)
    for j, est in enumerate(learner.estimators_):
        a, b = est.calibration_
        p = sigmoid_probability(f[:, j], a, b)
        assert np.array_equal(label[:, j], (f[:, j] > 0).astype(int))
        assert a < 0  # P rises with the decision: the same ranks
        between = (np.minimum(0, -b / a) < f[:, j]) & (f[:, j] < np.maximum(0, -b / a))
        assert np.array_equal((p > 0.5) != (f[:, j] > 0), between)

    learner = AffordanceLearner(**{**settings, "n_neighbors": 3, "kernel": "linear"})
    with pytest.raises(AssertionError, match=r"Got 0: only 3 training trials succeeded.*need at least 4 of each"):
        check_fit2d_1feature("AffordanceLearner", clone(learner))


def test_todays_code_learns_what_the_code_before_the_one_type_learned() -> None:
    """The reference was written by afford 0.2.0 (commit a13138f), before AffordanceClassifier
    became the type of a learned behaviour, and again when the search's L2 fits became exact
    (data/learned_reference.py says what moved): the same trials give the same choices (taus, C,
    penalties, kernels, relevant features, mirror images) and the same numbers; on this machine
    the JSON is identical to the byte, elsewhere BLAS may round the last digits."""
    expected = json.loads((DATA / "learned_reference.json").read_text())
    got = learned_reference.learned()
    assert set(got) == set(expected) == {"linear", "rbf", "rbf_linear"}
    for form, models in expected.items():
        assert list(got[form]) == list(models)
        for name, e in models.items():
            g = got[form][name]
            where = f"{form} {name}"
            for key in ("tau", "C", "penalty", "kernel", "relevant", "mirror_of"):
                assert g[key] == e[key], f"{where}: {key}"
            if e["gamma"] is None:
                assert g["gamma"] is None, where
            else:
                assert g["gamma"] == pytest.approx(e["gamma"], rel=1e-12), where
            assert g["cv_accuracy"] == pytest.approx(e["cv_accuracy"], abs=1e-9), where
            for key in ("intercept", "calibration", "decision"):
                assert g[key] == pytest.approx(e[key], rel=1e-6, abs=1e-9), f"{where}: {key}"
            assert g["sums"] == pytest.approx(e["sums"], rel=1e-6, abs=1e-9), where
    # Mirror images: each pair of twins learned once (the right turns are the left ones mirrored).
    assert expected["rbf"]["turn-right"]["mirror_of"] == "turn-left"


@pytest.fixture(scope="module")
def trials() -> tuple[np.ndarray, dict[str, np.ndarray]]:
    rng = np.random.default_rng(5)
    X = rng.random((150, FeatureLayout().size), dtype=np.float32)
    outcomes = {"move-forward": X[:, 11] + 0.2 * rng.standard_normal(150) > 0.5,
                "turn-left": X[:, 4000] + X[:, 4001] + 0.2 * rng.standard_normal(150) > 1.0}
    return X, outcomes


def test_the_learner_is_the_search_and_its_results_are_fitted_classifiers(trials) -> None:  # type: ignore[no-untyped-def]
    X, outcomes = trials
    learner = AffordanceLearner(cv=3, Cs=(0.01, 0.1), kernel="rbf").fit(X, outcomes)
    direct = learn_behaviours(X, outcomes, SearchConfig(cv=3, Cs=(0.01, 0.1), kernel="rbf"))
    assert learner.behaviours_ == ["move-forward", "turn-left"]
    assert all(type(m) is AffordanceClassifier for m in learner.estimators_ + learner.linear_estimators_)
    for name, m in zip(learner.behaviours_, learner.estimators_, strict=True):
        d = direct[name]
        assert (m.tau, m.C, m.gamma_scale, m.kernel) == (d.tau, d.C, d.gamma_scale, "rbf")
        np.testing.assert_array_equal(m.relevant_, d.relevant_)
        np.testing.assert_array_equal(m.decision_function(X), d.decision_function(X))
    assert [m.kernel for m in learner.linear_estimators_] == ["linear", "linear"]
    assert 11 in learner.estimators_[0].relevant_ and {4000, 4001} & set(learner.estimators_[1].relevant_.tolist())
    # scikit-learn's forms: one (n, 2) per behaviour, predictions (n, k), a classes_ array.
    proba = learner.predict_proba(X[:7])
    assert [p.shape for p in proba] == [(7, 2), (7, 2)]
    np.testing.assert_allclose(proba[0].sum(axis=1), 1.0)
    assert learner.predict(X[:7]).shape == learner.decision_function(X[:7]).shape == (7, 2)
    assert learner.classes_.tolist() == [False, True]
    assert set(learner.stages_) >= {"relieff", "search", "kernel_search", "kernel_final_fit"}
    # The settings are the estimator's parameters: a clone is unfitted and learns the same.
    again = clone(learner).fit(X, outcomes)
    np.testing.assert_array_equal(again.estimators_[1].decision_function(X),
                                  learner.estimators_[1].decision_function(X))


def test_a_fitted_classifier_is_a_scikit_learn_estimator_of_its_chosen_hyper_parameters(trials) -> None:  # type: ignore[no-untyped-def]
    """A search's result refitted by scikit-learn (clone, then fit) is the plain AffordanceClassifier
    of the hyper-parameters it chose: ReliefF's weights on all the trials, the same kept features."""
    X, outcomes = trials
    m = learn_behaviours(X, {"move-forward": outcomes["move-forward"]}, cv=3, Cs=(0.1,))["move-forward"]
    refit = clone(m).fit(X, outcomes["move-forward"])
    assert refit.get_params() == m.get_params() and refit.behaviour == "move-forward"
    np.testing.assert_array_equal(refit.feature_importances_, m.feature_importances_)
    np.testing.assert_array_equal(refit.relevant_, m.relevant_)
    np.testing.assert_allclose(refit.coef_, m.coef_, rtol=1e-3, atol=1e-3)


def test_the_model_file_round_trips_fitted_classifiers(trials, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    X, outcomes = trials
    learner = AffordanceLearner(cv=3, Cs=(0.1,), kernel="rbf").fit(X, outcomes)
    clean = AffordanceLearner(cv=3, Cs=(0.1,)).fit(X, {"move-forward": ~outcomes["turn-left"]})
    model = learner.to_model(info={"note": "test"}, clean=clean)
    back = AffordanceModel.load(model.save(tmp_path / "m"))
    for section, original in (("behaviours", model.behaviours), ("clean", model.clean)):
        loaded = getattr(back, section)
        assert list(loaded) == list(original), section
        for name, m in original.items():
            b = loaded[name]
            assert type(b) is AffordanceClassifier
            params = {k: v for k, v in m.get_params().items() if k not in ("n_neighbors", "n_samples", "n_jobs")}
            got = {k: v for k, v in b.get_params().items() if k in params}
            assert got == pytest.approx(params), (section, name)
            np.testing.assert_array_equal(b.decision_function(X), m.decision_function(X))
            np.testing.assert_array_equal(b.predict_proba(X), m.predict_proba(X))
            assert b.cv_curve_ == m.cv_curve_ and b.calibration_ == m.calibration_
    # The model's probabilities in scikit-learn's form; by name through afforded_proba.
    proba = back.predict_proba(X[:3])
    assert [p.shape for p in proba] == [(3, 2), (3, 2)]
    np.testing.assert_array_equal(back.afforded_proba(X[:3])["turn-left"], proba[1][:, 1])
    with pytest.raises(ValueError, match="fitted on 1404 features; the layout has 35100"):
        AffordanceLearner(cv=3, Cs=(0.1,)).fit(X[:, :1404], outcomes).to_model()


def test_the_learner_takes_arrays_with_any_two_labels_and_names_what_it_cannot_learn(trials) -> None:  # type: ignore[no-untyped-def]
    X, outcomes = trials
    y = np.where(outcomes["move-forward"], "free", "blocked")
    one = AffordanceLearner(cv=3, Cs=(0.1,)).fit(X, y)
    assert one.behaviours_ == ["0"] and one.classes_.tolist() == ["blocked", "free"]
    assert set(one.predict(X[:20]).tolist()) <= {"blocked", "free"} and one.predict_proba(X[:4]).shape == (4, 2)
    assert one.score(X, y) > 0.8
    two = AffordanceLearner(cv=3, Cs=(0.1,)).fit(X, np.column_stack([outcomes["move-forward"], outcomes["turn-left"]]),
                                                 behaviours=["move-forward", "turn-left"])
    assert two.behaviours_ == ["move-forward", "turn-left"]
    with pytest.raises(ValueError, match="Only binary classification is supported.*behaviour '0' has 3 classes"):
        AffordanceLearner(cv=3).fit(X, np.arange(150) % 3)
    with pytest.raises(ValueError, match="behaviours names 1 columns, but y has 2"):
        AffordanceLearner(cv=3).fit(X, np.column_stack([y, y]), behaviours=["a"])
    with pytest.raises(ValueError, match="kernel must be one of linear, rbf, got 'poly'"):
        AffordanceLearner(kernel="poly").fit(X, y)
    with pytest.raises(ValueError, match="cv must be an int >= 2, got 1"):
        AffordanceLearner(cv=1).fit(X, y)
    with pytest.raises(ValueError, match="C must be a number in"):
        AffordanceLearner(Cs=(1e308,)).fit(X, y)
    with pytest.raises(TypeError, match="config must be a SearchConfig, got int"):
        learn_behaviours(X, outcomes, 10)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="unexpected keyword argument 'k'"):
        learn_behaviours(X, outcomes, k=10)


def test_the_old_names_answer_with_a_warning(trials) -> None:  # type: ignore[no-untyped-def]
    """BehaviourModel, its attribute names and AffordanceModel.predict_proba's dict keep working
    for one release, each with a DeprecationWarning naming what replaced it, and give the same
    values."""
    import afford.learning as learning

    X, outcomes = trials
    m = learn_behaviours(X, {"move-forward": outcomes["move-forward"]}, cv=3, Cs=(0.1,))["move-forward"]
    with pytest.warns(DeprecationWarning, match="BehaviourModel.relevant is AffordanceClassifier.relevant_ now"):
        assert m.relevant is m.relevant_
    with pytest.warns(DeprecationWarning, match=r"probability is AffordanceClassifier.predict_proba\(X\)\[:, 1\]"):
        np.testing.assert_array_equal(m.probability(X[0]), m.predict_proba(X[:1])[:, 1])
    with pytest.warns(DeprecationWarning, match="decision is AffordanceClassifier.decision_function now"):
        np.testing.assert_array_equal(m.decision(X[:3]), m.decision_function(X[:3]))
    with pytest.raises(AttributeError, match="'AffordanceClassifier' object has no attribute 'relevance'"):
        _ = m.relevance
    with pytest.warns(DeprecationWarning, match="afford.learning.BehaviourModel has moved"):
        old = learning.BehaviourModel
    with pytest.warns(DeprecationWarning, match="BehaviourModel is AffordanceClassifier now"):
        made = old("move-forward", m.tau, m.relevant_, m.mean_, m.scale_, m.coef_, m.intercept_,
                   m.feature_importances_, calibration=m.calibration_)
    assert type(made) is AffordanceClassifier
    np.testing.assert_array_equal(made.predict_proba(X), m.predict_proba(X))
    with pytest.warns(DeprecationWarning), pytest.raises(TypeError, match="unknown fields relevance"):
        old(behaviour="b", relevance=1)
    model = AffordanceModel({"move-forward": m})
    with pytest.warns(DeprecationWarning, match=r"predict_proba\(X\) indexed by name is afforded_proba\(X\) now"):
        np.testing.assert_array_equal(model.predict_proba(X)["move-forward"], m.predict_proba(X)[:, 1])
    with pytest.warns(DeprecationWarning):
        assert [k for k, _ in model.predict_proba(X).items()] == ["move-forward"]
    with pytest.warns(DeprecationWarning, match="afford.learning.classifier.default_taus has moved to "
                                                "afford.learning.svm.default_taus"):
        from afford.learning.classifier import default_taus  # noqa: F401
