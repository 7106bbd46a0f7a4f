"""Execution mode (thesis 5.4 and 6.5): a motivation (a heading, or a patrol along a room), a
policy that perceives what the surroundings afford (learned, the obstacle-avoidance baseline, or
the oracle that asks the physics) and a navigator that acts on it; ``evaluation`` runs them over
many rooms side by side."""

from afford.execution.motivation import Motivation, Patrol
from afford.execution.navigation_run import BLOCKING_LABELS, PUSHABLE_LABELS, NavigationRun, Step
from afford.execution.navigator import Navigator
from afford.execution.network_policy import (
    NetworkPolicy,
    load_clean_networks,
    load_networks,
    model_networks,
    network_policy,
)
from afford.execution.policies import (
    AffordancePolicy,
    Decision,
    ExpectedProgress,
    ObstacleAvoidance,
    OraclePolicy,
    Policy,
    Preferences,
)

__all__ = [
    "AffordancePolicy",
    "BLOCKING_LABELS",
    "Decision",
    "ExpectedProgress",
    "Motivation",
    "NavigationRun",
    "Navigator",
    "NetworkPolicy",
    "ObstacleAvoidance",
    "OraclePolicy",
    "PUSHABLE_LABELS",
    "Patrol",
    "Policy",
    "Preferences",
    "Step",
    "load_clean_networks",
    "load_networks",
    "model_networks",
    "network_policy",
]
