"""The experiments of 6.4 and 6.6: the configurations are built where they should be, the simulated
truth follows geometry (a gap narrower than the robot blocks it), and the commands write their results."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import afford
from afford.cli import main
from afford.experiments import aperture_sweep, critical_width, run_sweep, systematic_sweeps
from afford.learning import AffordanceModel

ROBOT = afford.RobotDescription.kurt3d()


def test_critical_width_is_where_every_wider_gap_is_afforded() -> None:
    w = [0.2, 0.3, 0.4, 0.5]
    assert critical_width(w, np.array([0, 0, 1, 1], bool)) == 0.4
    assert critical_width(w, np.array([0, 1, 0, 1], bool)) == 0.5  # a lone early success does not count
    assert critical_width(w, np.array([1, 1, 1, 0], bool)) is None


def test_sweeps_build_what_they_say() -> None:
    sweeps = {s.name: s for s in systematic_sweeps(3)}
    assert len(sweeps) == 7
    (lifted,) = sweeps["box-shifted-lifted"].build(0.6, 0.5, ROBOT)
    front = ROBOT.extent()[0] / 2
    # The near face 0.6 m beyond the robot's front; lifted 0.5 m, so fixed to the world.
    assert lifted.pose.position[0] - 0.15 == pytest.approx(front + 0.6)
    assert lifted.pose.position[2] == pytest.approx(0.15 + 0.5) and lifted.fixed
    (ground,) = sweeps["box-shifted-lifted"].build(0.6, 0.0, ROBOT)
    assert not ground.fixed
    (cyl,) = sweeps["lying-cylinder-rotated"].build(0.1, 90.0, ROBOT)
    assert cyl.pose.position[1] == pytest.approx(0.1) and cyl.pose.yaw == pytest.approx(math.pi / 2)
    left, right = aperture_sweep([0.5]).build(0.5, 0.0, ROBOT)
    inner = (left.pose.position[1] - 0.3) - (right.pose.position[1] + 0.3)
    assert inner == pytest.approx(0.5) and left.fixed and right.fixed


def test_the_simulated_gap_must_fit_the_body() -> None:
    model = AffordanceModel.load("complex")
    width = ROBOT.extent()[1]
    r = run_sweep(model, aperture_sweep([0.25, width - 0.01, width + 0.05, 0.6]))
    # Geometry decides the truth: narrower than the robot blocks it, wider lets it through.
    assert r.true[0].tolist() == [False, False, True, True]
    assert r.predicted.shape == (1, 4) and 0 <= r.agreement <= 1
    with pytest.raises(ValueError, match="has no behaviour"):
        run_sweep(model, aperture_sweep([0.5]), behaviour="fly")


def test_experiment_commands(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["experiment", "apertures", "complex", "--quiet", "--out", str(tmp_path / "ap"),
                 "--json", str(tmp_path / "ap.json")]) == 0
    r = json.loads((tmp_path / "ap.json").read_text())
    assert r["robot_width_m"] == pytest.approx(ROBOT.extent()[1])
    # The simulated critical width lies within one 2.5 cm step above the body's width.
    assert ROBOT.extent()[1] <= r["critical_width_true_m"] <= ROBOT.extent()[1] + 0.025 + 1e-9
    assert (tmp_path / "ap" / "apertures.png").is_file()
    assert main(["experiment", "systematic", "complex", "--size", "2", "--quiet", "--out", str(tmp_path / "sy")]) == 0
    r = json.loads((tmp_path / "sy" / "results.json").read_text())
    assert len(r["sweeps"]) == 7 and all(np.asarray(s["true"]).shape == (2, 2) for s in r["sweeps"].values())
    # Lifted 1.5 m over the path, no object blocks the robot; on the ground right ahead, a box does.
    box = np.asarray(r["sweeps"]["box-shifted-lifted"]["true"])
    assert box[1].all() and not box[0, 0]
    assert "agreement" in capsys.readouterr().out
    assert main(["experiment", "systematic", "complex", "--size", "1", "--out", str(tmp_path / "x")]) == 2
