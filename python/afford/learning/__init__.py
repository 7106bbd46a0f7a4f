"""Learning (Algorithm 1's second phase): ReliefF feature selection and per-behaviour linear SVMs."""

from afford.learning.affordance import AffordanceModel, BehaviourModel, learn_behaviour, learn_behaviours
from afford.learning.relieff import ReliefF, relieff_many

__all__ = ["AffordanceModel", "BehaviourModel", "ReliefF", "learn_behaviour", "learn_behaviours", "relieff_many"]
