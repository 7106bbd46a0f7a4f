"""Seeded generators of exploration environments (Table 6.1 of the thesis).

An :class:`EnvironmentSpec` is a list of object specs in the robot's start frame (robot at the
origin facing +x, on the ground), made from an :class:`EnvironmentConfig` and a seed alone, so any
worker can rebuild the same world. Distances are measured from the robot's body: an object's
centre lies ``distance`` beyond the robot's footprint along the ray from the robot's centre at
``angle`` (0 straight ahead, positive to the left). The thesis's two set-ups:

* simple: one object 40 cm ahead at angle 0, random yaw, one of the four categories, sides or
  diameters 20-40 cm;
* complex: ten objects in the frontal +-90 deg, 20-170 cm from the body, random yaw and category,
  20-40 cm, none touching another or the robot.

Beyond the thesis, rooms like those the robot then drives through:

* room: a walled room drawn by :func:`cluttered_room` (8 m x 5 m, 40 objects) of a seed of its own
  (ROOM_SEED_BASE and up: never a room an evaluation, its tuning or a test drives), with the robot
  at a random free pose and heading in it. The walls and the clutter at every distance and bearing
  are what the complex set-up never shows.
"""

from __future__ import annotations

import json
import math
import random
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from afford._core import (
    InterpenetrationError,
    ObjectSpec,
    Pose,
    RobotDescription,
    RobotStart,
    World,
    WorldSpec,
    parse_world_xml,
    world_to_xml,
)
from afford.objects import box, cylinder, lying_cylinder, sphere, wall

#: The four object categories of the thesis, as written to ObjectSpec.label (physics never reads it).
CATEGORIES = ("box", "sphere", "upright-cylinder", "lying-cylinder")
#: The room set-up's rooms are cluttered_room(ROOM_SEED_BASE + k), k < 2^31: seeds no evaluation
#: (its committed rooms, its tuning rooms, those it draws at run time below 2^31) and no test uses.
ROOM_SEED_BASE = 2**31


def random_object(category: str, name: str, x: float, y: float, yaw: float, rng: random.Random,
                  size: tuple[float, float] = (0.2, 0.4)) -> ObjectSpec:
    """One object of a category at (x, y) turned by ``yaw`` (rad), its dimensions drawn uniformly
    from ``size`` (m): a box's three sides, a sphere's diameter, a cylinder's diameter then length.

    Raises
    ------
    ValueError
        For a category not in CATEGORIES.
    """
    def u() -> float:
        return rng.uniform(*size)

    if category == "box":
        return box(name, (u(), u(), u()), x, y, yaw)
    if category == "sphere":
        return sphere(name, u(), x, y, yaw)
    if category == "upright-cylinder":
        return cylinder(name, u(), u(), x, y, yaw)
    if category == "lying-cylinder":
        return lying_cylinder(name, u(), u(), x, y, yaw)
    raise ValueError(f"unknown object category {category!r}: expected one of {', '.join(CATEGORIES)}")


