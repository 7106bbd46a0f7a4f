"""ReliefF: equal to skrebate's on continuous data, the definitions that differ tested as such,
scikit-learn's estimator checks, pipelines and grid search, and bad input."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.model_selection import GridSearchCV
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.svm import LinearSVC
from sklearn.utils.estimator_checks import parametrize_with_checks

from afford.learning import ReliefF

try:  # the reference implementation; only the tests against it need it
    import skrebate
except ImportError:  # pragma: no cover - installed by the test extra
    skrebate = None
needs_skrebate = pytest.mark.skipif(skrebate is None, reason="skrebate (the reference ReliefF) is not installed")


def data(n: int, d: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    X = rng.random((n, d))
    y = (X[:, 0] + 0.5 * X[:, 1] + 0.3 * rng.random(n) > 0.9).astype(int)
    return X, y


@needs_skrebate
@pytest.mark.parametrize(("n", "d", "k", "seed"), [(120, 30, 10, 0), (200, 64, 5, 1), (77, 13, 10, 2)])
def test_weights_equal_skrebate_on_continuous_data(n: int, d: int, k: int, seed: int) -> None:
    X, y = data(n, d, seed)
    mine = ReliefF(n_neighbors=k).fit(X, y).feature_importances_
    theirs = skrebate.ReliefF(n_neighbors=k, n_features_to_select=5).fit(X, y).feature_importances_
    np.testing.assert_allclose(mine, theirs, atol=1e-6, rtol=0)
    assert np.argmax(mine) == 0
    # float32 input: float accumulation, the same weights to float precision.
    mine32 = ReliefF(n_neighbors=k).fit(X.astype(np.float32), y).feature_importances_
    np.testing.assert_allclose(mine32, theirs, atol=1e-5, rtol=0)


@needs_skrebate
def test_where_the_definitions_differ() -> None:
    X, y = data(150, 8, 3)
    X[:, 5] = np.round(X[:, 5] * 2) / 2  # three values: skrebate calls it discrete (<= 10 unique)
    mine = ReliefF().fit(X, y).feature_importances_
    default = skrebate.ReliefF(n_neighbors=10, n_features_to_select=2).fit(X, y).feature_importances_
    # skrebate scores a discrete feature by equality (0/1 differences, and distances mixing Hamming
    # and Manhattan), afford every feature by its range-normalised difference: the features are all
    # measurements. With categorical_threshold=2 skrebate treats it as continuous, and agrees.
    assert np.max(np.abs(mine - default)) > 1e-3
    continuous = skrebate.ReliefF(n_neighbors=10, n_features_to_select=2, categorical_threshold=2).fit(X, y)
    continuous = continuous.feature_importances_
    np.testing.assert_allclose(mine, continuous, atol=1e-6, rtol=0)
    # A constant feature: weight 0, and no effect on the others (skrebate calls it discrete).
    with_constant = np.column_stack([X, np.full(150, 4.0)])
    w = ReliefF().fit(with_constant, y).feature_importances_
    assert w[-1] == 0.0
    np.testing.assert_allclose(w[:-1], mine, atol=1e-12)


@needs_skrebate
def test_three_classes_follow_kononenko_where_skrebate_differs() -> None:
    rng = np.random.default_rng(7)
    X = rng.random((150, 10))
    y = np.digitize(X[:, 0], [0.3, 0.7])
    mine = ReliefF(n_neighbors=5).fit(X, y).feature_importances_
    theirs = skrebate.ReliefF(n_neighbors=5, n_features_to_select=2).fit(X, y).feature_importances_
    assert np.argmax(mine) == np.argmax(theirs) == 0
    # Misses weighted by class priors (Kononenko) against by their share of the neighbour set.
    assert np.max(np.abs(mine - theirs)) > 1e-3


def test_threshold_or_count_selects_the_features() -> None:
    X, y = data(150, 20, 4)
    r = ReliefF(n_features_to_select=3).fit(X, y)
    assert r.transform(X).shape == (150, 3)
    np.testing.assert_array_equal(np.flatnonzero(r.get_support()), np.sort(r.top_features_[:3]))
    tau = float(np.sort(r.feature_importances_)[-5])
    r.set_params(tau=tau)
    assert r.get_support().sum() == 5 and r.get_support()[0]
    # Its name in afford 0.2, threshold, selects the same for a release, with a warning.
    r.set_params(tau=None, threshold=tau)
    with pytest.warns(DeprecationWarning, match=r"ReliefF\(threshold=\.\.\.\) is ReliefF\(tau=\.\.\.\) now"):
        np.testing.assert_array_equal(r.get_support(), ReliefF(tau=tau).fit(X, y).get_support())


def test_pipeline_and_grid_search_over_tau() -> None:
    X, y = data(160, 25, 5)
    pipe = Pipeline([("relieff", ReliefF()), ("scale", StandardScaler()), ("svm", LinearSVC())])
    search = GridSearchCV(pipe, {"relieff__tau": [0.0, 0.01, 0.05]}, cv=3).fit(X, y)
    assert search.best_score_ > 0.8
    assert search.best_estimator_.named_steps["relieff"].get_support()[0]


def test_bad_input_is_a_value_error() -> None:
    X, y = data(40, 5, 6)
    X[3, 2] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        ReliefF().fit(X, y)
    X, _ = data(40, 5, 6)
    with pytest.raises(ValueError, match="at least 2 classes"):
        ReliefF().fit(X, np.zeros(40, dtype=int))
    with pytest.raises(ValueError, match="n_neighbors must be a positive int"):
        ReliefF(n_neighbors=0).fit(X, y)
    with pytest.raises(ValueError, match=r"n_samples must be in \[1, 40\]"):
        ReliefF(n_samples=41).fit(X, y)


@parametrize_with_checks([ReliefF(n_neighbors=3)])  # type: ignore[misc]
def test_scikit_learn_estimator_checks(estimator, check) -> None:  # type: ignore[no-untyped-def]
    check(estimator)


def _chunked(X: np.ndarray, rows: int):  # type: ignore[no-untyped-def]
    return lambda: ((a, X[a:a + rows]) for a in range(0, len(X), rows))


@pytest.mark.parametrize("rows", [1, 13, 64, 500])
def test_streamed_weights_equal_those_of_every_trial_held_at_once(rows: int) -> None:
    """Algorithm 2's m sampled instances with their neighbours among all, read in chunks, give
    relieff_many's weights with the same m (the same sample and the same neighbours; the
    differences are added in another order), for several labelings at once."""
    from afford._core import relieff_weights
    from afford.learning.relieff import relieff_many, relieff_stream

    rng = np.random.default_rng(4)
    X = rng.random((500, 120)).astype(np.float32)
    X[:, 7] = 0.25  # a constant feature weighs 0
    Y = np.stack([X[:, 3] + 0.4 * X[:, 11] > 0.6, X[:, 50] > 0.3, rng.random(500) > 0.5])
    calls = []
    W = relieff_stream(_chunked(X, rows), (500, 120), Y, n_neighbors=7, n_samples=90, random_state=5, n_jobs=2,
                       progress=calls.append)
    ref = relieff_weights(X, Y.astype(np.uint8), 7, 90, 5, 2)  # ReliefF(n_samples=90, random_state=5)'s
    np.testing.assert_allclose(W, ref, rtol=1e-5, atol=1e-7)
    assert sum(calls) == 3 * 500  # three passes over every row
    assert W[:, 7].tolist() == [0.0, 0.0, 0.0]
    assert np.argmax(W[0]) in (3, 11) and np.argmax(W[1]) == 50  # the deciding features lead
    # Every trial sampled (m >= n): relieff_many's weights on all of them.
    np.testing.assert_allclose(relieff_stream(_chunked(X, rows), (500, 120), Y[:1], 7, n_samples=None),
                               relieff_many(X, Y[:1], 7), rtol=1e-5, atol=1e-7)


def test_a_stream_that_misses_trials_or_holds_nan_is_named() -> None:
    from afford.learning.relieff import relieff_stream

    rng = np.random.default_rng(0)
    X = rng.random((60, 9)).astype(np.float32)
    Y = (X[:, :1].T > 0.5)
    short = lambda: ((a, X[a:a + 10]) for a in range(0, 50, 10))  # noqa: E731 - the last 10 missing
    with pytest.raises(ValueError, match="ended at instance 50 of 60"):
        relieff_stream(short, (60, 9), Y, 3)
    skip = lambda: ((a, X[a:a + 10]) for a in range(0, 60, 20))  # noqa: E731
    with pytest.raises(ValueError, match="from instance 10, got 10 from 20"):
        relieff_stream(skip, (60, 9), Y, 3)
    with pytest.raises(ValueError, match=r"must be float32 .* got float64"):
        relieff_stream(lambda: [(0, X.astype(np.float64))], (60, 9), Y, 3)
    with pytest.raises(ValueError, match=r"must be 2-D \(rows, 9\)"):
        relieff_stream(lambda: [(0, X[:, :8])], (60, 9), Y, 3)
    bad = X.copy()
    bad[41, 2] = np.nan
    with pytest.raises(ValueError, match="feature 2 of instance 41 is not finite"):
        relieff_stream(_chunked(bad, 16), (60, 9), Y, 3)
    with pytest.raises(ValueError, match=r"\(L, 60\)"):
        relieff_stream(_chunked(X, 16), (60, 9), Y[:, :50], 3)
