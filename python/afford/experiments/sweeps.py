"""Systematic analyses (thesis 6.4, Figures 6.7-6.12) and apertures (6.6, Figure 6.17): one object
configuration after another in front of the robot, the learned model's prediction for a behaviour
(move-forward by default) beside the true outcome, simulated from the same start.

The thesis could show only predictions; here every cell also holds what the physics did, and each
sweep reports the agreement rate. Objects lifted off the ground are fixed to the world (they would
fall otherwise); objects resting on the ground are free to move, as in exploration.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from afford._core import ObjectSpec, Pose, RobotDescription, RobotStart, World, WorldSpec
from afford.learning import AffordanceModel
from afford.objects import box, cylinder, lying_cylinder, sphere

Builder = Callable[[float, float, RobotDescription], list[ObjectSpec]]


@dataclass
class Sweep:
    """A grid of configurations: ``build(x, y, robot)`` gives the objects for column value x and row value y."""

    name: str
    figure: str                    # the thesis's figure it regenerates
    x_label: str
    x_values: list[float]
    y_label: str
    y_values: list[float]
    build: Builder


@dataclass
class SweepResult:
    sweep: Sweep
    behaviour: str
    predicted: npt.NDArray[np.bool_]   # (len(y_values), len(x_values))
    true: npt.NDArray[np.bool_]
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def agreement(self) -> float:
        return float(np.mean(self.predicted == self.true))

    def to_json(self) -> dict[str, Any]:
        s = self.sweep
        return {"figure": s.figure, "behaviour": self.behaviour, "x_label": s.x_label, "x_values": s.x_values,
                "y_label": s.y_label, "y_values": s.y_values, "predicted": self.predicted.astype(int).tolist(),
                "true": self.true.astype(int).tolist(), "agreement": self.agreement, **self.info}


def front(robot: RobotDescription) -> float:
    """x of the robot's front face (m, robot frame at the start)."""
    return float(robot.extent()[0]) / 2


def _lifted(spec: ObjectSpec, lift: float) -> ObjectSpec:
    """The object raised by ``lift`` (m); fixed to the world when off the ground."""
    if lift > 0:
        p = spec.pose.position
        spec.pose = Pose([float(p[0]), float(p[1]), float(p[2]) + lift], spec.pose.orientation)
        spec.fixed = True
    return spec


def plate(name: str, size: tuple[float, float, float], x: float, y: float, z: float, yaw: float) -> ObjectSpec:
    """A thin plate (a box of side lengths ``size``, m) with its centre at (x, y, z), turned by yaw."""
    spec = box(name, size, x, y, yaw)
    spec.pose = Pose.from_rpy([x, y, z], 0.0, 0.0, yaw)
    spec.label = "plate"
    return spec


def _category(category: str, x: float, y: float, robot: RobotDescription) -> ObjectSpec:
    """A 30 cm object of a category whose near side lies x (m) beyond the robot's front."""
    d = 0.3
    cx = front(robot) + x + d / 2
    if category == "box":
        return box("box", (d, d, d), cx, y)
    if category == "sphere":
        return sphere("sphere", d, cx, y)
    if category == "upright-cylinder":
        return cylinder("upright-cylinder", d, d, cx, y)
    return lying_cylinder("lying-cylinder", d, d, cx, y)


def _grid(lo: float, hi: float, n: int) -> list[float]:
    return [float(v) for v in np.round(np.linspace(lo, hi, n), 6)]


