"""The robot's left-right symmetry as experience: a mirrored scene scans as the permuted features
and the physics answers it with each behaviour's twin's outcome; learning from mirror images keeps
a trial and its mirror image in one fold and makes twins' models mirror images of each other."""

from __future__ import annotations

import math

import numpy as np
import pytest

from afford._core import (
    FeatureKind,
    FeatureLayout,
    FeatureLocation,
    Pose,
    RobotDescription,
    RobotStart,
    ScannerConfig,
    Shortcuts,
    World,
    WorldSpec,
    extract_features,
    relieff_weights,
    table_5_1,
)
from afford.exploration.environments import EnvironmentConfig, generate
from afford.learning.search import learn_behaviours
from afford.learning.symmetry import Mirror, mirror_behaviour, mirror_spec
from afford.objects import box

NAMES = [b.name for b in table_5_1()]
LAYOUT = FeatureLayout()
KURT = RobotDescription.kurt3d()


def quiet() -> ScannerConfig:
    c = ScannerConfig()
    c.noise_sigma = 0.0
    return c


def test_twins_are_the_behaviours_with_the_wheel_speeds_swapped() -> None:
    assert [mirror_behaviour(n) for n in NAMES] == NAMES[::-1]
    with pytest.raises(KeyError, match="unknown behaviour 'spin'.*move-forward"):
        mirror_behaviour("spin")


def test_a_mirrored_scene_scans_as_the_permuted_features() -> None:
    P = Mirror.of(NAMES).permutation
    kinds = np.array([LAYOUT.locate(i).kind for i in range(len(LAYOUT))])
    ranges = np.isin(kinds, [FeatureKind.MIN_RANGE, FeatureKind.MAX_RANGE, FeatureKind.MEAN_RANGE])
    # Every range of a generated scene (ten objects, the ground) lands on its reflected grid.
    for seed in (0, 1):
        spec = generate(EnvironmentConfig.complex(), seed, KURT).world_spec()
        f = np.asarray(extract_features(World(spec, KURT).robot.scan(quiet()), LAYOUT))
        g = np.asarray(extract_features(World(mirror_spec(spec), KURT).robot.scan(quiet()), LAYOUT))
        np.testing.assert_allclose(g[ranges], f[P][ranges], atol=1e-5)
        assert np.abs(f[ranges] - g[ranges]).max() > 0.5  # the scene is not its own mirror image
    # A tall fixed box turned 35 degrees and leaning back 15 (no face's normal on a bin's edge),
    # seen above the horizon (no ground in its grids): its normals' theta lands in the reflected
    # bins, phi in the same ones.
    wall = box("wall", (0.2, 1.2, 2.0), 1.5, 0.7, 0.0)
    wall.pose, wall.fixed = Pose.from_rpy((1.5, 0.7, 1.2), 0.0, math.radians(15), math.radians(35)), True
    spec = WorldSpec(robot=RobotStart())
    spec.objects = [wall]
    f = np.asarray(extract_features(World(spec, KURT).robot.scan(quiet()), LAYOUT))
    g = np.asarray(extract_features(World(mirror_spec(spec), KURT).robot.scan(quiet()), LAYOUT))
    rows = np.array([LAYOUT.locate(i).grid_row for i in range(len(LAYOUT))])
    sky = rows < 13
    assert f[sky & (kinds == FeatureKind.THETA)].sum() > 5  # the face fills several grids
    np.testing.assert_allclose(g[sky], f[P][sky], atol=1e-6)
    assert not np.allclose(g[sky], f[sky], atol=1e-3)


def test_a_mirrored_scene_gives_each_behaviour_its_twins_outcome() -> None:
    # Free space: twins' displacements mirror each other to ODE's own asymmetry (at most 1.7 cm,
    # 0.013 rad: turn-left against turn-right).
    empty = World(WorldSpec(robot=RobotStart()), KURT)
    free = {}
    for b in table_5_1():
        free[b.name] = empty.robot.perform(b, Shortcuts())
        empty.reset()
    for n in NAMES:
        o, t = free[n], free[mirror_behaviour(n)]
        assert abs(o.longitudinal - t.longitudinal) < 0.025 and abs(o.lateral + t.lateral) < 0.025, n
        assert abs(o.heading_change + t.heading_change) < 0.02, n
    # Generated scenes: the mirrored scene's twin succeeds where the behaviour did, up to the
    # outcomes' own noise (97.5% of 280 outcomes agree; another solver seed alone: 98.9%).
    agree, total = 0, 0
    for seed in range(10):
        spec = generate(EnvironmentConfig.complex(), 100 + seed, KURT).world_spec()
        here, there = World(spec, KURT), World(mirror_spec(spec), KURT)
        for b in table_5_1():
            twin = next(t for t in table_5_1() if t.name == mirror_behaviour(b.name))
            a = here.robot.perform(b, Shortcuts.all()).success
            here.reset()
            agree += a == there.robot.perform(twin, Shortcuts.all()).success
            there.reset()
            total += 1
    assert agree / total >= 0.9


