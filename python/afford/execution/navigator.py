"""Execution mode (thesis 5.4, Figure 5.12; 6.5, Figure 6.13): ask the policy which behaviour the
surroundings afford, in the motivation's order; perform it; stop and perceive again; turn on the
spot by a random angle when nothing is worth doing.

Every step is recorded: the robot's path, the heading it was after, what was asked and answered,
what the robot touched, which touched objects stayed put and which objects moved, so the metrics
of a run come from what the physics did, not from labels. Object labels (box, sphere, ...) appear
only in the reports, never in a decision or a metric.
"""

from __future__ import annotations

import math
import random
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from afford._core import STAYED_PUT, Behaviour, Pose, Shortcuts, World, table_5_1
from afford.execution.motivation import Motivation, Patrol, wrap
from afford.execution.policies import RANDOM_TURN_DEG, Decision, Policy

#: Labels whose objects the thesis's robot should drive around (Figure 6.13), and those it may push
#: out of its way: for the reports' contacts by label only. No decision and no metric reads a label
#: (blocking contacts are touched objects that stayed put; pushed objects are those that moved).
BLOCKING_LABELS = ("box", "upright-cylinder", "wall")
PUSHABLE_LABELS = ("sphere", "lying-cylinder")
PUSHED_M = 0.05  # m an object's end position lies from its start for it to count as pushed out of the way

SPIN_SPEED = 0.15  # m/s at the wheel rims, opposite on the two sides, for the random turn on the spot
BACK_SPEED = 0.15  # m/s at the wheel rims, both sides backwards, for backing off after a stall
BACK_OFF_M = 0.15  # m backed off after a stall (see Navigator)
#: How the random turn on the spot chooses its side: "perceived", towards the behaviour rated most
#: likely afforded and clean (at random when no side is rated above the other); "random", the thesis's.
TURN_SIDES = ("perceived", "random")
#: A behaviour whose free-space heading change is smaller than this (rad) turns to neither side.
SIDE_MIN_TURN = 0.1


def check_turn_side(turn_side: str) -> str:
    """``turn_side`` if it is one of TURN_SIDES; ValueError otherwise."""
    if turn_side not in TURN_SIDES:
        raise ValueError(f"turn_side must be one of {', '.join(TURN_SIDES)}, got {turn_side!r}")
    return turn_side
#: The goals a navigation over several seeds is held to: never stuck, at most this share of its
#: steps a failed afforded behaviour, and more progress than the baseline on every seed.
MAX_STALL_SHARE = 0.10


@dataclass
class Step:
    """One decision and what followed (world frame; metres and radians)."""

    index: int
    decision: Decision
    behaviour: str                   # performed: a behaviour's name, or "random-turn"
    success: bool                    # the behaviour's success criterion (a random turn: always True)
    path: npt.NDArray[np.float64]    # (n, 3) x, y, yaw of the robot per control step
    touched: list[str]               # objects the robot touched
    moved: dict[str, float]          # objects that moved more than 1 cm in this step, by how much (m)
    object_poses: dict[str, Pose]    # every portable object's pose after the step
    learned: bool = False            # whether the policy learned from what the behaviour did
    side_perceived: bool = False     # a random turn whose side the policy's chances chose (TURN_SIDES)
    heading: float | None = None     # the motivation's world heading for this step (rad; None: straight on)
    stayed: list[str] = field(default_factory=list)  # touched objects that stayed put (< STAYED_PUT m)
    fixed_touched: list[str] = field(default_factory=list)  # touched objects fixed to the world (walls)
    touching_at_end: list[str] = field(default_factory=list)  # in contact as the step ended (Outcome's)
    # What the physics did at each control step, recorded by the core (Outcome.robot_poses and
    # object_poses): the robot frame's pose, and each object that moved in the step, as (n, 7)
    # rows of x, y, z, qw, qx, qy, qz from the step's start to its end.
    robot_poses: npt.NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 7)))
    object_trace: dict[str, npt.NDArray[np.float64]] = field(default_factory=dict)

    @property
    def random_turn(self) -> bool:
        return self.decision.behaviour is None and self.behaviour == "random-turn"

    @property
    def back_off(self) -> bool:
        return self.behaviour == "back-off"

    @property
    def turn_around(self) -> bool:
        """A turn on the spot towards the motivation's heading, which the robot faced away from."""
        return self.behaviour == "turn-around"

    def along(self) -> float:
        """Metres the step brought the robot along its heading (straight on: along its start yaw)."""
        (x0, y0, yaw0), (x1, y1, _) = self.path[0], self.path[-1]
        h = yaw0 if self.heading is None else self.heading
        return float((x1 - x0) * math.cos(h) + (y1 - y0) * math.sin(h))

    @property
    def stalled(self) -> bool:
        """An afforded behaviour chosen, and its success criterion not met."""
        return self.decision.behaviour is not None and not self.success