@dataclass(frozen=True)
class EnvironmentConfig:
    """How environments are drawn. Angles in degrees (as a user types them), lengths in metres."""

    n_objects: int = 10
    categories: tuple[str, ...] = CATEGORIES
    size: tuple[float, float] = (0.2, 0.4)           # sides / diameters / lengths, m
    distance: tuple[float, float] = (0.2, 1.7)       # object centre beyond the robot's footprint, m
    angle_deg: tuple[float, float] = (-90.0, 90.0)   # bearing from straight ahead, left positive
    max_attempts: int = 1000                         # placements tried per object before giving up
    name: str = "complex"
    room_size: tuple[float, float] = (8.0, 5.0)      # room set-up: the walled room's length x width, m

    def __post_init__(self) -> None:
        def check(ok: bool, what: str) -> None:
            if not ok:
                raise ValueError(f"environment config: {what}")

        check(isinstance(self.n_objects, int) and self.n_objects >= 0, f"n_objects must be >= 0, got {self.n_objects}")
        check(len(self.categories) > 0, "categories must name at least one category")
        bad = [c for c in self.categories if c not in CATEGORIES]
        check(not bad, f"unknown categories {bad}: expected some of {', '.join(CATEGORIES)}")
        for label, (lo, hi), low in (("size", self.size, 0.0), ("distance", self.distance, 0.0)):
            check(all(math.isfinite(v) for v in (lo, hi)) and low <= lo <= hi and (label != "size" or lo > 0),
                  f"{label} must be a range lo <= hi of finite metres{' > 0' if label == 'size' else ' >= 0'}, "
                  f"got ({lo}, {hi})")
        lo, hi = self.angle_deg
        check(-180.0 <= lo <= hi <= 180.0, f"angle_deg must satisfy -180 <= lo <= hi <= 180, got ({lo}, {hi})")
        check(self.max_attempts >= 1, "max_attempts must be >= 1")
        check(all(math.isfinite(v) and v > 2.0 for v in self.room_size),
              f"room_size must be a length and a width of finite metres > 2, got {self.room_size}")

    @classmethod
    def simple(cls, categories: Sequence[str] = CATEGORIES) -> EnvironmentConfig:
        """Table 6.1's simple set-up: one object 40 cm ahead at angle 0."""
        return cls(n_objects=1, categories=tuple(categories), distance=(0.4, 0.4), angle_deg=(0.0, 0.0),
                   name="simple")

    @classmethod
    def complex(cls, categories: Sequence[str] = CATEGORIES) -> EnvironmentConfig:
        """Table 6.1's complex set-up: ten objects 20-170 cm from the body in the frontal +-90 deg."""
        return cls(categories=tuple(categories))

    @classmethod
    def room(cls, categories: Sequence[str] = CATEGORIES) -> EnvironmentConfig:
        """Rooms like the execution's: cluttered_room (40 objects, 8 m x 5 m) of a seed of its own,
        the robot at a random free pose in it (``distance`` and ``angle_deg`` unused)."""
        return cls(n_objects=40, categories=tuple(categories), name="room")

    @classmethod
    def named(cls, name: str, categories: Sequence[str] = CATEGORIES) -> EnvironmentConfig:
        """"simple", "complex" or "room".

        Raises
        ------
        ValueError
            Naming the three set-ups, for any other name.
        """
        if name == "simple":
            return cls.simple(categories)
        if name == "complex":
            return cls.complex(categories)
        if name == "room":
            return cls.room(categories)
        raise ValueError(f"unknown environment {name!r}: expected 'simple', 'complex' or 'room'")

    def to_json(self) -> dict[str, Any]:
        """The config as plain data; room_size only for the room set-up (so that the provenance of
        stores made before rooms existed still matches their config)."""
        d = asdict(self)
        if self.name != "room":
            d.pop("room_size")
        return d

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> EnvironmentConfig:
        d = dict(d)
        for k in ("categories", "size", "distance", "angle_deg", "room_size"):
            if k in d:
                d[k] = tuple(d[k])
        return cls(**d)


@dataclass
class EnvironmentSpec:
    """One environment: its seed and objects (start frame), with the robot at the origin."""

    seed: int
    objects: list[ObjectSpec] = field(default_factory=list)

    def world_spec(self) -> WorldSpec:
        return WorldSpec(robot=RobotStart(), objects=list(self.objects))

    def to_xml(self) -> str:
        """The world in afford's XML format, every number exact (parse_world_xml gives it back)."""
        return str(world_to_xml(self.world_spec()))

    @classmethod
    def from_xml(cls, text: str, seed: int) -> EnvironmentSpec:
        return cls(seed=seed, objects=list(parse_world_xml(text, "<environment>").objects))

    def categories(self) -> list[str]:
        return [o.label for o in self.objects]


def generate(config: EnvironmentConfig, seed: int, robot: RobotDescription | None = None) -> EnvironmentSpec:
    """The environment of ``seed``: objects placed one by one, each redrawn until it touches
    neither the robot nor an earlier object (checked by the core's own overlap test).

    Raises
    ------
    RuntimeError
        When an object finds no free place in config.max_attempts draws (too many or too large
        objects for the area).
    """
    if config.name == "room":
        return room_environment(config, seed, robot)
    rng = random.Random(seed)
    robot = robot if robot is not None else RobotDescription.kurt3d()
    length, width = robot.footprint()
    world = World(WorldSpec(robot=RobotStart()), robot)
    objects: list[ObjectSpec] = []
    for i in range(config.n_objects):
        for _ in range(config.max_attempts):
            category = rng.choice(config.categories)
            angle = math.radians(rng.uniform(*config.angle_deg))
            d = rng.uniform(*config.distance)
            # Where the ray from the robot's centre at `angle` leaves its footprint rectangle.
            c, s = abs(math.cos(angle)), abs(math.sin(angle))
            edge = min(length / 2 / c if c > 1e-12 else math.inf, width / 2 / s if s > 1e-12 else math.inf)
            x, y = (edge + d) * math.cos(angle), (edge + d) * math.sin(angle)
            yaw = rng.uniform(0.0, 2.0 * math.pi)
            obj = random_object(category, f"obj{i}", x, y, yaw, rng, config.size)
            try:
                world.insert(obj)
            except InterpenetrationError:
                continue
            objects.append(obj)
            break
        else:
            raise RuntimeError(f"environment seed {seed}: object {i} found no free place in {config.max_attempts} "
                               f"draws; use fewer or smaller objects or a wider distance range")
    return EnvironmentSpec(seed=seed, objects=objects)


