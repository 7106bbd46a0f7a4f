"""Exploration (Algorithm 1's first phase, Table 6.1): seeded environments, trials that scan and
try every behaviour, many of them on any executor, into a crash-safe Zarr repository."""

from afford.exploration.environments import (
    CATEGORIES,
    EnvironmentConfig,
    EnvironmentSpec,
    generate,
    random_object,
)
from afford.exploration.repository import Repository, StoreDamageError, Verification
from afford.exploration.runner import RunSummary, format_summary, run_trials
from afford.exploration.trial import TrialConfig, TrialResult, run_trial, trial_seed

__all__ = [
    "CATEGORIES",
    "EnvironmentConfig",
    "EnvironmentSpec",
    "generate",
    "random_object",
    "Repository",
    "StoreDamageError",
    "Verification",
    "RunSummary",
    "format_summary",
    "run_trials",
    "TrialConfig",
    "TrialResult",
    "run_trial",
    "trial_seed",
]
