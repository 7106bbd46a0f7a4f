"""Learning (Algorithm 1's second phase): ReliefF feature selection and per-behaviour classifiers."""

from afford.learning.relieff import ReliefF

__all__ = ["ReliefF"]
