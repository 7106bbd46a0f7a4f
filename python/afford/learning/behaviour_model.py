"""BehaviourModel, the type one learned behaviour had before it became a fitted
:class:`~afford.learning.classifier.AffordanceClassifier`: kept for one release, with a warning.
``BehaviourModel(behaviour=..., tau=..., relevant=..., ...)`` makes the classifier those fields
describe, and the classifier answers BehaviourModel's attribute names (``relevant``,
``decision``, ``probability``, ...) with a warning too."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from afford.learning.classifier import CORRECTION_RADIUS, LEGACY_NAMES, AffordanceClassifier
from afford.learning.svm import KERNELS as KERNELS

#: BehaviourModel's fields that are AffordanceClassifier's hyper-parameters.
_PARAMS = ("behaviour", "tau", "penalty", "C", "kernel", "correction_radius")


#: The old dataclass's fields, in its order (its positional arguments).
FIELDS = ("behaviour", "tau", "relevant", "mean", "scale", "coef", "intercept", "weights", "cv_curve", "penalty", "C",
          "calibration", "kernel", "gamma", "support", "dual", "corrections", "correction_weights",
          "correction_radius", "mirror_of")


def BehaviourModel(*args: Any, **fields: Any) -> AffordanceClassifier:  # noqa: N802 - the old class's name
    """The fitted AffordanceClassifier of BehaviourModel's fields (behaviour, tau, relevant, mean,
    scale, coef, intercept, weights; optionally cv_curve, penalty, C, calibration, kernel, gamma,
    support, dual, corrections, correction_weights, correction_radius, mirror_of).

    Raises
    ------
    TypeError
        For a field BehaviourModel did not have, or a required one missing.
    """
    if len(args) > len(FIELDS):
        raise TypeError(f"BehaviourModel takes at most {len(FIELDS)} positional arguments, got {len(args)}")
    twice = sorted(set(FIELDS[:len(args)]) & set(fields))
    if twice:
        raise TypeError(f"BehaviourModel got {', '.join(twice)} both by position and by name")
    fields = {**dict(zip(FIELDS, args, strict=False)), **fields}
    warnings.warn("BehaviourModel is AffordanceClassifier now (AffordanceClassifier.fitted_from makes one from its "
                  "parts); the old name goes in the next release", DeprecationWarning, stacklevel=2)
    state_names = {k for k in LEGACY_NAMES if LEGACY_NAMES[k].endswith("_") and k != "n_support"}
    unknown = sorted(set(fields) - state_names - set(_PARAMS))
    missing = sorted({"behaviour", "tau", "relevant", "mean", "scale", "coef", "intercept", "weights"} - set(fields))
    if unknown or missing:
        raise TypeError(f"BehaviourModel: {'unknown fields ' + ', '.join(unknown) if unknown else ''}"
                        f"{'; ' if unknown and missing else ''}{'missing ' + ', '.join(missing) if missing else ''}")
    params = {k: fields[k] for k in _PARAMS if k in fields}
    params.setdefault("correction_radius", CORRECTION_RADIUS)
    state = {LEGACY_NAMES[k]: v for k, v in fields.items() if k in state_names and v is not None}
    if fields.get("kernel", "linear") != "linear" and fields.get("gamma") is not None:
        params["gamma_scale"] = float(fields["gamma"]) * int(np.asarray(fields["relevant"]).size)
    state.setdefault("cv_curve_", [])
    return AffordanceClassifier.fitted_from(params, **state)
