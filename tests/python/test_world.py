"""The World from Python: supervisor API, errors as the Python exceptions a user catches, reset."""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest

import afford
from afford import InterpenetrationError, Pose, RobotStart, SimulationError, Twist, World, WorldSpec


def test_supervisor_round_trip() -> None:
    world = World()
    world.insert(afford.box("b", (0.3, 0.2, 0.4), 1.0, 0.5, 0.3))
    info = world.info("b")
    assert info.mass == pytest.approx(0.3 * 0.2 * 0.4 * afford.CONCRETE_DENSITY)
    assert world.mass("b") == pytest.approx(info.mass)
    np.testing.assert_allclose(info.pose.position, [1.0, 0.5, 0.2])
    assert info.pose.yaw == pytest.approx(0.3)
    world.set_pose("b", Pose.from_rpy([2.0, 0.0, 0.2], 0, 0, 1.0))
    np.testing.assert_allclose(world.pose("b").position, [2.0, 0.0, 0.2])
    world.set_dimensions("b", [0.3, 0.3, 0.4])
    assert list(world.info("b").spec.shapes[0].dims) == [0.3, 0.3, 0.4]
    assert "b" in world and world.names() == ["b"]
    world.remove("b")
    assert "b" not in world


def test_errors_are_python_exceptions() -> None:
    world = World()
    world.insert(afford.sphere("s", 0.3, 1.0, 0.0))
    with pytest.raises(InterpenetrationError, match="'t' would interpenetrate 's'"):
        world.insert(afford.sphere("t", 0.3, 1.1, 0.0))
    assert issubclass(InterpenetrationError, ValueError)
    with pytest.raises(KeyError, match="no object named 'nope'"):
        world.pose("nope")
    with pytest.raises(ValueError, match="already exists"):
        world.insert(afford.sphere("s", 0.3, 3.0, 0.0))
    with pytest.raises(ValueError, match="unit quaternion"):
        Pose([0, 0, 0], [1, 1, 0, 0])
    with pytest.raises(TypeError):
        world.set_dimensions("s", [0.1, 0.2])  # wrong length: 3 numbers expected
    with pytest.raises(ValueError, match="radius"):
        world.set_dimensions("s", [float("nan"), 0, 0])
    with pytest.raises(RuntimeError, match="no robot"):
        _ = world.robot


def test_exploding_state_raises_and_reset_recovers() -> None:
    world = World()
    world.insert(afford.sphere("s", 0.3, 1.0, 0.0))
    world.set_velocity("s", Twist([1e7, 0, 0], [0, 0, 0]))
    with pytest.raises(SimulationError, match="unstable"):
        world.step()
    with pytest.raises(SimulationError, match="reset"):
        world.step()
    world.set_velocity("s", Twist())
    world.reset()
    world.step(3)
    assert world.pose("s").position[0] == pytest.approx(1.0, abs=1e-6)


def test_reset_restores_bit_for_bit() -> None:
    world = afford.load_world("complex_arena")
    forward = afford.behaviour_named("move-forward")
    before = [tuple(world.pose(n).position) for n in world.names()]
    first = world.robot.perform(forward)
    world.reset()
    assert [tuple(world.pose(n).position) for n in world.names()] == before
    second = world.robot.perform(forward)
    assert (first.longitudinal, first.lateral, first.heading_change) == (
        second.longitudinal, second.lateral, second.heading_change)


def test_perform_releases_the_gil() -> None:
    """Two worlds performing in two threads both finish and agree with a serial run."""
    spec = WorldSpec(robot=RobotStart(), objects=[afford.sphere("s", 0.3, 0.7, 0.0)])
    serial = World(spec).robot.perform(afford.behaviour_named("turn-left"))
    results: list[afford.Outcome] = []

    def work() -> None:
        results.append(World(spec).robot.perform(afford.behaviour_named("turn-left")))

    threads = [threading.Thread(target=work) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert [r.longitudinal for r in results] == [serial.longitudinal] * 2


def test_contact_wrench_is_the_momentum_change() -> None:
    """Impulse identity: over every control step, the averaged contact force on a sphere the robot
    pushes equals m * dv / dt minus gravity (contacts are the only other forces on it)."""
    world = World(WorldSpec(robot=RobotStart(), objects=[afford.sphere("s", 0.3, 0.625, 0.0)]))
    mass, dt = world.mass("s"), world.physics.control_step
    world.robot.set_wheel_speeds(0.25, 0.25)
    pushing = 0
    for _ in range(30):
        v0 = world.velocity("s").linear.copy()
        world.step()
        expected = mass * (world.velocity("s").linear - v0) / dt - mass * world.physics.gravity
        np.testing.assert_allclose(world.contact_wrench("s").force, expected, rtol=1e-6, atol=1e-6 * mass)
        pushing += world.contact_wrench("s").force[0] > 1.0
    assert pushing >= 5  # the robot did push it


def test_contact_wrench_of_a_blocked_box_balances() -> None:
    """A box the robot cannot move: ground friction cancels the push, so the net contact force is
    the weight's support alone."""
    world = World(WorldSpec(robot=RobotStart(), objects=[afford.box("b", (0.3, 0.3, 0.3), 0.625, 0.0)]))
    world.robot.set_wheel_speeds(0.25, 0.25)
    world.step(25)
    wrench = world.contact_wrench("b")
    assert wrench.force[2] == pytest.approx(world.mass("b") * 9.81, rel=1e-3)
    assert abs(wrench.force[0]) < 1.0


def test_robot_description_is_data() -> None:
    d = afford.RobotDescription.kurt3d()
    assert d.total_mass() == pytest.approx(22.6)
    np.testing.assert_allclose(d.extent(), [0.45, 0.33, 0.47])
    wide = d.scaled(1.0, 1.4, 1.0)
    world = World(WorldSpec(robot=RobotStart()), wide)
    assert world.robot.description.extent()[1] == pytest.approx(0.33 * 1.4)
    assert math.isfinite(world.robot.free_space_outcome(afford.behaviour_named("move-forward")).longitudinal)


def test_one_world_from_two_threads_is_refused_not_raced() -> None:
    """While one thread performs in a World, another thread's step gets a clear RuntimeError
    instead of racing inside ODE (which could crash the interpreter), and vice versa."""
    world = afford.load_world("complex_arena")
    refused: list[str] = []
    stop = threading.Event()

    def guarded(call: object) -> None:
        try:
            call()  # type: ignore[operator]
        except RuntimeError as exc:
            refused.append(str(exc))

    def perform() -> None:
        try:
            for b in afford.BEHAVIOURS * 3:
                guarded(lambda b=b: world.robot.perform(b))
        finally:
            stop.set()

    def meddle() -> None:
        while not stop.is_set():
            guarded(world.step)

    threads = [threading.Thread(target=perform), threading.Thread(target=meddle)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not any(t.is_alive() for t in threads)
    assert refused, "neither thread was ever refused"
    assert all("in use by another thread" in r for r in refused), refused[:3]
