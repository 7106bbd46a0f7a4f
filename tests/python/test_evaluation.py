"""Acting in rooms never seen: blocking contacts decided by physics, World state restored bit for
bit, the oracle equal to the physics on recorded trials, the patrol's reversals, the
expected-progress rule, and the evaluation's figures against the runs they pool."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from afford import STAYED_PUT, box, sphere
from afford._core import Behaviour, RobotStart, World, WorldSpec, behaviour_named, parse_world_xml
from afford.execution import Decision, ExpectedProgress, Navigator, ObstacleAvoidance, OraclePolicy, Patrol, Preferences
from afford.execution.evaluation import POLICIES, RoomRun, evaluate, pooled, random_seeds
from afford.execution.policies import expected_value, progress_gain, random_turn_gain
from afford.execution.rooms import walls
from afford.exploration.trial import TrialConfig, run_trial
from afford.objects import wall
from afford.report.evaluation import evaluation_table

ROOT = Path(__file__).resolve().parents[2]

FORWARD = behaviour_named("move-forward")


def world_with(*objects: object) -> World:
    return World(WorldSpec(robot=RobotStart(), objects=list(objects)))


def made_step(i: int, chosen: str | None, done: str, stayed: list[str], success: bool = True) -> object:
    """A navigator Step without physics: step ``i`` chose ``chosen``, performed ``done`` and touched
    ``stayed``, all of which stayed put."""
    from afford.execution.navigator import Step

    return Step(i, Decision(chosen), done, success, np.zeros((2, 3)), list(stayed), {}, {}, stayed=list(stayed))


# ---------------------------------------------------------------- blocking contact: physics alone


def test_a_pushed_sphere_is_no_blocking_contact_and_a_fixed_box_is() -> None:
    """The same behaviour against a 20 cm sphere (rolls ahead) and a fixed box of the same place:
    only the box, which stays put, is a blocking contact; what decides is how far it moved."""
    pushed = world_with(sphere("ball", 0.2, 0.6, 0.0)).robot.perform(FORWARD)
    assert pushed.touched == ["ball"] and pushed.touched_moved[0] > 0.3
    assert not pushed.blocking_contact and pushed.success
    fixed = box("crate", (0.3, 0.3, 0.3), 0.6, 0.0)
    fixed.fixed = True
    held = world_with(fixed).robot.perform(FORWARD)
    assert held.touched == ["crate"] and held.touched_moved == [0.0]
    assert held.blocking_contact and not held.success
    # A concrete box that is not fixed stays put too (the robot cannot move 27 kg): physics says so.
    heavy = world_with(box("block", (0.3, 0.3, 0.3), 0.6, 0.0)).robot.perform(FORWARD)
    assert heavy.touched == ["block"] and heavy.touched_moved[0] < STAYED_PUT and heavy.blocking_contact
    clear = world_with(box("far", (0.3, 0.3, 0.3), 3.0, 0.0)).robot.perform(FORWARD)
    assert clear.touched == [] and not clear.blocking_contact


def test_navigation_counts_contacts_with_what_stayed_put_and_walls_apart() -> None:
    """A navigator's step records the touched objects that stayed put, and the fixed ones."""
    ahead = wall("wall-east", (0.1, 2.0, 0.5), 0.6, 0.0)
    world = world_with(ahead, sphere("ball", 0.2, 0.3, 1.5))

    class Forward:
        name = "forward"

        def choose(self, robot: object, ranked: object, seed: int, heading: float | None = None) -> Decision:
            return Decision("move-forward")

        def learn(self, behaviour: str, succeeded: bool, clean: bool | None = None) -> bool:
            return False

    nav = Navigator(world, Forward(), seed=0, back_off_m=0.0)
    step = nav.step()
    assert step.touched == ["wall-east"] and step.stayed == ["wall-east"] and step.fixed_touched == ["wall-east"]
    m = nav.run.metrics()
    assert m["blocking_contacts"] == 1 and m["wall_contacts"] == 1
    assert m["blocking_contacts_per_10m"] == pytest.approx(10 / m["distance_m"])


# ---------------------------------------------------------------- world state


def test_a_restored_state_steps_on_exactly_as_the_one_it_was_taken_from() -> None:
    from afford.execution.rooms import cluttered_room

    spec = cluttered_room(3)
    world = World(spec)
    world.robot.perform(FORWARD)  # objects touched and moving, the robot not at rest
    state = world.state()
    tried = np.asarray(world.robot.perform(behaviour_named("turn-left")).path)
    world.restore_state(state)
    assert world.time == state.time
    again = np.asarray(world.robot.perform(behaviour_named("turn-left")).path)
    fresh = World(spec)
    fresh.robot.perform(FORWARD)
    never_saved = np.asarray(fresh.robot.perform(behaviour_named("turn-left")).path)
    assert np.array_equal(tried, again) and np.array_equal(tried, never_saved)
    with pytest.raises(ValueError, match="another world"):
        world_with(sphere("ball", 0.2, 1.0, 0.0)).restore_state(state)
    world.insert(sphere("new", 0.2, 3.9, 2.4))
    with pytest.raises(ValueError, match="inserted or removed"):
        world.restore_state(state)


# ---------------------------------------------------------------- the oracle


@pytest.mark.parametrize("index", [0, 1, 2, 3])
def test_the_oracles_answers_are_the_physics_of_recorded_trials(index: int) -> None:
    """On an exploration trial's world, the oracle answers every behaviour's success and clean
    outcome as the trial recorded them, and leaves the world as it was."""
    config = TrialConfig()
    trial = run_trial(index, 77, config)
    world = World(parse_world_xml(trial.environment_xml, f"trial {index}"))
    oracle = OraclePolicy(world)
    before = world.robot.pose()
    for k, b in enumerate(config.tried()):
        assert oracle.outcome(b) == (bool(trial.success[k]), not bool(trial.blocking_contact[k])), b.name
    after = world.robot.pose()
    assert np.array_equal(before.position, after.position) and np.array_equal(before.orientation, after.orientation)


# ---------------------------------------------------------------- the patrol


