"""The swept footprint, the one swept-area query of the shortcuts, the baseline and the footprint
grids: checked against plane geometry (exact distances to a rectangle), against a plain numpy
rectangle test, and against the grid rule of FeatureLayout."""

from __future__ import annotations

import math

import numpy as np
import pytest

import afford
from afford._core import FeatureLayout, Pose, RobotDescription, Shape, ShapeType, SweptFootprint
from afford.execution import ObstacleAvoidance

L, W = 0.45, 0.30  # m, a footprint of the Kurt3D's order


def sphere(radius: float) -> Shape:
    return Shape(ShapeType.SPHERE, (radius, 0.0, 0.0))


def box(x: float, y: float, z: float) -> Shape:
    return Shape(ShapeType.BOX, (x, y, z))


def test_a_point_is_held_exactly_up_to_the_grown_rectangle_turned_with_the_pose() -> None:
    # One pose at (1, 2) facing +y: the rectangle's length runs along y.
    f = SweptFootprint(L, W, np.array([[1.0, 2.0, math.pi / 2]]), margin=0.05)
    half_l, half_w = L / 2 + 0.05, W / 2 + 0.05
    assert f.first_holding((1.0, 2.0 + half_l - 1e-9)) == 0
    assert f.first_holding((1.0, 2.0 + half_l + 1e-9)) == 1  # len(poses): none holds it
    assert f.first_holding((1.0 + half_w - 1e-9, 2.0)) == 0
    assert f.first_holding((1.0 + half_w + 1e-9, 2.0)) == 1


def test_holds_agrees_with_a_plain_rectangle_test_over_a_curved_path() -> None:
    path = np.asarray(afford.World(afford.WorldSpec(robot=afford.RobotStart())).robot.free_space_outcome(
        afford.behaviour_named("turn-left")).path)
    margin = 0.03
    points = np.random.default_rng(0).uniform(-0.6, 1.0, size=(4000, 2))
    x, y, yaw = path[:, 0:1], path[:, 1:2], path[:, 2:3]
    dx, dy = points[None, :, 0] - x, points[None, :, 1] - y
    u, v = np.cos(yaw) * dx + np.sin(yaw) * dy, -np.sin(yaw) * dx + np.cos(yaw) * dy
    expected = np.any((np.abs(u) <= L / 2 + margin) & (np.abs(v) <= W / 2 + margin), axis=0)
    got = SweptFootprint(L, W, path, margin).holds(points)
    assert got.dtype == bool and 500 < expected.sum() < 3500  # both answers occur
    np.testing.assert_array_equal(got, expected)


def test_a_sphere_reaches_at_its_radius_plus_the_margin_from_the_rectangle() -> None:
    poses = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.2, 0.0, 0.0]])
    f = SweptFootprint(L, W, poses, margin=0.02)
    r = 0.1
    # Ahead of the last pose: its front edge is at 0.2 + L/2; reach is r + 0.02 beyond it.
    edge = 0.2 + L / 2 + r + 0.02
    assert f.first_reaching(sphere(r), Pose((edge - 1e-6, 0.0, r))) == 2
    assert f.first_reaching(sphere(r), Pose((edge + 1e-6, 0.0, r))) == 3
    # `extra` grows the reach further.
    assert f.first_reaching(sphere(r), Pose((edge + 0.01, 0.0, r)), extra=0.011) == 2
    # Off a corner: the distance is Euclidean from the corner (0.2 + L/2, W/2), not per axis.
    d = (r + 0.02) / math.sqrt(2)
    corner = np.array([0.2 + L / 2, W / 2])
    assert f.first_reaching(sphere(r), Pose((*(corner + (d - 1e-6)), r))) == 2
    assert f.first_reaching(sphere(r), Pose((*(corner + d * 1.01), r))) == 3


def test_a_turned_box_is_kept_apart_by_the_separating_axes() -> None:
    f = SweptFootprint(L, W, np.array([[0.0, 0.0, 0.0]]))
    # A 0.2 m cube turned 45 degrees ahead: its nearest corner is 0.1 * sqrt(2) from its centre.
    turned = Pose.from_rpy((0.0, 0.0, 0.1), 0.0, 0.0, math.pi / 4)
    reach = L / 2 + 0.1 * math.sqrt(2)
    assert f.first_reaching(box(0.2, 0.2, 0.2), Pose(((reach - 1e-6), 0.0, 0.1), turned.orientation)) == 0
    assert f.first_reaching(box(0.2, 0.2, 0.2), Pose(((reach + 1e-6), 0.0, 0.1), turned.orientation)) == 1
    # Unturned, the same centre is farther than its half side: out of reach there.
    assert f.first_reaching(box(0.2, 0.2, 0.2), Pose((L / 2 + 0.1 + 1e-6, 0.0, 0.1))) == 1


def test_step_is_a_corners_longest_travel_between_poses() -> None:
    turn = 0.1
    f = SweptFootprint(L, W, np.array([[0.0, 0.0, 0.0], [0.02, 0.0, 0.0], [0.02, 0.0, turn]]))
    assert f.step() == pytest.approx(max(0.02, 0.5 * math.hypot(L, W) * turn), rel=1e-12)


