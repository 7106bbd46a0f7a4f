"""One behaviour's learned affordance, the one type of it (sections 5.3.1-5.3.2 and 5.4): a
scikit-learn classifier of ReliefF selection, standardisation and an SVM (the thesis's linear one,
or one with a Gaussian kernel), with probabilities calibrated on held-out folds (Platt scaling),
and the corrections execution adds to it.

:class:`AffordanceClassifier` has tau, the SVM's penalty (L1 or L2), C and its kernel as
hyper-parameters, so that GridSearchCV, cross_val_score and CalibratedClassifierCV work on it as
on any estimator. :class:`~afford.learning.learner.AffordanceLearner` makes the same choice for
every behaviour at once, as a grid search over them would, faster; its results are fitted
AffordanceClassifiers, which :class:`~afford.learning.model.AffordanceModel` saves and loads.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted

from afford._moved import moved
from afford.learning.relieff import check_n_neighbors, checked_features, relieff_folds
from afford.learning.svm import (
    KERNELS,
    MAX_SHARE,
    check_svm,
    fit_rbf_svm,
    kept,
    linear_svm,
    platt_scaling,
    rbf_kernel,
    sigmoid_probability,
    svm_parts,
)

#: How near (RMS difference per standardised feature) a scene must be to a remembered one for its
#: correction (AffordanceClassifier.update) to count fully: chosen between what a re-scan of the
#: same place (other noise) and the same place turned 10 degrees differ by, on the move-forward
#: model in the cluttered room, so that a re-scan keeps most of the correction and a turned scene
#: little of it.
CORRECTION_RADIUS = 0.45

#: What a fitted classifier holds (fitted_from sets these; fit computes them). The RBF ones only
#: with kernel "rbf"; cv_curve_ is what a search scored, empty after a plain fit.
STATE = ("relevant_", "mean_", "scale_", "coef_", "intercept_", "feature_importances_", "calibration_",
         "cv_curve_", "support_vectors_", "dual_coef_", "gamma_", "mirror_of_", "corrections_",
         "correction_weights_")

#: The names of the BehaviourModel this type replaced, and their new ones (read with a warning
#: for one release).
LEGACY_NAMES = {"relevant": "relevant_", "mean": "mean_", "scale": "scale_", "coef": "coef_",
                "intercept": "intercept_", "weights": "feature_importances_", "calibration": "calibration_",
                "cv_curve": "cv_curve_", "support": "support_vectors_", "dual": "dual_coef_", "gamma": "gamma_",
                "mirror_of": "mirror_of_", "corrections": "corrections_", "correction_weights": "correction_weights_",
                "n_support": "n_support_", "decision": "decision_function"}

# The SVM helpers lived here before afford.learning.svm.
__getattr__ = moved(__name__, {name: "afford.learning.svm" for name in (
    "SELECTION_TOL", "PENALTIES", "MIN_C", "MAX_C", "check_svm_grid", "check_C", "squared_distances",
    "PRECOMPUTED_ROWS", "standardisation", "default_taus")})


def binary_labels(y: Any, what: str = "y") -> tuple[npt.NDArray[Any], npt.NDArray[np.bool_]]:
    """y's two classes (sorted; the second is "afforded") and y as booleans of the second.

    Raises
    ------
    ValueError
        Unless y holds exactly two classes (scikit-learn's wording for a binary-only classifier),
        naming ``what`` holds how many.
    """
    from sklearn.utils.multiclass import type_of_target

    check_classification_targets(y)
    classes, codes = np.unique(y, return_inverse=True)
    if len(classes) != 2:
        raise ValueError(f"Only binary classification is supported (afforded or not). The type of the target is "
                         f"{type_of_target(y, input_name='y')}: {what} has {len(classes)} "
                         f"class{'es' if len(classes) != 1 else ''}, expected 2")
    return classes, codes.astype(bool)


class AffordanceClassifier(ClassifierMixin, BaseEstimator):  # type: ignore[misc]
    """One behaviour's affordance from range-image features: ReliefF selection, standardisation
    and an SVM, with probabilities calibrated on held-out folds.

    Why so many parameters: they are its hyper-parameters, each a keyword with a default, as
    scikit-learn's estimators take them (so that get_params, clone and a grid search see each).

    Parameters
    ----------
    tau : float or None, default None
        Keep the features of ReliefF weight >= tau (the best one when none is). None: the
        ``max_share`` best.
    penalty : {"l2", "l1"}, default "l2"
        The linear SVM's penalty; L1 sets the coefficients of some kept features to zero.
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
    behaviour : str or None, default None
        The behaviour whose affordance this is (Table 5.1's name), for messages and model files.
    correction_radius : float, default CORRECTION_RADIUS
        How far a correction learned in execution reaches (see update).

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
        The linear SVM's weights on the standardised kept features (empty with the RBF kernel);
        ``intercept_`` the SVM's bias.
    support_vectors_, dual_coef_, gamma_ : ndarray of shape (m, n_relevant), (m,) and float
        With the RBF kernel: the standardised support vectors, their dual coefficients and gamma.
    calibration_ : tuple (a, b) or None
        Platt's sigmoid: P(positive) = 1 / (1 + exp(a * decision + b)); None for a model of schema
        version 1, which predicts but has no probabilities.
    cv_curve_ : list of dict
        Every candidate a search scored (tau, C, penalty or gamma_scale, n_relevant, cv_accuracy);
        empty after a plain fit.
    corrections_, correction_weights_ : ndarray of shape (k, n_relevant) and (k,), or None
        Scenes where the behaviour did otherwise than the SVM said (update), standardised, and each
        one's weight in the decision.
    mirror_of_ : str or None
        The behaviour whose model this is the mirror image of (Mirror.model), if it is one.

    Examples
    --------
    >>> import numpy as np
    >>> from afford.learning import AffordanceClassifier
    >>> X, noise = np.random.default_rng(0).random((120, 40)), np.random.default_rng(1).standard_normal(120)
    >>> y = X[:, 3] + 0.1 * noise > 0.5                       # feature 3 decides, with noise
    >>> clf = AffordanceClassifier(max_share=0.05, C=0.1).fit(X, y)
    >>> clf.relevant_.size, 3 in clf.relevant_                 # the two best by ReliefF: 3 among them
    (2, True)
    >>> clf.predict_proba(X[:2]).shape                         # scikit-learn's (n, 2)
    (2, 2)
    """

    if TYPE_CHECKING:  # the fitted state (STATE), set by fit or fitted_from; documented under Attributes
        classes_: npt.NDArray[Any]
        relevant_: npt.NDArray[np.intp]
        mean_: npt.NDArray[np.float64]
        scale_: npt.NDArray[np.float64]
        coef_: npt.NDArray[np.float64]
        intercept_: float
        feature_importances_: npt.NDArray[np.float64]
        calibration_: tuple[float, float] | None
        cv_curve_: list[dict[str, Any]]
        support_vectors_: npt.NDArray[np.float64]
        dual_coef_: npt.NDArray[np.float64]
        gamma_: float
        mirror_of_: str | None
        corrections_: npt.NDArray[np.float64] | None
        correction_weights_: npt.NDArray[np.float64] | None

    def __init__(self, tau: float | None = None, penalty: str = "l2", C: float = 1.0, n_neighbors: int = 10,
                 n_samples: int | None = None, max_share: float = MAX_SHARE, calibration_cv: int = 3,
                 tol: float = 1e-4, n_jobs: int = 1, random_state: int = 0, kernel: str = "linear",
                 gamma_scale: float = 1.0, behaviour: str | None = None,
                 correction_radius: float = CORRECTION_RADIUS) -> None:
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
        self.behaviour = behaviour
        self.correction_radius = correction_radius

    # ------------------------------------------------------------------ made from its parts

    @classmethod
    def fitted_from(cls, params: Mapping[str, Any], **state: Any) -> AffordanceClassifier:
        """A fitted classifier of these hyper-parameters and this fitted state (names of STATE),
        as a search or a model file has it: classes False and True, its features those of
        ``feature_importances_``. What ``state`` leaves out is empty (no corrections, no cv curve,
        no mirror).

        Raises
        ------
        TypeError
            For a state name not in STATE.
        """
        unknown = sorted(set(state) - set(STATE))
        if unknown:
            raise TypeError(f"fitted_from: unknown state {', '.join(unknown)}; expected names of {', '.join(STATE)}")
        clf = cls(**params)
        clf.classes_ = np.array([False, True])
        clf.cv_curve_, clf.mirror_of_, clf.corrections_, clf.correction_weights_ = [], None, None, None
        clf.calibration_ = None
        for name, value in state.items():
            setattr(clf, name, value)
        clf.n_features_in_ = int(np.asarray(clf.feature_importances_).size)
        clf._keep_norms()
        return clf

    def with_state(self, **state: Any) -> AffordanceClassifier:
        """A copy of this fitted classifier with some of its state replaced (names of STATE); the
        arrays it does not replace are shared, as copy.copy shares them."""
        return type(self).fitted_from(self.get_params(), **{**self._state(), **state})

    def _state(self) -> dict[str, Any]:
        return {name: getattr(self, name) for name in STATE if name in vars(self)}

    # ------------------------------------------------------------------ fitting

    def _keep(self, weights: npt.NDArray[np.float64]) -> npt.NDArray[np.intp]:
        if self.tau is not None:
            return kept(weights, float(self.tau))
        count = max(1, int(self.max_share * weights.size))
        return np.sort(np.argsort(-weights, kind="stable")[:count])

    def _check_params(self) -> None:
        check_n_neighbors(self.n_neighbors)
        if not isinstance(self.calibration_cv, (int, np.integer)) or self.calibration_cv < 2:
            raise ValueError(f"calibration_cv must be an int >= 2, got {self.calibration_cv!r}")
        if self.tau is None and not (0 < self.max_share <= 1):
            raise ValueError(f"max_share must be in (0, 1], got {self.max_share!r}")
        check_svm(self.C, self.penalty)
        if self.kernel not in KERNELS:
            raise ValueError(f"kernel must be 'linear' or 'rbf', got {self.kernel!r}")
        if self.kernel == "rbf" and not (isinstance(self.gamma_scale, (int, float)) and np.isfinite(self.gamma_scale)
                                         and self.gamma_scale > 0):
            raise ValueError(f"gamma_scale must be a positive finite number, got {self.gamma_scale!r}")

    def fit(self, X: Any, y: Any) -> AffordanceClassifier:
        """ReliefF on (X, y), the kept features, the SVM and the calibration.

        Raises
        ------
        ValueError
            For NaN or infinite features, labels of other than two classes, or bad parameters.
        """
        from sklearn.model_selection import StratifiedKFold

        self._check_params()
        X, y = checked_features(self, X, y)
        self.classes_, labels = binary_labels(y)
        codes = labels.astype(int)
        folds = None
        if np.bincount(codes).min() >= self.calibration_cv:
            folds = list(StratifiedKFold(self.calibration_cv, shuffle=True, random_state=self.random_state)
                         .split(X, codes))
        m = None if self.n_samples is None else min(int(self.n_samples), X.shape[0])
        weights, fold_weights = relieff_folds(X, labels[None], [np.sort(t) for t, _ in folds] if folds else [],
                                              self.n_neighbors, m, self.random_state, self.n_jobs)
        self.feature_importances_ = weights[0]
        self.relevant_ = self._keep(self.feature_importances_)
        self.cv_curve_, self.mirror_of_, self.corrections_, self.correction_weights_ = [], None, None, None
        self._fit_svm(X[:, self.relevant_], labels)
        if folds:  # held-out decisions of models that never saw them
            decision = np.empty(X.shape[0])
            for (train, test), w in zip(folds, fold_weights, strict=True):
                keep = self._keep(w[0])
                inner = AffordanceClassifier(**self.get_params())
                inner.relevant_ = np.arange(keep.size)
                inner._fit_svm(X[np.ix_(train, keep)], labels[train])
                decision[test] = inner._svm(inner._standardise(np.asarray(X[np.ix_(test, keep)], dtype=np.float64)))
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
            self.coef_ = np.zeros(0)
            self._keep_norms()

    # ------------------------------------------------------------------ deciding

    def _standardise(self, A: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        return np.asarray((A - self.mean_) / self.scale_)

    def _svm(self, Z: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """The SVM's decision on standardised relevant features (n, n_relevant)."""
        if self.kernel == "linear":
            return np.asarray(Z @ self.coef_ + self.intercept_)
        support = self.support_vectors_
        norms = vars(self).get("_support_norms")  # kept when the support vectors were set
        b2 = norms[1] if norms is not None and norms[0] is support else None
        return np.asarray(rbf_kernel(Z, support, self.gamma_, b2) @ self.dual_coef_ + self.intercept_)

    def _keep_norms(self) -> None:
        """|support_i|^2, once per support array: a scan's decision then costs one product."""
        if self.kernel != "linear":
            support = self.support_vectors_
            self._support_norms = (support, (support * support).sum(axis=1))

    def _decide(self, Z: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """The SVM's decision, plus the corrections learned in execution near the scenes they came
        from, on standardised relevant features."""
        f = self._svm(Z)
        corrections, weights = self.corrections_, self.correction_weights_
        if corrections is not None and weights is not None and len(corrections):
            d2 = ((Z[:, None, :] - corrections[None, :, :]) ** 2).sum(axis=2)
            f = f + np.exp(-d2 / (2 * self.correction_radius ** 2 * Z.shape[1])) @ weights
        return np.asarray(f)

    def decision_function(self, X: Any) -> npt.NDArray[np.float64]:
        """The signed decision (> 0: the positive class, afforded) for feature vectors (n, d): the
        SVM's distance to its hyperplane, or with the RBF kernel its kernel expansion, plus the
        corrections learned in execution."""
        check_is_fitted(self, "intercept_")
        X = checked_features(self, X, reset=False)
        return self._decide(self._standardise(np.asarray(X[:, self.relevant_], dtype=np.float64)))

    def predict(self, X: Any) -> npt.NDArray[Any]:
        """The label of each feature vector (n, d): ``classes_[1]`` where afforded."""
        positive = self.decision_function(X) > 0
        return np.asarray(self.classes_[positive.astype(int)])

    def predict_proba(self, X: Any) -> npt.NDArray[np.float64]:
        """Calibrated probabilities of the two classes (columns in ``classes_`` order: the second is
        P(afforded)): Platt's sigmoid of the decision, whose 0.5 need not lie at the decision's 0, so
        near the boundary it may disagree with :meth:`predict` (as ``SVC(probability=True)``).

        Raises
        ------
        ValueError
            For a model without calibration (learned by an afford before schema version 2).
        """
        f = self.decision_function(X)
        if self.calibration_ is None:
            raise ValueError(f"{self.behaviour or 'the model'}: the model holds no calibration (schema version 1): "
                             "relearn it for probabilities")
        p = sigmoid_probability(f, *self.calibration_)
        return np.column_stack([1.0 - p, p])

    @property
    def n_support_(self) -> int:
        """The RBF SVM's support vectors (0 for a linear one)."""
        check_is_fitted(self, "intercept_")
        return 0 if self.kernel == "linear" else int(self.support_vectors_.shape[0])

    # ------------------------------------------------------------------ experience

    def update(self, features: npt.ArrayLike, afforded: bool) -> float:
        """Learns from one experience in execution: the features (d,) or (1, d) of the scan the
        behaviour was chosen on, and whether it then succeeded. Where the decision there was not
        already a margin of 1 on the right side, a correction centred on this scene is added whose
        weight brings it to exactly that margin; it fades with the distance from the scene (a
        Gaussian of width correction_radius per standardised feature), so that the same mistake in
        the same place is not made again while the answers elsewhere stay what they were. The SVM
        itself is left as it was, and the arrays of corrections are replaced, never written into
        (so a copy.copy of the classifier learns apart from it). Returns the new decision here.
        """
        x = np.atleast_2d(np.asarray(features, dtype=np.float64))
        z = self._standardise(x[:, self.relevant_])
        y = 1.0 if afforded else -1.0
        f = float(self.decision_function(x)[0])
        if y * f < 1.0 - 1e-9:  # a margin short of 1 (not by rounding alone)
            self.corrections_ = z if self.corrections_ is None else np.vstack([self.corrections_, z])
            prior = self.correction_weights_ if self.correction_weights_ is not None else np.zeros(0)
            self.correction_weights_ = np.append(prior, y - f)
        return float(self.decision_function(x)[0])

    def curve(self) -> list[dict[str, Any]]:
        """The cross-validated accuracy of the linear SVM against tau (Figures 6.3, 6.4): at the
        chosen penalty and C; for an RBF model, at the penalty and C of the best linear candidate
        (the search scores the linear form over the whole tau grid first)."""
        linear = [c for c in self.cv_curve_ if c.get("kernel", "linear") == "linear"]
        C, penalty = self.C, self.penalty
        if self.kernel != "linear" and linear:
            best = max(linear, key=lambda c: c["cv_accuracy"])
            C, penalty = best["C"], best.get("penalty", "l2")
        return sorted((c for c in linear if c.get("C", C) == C and c.get("penalty", penalty) == penalty),
                      key=lambda c: c["tau"])

    def __getattr__(self, name: str) -> Any:
        # BehaviourModel's names, for one release (only reached when normal lookup fails).
        new = LEGACY_NAMES.get(name)
        if new is None and name != "probability":
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        warnings.warn(f"BehaviourModel.{name} is AffordanceClassifier."
                      f"{new or 'predict_proba(X)[:, 1]'} now; the old name goes in the next release",
                      DeprecationWarning, stacklevel=2)
        if name == "probability":
            return lambda X: self.predict_proba(np.atleast_2d(X))[:, 1]
        if name == "decision":
            return lambda X: self.decision_function(np.atleast_2d(X))
        return getattr(self, str(new))

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.classifier_tags.multi_class = False
        return tags