def test_the_patrol_reverses_at_the_walls() -> None:
    """In an empty 8 m room the heading is +x until the robot passes x = 2.8 m, then -x until it
    passes -2.8 m; the navigator turns around at each reversal and the run keeps traversing."""
    patrol = Patrol.of_room(8.0, 1.2)
    assert (patrol.x_min, patrol.x_max) == (-2.8, 2.8)
    start = RobotStart()
    start.x = -3.4
    world = World(WorldSpec(robot=start, objects=walls(8.0, 5.0)))
    nav = Navigator(world, ObstacleAvoidance(), patrol, seed=0, back_off_m=0.0, turn_around=True)
    run = nav.navigate(40)
    assert patrol.reversals >= 3
    for before, step in zip(run.steps, run.steps[1:], strict=False):
        x = before.path[-1, 0]
        if before.heading == 0.0 and x >= 2.8:
            assert step.heading == math.pi and step.turn_around
        elif before.heading == math.pi and x <= -2.8:
            assert step.heading == 0.0 and step.turn_around
        else:
            assert step.heading == before.heading
    m = run.metrics()
    assert m["turn_arounds"] == patrol.reversals
    # Along the heading, step by step: a run back counts as progress too.
    assert m["along_m"] > 10.0 and m["progress_m"] < 6.0
    with pytest.raises(ValueError, match="x_min < x_max"):
        Patrol(1.0, 1.0)


# ---------------------------------------------------------------- the expected-progress rule


class Scripted(ExpectedProgress):
    """The rule with chances given per behaviour; counts its probes."""

    def __init__(self, chances: dict[str, tuple[float, float]], preferences: Preferences | None = None) -> None:
        self.chances, self.preferences, self.asked = chances, preferences or Preferences(), []

    def probe(self, robot: object, behaviour: object, seed: int) -> tuple[float, float]:
        self.asked.append(behaviour.name)  # type: ignore[attr-defined]
        return self.chances.get(behaviour.name, (0.0, 1.0))  # type: ignore[attr-defined]


def test_the_rule_values_progress_by_its_chances_and_stops_asking_when_nothing_can_beat_it() -> None:
    world = world_with()
    robot, ranked = world.robot, [behaviour_named(n) for n in ("move-forward", "turn-smooth-left", "turn-left",
                                                               "turn-sharp-left")]
    pref = Preferences()
    gains = {b.name: progress_gain(robot, b, 0.0, pref.reach) for b in ranked}
    # Facing the heading: move-forward gains its free-space travel, the turns less, in that order.
    assert gains["move-forward"] == pytest.approx(robot.free_space_outcome(FORWARD).longitudinal, abs=0.02)
    assert gains["move-forward"] > gains["turn-smooth-left"] > gains["turn-left"] > gains["turn-sharp-left"]
    sure = Scripted({"move-forward": (1.0, 1.0)})
    assert sure.choose_by_value(robot, ranked, 0, 0.0, Decision(None)).behaviour == "move-forward"
    assert sure.asked == ["move-forward"]  # its value is its gain: nothing else can beat it
    # Blocked ahead and a brush likely on the smooth turn: the turn-left, asked third, is chosen.
    risky = Scripted({"move-forward": (0.1, 1.0), "turn-smooth-left": (0.9, 0.2), "turn-left": (0.95, 0.95)})
    d = risky.choose_by_value(robot, ranked, 0, 0.0, Decision(None))
    assert d.behaviour == "turn-left"
    assert d.values["turn-left"] == pytest.approx(expected_value(gains["turn-left"], 0.95, 0.95, pref))
    assert d.values["turn-smooth-left"] < d.values["turn-left"]
    # Nothing worth more than a random turn: nothing is chosen (the navigator turns at random).
    assert Scripted({}).choose_by_value(robot, ranked, 0, 0.0, Decision(None)).behaviour is None
    # A random turn from facing the heading loses reach * (1 - E[cos]) of alignment, E[cos] over 60-180 degrees.
    mean_cos = (math.sin(math.pi) - math.sin(math.pi / 3)) / (2 * math.pi / 3)
    assert random_turn_gain(robot, 0.0, 0.8) == pytest.approx(0.8 * (mean_cos - 1))
    assert random_turn_gain(robot, math.pi, 0.8) == pytest.approx(-0.8 * (mean_cos - 1))
    with pytest.raises(ValueError, match="min_success"):
        Preferences(min_success=1.0)


def test_a_random_turns_cost_lets_a_clean_step_away_beat_it_but_never_a_sure_failure() -> None:
    """Facing 120 degrees off the heading a random turn's gain is positive (it turns back on
    average), so without a turn cost a sure, clean move-forward (gain -0.4 m) loses to it; with a
    cost of 0.5 m (the default) the step wins. A sure failure (-failure_cost) never beats a random turn, whatever
    the cost."""
    world = world_with()
    robot, forward = world.robot, [behaviour_named("move-forward")]
    away = 2 * math.pi / 3
    gain = progress_gain(robot, forward[0], away, 0.8)
    assert gain == pytest.approx(-0.5 * robot.free_space_outcome(FORWARD).longitudinal, abs=0.02)
    assert random_turn_gain(robot, away, 0.8) > 0
    clean = {"move-forward": (1.0, 1.0)}
    assert Scripted(clean, Preferences(turn_cost=0.0)).choose_by_value(
        robot, forward, 0, away, Decision(None)).behaviour is None
    assert Scripted(clean, Preferences(turn_cost=0.3)).choose_by_value(
        robot, forward, 0, away, Decision(None)).behaviour is None  # -0.4 m does not beat -0.3 m
    assert Preferences().turn_cost == 0.5 and Scripted(clean).choose_by_value(
        robot, forward, 0, away, Decision(None)).behaviour == "move-forward"
    # Facing the heading, a brush that is sure (P(clean) = 0) is worth -failure_cost: never chosen.
    for cost in (0.0, 0.9, 1.5, 10.0):
        d = Scripted({"move-forward": (1.0, 0.0)}, Preferences(turn_cost=cost)).choose_by_value(
            robot, forward, 0, 0.0, Decision(None))
        assert d.behaviour is None and d.values["move-forward"] == pytest.approx(-2.0)
    for bad in (-0.1, math.nan, math.inf):
        with pytest.raises(ValueError, match="turn_cost must be finite metres >= 0"):
            Preferences(turn_cost=bad)


