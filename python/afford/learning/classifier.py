"""The thesis's learner of one behaviour's affordance as a scikit-learn classifier (sections
5.3.1-5.3.2): ReliefF weights, the features of weight >= tau, standardisation and a linear SVM
(or one with a Gaussian kernel), with calibrated probabilities (Platt scaling on held-out folds).

:class:`AffordanceClassifier` has tau, the SVM's penalty (L1 or L2) and C as hyper-parameters, so
that GridSearchCV, cross_val_score and CalibratedClassifierCV work on it as on any estimator.
learn_behaviours (search.py) makes the same choice as a grid search over them, faster: one
ReliefF distance pass for every fold and behaviour.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, validate_data

from afford import thesis
from afford.learning.relieff import check_n_neighbors, relieff_folds

#: The largest share of the features a behaviour's model keeps: the thesis's (thesis.MAX_SHARE).
#: The tau grid stops there, which also bounds the cost of the fits that choose tau.
MAX_SHARE = thesis.MAX_SHARE

#: Stopping tolerance of the SVMs that only score a candidate on a fold (LinearSVC's default,
#: 1e-4, for the final model): their accuracies pick the hyper-parameters, and a tenth of the
#: precision halves their time while leaving the accuracies as they were (a checked fold: the same
#: to 0.25 points at 214, 548 and 900 features).
SELECTION_TOL = 1e-3

PENALTIES = ("l2", "l1")


#: The SVMs' C, linear or kernel, lies in [MIN_C, MAX_C]: beyond it an SVM barely regularises and
#: liblinear and libsvm iterate for as long as they take (C = 1e308 ran for over ten minutes); the
#: searches' grids lie well inside (afford.learning.search.DEFAULT_CS, RBFGrid).
MIN_C, MAX_C = 1e-6, 1e4


def check_svm(C: Any, penalty: Any) -> None:
    """Raises ValueError naming a penalty other than PENALTIES or a C outside [MIN_C, MAX_C]."""
    if penalty not in PENALTIES:
        raise ValueError(f"penalty must be one of {PENALTIES}, got {penalty!r}")
    check_C(C)


def check_svm_grid(Cs: Any, penalties: Any) -> None:
    """Raises ValueError unless Cs and penalties each name at least one value and every pair passes
    check_svm (a C of 1e308 would run liblinear without end: checked before any data is read)."""
    if not Cs or not penalties:
        raise ValueError("Cs and penalties must name at least one value each")
    for C in Cs:
        for penalty in penalties:
            check_svm(C, penalty)


def check_C(C: Any) -> None:
    """Raises ValueError unless C is a number in [MIN_C, MAX_C]."""
    if not (isinstance(C, (int, float, np.integer, np.floating)) and not isinstance(C, bool) and np.isfinite(C)
            and MIN_C <= C <= MAX_C):
        raise ValueError(f"C must be a number in [{MIN_C:g}, {MAX_C:g}], got {C!r}")


def linear_svm(C: float = 1.0, penalty: str = "l2", tol: float = 1e-4, seed: int = 0) -> Any:
    """Standardisation and a linear SVM (squared hinge loss; L1 or L2 penalty), as one pipeline.
    L1 is solved in the primal (liblinear's coordinate descent), L2 in whichever of primal and
    dual is cheaper for the data's shape."""
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import LinearSVC

    check_svm(C, penalty)
    dual: Any = False if penalty == "l1" else "auto"
    return make_pipeline(StandardScaler(), LinearSVC(C=float(C), penalty=penalty, dual=dual, tol=tol, max_iter=20000,
                                                     random_state=seed))


def svm_parts(model: Any) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64], float]:
    """A fitted linear_svm pipeline as (mean, scale, coef, intercept): its standardisation, and
    the SVM on the standardised features."""
    scaler, svm = model.steps[0][1], model.steps[1][1]
    return (np.asarray(scaler.mean_, dtype=np.float64), np.asarray(scaler.scale_, dtype=np.float64),
            np.asarray(svm.coef_[0], dtype=np.float64), float(svm.intercept_[0]))


def squared_distances(A: npt.NDArray[np.float64], B: npt.NDArray[np.float64],
                      B_norms: npt.NDArray[np.float64] | None = None) -> npt.NDArray[np.float64]:
    """|a_i - b_j|^2 of every row of A (n, d) and of B (m, d), as (n, m); never negative.
    ``B_norms``: the rows' |b_j|^2, when the caller keeps them (a model's support vectors)."""
    b2 = (B * B).sum(axis=1) if B_norms is None else B_norms
    d2 = (A * A).sum(axis=1)[:, None] + b2[None, :] - 2.0 * (A @ B.T)
    return np.asarray(np.maximum(d2, 0.0))


