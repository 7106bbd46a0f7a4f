"""Top-down footprints against geometry, and the demo's picture."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import afford
from afford.cli import main
from afford.pictures.topdown import footprint


def polygon_area(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def test_box_footprint_is_its_rotated_rectangle() -> None:
    spec = afford.box("b", (0.4, 0.2, 0.3), 1.0, 0.5, math.radians(30))
    poly = footprint(spec.shapes[0], spec.pose)
    assert abs(polygon_area(poly) - 0.08) < 1e-9
    corner = np.array([1.0, 0.5]) + np.array([[math.cos(math.radians(30)), -math.sin(math.radians(30))],
                                               [math.sin(math.radians(30)), math.cos(math.radians(30))]]) @ [0.2, 0.1]
    assert min(np.linalg.norm(poly - corner, axis=1)) < 1e-9


def test_lying_cylinder_footprint_is_length_by_diameter() -> None:
    spec = afford.lying_cylinder("c", 0.3, 0.4, 0.0, 0.0, 0.0)  # axis along y
    poly = footprint(spec.shapes[0], spec.pose)
    assert abs(np.ptp(poly[:, 0]) - 0.3) < 1e-3  # a 48-gon ring: within 1 mm of the diameter
    assert abs(np.ptp(poly[:, 1]) - 0.4) < 1e-9


def test_sphere_footprint_is_its_circle() -> None:
    spec = afford.sphere("s", 0.3, 2.0, -1.0)
    poly = footprint(spec.shapes[0], spec.pose)
    np.testing.assert_allclose(np.linalg.norm(poly - [2.0, -1.0], axis=1), 0.15)


def test_demo_picture(tmp_path: Path) -> None:
    out = tmp_path / "paths.png"
    assert main(["demo", "--only-behaviours", "--picture", str(out)]) == 0  # nothing written beside the tests
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert (width, height) == (1430, 676)


def test_drawing_a_picture_leaves_the_callers_matplotlib_backend(tmp_path: Path) -> None:
    import matplotlib

    from afford.execution import NavigationRun
    from afford.report.navigation import save_trajectories

    before = matplotlib.get_backend()
    matplotlib.use("svg")  # as a notebook's inline backend would be set
    try:
        save_trajectories(tmp_path / "t.png", [afford.box("b", (0.3, 0.3, 0.3), 1.0, 0.0)],
                          [NavigationRun("standing still")], afford.RobotDescription.kurt3d())
        assert matplotlib.get_backend() == "svg"
        assert (tmp_path / "t.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    finally:
        matplotlib.use(before)
