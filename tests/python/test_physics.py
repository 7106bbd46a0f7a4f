"""What the physics must show in Table 6.1's simple set-up (one object 40 cm ahead, random yaw,
20-40 cm): spheres are pushed, boxes and upright cylinders stop the robot, lying cylinders roll
away across their axis and stop the robot along it. Nothing here or in the core reads a category:
the same material for all, and success from the displacement alone."""

from __future__ import annotations

import math

import pytest

import afford
from afford import RobotStart, World, WorldSpec
from afford.exploration import EnvironmentConfig, generate
from afford.thesis import TABLE_6_3

FRONT = afford.RobotDescription.kurt3d().extent()[0] / 2  # m, the front face ahead of the centre
AHEAD = 0.40   # m, Table 6.1: the object 40 cm from the robot body, at angle 0
FORWARD = afford.behaviour_named("move-forward")
SAMPLES = 60


def simple_scene(category: str, seed: int) -> WorldSpec:
    """Table 6.1's simple set-up with one object of ``category``, as exploration makes it."""
    return generate(EnvironmentConfig.simple((category,)), seed).world_spec()


def success_rate(category: str, seed: int = 0) -> tuple[float, list[afford.Outcome]]:
    outcomes = [World(simple_scene(category, 1000 * seed + k)).robot.perform(FORWARD) for k in range(SAMPLES)]
    return sum(o.success for o in outcomes) / len(outcomes), outcomes


@pytest.fixture(scope="module")
def rates() -> dict[str, tuple[float, list[afford.Outcome]]]:
    return {c: success_rate(c) for c in TABLE_6_3}


def test_table_6_3_success_rates(rates: dict[str, tuple[float, list[afford.Outcome]]], report: list[str]) -> None:
    report.append(f"move-forward success in the simple environment, {SAMPLES} seeds per category:")
    report.append(f"  {'category':18s} {'afford':>7s} {'thesis Table 6.3':>17s}")
    for category, (rate, _) in rates.items():
        report.append(f"  {category:18s} {rate:7.0%} {TABLE_6_3[category]:17.0%}")
    assert rates["sphere"][0] >= 0.95
    assert rates["box"][0] <= 0.05
    assert rates["upright-cylinder"][0] <= 0.05


def test_lying_cylinders_succeed_as_often_as_the_readme_says(report: list[str]) -> None:
    """The README's Table 6.3 block gives the committed reproduction's lying-cylinder rate; fresh
    scenes of the same set-up agree with it within the 99% band of two binomial samples."""
    import json
    from pathlib import Path

    committed = json.loads((Path(__file__).resolve().parents[2] / "docs" / "reproduction" / "results.json")
                           .read_text())["simple_exploration"]["by_category"]["lying-cylinder"]
    p, m = committed["move_forward_success"], committed["trials"]
    n = 200
    rate = sum(World(simple_scene("lying-cylinder", 7000 + k)).robot.perform(FORWARD).success for k in range(n)) / n
    band = 2.576 * math.sqrt(p * (1 - p) * (1 / m + 1 / n))
    report.append(f"  lying cylinders: {rate:.1%} of {n} fresh scenes against the README's {p:.1%} of {m} "
                  f"(99% band +-{band:.1%}; thesis {TABLE_6_3['lying-cylinder']:.0%})")
    assert abs(rate - p) <= band


def test_outcomes_separate_cleanly(rates: dict[str, tuple[float, list[afford.Outcome]]], report: list[str]) -> None:
    """Stopped robots stop at the object, far below the threshold; pushed ones travel on."""
    boxes = [o.longitudinal for o in rates["box"][1]]
    spheres = [o.longitudinal for o in rates["sphere"][1]]
    threshold = 0.8 * afford.World(WorldSpec(robot=RobotStart())).robot.free_space_outcome(FORWARD).longitudinal
    report.append(f"  boxes stop after {min(boxes):.2f}-{max(boxes):.2f} m, spheres carry the robot "
                  f"{min(spheres):.2f}-{max(spheres):.2f} m; success needs {threshold:.2f} m")
    assert max(boxes) < threshold - 0.2
    assert min(spheres) > threshold + 0.05
    assert all(len(o.touched) == 1 for o in rates["box"][1])  # the scene's one object


# A cylinder about as long as it is wide (20 x 20 cm) can be turned by the push and rolled away
# even when met along its axis: real physics, and part of why Table 6.3 gives 53%, not 50%.
@pytest.mark.parametrize("diameter,length", [(0.25, 0.3), (0.3, 0.4), (0.4, 0.2), (0.4, 0.4)])
def test_lying_cylinder_rolls_across_its_axis_and_blocks_along_it(diameter: float, length: float) -> None:
    x = FRONT + AHEAD
    across = World(WorldSpec(robot=RobotStart(), objects=[afford.lying_cylinder("c", diameter, length, x, 0.0, 0.0)]))
    along = World(WorldSpec(robot=RobotStart(),
                            objects=[afford.lying_cylinder("c", diameter, length, x, 0.0, math.pi / 2)]))
    rolled = across.robot.perform(FORWARD)
    blocked = along.robot.perform(FORWARD)
    assert rolled.success and "c" in rolled.touched
    assert across.pose("c").position[0] > x + 0.2  # it rolled ahead of the robot
    assert not blocked.success
    assert blocked.longitudinal < 0.45


def test_same_material_for_every_category() -> None:
    specs = [simple_scene(c, 1).objects[0] for c in TABLE_6_3]
    assert {s.density for s in specs} == {afford.CONCRETE_DENSITY}
    assert {s.friction for s in specs} == {afford.OBJECT_FRICTION}


def test_labels_do_not_change_outcomes() -> None:
    """Relabelling an object leaves its outcome bit for bit: no rule reads the category."""
    spec = afford.sphere("s", 0.3, FRONT + AHEAD, 0.0)
    first = World(WorldSpec(robot=RobotStart(), objects=[spec])).robot.perform(FORWARD)
    spec.label = "box"
    second = World(WorldSpec(robot=RobotStart(), objects=[spec])).robot.perform(FORWARD)
    assert (first.longitudinal, first.lateral, first.success) == (second.longitudinal, second.lateral, second.success)