def room_environment(config: EnvironmentConfig, seed: int, robot: RobotDescription | None = None) -> EnvironmentSpec:
    """The room set-up's environment of ``seed``: cluttered_room(ROOM_SEED_BASE + k) for a k drawn
    from the seed, the robot at a pose drawn uniformly in the room (heading too) until its body
    touches nothing, and everything moved into the robot's start frame.

    Raises
    ------
    RuntimeError
        When no free pose is found in config.max_attempts draws.
    """
    rng = random.Random(seed)
    robot = robot if robot is not None else RobotDescription.kurt3d()
    length, width = config.room_size
    room = cluttered_room(ROOM_SEED_BASE + rng.randrange(2**31), n_objects=config.n_objects, length=length,
                          width=width, size=config.size, categories=config.categories, robot=robot)
    reach = math.hypot(*robot.footprint()) / 2  # the body's half-diagonal, m: no pose through a wall
    for _ in range(config.max_attempts):
        x = rng.uniform(-length / 2 + reach, length / 2 - reach)
        y = rng.uniform(-width / 2 + reach, width / 2 - reach)
        yaw = rng.uniform(-math.pi, math.pi)
        world = World(WorldSpec(robot=RobotStart(x, y, yaw)), robot)
        try:
            for obj in room.objects:
                world.insert(obj)
        except InterpenetrationError:
            continue
        to_start = Pose.from_rpy([x, y, 0.0], 0.0, 0.0, yaw).inverse()  # world -> the robot's start frame
        objects = list(room.objects)
        for obj in objects:
            obj.pose = to_start.compose(obj.pose)
        return EnvironmentSpec(seed=seed, objects=objects)
    raise RuntimeError(f"room environment seed {seed}: no free pose for the robot in {config.max_attempts} draws")


def walls(length: float, width: float, thickness: float = 0.1, height: float = 0.5) -> list[ObjectSpec]:
    """Four fixed walls around the rectangle |x| <= length / 2, |y| <= width / 2 (m)."""
    t = thickness
    return [wall("wall-north", (length + 2 * t, t, height), 0.0, width / 2 + t / 2),
            wall("wall-south", (length + 2 * t, t, height), 0.0, -width / 2 - t / 2),
            wall("wall-east", (t, width, height), length / 2 + t / 2, 0.0),
            wall("wall-west", (t, width, height), -length / 2 - t / 2, 0.0)]


def cluttered_room(seed: int = 0, n_objects: int = 40, length: float = 8.0, width: float = 5.0,
                   size: tuple[float, float] = (0.2, 0.4), start_clearance: float = 0.8, gap: float = 0.15,
                   robot: RobotDescription | None = None, categories: Sequence[str] = CATEGORIES) -> WorldSpec:
    """A walled room of ``length`` x ``width`` m with ``n_objects`` objects of random category (of
    ``categories``), size (``size``, m), place and yaw, at least ``gap`` m apart (so most can be
    driven between) and none within ``start_clearance`` m of the robot, which starts 0.6 m from the
    west wall facing +x. The cluttered room of section 6.5 (Figure 6.13) is ``cluttered_room(0)``.

    Why so many parameters: each is one independent property of the generated rooms, with a
    default, given by name (``cluttered_room(seed)`` is the common call).

    Raises
    ------
    RuntimeError
        When an object finds no free place in 2,000 draws (too many objects for the room).
    """
    from afford.pictures.topdown import footprint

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
            category = rng.choice(categories)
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


def config_digest(config: EnvironmentConfig) -> str:
    """A stable text of the config, for comparing runs."""
    return json.dumps(config.to_json(), sort_keys=True)