def test_results_made_before_the_turn_cost_ran_without_one() -> None:
    """An evaluation's results without a recorded turn cost are the rule's of cost 0: reusable by an
    evaluation at cost 0, refused by one at another cost (the oracle's runs carry the rule)."""
    import afford
    from afford.execution.evaluation import ROOM, _reusable
    from afford.execution.room_run import preferences_of

    old = {"reach": 0.8, "failure_cost": 2.0, "min_success": 0.5}
    assert preferences_of({"preferences": old}) == {**old, "turn_cost": 0.0}
    assert preferences_of({}) == {"turn_cost": 0.0}
    results = {"schema": "afford.evaluation", "policies": ["oracle"], "steps": 5, "preferences": old,
               "afford_version": afford.__version__, "room": dict(ROOM), "rooms": {"3": {"oracle": {}}}}
    assert _reusable(results, [3], 5, {**old, "turn_cost": 0.0}, ["learned"])["policies"] == ["oracle"]
    with pytest.raises(ValueError, match="the oracle's preferences differ"):
        _reusable(results, [3], 5, {**old, "turn_cost": 0.5}, ["learned"])


class Unsure:
    """Finds nothing worth doing, with these chances (P(success), P(clean)) per behaviour."""

    name = "unsure"

    def __init__(self, chances: dict[str, tuple[float, float]]) -> None:
        self.chances = chances

    def choose(self, robot: object, ranked: object, seed: int, heading: float | None = None) -> Decision:
        d = Decision(None)
        for n, (p, c) in self.chances.items():
            d.probabilities[n], d.clean[n] = p, c
        return d

    def learn(self, behaviour: str, succeeded: bool, clean: bool | None = None) -> bool:
        return False


def turned(step: object) -> float:
    """How far (rad, counter-clockwise positive) a step turned the robot."""
    yaw = np.unwrap(step.path[:, 2])  # type: ignore[attr-defined]
    return float(yaw[-1] - yaw[0])


def test_a_random_turn_turns_towards_what_was_perceived_most_open() -> None:
    """With turn_side="perceived" the turn on the spot goes to the side of the behaviour rated most
    likely afforded and clean (P(success) * P(clean); move-forward has no side); without chances,
    or with the sides tied, the draw decides, the same draw as turn_side="random"'s, so a policy
    without chances (the baseline) runs the same either way."""
    left_open = {"turn-left": (0.4, 0.5), "turn-sharp-right": (0.9, 0.1), "turn-right": (0.6, 0.3),
                 "move-forward": (0.95, 1.0)}  # left 0.20 against right 0.18; forward has no side
    right_open = {"turn-smooth-left": (0.3, 1.0), "turn-sharp-right": (0.5, 0.8)}  # 0.30 against 0.40
    sides = []
    for seed in range(8):
        left = Navigator(world_with(), Unsure(left_open), seed=seed, turn_side="perceived").step()
        right = Navigator(world_with(), Unsure(right_open), seed=seed, turn_side="perceived").step()
        assert left.random_turn and left.side_perceived and turned(left) > math.radians(55)
        assert right.random_turn and right.side_perceived and turned(right) < -math.radians(55)
        # The angle is the draw's whatever the side: the same magnitude both ways.
        assert abs(turned(left)) == pytest.approx(abs(turned(right)), abs=0.03)
        at_random = Navigator(world_with(), Unsure(left_open), seed=seed, turn_side="random").step()
        assert not at_random.side_perceived and abs(turned(at_random)) == pytest.approx(abs(turned(left)), abs=0.03)
        sides.append(turned(at_random) > 0)
        for chances in ({}, {"turn-left": (0.5, 1.0), "turn-right": (0.5, 1.0)}):
            a = Navigator(world_with(), Unsure(chances), seed=seed, turn_side="perceived").step()
            b = Navigator(world_with(), Unsure(chances), seed=seed, turn_side="random").step()
            assert not a.side_perceived and np.array_equal(a.path, b.path)
    assert 0 < sum(sides) < len(sides)  # at random, both sides come up
    with pytest.raises(ValueError, match="turn_side must be one of perceived, random"):
        Navigator(world_with(), Unsure({}), turn_side="left")


def test_physics_judged_turns_go_the_clean_way_and_back_off_first_where_both_sides_touch() -> None:
    """turn_side="physics" (a ceiling): a drawn turn that touches nothing that stays put is the
    random rule's own, bit for bit (judging it in a twin leaves the world driven as it was); one
    that touches a fixed post is turned the other way; with posts at both front corners, where
    either spin touches, the robot backs off 15 cm first (a step of its own) and then turns,
    touching nothing. The baseline's turns are never judged (it is the hand-written avoider)."""
    def post(name: str, y: float) -> object:
        return wall(name, (0.08, 0.08, 0.4), 0.21, y)  # fixed, beside a front corner of the body

    drawn = {}
    for seed in range(12):
        at_random = Navigator(world_with(post("a", 0.21)), Unsure({}), seed=seed, turn_deg=(85, 90)).step()
        nav = Navigator(world_with(post("a", 0.21)), Unsure({}), seed=seed, turn_deg=(85, 90), turn_side="physics")
        judged = nav.step()
        assert judged.random_turn and not judged.stayed
        drawn[seed] = turned(at_random) > 0
        if drawn[seed]:  # the draw turns left, into the post: the physics turns right
            assert at_random.stayed == ["a"] and judged.side_perceived and turned(judged) < -math.radians(80)
        else:
            assert not judged.side_perceived and np.array_equal(judged.path, at_random.path)
    assert 0 < sum(drawn.values()) < len(drawn)  # both sides were drawn
    both = (post("a", 0.21), post("b", -0.21))
    assert all(Navigator(world_with(*both), Unsure({}), seed=s, turn_deg=(85, 90)).step().stayed for s in range(2))
    for seed in range(2):
        nav = Navigator(world_with(*both), Unsure({}), seed=seed, turn_deg=(85, 90), turn_side="physics")
        back, turn = nav.step(), nav.step()
        assert back.back_off and not back.random_turn and 0.10 < back.path[0, 0] - back.path[-1, 0] < 0.18
        assert turn.random_turn and abs(turned(turn)) > math.radians(80) and not back.stayed + turn.stayed
        m = nav.run.metrics()
        assert m["back_offs"] == 1 and m["random_turns"] == 1 and m["blocking_contacts"] == 0
    world = world_with(*both)
    before = [world.robot.pose().position, world.pose("a").position]
    spin = Behaviour("spin", -0.15, 0.15, 40)  # a turn on the spot to the left: the front-right corner meets b
    assert not Navigator(world, Unsure({})).clean_in_twin(spin)
    assert np.array_equal(before[0], world.robot.pose().position)  # judged in a twin: this world is as it was
    assert np.array_equal(before[1], world.pose("a").position)