def pose_rows(poses: Sequence[Pose]) -> npt.NDArray[np.float64]:
    """Poses as (n, 7) rows of x, y, z, qw, qx, qy, qz (m; unit quaternion)."""
    return np.array([[*p.position, *p.orientation] for p in poses], dtype=np.float64).reshape(-1, 7)


@dataclass
class NavigationRun:
    """A whole run: its steps, the objects' labels and start poses, and the summary metrics."""

    policy: str
    heading: float | None = None  # the motivation's preferred world heading (rad), None = straight on
    steps: list[Step] = field(default_factory=list)
    labels: dict[str, str] = field(default_factory=dict)
    start_poses: dict[str, Pose] = field(default_factory=dict)
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def path(self) -> npt.NDArray[np.float64]:
        """The robot's whole path, (n, 3) x, y, yaw."""
        if not self.steps:
            return np.array([self.start])
        return np.concatenate([s.path for s in self.steps])

    def distance(self) -> float:
        p = self.path()
        return float(np.sum(np.hypot(np.diff(p[:, 0]), np.diff(p[:, 1]))))

    def progress(self) -> float:
        """How far the run got (m): along the preferred heading when there is one, else the straight
        distance from start to end."""
        p = self.path()
        d = p[-1, :2] - np.asarray(self.start[:2])
        if self.heading is None:
            return float(np.hypot(*d))
        return float(d[0] * math.cos(self.heading) + d[1] * math.sin(self.heading))

    def pushed(self, threshold: float = PUSHED_M) -> dict[str, float]:
        """Objects whose end position lies more than ``threshold`` (m) from their start, and how far."""
        if not self.steps:
            return {}
        end = self.steps[-1].object_poses
        out = {}
        for name, p in end.items():
            d = float(np.linalg.norm(np.asarray(p.position)[:2] - np.asarray(self.start_poses[name].position)[:2]))
            if d > threshold:
                out[name] = d
        return out

    def events(self) -> list[tuple[float, float, str]]:
        """Where (x, y, world frame) the robot turned at random ("random-turn") or a chosen
        behaviour stalled ("stall"): what the top-down pictures mark."""
        out = []
        for s in self.steps:
            x, y = (float(v) for v in s.path[0, :2])
            if s.random_turn:
                out.append((x, y, "random-turn"))
            elif s.stalled:
                out.append((x, y, "stall"))
        return out

    def along(self) -> float:
        """Metres along the motivation's heading, step by step (each step along the heading it was
        after: a patrol's runs back count as progress too)."""
        return float(sum(s.along() for s in self.steps))

    def repeated_wrong(self, radius: float = 0.15, angle: float = math.radians(20)) -> int:
        """Wrong predictions (stalls) of a behaviour that began within ``radius`` (m) and ``angle``
        (rad) of where the same behaviour had been wrongly predicted before: the same mistake in
        the same place."""
        seen: dict[str, list[npt.NDArray[np.float64]]] = {}
        repeats = 0
        for s in self.steps:
            if not s.stalled:
                continue
            start = s.path[0]
            for other in seen.get(s.behaviour, []):
                turn = abs((start[2] - other[2] + math.pi) % (2 * math.pi) - math.pi)
                if math.hypot(*(start[:2] - other[:2])) < radius and turn < angle:
                    repeats += 1
                    break
            seen.setdefault(s.behaviour, []).append(start)
        return repeats

    def stuck(self, window: int = 10, radius: float = 0.3) -> bool:
        """Whether the robot ended the run hemmed in: its last ``window`` steps all ended within
        ``radius`` (m) of where they began."""
        if len(self.steps) < window:
            return False
        ends = np.array([s.path[-1, :2] for s in self.steps[-window:]])
        origin = self.steps[-window].path[0, :2]
        return bool(np.all(np.hypot(*(ends - origin).T) < radius))

    def replay(self) -> dict[str, Any]:
        """What a viewer replays (JSON-able): per step the decision, what was asked and answered,
        and the per-control-step poses the core recorded (rows of x, y, z, qw, qx, qy, qz, rounded
        to 10 micrometres and 1e-6)."""
        def rows(a: npt.NDArray[np.float64]) -> list[list[float]]:
            return [[round(float(v), 5) for v in r[:3]] + [round(float(v), 6) for v in r[3:]] for r in a]

        return {"policy": self.policy, "start": list(self.start), "labels": dict(self.labels),
                "steps": [{"index": st.index, "behaviour": st.behaviour, "chosen": st.decision.behaviour,
                           "answers": dict(st.decision.answers), "success": st.success, "stalled": st.stalled,
                           "random_turn": st.random_turn, "back_off": st.back_off, "touched": list(st.touched),
                           "robot": rows(st.robot_poses),
                           "objects": {n: rows(a) for n, a in sorted(st.object_trace.items())}}
                          for st in self.steps]}

    def blocking_encounters(self) -> int:
        """Contacts with objects that stayed put, counted once per encounter: an object in a step's
        ``stayed`` that was not still in contact when the step before ended (the core's
        Outcome.touching_at_end). A stall pressed against a box and the back-off from it, whose
        first instant still touches the box, are one bump; driving into it again later is another."""
        count, in_contact = 0, set[str]()
        for s in self.steps:
            count += len(set(s.stayed) - in_contact)
            in_contact = set(s.touching_at_end)
        return count

    def metrics(self) -> dict[str, Any]:
        """The run's figures: distance, steps, stalls, pushes and contacts, perception spent.
        ``blocking_contacts`` counts, step by step, the touched objects that stayed put;
        ``blocking_encounters`` the same once per encounter (a contact that goes on from one step
        into the next counts once)."""
        label = self.labels.get
        contacts = Counter(label(n, "unlabelled") for s in self.steps for n in s.touched)
        pushed = self.pushed()
        d = [s.decision for s in self.steps]
        stalls = sum(s.stalled for s in self.steps)  # an afforded choice that failed: a wrong prediction

        def share(part: str, whole: str) -> float | None:
            total = sum(getattr(x, whole) for x in d)
            return None if total == 0 else 1.0 - sum(getattr(x, part) for x in d) / total

        distance, along = self.distance(), self.along()
        blocking = sum(len(s.stayed) for s in self.steps)
        encounters = self.blocking_encounters()
        return {
            "policy": self.policy,
            "distance_m": distance, "progress_m": self.progress(),
            "along_m": along,
            "along_per_step_m": along / len(self.steps) if self.steps else 0.0,
            "steps": len(self.steps),
            "stalls": stalls,
            "wrong_predictions": stalls,
            "repeated_wrong_predictions": self.repeated_wrong(),
            "online_updates": sum(s.learned for s in self.steps),
            "random_turns": sum(s.random_turn for s in self.steps),
            "random_turn_sides_perceived": sum(s.side_perceived for s in self.steps),
            "turn_arounds": sum(s.turn_around for s in self.steps),
            "back_offs": sum(s.back_off for s in self.steps),
            "afforded_choices": sum(s.decision.behaviour is not None for s in self.steps),
            # Decided by physics alone: objects that moved PUSHED_M or more, touched objects that stayed put.
            "pushed": len(pushed),
            "pushed_objects": {n: {"label": label(n, "unlabelled"), "moved_m": m} for n, m in sorted(pushed.items())},
            "blocking_contacts": blocking,
            "blocking_contacts_per_10m": 10.0 * blocking / distance if distance > 0 else 0.0,
            "blocking_encounters": encounters,
            "blocking_encounters_per_10m": 10.0 * encounters / distance if distance > 0 else 0.0,
            "wall_contacts": sum(len(s.fixed_touched) for s in self.steps),
            "contacts_by_label": dict(sorted(contacts.items())),
            "behaviours": dict(Counter(s.behaviour for s in self.steps)),
            "stuck": self.stuck(),
            "questions": sum(len(x.answers) for x in d),
            "scan_rows_saved": share("rows", "full_rows"),
            "grids_saved": share("grids", "full_grids"),
            "features_saved": share("features", "full_features"),
        }


