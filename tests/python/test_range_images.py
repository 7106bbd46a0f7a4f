"""Image geometry and grid pictures: the beam towards a point inverts the beam direction, footprint
grids fall where the ground a behaviour drives over is seen, and the overlay marks exactly the
grids asked for."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import afford
from afford._core import FeatureLayout, Pose, ScannerConfig
from afford.cli import main
from afford.perception.range_images import footprint_grids, grid_overlay, save_grid_overlay


def test_beam_towards_inverts_the_beam_direction() -> None:
    cfg = ScannerConfig()
    rng = np.random.default_rng(3)
    for _ in range(200):
        row, col = rng.uniform(0, cfg.rows - 1), rng.uniform(0, cfg.cols - 1)
        a = cfg.alpha_min + (cfg.alpha_max - cfg.alpha_min) * col / (cfg.cols - 1)
        b = cfg.beta_min + (cfg.beta_max - cfg.beta_min) * row / (cfg.rows - 1)
        point = 2.5 * np.asarray(cfg.direction(a, b))
        got = cfg.beam_towards(point)
        assert got is not None
        assert got[0] == pytest.approx(row, abs=1e-7) and got[1] == pytest.approx(col, abs=1e-7)
    assert cfg.beam_towards((-1.0, 0.0, 0.0)) is None   # behind the scanner
    assert cfg.beam_towards((0.05, 0.0, -1.0)) is None  # below the 82.8-deg sweep
    assert cfg.beam_towards((0.0, 0.0, 0.0)) is None


def test_pose_inverse_undoes_the_pose() -> None:
    pose = Pose.from_rpy([0.3, -1.2, 0.5], 0.2, -0.4, 2.0)
    p = np.array([0.7, 0.1, -0.3])
    np.testing.assert_allclose(pose.inverse().apply(pose.apply(p)), p, atol=1e-12)
    np.testing.assert_allclose(pose.apply(pose.inverse().apply(p)), p, atol=1e-12)


def _centroid(grids: list[int]) -> tuple[float, float]:
    rows, cols = np.divmod(np.asarray(grids), 30)
    return float(rows.mean()), float(cols.mean())


def test_footprint_grids_lie_where_the_driven_ground_is_seen() -> None:
    forward = footprint_grids(afford.behaviour_named("move-forward"))
    left = footprint_grids(afford.behaviour_named("turn-left"))
    right = footprint_grids(afford.behaviour_named("turn-right"))
    fr, fc = _centroid(forward)
    # The ground ahead is below the horizon (rows 15-29 look down) and straight ahead (columns
    # 14-15 hold alpha = 90 deg), and turning moves the driven ground to that side of the image
    # (column 0 looks left).
    assert 15 <= fr <= 29
    assert abs(fc - 14.5) < 1.0
    assert _centroid(left)[1] < fc - 1 and _centroid(right)[1] > fc + 1
    # Mirror behaviours give mirror grids.
    mirrored = sorted(r * 30 + (29 - c) for r, c in (divmod(g, 30) for g in left))
    assert len(set(mirrored) ^ set(right)) <= 0.1 * len(right)


def test_overlay_marks_exactly_the_grids_asked_for(tmp_path: Path) -> None:
    cfg = ScannerConfig()
    cfg.noise_sigma = 0.0
    image = afford.scan(afford.World(), Pose([0.0, 0.0, 0.47]), cfg)
    plain = grid_overlay(image, [])
    marked = grid_overlay(image, [31, 450])
    changed = np.any(plain != marked, axis=-1)
    rows, cols = np.nonzero(changed)
    touched = set(zip((rows // 24).tolist(), (cols // 24).tolist(), strict=True))
    assert touched == {(1, 1), (15, 0)}
    path = save_grid_overlay(image, [31], tmp_path / "overlay.png")
    import cv2

    assert cv2.imread(str(path)).shape == (720, 720, 3)
    with pytest.raises(ValueError, match=r"grid indices must be in \[0, 900\)"):
        grid_overlay(image, [900])
    with pytest.raises(ValueError, match="does not match the layout"):
        grid_overlay(image, [0], FeatureLayout(grid_rows=20))


def test_scan_command_draws_a_footprint_overlay(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    png = tmp_path / "scan.png"
    assert main(["scan", "--png", str(png), "--footprint", "move-forward"]) == 0
    assert (tmp_path / "scan_move-forward.png").is_file()
    assert "grids see the ground move-forward sweeps" in capsys.readouterr().out
    assert main(["scan", "--png", str(png), "--footprint", "fly"]) == 2
    assert "--footprint must name a behaviour" in capsys.readouterr().err


def test_footprint_of_a_wider_robot_covers_more_columns() -> None:
    kurt = footprint_grids(afford.behaviour_named("move-forward"))
    wider = afford.RobotDescription.kurt3d().scaled(1.0, 1.6, 1.0)
    wide = footprint_grids(afford.behaviour_named("move-forward"), wider)

    def width(grids: list[int]) -> int:
        cols = np.asarray(grids) % 30
        return int(cols.max() - cols.min())
    assert width(wide) > width(kurt)
    assert math.isfinite(_centroid(wide)[0])
