"""The learning diagnostics (issue 13): margins agree with the success criterion, borderline
shares, error anatomy and reliability count what they say, the noise ceiling of a scene no nudge can
change is 1, and the stored reach of a cut-short outcome bounds its difference from the full
simulation."""

from __future__ import annotations

import numpy as np
import pytest

import afford
from afford.exploration import EnvironmentConfig, TrialConfig, run_trial
from afford.learning import diagnostics as dg

NAMES = [b.name for b in afford.BEHAVIOURS]


def test_a_margin_is_non_negative_exactly_when_the_criterion_is_met() -> None:
    crit = dg.criteria(afford.RobotDescription.kurt3d(), NAMES)
    rng = np.random.default_rng(0)
    for name, c in crit.items():
        lon = rng.uniform(-0.2, 1.5 * c.min_longitudinal, 400)
        lat = rng.uniform(-1.0, 1.0, 400)
        m = dg.margins(lon, lat, c)
        assert np.array_equal(m >= 0, np.array([c.met(a, b) for a, b in zip(lon, lat, strict=True)])), name
    # 10% short of move-forward's required longitudinal displacement is a margin of -0.1.
    forward = crit["move-forward"]
    assert dg.margins([0.9 * forward.min_longitudinal], [0.0], forward)[0] == pytest.approx(-0.1)


def test_borderline_anatomy_and_reliability_count_what_they_say() -> None:
    margin = np.array([0.03, -0.04, 0.08, -0.2, 0.5, 0.0])
    cut = np.array([False, False, False, False, False, True])
    b = dg.borderline(margin, cut)
    assert b == {"within_5pct": 2 / 5, "within_10pct": 3 / 5, "cut_short": 1 / 6}
    y = np.array([True, False, True, False, True, False])
    pred = np.array([False, False, True, True, True, True])
    touched = np.array([0, 2, 1, 1, 0, 3])
    a = dg.error_anatomy(y, pred, touched, margin, cut)
    assert a["touched nothing"] == {"errors": 1, "of": 2, "errors_near_threshold": 1}
    assert a["blocked"] == {"errors": 2, "of": 3, "errors_near_threshold": 0}
    assert a["pushed through"] == {"errors": 0, "of": 1, "errors_near_threshold": 0}
    # Probabilities that mean what they say: the calibration error is the sampling noise alone.
    rng = np.random.default_rng(1)
    p = rng.uniform(0, 1, 20000)
    points = dg.reliability(p, rng.uniform(0, 1, p.size) < p)
    assert sum(q["n"] for q in points) == p.size and len(points) == 10
    assert dg.expected_calibration_error(points) < 0.02
    assert dg.expected_calibration_error(dg.reliability(p, rng.uniform(0, 1, p.size) < 0.5)) > 0.2


def test_the_noise_ceiling_of_a_scene_no_nudge_changes_is_one() -> None:
    # One box 1.5 m to the side of every behaviour's sweep, and one 40 cm ahead: each outcome is
    # far from its threshold, so no 1 mm shift, 0.1 degree turn or solver seed flips it.
    spec = afford.WorldSpec(robot=afford.RobotStart(), objects=[afford.box("far", (0.3, 0.3, 0.3), 0.0, 2.0),
                                                                 afford.box("ahead", (0.3, 0.3, 0.3), 0.55, 0.0)])
    xml = afford.world_to_xml(spec)
    out = dg.noise_ceiling([xml], NAMES, afford.RobotDescription.kurt3d())
    assert out["trials"] == 1 and all(v == 1.0 for v in out["ceiling"].values())


def test_a_cut_short_outcome_lies_within_its_reach_of_the_full_simulation(report: list[str]) -> None:
    short, full = TrialConfig(EnvironmentConfig.complex()), TrialConfig(EnvironmentConfig.complex(), shortcuts=False)
    cut = total = 0
    worst = 0.0
    for i in range(6):
        a, b = run_trial(i, 77, short), run_trial(i, 77, full)
        assert np.all(b.remaining_reach == 0) and np.all(b.remaining_turn == 0)  # simulated to the end
        for k in range(len(NAMES)):
            total += 1
            d = float(np.hypot(a.longitudinal[k] - b.longitudinal[k], a.lateral[k] - b.lateral[k]))
            turn = abs(float(a.heading_change[k] - b.heading_change[k]))
            if a.remaining_reach[k] > 0:
                cut += 1
                assert d <= a.remaining_reach[k] and turn <= a.remaining_turn[k], (i, NAMES[k])
                worst = max(worst, d / a.remaining_reach[k])
            else:  # not cut: the full simulation's displacement to 1 cm and heading to 3 degrees (the
                # clear-sweep shortcut starts from the free-space run's state, not bit for bit)
                assert d < 0.01 and turn < np.radians(3), (i, NAMES[k], d, turn)
    assert cut > 0
    report.append(f"uncut displacements: {cut} of {total} outcomes cut short, each within its stored reach of the "
                  f"full simulation (at most {worst:.0%} of it); the others within 1 cm and 3 degrees")


