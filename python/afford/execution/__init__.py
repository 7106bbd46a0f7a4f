"""Execution mode (thesis 5.4 and 6.5): a motivation, a policy that perceives what the surroundings
afford (learned, or the obstacle-avoidance baseline) and a navigator that acts on it."""

from afford.execution.motivation import Motivation
from afford.execution.navigator import BLOCKING_LABELS, PUSHABLE_LABELS, NavigationRun, Navigator, Step
from afford.execution.policies import AffordancePolicy, Decision, ObstacleAvoidance, Policy

__all__ = [
    "AffordancePolicy",
    "BLOCKING_LABELS",
    "Decision",
    "Motivation",
    "NavigationRun",
    "Navigator",
    "ObstacleAvoidance",
    "PUSHABLE_LABELS",
    "Policy",
    "Step",
]
