"""How execution mode decides what the surroundings afford.

* :class:`AffordancePolicy` asks a learned :class:`~afford.learning.AffordanceModel`, perceiving
  only what was learned relevant to each behaviour it asks about: the scanner sweeps only that
  behaviour's band of rows, features are computed only on its grids, and only its relevant features
  reach its SVMs (thesis 5.4.1-5.4.2). By default it chooses by expected progress
  (:func:`expected_value`): the progress a behaviour brings along the motivation, times the
  calibrated chance that it is afforded and that it stays clean (touches nothing that stays put).
* :class:`OraclePolicy` is the same rule given perfect perception: it asks the physics, trying each
  behaviour in the world and undoing it (World.state / restore_state). It is the limit of what
  better perception can give the rule.
* :class:`ObstacleAvoidance` is the classic baseline: everything the scan sees above the ground is
  an obstacle, and a behaviour is free when no scanned point lies in the area the robot's body
  sweeps along that behaviour's free-space path.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import numpy.typing as npt

from afford._core import Behaviour, Robot, ScannerConfig, Shortcuts, SweptFootprint, World
from afford.learning import AffordanceModel

#: Range of the random turn's angle when nothing is worth doing (degrees; its side is random too).
RANDOM_TURN_DEG = (60.0, 180.0)


@dataclass
class Decision:
    """What a policy chose, what it asked on the way, and what its perception cost.

    ``behaviour`` is None when nothing was afforded. ``rows``, ``grids`` and ``features`` count the
    beam rows scanned, grids computed and features read; ``full_*`` what full perception of the
    same questions would have cost (one full scan, all grids, all features per question)."""

    behaviour: str | None
    answers: dict[str, bool] = field(default_factory=dict)
    probabilities: dict[str, float] = field(default_factory=dict)  # calibrated P(success), when asked
    clean: dict[str, float] = field(default_factory=dict)  # P(touching nothing that stays put), when asked
    values: dict[str, float] = field(default_factory=dict)  # expected progress (m), when the rule asks it
    judged: bool = False  # nothing was chosen and the physics was asked the same question (JudgedPolicy)
    physics: str | None = None  # what the rule chose given perfect perception, when judged (None: nothing)
    rows: int = 0
    grids: int = 0
    features: int = 0
    full_rows: int = 0
    full_grids: int = 0
    full_features: int = 0


class Policy(Protocol):
    name: str

    def choose(self, robot: Robot, ranked: Sequence[Behaviour], seed: int, heading: float | None = None) -> Decision:
        """A behaviour of ``ranked`` (the motivation's order) the surroundings afford, for the world
        heading ``heading`` (rad; None: straight on), scanner noise seeded by ``seed``; None when
        nothing is worth doing."""
        ...

    def learn(self, behaviour: str, succeeded: bool, clean: bool | None = None) -> bool:
        """What the last chosen behaviour then did (its success, and whether it touched nothing that
        stayed put); returns whether the policy learned from it."""
        ...


@dataclass(frozen=True)
class Preferences:
    """How :func:`expected_value` weighs a behaviour, in metres along the motivation's heading.

    ``reach`` is what facing the heading is worth (one move-forward's free-space travel: turning
    away costs what a step towards the heading would have gained); ``failure_cost`` what a failed
    or unclean behaviour costs (the step lost, the back-off, a brush with what does not yield);
    ``min_success`` the chance of success below which a behaviour is not considered at all;
    ``turn_cost`` what a random turn costs beyond its change of heading (the step it spends going
    nowhere, and the next decision made from a view nobody chose): a behaviour is chosen over a
    random turn when its expected value beats the turn's gain less this (0: the turn's gain alone,
    the rule as it was first measured), and never when it is a sure failure (-``failure_cost``).
    ``failure_cost``, ``min_success`` and ``turn_cost`` were chosen on the tuning rooms
    (afford.execution.evaluation.TUNING_SEEDS; the README's evaluation-tuning block shows each
    candidate's figures there), never on the evaluation's rooms.
    """

    reach: float = 0.8
    failure_cost: float = 2.0
    min_success: float = 0.5
    turn_cost: float = 0.5

    def __post_init__(self) -> None:
        if not (math.isfinite(self.reach) and self.reach >= 0 and math.isfinite(self.failure_cost)
                and self.failure_cost >= 0 and 0.0 <= self.min_success < 1.0 and math.isfinite(self.turn_cost)
                and self.turn_cost >= 0):
            raise ValueError(f"preferences: reach, failure_cost and turn_cost must be finite metres >= 0 and "
                             f"min_success in [0, 1), got {self.reach}, {self.failure_cost}, {self.turn_cost} and "
                             f"{self.min_success}")


def progress_gain(robot: Robot, behaviour: Behaviour, heading: float | None, reach: float) -> float:
    """What the behaviour's free-space run from here brings (m): its displacement along the world
    heading (None: the robot's own), plus ``reach`` times the gain in cos(heading error)."""
    free = robot.free_space_outcome(behaviour)
    yaw = robot.pose().yaw
    goal = yaw if heading is None else heading
    c, s = math.cos(yaw - goal), math.sin(yaw - goal)  # the start frame in the heading's frame
    along = c * free.longitudinal - s * free.lateral
    return along + reach * (math.cos(yaw + free.heading_change - goal) - math.cos(yaw - goal))


def random_turn_gain(robot: Robot, heading: float | None, reach: float,
                     turn_deg: tuple[float, float] = RANDOM_TURN_DEG) -> float:
    """progress_gain's expectation for a random turn on the spot (angle uniform in ``turn_deg``,
    either side): reach * cos(error) * (E[cos angle] - 1)."""
    lo, hi = (math.radians(v) for v in turn_deg)
    mean_cos = math.cos(lo) if hi - lo < 1e-12 else (math.sin(hi) - math.sin(lo)) / (hi - lo)
    error = 0.0 if heading is None else robot.pose().yaw - heading
    return reach * math.cos(error) * (mean_cos - 1.0)


def expected_value(gain: float, p_success: float, p_clean: float, preferences: Preferences) -> float:
    """Expected progress (m): the gain when the behaviour is afforded and clean, the failure cost
    otherwise (P(afforded and clean) taken as P(afforded) * P(clean))."""
    p = p_success * p_clean
    return p * gain - (1.0 - p) * preferences.failure_cost


class ExpectedProgress:
    """The expected-progress rule, whatever perceives: a policy gives ``probe`` (the chances of
    success and of staying clean of one behaviour here) and ``cost`` (what a probe perceived).

    The behaviours are asked about in order of their gain, and no further once the best expected
    value so far is at least the next gain (no chance can raise a value above its gain), so a clear
    path ahead costs one question. The best behaviour whose chance of success is at least
    ``min_success`` is chosen when its value beats a random turn's (and, facing away from the
    heading, when it is positive: a blind spin is not progress), less the preferences' turn cost;
    otherwise nothing is (the navigator then turns at random).
    """

    preferences: Preferences
    turn_deg: tuple[float, float] = RANDOM_TURN_DEG

    def probe(self, robot: Robot, behaviour: Behaviour, seed: int) -> tuple[float, float]:  # pragma: no cover
        raise NotImplementedError

    def cost(self, behaviour: str) -> tuple[int, int, int]:
        """Beam rows, grids and features one probe perceives (none for what asks the physics)."""
        return (0, 0, 0)

    def choose_by_value(self, robot: Robot, ranked: Sequence[Behaviour], seed: int, heading: float | None,
                        d: Decision, layout_size: tuple[int, int, int] | None = None) -> Decision:
        pref = self.preferences
        gains = {b.name: progress_gain(robot, b, heading, pref.reach) for b in ranked}
        # What a random turn would bring, but never counted as progress: from facing away, a
        # behaviour that turns towards the heading is worth more than spinning blind. Less the
        # turn's own cost, but never below a sure failure's value, which must not beat it.
        turn = min(0.0, random_turn_gain(robot, heading, pref.reach, self.turn_deg)) - pref.turn_cost
        best, best_value = None, max(turn, -pref.failure_cost)
        for b in sorted(ranked, key=lambda b: -gains[b.name]):  # stable: ties keep the motivation's order
            if best_value >= gains[b.name]:  # nothing further can beat what is in hand
                break
            p_success, p_clean = self.probe(robot, b, seed)
            d.probabilities[b.name], d.clean[b.name] = p_success, p_clean
            value = expected_value(gains[b.name], p_success, p_clean, pref)
            d.values[b.name] = value
            d.answers[b.name] = p_success >= pref.min_success
            rows, grids, features = self.cost(b.name)
            d.rows, d.grids, d.features = d.rows + rows, d.grids + grids, d.features + features
            if layout_size is not None:
                d.full_rows += layout_size[0]
                d.full_grids += layout_size[1]
                d.full_features += layout_size[2]
            if p_success >= pref.min_success and value > best_value:
                best, best_value = b.name, value
        d.behaviour = best
        return d


def twin_of(world: World) -> World:
    """A twin of ``world``: built from its spec and its robot's description, put in its state, so
    behaviours can be tried in it while the world driven is never touched (World.restore_state
    puts bodies back bit for bit, but not everything the simulator keeps)."""
    twin = World(world.spec(), world.robot.description)
    twin.restore_state(world.state())
    return twin


def _scanner(base: ScannerConfig | None, seed: int) -> ScannerConfig:
    """The policy's scanner config (default: Kurt3D's) with the step's noise seed."""
    cfg = copy.copy(base) if base is not None else ScannerConfig()
    cfg.seed = seed
    return cfg


#: The calibrated probability of success from which AffordancePolicy acts on a behaviour with
#: rule="gate". Chosen on navigation seeds 5-9 of the cluttered room (with the navigator backing
#: off after a stall), where it failed far fewer afforded behaviours than the SVM's sign or 0.8
#: with the same progress; afford navigate's results on seeds 0-4 are the held-out check.
MIN_PROBABILITY = 0.9


class AffordancePolicy(ExpectedProgress):
    """Perceives each behaviour's affordance with its learned relevant features only.

    With ``rule`` "expected" (the default) it chooses by expected progress (ExpectedProgress,
    ``preferences``): each behaviour it asks about is perceived once for both its learned outcomes,
    success and, where the model has one, clean (a behaviour without a clean model counts as clean,
    and the run says so). With ``rule`` "gate" it acts as before: the first behaviour in the
    motivation's order whose calibrated probability of success is at least ``min_probability``
    (default MIN_PROBABILITY; None takes the SVM's sign, as the thesis did).

    With ``online`` (the default), a behaviour it called afforded that then failed is experience:
    its model gains a correction centred on the features of the scan it acted on
    (AffordanceClassifier.update), so that scenes like it are no longer called afforded and others keep
    their answers; a behaviour that touched something that stayed put corrects its clean model the
    same way. The policy learns on its own copy of the model; the thesis's execution mode did not
    learn (its future work).
    """

    name = "affordances"

    def __init__(self, model: AffordanceModel, scanner: ScannerConfig | None = None, online: bool = True,
                 min_probability: float | None = MIN_PROBABILITY, rule: str = "expected",
                 preferences: Preferences | None = None) -> None:
        if rule not in ("expected", "gate"):
            raise ValueError(f"rule must be 'expected' or 'gate', got {rule!r}")
        if rule == "expected" and min_probability != MIN_PROBABILITY:
            raise ValueError(f"min_probability ({min_probability}) is the threshold of rule='gate'; the expected-"
                             "progress rule weighs the probabilities instead (its least chance of success is "
                             "preferences.min_success): pass rule='gate' to act from a threshold")
        if min_probability is not None:
            if not (math.isfinite(min_probability) and 0.0 < min_probability < 1.0):
                raise ValueError(f"min_probability must be in (0, 1), got {min_probability}")
        if rule == "expected" or min_probability is not None:
            missing = [n for n, m in model.behaviours.items() if m.calibration_ is None]
            if missing:
                raise ValueError(f"calibrated probabilities are needed; {', '.join(missing)} have none "
                                 "(learned before schema version 2): relearn them")
        self.rule = rule
        self.preferences = preferences if preferences is not None else Preferences()
        self.min_probability = min_probability
        # Learning replaces a behaviour model's corrections (never writes into them), so copies of
        # the behaviour models keep the caller's model as it was.
        self.model = AffordanceModel({n: copy.copy(m) for n, m in model.behaviours.items()}, model.layout,
                                     model.info, {n: copy.copy(m) for n, m in model.clean.items()}
                                     ) if online else model
        self.scanner = scanner
        self.online = online
        self.updates = 0
        self._last: tuple[str, npt.NDArray[np.float32]] | None = None  # the chosen behaviour, its features
        self._seen: dict[str, npt.NDArray[np.float32]] = {}  # this decision's features, per behaviour asked
        # What one question about each behaviour perceives: beam rows, grids, features.
        self._cost: dict[str, tuple[int, int, int]] = {}
        clean = rule == "expected"
        for name, m in model.behaviours.items():
            begin, end = model.scan_band([name], clean)
            both = clean and name in model.clean
            read = np.union1d(m.relevant_, model.clean[name].relevant_) if both else m.relevant_
            features = int(read.size)  # a feature both models read is read once
            self._cost[name] = (end - begin, len(model.relevant_grids(name, clean)), features)

    def cost(self, behaviour: str) -> tuple[int, int, int]:
        return self._cost[behaviour]

    def probe(self, robot: Robot, behaviour: Behaviour, seed: int) -> tuple[float, float]:
        """P(success) and P(clean) of the behaviour, from one scan of its band and its grids."""
        # Probabilities only: the answers of perceive_scan would be a third decision of the same row.
        seen = self.model.scan_features(robot, _scanner(self.scanner, seed), [behaviour.name], clean=True)
        self._seen[behaviour.name] = seen
        p_success = float(self.model.behaviours[behaviour.name].predict_proba(seen[None])[0, 1])
        clean = self.model.clean.get(behaviour.name)
        return p_success, 1.0 if clean is None else float(clean.predict_proba(seen[None])[0, 1])

    def choose(self, robot: Robot, ranked: Sequence[Behaviour], seed: int, heading: float | None = None) -> Decision:
        ranked = [b for b in ranked if b.name in self.model.behaviours]
        layout = self.model.layout
        full = (layout.beam_rows, layout.grid_rows * layout.grid_cols, layout.size)
        if self.rule == "expected":
            self._seen = {}
            d = self.choose_by_value(robot, ranked, seed, heading, Decision(None), full)
            self._last = (d.behaviour, self._seen[d.behaviour]) if d.behaviour is not None else None
            return d
        d = Decision(None)
        for b in ranked:
            if self.min_probability is None:  # the SVM's sign, as the thesis
                answers, seen = self.model.perceive_scan(robot, _scanner(self.scanner, seed), [b.name])
                afforded = answers[b.name]
            else:  # its probability alone decides: the sign would be a second decision of the same row
                seen = self.model.scan_features(robot, _scanner(self.scanner, seed), [b.name])
                p = float(self.model.behaviours[b.name].predict_proba(seen[None])[0, 1])
                d.probabilities[b.name] = p
                afforded = p >= self.min_probability
            d.answers[b.name] = afforded
            rows, grids, features = self._cost[b.name]
            d.rows += rows
            d.grids += grids
            d.features += features
            d.full_rows += full[0]
            d.full_grids += full[1]
            d.full_features += full[2]
            if afforded:
                d.behaviour = b.name
                self._last = (b.name, seen)
                break
        return d

    def learn(self, behaviour: str, succeeded: bool, clean: bool | None = None) -> bool:
        """A failure of the behaviour it last chose updates that behaviour's success model; a
        contact with something that stayed put, its clean model."""
        if not self.online or self._last is None or self._last[0] != behaviour:
            return False
        seen = self._last[1]
        learned = False
        if not succeeded:
            self.model.behaviours[behaviour].update(seen, afforded=False)
            learned = True
        if clean is False and behaviour in self.model.clean:
            self.model.clean[behaviour].update(seen, afforded=False)
            learned = True
        if learned:
            self.updates += 1
            self._last = None
        return learned


class OraclePolicy(ExpectedProgress):
    """The expected-progress rule given perfect perception: each behaviour it asks about is tried
    in ``world`` and undone (World.state / restore_state), and its chances are the physics' answers,
    0 or 1. The trial runs with ``shortcuts`` (default: exploration's, Shortcuts.all()), so the
    oracle answers what the learned models were taught: on an exploration trial's world it gives
    the store's outcomes."""

    name = "oracle"

    def __init__(self, world: World, preferences: Preferences | None = None,
                 shortcuts: Shortcuts | None = None) -> None:
        if not world.has_robot:
            raise ValueError("the oracle needs a world with a robot")
        self.world = world
        self.preferences = preferences if preferences is not None else Preferences()
        self.shortcuts = shortcuts if shortcuts is not None else Shortcuts.all()
        self.trials = 0  # behaviours tried and undone

    def outcome(self, behaviour: Behaviour) -> tuple[bool, bool]:
        """Whether the behaviour would succeed from here, and stay clean: tried, then undone."""
        state = self.world.state()
        try:
            o = self.world.robot.perform(behaviour, self.shortcuts)
        finally:
            self.world.restore_state(state)
        self.trials += 1
        return bool(o.success), not o.blocking_contact

    def probe(self, robot: Robot, behaviour: Behaviour, seed: int) -> tuple[float, float]:
        success, clean = self.outcome(behaviour)
        return float(success), float(clean)

    def choose(self, robot: Robot, ranked: Sequence[Behaviour], seed: int, heading: float | None = None) -> Decision:
        return self.choose_by_value(robot, ranked, seed, heading, Decision(None))

    def learn(self, behaviour: str, succeeded: bool, clean: bool | None = None) -> bool:
        """The physics needs no learning."""
        return False


OBSTACLE_REACH_M = 2.5  # m from the robot's origin: no behaviour sweeps farther
OBSTACLE_CELL_M = 0.005  # m, the cell ObstacleAvoidance merges obstacle points in
_CELLS_PER_REACH = int(math.ceil(OBSTACLE_REACH_M / OBSTACLE_CELL_M))


class ObstacleAvoidance:
    """Treats every scanned point above the ground as an obstacle.

    A behaviour is free when no point higher than ``min_height`` (m) and lower than the robot's
    height plus ``margin`` lies within ``margin`` (m) of the robot's rectangle at any pose of the
    behaviour's free-space path. Points within the robot's own rectangle now (its own parts, seen
    at the bottom of every scan) are left out."""

    name = "obstacle-avoidance"

    def __init__(self, margin: float = 0.03, min_height: float = 0.03, scanner: ScannerConfig | None = None) -> None:
        if not (math.isfinite(margin) and margin >= 0 and math.isfinite(min_height) and min_height >= 0):
            raise ValueError(f"margin and min_height must be finite metres >= 0, got {margin} and {min_height}")
        self.margin = margin
        self.min_height = min_height
        self.scanner = scanner

    def obstacles(self, robot: Robot, seed: int) -> npt.NDArray[np.float64]:
        """The scan's obstacle points as (n, 2) x, y in the robot frame (m)."""
        image = robot.scan(_scanner(self.scanner, seed))
        P = np.asarray(image.points(), dtype=np.float64).reshape(-1, 3)
        P = P[np.isfinite(P[:, 0])]
        pose = robot.pose()
        R, c = pose.rotation_matrix(), pose.position
        local = (P - c) @ R  # world -> robot frame
        length, width, height = robot.description.extent()
        keep = (local[:, 2] > self.min_height) & (local[:, 2] < height + self.margin)
        local = local[keep]
        own = (np.abs(local[:, 0]) <= length / 2 + self.margin) & (np.abs(local[:, 1]) <= width / 2 + self.margin)
        reach = np.hypot(local[:, 0], local[:, 1]) < OBSTACLE_REACH_M
        xy = local[~own & reach, :2]
        # One point per 5 mm cell (at most 3.5 mm from the points it stands for, well inside the
        # margin): a surface near the scanner returns thousands of beams per cell.
        span = 2 * _CELLS_PER_REACH + 1  # cells across the reach, per axis
        ij = np.round(xy / OBSTACLE_CELL_M).astype(np.int64) + _CELLS_PER_REACH  # 0 .. span - 1
        key = np.unique(ij[:, 0] * span + ij[:, 1])
        cells = np.stack([key // span, key % span], axis=1) - _CELLS_PER_REACH
        return np.asarray(cells * OBSTACLE_CELL_M, dtype=np.float64)

    def is_free(self, robot: Robot, behaviour: Behaviour, points: npt.NDArray[np.float64]) -> bool:
        """Whether no obstacle point lies in the area the behaviour's free-space path sweeps."""
        if points.size == 0:
            return True
        # (x, y, yaw) per control step from the origin, robot frame: at most 2.4 cm apart, so the
        # rectangles (45 cm long) overlap and the swept area has no gaps.
        path = robot.free_space_outcome(behaviour).path
        # Only points within the sweep's bounding box can lie in it: the path's box widened by the
        # footprint's half-diagonal and the margin.
        length, width = robot.description.footprint()
        reach = math.hypot(length / 2, width / 2) + self.margin
        lo, hi = path[:, :2].min(axis=0) - reach, path[:, :2].max(axis=0) + reach
        near = points[np.all((points >= lo) & (points <= hi), axis=1)]
        if near.size == 0:
            return True
        sweep = SweptFootprint.of(robot.description, path, self.margin)
        return not bool(np.any(sweep.holds(np.ascontiguousarray(near))))

    def choose(self, robot: Robot, ranked: Sequence[Behaviour], seed: int, heading: float | None = None) -> Decision:
        layout_rows = _scanner(self.scanner, seed).rows
        points = self.obstacles(robot, seed)
        d = Decision(None, rows=layout_rows, full_rows=layout_rows)
        for b in ranked:
            free = self.is_free(robot, b, points)
            d.answers[b.name] = free
            if free:
                d.behaviour = b.name
                break
        return d

    def learn(self, behaviour: str, succeeded: bool, clean: bool | None = None) -> bool:
        """Geometry does not learn."""
        return False
