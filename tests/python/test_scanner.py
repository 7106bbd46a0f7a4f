"""The scanner from Python: a float32 view that keeps its image alive, geometry, the robot's own
parts, and errors. (tests/cpp/scanner_test.cpp holds the backend cross-check and the noise.)"""

from __future__ import annotations

import gc
import math

import numpy as np
import pytest

import afford
from afford import Pose, RobotStart, ScanBackend, ScannerConfig, World, WorldSpec


def small(noise: float = 0.0) -> ScannerConfig:
    c = ScannerConfig()
    c.rows, c.cols, c.noise_sigma = 91, 91, noise  # odd: a beam exactly ahead at the horizon
    return c


def test_ranges_are_a_read_only_float32_view_that_outlives_its_image() -> None:
    world = afford.load_world("complex_arena")
    ranges = world.robot.scan(small()).ranges
    gc.collect()
    assert ranges.dtype == np.float32 and ranges.shape == (91, 91) and ranges.flags.c_contiguous
    assert not ranges.flags.writeable
    assert np.isfinite(ranges).any() and np.isinf(ranges).any()  # returns, and the sky: NO_RETURN
    assert not np.isnan(ranges).any()
    assert afford.NO_RETURN == math.inf


def test_floor_from_python_is_geometry() -> None:
    cfg = small()
    img = afford.scan(World(), Pose([0.0, 0.0, 0.47]), cfg)
    row = cfg.rows - 1
    d = cfg.direction(img.alphas[cfg.cols // 2], img.betas[row])
    assert img.ranges[row, cfg.cols // 2] == pytest.approx(0.47 / -d[2], rel=1e-6)


def test_an_object_ahead_is_nearer_than_the_floor_behind_it() -> None:
    spec = WorldSpec(robot=RobotStart(), objects=[afford.box("b", (0.3, 0.6, 0.6), 1.0, 0.0)])
    world = World(spec)
    img = world.robot.scan(small())
    frame = world.robot.scanner_frame()
    centre_row = int(np.argmin(np.abs(img.betas)))  # the horizon
    expected = 1.0 - 0.15 - frame.position[0]       # the box's face, straight ahead
    assert img.ranges[centre_row, 45] == pytest.approx(expected, abs=1e-6)


def test_points_lie_on_the_surfaces_the_beams_hit() -> None:
    # A box face 0.85 m ahead and the floor: every return is a point of one of them (world frame),
    # at its measured range from the scanner; beams that hit nothing are NaN.
    spec = WorldSpec(robot=RobotStart(), objects=[afford.box("b", (0.3, 3.0, 2.0), 1.0, 0.0)])
    world = World(spec)
    img = world.robot.scan(small())
    P = img.points()
    assert P.shape == (91, 91, 3) and P.dtype == np.float32
    ok = np.isfinite(img.ranges)
    assert np.array_equal(np.isnan(P[..., 0]), ~ok)
    origin = np.asarray(img.scanner_pose.position)
    assert np.allclose(np.linalg.norm(P[ok] - origin, axis=1), img.ranges[ok], atol=2e-6)
    pts = P[ok].astype(np.float64)
    on_floor = np.abs(pts[:, 2]) < 1e-5
    on_face = np.abs(pts[:, 0] - 0.85) < 1e-5
    robot_parts = np.hypot(pts[:, 0], pts[:, 1]) < 0.4
    assert on_face.sum() > 500 and on_floor.sum() > 100
    assert np.all(on_floor | on_face | robot_parts)


def test_both_backends_agree_from_python() -> None:
    world = afford.load_world("complex_arena")
    a = world.robot.scan(small(), ScanBackend.ANALYTIC).ranges
    b = world.robot.scan(small(), ScanBackend.ODE).ranges
    both = np.isfinite(a) & np.isfinite(b)
    assert both.mean() > 0.3
    np.testing.assert_array_equal(np.isfinite(a), np.isfinite(b))
    np.testing.assert_allclose(a[both], b[both], atol=1e-6)


def test_bad_config_is_a_value_error() -> None:
    cfg = small()
    cfg.row_begin, cfg.row_end = 50, 10
    with pytest.raises(ValueError, match="band"):
        afford.load_world("empty_arena").robot.scan(cfg)
    cfg = small()
    cfg.alpha_max = 4.0
    with pytest.raises(ValueError, match="alpha"):
        afford.scan(World(), Pose(), cfg)


def test_grey_levels_follow_range_and_png_round_trips(tmp_path) -> None:  # type: ignore[no-untyped-def]
    import cv2

    img = afford.load_world("complex_arena").robot.scan(small())
    grey = afford.to_grey(img)
    r = np.asarray(img.ranges)
    hit = np.isfinite(r)
    np.testing.assert_array_equal(grey[hit], np.round(np.clip(r[hit] / 8.0, 0, 1) * 255).astype(np.uint8))
    assert (grey[~hit] == 0).all()  # no return is black, as Figure 6.6's unscanned band
    path = afford.save_range_image(img, tmp_path / "scan.png")
    np.testing.assert_array_equal(cv2.imread(str(path), cv2.IMREAD_GRAYSCALE), grey)
    colour = afford.to_colour(img)
    assert colour.shape == (91, 91, 3) and (colour[~hit] == 0).all()


def test_scan_command_writes_a_png(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from afford.cli import main

    out = tmp_path / "s.png"
    assert main(["scan", "--world", "simple_arena", "--png", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_copied_config_is_its_own() -> None:
    import copy

    c = small(noise=0.01)
    c.seed, c.row_begin, c.row_end = 9, 10, 20
    for d in (copy.copy(c), copy.deepcopy(c)):
        assert (d.rows, d.cols, d.noise_sigma, d.seed, d.row_begin, d.row_end) == (91, 91, 0.01, 9, 10, 20)
        d.rows, d.seed = 11, 1
        assert (c.rows, c.seed) == (91, 9)  # the original is untouched


def test_directions_are_every_beams_direction_row_by_row() -> None:
    c = small()
    c.rows, c.cols = 5, 7  # not square: rows step beta, columns alpha
    D = c.directions()
    assert D.shape == (5, 7, 3)
    for i in range(5):
        for j in range(7):
            assert D[i, j] == pytest.approx(np.asarray(c.direction(c.alpha(j), c.beta(i))), abs=0)
    assert np.allclose(np.linalg.norm(D, axis=-1), 1.0)
    assert D[0, 3, 2] > 0 > D[4, 3, 2]  # row 0 looks up, the last row down
