"""What a navigation records (afford.execution.navigator drives it): every step's decision and what
the physics did, and the run's metrics computed from them.

Every step is recorded: the robot's path, the heading it was after, what was asked and answered,
what the robot touched, which touched objects stayed put and which objects moved, so the metrics
of a run come from what the physics did, not from labels. Object labels (box, sphere, ...) appear
only in the reports, never in a decision or a metric.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from afford._core import Pose
from afford.execution.policies import Decision

#: Labels whose objects the thesis's robot should drive around (Figure 6.13), and those it may push
#: out of its way: for the reports' contacts by label only. No decision and no metric reads a label
#: (blocking contacts are touched objects that stayed put; pushed objects are those that moved).
BLOCKING_LABELS = ("box", "upright-cylinder", "wall")
PUSHABLE_LABELS = ("sphere", "lying-cylinder")
PUSHED_M = 0.05  # m an object's end position lies from its start for it to count as pushed out of the way


@dataclass
class Step:
    """One decision and what followed (world frame; metres and radians)."""

    index: int
    decision: Decision
    behaviour: str                   # performed: a behaviour's name, or the navigator's own move ("random-turn", ...)
    success: bool                    # the behaviour's success criterion (a random turn: always True)
    path: npt.NDArray[np.float64]    # (n, 3) x, y, yaw of the robot per control step
    touched: list[str]               # objects the robot touched
    moved: dict[str, float]          # objects that moved more than 1 cm in this step, by how much (m)
    object_poses: dict[str, Pose]    # every portable object's pose after the step
    learned: bool = False            # whether the policy learned from what the behaviour did
    side_perceived: bool = False     # a random turn whose side the policy's chances (or the physics) chose
    heading: float | None = None     # the motivation's world heading for this step (rad; None: straight on)
    stayed: list[str] = field(default_factory=list)  # touched objects that stayed put (< STAYED_PUT m)
    fixed_touched: list[str] = field(default_factory=list)  # touched objects fixed to the world (walls)
    touching_at_end: list[str] = field(default_factory=list)  # in contact as the step ended (Outcome's)
    # turn_side "physics": whether the physics found this turn (or back-off, then turn) clean in a
    # twin of the world; False: hemmed in, the drawn turn taken; None: not judged.
    judged_clean: bool | None = None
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
    def retrace(self) -> bool:
        """Back along the behaviour of the step before, when nothing was worth doing (Navigator's retrace)."""
        return self.behaviour == "retrace"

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
            **({"random_turns_hemmed_in": sum(s.random_turn and s.judged_clean is False for s in self.steps)}
               if any(s.judged_clean is not None for s in self.steps) else {}),
            "turn_arounds": sum(s.turn_around for s in self.steps),
            "back_offs": sum(s.back_off for s in self.steps),
            "retraces": sum(s.retrace for s in self.steps),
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