def systematic_sweeps(n: int = 9) -> list[Sweep]:
    """The sweeps of section 6.4, each ``n`` x ``n`` (the thesis used about as many)."""
    sweeps = [
        Sweep("plate-parallel", "6.7(a)", "lateral shift (m)", _grid(-0.6, 0.6, n), "lift (m)", _grid(0.0, 0.6, n),
              lambda x, y, r: [_lifted(plate("plate", (0.4, 0.4, 0.02), front(r) + 0.4, x, 0.01, 0.0), y)]),
        Sweep("plate-perpendicular", "6.7(b)", "lateral shift (m)", _grid(-0.6, 0.6, n), "rotation (deg)",
              _grid(-90.0, 90.0, n),
              lambda x, y, r: [plate("plate", (0.02, 0.4, 0.4), front(r) + 0.4, x, 0.2, math.radians(y))]),
    ]
    def shifted_lifted(category: str) -> Builder:
        return lambda x, y, r: [_lifted(_category(category, x, 0.0, r), y)]

    for category in ("box", "sphere", "upright-cylinder", "lying-cylinder"):
        sweeps.append(Sweep(
            f"{category}-shifted-lifted", "6.9", "distance beyond the robot (m)", _grid(0.3, 1.5, n), "lift (m)",
            _grid(0.0, 1.5, n), shifted_lifted(category)))
    sweeps.append(Sweep(
        "lying-cylinder-rotated", "6.11", "lateral shift (m)", _grid(-0.4, 0.4, n), "rotation (deg)",
        _grid(0.0, 180.0, n),
        lambda x, y, r: [lying_cylinder("lying-cylinder", 0.3, 0.3, front(r) + 0.35, x, math.radians(y))]))
    return sweeps


def aperture_sweep(widths: Sequence[float] | None = None, distance: float = 0.3) -> Sweep:
    """Two 30 cm x 60 cm x 40 cm boxes ``distance`` m beyond the robot's front with a gap of each
    width (m) between them, centred on the robot's path (Figure 6.17). Heavy (fixed) so that the
    robot cannot shove them apart: only the gap decides."""
    widths = list(widths) if widths is not None else _grid(0.20, 0.80, 25)

    def build(w: float, _: float, r: RobotDescription) -> list[ObjectSpec]:
        cx = front(r) + distance + 0.15
        out = []
        for side, name in ((1, "left"), (-1, "right")):
            b = box(f"box-{name}", (0.3, 0.6, 0.4), cx, side * (w / 2 + 0.3))
            b.fixed = True
            out.append(b)
        return out

    return Sweep("aperture", "6.17", "gap width (m)", widths, "", [0.0], build)


def run_sweep(model: AffordanceModel, sweep: Sweep, behaviour: str = "move-forward",
              robot: RobotDescription | None = None, progress: bool = False) -> SweepResult:
    """The model's prediction and the simulated outcome of ``behaviour`` for every configuration."""
    from tqdm import tqdm

    from afford._core import behaviour_named

    if behaviour not in model.behaviours:
        raise ValueError(f"the model has no behaviour {behaviour!r}: it has {', '.join(model.behaviours)}")
    robot = robot if robot is not None else RobotDescription.kurt3d()
    b = behaviour_named(behaviour)
    ny, nx = len(sweep.y_values), len(sweep.x_values)
    predicted = np.zeros((ny, nx), dtype=bool)
    true = np.zeros((ny, nx), dtype=bool)
    cells = [(i, j) for i in range(ny) for j in range(nx)]
    for i, j in tqdm(cells, desc=sweep.name, unit="cfg", disable=not progress):
        objects = sweep.build(sweep.x_values[j], sweep.y_values[i], robot)
        world = World(WorldSpec(robot=RobotStart(), objects=objects), robot)
        predicted[i, j] = model.predict_scan(world.robot, behaviours=[behaviour])[behaviour]
        true[i, j] = world.robot.perform(b).success
    return SweepResult(sweep, behaviour, predicted, true)


def critical_width(widths: Sequence[float], afforded: npt.NDArray[np.bool_]) -> float | None:
    """The narrowest width from which every wider one is afforded (m), or None if the widest is not."""
    ok = np.asarray(afforded, dtype=bool).reshape(-1)
    if not ok[-1]:
        return None
    k = len(ok) - 1
    while k > 0 and ok[k - 1]:
        k -= 1
    return float(widths[k])


def critical_widths(result: SweepResult, robot: RobotDescription) -> dict[str, float | None]:
    """A gap sweep's critical widths, predicted and simulated, beside the robot's width (m)."""
    widths = result.sweep.x_values
    return {"robot_width_m": float(robot.extent()[1]),
            "critical_width_predicted_m": critical_width(widths, result.predicted[0]),
            "critical_width_true_m": critical_width(widths, result.true[0])}


def centimetres(v: float | None, unit: str = " cm") -> str:
    """A length in metres as centimetres for reports ("none" for None)."""
    return "none" if v is None else f"{v * 100:.1f}{unit}"
