"""Physics shortcuts against the full simulation: a clear sweep reuses the free-space run exactly,
a partly clear one fast-forwards until the robot's first touch and continues as the full simulation
does, a stalled robot ends early with the same outcome, and sleeping objects wake when touched, by
the robot or by another object."""

from __future__ import annotations

import numpy as np

import afford
from afford._core import Shortcuts
from afford.bench.physics import scene
from afford.objects import wall

FORWARD = afford.behaviour_named("move-forward")


def only(**flags: bool) -> Shortcuts:
    s = Shortcuts()
    for k, v in flags.items():
        setattr(s, k, v)
    return s


def world(*objects: afford.ObjectSpec, yaw: float = 0.0) -> afford.World:
    return afford.World(afford.WorldSpec(robot=afford.RobotStart(0.3, -0.2, yaw), objects=list(objects)))


def test_a_clear_sweep_is_the_free_space_run_moved_to_the_start() -> None:
    w = world(afford.box("far", (0.3, 0.3, 0.3), -2.0, 2.0, 0.0), yaw=0.7)
    free = w.robot.free_space_outcome(FORWARD)
    o = w.robot.perform(FORWARD, Shortcuts.all())
    assert o.shortcut == "clear" and o.simulated_steps == 0 and o.success
    assert o.longitudinal == free.longitudinal and o.lateral == free.lateral
    # Nothing was simulated, so the world is still at the start. Simulated from this start, with a box
    # elsewhere whose contacts reorder the solver's constraints, the path is the same within 5 mm.
    full = w.robot.perform(FORWARD)
    assert full.success and abs(full.longitudinal - o.longitudinal) < 5e-3 and abs(full.lateral - o.lateral) < 5e-3
    np.testing.assert_allclose(np.asarray(full.path)[:, :2], np.asarray(o.path)[:, :2], atol=5e-3)


def test_a_sweep_in_reach_that_is_never_touched_is_not_simulated() -> None:
    # A box beside the end of the forward path: in reach of the sweep's margin, never touched. The
    # contact tests of the free-space run's substeps find no touch, so nothing is simulated.
    w = world(afford.box("beside", (0.2, 0.2, 0.2), 1.2, 0.1, 0.0))
    skip = w.robot.clear_steps(FORWARD, 0.03)
    assert 0 < skip < FORWARD.steps
    full = w.robot.perform(FORWARD)
    w.reset()
    fast = w.robot.perform(FORWARD, only(skip_clear_steps=True))
    assert fast.simulated_steps == 0 and fast.shortcut == "clear"
    assert full.touched == [] and fast.touched == []
    assert abs(fast.longitudinal - full.longitudinal) < 2e-3 and fast.success == full.success


def test_the_robots_outcome_does_not_depend_on_objects_it_never_touches() -> None:
    # The solver's random constraint order is drawn for the robot's island alone (World.solve), so a
    # box resting 3 m away and a ball rolling away behind the robot change nothing, bit for bit. ODE
    # draws for one island after another from one stream: the ball, inserted after the robot, comes
    # first in ODE's order and would otherwise hand the robot other draws.
    alone = afford.World(afford.WorldSpec(robot=afford.RobotStart()))
    far = afford.box("far", (0.4, 0.4, 0.4), 0.5, 3.0)
    busy = afford.World(afford.WorldSpec(robot=afford.RobotStart(), objects=[far]))
    busy.insert(afford.sphere("ball", 0.3, -1.0, -0.5))
    busy.set_velocity("ball", afford.Twist([-1.0, -0.5, 0.0], [0.0, 0.0, 0.0]))
    for b in afford.BEHAVIOURS:
        a, o = alone.robot.perform(b), busy.robot.perform(b)
        alone.reset()
        busy.reset()
        assert o.touched == [] and np.linalg.norm(busy.info("ball").spec.pose.position[:2] - (-1, -0.5)) < 1e-9
        assert (o.longitudinal, o.lateral, o.heading_change) == (a.longitudinal, a.lateral, a.heading_change), b.name
        np.testing.assert_array_equal(np.asarray(o.path), np.asarray(a.path))


def test_fast_forward_continues_exactly_as_the_full_simulation() -> None:
    # From the calibration's own start (the origin, facing +x) the skipped steps hand over the free-space
    # run's state bit for bit, and the robot's draws are those of the full simulation: with objects that
    # cannot settle (fixed), every behaviour's outcome is the full one exactly, on fewer simulated steps.
    spec = afford.WorldSpec(robot=afford.RobotStart(), objects=[
        wall("front", (0.2, 1.2, 0.4), 0.75, 0.0), wall("left", (0.6, 0.2, 0.4), 0.2, 0.55),
        wall("right", (0.2, 0.2, 0.4), 0.35, -0.55, 0.6)])
    w, skipped = afford.World(spec), 0
    for b in afford.BEHAVIOURS:
        full = w.robot.perform(b)
        w.reset()
        fast = w.robot.perform(b, only(skip_clear_steps=True))
        w.reset()
        assert fast.touched == full.touched and fast.success == full.success, b.name
        assert (fast.longitudinal, fast.lateral, fast.heading_change) == \
            (full.longitudinal, full.lateral, full.heading_change), b.name
        skipped += b.steps - fast.simulated_steps
        assert full.simulated_steps == b.steps
    assert skipped > 40


