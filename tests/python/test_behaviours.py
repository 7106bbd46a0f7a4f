"""The seven behaviours in free space, next to Table 5.1, and the demo table that shows them."""

from __future__ import annotations

import math

import pytest

import afford
from afford import RobotStart, World, WorldSpec


@pytest.fixture(scope="module")
def free() -> dict[str, afford.Outcome]:
    world = World(WorldSpec(robot=RobotStart()))
    return {b.name: world.robot.free_space_outcome(b) for b in afford.BEHAVIOURS}


def test_free_space_next_to_table_5_1(free: dict[str, afford.Outcome], report: list[str]) -> None:
    report.append("free-space displacement next to Table 5.1 (lateral left-positive; thesis d2 converted):")
    report.append(f"  {'behaviour':18s} {'dx':>6s} {'dy':>6s} {'turn':>6s} | {'d1':>5s} {'d2':>6s} |"
                  f" {'ideal dx':>8s} {'ideal dy':>8s}")
    track = afford.RobotDescription.kurt3d().wheel_track
    for b in afford.BEHAVIOURS:
        o = free[b.name]
        # The arc an ideal differential drive of the same track would drive (no wheel slip).
        t = b.steps * 0.08
        omega = (b.v_right - b.v_left) / track
        v = (b.v_right + b.v_left) / 2
        ideal = (v * t, 0.0) if omega == 0 else (v / omega * math.sin(omega * t), v / omega * (1 - math.cos(omega * t)))
        report.append(f"  {b.name:18s} {o.longitudinal:6.2f} {o.lateral:+6.2f} {math.degrees(o.heading_change):+6.0f} |"
                      f" {b.thesis_d1:5.2f} {0.0 - b.thesis_d2:+6.2f} | {ideal[0]:8.2f} {ideal[1]:+8.2f}")
        # Within 15 cm of the ideal arc: the skid-steer loses a little of each turn, no more.
        assert math.hypot(o.longitudinal - ideal[0], o.lateral - ideal[1]) < 0.15, b.name
    # The four behaviours whose Table 5.1 figures are a physically possible arc agree with it to 10 cm.
    for name in ("turn-left", "turn-smooth-left", "move-forward", "turn-smooth-right", "turn-right"):
        b = afford.behaviour_named(name)
        o = free[name]
        assert abs(o.longitudinal - b.thesis_d1) < 0.1, name
        assert abs(o.lateral - (-b.thesis_d2)) < 0.1, name


def test_turn_sharp_table_figures_exceed_their_path_length() -> None:
    """Why turn-sharp-* is not held to Table 5.1: its d1, d2 (0.5 m, 0.33 m) are further than the
    robot can travel at all in 30 steps at those wheel speeds, so no physics could reach them."""
    b = afford.behaviour_named("turn-sharp-left")
    path = (b.v_left + b.v_right) / 2 * b.steps * 0.08
    assert math.hypot(b.thesis_d1, b.thesis_d2) > path


def test_every_behaviour_is_afforded_in_free_space(free: dict[str, afford.Outcome]) -> None:
    world = World(WorldSpec(robot=RobotStart()))
    for b in afford.BEHAVIOURS:
        assert world.robot.perform(b).success, b.name
        world.reset()


def test_outcome_frame_is_the_start_frame() -> None:
    """A robot started facing +y reports the same displacement in its own frame."""
    a = World(WorldSpec(robot=RobotStart())).robot.perform(afford.behaviour_named("turn-left"))
    b = World(WorldSpec(robot=RobotStart(1.0, -2.0, math.pi / 2))).robot.perform(afford.behaviour_named("turn-left"))
    assert b.longitudinal == pytest.approx(a.longitudinal, abs=0.01)
    assert b.lateral == pytest.approx(a.lateral, abs=0.01)
    assert b.final_pose.position[0] == pytest.approx(1.0 - a.lateral, abs=0.01)


def test_the_committed_behaviours_table_is_what_the_physics_gives_now() -> None:
    """docs/results/behaviours.json (the README's Table 5.1 block) is what afford behaviours
    computes with this code, number for number."""
    import json
    from pathlib import Path

    from afford.demo import behaviour_rows, rows_as_json
    from afford.worlds import load_world

    committed = json.loads((Path(__file__).parents[2] / "docs" / "results" / "behaviours.json").read_text())
    now = rows_as_json(behaviour_rows(load_world("empty_arena")))
    assert committed["behaviours"] == json.loads(json.dumps(now))  # as JSON holds them (lists, not tuples)
