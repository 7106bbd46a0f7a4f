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
"""

from __future__ import annotations

import json
import math
import random
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

from afford._core import (
    InterpenetrationError,
    ObjectSpec,
    RobotDescription,
    RobotStart,
    World,
    WorldSpec,
    parse_world_xml,
    world_to_xml,
)
from afford.objects import box, cylinder, lying_cylinder, sphere

#: The four object categories of the thesis, as written to ObjectSpec.label (physics never reads it).
CATEGORIES = ("box", "sphere", "upright-cylinder", "lying-cylinder")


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
    def named(cls, name: str, categories: Sequence[str] = CATEGORIES) -> EnvironmentConfig:
        """"simple" or "complex".

        Raises
        ------
        ValueError
            Naming the two set-ups, for any other name.
        """
        if name == "simple":
            return cls.simple(categories)
        if name == "complex":
            return cls.complex(categories)
        raise ValueError(f"unknown environment {name!r}: expected 'simple' or 'complex'")

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> EnvironmentConfig:
        d = dict(d)
        for k in ("categories", "size", "distance", "angle_deg"):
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
    rng = random.Random(seed)
    robot = robot if robot is not None else RobotDescription.kurt3d()
    length, width, _ = robot.extent()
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


def config_digest(config: EnvironmentConfig) -> str:
    """A stable text of the config, for comparing runs."""
    return json.dumps(config.to_json(), sort_keys=True)