def test_the_baselines_turns_are_never_judged_by_the_physics_but_it_retraces_as_the_others() -> None:
    from afford.execution.evaluation import run_room

    a = run_room("complex", 3, "baseline", 12, turn_side="random", retrace=False)
    b = run_room("complex", 3, "baseline", 12, turn_side="physics", retrace=False)
    assert a.path == b.path and a.metrics["random_turns"] > 0 and "random_turns_hemmed_in" not in b.metrics
    c = run_room("complex", 3, "baseline", 12, turn_side="random", retrace=True)  # the navigator's move: every policy's
    assert a.metrics["retraces"] == 0 and c.metrics["retraces"] > 0 and c.metrics["random_turns"] < a.metrics[
        "random_turns"]


class Script:
    """Chooses the given behaviours, one per decision (when offered), then nothing; keeps what it was offered."""

    name = "script"

    def __init__(self, *choices: str) -> None:
        self.choices, self.offered = list(choices), []  # type: list[str], list[list[str]]

    def choose(self, robot: object, ranked: list[Behaviour], seed: int, heading: float | None = None) -> Decision:
        self.offered.append([b.name for b in ranked])
        choice = self.choices.pop(0) if self.choices else None
        return Decision(choice if choice in self.offered[-1] else None)

    def learn(self, behaviour: str, succeeded: bool, clean: bool | None = None) -> bool:
        return False


@pytest.mark.parametrize("name", ["move-forward", "turn-sharp-left"])
def test_a_retrace_drives_the_last_clean_behaviour_back_and_decides_again_without_it(name: str) -> None:
    """retrace: nothing worth doing right after a clean behaviour, the navigator drives it back
    (its wheel speeds reversed, for its duration) and ends about where it decided (the physics: within
    6 cm and 6 degrees of a behaviour that took it 35 cm or more away); the next decision is offered the
    other six, and finding nothing, turns at random (never two retraces running), with the same draw
    as the navigator that turned at random instead, so retracing changes no other draw."""
    policy = Script(name)
    nav = Navigator(world_with(), policy, seed=2, retrace=True)
    go, back, turn = nav.step(), nav.step(), nav.step()
    assert go.behaviour == name and go.success and not go.stayed
    assert float(np.hypot(*(go.path[-1, :2] - go.path[0, :2]))) > 0.35
    assert back.retrace and not back.random_turn and back.decision.behaviour is None and not back.touched
    (x0, y0, yaw0), (x1, y1, yaw1) = go.path[0], back.path[-1]
    assert math.hypot(x1 - x0, y1 - y0) < 0.06 and abs(math.remainder(yaw1 - yaw0, math.tau)) < math.radians(6)
    assert name in policy.offered[1] and len(policy.offered[1]) == 7
    assert name not in policy.offered[2] and len(policy.offered[2]) == 6
    assert turn.random_turn
    plain = Navigator(world_with(), Script(name), seed=2)
    steps = [plain.step() for _ in range(3)]
    assert steps[1].random_turn and steps[2].random_turn
    assert turned(turn) == pytest.approx(turned(steps[2]), abs=0.03)
    m = nav.run.metrics()
    assert m["retraces"] == 1 and m["random_turns"] == 1 and plain.run.metrics()["retraces"] == 0


def test_no_retrace_after_a_stall_or_a_contact_with_what_stayed_put() -> None:
    """A behaviour that failed, or that touched something that stayed put, is not driven back: the
    way it came is not known clean. After a stall into a fixed wall (no back-off), a random turn."""
    ahead = wall("wall-east", (0.1, 2.0, 0.5), 0.6, 0.0)
    nav = Navigator(world_with(ahead), Script("move-forward"), seed=1, retrace=True, back_off_m=0.0)
    stall, after = nav.step(), nav.step()
    assert stall.stalled and after.random_turn and nav.run.metrics()["retraces"] == 0

    def step(success: bool, stayed: list[str]) -> object:
        return made_step(0, "move-forward", "move-forward", stayed, success)

    clean = nav._retrace_of(step(True, []))
    assert clean is not None and (clean.v_left, clean.v_right, clean.steps) == (-FORWARD.v_left, -FORWARD.v_right,
                                                                                FORWARD.steps)
    assert nav._retrace_of(step(True, ["wall-east"])) is None and nav._retrace_of(step(False, [])) is None
    assert nav._retrace_of(None) is None


def test_a_turn_the_physics_judged_clean_in_its_twin_is_clean_in_the_world_driven() -> None:
    """The twin answers for the world driven: among 40 objects, every random turn (and every
    back-off before one) the physics judged clean touched nothing that stayed put when performed;
    the turns that touched are the hemmed-in ones (no clean way), which the run counts."""
    from afford.execution.evaluation import PATROL_MARGIN_M, ROOM_LENGTH_M, navigation_shortcuts
    from afford.execution.rooms import cluttered_room

    world = World(cluttered_room(4))
    nav = Navigator(world, OraclePolicy(world), Patrol.of_room(ROOM_LENGTH_M, PATROL_MARGIN_M), seed=1,
                    turn_around=True, shortcuts=navigation_shortcuts(), turn_side="physics")
    run = nav.navigate(100)
    judged = [s for s in run.steps if s.judged_clean is not None]
    # Turns, back-offs before a turn and a hemmed-in turn all come up in this room.
    assert sum(s.random_turn for s in judged) >= 10 and any(s.back_off for s in judged)
    assert any(s.judged_clean is False for s in judged)
    assert all(not s.stayed for s in judged if s.judged_clean)
    assert all(s.judged_clean is None for s in run.steps if not (s.random_turn or s.back_off))
    hemmed = sum(s.random_turn and s.judged_clean is False for s in run.steps)
    assert run.metrics()["random_turns_hemmed_in"] == hemmed
    assert all(s.judged_clean is False for s in run.steps if s.random_turn and s.stayed)


