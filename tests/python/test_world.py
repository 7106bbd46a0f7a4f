"""The World from Python: supervisor API, errors as the Python exceptions a user catches, reset."""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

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
    physics = afford.PhysicsConfig()
    physics.max_linear_speed = 5.0  # m/s: a sphere set falling at 2.5 m/s (half of it) passes it in 4 steps
    world = World(WorldSpec(physics=physics))
    ball = afford.sphere("s", 0.3, 1.0, 0.0)
    ball.pose = Pose([1.0, 0.0, 2.0])
    world.insert(ball)
    world.set_velocity("s", Twist([0, 0, -2.5], [0, 0, 0]))
    with pytest.raises(SimulationError, match="unstable"):
        world.step(5)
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

    small = afford.ScannerConfig()
    small.rows = small.cols = 90
    scans: list[np.ndarray] = []

    def meddle() -> None:  # every kind of call: a step, a scan (issue 17's sixth reproduction), queries
        while not stop.is_set():
            guarded(world.step)
            guarded(lambda: scans.append(np.asarray(world.robot.scan(small).ranges)))
            guarded(world.objects)
            guarded(lambda: world.pose(world.names()[0]))
            guarded(lambda: world.contact_wrench(world.names()[0]))
            guarded(world.robot.pose)

    threads = [threading.Thread(target=perform), threading.Thread(target=meddle)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not any(t.is_alive() for t in threads)
    assert refused, "neither thread was ever refused"
    assert all("in use by another thread" in r for r in refused), refused[:3]
    # Every scan that was let in ran whole, between two behaviours.
    assert all(s.shape == (90, 90) for s in scans)


# ---------------------------------------------------------------- atomic edits (issue 17, item 4)

def _state(world: World) -> tuple:
    """Everything the supervisor can see, bit for bit: the world as XML (homes, dimensions, masses)
    and each object's and the robot's current pose and velocity."""
    objects = tuple((o.spec.name, tuple(o.spec.pose.position), tuple(o.spec.pose.orientation), tuple(o.velocity.linear),
                     tuple(o.velocity.angular), o.mass) for o in world.objects())
    robot = (tuple(world.robot.pose().position), tuple(world.robot.pose().orientation)) if world.has_robot else ()
    return afford.world_to_xml(world.spec()), objects, robot


def test_a_refused_edit_leaves_the_world_as_it_was() -> None:
    # Issue 17's fourth reproduction, each refused and the world unchanged.
    world = World(WorldSpec(robot=RobotStart(), objects=[afford.sphere("ball", 0.3, 1.0, 0.0),
                                                          afford.box("b", (0.3, 0.3, 0.3), 2.0, 0.0)]))
    before = _state(world)
    for edit, message in [
        (lambda: world.set_dimensions("ball", [1e-300, 0, 0]), "from 1 mm to 1 km"),
        (lambda: world.set_velocity("ball", Twist([1e9, 0, 0], [0, 0, 0])), "at most 15 m/s and 150 rad/s"),
        (lambda: world.set_mass("ball", 1e300), r"in \[0.001, 1e6\]"),
        (lambda: world.set_density("ball", 1e308), r"in \[0.1, 1e5\]"),
        (lambda: world.set_pose("ball", Pose([1e9, 0, 0.15])), "at most 1000 m"),
        (lambda: world.set_dimensions("ball", [0.9, 0, 0]), "interpenetrate"),  # rebuilt, then refused
    ]:
        with pytest.raises((ValueError, InterpenetrationError), match=message):
            edit()
        assert _state(world) == before
    world.step(2)
    world.reset()
    assert _state(world) == before


_NAMES = ("ball", "crate", "log", "nobody")
_NUMBERS = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=64),
                     st.floats(min_value=-3.0, max_value=3.0), st.sampled_from([0.0, 1e-3, 0.05, 0.2, 1e-300, 1e300]))
_EDITS = st.one_of(
    st.tuples(st.just("set_pose"), st.sampled_from(_NAMES), st.tuples(_NUMBERS, _NUMBERS, st.floats(0.0, 1.0)),
              st.floats(-4.0, 4.0)),
    st.tuples(st.just("set_dimensions"), st.sampled_from(_NAMES), st.tuples(_NUMBERS, _NUMBERS, _NUMBERS)),
    st.tuples(st.just("set_mass"), st.sampled_from(_NAMES), _NUMBERS),
    st.tuples(st.just("set_density"), st.sampled_from(_NAMES), st.one_of(_NUMBERS, st.floats(1.0, 1e4))),
    st.tuples(st.just("set_velocity"), st.sampled_from(_NAMES), st.tuples(_NUMBERS, _NUMBERS, _NUMBERS),
              st.tuples(_NUMBERS, _NUMBERS, _NUMBERS)),
    st.tuples(st.just("set_robot_start"), st.tuples(_NUMBERS, _NUMBERS, _NUMBERS)),
    st.tuples(st.just("step"), st.integers(1, 3)),
    st.tuples(st.just("reset")),
)


