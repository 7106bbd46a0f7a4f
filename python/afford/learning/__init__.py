"""Learning (Algorithm 1's second phase): ReliefF feature selection and per-behaviour SVMs (the
thesis's linear form, or with a Gaussian kernel).

* ``relieff``: ReliefF as a scikit-learn selector, and its weights for many labelings and folds;
* ``classifier``: :class:`AffordanceClassifier`, one behaviour's learner as a scikit-learn classifier;
* ``search``: learn_behaviours, every behaviour's classifier chosen by cross-validation, fast
  (:class:`RBFGrid`: the kernel's candidates);
* ``symmetry``: the robot's left-right symmetry, each trial's mirror image as experience (:class:`Mirror`);
* ``model``: :class:`AffordanceModel`, every behaviour's learned perception, and its file format;
* ``perception``: what a model perceives, and perceiving only that;
* ``diagnostics``: why the accuracy is what it is (borderline outcomes, error anatomy, reliability);
* ``runner``: learning from an exploration store (afford learn), and its report.
"""

from afford.learning.classifier import AffordanceClassifier
from afford.learning.model import AffordanceModel, BehaviourModel
from afford.learning.relieff import ReliefF, relieff_folds, relieff_many
from afford.learning.search import DEFAULT_KERNEL, RBFGrid, learn_behaviour, learn_behaviours
from afford.learning.symmetry import Mirror

__all__ = ["DEFAULT_KERNEL", "AffordanceClassifier", "AffordanceModel", "BehaviourModel", "Mirror", "RBFGrid",
           "ReliefF", "learn_behaviour", "learn_behaviours", "relieff_folds", "relieff_many"]