def metrics(**over: object) -> dict[str, object]:
    """A room run's metrics, what pooled reads, with ``over`` set."""
    return {"steps": 100, "distance_m": 10.0, "along_m": 5.0, "stalls": 0, "random_turns": 0, "turn_arounds": 0,
            "blocking_contacts": 0, "wall_contacts": 0, "pushed": 0, "back_offs": 0, "stuck": False, **over}


def test_the_physics_judges_the_random_turns_and_changes_nothing_the_robot_does() -> None:
    """A policy that finds nothing worth doing on open floor missed a way (the same rule given
    perfect perception drives on there); boxed in by fixed walls, no behaviour is worth doing even
    for the physics; and a judged run is the unjudged run, control step for control step and
    object for object, in a cluttered room too (the oracle tries the behaviours in a twin)."""
    from afford.execution.evaluation import JudgedPolicy, judged_turns
    from afford.execution.rooms import cluttered_room

    floor = world_with()
    judged = Navigator(floor, JudgedPolicy(Unsure({}), floor), seed=3)
    steps = [judged.step() for _ in range(3)]
    plain = Navigator(world_with(), Unsure({}), seed=3)
    plain_steps = [plain.step() for _ in range(3)]
    assert all(np.array_equal(a.path, b.path) for a, b in zip(steps, plain_steps, strict=True))
    # A policy that drives forward unless told nothing is worth doing, among 40 objects.
    class ForwardThenNothing(Unsure):
        def choose(self, robot: object, ranked: object, seed: int, heading: float | None = None) -> Decision:
            return Decision("move-forward" if seed % 2 == 0 else None)
    runs = []
    for judge in (False, True):
        room = World(cluttered_room(5))
        policy = ForwardThenNothing({})
        nav = Navigator(room, JudgedPolicy(policy, room) if judge else policy, seed=5)
        runs.append(([nav.step() for _ in range(6)], {n: room.pose(n).position for n in room.names()}))
    (a_steps, a_poses), (b_steps, b_poses) = runs
    assert all(np.array_equal(a.path, b.path) for a, b in zip(a_steps, b_steps, strict=True))
    assert all(np.array_equal(a_poses[n], b_poses[n]) for n in a_poses)
    judged_steps = sum(s.decision.judged for s in b_steps)
    assert judged_steps >= 1 and judged_steps == sum(s.random_turn for s in b_steps)
    assert not any(s.decision.judged for s in a_steps)
    assert all(s.random_turn and s.decision.judged and s.decision.physics is not None for s in steps)
    assert not any(s.decision.judged for s in plain_steps)
    assert judged_turns(steps) == {"random_turns_judged": 3, "random_turns_with_a_way": 3}
    assert judged_turns(plain_steps) == {}
    boxed = world_with(wall("north", (1.0, 0.1, 0.5), 0.0, 0.40), wall("south", (1.0, 0.1, 0.5), 0.0, -0.40),
                       wall("east", (0.1, 0.7, 0.5), 0.42, 0.0), wall("west", (0.1, 0.7, 0.5), -0.42, 0.0))
    step = Navigator(boxed, JudgedPolicy(Unsure({}), boxed), seed=3).step()
    assert step.random_turn and step.decision.judged and step.decision.physics is None
    assert judged_turns([step]) == {"random_turns_judged": 1, "random_turns_with_a_way": 0}
    # Pooled over runs that judge them, beside their steps; runs that do not judge pool none.
    runs = [RoomRun(1, "learned", {**metrics(steps=10, random_turns=3), **judged_turns(steps)}),
            RoomRun(2, "learned", {**metrics(steps=10, random_turns=1), **judged_turns([step])})]
    pool = pooled(runs)
    assert pool["random_turns_with_a_way"] == 3 and pool["random_turn_with_a_way_share"] == pytest.approx(3 / 20)
    assert "random_turns_with_a_way" not in pooled([RoomRun(1, "baseline", metrics(steps=10, random_turns=2))])


# ---------------------------------------------------------------- the evaluation


def test_an_evaluation_pools_its_rooms_and_its_table_says_what_they_did(tmp_path: object) -> None:
    results = evaluate("complex", [6], 6, tmp_path, workers=1, progress=False)  # type: ignore[arg-type]
    saved = json.loads((tmp_path / "results.json").read_text())  # type: ignore[operator]
    assert saved["seeds"] == [6] and saved["policies"] == list(POLICIES)
    assert saved["networks"] == "complex"  # the shipped model's own network perceives success by default
    assert (tmp_path / "room-6.png").stat().st_size > 10_000  # type: ignore[operator]
    for p in POLICIES:
        room = results["rooms"]["6"][p]
        pool = results["pooled"][p]
        assert pool["steps"] == room["steps"] == 6
        assert pool["along_per_step_m"] == pytest.approx(room["along_m"] / 6)
        assert pool["stall_share"] == pytest.approx(room["stalls"] / 6)
    table = evaluation_table(results)
    along = f"{results['pooled']['oracle']['along_per_step_m']:.3f}"
    assert along in table.splitlines()[2]
    # Rooms drawn at run time lie up to 2^31 apart: named one by one, no range is built.
    results["seeds"] = [6, 2**31 - 1]
    assert "rooms of seeds 6, 2147483647" in evaluation_table(results).lower()
    with pytest.raises(ValueError, match="distinct room seeds"):
        evaluate("complex", [3, 3], 5)
    with pytest.raises(ValueError, match="policies must be"):
        evaluate("complex", [3], 5, policies=["random"])
    # The learned policy alone, the model-free runs taken from this evaluation: the same figures,
    # because a run is a function of its room, seed and the code (the oracle run again agrees).
    again = evaluate("complex", [6], 6, policies=["learned", "oracle"], reuse=saved, workers=1, progress=False)
    assert again["reused"]["policies"] == ["baseline"] and again["policies"] == list(POLICIES)
    for p in POLICIES:
        assert {k: v for k, v in again["rooms"]["6"][p].items() if k != "seconds"} == {
            k: v for k, v in saved["rooms"]["6"][p].items() if k != "seconds"}, p
    assert again["pooled"] == saved["pooled"] and "taken from the evaluation of" in evaluation_table(again)
    for bad, seeds, says in [({**saved, "steps": 7}, [6], "steps differ"),
                             ({**saved, "preferences": {}}, [6], "the oracle's preferences differ"),
                             ({**saved, "turn_side": "perceived"}, [6], "the oracle's turn sides differ"),
                             ({**saved, "retrace": True}, [6], "retraces differ"),
                             (saved, [7], r"rooms \[7\] missing"), ({"schema": "x"}, [6], "schema")]:
        with pytest.raises(ValueError, match=says):
            evaluate("complex", seeds, 6, policies=["learned"], reuse=bad, workers=1, progress=False)
    # The baseline's runs are the same whatever the turn side and the preferences (its answers carry
    # no chances and it weighs nothing), so they are reused across both; a results file of before
    # turn_side was recorded turned at random.
    perceived = evaluate("complex", [6], 6, policies=["learned", "oracle"], reuse=saved, workers=1,
                         progress=False, turn_side="perceived", preferences={"failure_cost": 1.0})
    assert perceived["turn_side"] == "perceived" and perceived["rooms"]["6"]["baseline"] == \
        saved["rooms"]["6"]["baseline"] and perceived["preferences"]["failure_cost"] == 1.0
    with pytest.raises(ValueError, match="the oracle's turn sides differ"):
        evaluate("complex", [6], 6, policies=["learned"], reuse={k: v for k, v in saved.items() if k != "turn_side"},
                 workers=1, progress=False, turn_side="perceived")
    with pytest.raises(ValueError, match="turn_side must be one of"):
        evaluate("complex", [6], 6, turn_side="left")
    with pytest.raises(ValueError, match="only the runs of baseline, oracle can be reused"):
        evaluate("complex", [6], 6, policies=["baseline"], reuse=saved, workers=1, progress=False)


