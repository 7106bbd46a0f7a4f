"""Learning (Algorithm 1's second phase): ReliefF feature selection and per-behaviour SVMs (the
thesis's linear form, or with a Gaussian kernel).

* ``relieff``: ReliefF as a scikit-learn selector, and its weights for many labelings and folds;
* ``svm``: the linear and RBF SVMs, their settings' checks, the taus and Platt's calibration;
* ``classifier``: :class:`AffordanceClassifier`, one behaviour's learned affordance (the one type
  of it) as a scikit-learn classifier;
* ``grid``: what the search tries (:class:`SearchConfig`, :class:`RBFGrid`) and how it scores a fold;
* ``search``: learn_behaviours, every behaviour's classifier chosen by cross-validation, fast;
* ``learner``: :class:`AffordanceLearner`, that search as a scikit-learn meta-estimator;
* ``symmetry``: the robot's left-right symmetry, each trial's mirror image as experience (:class:`Mirror`);
* ``model``: :class:`AffordanceModel`, every behaviour's learned perception, and its file format;
* ``network``: :class:`GridNetwork`, a convolutional network over the grid tensor answering every
  behaviour at once (trained with PyTorch, deciding with numpy);
* ``perception``: what a model perceives, and perceiving only that;
* ``diagnostics``: why the accuracy is what it is (borderline outcomes, error anatomy, reliability);
* ``runner``: learning from an exploration store (afford learn), and its report.
"""

from afford._moved import moved
from afford.learning.classifier import AffordanceClassifier
from afford.learning.learner import AffordanceLearner
from afford.learning.model import AffordanceModel
from afford.learning.network import GridNetwork, NetworkConfig, train_network
from afford.learning.relieff import ReliefF, relieff_folds, relieff_many, relieff_stream
from afford.learning.search import DEFAULT_KERNEL, RBFGrid, SearchConfig, learn_behaviour, learn_behaviours
from afford.learning.symmetry import Mirror

# BehaviourModel is AffordanceClassifier now (one release: a function making one, with a warning).
__getattr__ = moved(__name__, {"BehaviourModel": "afford.learning.behaviour_model"})

__all__ = ["DEFAULT_KERNEL", "AffordanceClassifier", "AffordanceLearner", "AffordanceModel", "GridNetwork", "Mirror",
           "NetworkConfig", "RBFGrid", "ReliefF", "SearchConfig", "learn_behaviour", "learn_behaviours",
           "relieff_folds", "relieff_many", "relieff_stream", "train_network"]
