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


@pytest.fixture(scope="module")
def simple_store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from afford.exploration import EnvironmentConfig, TrialConfig, run_trials

    store = tmp_path_factory.mktemp("gen") / "simple.zarr"
    run_trials(TrialConfig(EnvironmentConfig.simple()), 96, seed=3, out=store, workers=2, chunk=16, progress=False)
    return store


def test_generalisation_cases_halves_and_one_class_models(simple_store: Path, tmp_path: Path) -> None:
    from afford.experiments import generalisation as g
    from afford.exploration import CATEGORIES, Repository
    from afford.report.experiments import format_generalisation

    cases = g.training_cases()
    assert len(cases) == 16 and cases[0] == () and cases[4] == ("lying-cylinder",)
    assert cases[5] == ("box", "sphere") and cases[-1] == CATEGORIES  # Table 6.4's cases 6 and 16
    repo = Repository.open(simple_store)
    halves = g.category_halves(repo)
    every = np.concatenate([np.concatenate(h) for h in halves.values()])
    assert sorted(every.tolist()) == list(range(96))  # every trial once, train or test
    r = g.run(repo, cv=3)
    by = {tuple(c["train"]): c for c in r["cases"]}
    # Boxes never afford move-forward, spheres always (the physics, Table 6.3): trained on boxes
    # alone the model is the constant "not afforded": right on every box, wrong on every sphere.
    assert r["success_rate"]["box"] == 0.0 and r["success_rate"]["sphere"] == 1.0
    assert by[("box",)]["model"] == "constant: not afforded"
    assert by[("box",)]["accuracy"]["box"] == 1.0 and by[("box",)]["accuracy"]["sphere"] == 0.0
    assert by[("sphere",)]["accuracy"]["sphere"] == 1.0 and by[("sphere",)]["accuracy"]["box"] == 0.0
    assert by[()]["n_train"] == 0 and by[()]["model"] == "constant: not afforded"
    assert "linear SVM" in by[CATEGORIES]["model"]
    table = format_generalisation(r)
    assert "1.0 / 100" not in table and "100.0 / 100" in table
    assert main(["experiment", "generalisation", str(simple_store), "--quiet", "--out", str(tmp_path / "g")]) == 0
    assert (tmp_path / "g" / "generalisation.png").is_file()


def test_generalisation_refuses_a_complex_store(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    from afford.exploration import EnvironmentConfig, Repository, TrialConfig, run_trials

    store = tmp_path / "complex.zarr"
    run_trials(TrialConfig(EnvironmentConfig.complex()), 16, seed=0, out=store, workers=1, chunk=16, progress=False)
    assert main(["experiment", "generalisation", str(store), "--quiet", "--out", str(tmp_path / "g")]) == 2
    assert "not a simple-environment store" in capsys.readouterr().err
    # The same store serves body scaling's Kurt3D (scale 1) when it holds the trials asked for:
    # the same robot, environment and run seed.
    from afford.experiments.body_scaling import reusable, robot_of_width

    assert reusable(store, robot_of_width(1.0), 16, seed=0)
    assert not reusable(store, robot_of_width(0.7), 16, seed=0)  # another body
    assert not reusable(store, robot_of_width(1.0), 16, seed=1)  # other trials
    assert not reusable(store, robot_of_width(1.0), 17, seed=0)  # more than it holds
    repo = Repository.open(store)
    mf = TrialConfig(EnvironmentConfig.complex(), behaviours=("move-forward",))
    assert repo.differences(mf, 0) == ["trial_config", "behaviours"]
    assert repo.differences(mf, 0, behaviours=False) == []
    # Trials of another scanner noise have other features: not the same trials.
    noiseless = tmp_path / "noiseless.zarr"
    run_trials(TrialConfig(EnvironmentConfig.complex(), noise_sigma=0.0), 16, seed=0, out=noiseless, workers=1,
               chunk=16, progress=False)
    assert Repository.open(noiseless).differences(mf, 0, behaviours=False) == ["trial_config"]
    assert not reusable(noiseless, robot_of_width(1.0), 16, seed=0)


@pytest.mark.parametrize("scale", [0.7, 1.4])
def test_the_true_aperture_scales_with_the_body(scale: float) -> None:
    from afford.experiments.body_scaling import WIDTHS, robot_of_width

    robot = robot_of_width(scale)
    width = robot.extent()[1]
    assert width == pytest.approx(scale * ROBOT.extent()[1])
    assert robot.wheel_track == pytest.approx(scale * ROBOT.wheel_track)
    near = [w for w in WIDTHS if abs(w - width) < 0.06]  # the gaps around the body's width
    r = run_sweep(AffordanceModel.load("complex"), aperture_sweep(near), robot=robot)
    # The physics: every gap narrower than the body blocks it; the narrowest gap of the 2.5 cm grid
    # that leaves it 5 mm of room lets it through (the README: "about one 2.5 cm step wider").
    assert critical_width(near, r.true[0]) == min(w for w in near if w >= width + 0.005)


def test_body_scaling_command_learns_from_scratch(tmp_path: Path) -> None:
    from afford.experiments import body_scaling

    r = body_scaling.run(tmp_path, scales=[0.7], trials=48, workers=2, cv=3, progress=False)
    (row,) = r["robots"]
    assert (tmp_path / "width_0.7.zarr").is_dir() and (tmp_path / "body_scaling.png").is_file()
    model = AffordanceModel.load(tmp_path / "width_0.7")
    assert model.info["robot_width_scale"] == 0.7
    # It knows its robot: the standard Kurt3D is refused, its own 0.7x robot is not.
    assert "wheel_track" in model.robot_differences(afford.RobotDescription.kurt3d())
    assert model.robot_differences(body_scaling.robot_of_width(0.7)) == []
    assert row["n_relevant"] == model.behaviours["move-forward"].relevant_.size
    assert row["body_width_m"] == pytest.approx(0.7 * ROBOT.extent()[1])
    assert row["ratio_true"] == pytest.approx(row["critical_width_true_m"] / row["body_width_m"])
    from afford.experiments.body_scaling import WIDTHS

    assert row["critical_width_true_m"] == min(w for w in WIDTHS if w >= row["body_width_m"] + 0.005)
