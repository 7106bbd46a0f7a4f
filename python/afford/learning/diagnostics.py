"""Why a behaviour's held-out accuracy is what it is: how many outcomes lie near the
success threshold, how repeatable the outcomes are under tiny perturbations (the noise ceiling),
where the errors fall (touched nothing / blocked / pushed through; near the threshold or not), how
accuracy grows with experience (the learning curve), and whether the calibrated probabilities mean
what they say (the reliability diagram).

Every category here comes from what the physics did (displacements, contacts), never from an
object's label.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from afford._core import RobotDescription, RobotStart, SuccessCriterion, World, WorldSpec, table_5_1

#: Half-widths of the bands around the success threshold counted as borderline (relative).
BORDERLINE_BANDS = (0.05, 0.10)


def criteria(robot: RobotDescription, behaviours: Sequence[str]) -> dict[str, SuccessCriterion]:
    """Each behaviour's success criterion for this robot (calibrated in free space, as trials are)."""
    world = World(WorldSpec(robot=RobotStart()), robot)
    by_name = {b.name: b for b in table_5_1()}
    return {name: world.robot.criterion(by_name[name]) for name in behaviours}


def margins(longitudinal: npt.ArrayLike, lateral: npt.ArrayLike, criterion: SuccessCriterion
            ) -> npt.NDArray[np.float64]:
    """How far each outcome lies from the success threshold, relative to it: the smaller of
    longitudinal / required and (when a lateral displacement is required) lateral / required, less
    1. Success is margin >= 0; -0.1 is 10% short of the threshold."""
    lon = np.asarray(longitudinal, dtype=np.float64)
    m = lon / criterion.min_longitudinal - 1.0
    if criterion.min_lateral != 0.0:
        lat = np.asarray(lateral, dtype=np.float64) * np.sign(criterion.min_lateral)
        m = np.minimum(m, lat / abs(criterion.min_lateral) - 1.0)
    return np.asarray(m)


def borderline(margin: npt.NDArray[np.float64], cut: npt.NDArray[np.bool_]) -> dict[str, float]:
    """The share of outcomes within each band of the threshold (of those simulated to the end), and
    the share a shortcut cut short (whose full displacement is not known)."""
    whole = ~cut
    out = {f"within_{round(b * 100)}pct": float(np.mean(np.abs(margin[whole]) <= b)) if whole.any() else 0.0
           for b in BORDERLINE_BANDS}
    out["cut_short"] = float(np.mean(cut)) if cut.size else 0.0
    return out


def error_anatomy(y: npt.NDArray[np.bool_], predicted: npt.NDArray[np.bool_], touched: npt.NDArray[Any],
                  margin: npt.NDArray[np.float64], cut: npt.NDArray[np.bool_], band: float = 0.10
                  ) -> dict[str, dict[str, int]]:
    """The held-out errors by what the physics did: the robot touched nothing, touched something
    and failed (blocked), or touched something and still succeeded (pushed through); and whether
    the outcome lay within ``band`` of the threshold (cut-short outcomes are not)."""
    wrong = predicted != y
    kinds = {"touched nothing": touched == 0, "blocked": (touched > 0) & ~y, "pushed through": (touched > 0) & y}
    near = (np.abs(margin) <= band) & ~cut
    return {kind: {"errors": int(np.sum(wrong & mask)), "of": int(np.sum(mask)),
                   "errors_near_threshold": int(np.sum(wrong & mask & near))} for kind, mask in kinds.items()}


def reliability(probability: npt.ArrayLike, y: npt.ArrayLike, bins: int = 10) -> list[dict[str, float]]:
    """The reliability diagram's points: per bin of predicted probability, how many held-out
    trials fell in it, their mean predicted probability and the share that succeeded."""
    p = np.asarray(probability, dtype=np.float64)
    yy = np.asarray(y, dtype=bool)
    edges = np.linspace(0.0, 1.0, bins + 1)
    which = np.clip(np.digitize(p, edges[1:-1]), 0, bins - 1)
    return [{"lo": float(edges[k]), "hi": float(edges[k + 1]), "n": int(np.sum(which == k)),
             "mean_probability": float(p[which == k].mean()), "success_rate": float(yy[which == k].mean())}
            for k in range(bins) if np.any(which == k)]


def expected_calibration_error(points: list[dict[str, float]]) -> float:
    """Mean |success rate - mean probability| over the bins, weighted by their trials."""
    n = sum(p["n"] for p in points)
    return float(sum(p["n"] * abs(p["success_rate"] - p["mean_probability"]) for p in points) / n) if n else 0.0


