"""How execution mode decides what the surroundings afford.

* :class:`AffordancePolicy` asks a learned :class:`~afford.learning.AffordanceModel`, behaviour by
  behaviour in the motivation's order, perceiving only what was learned relevant to each: the
  scanner sweeps only that behaviour's band of rows, features are computed only on its grids, and
  only its relevant features reach its SVM (thesis 5.4.1-5.4.2).
* :class:`ObstacleAvoidance` is the classic baseline: everything the scan sees above the ground is
  an obstacle, and a behaviour is free when no scanned point lies in the area the robot's body
  sweeps along that behaviour's free-space path.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import numpy.typing as npt

from afford._core import Behaviour, Robot, ScannerConfig, SweptFootprint
from afford.learning import AffordanceModel


@dataclass
class Decision:
    """What a policy chose, what it asked on the way, and what its perception cost.

    ``behaviour`` is None when nothing was afforded. ``rows``, ``grids`` and ``features`` count the
    beam rows scanned, grids computed and features read; ``full_*`` what full perception of the
    same questions would have cost (one full scan, all grids, all features per question)."""

    behaviour: str | None
    answers: dict[str, bool] = field(default_factory=dict)
    probabilities: dict[str, float] = field(default_factory=dict)  # calibrated P(success), when asked
    rows: int = 0
    grids: int = 0
    features: int = 0
    full_rows: int = 0
    full_grids: int = 0
    full_features: int = 0


class Policy(Protocol):
    name: str

    def choose(self, robot: Robot, ranked: Sequence[Behaviour], seed: int) -> Decision:
        """The first behaviour of ``ranked`` the surroundings afford (scanner noise seeded by ``seed``)."""
        ...

    def learn(self, behaviour: str, succeeded: bool) -> bool:
        """What the last chosen behaviour then did; returns whether the policy learned from it."""
        ...


def _scanner(base: ScannerConfig | None, seed: int) -> ScannerConfig:
    """The policy's scanner config (default: Kurt3D's) with the step's noise seed."""
    cfg = copy.copy(base) if base is not None else ScannerConfig()
    cfg.seed = seed
    return cfg


#: The calibrated probability of success from which AffordancePolicy acts on a behaviour. Chosen
#: on navigation seeds 5-9 of the cluttered room (with the navigator backing off after a stall):
#: failed afforded behaviours per 150 steps went from 6-31 at the SVM's sign to 4-14 at 0.8 and
#: 1-5 at 0.9, while the progress along the room stayed 6.4-6.7 m; afford navigate's results on
#: seeds 0-4 are the held-out check.
MIN_PROBABILITY = 0.9


class AffordancePolicy:
    """Perceives each behaviour's affordance with its learned relevant features only.

    With ``online`` (the default), a behaviour it called afforded that then failed is experience:
    its model gains a correction centred on the features of the scan it acted on
    (BehaviourModel.update), so that scenes like it are no longer called afforded and others keep
    their answers. The policy learns on its own copy of the model; the thesis's execution mode did
    not learn (its future work).

    With ``min_probability`` P (default MIN_PROBABILITY), a behaviour is afforded when its
    calibrated probability of success (BehaviourModel.probability) is at least P: the robot acts
    only on what it is confident of. None takes the SVM's sign, as the thesis did.
    """

    name = "affordances"

    def __init__(self, model: AffordanceModel, scanner: ScannerConfig | None = None, online: bool = True,
                 min_probability: float | None = MIN_PROBABILITY) -> None:
        if min_probability is not None:
            if not (math.isfinite(min_probability) and 0.0 < min_probability < 1.0):
                raise ValueError(f"min_probability must be in (0, 1), got {min_probability}")
            missing = [n for n, m in model.behaviours.items() if m.calibration is None]
            if missing:
                raise ValueError(f"min_probability needs calibrated models; {', '.join(missing)} have none "
                                 "(learned before schema version 2): relearn them")
        self.min_probability = min_probability
        # Learning replaces a behaviour model's corrections (never writes into them), so copies of
        # the behaviour models keep the caller's model as it was.
        self.model = AffordanceModel({n: dataclasses.replace(m) for n, m in model.behaviours.items()}, model.layout,
                                     model.info) if online else model
        self.scanner = scanner
        self.online = online
        self.updates = 0
        self._last: tuple[str, npt.NDArray[np.float32]] | None = None  # the chosen behaviour, its features
        # What one question about each behaviour perceives: beam rows, grids, features.
        self._cost: dict[str, tuple[int, int, int]] = {}
        for name, m in model.behaviours.items():
            begin, end = model.scan_band([name])
            self._cost[name] = (end - begin, len(model.relevant_grids(name)), int(m.relevant.size))

    def choose(self, robot: Robot, ranked: Sequence[Behaviour], seed: int) -> Decision:
        layout = self.model.layout
        total_rows = layout.beam_rows
        total_grids = layout.grid_rows * layout.grid_cols
        d = Decision(None)
        for b in ranked:
            if b.name not in self.model.behaviours:
                continue
            answers, seen = self.model.perceive_scan(robot, _scanner(self.scanner, seed), [b.name])
            afforded = answers[b.name]
            if self.min_probability is not None:
                p = float(self.model.behaviours[b.name].probability(seen)[0])
                d.probabilities[b.name] = p
                afforded = p >= self.min_probability
            d.answers[b.name] = afforded
            rows, grids, features = self._cost[b.name]
            d.rows += rows
            d.grids += grids
            d.features += features
            d.full_rows += total_rows
            d.full_grids += total_grids
            d.full_features += layout.size
            if afforded:
                d.behaviour = b.name
                self._last = (b.name, seen)
                break
        return d

    def learn(self, behaviour: str, succeeded: bool) -> bool:
        """A failure of the behaviour it last called afforded updates that behaviour's model."""
        if not self.online or self._last is None or self._last[0] != behaviour or succeeded:
            return False
        self.model.behaviours[behaviour].update(self._last[1], afforded=False)
        self.updates += 1
        self._last = None
        return True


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
        reach = np.hypot(local[:, 0], local[:, 1]) < 2.5  # no behaviour sweeps farther
        return np.asarray(local[~own & reach, :2], dtype=np.float64)

    def is_free(self, robot: Robot, behaviour: Behaviour, points: npt.NDArray[np.float64]) -> bool:
        """Whether no obstacle point lies in the area the behaviour's free-space path sweeps."""
        if points.size == 0:
            return True
        length, width, _ = robot.description.extent()
        # (x, y, yaw) per control step from the origin, robot frame: at most 2.4 cm apart, so the
        # rectangles (45 cm long) overlap and the swept area has no gaps.
        sweep = SweptFootprint(length, width, robot.free_space_outcome(behaviour).path, self.margin)
        return not bool(np.any(sweep.holds(points)))

    def choose(self, robot: Robot, ranked: Sequence[Behaviour], seed: int) -> Decision:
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

    def learn(self, behaviour: str, succeeded: bool) -> bool:
        """Geometry does not learn."""
        return False
