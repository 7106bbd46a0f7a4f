"""Every behaviour's affordance learned at once, as a scikit-learn meta-estimator: the search of
afford.learning.search (shared folds, one ReliefF distance pass, tau, C, penalty and kernel chosen
by cross-validation) behind ``AffordanceLearner(...).fit(X, outcomes)``, whose results are fitted
:class:`~afford.learning.classifier.AffordanceClassifier` objects, one per behaviour, and an
:class:`~afford.learning.model.AffordanceModel` to save and drive with."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
from sklearn.base import BaseEstimator, ClassifierMixin, MultiOutputMixin
from sklearn.utils.validation import check_is_fitted

from afford.learning.classifier import AffordanceClassifier, binary_labels
from afford.learning.grid import DEFAULT_CS, DEFAULT_PENALTIES, DEFAULT_RBF, SEARCH_TRIALS, RBFGrid, SearchConfig
from afford.learning.relieff import checked_features
from afford.learning.search import learn_behaviours
from afford.learning.svm import MAX_SHARE
from afford.resources import Stages

if TYPE_CHECKING:
    from afford._core import FeatureLayout
    from afford.learning.model import AffordanceModel
    from afford.learning.symmetry import Mirror


class AffordanceLearner(MultiOutputMixin, ClassifierMixin, BaseEstimator):  # type: ignore[misc]
    """Learns the affordance of every behaviour from the same trials (Algorithm 1's learning
    phase): for each, the AffordanceClassifier a grid search over tau, C and the penalty (and with
    the RBF kernel C and gamma) would choose on shared folds, refitted on every trial and
    calibrated on the folds' held-out decisions.

    Why so many parameters: they are SearchConfig's settings, one per hyper-parameter of the
    search, each a keyword with a default, as scikit-learn's estimators take them (so that
    get_params and clone see each), with ``random_state`` for SearchConfig's ``seed``, and
    ``progress``.

    Parameters
    ----------
    n_neighbors : int, default 10
        ReliefF's k.
    taus : array-like or None, default None
        The thresholds tried (None: default_taus of each behaviour's weights, up to max_share).
    cv : int, default 5
        The folds of the cross-validation.
    Cs, penalties : sequences, default DEFAULT_CS and DEFAULT_PENALTIES
        The linear SVM's C values and penalties tried.
    n_samples : int or None, default None
        ReliefF's m (None: every trial once).
    max_share : float or None, default MAX_SHARE
        The largest share of the features tau may keep.
    search_trials : int or None, default SEARCH_TRIALS
        The cross-validation scores the first search_trials trials (None: all).
    kernel : {"linear", "rbf"}, default "linear"
        The SVM's kernel.
    rbf : RBFGrid or None, default None
        The RBF kernel's candidates (None: DEFAULT_RBF).
    mirror : Mirror or None, default None
        Learn from each trial's mirror image too (the behaviours' outcomes must name every twin).
    n_jobs : int, default 1
        ReliefF's threads and the SVM fits' processes (-1: every core).
    random_state : int, default 0
        Seeds the folds, ReliefF's sampling and the SVMs.
    progress : bool, default False
        Show the stages' progress bars.

    Attributes
    ----------
    behaviours_ : list of str
        The behaviours learned, in the order of the outcomes.
    estimators_ : list of AffordanceClassifier
        Each behaviour's fitted classifier.
    linear_estimators_ : list of AffordanceClassifier
        With the RBF kernel, each behaviour's linear SVM of the same search (the thesis's form).
    classes_ : ndarray of shape (2,), or list of them
        The two labels; a list of each behaviour's, when they differ between behaviours.
    stages_ : dict
        The seconds and peak memory of the search's stages (Stages.as_json).

    Notes
    -----
    ``predict`` is each SVM's sign, the thesis's rule and the one behind every accuracy afford
    reports; ``predict_proba`` is Platt's sigmoid of the same decision, fitted on held-out folds.
    The sigmoid's 0.5 need not lie at decision 0, so the two disagree on the trials between (as
    scikit-learn's ``SVC(probability=True)`` does): for a decision by probability, threshold
    ``predict_proba`` yourself. That is why scikit-learn's ``check_classifier_multioutput``, which
    asks them to agree, is the one estimator check the learner fails.

    Examples
    --------
    >>> import numpy as np
    >>> from afford.learning import AffordanceLearner
    >>> rng = np.random.default_rng(0)
    >>> X = rng.random((200, 60))
    >>> outcomes = {"move-forward": X[:, 5] > 0.4, "turn-left": X[:, 7] + X[:, 8] > 1.0}
    >>> learner = AffordanceLearner(cv=3, max_share=0.05, Cs=(0.1,)).fit(X, outcomes)
    >>> learner.behaviours_
    ['move-forward', 'turn-left']
    >>> 5 in learner.estimators_[0].relevant_, 7 in learner.estimators_[1].relevant_   # what decides each
    (True, True)
    >>> [p.shape for p in learner.predict_proba(X[:4])]         # scikit-learn's, per behaviour
    [(4, 2), (4, 2)]
    """

    def __init__(self, n_neighbors: int = 10, taus: npt.ArrayLike | None = None, cv: int = 5,
                 Cs: Sequence[float] = DEFAULT_CS, penalties: Sequence[str] = DEFAULT_PENALTIES,
                 n_samples: int | None = None, max_share: float | None = MAX_SHARE,
                 search_trials: int | None = SEARCH_TRIALS, kernel: str = "linear", rbf: RBFGrid | None = None,
                 mirror: Mirror | None = None, n_jobs: int = 1, random_state: int = 0, progress: bool = False) -> None:
        self.n_neighbors = n_neighbors
        self.taus = taus
        self.cv = cv
        self.Cs = Cs
        self.penalties = penalties
        self.n_samples = n_samples
        self.max_share = max_share
        self.search_trials = search_trials
        self.kernel = kernel
        self.rbf = rbf
        self.mirror = mirror
        self.n_jobs = n_jobs
        self.random_state = random_state
        self.progress = progress

    def config(self) -> SearchConfig:
        """The search's settings of these parameters (checked).

        Raises
        ------
        ValueError
            For a setting out of its range (as SearchConfig).
        """
        settings = {k: v for k, v in self.get_params().items() if k not in ("random_state", "progress", "rbf")}
        return SearchConfig(**settings, rbf=self.rbf if self.rbf is not None else DEFAULT_RBF, seed=self.random_state)

    def fit(self, X: Any, y: Any, behaviours: Sequence[str] | None = None) -> AffordanceLearner:
        """Learns every behaviour of ``y`` from the trials X (n, d).

        Parameters
        ----------
        X : array-like of shape (n, d)
            The trials' features.
        y : mapping of behaviour name to (n,) outcomes, or array-like of shape (n,) or (n, k)
            Each behaviour's outcome per trial (True: afforded); an array's columns are named by
            ``behaviours`` (default "0", "1", ...; a 1-D array: one behaviour, "0"). Each column
            holds two classes; the second in sorted order is the afforded one.
        behaviours : sequence of str, optional
            The names of an array's columns.

        Raises
        ------
        ValueError
            For NaN or infinite features, outcomes of other than two classes, too few trials of an
            outcome for the folds and ReliefF's k, or bad settings (naming the behaviour).
        """
        config = self.config()
        if isinstance(y, Mapping):
            names = [str(n) for n in y]
            X = checked_features(self, X)
            columns = [np.asarray(y[n]) for n in y]
            self._single = False
        else:
            X, Y = checked_features(self, X, y, multi_output=True)
            self._single = np.ndim(Y) == 1
            columns = [Y] if self._single else [np.asarray(Y)[:, j] for j in range(np.shape(Y)[1])]
            names = [str(n) for n in behaviours] if behaviours is not None else [str(j) for j in range(len(columns))]
            if len(names) != len(columns):
                raise ValueError(f"behaviours names {len(names)} columns, but y has {len(columns)}")
        outcomes: dict[str, npt.NDArray[np.bool_]] = {}
        classes: list[npt.NDArray[Any]] = []
        for name, column in zip(names, columns, strict=True):
            labels, outcomes[name] = binary_labels(column, f"behaviour {name!r}")
            classes.append(labels)
        stages = Stages()
        linear: dict[str, AffordanceClassifier] | None = {} if config.kernel == "rbf" else None
        models = learn_behaviours(X, outcomes, config, progress=self.progress, stages=stages, linear_models=linear)
        self.behaviours_ = names
        self.estimators_ = [models[n] for n in names]
        self.linear_estimators_ = [linear[n] for n in names] if linear is not None else []
        for m, labels in zip(self.estimators_ + self.linear_estimators_, classes + classes, strict=False):
            m.classes_ = labels
        # One array when every behaviour has the same two labels (as a multi-label classifier's
        # classes_, which classes_[decision > 0] reads), else one per behaviour.
        same = all(len(c) == len(classes[0]) and np.array_equal(c, classes[0]) for c in classes)
        self.classes_ = classes[0] if self._single or same else classes
        self.stages_ = stages.as_json()
        return self

    def decision_function(self, X: Any) -> npt.NDArray[np.float64]:
        """Each behaviour's signed decision (> 0: afforded): (n,) for one behaviour, (n, k) for k."""
        decisions = [m.decision_function(X) for m in self._fitted()]
        return decisions[0] if self._single else np.column_stack(decisions)

    def predict(self, X: Any) -> npt.NDArray[Any]:
        """Each behaviour's label: (n,) for one behaviour, (n, k) for k."""
        labels = [m.predict(X) for m in self._fitted()]
        return labels[0] if self._single else np.column_stack(labels)

    def predict_proba(self, X: Any) -> Any:
        """scikit-learn's calibrated probabilities: (n, 2) for one behaviour, a list of them, one
        per behaviour, for several (MultiOutputClassifier's form)."""
        probabilities = [m.predict_proba(X) for m in self._fitted()]
        return probabilities[0] if self._single else probabilities

    def score(self, X: Any, y: Any, sample_weight: Any = None) -> float:
        """The mean accuracy over the behaviours (each behaviour's on all of its outcomes)."""
        from sklearn.metrics import accuracy_score

        pred = self.predict(X)
        if isinstance(y, Mapping):
            y = np.column_stack([np.asarray(y[n]) for n in self.behaviours_])
        y = np.asarray(y)
        if self._single:
            return float(accuracy_score(y, pred, sample_weight=sample_weight))
        return float(np.mean([accuracy_score(y[:, j], pred[:, j], sample_weight=sample_weight)
                              for j in range(y.shape[1])]))

    def _fitted(self) -> list[AffordanceClassifier]:
        check_is_fitted(self, "estimators_")
        return list(self.estimators_)

    def to_model(self, layout: FeatureLayout | None = None, info: dict[str, Any] | None = None,
                 clean: AffordanceLearner | None = None) -> AffordanceModel:
        """The AffordanceModel of the learned behaviours (and of ``clean``'s, a learner fitted on
        whether each behaviour stays clean), for ``layout``'s features, to save or drive with.

        Raises
        ------
        ValueError
            When the features are not ``layout``'s (default FeatureLayout()).
        """
        from afford._core import FeatureLayout
        from afford.learning.model import AffordanceModel

        layout = layout if layout is not None else FeatureLayout()
        if self.n_features_in_ != layout.size:
            raise ValueError(f"the learner was fitted on {self.n_features_in_} features; the layout has {layout.size}")
        named = dict(zip(self.behaviours_, self._fitted(), strict=True))
        return AffordanceModel(named, layout, info,
                               dict(zip(clean.behaviours_, clean._fitted(), strict=True)) if clean else None)

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.classifier_tags.multi_class = False
        tags.target_tags.multi_output = True
        tags.target_tags.single_output = True
        return tags
