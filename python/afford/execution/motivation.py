"""The motivation module of execution mode (thesis 5.4, Figure 5.12): a preferred direction, and the
order in which behaviours are asked for by how close each brings the robot to it."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from afford._core import Behaviour, Robot


def wrap(angle: float) -> float:
    """The angle in (-pi, pi] (rad)."""
    return math.atan2(math.sin(angle), math.cos(angle))


@dataclass(frozen=True)
class Motivation:
    """A preferred direction of travel.

    ``heading`` is a world-frame heading (rad, about +z from +x); None means "straight on, whatever
    way the robot faces" (the thesis's Figure 6.13 run: go forward as much as possible).
    """

    heading: float | None = None

    @classmethod
    def forward(cls) -> Motivation:
        """Prefer the least turning (move-forward, then the smooth turns, then the turns, then the sharp ones)."""
        return cls(None)

    @classmethod
    def towards(cls, heading_deg: float) -> Motivation:
        """Prefer ending up facing a world heading, in degrees."""
        if not math.isfinite(heading_deg):
            raise ValueError(f"heading_deg must be a finite angle in degrees, got {heading_deg}")
        return cls(math.radians(heading_deg))

    def rank(self, robot: Robot, behaviours: Sequence[Behaviour]) -> list[Behaviour]:
        """The behaviours, most preferred first: by how far from the preferred heading each leaves
        the robot, judged by its free-space heading change (ties keep the given order)."""
        yaw = robot.pose().yaw
        goal = yaw if self.heading is None else self.heading

        def miss(b: Behaviour) -> float:
            return abs(wrap(yaw + robot.free_space_outcome(b).heading_change - goal))

        return sorted(behaviours, key=miss)