def test_the_simulation_takes_over_before_the_first_touch() -> None:
    # A ball 20 cm ahead: the free-space run's substeps first touch it in some step c; the simulation
    # starts settle_steps before c, and the pushed ball's outcome is the full one within 1 mm.
    w = world(afford.sphere("ball", 0.3, 0.3 + 0.225 + 0.35, -0.2))
    full = w.robot.perform(FORWARD)
    w.reset()
    outcomes = {}
    for settle in (0, 1, 3):
        s = Shortcuts.all()
        s.settle_steps = settle
        outcomes[settle] = w.robot.perform(FORWARD, s)
        w.reset()
    touch = FORWARD.steps - outcomes[0].simulated_steps  # the first step with a touch
    assert 0 < touch < FORWARD.steps
    for settle, o in outcomes.items():
        assert o.simulated_steps == FORWARD.steps - (touch - settle)
        assert o.touched == ["ball"] == full.touched and o.success == full.success
        assert abs(o.longitudinal - full.longitudinal) < 1e-3 and abs(o.lateral - full.lateral) < 1e-3


def test_a_stalled_robot_ends_early_with_the_full_outcome() -> None:
    w = world(afford.box("wall", (0.3, 1.0, 0.4), 0.3 + 0.225 + 0.2, -0.2, 0.0))
    full = w.robot.perform(FORWARD)
    w.reset()
    fast = w.robot.perform(FORWARD, only(stop_when_stalled=True))
    assert fast.shortcut == "stalled" and fast.simulated_steps < FORWARD.steps / 2
    assert not full.success and not fast.success
    assert abs(fast.longitudinal - full.longitudinal) < 0.01


def test_an_unreachable_criterion_ends_the_behaviour_as_a_failure() -> None:
    # A box the robot cannot move, 20 cm ahead: blocked at once, far short of the 64 cm required.
    w = world(afford.box("block", (0.4, 0.6, 0.4), 0.3 + 0.225 + 0.2 + 0.2, -0.2, 0.0))
    full = w.robot.perform(FORWARD)
    w.reset()
    fast = w.robot.perform(FORWARD, only(stop_when_unreachable=True))
    assert fast.shortcut == "unreachable" and fast.simulated_steps < FORWARD.steps
    assert not full.success and not fast.success
    # When it stopped, even the free-space top speed (with its margin) could not have made up the deficit.
    free = w.robot.free_space_outcome(FORWARD)
    path = np.asarray(free.path)
    top = float(np.max(np.hypot(*np.diff(path[:, :2], axis=0).T))) * Shortcuts().reach_margin
    left = FORWARD.steps - fast.simulated_steps
    assert fast.longitudinal + left * top < w.robot.criterion(FORWARD).min_longitudinal


def test_sleeping_objects_wake_when_the_robot_or_another_object_touches_them() -> None:
    ball = afford.sphere("ball", 0.3, 0.3 + 0.225 + 0.2, -0.2)
    second = afford.sphere("second", 0.3, 0.3 + 0.225 + 0.55, -0.2)
    w = world(ball, second)
    w.sleep_objects_at_rest()
    assert w.sleeping_objects == 2
    w.wake_objects()
    o = w.robot.perform(FORWARD, only(sleep_objects=True))
    assert w.sleeping_objects == 0  # everything awake again afterwards
    assert o.success and "ball" in o.touched
    moved = {i.spec.name: float(np.linalg.norm(i.spec.pose.position[:2] - np.array(p)))
             for i, p in zip(w.objects(), [(0.725, -0.2), (1.075, -0.2)], strict=True)}
    assert moved["ball"] > 0.3 and moved["second"] > 0.1  # the ball woke the second sphere it hit


def test_reach_is_judged_on_the_shapes_footprint_not_its_bounding_sphere() -> None:
    import math

    # A lying cylinder along the path, 9 cm beside the robot's flank: its bounding sphere (31.6 cm)
    # reaches the sweep, its footprint (10 cm from the axis) does not, within the 5 cm margin.
    w = world(afford.lying_cylinder("log", 0.2, 0.6, 0.8, -0.2 + 0.165 + 0.09 + 0.1, math.pi / 2))
    assert w.robot.clear_steps(FORWARD, 0.03) == FORWARD.steps
    fast = w.robot.perform(FORWARD, only(skip_clear_steps=True))
    w.reset()
    full = w.robot.perform(FORWARD)
    assert fast.shortcut == "clear" and full.touched == [] and fast.success == full.success
    # A box turned 45 degrees whose corner pokes 4 cm into the path: in reach before the corner,
    # and the fast-forwarded run meets it as the full one does.
    w = world(afford.box("corner", (0.2, 0.2, 0.2), 0.8, -0.2 + 0.165 + 0.1, math.pi / 4))
    skip = w.robot.clear_steps(FORWARD, 0.03)
    assert 0 < skip < FORWARD.steps
    fast = w.robot.perform(FORWARD, only(skip_clear_steps=True))
    w.reset()
    full = w.robot.perform(FORWARD)
    assert full.touched == ["corner"] and fast.touched == full.touched and fast.success == full.success


def test_shortcuts_agree_with_the_full_simulation(report: list[str]) -> None:
    n, disagree, steps_full, steps_fast = 12, 0, 0, 0
    for seed in range(n):
        spec = scene(10, 500 + seed)
        full_world, fast_world = afford.World(spec), afford.World(spec)
        for b in afford.BEHAVIOURS:
            full = full_world.robot.perform(b)
            fast = fast_world.robot.perform(b, Shortcuts.all())
            full_world.reset()
            fast_world.reset()
            disagree += full.success != fast.success
            steps_full += full.simulated_steps
            steps_fast += fast.simulated_steps
    outcomes = 7 * n
    report.append(f"shortcuts: {outcomes - disagree}/{outcomes} outcomes as the full simulation, "
                  f"{steps_fast / steps_full:.0%} of its control steps simulated (10-object scenes)")
    assert disagree <= 2  # chaotic wedges flip with the solver's seed too (see bench explore)
    assert steps_fast < 0.8 * steps_full
