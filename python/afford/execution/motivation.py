"""The motivation module of execution mode (thesis 5.4, Figure 5.12): a preferred direction, and the
order in which behaviours are asked for by how close each brings the robot to it.

* :class:`Motivation` is a fixed world heading, or "straight on" (the thesis's Figure 6.13 run).
* :class:`Patrol` goes back and forth along a room: its heading is +x until the robot passes the
  east turn line, then -x until it passes the west one, so that a long run keeps measuring how well
  the robot traverses the room instead of how it wanders once it has arrived.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from afford._core import Behaviour, Robot


def wrap(angle: float) -> float:
    """The angle in (-pi, pi] (rad)."""
    return math.atan2(math.sin(angle), math.cos(angle))


def rank_towards(robot: Robot, behaviours: Sequence[Behaviour], heading: float | None) -> list[Behaviour]:
    """The behaviours, most preferred first: by how far from ``heading`` (world, rad; None: the
    robot's own heading) each leaves the robot, judged by its free-space heading change (ties keep
    the given order)."""
    yaw = robot.pose().yaw
    goal = yaw if heading is None else heading

    def miss(b: Behaviour) -> float:
        return abs(wrap(yaw + robot.free_space_outcome(b).heading_change - goal))

    return sorted(behaviours, key=miss)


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

    def update(self, robot: Robot) -> float | None:
        """The heading for the robot's next decision (a fixed motivation does not change)."""
        return self.heading

    def rank(self, robot: Robot, behaviours: Sequence[Behaviour]) -> list[Behaviour]:
        """The behaviours, most preferred first (rank_towards this motivation's heading)."""
        return rank_towards(robot, behaviours, self.heading)


class Patrol:
    """Back and forth along the x axis of a room: heading +x (0 rad) until the robot's origin lies
    at or beyond ``x_max``, then -x (pi) until it lies at or before ``x_min``, and so on.

    ``reversals`` counts the turns of the heading so far; ``heading`` is the current one.
    """

    def __init__(self, x_min: float, x_max: float, heading: float = 0.0) -> None:
        if not (math.isfinite(x_min) and math.isfinite(x_max) and x_min < x_max):
            raise ValueError(f"a patrol needs finite turn lines x_min < x_max (m), got {x_min} and {x_max}")
        if heading not in (0.0, math.pi):
            raise ValueError(f"a patrol's heading is 0 (+x) or pi (-x) rad, got {heading}")
        self.x_min, self.x_max = float(x_min), float(x_max)
        self.heading: float = heading
        self.reversals = 0

    @classmethod
    def of_room(cls, length: float, margin: float = 1.2) -> Patrol:
        """The patrol of a room ``length`` m long centred on x = 0 (afford.execution.rooms): it
        turns ``margin`` m before each end wall, where the robot still has room to turn."""
        if not (math.isfinite(length) and math.isfinite(margin) and 0 <= margin < length / 2):
            raise ValueError(f"margin must be in [0, length / 2) m, got {margin} for a {length} m room")
        return cls(-length / 2 + margin, length / 2 - margin)

    def update(self, robot: Robot) -> float:
        """The heading for the robot's next decision: reversed when the robot has passed the turn
        line ahead of it."""
        x = float(robot.pose().position[0])
        if self.heading == 0.0 and x >= self.x_max:
            self.heading, self.reversals = math.pi, self.reversals + 1
        elif self.heading == math.pi and x <= self.x_min:
            self.heading, self.reversals = 0.0, self.reversals + 1
        return self.heading

    def rank(self, robot: Robot, behaviours: Sequence[Behaviour]) -> list[Behaviour]:
        """The behaviours, most preferred first, towards the current heading."""
        return rank_towards(robot, behaviours, self.heading)

    def __repr__(self) -> str:
        return f"Patrol(x_min={self.x_min}, x_max={self.x_max}, heading={self.heading})"