def test_contacts_are_counted_by_the_kind_of_step_that_made_them() -> None:
    """What a behaviour chose touched, and what the navigator's own moves (turns on the spot,
    backing off, retracing) touched, apart: every contact with what stayed put in exactly one of them."""
    from afford.execution.evaluation import contacts_by_step
    from afford.execution.navigator import NavigationRun

    step = made_step
    steps = [step(0, "move-forward", "move-forward", ["box-1", "box-2"]), step(1, None, "random-turn", ["box-2"]),
             step(2, None, "back-off", ["box-1", "box-3"]), step(3, None, "turn-around", []),
             step(4, "turn-left", "turn-left", ["box-3"]), step(5, None, "turn-around", ["box-4"]),
             step(6, None, "retrace", ["box-5"])]
    counted = contacts_by_step(steps)
    assert counted == {"blocking_contacts_in_behaviours": 3, "blocking_contacts_in_random_turns": 1,
                       "blocking_contacts_in_turn_arounds": 1, "blocking_contacts_in_back_offs": 2,
                       "blocking_contacts_in_retraces": 1}
    assert sum(counted.values()) == NavigationRun("learned", steps=steps).metrics()["blocking_contacts"]
    runs = [RoomRun(1, "learned", {**metrics(blocking_contacts=8), **counted}),
            RoomRun(2, "learned", {**metrics(blocking_contacts=1), **contacts_by_step(steps[1:2])})]
    pool = pooled(runs)
    assert pool["blocking_contacts_in_random_turns"] == 2 and pool["blocking_contacts_in_behaviours"] == 3
    assert "blocking_contacts_in_behaviours" not in pooled([runs[0], RoomRun(3, "learned", metrics())])  # not counted


def test_pooled_figures_are_ratios_of_sums() -> None:
    runs = [RoomRun(1, "learned", {"steps": 100, "distance_m": 30.0, "along_m": 20.0, "stalls": 2, "random_turns": 5,
                                   "turn_arounds": 2, "blocking_contacts": 3, "wall_contacts": 1, "pushed": 4,
                                   "back_offs": 2, "stuck": False}),
            RoomRun(2, "learned", {"steps": 300, "distance_m": 10.0, "along_m": 4.0, "stalls": 0, "random_turns": 35,
                                   "turn_arounds": 1, "blocking_contacts": 1, "wall_contacts": 0, "pushed": 0,
                                   "back_offs": 0, "stuck": True})]
    p = pooled(runs)
    assert p["along_per_step_m"] == pytest.approx(24 / 400) and p["random_turn_share"] == pytest.approx(0.1)
    assert p["blocking_contacts_per_10m"] == pytest.approx(1.0) and p["stuck"] == 1
    # Per 10 m of progress: 4 contacts over 24 m along the heading, not over the 40 m driven.
    assert p["blocking_contacts_per_10m_along"] == pytest.approx(10 * 4 / 24)
    assert "retraces" not in p and "retrace_share" not in p  # runs made before retraces were counted
    again = pooled([RoomRun(r.seed, r.policy, {**r.metrics, "retraces": n})
                    for r, n in zip(runs, (6, 14), strict=True)])
    assert again["retraces"] == 20 and again["retrace_share"] == pytest.approx(20 / 400)
    nowhere = RoomRun(1, "learned", {**runs[0].metrics, "along_m": 0.0})
    assert pooled([nowhere])["blocking_contacts_per_10m_along"] is None


def test_contacts_per_progress_are_pooled_from_the_rooms_of_results_that_did_not_pool_them() -> None:
    """Results made before contacts per 10 m along the patrol were pooled: the table pools them
    from the rooms, and counts the rooms where the learned policy's are at most the baseline's (a
    room with no progress has no figure to beat the baseline's with)."""
    from afford.report.evaluation import _rooms_at_most_baseline, pooled_ratio

    def room(contacts: int, along: float) -> dict[str, object]:
        return metrics(blocking_contacts=contacts, along_m=along, blocking_contacts_per_10m=contacts / 2)

    rooms = {"1": {"learned": room(4, 20.0), "baseline": room(2, 5.0)},   # 2.0 against 4.0 per 10 m along
             "2": {"learned": room(3, 10.0), "baseline": room(1, 10.0)},  # 3.0 against 1.0
             "3": {"learned": room(1, 0.0), "baseline": room(5, 2.0)}}    # no progress: not at most
    results = {"rooms": rooms}
    assert pooled_ratio([r["learned"] for r in rooms.values()], "blocking_contacts_per_10m_along") == \
        pytest.approx(10 * 8 / 30)
    assert _rooms_at_most_baseline(results, "learned", "blocking_contacts_per_10m_along") == (1, 3)
    assert _rooms_at_most_baseline(results, "learned") == (1, 3)  # per 10 m driven: 2.0, 1.5, 0.5 against 1, 0.5, 2.5
    assert pooled_ratio([], "blocking_contacts_per_10m_along") is None
    assert pooled_ratio([{"steps": 3}], "blocking_contacts_per_10m_along") is None


