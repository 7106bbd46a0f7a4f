"""Execution mode (thesis 5.4, Figure 5.12; 6.5, Figure 6.13): ask the policy which behaviour the
surroundings afford, in the motivation's order; perform it; stop and perceive again; turn on the
spot by a random angle when nothing is worth doing (or, with ``retrace``, first drive the clean
behaviour that led there back the way it came).

What a run records, step by step, and its metrics are afford.execution.navigation_run's (Step,
NavigationRun; importable from here too).
"""

from __future__ import annotations

import math
import random
from collections.abc import Sequence

import numpy as np

from afford._core import STAYED_PUT, Behaviour, Shortcuts, World, table_5_1
from afford.execution.motivation import Motivation, Patrol, wrap
from afford.execution.navigation_run import BLOCKING_LABELS as BLOCKING_LABELS
from afford.execution.navigation_run import PUSHABLE_LABELS as PUSHABLE_LABELS
from afford.execution.navigation_run import PUSHED_M as PUSHED_M
from afford.execution.navigation_run import NavigationRun as NavigationRun
from afford.execution.navigation_run import Step as Step
from afford.execution.navigation_run import pose_rows as pose_rows
from afford.execution.policies import RANDOM_TURN_DEG, Decision, Policy, twin_of

SPIN_SPEED = 0.15  # m/s at the wheel rims, opposite on the two sides, for the random turn on the spot
BACK_SPEED = 0.15  # m/s at the wheel rims, both sides backwards, for backing off after a stall
BACK_OFF_M = 0.15  # m backed off after a stall (see Navigator)
#: How the random turn on the spot chooses its side: "perceived", towards the behaviour rated most
#: likely afforded and clean (at random when no side is rated above the other); "random", the thesis's;
#: "physics", a ceiling rather than a rule a robot could follow (Navigator): the physics judges the
#: drawn turn, the other side, and backing off first, so a run tells what perfect perception of the
#: navigator's own turns would spare.
TURN_SIDES = ("perceived", "random", "physics")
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
        "physics" asks the physics, in a twin of the world (the world driven is never touched): the
        drawn turn when it touches nothing that stays put, else the other side when that does not,
        else, when backing off ``back_off_m`` first and then turning one way stays clean, a back-off
        (a step of its own) and that turn at the next step; otherwise the drawn turn. No robot
        perceives that (half of what a turn on the spot touches lies beside and behind it, out of
        the scanner's sight): it measures what perceiving its own turns would be worth.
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
    retrace
        When nothing is worth doing right after a behaviour the policy chose that succeeded and
        touched nothing that stayed put, drive that behaviour back instead of turning at random:
        its wheel speeds reversed for its duration, back along the way it just came (the area its
        body swept clean a step ago), to about where the last decision was made; the next decision
        is made there without that behaviour. A step of its own, "retrace" (Step.retrace); the
        random turn's draws are made all the same, so retracing changes no other draw. Off by
        default (the thesis's navigator turns at random wherever it is).
    """

    def __init__(self, world: World, policy: Policy, motivation: Motivation | Patrol | None = None, seed: int = 0,
                 behaviours: Sequence[Behaviour] | None = None, turn_deg: tuple[float, float] = RANDOM_TURN_DEG,
                 retry_after_stall: bool = False, back_off_m: float = BACK_OFF_M,
                 turn_around: bool = False, shortcuts: Shortcuts | None = None, turn_side: str = "random",
                 retrace: bool = False) -> None:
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
        self.retrace = retrace
        self.shortcuts = shortcuts if shortcuts is not None else Shortcuts()
        if self.shortcuts.skip_clear_steps or self.shortcuts.stop_when_unreachable:
            raise ValueError("a navigator's shortcuts may only sleep objects and stop stalled behaviours: skipping "
                             "clear steps leaves the robot where it was, and stopping unreachable ones cuts a step "
                             "short")
        self.seed = seed
        self.rng = random.Random(seed)
        # turn_side "physics": the turn its back-off was for, and whether the physics chose its side.
        self._pending_turn: tuple[Behaviour, bool] | None = None
        self._judged_clean: bool | None = None  # the physics' verdict on this step's move (Step.judged_clean)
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
        turn = Behaviour("random-turn", -v, v, steps)
        return self._judged_turn(turn) if self.turn_side == "physics" else (turn, perceived != 0)

    def _retrace_of(self, last: Step | None) -> Behaviour | None:
        """retrace: the way back along ``last`` (the step before this decision) when it was a
        behaviour the policy chose that succeeded and touched nothing that stayed put; else None."""
        if last is None or last.decision.behaviour is None or not last.success or last.stayed:
            return None
        b = next(b for b in self.behaviours if b.name == last.behaviour)
        return Behaviour("retrace", -b.v_left, -b.v_right, b.steps)

    def _back_off(self) -> Behaviour:
        """Straight back by back_off_m (m) at BACK_SPEED."""
        steps = max(1, round(self.back_off_m / BACK_SPEED / self.world.physics.control_step))
        return Behaviour("back-off", -BACK_SPEED, -BACK_SPEED, steps)

    def clean_in_twin(self, *moves: Behaviour) -> bool:
        """Whether performing ``moves`` one after another from here touches nothing that stays put,
        tried in a twin of the world (twin_of): the world driven is never touched."""
        twin = twin_of(self.world)
        return not any(twin.robot.perform(m, self.shortcuts).blocking_contact for m in moves)

    def _judged_turn(self, drawn: Behaviour) -> tuple[Behaviour, bool]:
        """turn_side "physics": what to perform for the drawn turn (see Navigator), and whether the
        physics chose another side than the draw's (a back-off first: False, its turn keeps the flag)."""
        other = Behaviour(drawn.name, -drawn.v_left, -drawn.v_right, drawn.steps)
        self._judged_clean = True
        for turn in (drawn, other):
            if self.clean_in_twin(turn):
                return turn, turn is other
        if self.back_off_m > 0:
            back = self._back_off()
            for turn in (drawn, other):
                if self.clean_in_twin(back, turn):
                    self._pending_turn = (turn, turn is other)
                    return back, False
        self._judged_clean = False  # hemmed in: no clean way, to either side, backing off first or not
        return drawn, False

    def step(self) -> Step:
        robot = self.world.robot
        index = len(self.run.steps)
        heading = self.motivation.update(robot)
        before = {n: self.world.pose(n) for n in self._portable}
        side_perceived = False
        self._judged_clean = None
        last = self.run.steps[-1] if self.run.steps else None
        if self._pending_turn is not None:  # turn_side "physics": the turn its back-off was for
            decision, (behaviour, side_perceived), self._pending_turn = Decision(None), self._pending_turn, None
            self._judged_clean = True
        elif last is not None and last.stalled and self.back_off_m > 0:
            decision = Decision(None)
            behaviour = self._back_off()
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
            if last is not None and last.retrace:  # back where it decided: not the behaviour it came back along
                ranked = [b for b in ranked if b.name != self.run.steps[-2].behaviour]
            decision = self.policy.choose(robot, ranked, seed=self.seed * 1_000_003 + index, heading=heading)
            back = self._retrace_of(last) if self.retrace and decision.behaviour is None else None
            if back is not None:
                self.rng.uniform(*self.turn_deg)  # the random turn's two draws, made but unused
                self.rng.random()
                behaviour = back
            elif decision.behaviour is None:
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
                    touching_at_end=list(outcome.touching_at_end), judged_clean=self._judged_clean)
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