def test_samples_cover_each_rectangle_corner_to_corner() -> None:
    f = SweptFootprint(L, W, np.array([[0.0, 0.0, 0.0], [1.0, 1.0, math.pi / 2]]), margin=0.01)
    s = f.samples(0.02)
    nx, ny = math.ceil((L + 0.02) / 0.02) + 1, math.ceil((W + 0.02) / 0.02) + 1
    assert s.shape == (2 * nx * ny, 2)
    first, second = s[:nx * ny], s[nx * ny:]
    np.testing.assert_allclose(first.min(axis=0), (-(L / 2 + 0.01), -(W / 2 + 0.01)), atol=1e-12)
    np.testing.assert_allclose(first.max(axis=0), (L / 2 + 0.01, W / 2 + 0.01), atol=1e-12)
    # The second pose faces +y: its length runs along y.
    np.testing.assert_allclose(second.max(axis=0) - second.min(axis=0), (W + 0.02, L + 0.02), atol=1e-12)
    assert bool(np.all(f.grown(0.01 + 1e-12).holds(s)))  # on the rectangles' edges, up to rounding


def test_the_baseline_and_the_shortcut_see_one_swept_area() -> None:
    # The baseline's is_free and the shortcut's clear_steps read the same footprint: a point where
    # a sphere of radius 1 mm would stop the fast-forward is an obstacle to the baseline too.
    robot = RobotDescription.kurt3d()
    length, width, _ = robot.extent()
    world = afford.World(afford.WorldSpec(robot=afford.RobotStart()), robot)
    fwd = afford.behaviour_named("move-forward")
    path = world.robot.free_space_outcome(fwd).path
    sweep = SweptFootprint(length, width, path, 0.03)
    ahead = np.array([[path[-1][0] + length / 2 + 0.029, 0.0]])
    assert bool(sweep.holds(ahead)[0])
    assert ObstacleAvoidance(margin=0.03).is_free(world.robot, fwd, ahead) is False
    assert ObstacleAvoidance(margin=0.03).is_free(world.robot, fwd, ahead + (0.002, 0.0)) is True


@pytest.mark.parametrize(("args", "message"), [
    ((L, W, np.zeros((3, 2))), r"poses must be an \(n, 3\) array of \(x, y, yaw\), got shape \(3, 2\)"),
    ((L, W, np.zeros(3)), r"poses must be an \(n, 3\) array .*got shape \(3\)"),
    ((L, W, np.array([[0.0, 0.0, 0.0], [0.0, math.nan, 0.0]])), r"pose 1 is not finite"),
    ((0.0, W, np.zeros((1, 3))), r"length and width must be finite metres > 0"),
    ((L, math.inf, np.zeros((1, 3))), r"length and width must be finite metres > 0"),
    ((L, W, np.zeros((1, 3)), -0.01), r"margin must be finite metres >= 0"),
])
def test_a_bad_footprint_is_refused_naming_what_was_expected(args: tuple, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        SweptFootprint(*args)


def test_bad_points_and_spacing_are_refused() -> None:
    f = SweptFootprint(L, W, np.zeros((1, 3)))
    with pytest.raises(ValueError, match=r"points must be an \(n, 2\) array of \(x, y\), got shape \(4, 3\)"):
        f.holds(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="spacing must be finite metres > 0"):
        f.samples(0.0)


def test_the_grid_of_a_beam_is_the_layouts_and_clamps_at_the_edge() -> None:
    layout = FeatureLayout()
    per = layout.beams_per_grid
    assert layout.grid_of_beam(0.0, 0.0) == 0
    assert layout.grid_of_beam(per - 0.51, per - 0.51) == 0           # rounds to beam per - 1
    assert layout.grid_of_beam(per - 0.49, 0.0) == layout.grid_cols   # rounds to beam per: grid row 1
    assert layout.grid_of_beam(3.2 * per, 7.9 * per) == 3 * layout.grid_cols + 7
    last = layout.grid_rows * layout.grid_cols - 1
    assert layout.grid_of_beam(layout.beam_rows + 5.0, layout.beam_cols + 5.0) == last
    assert layout.grid_of_beam(-3.0, -3.0) == 0
    with pytest.raises(ValueError, match="not finite"):
        layout.grid_of_beam(math.nan, 0.0)
    features = np.arange(layout.size)
    assert features[layout.grid_slice(31)].tolist() == list(range(31 * layout.per_grid, 32 * layout.per_grid))
    with pytest.raises(IndexError, match=r"grid 900 outside \[0, 900\)"):
        layout.grid_slice(900)


def test_the_robots_footprint_has_one_home_and_its_corners_are_the_rectangle_turned() -> None:
    """SweptFootprint.of makes the rectangle from RobotDescription.footprint (its extent's length
    and width), for Kurt3D and a scaled body alike; each pose's corners are the rectangle (grown by
    the margin) turned by the yaw and moved to the pose, front left first."""
    for robot in (RobotDescription.kurt3d(), RobotDescription.kurt3d().scaled(1.4, 0.7, 1.0)):
        length, width, _ = robot.extent()
        assert robot.footprint().tolist() == [length, width]
        x, y, yaw, margin = 1.5, -0.4, 2.2, 0.05
        f = SweptFootprint.of(robot, np.array([[x, y, yaw], [0.0, 0.0, 0.0]]), margin)
        assert (f.length, f.width, f.margin) == (length, width, margin)
        hx, hy = length / 2 + margin, width / 2 + margin
        c, s = math.cos(yaw), math.sin(yaw)
        expected = [[x + c * a - s * b, y + s * a + c * b] for a, b in ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy))]
        np.testing.assert_allclose(f.corners(0), expected, atol=1e-12)
        assert f.holds(f.corners(0) * 0.999 + 0.001 * np.array([x, y])).all()  # just inside each corner
        np.testing.assert_allclose(f.corners(1), [[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]], atol=1e-12)
    with pytest.raises(IndexError, match="footprint: pose 2 of 2"):
        f.corners(2)