def test_the_pooled_figures_carry_their_standard_error_over_the_rooms() -> None:
    """With equal steps per room the pooled figure per step is the rooms' mean, and its standard
    error the rooms' sample deviation over sqrt(n); a ratio over unequal distances has the ratio
    estimator's (checked here against the jackknife's, which it approaches). The committed
    evaluation's table shows them."""
    from afford.report.evaluation import standard_error

    along = np.array([60.0, 90.0, 40.0, 75.0])
    rooms = [{"steps": 200, "along_m": a, "stalls": s, "distance_m": d, "blocking_contacts": c}
             for a, s, d, c in zip(along, (2, 8, 0, 5), (70.0, 95.0, 55.0, 88.0), (3, 1, 6, 2), strict=True)]
    assert standard_error(rooms, "along_per_step_m") == pytest.approx(np.std(along / 200, ddof=1) / 2)
    assert standard_error(rooms, "stall_share") == pytest.approx(np.std(np.array([2, 8, 0, 5]) / 200, ddof=1) / 2)
    d, c = np.array([70.0, 95.0, 55.0, 88.0]), np.array([3.0, 1.0, 6.0, 2.0])
    jack = np.array([10 * np.delete(c, i).sum() / np.delete(d, i).sum() for i in range(4)])
    jackknife = math.sqrt(3 / 4 * np.sum((jack - jack.mean()) ** 2))
    se = standard_error(rooms, "blocking_contacts_per_10m")
    assert se is not None and 0.6 * jackknife < se < 1.1 * jackknife, (se, jackknife)
    assert standard_error(rooms[:1], "along_per_step_m") is None  # one room: no spread to measure
    assert standard_error([{"steps": 200}, {"steps": 200}], "along_per_step_m") is None
    results = json.loads((ROOT / "docs" / "results" / "evaluation.json").read_text())
    learned = [by["learned"] for by in results["rooms"].values()]
    se = standard_error(learned, "along_per_step_m")
    assert se is not None and f"{results['pooled']['learned']['along_per_step_m']:.3f} ± {se:.3f}" in \
        evaluation_table(results)


def test_the_oracles_rooms_with_contacts_at_most_the_baselines_are_counted_per_room() -> None:
    """The goal's room count, for the oracle too: a tie counts (at most), a room without the
    oracle's run is not counted, and results without the oracle name no count."""
    results = json.loads((ROOT / "docs" / "results" / "evaluation.json").read_text())
    seeds = results["seeds"][:4]
    results["seeds"], results["rooms"] = seeds, {str(s): results["rooms"][str(s)] for s in seeds}
    for s, (oracle, base) in zip(seeds, [(1.0, 2.0), (2.0, 2.0), (3.0, 1.0), (0.0, 0.5)], strict=True):
        results["rooms"][str(s)]["oracle"]["blocking_contacts_per_10m"] = oracle
        results["rooms"][str(s)]["baseline"]["blocking_contacts_per_10m"] = base
    del results["rooms"][str(seeds[3])]["oracle"]
    assert "the oracle's contacts at most the baseline's in 2 of 3" in evaluation_table(results)
    for by in results["rooms"].values():
        by.pop("oracle", None)
    results["policies"] = ["learned", "baseline"]
    assert "the oracle's contacts" not in evaluation_table(results)


def test_rooms_drawn_at_run_time_are_none_of_the_committed_ones() -> None:
    from afford.execution.evaluation import EVALUATION_SEEDS, TUNING_SEEDS

    drawn = random_seeds(30)
    assert len(set(drawn)) == 30 and not set(drawn) & set(EVALUATION_SEEDS + TUNING_SEEDS + (0,))