def rbf_kernel(A: npt.NDArray[np.float64], B: npt.NDArray[np.float64], gamma: float,
               B_norms: npt.NDArray[np.float64] | None = None) -> npt.NDArray[np.float64]:
    """exp(-gamma |a_i - b_j|^2), (n, m): the RBF kernel scikit-learn's SVC(kernel="rbf") uses."""
    return np.asarray(np.exp(-gamma * squared_distances(A, B, B_norms)))


#: Up to this many training rows (trials, and their mirror images), the RBF SVMs are fitted on a
#: precomputed kernel matrix (rows^2 doubles: 1.15 GB at 12,000), which libsvm fits several times
#: faster than computing the kernel itself; above, on the features.
PRECOMPUTED_ROWS = 12_000


def standardisation(Z: npt.NDArray[np.float64]) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """StandardScaler's mean and scale of the columns of Z (a constant column scales by 1)."""
    from sklearn.preprocessing import StandardScaler

    scaler = StandardScaler().fit(Z)
    return np.asarray(scaler.mean_, dtype=np.float64), np.asarray(scaler.scale_, dtype=np.float64)


def fit_rbf_svm(A: npt.NDArray[Any], y: npt.NDArray[np.bool_], C: float, gamma_scale: float
                      ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], float, npt.NDArray[np.float64],
                                 npt.NDArray[np.float64], float]:
    """The RBF SVM on all of A (standardised): (mean, scale, gamma, support vectors, dual
    coefficients, intercept), its decision being dual @ exp(-gamma |z - support|^2) + intercept."""
    from sklearn.svm import SVC

    Z = np.asarray(A, dtype=np.float64)
    mean, scale = standardisation(Z)
    Z = (Z - mean) / scale
    gamma = gamma_scale / Z.shape[1]
    if Z.shape[0] <= PRECOMPUTED_ROWS:
        model = SVC(C=C, kernel="precomputed").fit(np.exp(-gamma * squared_distances(Z, Z)), y)
        support = Z[model.support_]
    else:
        model = SVC(C=C, kernel="rbf", gamma=gamma, cache_size=1000).fit(Z, y)
        support = np.asarray(model.support_vectors_, dtype=np.float64)
    return (mean, scale, gamma, np.ascontiguousarray(support), np.asarray(model.dual_coef_[0], dtype=np.float64),
            float(model.intercept_[0]))