def test_scene_descriptors_hold_each_shapes_geometry_in_the_robots_start_frame() -> None:
    # The robot starts at (1, 2) facing +y; a box 0.5 m ahead of it and 0.5 m to its left (world
    # (0.5, 2.5)), turned 30 degrees more than the robot, and a lying cylinder 1 m ahead (world
    # (1, 3)), its axis across the robot's heading.
    import math

    box = afford.box("b", (0.3, 0.2, 0.25), 0.5, 2.5, yaw=math.pi / 2 + math.radians(30))
    log = afford.lying_cylinder("c", 0.2, 0.4, 1.0, 3.0, yaw=math.pi / 2)
    spec = afford.WorldSpec(robot=afford.RobotStart(1.0, 2.0, math.pi / 2), objects=[log, box])
    S = dg.scene_descriptors([afford.world_to_xml(spec)], max_shapes=3)
    assert S.shape == (1, 3 * dg.SCENE_VALUES)
    rows = S[0].reshape(3, dg.SCENE_VALUES)
    near, far, pad = rows  # nearest first: the box at 0.71 m, the cylinder at 1 m
    assert near[:4].tolist() == [1, 0, 0, 0] and far[:4].tolist() == [0, 0, 1, 0]
    np.testing.assert_allclose(near[4:7], [0.3, 0.2, 0.25])
    np.testing.assert_allclose(near[7:10], [0.5, 0.5, 0.125], atol=1e-12)
    np.testing.assert_allclose(near[10:12], [math.hypot(0.5, 0.5), math.pi / 4], atol=1e-12)
    np.testing.assert_allclose(near[12:15], [0, 0, 1], atol=1e-12)  # the box stands upright
    np.testing.assert_allclose(near[15:17], [math.cos(math.radians(60)), math.sin(math.radians(60))], atol=1e-12)
    assert near[17] == pytest.approx(0.3 * 0.2 * 0.25 * afford.CONCRETE_DENSITY) and near[18] == 0
    np.testing.assert_allclose(far[7:12], [1.0, 0.0, 0.1, 1.0, 0.0], atol=1e-12)
    assert abs(far[14]) < 1e-12 and abs(far[13]) == pytest.approx(1.0)  # its axis lies across the heading
    assert pad[10] == dg.SCENE_FAR and not np.any(np.delete(pad, 10))
    # The scene is the same whichever order its objects were listed in.
    other = afford.WorldSpec(robot=spec.robot, objects=[box, log])
    assert np.array_equal(dg.scene_descriptors([afford.world_to_xml(other)], max_shapes=3), S)


def test_scene_descriptors_refuse_what_has_no_scene() -> None:
    no_robot = afford.world_to_xml(afford.WorldSpec(objects=[afford.box("b", (0.3, 0.3, 0.3), 1.0, 0.0)]))
    with pytest.raises(ValueError, match="trial 1: the world has no robot"):
        dg.scene_descriptors([afford.world_to_xml(afford.WorldSpec(robot=afford.RobotStart())), no_robot])
    two = afford.world_to_xml(afford.WorldSpec(robot=afford.RobotStart(), objects=[
        afford.box("a", (0.3, 0.3, 0.3), 1.0, 0.0), afford.box("b", (0.3, 0.3, 0.3), 2.0, 0.0)]))
    with pytest.raises(ValueError, match="trial 0: 2 shapes, more than the 1"):
        dg.scene_descriptors([two], max_shapes=1)
    with pytest.raises(ValueError, match="trial 0"):
        dg.scene_descriptors(["<world version='1'><object"])


def test_the_reference_learner_finds_what_a_linear_svm_cannot() -> None:
    # Afforded exactly when the first feature lies within 0.5 of 0: no hyperplane separates it,
    # trees do; the second feature is noise, and the reference reads only the columns given.
    from afford.learning.svm import linear_svm

    rng = np.random.default_rng(0)
    X, Xt = rng.uniform(-1, 1, (800, 2)), rng.uniform(-1, 1, (400, 2))
    y, yt = np.abs(X[:, 0]) < 0.5, np.abs(Xt[:, 0]) < 0.5
    acc = dg.reference_accuracies(X, {"b": y, "noise": y}, Xt, {"b": yt, "noise": yt},
                                  {"b": np.array([0]), "noise": np.array([1])})
    assert acc["b"] > 0.97
    assert abs(acc["noise"] - 0.5) < 0.1
    assert linear_svm(1.0).fit(X, y).score(Xt, yt) < 0.65


def test_the_diagnostics_table_has_a_column_per_curve_size_and_none_without_a_curve() -> None:
    """Every row has the header's cells: with a learning curve, one more per training size; a
    learning without one (afford learn --curve none, the shipped model's) adds none and says so."""
    from afford.learning import AffordanceModel
    from afford.report.learning import diagnostics_table

    tables = {}
    for sizes in (0, 2):
        model = AffordanceModel.load("complex")  # loaded afresh each time: its info is changed below
        for b in model.info["results"]["behaviours"].values():
            b["learning_curve"] = [{"train": 500, "test_accuracy": 0.8}, {"train": 1000, "test_accuracy": 0.85}
                                   ][:sizes] or None
        tables[sizes] = diagnostics_table(model)
        rows = [line for line in tables[sizes].splitlines() if line.startswith("|")]
        assert len(rows) == 9 and {line.count("|") for line in rows} == {8 + sizes}, rows[:3]
    assert "| 85.0% |" in tables[2] and "500 trials" in tables[2] and "learning curve" in tables[2]
    assert "trials |" not in tables[0] and "kept no curve" in tables[0]
