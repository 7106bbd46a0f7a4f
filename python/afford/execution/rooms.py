"""The cluttered room of the thesis's execution experiment (section 6.5, Figure 6.13): walls around
objects of all four categories, the robot at one end facing the length of the room.

``cluttered_room(seed)`` draws it; ``worlds/cluttered_room.xml`` is ``cluttered_room(0)`` written
out (a test keeps the two equal)."""

from __future__ import annotations

import math
import random

import numpy as np

from afford._core import (
    InterpenetrationError,
    ObjectSpec,
    RobotDescription,
    RobotStart,
    World,
    WorldSpec,
    world_to_xml,
)
from afford.exploration.environments import CATEGORIES, random_object
from afford.objects import wall
from afford.topdown import footprint

#: The comment that heads worlds/cluttered_room.xml.
ROOM_COMMENT = """<!-- The cluttered room of section 6.5 (Figure 6.13): an 8 m x 5 m walled room with 40 objects of the
     four categories, 20-40 cm, at least 15 cm apart; the robot 0.6 m from the west wall facing +x.
     Written by afford.execution.rooms.room_xml() (cluttered_room(0)); a test keeps the two equal. -->
"""


def room_xml(seed: int = 0) -> str:
    """The cluttered room of ``seed`` as the XML of worlds/cluttered_room.xml."""
    text = str(world_to_xml(cluttered_room(seed)))
    head, _, body = text.partition("\n")
    return head + "\n" + ROOM_COMMENT + body


def walls(length: float, width: float, thickness: float = 0.1, height: float = 0.5) -> list[ObjectSpec]:
    """Four fixed walls around the rectangle |x| <= length / 2, |y| <= width / 2 (m)."""
    t = thickness
    return [wall("wall-north", (length + 2 * t, t, height), 0.0, width / 2 + t / 2),
            wall("wall-south", (length + 2 * t, t, height), 0.0, -width / 2 - t / 2),
            wall("wall-east", (t, width, height), length / 2 + t / 2, 0.0),
            wall("wall-west", (t, width, height), -length / 2 - t / 2, 0.0)]


def cluttered_room(seed: int = 0, n_objects: int = 40, length: float = 8.0, width: float = 5.0,
                   size: tuple[float, float] = (0.2, 0.4), start_clearance: float = 0.8, gap: float = 0.15,
                   robot: RobotDescription | None = None) -> WorldSpec:
    """A walled room of ``length`` x ``width`` m with ``n_objects`` objects of random category, size
    (``size``, m), place and yaw, at least ``gap`` m apart (so most can be driven between) and none
    within ``start_clearance`` m of the robot, which starts 0.6 m from the west wall facing +x.

    Raises
    ------
    RuntimeError
        When an object finds no free place in 2,000 draws (too many objects for the room).
    """
    if not (length > 2 and width > 2 and n_objects >= 0 and gap >= 0):
        raise ValueError(f"room: length and width must exceed 2 m, n_objects and gap be >= 0; got {length} x "
                         f"{width}, {n_objects}, {gap}")
    rng = random.Random(seed)
    robot = robot if robot is not None else RobotDescription.kurt3d()
    start = RobotStart()
    start.x = -length / 2 + 0.6
    spec = WorldSpec(robot=start, objects=walls(length, width))
    world = World(spec, robot)
    objects: list[ObjectSpec] = []
    radii: list[float] = []  # of each placed object's ground outline about its centre
    margin = size[1] / 2 * math.sqrt(2)  # the largest outline radius, for keeping inside the walls
    for i in range(n_objects):
        for _ in range(2000):
            x = rng.uniform(-length / 2 + margin, length / 2 - margin)
            y = rng.uniform(-width / 2 + margin, width / 2 - margin)
            category = rng.choice(CATEGORIES)
            obj = random_object(category, f"{category}-{i}", x, y, rng.uniform(0, 2 * math.pi), rng, size)
            r = max(float(np.max(np.hypot(*(footprint(sh, obj.pose) - [x, y]).T))) for sh in obj.shapes)
            if math.hypot(x - start.x, y - start.y) < start_clearance + r:
                continue
            # The gap between outlines' bounding circles; the core's own overlap test besides.
            if any(math.hypot(x - o.pose.position[0], y - o.pose.position[1]) < r + q + gap
                   for o, q in zip(objects, radii, strict=True)):
                continue
            try:
                world.insert(obj)
            except InterpenetrationError:
                continue
            objects.append(obj)
            radii.append(r)
            break
        else:
            raise RuntimeError(f"room seed {seed}: object {i} found no free place in 2,000 draws; use fewer objects "
                               f"or a larger room")
    return WorldSpec(robot=start, objects=walls(length, width) + objects)
