"""What one policy's run through one room of an evaluation records (plain data, what crosses back
from a worker process), and the goals an evaluation is held to: shared by afford.execution.evaluation,
which runs them, and afford.report.evaluation, which reports them."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass
class RoomRun:
    """One policy's run through one room, as plain data (what crosses back from a worker)."""

    seed: int
    policy: str
    metrics: dict[str, Any]
    path: list[list[float]] = field(default_factory=list)      # (n, 3) x, y, yaw (m, rad), world frame
    events: list[tuple[float, float, str]] = field(default_factory=list)  # (x, y, "stall" | "random-turn")
    end_poses: dict[str, list[float]] = field(default_factory=dict)  # portable object -> x, y, z, qw, qx, qy, qz
    seconds: float = 0.0


def turn_side_of(results: dict[str, Any]) -> str:
    """The side rule of an evaluation's random turns, as its results record it; results made
    before the rule was recorded turned at random."""
    return str(results.get("turn_side", "random"))


def retraces_of(results: dict[str, Any]) -> bool:
    """Whether an evaluation's navigator retraced where nothing was worth doing (Navigator's
    ``retrace``, every policy alike), as its results record it; results made before it was recorded did not."""
    return bool(results.get("retrace", False))


def preferences_of(results: dict[str, Any]) -> dict[str, Any]:
    """The preferences of an evaluation's rule, as its results record them; results made before
    the rule had a turn cost ran without one (0 m)."""
    return {"turn_cost": 0.0, **(results.get("preferences") or {})}


#: The goals an evaluation is held to (the issue "Acting in rooms never seen").
#: The kinds of step a run's contacts with what stayed put are counted by (a metric of each kind,
#: execution.evaluation.contacts_by_step): the behaviours the policy chose, and the navigator's own
#: moves, turns on the spot, backing off and retracing, which no perception of the behaviours rates.
CONTACT_STEPS = {"behaviour": "blocking_contacts_in_behaviours", "random-turn": "blocking_contacts_in_random_turns",
                 "turn-around": "blocking_contacts_in_turn_arounds", "back-off": "blocking_contacts_in_back_offs",
                 "retrace": "blocking_contacts_in_retraces"}

GOALS = {"max_stall_share": 0.02, "max_random_turn_share": 0.10, "min_oracle_share": 0.90,
         "min_rooms_with_fewer_contacts": 17 / 20}
