"""The robot's left-right symmetry as experience.

Kurt3D, its scanner and the behaviours of Table 5.1 are mirror images of themselves about the
robot's heading: a RobotDescription has no lateral offset, the scanner's mirror angles span
alpha_min..alpha_max symmetrically about straight ahead, and each turn to the left has its twin to
the right with the wheel speeds swapped. So a trial's scene mirrored left to right (y -> -y in the
robot frame) is a scene the physics answers as the mirror image: turn-left there does what
turn-right did here, and move-forward what move-forward did. Its features are a permutation of
the trial's own (FeatureLayout.mirror_permutation: grid columns and theta bins reflected).

Learning uses that to double its trials at no simulation cost (learn_behaviours ``mirror``): each
behaviour learns from the trials and from their mirror images labelled by its twin's outcome. The
section 6.2 remark "similar values for symmetric actions might have been expected" then holds by
construction: a twin's model is the mirror image of its behaviour's.

Nothing here reads an object's label; the mirrored outcome is a real outcome of the physics, of the
mirrored scene (tests/python/test_symmetry.py simulates both and compares).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from afford._core import FeatureLayout, Pose, RobotStart, WorldSpec, table_5_1
from afford.learning.classifier import AffordanceClassifier

#: How far (rad) alpha_min + alpha_max may be from pi for a scan to count as symmetric about
#: straight ahead (a stored scanner is exact; this only absorbs printing).
SYMMETRY_TOLERANCE = 1e-9


def mirror_behaviour(name: str) -> str:
    """The behaviour of Table 5.1 that mirrors ``name``: the wheel speeds swapped, the same steps
    (turn-left -> turn-right; move-forward -> itself).

    Raises
    ------
    KeyError
        For a name not in Table 5.1, listing those that are.
    """
    table = {b.name: b for b in table_5_1()}
    if name not in table:
        raise KeyError(f"unknown behaviour {name!r}; Table 5.1 has {', '.join(table)}")
    b = table[name]
    return next(c.name for c in table.values()
                if c.v_left == b.v_right and c.v_right == b.v_left and c.steps == b.steps)


def mirror_pose(pose: Pose) -> Pose:
    """A pose reflected in the world's xz-plane (y -> -y): position (x, -y, z), and the rotation
    S R S with S = diag(1, -1, 1) (quaternion (w, -x, y, -z)), which places a box, sphere,
    cylinder or capsule where the reflection of the original puts it (each is its own mirror
    image in its local xz-plane)."""
    x, y, z = (float(v) for v in pose.position)
    w, a, b, c = (float(v) for v in pose.orientation)
    return Pose((x, -y, z), (w, -a, b, -c))


def mirror_spec(spec: WorldSpec) -> WorldSpec:
    """The world's mirror image in its xz-plane: every object's pose and its shapes' offsets
    reflected (mirror_pose), the robot's start at (x, -y, -yaw). For a robot that starts at the
    origin facing +x, as in every exploration trial, that is the scene mirrored left to right."""
    out = WorldSpec(spec.physics)
    if spec.robot is not None:
        out.robot = RobotStart(spec.robot.x, -spec.robot.y, -spec.robot.yaw)
    objects = []
    for o in spec.objects:
        shapes = []
        for sh in o.shapes:
            sh.offset = mirror_pose(sh.offset)
            shapes.append(sh)
        o.shapes, o.pose = shapes, mirror_pose(o.pose)
        objects.append(o)
    out.objects = objects
    return out


def _scanner_alphas(scanner: Any) -> tuple[float, float]:
    if isinstance(scanner, Mapping):
        return float(scanner["alpha_min"]), float(scanner["alpha_max"])
    return float(scanner.alpha_min), float(scanner.alpha_max)


@dataclass(frozen=True)
class Mirror:
    """How trials become their mirror images: the features' permutation (a mirrored scene's
    features are ``features[permutation]``) and each behaviour's twin."""

    permutation: npt.NDArray[np.int64]
    twins: dict[str, str]

    @classmethod
    def of(cls, behaviours: Iterable[str], layout: FeatureLayout | None = None, scanner: Any = None) -> Mirror:
        """The mirror of trials of these behaviours, features in ``layout`` and scanned by
        ``scanner`` (a ScannerConfig or a store's recorded one; None: the default scanner).

        Raises
        ------
        ValueError
            When the scanner is not symmetric about straight ahead (alpha_min + alpha_max != pi),
            or a behaviour's twin is not among the behaviours.
        """
        from afford._core import ScannerConfig

        names = list(behaviours)
        lo, hi = _scanner_alphas(scanner if scanner is not None else ScannerConfig())
        if not math.isfinite(lo + hi) or abs(lo + hi - math.pi) > SYMMETRY_TOLERANCE:
            raise ValueError(f"mirroring trials needs a scan symmetric about straight ahead (alpha_min + alpha_max "
                             f"= pi); this scanner's mirror angles are {lo:.6g}..{hi:.6g} rad")
        twins = {n: mirror_behaviour(n) for n in names}
        missing = sorted({t for t in twins.values() if t not in twins})
        if missing:
            raise ValueError(f"mirroring trials needs each behaviour's twin among those learned: "
                             f"{', '.join(missing)} missing (twins of "
                             f"{', '.join(n for n in names if twins[n] in missing)})")
        layout = layout if layout is not None else FeatureLayout()
        return cls(np.asarray(layout.mirror_permutation(), dtype=np.int64), twins)

    def leaders(self, names: Iterable[str]) -> list[str]:
        """Of each pair of twins among ``names``, the first (in the order given): the one learned;
        the other is its mirror image."""
        out: list[str] = []
        for n in names:
            if self.twins[n] not in out:
                out.append(n)
        return out

    def features(self, X: npt.NDArray[Any], columns: npt.NDArray[np.intp] | None = None) -> npt.NDArray[Any]:
        """The mirrored scenes' features: of every feature (n, d), or of the given columns only."""
        X = np.asarray(X)
        if X.shape[-1] != self.permutation.size:
            raise ValueError(f"features must have {self.permutation.size} columns (the layout mirrored), got shape "
                             f"{X.shape}")
        return X[..., self.permutation if columns is None else self.permutation[columns]]

    def weights(self, w: Mapping[str, npt.NDArray[np.float64]], name: str) -> npt.NDArray[np.float64]:
        """ReliefF weights of ``name`` from the trials and from their mirror images: the mean of its
        weights on the trials and its twin's read through the mirror (ReliefF commutes with a
        permutation of the features, so the latter are its weights on the mirrored trials)."""
        return np.asarray(0.5 * (w[name] + w[self.twins[name]][self.permutation]))

    def model(self, m: AffordanceClassifier) -> AffordanceClassifier:
        """The twin's model: ``m`` read through the mirror, so that its decision on a scene is
        ``m``'s on the mirrored scene (what fitting the twin on the same mirrored trials gives)."""
        moved = self.permutation[m.relevant_]
        order = np.argsort(moved)
        state: dict[str, Any] = dict(
            relevant_=moved[order].astype(np.int64), mean_=m.mean_[order], scale_=m.scale_[order],
            coef_=m.coef_[order] if m.kernel == "linear" else m.coef_, intercept_=m.intercept_,
            feature_importances_=m.feature_importances_[self.permutation], cv_curve_=[dict(c) for c in m.cv_curve_],
            calibration_=m.calibration_, mirror_of_=m.behaviour)
        if m.kernel != "linear":
            state.update(gamma_=m.gamma_, support_vectors_=m.support_vectors_[:, order], dual_coef_=m.dual_coef_)
        return AffordanceClassifier.fitted_from({**m.get_params(), "behaviour": self.twins[str(m.behaviour)]}, **state)
