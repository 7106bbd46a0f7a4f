"""The layout of an exploration store: its schema, its arrays and their types, and the sizes it is
made for (the table of afford.exploration.repository's docstring)."""

from __future__ import annotations

SCHEMA = "afford.exploration"
SCHEMA_VERSION = 2  # 2: commit records are JSON lines with digests; 1 (read only): a chunk index a line
#: The largest run a store is made for (10 M trials: ~1.4 TB of features before compression), and
#: the largest chunk (each chunk is held in memory whole before it is written: 1,024 rows ~ 144 MB).
MAX_TRIALS = 10_000_000
MAX_CHUNK = 1024
PER_BEHAVIOUR = {"success": "bool", "longitudinal": "float32", "lateral": "float32", "heading_change": "float32",
                 "touched": "int16", "blocking_contact": "bool", "simulated_steps": "int16",
                 "remaining_reach": "float32", "remaining_turn": "float32"}
ARRAYS = ("features", *PER_BEHAVIOUR, "seeds", "environments", "categories", "range_images")
#: The arrays every store has had since schema 1 (the others came later, or are optional).
CORE_ARRAYS = ("features", "success", "seeds", "environments", "categories")


def check_size(n_trials: int, chunk: int) -> None:
    """Refuses a trial count or chunk size a store is not made for, before anything is allocated."""
    if not 1 <= n_trials <= MAX_TRIALS:
        raise ValueError(f"the number of trials must be 1 .. {MAX_TRIALS:,}, got {n_trials:,}")
    if not 1 <= chunk <= MAX_CHUNK:
        raise ValueError(f"the chunk size must be 1 .. {MAX_CHUNK:,} trials, got {chunk:,}")