def noise_ceiling(environments: Sequence[str], behaviours: Sequence[str], robot: RobotDescription,
                  physics_seed: int = 0, shift_m: float = 0.001, turn_deg: float = 0.1) -> dict[str, Any]:
    """How repeatable outcomes are: each trial's world simulated as stored, then with every object
    shifted ``shift_m`` along +x, with the robot's start turned ``turn_deg``, and with another
    solver seed; per behaviour, the share of trials whose success flips under any of them. A
    classifier cannot be more accurate than 1 - that share on such trials (the noise ceiling).
    Simulated in full (no shortcuts): what the physics does, not what a shortcut guesses."""
    import math

    from afford._core import Pose, parse_world_xml

    by_name = {b.name: b for b in table_5_1()}
    flips = {name: 0 for name in behaviours}

    def outcomes(spec: Any) -> list[bool]:
        world = World(spec, robot)
        out = []
        for name in behaviours:
            out.append(bool(world.robot.perform(by_name[name]).success))
            world.reset()
        return out

    for xml in environments:
        base = parse_world_xml(xml, "trial.xml")
        base.physics.seed = physics_seed
        reference = outcomes(base)
        variants = []
        shifted = parse_world_xml(xml, "trial.xml")
        shifted.physics.seed = physics_seed
        objects = list(shifted.objects)
        for o in objects:
            o.pose = Pose(np.asarray(o.pose.position) + np.array([shift_m, 0.0, 0.0]), o.pose.orientation)
        shifted.objects = objects
        variants.append(shifted)
        turned = parse_world_xml(xml, "trial.xml")
        turned.physics.seed = physics_seed
        start = turned.robot
        if start is None:
            raise ValueError("a trial's world has no robot")
        turned.robot = RobotStart(start.x, start.y, start.yaw + math.radians(turn_deg))
        variants.append(turned)
        reseeded = parse_world_xml(xml, "trial.xml")
        reseeded.physics.seed = physics_seed + 1
        variants.append(reseeded)
        changed = np.zeros(len(behaviours), dtype=bool)
        for v in variants:
            changed |= np.asarray(outcomes(v)) != np.asarray(reference)
        for k, name in enumerate(behaviours):
            flips[name] += int(changed[k])
    n = len(environments)
    return {"trials": n, "shift_m": shift_m, "turn_deg": turn_deg, "flips": dict(flips),
            "flip_share": {name: flips[name] / n if n else 0.0 for name in behaviours},
            "ceiling": {name: 1.0 - flips[name] / n if n else 1.0 for name in behaviours}}


#: Values per row of scene_descriptors: the shape's kind (4, one-hot), dimensions (3), centre in
#: the robot's start frame (3), range and bearing of the centre (2), its local z axis in the start
#: frame (3), the heading of its local x axis as (cos 2psi, sin 2psi) (2), and its object's mass
#: and fixedness (2).
SCENE_VALUES = 19
_SCENE_RANGE = 10  # the column of a row's range
#: The range (m) a padding row of scene_descriptors puts its non-shape at: beyond any trial's objects.
SCENE_FAR = 10.0


def scene_descriptors(environments: Sequence[str], max_shapes: int | None = None) -> npt.NDArray[np.float64]:
    """The exact geometry of each trial's world as one vector: a row of SCENE_VALUES per shape,
    nearest first, in the robot's start frame, padded with empty rows at SCENE_FAR to max_shapes
    (default: the most any world has). What a learner with perfect perception would see, for
    telling how much of an affordance's error is perception's: shape kinds, sizes, poses and
    masses, never an object's label.

    Raises
    ------
    ValueError
        When a world is not valid world XML, has no robot, or holds more shapes than max_shapes.
    """
    from afford._core import Pose, ShapeType, parse_world_xml

    kinds = (ShapeType.BOX, ShapeType.SPHERE, ShapeType.CYLINDER, ShapeType.CAPSULE)
    scenes = []
    for k, xml in enumerate(environments):
        spec = parse_world_xml(xml, f"trial {k}")
        if spec.robot is None:
            raise ValueError(f"trial {k}: the world has no robot, so its scene has no frame")
        start = Pose.from_rpy((spec.robot.x, spec.robot.y, 0.0), 0.0, 0.0, spec.robot.yaw).inverse()
        rows = []
        for o in spec.objects:
            for s in o.shapes:
                pose = start.compose(o.pose).compose(s.offset)
                R = pose.rotation_matrix()
                c = np.asarray(pose.position, dtype=np.float64)
                psi = np.arctan2(R[1, 0], R[0, 0])
                rows.append([*(float(s.type == t) for t in kinds), *np.asarray(s.dims, dtype=np.float64), *c,
                             float(np.hypot(c[0], c[1])), float(np.arctan2(c[1], c[0])), *R[:, 2],
                             np.cos(2 * psi), np.sin(2 * psi), o.mass if o.mass > 0 else o.density * o.volume(),
                             float(o.fixed)])
        rows.sort(key=lambda r: r[_SCENE_RANGE])
        scenes.append(rows)
    width = max((len(r) for r in scenes), default=0) if max_shapes is None else int(max_shapes)
    out = np.zeros((len(scenes), width, SCENE_VALUES))
    out[:, :, _SCENE_RANGE] = SCENE_FAR
    for k, rows in enumerate(scenes):
        if len(rows) > width:
            raise ValueError(f"trial {k}: {len(rows)} shapes, more than the {width} a scene holds")
        if rows:
            out[k, :len(rows)] = rows
    return out.reshape(len(scenes), width * SCENE_VALUES)


def reference_learner(seed: int = 0) -> Any:
    """The non-linear reference beside the linear SVMs: scikit-learn's histogram gradient-boosted
    trees, early-stopped on a tenth of the training rows."""
    from sklearn.ensemble import HistGradientBoostingClassifier

    return HistGradientBoostingClassifier(max_iter=500, learning_rate=0.05, early_stopping=True,
                                          validation_fraction=0.1, n_iter_no_change=30, random_state=seed)


def reference_accuracies(X: npt.NDArray[Any], outcomes: dict[str, npt.NDArray[np.bool_]], Xt: npt.NDArray[Any],
                         test_outcomes: dict[str, npt.NDArray[np.bool_]],
                         columns: dict[str, npt.NDArray[np.intp]] | None = None, seed: int = 0) -> dict[str, float]:
    """Held-out accuracy per behaviour of reference_learner on the columns given for it (all by
    default): how much a linear SVM leaves on the same inputs."""
    out = {}
    for name, y in outcomes.items():
        cols = slice(None) if columns is None else columns[name]
        clf = reference_learner(seed).fit(X[:, cols], y)
        out[name] = float(np.mean(clf.predict(Xt[:, cols]) == test_outcomes[name]))
    return out
