"""Execution mode: the motivation's order, the baseline's geometry, the shipped model against the
physics on clear cases, the navigator's bookkeeping against the world, the cluttered room file, the
pictures and video, and `afford navigate`."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np
import pytest

import afford
from afford import RobotStart, World, WorldSpec
from afford.cli import main
from afford.execution import AffordancePolicy, Motivation, Navigator, ObstacleAvoidance
from afford.execution.rooms import cluttered_room, room_xml
from afford.learning import AffordanceModel
from afford.report.navigation import save_trajectories, save_video

FORWARD = afford.behaviour_named("move-forward")


@pytest.fixture(scope="module")
def model() -> AffordanceModel:
    return AffordanceModel.load("complex")


def alone(obj: afford.ObjectSpec | None) -> World:
    return World(WorldSpec(robot=RobotStart(), objects=[obj] if obj is not None else []))


def test_motivation_orders_behaviours_by_the_heading_they_leave() -> None:
    robot = alone(None).robot
    names = [b.name for b in Motivation.forward().rank(robot, afford.BEHAVIOURS)]
    assert names[0] == "move-forward" and set(names[-2:]) == {"turn-sharp-left", "turn-sharp-right"}
    # Facing +x, wanting +y (90 deg left): the sharp left turn (+1.76 rad) misses by 0.19 rad, the
    # left turn (+1.41) by 0.16, so turn-left comes first, then turn-sharp-left. Last is turn-right
    # (-1.41 misses by 2.98 rad), not turn-sharp-right: its -1.74 misses by 3.32, which wraps to 2.97.
    names = [b.name for b in Motivation.towards(90).rank(robot, afford.BEHAVIOURS)]
    assert names[:2] == ["turn-left", "turn-sharp-left"] and names[-2:] == ["turn-sharp-right", "turn-right"]
    with pytest.raises(ValueError, match="finite angle in degrees"):
        Motivation.towards(math.nan)


def test_the_baseline_sees_every_object_as_an_obstacle() -> None:
    oa = ObstacleAvoidance()
    free_world = alone(None)
    assert all(oa.is_free(free_world.robot, b, oa.obstacles(free_world.robot, 0)) for b in afford.BEHAVIOURS)
    for obj in (afford.sphere("s", 0.25, 0.65, 0.0), afford.box("b", (0.3, 0.3, 0.3), 0.75, 0.0)):
        world = alone(obj)
        points = oa.obstacles(world.robot, 0)
        # The object's face, not the robot's own parts: every point lies in front of the robot.
        assert len(points) > 50 and points[:, 0].min() > 0.25
        assert not oa.is_free(world.robot, FORWARD, points)
        assert oa.is_free(world.robot, afford.behaviour_named("turn-sharp-left"), points)
    # An object just beside the swept corridor leaves move-forward free; 10 cm further in does not.
    half = afford.RobotDescription.kurt3d().extent()[1] / 2
    side = alone(afford.box("b", (0.2, 0.2, 0.3), 0.7, half + 0.03 + 0.1 + 0.02))
    assert oa.is_free(side.robot, FORWARD, oa.obstacles(side.robot, 0))
    inside = alone(afford.box("b", (0.2, 0.2, 0.3), 0.7, half + 0.03 + 0.1 - 0.08))
    assert not oa.is_free(inside.robot, FORWARD, oa.obstacles(inside.robot, 0))
    with pytest.raises(ValueError, match="finite metres"):
        ObstacleAvoidance(margin=-1.0)


@pytest.mark.parametrize("obj, afforded", [
    (afford.sphere("s", 0.25, 0.65, 0.0), True),
    (afford.lying_cylinder("l", 0.25, 0.35, 0.7, 0.0), True),
    (afford.box("b", (0.3, 0.3, 0.3), 0.75, 0.0), False),
    (afford.cylinder("c", 0.35, 0.35, 0.7, 0.0), False),
])
def test_the_shipped_model_perceives_what_the_physics_does(model: AffordanceModel, obj: afford.ObjectSpec,
                                                           afforded: bool) -> None:
    world = alone(obj)
    assert model.predict_scan(world.robot, behaviours=["move-forward"])["move-forward"] is afforded
    assert world.robot.perform(FORWARD).success is afforded  # and the physics agrees


def test_with_a_sphere_ahead_the_learned_robot_pushes_it_and_the_baseline_turns(model: AffordanceModel) -> None:
    sphere = afford.sphere("s", 0.2, 0.5, 0.0)  # a 20 cm ball 50 cm ahead: p(move-forward) about 0.95
    learned = Navigator(alone(sphere), AffordancePolicy(model), Motivation.forward(), seed=1)
    step = learned.step()
    assert step.behaviour == "move-forward" and step.success and step.decision.answers == {"move-forward": True}
    assert step.moved["s"] > 0.3 and learned.run.pushed() and "s" in step.touched
    m = learned.run.metrics()
    assert m["pushed"] == 1 and m["stalls"] == 0 and m["blocking_contacts"] == 0
    # Perception of one question: move-forward's band, grids and features only.
    band = model.scan_band(["move-forward"], clean=True)  # one scan serves both its outcomes' models
    assert step.decision.rows == band[1] - band[0] < 720
    both = np.union1d(model.behaviours["move-forward"].relevant_, model.clean["move-forward"].relevant_)
    assert step.decision.features == both.size < 2 * model.behaviours["move-forward"].relevant_.size
    assert step.decision.grids == len(model.relevant_grids("move-forward", clean=True))
    assert m["scan_rows_saved"] == pytest.approx(1 - (band[1] - band[0]) / 720)

    baseline = Navigator(alone(sphere), ObstacleAvoidance(), Motivation.forward(), seed=1)
    step = baseline.step()
    assert step.behaviour != "move-forward" and step.decision.answers["move-forward"] is False
    assert "s" not in step.moved


def test_the_navigators_books_match_the_world(model: AffordanceModel) -> None:
    world = World(cluttered_room(0))
    nav = Navigator(world, AffordancePolicy(model), Motivation.towards(0), seed=0)
    run = nav.navigate(12)
    m = run.metrics()
    path = run.path()
    assert m["steps"] == 12 and path[0] == pytest.approx(np.array(run.start), abs=1e-9)
    assert m["distance_m"] == pytest.approx(float(np.sum(np.hypot(*np.diff(path[:, :2], axis=0).T))))
    end = world.robot.pose()
    assert path[-1, :2] == pytest.approx(np.asarray(end.position)[:2], abs=1e-9)
    assert m["progress_m"] == pytest.approx(float(end.position[0] - run.start[0]), abs=1e-9)
    # Stalls from the physics: each afforded step's displacement (start frame) against the criterion.
    stalls = 0
    for s in run.steps:
        if s.decision.behaviour is None:
            continue
        (x0, y0, yaw0), (x1, y1, _) = s.path[0], s.path[-1]
        lon = math.cos(yaw0) * (x1 - x0) + math.sin(yaw0) * (y1 - y0)
        lat = -math.sin(yaw0) * (x1 - x0) + math.cos(yaw0) * (y1 - y0)
        stalls += not world.robot.criterion(afford.behaviour_named(s.behaviour)).met(lon, lat)
    assert m["stalls"] == stalls
    assert m["random_turns"] == sum(1 for s in run.steps if s.behaviour == "random-turn")
    for name, p in run.steps[-1].object_poses.items():
        assert np.asarray(p.position) == pytest.approx(np.asarray(world.pose(name).position))
    # After a stall the robot backs off, then does not ask for the stalled behaviour first.
    for a, b, c in zip(run.steps, run.steps[1:], run.steps[2:], strict=False):
        if a.stalled:
            assert b.back_off and not b.decision.answers and a.behaviour not in c.decision.answers
    # A run crosses processes whole: its poses come back bit for bit.
    import pickle

    back = pickle.loads(pickle.dumps(run))
    assert back.metrics() == m
    for name, p in run.steps[-1].object_poses.items():
        q = back.steps[-1].object_poses[name]
        assert np.array_equal(q.position, p.position) and np.array_equal(q.orientation, p.orientation)
    with pytest.raises(ValueError, match="no robot"):
        Navigator(World(), ObstacleAvoidance())


def test_the_shipped_room_is_the_generators_room() -> None:
    shipped = afford.world_path("cluttered_room").read_text()
    assert shipped == room_xml(0)
    spec = afford.parse_world_xml(shipped, "cluttered_room.xml")
    labels = [o.label for o in spec.objects]
    assert labels.count("wall") == 4 and len(labels) == 44
    assert {"box", "sphere", "upright-cylinder", "lying-cylinder"} <= set(labels)


def test_pictures_and_video(model: AffordanceModel, tmp_path: Path) -> None:
    import cv2

    spec = cluttered_room(0)
    run = Navigator(World(spec), AffordancePolicy(model), seed=0).navigate(3)
    robot = afford.RobotDescription.kurt3d()
    png = save_trajectories(tmp_path / "t.png", spec.objects, [run, run], robot)
    image = cv2.imread(str(png))
    assert image is not None and image.shape[1] > 1.8 * image.shape[0]  # two panels side by side
    mp4 = save_video(tmp_path / "v.mp4", spec.objects, run, robot, every=2)
    cap = cv2.VideoCapture(str(mp4))
    frames = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    cap.release()
    assert frames == sum((len(s.path) + 1) // 2 for s in run.steps)


def test_navigate_command(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "room"
    assert main(["navigate", "complex", "--steps", "4", "--baseline", "--no-video", "--quiet", "--out", str(out),
                 "--json", str(tmp_path / "r.json")]) == 0
    r = json.loads((tmp_path / "r.json").read_text())
    for key in ("distance_m", "steps", "stalls", "pushed", "blocking_contacts"):
        assert key in r and key in r["baseline"]
    assert r["steps"] == 4 and (out / "trajectory.png").is_file() and (out / "results.json").is_file()
    printed = capsys.readouterr().out
    assert "obstacle avoidance" in printed
    # The shipped model drives with its own grid network, as the evaluation does.
    from afford.execution import model_networks
    assert r["policy"] == "networks" and r["networks"] == str(model_networks("complex"))
    assert f"perceived success through the grid networks in {r['networks']}" in printed
    # The two runs went to processes of their own: they are the runs this process makes.
    from afford.execution.runner import _Job, _navigation_run

    alone = _navigation_run(_Job("learned", "complex", "cluttered_room", 4, 0, 0.0, False,
                                 networks=r["networks"])).metrics()
    assert {k: r[k] for k in ("distance_m", "progress_m", "stalls", "random_turns", "questions")} == {
        k: v for k, v in alone.items() if k in ("distance_m", "progress_m", "stalls", "random_turns", "questions")}
    base = _navigation_run(_Job("baseline", "complex", "cluttered_room", 4, 0, 0.0, False)).metrics()
    assert r["baseline"]["distance_m"] == base["distance_m"] and r["baseline"]["random_turns"] == base["random_turns"]
    assert main(["navigate", str(tmp_path / "nothing"), "--steps", "2", "--out", str(out)]) == 2
    assert "shipped models: complex" in capsys.readouterr().err
    # Its SVMs alone with --no-networks (and always with the thesis's gate, which thresholds them).
    for extra in (["--no-networks"], ["--rule", "gate"]):
        assert main(["navigate", "complex", "--steps", "1", "--no-video", "--quiet", "--out", str(out),
                     "--json", str(tmp_path / "s.json"), *extra]) == 0
        svms = json.loads((tmp_path / "s.json").read_text())
        assert svms["policy"] == "affordances" and svms["networks"] is None, extra
    capsys.readouterr()
    for bad, says in [(["--networks", "complex", "--no-networks"], "give --networks or --no-networks, not both"),
                      (["--networks", str(tmp_path)], f"{tmp_path}: no network-"),
                      (["--networks", "complex", "--rule", "gate"], "--rule gate thresholds the SVMs'")]:
        assert main(["navigate", "complex", "--steps", "1", "--no-video", "--quiet", "--out", str(out), *bad]) == 2
        err = capsys.readouterr().err.strip()
        assert says in err and len(err.splitlines()) == 1, bad


def test_the_online_update_changes_the_answer_where_the_robot_failed_and_little_elsewhere(
        model: AffordanceModel) -> None:
    """A failed afforded behaviour is experience: the correction puts that scan a margin of 1 on
    the not-afforded side, a fresh scan of the same place (other noise) stays there, and of other
    scenes' answers it changes at most 3% (scans of the cluttered room from at least 40 poses);
    a model saved with its corrections answers the same after loading."""
    from afford._core import ScannerConfig

    cfg = ScannerConfig()
    m = model.behaviours["move-forward"]
    scenes, poses = [], []  # poses: (x, y, yaw) of the robot
    for k in range(200):  # the robot placed about the room's first metres, facing roughly along it
        spec = cluttered_room(0)
        spec.robot = RobotStart(0.5 + 0.025 * k, 0.8 * math.sin(k), 0.35 * math.cos(1.7 * k))
        try:
            world = World(spec)
        except Exception:  # a start inside an object: another place
            continue
        scenes.append(model.perceive_scan(world.robot, cfg, ["move-forward"])[1])
        poses.append((spec.robot.x, spec.robot.y, spec.robot.yaw))
    assert len(scenes) >= 40
    X, P = np.stack(scenes), np.array(poses)
    before = m.predict(X)
    failed = int(np.flatnonzero(before)[0])  # a scene called afforded: say that it failed there
    updated = copy.copy(m)
    assert updated.update(X[failed], afforded=False) == pytest.approx(-1.0)
    scene = X[failed:failed + 1]
    assert not updated.predict(scene)[0] and m.predict(scene)[0]  # the caller's model is left as it was
    # The same place scanned again (other noise) is not afforded any more either.
    spec = cluttered_room(0)
    spec.robot = RobotStart(*P[failed])
    again = ScannerConfig()
    again.seed = 7
    assert not updated.predict(model.perceive_scan(World(spec).robot, again, ["move-forward"])[1][None])[0]
    # Elsewhere in what the robot perceives (scenes whose standardised relevant features differ
    # from the failed one's by twice the correction radius or more, RMS): each decision moves by
    # at most exp(-2) of the correction's weight, so only an answer that close to the boundary can
    # change, and few do. (Open floor looks alike wherever it is: nearness is in the percept, not
    # in the room.)
    Z = (X[:, m.relevant_] - m.mean_) / m.scale_
    rms = np.sqrt(np.mean((Z - Z[failed]) ** 2, axis=1))
    elsewhere = rms >= 2 * updated.correction_radius
    assert elsewhere.sum() >= 30
    assert updated.correction_weights_ is not None
    shift = np.abs(updated.decision_function(X[elsewhere]) - m.decision_function(X[elsewhere]))
    assert np.all(shift <= np.exp(-2) * abs(updated.correction_weights_[0]) + 1e-12)
    changed = updated.predict(X[elsewhere]) != before[elsewhere]
    bound = np.exp(-2) * abs(updated.correction_weights_[0])
    if changed.any():  # (none may change: then there is no decision to bound)
        assert np.all(np.abs(m.decision_function(X[elsewhere][changed])) <= bound + 1e-12)
    assert np.mean(changed) <= 0.1
    assert updated.update(X[failed], afforded=False) == pytest.approx(-1.0)  # already right: nothing added
    assert updated.corrections_ is not None and len(updated.corrections_) == 1
    # Saved with its correction, it answers the same after loading.
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        saved = AffordanceModel({"move-forward": updated}, model.layout)
        saved.save(folder)
        back = AffordanceModel.load(folder).behaviours["move-forward"]
    np.testing.assert_array_equal(back.decision_function(X), updated.decision_function(X))


def test_a_repeated_mistake_is_one_in_the_same_place() -> None:
    from afford.execution.navigator import NavigationRun, Step
    from afford.execution.policies import Decision

    def step(i: int, x: float, yaw: float, behaviour: str, success: bool) -> Step:
        path = np.array([[x, 0.0, yaw], [x + 0.01, 0.0, yaw]])
        return Step(i, Decision(behaviour), behaviour, success, path, [], {}, {})

    run = NavigationRun("affordances", steps=[
        step(0, 1.0, 0.0, "move-forward", False),
        step(1, 1.05, 0.1, "move-forward", False),   # 5 cm and 6 degrees away: the same place
        step(2, 1.05, 0.1, "turn-left", False),      # another behaviour
        step(3, 1.5, 0.0, "move-forward", False),    # 50 cm on
        step(4, 1.0, 1.0, "move-forward", False),    # facing 57 degrees away
        step(5, 1.0, 0.0, "move-forward", True),     # no mistake
    ])
    m = run.metrics()
    assert m["wrong_predictions"] == m["stalls"] == 5 and m["repeated_wrong_predictions"] == 1


def test_the_learned_policy_learns_from_its_failures_on_its_own_copy(model: AffordanceModel) -> None:
    world = World(cluttered_room(0))
    policy = AffordancePolicy(model, min_probability=None, rule="gate")  # the SVM's sign: it errs within 30 steps
    run = Navigator(world, policy, Motivation.towards(0), seed=0).navigate(30)
    m = run.metrics()
    # A chosen behaviour that failed corrects its success model; one that touched something that
    # stayed put, its clean model; a step that did either counts once.
    assert m["online_updates"] == policy.updates >= m["wrong_predictions"] > 0
    corrected = {n: len(b.corrections_) for n, b in policy.model.behaviours.items() if b.corrections_ is not None}
    assert sum(corrected.values()) == m["wrong_predictions"]
    brushed = [s for s in run.steps if s.decision.behaviour is not None and s.stayed]
    cleaned = {n: len(b.corrections_) for n, b in policy.model.clean.items() if b.corrections_ is not None}
    # (A brushed step whose clean model already said "not clean" by a margin of 1 adds nothing:
    # BehaviourModel.update corrects only what was not already right by that margin.)
    assert 0 < sum(cleaned.values()) <= len(brushed)
    assert all(s.learned == (s.decision.behaviour is not None and (s.stalled or bool(s.stayed))) for s in run.steps)
    assert all(b.corrections_ is None for b in [*model.behaviours.values(), *model.clean.values()])  # the caller's
    fixed = AffordancePolicy(model, online=False, min_probability=None, rule="gate")
    Navigator(World(cluttered_room(0)), fixed, Motivation.towards(0), seed=0).navigate(5)
    assert fixed.updates == 0 and fixed.model is model


def test_the_policy_acts_only_from_its_calibrated_probability(model: AffordanceModel) -> None:
    world = alone(afford.sphere("s", 0.25, 0.65, 0.0))
    p = AffordancePolicy(model, rule="gate").choose(world.robot, [FORWARD], seed=1).probabilities["move-forward"]
    assert 0.0 < p < 1.0
    above = AffordancePolicy(model, min_probability=min(p + 1e-6, 0.999999), rule="gate").choose(world.robot,
                                                                                                  [FORWARD], seed=1)
    below = AffordancePolicy(model, min_probability=max(p - 1e-6, 1e-6), rule="gate").choose(world.robot, [FORWARD],
                                                                                             seed=1)
    assert above.behaviour is None and below.behaviour == "move-forward"
    assert above.answers == {"move-forward": False} and below.answers == {"move-forward": True}
    with pytest.raises(ValueError, match=r"min_probability must be in \(0, 1\)"):
        AffordancePolicy(model, min_probability=1.0, rule="gate")
    # A threshold is the gate's: the default rule refuses one rather than ignore it.
    with pytest.raises(ValueError, match="is the threshold of rule='gate'"):
        AffordancePolicy(model, min_probability=0.95)
    with pytest.raises(ValueError, match="rule must be 'expected' or 'gate'"):
        AffordancePolicy(model, rule="first")


def test_each_question_decides_each_model_once_from_the_features_perceive_scan_gives(model: AffordanceModel,
                                                                                       monkeypatch: pytest.MonkeyPatch
                                                                                       ) -> None:
    """A probe of the expected-progress rule asks the success and the clean model one decision each
    (a third, the sign perceive_scan adds, would be wasted on a scan's hot path), from the vector
    perceive_scan perceives, and its chances are those models' probabilities of that vector."""
    from afford.learning.classifier import AffordanceClassifier

    world = alone(afford.box("b", (0.2, 0.3, 0.2), 0.7, 0.1))
    cfg = afford.ScannerConfig()
    cfg.seed = 3
    answers, seen = model.perceive_scan(world.robot, cfg, ["move-forward"], clean=True)
    np.testing.assert_array_equal(model.scan_features(world.robot, cfg, ["move-forward"], clean=True), seen)
    calls: list[str | None] = []
    decide = AffordanceClassifier.decision_function

    def counted(self: AffordanceClassifier, X: object) -> np.ndarray:
        calls.append(self.behaviour)
        return decide(self, X)

    monkeypatch.setattr(AffordanceClassifier, "decision_function", counted)
    policy = AffordancePolicy(model, online=False)
    p_success, p_clean = policy.probe(world.robot, FORWARD, seed=3)
    assert len(calls) == 2  # the success model's and the clean model's
    calls.clear()
    assert p_success == model.behaviours["move-forward"].predict_proba(seen[None])[0, 1]
    assert p_clean == model.clean["move-forward"].predict_proba(seen[None])[0, 1]
    assert answers["move-forward"] == (model.behaviours["move-forward"].decision_function(seen[None])[0] > 0)
    calls.clear()
    AffordancePolicy(model, rule="gate", online=False).choose(world.robot, [FORWARD], seed=3)
    assert len(calls) == 1  # the gate reads the probability alone


class _Always:
    """A policy that calls the first behaviour afforded, whatever it sees."""

    name = "always"

    def choose(self, robot, ranked, seed, heading=None):  # type: ignore[no-untyped-def]
        from afford.execution.policies import Decision

        return Decision(ranked[0].name, answers={ranked[0].name: True})

    def learn(self, behaviour: str, succeeded: bool, clean: bool | None = None) -> bool:
        return False


def test_after_a_stall_the_robot_backs_off_before_perceiving_again() -> None:
    # A fixed wall 0.45 m ahead: move-forward stalls against it.
    from afford.objects import wall as make_wall

    wall = make_wall("w", (0.1, 2.0, 0.5), 0.55, 0.0)
    nav = Navigator(alone(wall), _Always(), Motivation.forward(), seed=0, back_off_m=0.15)
    stalled = nav.step()
    assert stalled.behaviour == "move-forward" and stalled.stalled
    back = nav.step()
    assert back.back_off and not back.stalled and back.decision.behaviour is None
    x0, x1 = back.path[0, 0], back.path[-1, 0]
    assert 0.10 < x0 - x1 < 0.18  # about 15 cm straight back
    assert abs(back.path[-1, 1] - back.path[0, 1]) < 0.01
    nxt = nav.step()
    assert nxt.behaviour != "move-forward"  # the stalled behaviour is not asked for first
    m = nav.run.metrics()
    assert m["back_offs"] == 1 and m["random_turns"] == 0 and m["stalls"] == 1 + nxt.stalled
    thesis = Navigator(alone(wall), _Always(), Motivation.forward(), seed=0, back_off_m=0.0)
    thesis.step()
    assert not thesis.step().back_off
    with pytest.raises(ValueError, match=r"back_off_m must be in \[0, 1\] m"):
        Navigator(alone(wall), _Always(), back_off_m=-1.0)


def test_the_documented_defaults_are_the_code_defaults() -> None:
    """The CLI's help and the execution page of the user guide name the policy's probability
    threshold and the back-off distance; both are the constants the code uses."""
    from afford.cli import build_parser
    from afford.execution.navigator import BACK_OFF_M
    from afford.execution.policies import MIN_PROBABILITY

    helps = {a.dest: a.help for a in build_parser()._subparsers._group_actions[0].choices["navigate"]._actions}
    assert f"default {MIN_PROBABILITY:g};" in helps["min_probability"]
    assert f"default {BACK_OFF_M:g};" in helps["back_off"]
    readme = (Path(__file__).parents[2] / "docs" / "guide" / "execution.md").read_text()
    assert f"`min_probability` ({MIN_PROBABILITY:g};" in readme
    assert f"backs straight off {BACK_OFF_M * 100:.0f} cm" in readme
    # The evaluation's patrol, the rule's reach and the stayed-put distance, as the page names them.
    from afford import STAYED_PUT
    from afford.execution.evaluation import EVALUATION_SEEDS, PATROL_MARGIN_M, TUNING_SEEDS
    from afford.execution.navigator import PUSHED_M
    from afford.execution.policies import Preferences

    text = " ".join(readme.split())  # line breaks as spaces
    assert f"passes {PATROL_MARGIN_M:g} m before the far wall" in text
    assert f"`reach` ({Preferences().reach:g} m, one move-forward)" in text
    assert f"`afford.STAYED_PUT`, {STAYED_PUT * 100:g} cm" in text
    assert f"seeds {EVALUATION_SEEDS[0]}–{EVALUATION_SEEDS[-1]}" in text
    assert f"seeds {TUNING_SEEDS[0]}–{TUNING_SEEDS[-1]}, 100 steps each" in text
    assert f"objects pushed more than {PUSHED_M * 100:g} cm out of the way" in text
    # The evaluation's random-turn side: the library's default is the CLI's, and the page names the switch back.
    from afford.execution.evaluation import TURN_SIDE

    evaluate = {a.dest: a for a in build_parser()._subparsers._group_actions[0].choices["evaluate"]._actions}
    assert evaluate["turn_side"].default == TURN_SIDE == "random"
    assert "`afford evaluate --turn-side perceived`" in text


def test_navigate_over_seeds_checks_the_goals_on_each(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    from afford.execution.navigator import MAX_STALL_SHARE
    from afford.report.navigation import seeds_table

    out = tmp_path / "nav"
    assert main(["navigate", "complex", "--steps", "3", "--seeds", "0,1", "--no-video", "--quiet", "--out", str(out),
                 "--json", str(tmp_path / "n.json")]) == 0
    r = json.loads((tmp_path / "n.json").read_text())
    assert r == json.loads((out / "results.json").read_text()) and r["seeds"] == [0, 1]
    for seed in ("0", "1"):
        one = json.loads((out / f"seed-{seed}" / "results.json").read_text())
        run = r["runs"][seed]
        assert run["progress_m"] == one["progress_m"] and run["baseline_progress_m"] == one["baseline"]["progress_m"]
        assert run["stall_share"] == one["stalls"] / one["steps"] and one["seed"] == int(seed)
    g = r["goals"]
    assert g["beats_baseline_every_seed"] == all(x["progress_m"] > x["baseline_progress_m"] for x in r["runs"].values())
    assert g["stall_share_met"] == all(x["stall_share"] <= MAX_STALL_SHARE for x in r["runs"].values())
    assert capsys.readouterr().out.startswith(seeds_table(r))
    assert main(["navigate", "complex", "--seeds", "0,x", "--out", str(out)]) == 2


def test_only_the_last_decision_if_it_stalled_is_not_asked_for_first() -> None:
    """After a stall the stalled behaviour is not asked for first at the next decision (a back-off
    between them is no decision); a stall longer ago does not count."""
    from afford.execution.navigator import Step
    from afford.execution.policies import Decision

    def step(behaviour: str, success: bool, decided: bool = True) -> Step:
        return Step(0, Decision(behaviour if decided else None), behaviour, success, np.zeros((2, 3)), [], {}, {})

    for history, first in [([step("move-forward", False)], False),
                           ([step("move-forward", False), step("back-off", True, decided=False)], False),
                           ([step("move-forward", False), step("turn-left", True)], True),
                           ([], True)]:
        nav = Navigator(alone(None), _Always(), Motivation.forward(), seed=0, back_off_m=0.0)
        nav.run.steps = list(history)
        chosen = nav.step()
        assert (chosen.behaviour == "move-forward") == first, [s.behaviour for s in history]


def test_a_stall_and_its_back_off_are_one_encounter_and_a_second_approach_another() -> None:
    """The physics says what is still in contact as a behaviour ends (Outcome.touching_at_end): a
    stall pressed against a concrete box is; the back-off from it touches the box in its first
    instant but ends clear of it. The per-step count sees three contacts in stall, back-off, stall;
    once per encounter there are two (the back-off goes on from the first stall's contact)."""
    from afford import Behaviour, Shortcuts
    from afford.execution import Decision
    from afford.execution.navigator import NavigationRun, Step

    world = World(WorldSpec(robot=RobotStart(), objects=[afford.box("crate", (0.3, 0.3, 0.3), 0.55, 0.0)]))
    stop = Shortcuts()
    stop.stop_when_stalled = True
    forward, back = afford.behaviour_named("move-forward"), Behaviour("back-off", -0.15, -0.15, 13)
    outcomes = [world.robot.perform(b, stop) for b in (forward, back, forward)]
    stalled, backed, again = outcomes
    assert stalled.touched == ["crate"] and stalled.touching_at_end == ["crate"] and not stalled.success
    assert backed.touched == ["crate"] and backed.touching_at_end == [] and backed.longitudinal < -0.14
    assert again.touching_at_end == ["crate"]
    free = World(WorldSpec(robot=RobotStart())).robot.perform(forward)
    assert free.touched == [] and free.touching_at_end == []

    steps = [Step(i, Decision(b.name), b.name, o.success, np.zeros((2, 3)), list(o.touched), {}, {},
                  stayed=[n for n, m in zip(o.touched, o.touched_moved, strict=True) if m < afford.STAYED_PUT],
                  touching_at_end=list(o.touching_at_end))
             for i, (b, o) in enumerate(zip((forward, back, forward), outcomes, strict=True))]
    run = NavigationRun("affordances", steps=steps)
    assert sum(len(s.stayed) for s in steps) == 3
    assert run.blocking_encounters() == 2
    m = run.metrics()
    assert m["blocking_contacts"] == 3 and m["blocking_encounters"] == 2