class Navigator:
    """Drives the world's robot by a policy and a motivation.

    Why so many parameters: the world, the policy and the motivation, then the navigator's own
    settings below, each independent with a default (the thesis's navigator is the first three).

    Parameters
    ----------
    world
        A world with a robot; the navigator moves it (call ``world.reset()`` to start over).
    policy
        What decides whether a behaviour is afforded: an AffordancePolicy or the ObstacleAvoidance baseline.
    motivation
        The preferred direction (default: straight on, as in the thesis's Figure 6.13).
    seed
        Seeds the random turns and the scanner noise of every step.
    behaviours
        Those the navigator may choose from (default: Table 5.1's seven).
    turn_deg
        Range of the random turn's angle when nothing is afforded (degrees).
    turn_side
        How the random turn chooses its side (TURN_SIDES): "random" (the default, the thesis's) or
        "perceived", towards the side of the behaviour the decision rated most likely afforded and
        clean. A decision without chances (the baseline's yes/no answers, all no when nothing is
        free) leaves the side random, from the same draw, so such a policy's run is the same with either.
    retry_after_stall
        Whether a behaviour that just stalled may be chosen again at the next step. The thesis's
        navigator would (it has no memory), and can then push against the same obstacle step after
        step; by default the navigator asks for the others first, once.
    turn_around
        When the motivation's heading changes (a Patrol at an end of its room), turn on the spot
        towards the new heading before asking the policy anything: a step of its own,
        "turn-around", counted apart from random turns. Off by default (the thesis's navigator
        asks the policy whatever way it faces).
    shortcuts
        The physics shortcuts of every step's behaviour (default: none, every step simulated).
        Only those that leave the world where the behaviour took it may be given: sleep_objects
        and stop_when_stalled.
    back_off_m
        After a stalled behaviour, back straight off this far (m, in free space) before perceiving
        again: a robot pressed against an object sees a scene unlike any it learned from (every
        exploration trial starts touching nothing), and a turn against a box fails. 0: the
        thesis's navigator, which perceives from where it stalled. Backing off is a step of its own.
    """

    def __init__(self, world: World, policy: Policy, motivation: Motivation | Patrol | None = None, seed: int = 0,
                 behaviours: Sequence[Behaviour] | None = None, turn_deg: tuple[float, float] = RANDOM_TURN_DEG,
                 retry_after_stall: bool = False, back_off_m: float = BACK_OFF_M,
                 turn_around: bool = False, shortcuts: Shortcuts | None = None, turn_side: str = "random") -> None:
        if not world.has_robot:
            raise ValueError("the world has no robot: add <robot> to its XML or a RobotStart to its spec")
        lo, hi = turn_deg
        if not (0 < lo <= hi <= 360):
            raise ValueError(f"turn_deg must satisfy 0 < lo <= hi <= 360 degrees, got {turn_deg}")
        self.world = world
        self.policy = policy
        self.motivation = motivation if motivation is not None else Motivation.forward()
        self.behaviours = list(behaviours) if behaviours is not None else list(table_5_1())
        self.turn_deg = turn_deg
        self.turn_side = check_turn_side(turn_side)
        self.retry_after_stall = retry_after_stall
        if not (math.isfinite(back_off_m) and 0.0 <= back_off_m <= 1.0):
            raise ValueError(f"back_off_m must be in [0, 1] m, got {back_off_m}")
        self.back_off_m = back_off_m
        self.turn_around = turn_around
        self.shortcuts = shortcuts if shortcuts is not None else Shortcuts()
        if self.shortcuts.skip_clear_steps or self.shortcuts.stop_when_unreachable:
            raise ValueError("a navigator's shortcuts may only sleep objects and stop stalled behaviours: skipping "
                             "clear steps leaves the robot where it was, and stopping unreachable ones cuts a step "
                             "short")
        self.seed = seed
        self.rng = random.Random(seed)
        spec = world.spec()
        portable = [o for o in spec.objects if not o.fixed]
        self.run = NavigationRun(
            policy=policy.name, heading=self.motivation.heading, labels={o.name: o.label for o in spec.objects},
            start_poses={o.name: world.pose(o.name) for o in portable})
        p = world.robot.pose()
        self.run.start = (float(p.position[0]), float(p.position[1]), p.yaw)
        self._portable = [o.name for o in portable]
        self._fixed = {o.name for o in spec.objects if o.fixed}
        self._heading = self.motivation.heading  # the heading the last decision was made for
        # The random turn on the spot: its rate from a free-space trial (rad per 80 ms control step).
        probe = Behaviour("random-turn", -SPIN_SPEED, SPIN_SPEED, 20)
        self._spin_rate = abs(world.robot.free_space_outcome(probe).heading_change) / 20

    def _turn_on_spot(self, name: str, angle: float) -> Behaviour:
        """A turn on the spot by ``angle`` (rad, counter-clockwise positive)."""
        steps = max(1, round(abs(angle) / self._spin_rate))
        v = SPIN_SPEED if angle > 0 else -SPIN_SPEED
        return Behaviour(name, -v, v, steps)

    def perceived_side(self, decision: Decision) -> int:
        """+1 (left, counter-clockwise) or -1 (right): the side of the behaviour the decision rated
        most likely afforded and clean (calibrated P(success) times P(clean), a clean chance not
        asked counting as 1), by its free-space heading change; 0 when no side's best chance
        beats the other's (no chances asked, or the same on both sides)."""
        best = {1: 0.0, -1: 0.0}
        robot = self.world.robot
        for b in self.behaviours:
            p = decision.probabilities.get(b.name)
            change = robot.free_space_outcome(b).heading_change
            if p is None or abs(change) < SIDE_MIN_TURN:
                continue
            side = 1 if change > 0 else -1
            best[side] = max(best[side], p * decision.clean.get(b.name, 1.0))
        return 0 if best[1] == best[-1] else (1 if best[1] > best[-1] else -1)

    def _random_turn(self, decision: Decision) -> tuple[Behaviour, bool]:
        """The turn on the spot when nothing is worth doing, and whether perception chose its side.
        Both draws are made whatever the side rule, so the rule changes no other draw."""
        angle = math.radians(self.rng.uniform(*self.turn_deg))
        steps = max(1, round(angle / self._spin_rate))
        side = 1 if self.rng.random() < 0.5 else -1
        perceived = self.perceived_side(decision) if self.turn_side == "perceived" else 0
        v = SPIN_SPEED * (perceived or side)
        return Behaviour("random-turn", -v, v, steps), perceived != 0

    def step(self) -> Step:
        robot = self.world.robot
        index = len(self.run.steps)
        heading = self.motivation.update(robot)
        before = {n: self.world.pose(n) for n in self._portable}
        side_perceived = False
        last = self.run.steps[-1] if self.run.steps else None
        if last is not None and last.stalled and self.back_off_m > 0:
            decision = Decision(None)
            steps = max(1, round(self.back_off_m / BACK_SPEED / self.world.physics.control_step))
            behaviour = Behaviour("back-off", -BACK_SPEED, -BACK_SPEED, steps)
        elif self.turn_around and heading is not None and self._heading is not None and heading != self._heading:
            self._heading = heading
            decision = Decision(None)
            behaviour = self._turn_on_spot("turn-around", wrap(heading - robot.pose().yaw))
        else:
            self._heading = heading
            ranked = self.motivation.rank(robot, self.behaviours)
            # The last decision's step (a back-off is none): if it stalled, its behaviour is not asked for first.
            previous = next((s for s in reversed(self.run.steps) if not (s.back_off or s.turn_around)), None)
            if not self.retry_after_stall and previous is not None and previous.stalled:
                ranked = [b for b in ranked if b.name != previous.behaviour]
            decision = self.policy.choose(robot, ranked, seed=self.seed * 1_000_003 + index, heading=heading)
            if decision.behaviour is None:
                behaviour, side_perceived = self._random_turn(decision)
            else:
                behaviour = next(b for b in self.behaviours if b.name == decision.behaviour)
        outcome = robot.perform(behaviour, self.shortcuts, record=True)
        after = {n: self.world.pose(n) for n in self._portable}
        moved = {}
        for n in self._portable:
            d = float(np.linalg.norm(np.asarray(after[n].position) - np.asarray(before[n].position)))
            if d > 0.01:
                moved[n] = d
        success = True if decision.behaviour is None else bool(outcome.success)
        learned = decision.behaviour is not None and self.policy.learn(decision.behaviour, success,
                                                                        clean=not outcome.blocking_contact)
        touched = list(outcome.touched)
        step = Step(index=index, decision=decision, behaviour=behaviour.name, success=success,
                    path=np.array(outcome.path, dtype=np.float64), touched=touched, moved=moved,
                    object_poses=after, learned=learned, side_perceived=side_perceived,
                    robot_poses=pose_rows(outcome.robot_poses),
                    object_trace={n: pose_rows(p) for n, p in outcome.object_poses.items()}, heading=heading,
                    stayed=[n for n, m in zip(touched, outcome.touched_moved, strict=True) if m < STAYED_PUT],
                    fixed_touched=[n for n in touched if n in self._fixed],
                    touching_at_end=list(outcome.touching_at_end))
        self.run.steps.append(step)
        return step

    def navigate(self, steps: int, progress: bool = False, bar_position: int | None = None) -> NavigationRun:
        """Takes ``steps`` more steps (with a tqdm bar when ``progress``, on line ``bar_position``
        when runs go side by side) and returns the run so far."""
        if steps < 0:
            raise ValueError(f"steps must be >= 0, got {steps}")
        from tqdm import tqdm

        from afford.resources import one_blas_thread
        with one_blas_thread():  # a step's products are small: more threads only wait on each other
            for _ in tqdm(range(steps), desc=f"navigate ({self.policy.name})", unit="step", disable=not progress,
                          position=bar_position):
                self.step()
        return self.run