def default_taus(weights: npt.NDArray[np.float64], count: int = 12, max_features: int | None = None
                 ) -> npt.NDArray[np.float64]:
    """Thresholds from keeping the top ~5 features to the top 10% of those with positive weight,
    and to no more than max_features of them; descending (the fewest features first)."""
    positive = np.sort(weights[weights > 0])[::-1]
    if positive.size == 0:
        return np.array([float(np.max(weights))])
    top = max(1, positive.size // 10 or positive.size)
    if max_features is not None:
        top = max(1, min(top, int(max_features)))
    keep = np.unique(np.geomspace(min(5, top), top, count).round().astype(int))
    return np.asarray([positive[min(k, positive.size) - 1] for k in keep], dtype=np.float64)


def kept(weights: npt.NDArray[np.float64], tau: float) -> npt.NDArray[np.intp]:
    """The features of weight >= tau; the best one alone when none is."""
    keep = np.flatnonzero(weights >= tau)
    return keep if keep.size else np.array([int(np.argmax(weights))])


def platt_scaling(decision: npt.ArrayLike, y: npt.ArrayLike) -> tuple[float, float]:
    """Platt's sigmoid P(y = 1 | f) = 1 / (1 + exp(a f + b)) fitted to decision values f of
    held-out data (Platt 1999, with its smoothed targets (N+ + 1) / (N+ + 2) and 1 / (N- + 2), so
    that separable data does not give an infinite slope)."""
    from scipy.optimize import minimize

    f = np.asarray(decision, dtype=np.float64).ravel()
    t = np.asarray(y, dtype=bool).ravel()
    pos, neg = int(t.sum()), int((~t).sum())
    target = np.where(t, (pos + 1.0) / (pos + 2.0), 1.0 / (neg + 2.0))

    def loss(p: npt.NDArray[np.float64]) -> tuple[float, npt.NDArray[np.float64]]:
        # The cross-entropy of the targets with q = 1 / (1 + exp(z)): -log q = log(1 + exp(z)),
        # -log(1 - q) = log(1 + exp(z)) - z, written stably; its derivative in z is target - q.
        z = p[0] * f + p[1]
        log1pexp = np.logaddexp(0.0, z)
        value = float(np.sum(target * log1pexp + (1.0 - target) * (log1pexp - z)))
        g = target - 1.0 / (1.0 + np.exp(np.clip(z, -500, 500)))
        return value, np.array([float(np.sum(g * f)), float(np.sum(g))])

    start = np.array([0.0, float(np.log((neg + 1.0) / (pos + 1.0)))])
    res = minimize(loss, start, jac=True, method="BFGS")
    return float(res.x[0]), float(res.x[1])


def sigmoid_probability(decision: npt.ArrayLike, a: float, b: float) -> npt.NDArray[np.float64]:
    """P(afforded) of decision values under Platt's sigmoid (a, b)."""
    z = a * np.asarray(decision, dtype=np.float64) + b
    return np.asarray(1.0 / (1.0 + np.exp(np.clip(z, -500, 500))))


class AffordanceClassifier(ClassifierMixin, BaseEstimator):  # type: ignore[misc]
    """One behaviour's affordance from range-image features: ReliefF selection, standardisation
    and a linear SVM, with probabilities calibrated on held-out folds.

    Parameters
    ----------
    tau : float or None, default None
        Keep the features of ReliefF weight >= tau (the best one when none is). None: the
        ``max_share`` best.
    penalty : {"l2", "l1"}, default "l2"
        The SVM's penalty; L1 sets the coefficients of some kept features to zero.
    C : float, default 1.0
        The SVM's inverse regularisation strength.
    n_neighbors : int, default 10
        ReliefF's k.
    n_samples : int or None, default None
        ReliefF's m (None: every instance once).
    max_share : float, default MAX_SHARE
        With tau None, the share of the features kept.
    calibration_cv : int, default 3
        Folds whose held-out decision values fit the probabilities' sigmoid (Platt scaling); each
        fold's ReliefF and SVM never see its held-out part. Where a class has fewer instances than
        folds, the sigmoid is fitted to the training decisions.
    tol : float, default 1e-4
        The SVM's stopping tolerance.
    n_jobs : int, default 1
        ReliefF's threads (-1: every core).
    random_state : int, default 0
        Seeds ReliefF's sampling, the calibration folds and the SVM.
    kernel : {"linear", "rbf"}, default "linear"
        The SVM's kernel: the thesis's linear SVM (``penalty`` applies), or a Gaussian kernel
        ``exp(-gamma * |z - z'|**2)`` on the standardised kept features (hinge loss, L2).
    gamma_scale : float, default 1.0
        With the RBF kernel, gamma in units of 1 / (kept features): 1 is scikit-learn's "scale".

    Attributes
    ----------
    classes_ : ndarray of shape (2,)
        The two labels, sorted; the second is the positive ("afforded") one.
    feature_importances_ : ndarray of shape (n_features,)
        ReliefF weights on the training data.
    relevant_ : ndarray of int
        The kept features, ascending.
    mean_, scale_ : ndarray of shape (n_relevant,)
        Standardisation of the kept features.
    coef_ : ndarray of shape (n_relevant,)
        The linear SVM's weights on the standardised kept features; ``intercept_`` its bias.
    support_vectors_, dual_coef_, gamma_ : ndarray of shape (m, n_relevant), (m,) and float
        With the RBF kernel: the standardised support vectors, their dual coefficients and gamma.
    calibration_ : tuple (a, b)
        Platt's sigmoid: P(positive) = 1 / (1 + exp(a * decision + b)).
    """

    def __init__(self, tau: float | None = None, penalty: str = "l2", C: float = 1.0, n_neighbors: int = 10,
                 n_samples: int | None = None, max_share: float = MAX_SHARE, calibration_cv: int = 3,
                 tol: float = 1e-4, n_jobs: int = 1, random_state: int = 0, kernel: str = "linear",
                 gamma_scale: float = 1.0) -> None:
        self.tau = tau
        self.penalty = penalty
        self.C = C
        self.kernel = kernel
        self.gamma_scale = gamma_scale
        self.n_neighbors = n_neighbors
        self.n_samples = n_samples
        self.max_share = max_share
        self.calibration_cv = calibration_cv
        self.tol = tol
        self.n_jobs = n_jobs
        self.random_state = random_state

    def _keep(self, weights: npt.NDArray[np.float64]) -> npt.NDArray[np.intp]:
        if self.tau is not None:
            return kept(weights, float(self.tau))
        count = max(1, int(self.max_share * weights.size))
        return np.sort(np.argsort(-weights, kind="stable")[:count])

    def fit(self, X: Any, y: Any) -> AffordanceClassifier:
        """ReliefF on (X, y), the kept features, the SVM and the calibration.

        Raises
        ------
        ValueError
            For NaN or infinite features, labels of other than two classes, or bad parameters.
        """
        from sklearn.model_selection import StratifiedKFold
        from sklearn.utils.multiclass import type_of_target


        X, y = validate_data(self, X, y, dtype=[np.float64, np.float32], ensure_min_samples=2)
        check_classification_targets(y)
        self.classes_, codes = np.unique(y, return_inverse=True)
        if len(self.classes_) != 2:
            kind = type_of_target(y, input_name="y")
            raise ValueError(f"Only binary classification is supported (afforded or not). The type of the target is "
                             f"{kind}: y holds {len(self.classes_)} class{'es' if len(self.classes_) != 1 else ''}, "
                             "expected 2")
        check_n_neighbors(self.n_neighbors)
        if not isinstance(self.calibration_cv, (int, np.integer)) or self.calibration_cv < 2:
            raise ValueError(f"calibration_cv must be an int >= 2, got {self.calibration_cv!r}")
        if self.tau is None and not (0 < self.max_share <= 1):
            raise ValueError(f"max_share must be in (0, 1], got {self.max_share!r}")
        check_svm(self.C, self.penalty)
        if self.kernel not in ("linear", "rbf"):
            raise ValueError(f"kernel must be 'linear' or 'rbf', got {self.kernel!r}")
        if self.kernel == "rbf" and not (isinstance(self.gamma_scale, (int, float)) and np.isfinite(self.gamma_scale)
                                         and self.gamma_scale > 0):
            raise ValueError(f"gamma_scale must be a positive finite number, got {self.gamma_scale!r}")
        labels = codes.astype(bool)
        folds = None
        if np.bincount(codes).min() >= self.calibration_cv:
            folds = list(StratifiedKFold(self.calibration_cv, shuffle=True, random_state=self.random_state)
                         .split(X, codes))
        m = None if self.n_samples is None else min(int(self.n_samples), X.shape[0])
        weights, fold_weights = relieff_folds(X, labels[None], [np.sort(t) for t, _ in folds] if folds else [],
                                              self.n_neighbors, m, self.random_state, self.n_jobs)
        self.feature_importances_ = weights[0]
        self.relevant_ = self._keep(self.feature_importances_)
        self._fit_svm(X[:, self.relevant_], labels)
        if folds:  # held-out decisions of models that never saw them
            decision = np.empty(X.shape[0])
            for (train, test), w in zip(folds, fold_weights, strict=True):
                keep = self._keep(w[0])
                inner = AffordanceClassifier(**self.get_params())
                inner.relevant_ = np.arange(keep.size)
                inner._fit_svm(X[np.ix_(train, keep)], labels[train])
                decision[test] = inner._decide(np.asarray(X[np.ix_(test, keep)], dtype=np.float64))
        else:
            decision = self.decision_function(X)
        self.calibration_ = platt_scaling(decision, labels)
        return self

    def _fit_svm(self, A: npt.NDArray[Any], labels: npt.NDArray[np.bool_]) -> None:
        """The SVM on the kept features A: linear (coef_) or RBF (support_vectors_, dual_coef_,
        gamma_, on the standardised features)."""
        if self.kernel == "linear":
            model = linear_svm(self.C, self.penalty, self.tol, self.random_state).fit(A, labels)
            self.mean_, self.scale_, self.coef_, self.intercept_ = svm_parts(model)
        else:
            (self.mean_, self.scale_, self.gamma_, self.support_vectors_, self.dual_coef_,
             self.intercept_) = fit_rbf_svm(A, labels, float(self.C), float(self.gamma_scale))

    def _decide(self, A: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        Z = (A - self.mean_) / self.scale_
        if self.kernel == "linear":
            return np.asarray(Z @ self.coef_ + self.intercept_)
        return np.asarray(rbf_kernel(Z, self.support_vectors_, self.gamma_) @ self.dual_coef_ + self.intercept_)

    def decision_function(self, X: Any) -> npt.NDArray[np.float64]:
        """The SVM's signed decision (> 0: the positive class, afforded): the distance to the
        hyperplane, or with the RBF kernel its kernel expansion."""
        check_is_fitted(self, "intercept_")
        X = validate_data(self, X, dtype=[np.float64, np.float32], reset=False)
        return self._decide(np.asarray(X[:, self.relevant_], dtype=np.float64))

    def predict(self, X: Any) -> npt.NDArray[Any]:
        positive = self.decision_function(X) > 0
        return np.asarray(self.classes_[positive.astype(int)])

    def predict_proba(self, X: Any) -> npt.NDArray[np.float64]:
        """Calibrated probabilities of the two classes (columns in ``classes_`` order)."""
        p = sigmoid_probability(self.decision_function(X), *self.calibration_)
        return np.column_stack([1.0 - p, p])

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.classifier_tags.multi_class = False
        return tags