def _apply(world: World, edit: tuple) -> None:
    op = edit[0]
    if op == "set_pose":
        world.set_pose(edit[1], Pose.from_rpy(list(edit[2]), 0.0, 0.0, edit[3]))
    elif op == "set_dimensions":
        world.set_dimensions(edit[1], list(edit[2]))
    elif op in ("set_mass", "set_density"):
        getattr(world, op)(edit[1], edit[2])
    elif op == "set_velocity":
        world.set_velocity(edit[1], Twist(list(edit[2]), list(edit[3])))
    elif op == "set_robot_start":
        world.set_robot_start(RobotStart(*edit[1]))
    elif op == "step":
        world.step(edit[1])
    else:
        world.reset()


@settings(max_examples=200, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(_EDITS, min_size=1, max_size=12))
def test_supervisor_calls_apply_whole_or_not_at_all_and_reset_recovers(edits: list[tuple]) -> None:
    spec = WorldSpec(robot=RobotStart(), objects=[afford.sphere("ball", 0.3, 1.5, 0.0),
                                                   afford.box("crate", (0.3, 0.3, 0.3), 1.5, 1.0),
                                                   afford.lying_cylinder("log", 0.2, 0.6, 3.0, -1.0)])
    world = World(spec)
    for edit in edits:
        before = _state(world)
        try:
            _apply(world, edit)
        except SimulationError:  # the state exploded while stepping: reset() must recover it
            assert edit[0] == "step"
            world.reset()
            continue
        except (ValueError, InterpenetrationError, KeyError, IndexError, TypeError):
            assert _state(world) == before, edit  # refused: nothing changed
            continue
        if edit[0] == "set_pose":
            pose = world.spec().objects[[o.name for o in world.spec().objects].index(edit[1])].pose
            assert tuple(pose.position) == tuple(float(v) for v in edit[2])
        elif edit[0] == "set_dimensions":
            assert tuple(world.info(edit[1]).spec.shapes[0].dims) == tuple(float(v) for v in edit[2])
        elif edit[0] == "set_mass":
            assert world.mass(edit[1]) == pytest.approx(edit[2], rel=1e-12)
        elif edit[0] == "set_velocity":
            assert tuple(world.velocity(edit[1]).linear) == tuple(float(v) for v in edit[2])
        elif edit[0] == "set_robot_start":
            assert (world.robot_start.x, world.robot_start.y, world.robot_start.yaw) == edit[1]
    # reset() gives back the home state bit for bit, however the world was stepped.
    world.reset()
    home = _state(world)
    try:
        world.step(3)
    except SimulationError:
        pass
    world.reset()
    assert _state(world) == home


def test_a_velocity_at_the_instability_limit_is_refused_and_one_within_it_steps() -> None:
    """set_velocity at exactly the 300 rad/s limit used to be accepted, and then every step and
    every reset() ended "unstable"; half the limit is the most that may be set, and it steps."""
    world = World(WorldSpec(objects=[afford.sphere("ball", 0.3, 1.0, 0.0)]))
    limit = world.physics.max_angular_speed
    with pytest.raises(ValueError, match="at most 15 m/s and 150 rad/s"):
        world.set_velocity("ball", Twist([0, 0, 0], [0, 0, limit]))
    world.set_velocity("ball", Twist([0, 0, 0], [0, 0, limit / 2]))
    world.step(10)
    world.reset()
    world.step(10)
    assert np.linalg.norm(world.velocity("ball").angular) == pytest.approx(limit / 2, rel=0.2)


def test_every_entry_point_holds_a_quaternion_to_one_tolerance() -> None:
    """The Python Pose, a shape's offset, an object's pose in a world and the XML's quat: each
    accepts a norm within 1e-6 of 1 and refuses one beyond, or a NaN (the one check,
    afford::is_unit_quaternion)."""
    from afford._core import ObjectSpec, Pose, Shape, ShapeType, parse_world_xml

    near, far = (1 + 5e-7, 0.0, 0.0, 0.0), (1 + 2e-6, 0.0, 0.0, 0.0)
    assert Pose((0, 0, 0), near).orientation[0] == near[0]
    for bad, norm in ((far, "1.000002"), ((float("nan"), 0.0, 0.0, 0.0), "nan")):
        with pytest.raises(ValueError, match=f"orientation must be a unit quaternion .* got norm {norm}"):
            Pose((0, 0, 0), bad)
    xml = ('<world><object name="b" label="box" shape="box" size="0.2 0.2 0.2" pos="1 0 0.1" quat="{}" '
           'density="100"/></world>')
    assert parse_world_xml(xml.format("1 0 0 0.0000005"), "q.xml").objects[0].name == "b"
    with pytest.raises(Exception, match=r"q.xml:1: 'quat' must be a unit quaternion \(w x y z\), its norm is 1.00005"):
        parse_world_xml(xml.format("1 0 0 0.01"), "q.xml")
    # Through the bindings every Pose is checked already; the C++ checks of a shape's offset and
    # an object's pose take the same tolerance, so a Pose that passes is an offset and a pose that do.
    shape = Shape(ShapeType.BOX, (0.2, 0.2, 0.2), Pose((0, 0, 0), near))
    shape.validate()
    obj = ObjectSpec()
    obj.name, obj.shapes, obj.pose, obj.density = "b", [shape], Pose((1, 0, 0.1), near), 100.0
    obj.validate()