def synthetic_twins(n: int, seed: int) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Full-size features where turn-left follows a feature on the left and turn-right its
    mirror image on the right."""
    P = LAYOUT.mirror_permutation()
    rng = np.random.default_rng(seed)
    X = rng.random((n, len(LAYOUT)), dtype=np.float32)
    left = LAYOUT.index(FeatureLocation(12, 5, FeatureKind.MIN_RANGE, 0))
    y_left, y_right = X[:, left] > 0.5, X[:, P[left]] > 0.5
    return X, {"turn-left": y_left, "turn-right": y_right}


def test_twins_models_are_mirror_images_and_share_weights() -> None:
    X, ys = synthetic_twins(90, 0)
    mirror = Mirror.of(ys)
    models = learn_behaviours(X, ys, cv=3, mirror=mirror)
    left, right = models["turn-left"], models["turn-right"]
    P = mirror.permutation
    np.testing.assert_allclose(right.decision_function(X), left.decision_function(X[:, P]), rtol=1e-9, atol=1e-9)
    np.testing.assert_array_equal(right.relevant_, np.sort(P[left.relevant_]))
    assert (right.tau, right.C, right.calibration_) == (left.tau, left.C, left.calibration_)
    # The weights are the mean of each one's own ReliefF weights and its twin's mirrored.
    w = {n: np.asarray(relieff_weights(X, ys[n].astype(np.uint8), 10, -1, 0, 1)) for n in ys}
    np.testing.assert_allclose(left.feature_importances_, 0.5 * (w["turn-left"] + w["turn-right"][P]), rtol=1e-6,
                               atol=1e-9)
    np.testing.assert_allclose(right.feature_importances_, left.feature_importances_[P], rtol=1e-12)
    # Both learned the one feature that decides: the left grid's for turn-left, its mirror for turn-right.
    assert np.mean(left.predict(X) == ys["turn-left"]) > 0.95
    assert np.mean(right.predict(X) == ys["turn-right"]) > 0.95


def test_a_trial_and_its_mirror_image_share_a_fold() -> None:
    # Scenes that are their own mirror images, with outcomes of chance: were a scene's mirror image
    # (its exact copy here) in another fold, the folds would score it about 90% (measured 92%).
    mirror = Mirror.of(["move-forward"])
    rng = np.random.default_rng(0)
    X = rng.random((120, len(LAYOUT)), dtype=np.float32)
    X = 0.5 * (X + X[:, mirror.permutation])
    y = rng.random(120) < 0.5
    m = learn_behaviours(X, {"move-forward": y}, cv=5, mirror=mirror, Cs=(0.01, 0.1, 1.0))["move-forward"]
    assert max(c["cv_accuracy"] for c in m.cv_curve_) < 0.7


def test_mirroring_refuses_what_is_not_symmetric() -> None:
    lopsided = ScannerConfig()
    lopsided.alpha_max = 0.9 * math.pi
    with pytest.raises(ValueError, match="symmetric about straight ahead.*0..2.82743 rad"):
        Mirror.of(NAMES, scanner=lopsided)
    with pytest.raises(ValueError, match="turn-right missing \\(twins of turn-left\\)"):
        Mirror.of(["turn-left", "move-forward"])
    X, ys = synthetic_twins(40, 1)
    with pytest.raises(ValueError, match="needs each behaviour's twin: no outcomes for turn-right"):
        learn_behaviours(X, {"turn-left": ys["turn-left"]}, cv=3, mirror=Mirror.of(ys))
    with pytest.raises(ValueError, match="trials of 35100 features.*\\(40, 100\\)"):
        learn_behaviours(X[:, :100], ys, cv=3, mirror=Mirror.of(ys))


def test_the_learning_table_sets_beside_the_model_only_the_same_split_learned_from_the_trials_alone() -> None:
    from afford.learning import AffordanceModel
    from afford.report.learning import learning_table

    model = AffordanceModel.load("complex")
    r = model.info["results"]
    alone = {"mirror": False, "train": r["train"], "test": r["test"], "command": "afford learn --no-mirror",
             "behaviours": {n: {"test_accuracy": 0.5} for n in r["behaviours"]}}
    table = learning_table(model, alone)
    # Nine columns, and with a kernel model a tenth: its linear SVMs of the same run beside it.
    kernel = all("linear" in b for b in r["behaviours"].values())
    assert table.splitlines()[0].count("|") == 10 + kernel and "| 50.0% |" in table and "mean 50.0%" in table
    for wrong in ({"mirror": True}, {"train": r["train"] + 1}):
        with pytest.raises(ValueError, match="same split without mirror images"):
            learning_table(model, {**alone, **wrong})
