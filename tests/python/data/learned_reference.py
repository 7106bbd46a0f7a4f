"""What learn_behaviours learns from a fixed synthetic set of trials, summarised as JSON
(learned_reference.json): its choices exactly, its arrays by sums and a few probabilities. The
committed file was first written by the afford before the learner became AffordanceClassifier and
AffordanceLearner (0.2.0, commit a13138f), and written again when the search's L2 fits became exact
Newton solves instead of liblinear's at tol 1e-3 (every choice the same, 36 of the 636
cross-validated accuracies one trial of 480 apart, the calibrations about 1e-4 apart), and when the
kernel search's distances were summed over the nested feature sets (one pair of twins' calibration
3.5e-5 apart, the rest the same); test_learner.py checks that today's code learns the same.

    python tests/python/data/learned_reference.py > tests/python/data/learned_reference.json
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from afford._core import FeatureLayout, table_5_1
from afford.learning import Mirror, learn_behaviours

LAYOUT = (6, 6, 18, 12)  # grid rows and columns, bins, pixels per grid: 1,404 features


def trials() -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """240 trials of every behaviour of Table 5.1: each outcome follows a few features, with noise."""
    layout = FeatureLayout(*LAYOUT)
    rng = np.random.default_rng(2812)
    X = rng.random((240, layout.size), dtype=np.float32)
    names = [b.name for b in table_5_1()]
    ys = {}
    for k, name in enumerate(names):
        cols = [7 * k + 3, 7 * k + 40, 11 * k + 500]
        ys[name] = X[:, cols].sum(axis=1) + 0.3 * rng.standard_normal(240) > 1.5
    return X, ys


def get(m: Any, old: str, new: str) -> Any:
    """An attribute by its name in either afford (BehaviourModel's, or AffordanceClassifier's)."""
    if hasattr(type(m), "fitted_from"):  # AffordanceClassifier: a linear one has no gamma_
        return vars(m).get(new)
    return getattr(m, old)


def summary(m: Any, X: np.ndarray) -> dict[str, Any]:
    kernel = m.kernel
    arrays = {"mean": get(m, "mean", "mean_"), "scale": get(m, "scale", "scale_"),
              "weights": get(m, "weights", "feature_importances_")}
    if kernel == "linear":
        arrays["coef"] = get(m, "coef", "coef_")
    else:
        arrays["support"] = get(m, "support", "support_vectors_")
        arrays["dual"] = get(m, "dual", "dual_coef_")
    calibration = get(m, "calibration", "calibration_")
    decision = m.decision_function(X[:5]) if hasattr(m, "decision_function") else m.decision(X[:5])
    return {"tau": m.tau, "C": m.C, "penalty": m.penalty, "kernel": kernel, "gamma": get(m, "gamma", "gamma_"),
            "relevant": [int(i) for i in get(m, "relevant", "relevant_")],
            "intercept": float(get(m, "intercept", "intercept_")), "calibration": list(calibration),
            "mirror_of": get(m, "mirror_of", "mirror_of_"),
            "cv_accuracy": [c["cv_accuracy"] for c in get(m, "cv_curve", "cv_curve_")],
            "sums": {k: float(np.sum(v)) for k, v in arrays.items()},
            "decision": [float(v) for v in decision]}


def learned() -> dict[str, Any]:
    X, ys = trials()
    mirror = Mirror.of(ys, FeatureLayout(*LAYOUT))
    out: dict[str, Any] = {}
    for kernel in ("linear", "rbf"):
        linear: dict[str, Any] = {}
        models = learn_behaviours(X, ys, cv=3, mirror=mirror, kernel=kernel, Cs=(0.01, 0.1), max_share=0.02,
                                  linear_models=linear if kernel == "rbf" else None)
        out[kernel] = {n: summary(m, X) for n, m in models.items()}
        if kernel == "rbf":
            out["rbf_linear"] = {n: summary(m, X) for n, m in linear.items()}
    return out


if __name__ == "__main__":
    print(json.dumps(learned(), indent=1))