@pytest.mark.parametrize("args, says", [
    (["--seeds", "x"], "--seeds must be comma-separated integers or ranges A-B"),
    (["--seeds", "0-100000000"], "--seeds names 100,000,001 seeds, at most 10,000"),  # a fuzzer's MemoryError
    (["--rooms", "0"], "--rooms must be 1 .. 20"),
    (["--seeds", "1,2", "--random", "3"], "give --seeds or --random, not both"),
    (["--steps", "0"], "--steps must be an integer 1 .. 100,000"),
    (["--reuse", "/nonexistent/results.json"], "No such file or directory"),
    (["--reuse", "/etc/hostname", "--policies", "learned"], "--reuse /etc/hostname is not UTF-8 JSON"),
    (["--policies", "learned,guess"], "policies must be some of learned, baseline, oracle"),
    (["--failure-cost", "nan"], "reach, failure_cost and turn_cost must be finite metres"),
    (["--turn-cost", "-1"], "reach, failure_cost and turn_cost must be finite metres >= 0"),
    (["--networks", "complex", "--no-networks"], "give --networks or --no-networks, not both"),
    (["--networks", "/nonexistent"], "/nonexistent: no network-"),
    # a device or a folder named as the runs to reuse: refused before reading (the CLI fuzzer's
    # finding: /dev/zero was read until memory ran out)
    (["--reuse", "/dev/zero", "--policies", "learned"], "--reuse /dev/zero is a device: expected a results file"),
    (["--reuse", "/", "--policies", "learned"], "--reuse / is a directory: expected a results file"),
])
def test_the_evaluate_command_refuses_in_one_line(args: list[str], says: str, tmp_path: object, capsys) -> None:  # type: ignore[no-untyped-def]
    from afford.cli import main

    assert main(["evaluate", "complex", "--out", str(tmp_path), "--quiet", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert says in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_the_evaluate_command_retraces_when_asked_and_records_it(tmp_path: Path) -> None:
    """afford evaluate --retrace reaches the navigator (the baseline of room 3 retraces within 12
    steps) and the results record it; without it, none does."""
    from afford.cli import main

    for flag, retraces in (["--retrace"], True), ([], False):
        out = tmp_path / f"r{retraces}.json"
        assert main(["evaluate", "complex", "--seeds", "3", "--steps", "12", "--policies", "baseline", "--out",
                     str(tmp_path / str(retraces)), "--no-pictures", "--quiet", "--json", str(out), *flag]) == 0
        results = json.loads(out.read_text())
        assert results["retrace"] is retraces
        assert (results["pooled"]["baseline"]["retraces"] > 0) is retraces


def test_the_ceiling_of_judged_turns_says_what_its_results_do() -> None:
    """The execution page's sentences on turns judged by the physics (a ceiling), held to the two
    committed evaluations with --turn-side physics beside the evaluations they reuse the baseline
    of (neither retracing): the oracle touches less than the plain oracle in
    both sets, meets the goal's room count in the rooms drawn at run time and not in the committed
    ones; the learned policy touches less in the drawn rooms, about as often (within two standard
    errors) in the committed ones, short of the count in both, its chosen behaviours still touching."""
    import math as m

    from afford.execution.evaluation import GOALS
    from afford.report.evaluation import _rooms_at_most_baseline, standard_error

    need = m.ceil(GOALS["min_rooms_with_fewer_contacts"] * 20)
    key = "blocking_contacts_per_10m"
    for plain_name, judged_name, oracle_meets in (("evaluation", "evaluation-physics-turns", False),
                                                 ("evaluation-random", "evaluation-random-physics-turns", True)):
        plain, judged = (json.loads((ROOT / "docs" / "results" / f"{n}.json").read_text())
                         for n in (plain_name, judged_name))
        assert judged["turn_side"] == "physics" and plain["turn_side"] == "random"
        assert not judged.get("retrace") and not plain.get("retrace")  # neither retraced
        assert judged["seeds"] == plain["seeds"] and judged["reused"]["policies"] == ["baseline"]
        assert judged["pooled"]["baseline"] == plain["pooled"]["baseline"]
        assert judged["pooled"]["oracle"][key] < plain["pooled"]["oracle"][key]
        rooms, n = _rooms_at_most_baseline(judged, "oracle") or (0, 0)
        assert n == 20 and (rooms >= need) == oracle_meets, (judged_name, rooms)
        learned, before = judged["pooled"]["learned"][key], plain["pooled"]["learned"][key]
        se = standard_error([by["learned"] for by in judged["rooms"].values()], key)
        assert se is not None
        assert (learned < before - 2 * se) if oracle_meets else abs(learned - before) < 2 * se, (judged_name, learned)
        assert judged["goals"]["rooms_with_contacts_at_most_baseline"] < need
        assert judged["pooled"]["learned"]["blocking_contacts_in_behaviours"] > 0
        assert judged["pooled"]["oracle"]["blocking_contacts_in_behaviours"] == 0
        # The oracle's random turns that touch are hemmed in: at least one contact per hemmed-in turn...
        oracle = judged["pooled"]["oracle"]
        assert 0 < oracle["random_turns_hemmed_in"] <= oracle["blocking_contacts_in_random_turns"]
        assert "random_turns_hemmed_in" not in judged["pooled"]["baseline"]  # ...and the baseline's are not judged


def test_the_retrace_measurement_says_what_its_results_do() -> None:
    """The execution page's account of retracing, held to the four tuning runs of rooms 2001-2030
    (each policy with retraces and without): the oracle and the baseline touch about half as often
    per step and turn at random on about a quarter as many steps or fewer, the turns that had made
    most of their contacts; the learned policy, most of whose contacts its chosen behaviours make, touches only a
    little less often per step, its chosen behaviours as often as before, turns at random on about a
    third as many steps but retraces on more steps than that saves, and goes less far per step; for
    every policy contacts per 10 m driven fall further than per 10 m along the patrol; the baseline
    retraces on about a fifth of its steps, touches less per 10 m driven than the learned policy in
    nearly every room, and more per 10 m along the patrol."""
    from afford.execution.evaluation import RETRACE

    folder = ROOT / "docs" / "results" / "evaluation-tuning"
    runs = {(p, back): json.loads((folder / f"{name}-fc2.0-ms0.5-tc0.5-2001-2030{suffix}{tail}.json").read_text())
            for p, name, suffix in (("learned", "complex-networks48k", "-offline"), ("baseline", "baseline-oracle", ""),
                                    ("oracle", "baseline-oracle", ""))
            for back, tail in ((False, ""), (True, "-retrace"))}
    assert not RETRACE  # measured, not adopted
    pool = {k: r["pooled"][k[0]] for k, r in runs.items()}
    for k, r in runs.items():
        assert r["seeds"] == list(range(2001, 2031)) and bool(r.get("retrace")) == k[1], k

    def per_step(p: str, back: bool) -> float:
        return pool[p, back]["blocking_contacts"] / pool[p, back]["steps"]

    for p in ("oracle", "baseline"):
        assert 0.4 < per_step(p, True) / per_step(p, False) < 0.6, p
        assert pool[p, True]["random_turn_share"] <= 0.3 * pool[p, False]["random_turn_share"], p
        assert pool[p, False]["blocking_contacts_in_random_turns"] > 0.5 * pool[p, False]["blocking_contacts"], p
    learned, before = pool["learned", True], pool["learned", False]
    assert 0.8 < per_step("learned", True) / per_step("learned", False) < 1.0
    behaviours = "blocking_contacts_in_behaviours"
    assert before[behaviours] > 0.5 * before["blocking_contacts"]  # most of the learned policy's, in its choices
    assert abs(learned[behaviours] - before[behaviours]) < 0.1 * before[behaviours]
    assert 0.25 < learned["random_turns"] / before["random_turns"] < 0.45
    assert learned["retraces"] > before["random_turns"] - learned["random_turns"]
    assert learned["along_per_step_m"] < before["along_per_step_m"]
    for p in POLICIES:
        driven = pool[p, True]["blocking_contacts_per_10m"] / pool[p, False]["blocking_contacts_per_10m"]
        along = pool[p, True]["blocking_contacts_per_10m_along"] / (
            10 * pool[p, False]["blocking_contacts"] / pool[p, False]["along_m"])
        assert driven < along, p
    base = pool["baseline", True]
    assert 0.15 < base["retrace_share"] < 0.3
    rooms = [by for by in runs["baseline", True]["rooms"].values()]
    learned_rooms = runs["learned", True]["rooms"]
    fewer = sum(by["baseline"]["blocking_contacts_per_10m"] < learned_rooms[s]["learned"]["blocking_contacts_per_10m"]
                for s, by in runs["baseline", True]["rooms"].items())
    assert fewer >= len(rooms) - 4
    assert base["blocking_contacts_per_10m_along"] > learned["blocking_contacts_per_10m_along"]
