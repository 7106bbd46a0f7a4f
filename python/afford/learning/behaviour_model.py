"""One behaviour's learned outcome, as a model file holds it: its relevant features (ReliefF, tau),
their standardisation, its SVM (linear: a weight per feature; RBF kernel: support vectors and dual
coefficients), the sigmoid that calibrates its decisions, and the corrections experience adds."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from afford.learning.classifier import rbf_kernel, sigmoid_probability

#: The SVM's kernels a model holds.
KERNELS = ("linear", "rbf")


@dataclass
class BehaviourModel:
    """One behaviour's learned perception: which features, and the SVM on them.

    A linear SVM decides by ``z @ coef + intercept`` on the standardised relevant features z; an
    RBF-kernel SVM by ``sum_i dual[i] * exp(-gamma * |z - support[i]|^2) + intercept`` over its
    support vectors (standardised too), and its ``coef`` is empty.
    """

    behaviour: str
    tau: float
    relevant: npt.NDArray[np.int64]        # feature indices (FeatureLayout order), ascending
    mean: npt.NDArray[np.float64]          # standardisation of the relevant features
    scale: npt.NDArray[np.float64]
    coef: npt.NDArray[np.float64]          # linear SVM on the standardised relevant features
    intercept: float
    weights: npt.NDArray[np.float64]       # ReliefF weights of every feature (training split)
    # tau, C, penalty, n_relevant, cv_accuracy of every candidate the cross-validation scored
    cv_curve: list[dict[str, Any]] = field(default_factory=list)
    penalty: str = "l2"                    # the SVM's
    C: float = 1.0
    # Platt's sigmoid of the decision, P(afforded) = 1 / (1 + exp(a f + b)), fitted on held-out
    # folds; None for a model of schema version 1, which predicts but has no probabilities.
    calibration: tuple[float, float] | None = None
    kernel: str = "linear"
    gamma: float | None = None                     # the RBF kernel's, per squared standardised unit
    support: npt.NDArray[np.float64] | None = None  # (m, n_relevant) support vectors, standardised
    dual: npt.NDArray[np.float64] | None = None     # (m,) their dual coefficients (label x alpha)

    # Experience from execution (update): scenes where the behaviour did otherwise than the SVM
    # said, as standardised relevant features (m, n), and each one's weight in the decision.
    corrections: npt.NDArray[np.float64] | None = None
    correction_weights: npt.NDArray[np.float64] | None = None
    # How near (RMS difference per standardised feature) a scene must be to a remembered one for
    # its correction to count fully: chosen between what a re-scan of the same place (other
    # noise) and the same place turned 10 degrees differ by, measured on the move-forward model
    # in the cluttered room, so that a re-scan keeps most of the correction and a turned scene
    # little of it.
    correction_radius: float = 0.45
    # The behaviour whose model this is the mirror image of (Mirror.model), if it is one: the file
    # then stores it as that reference, not as arrays of its own.
    mirror_of: str | None = None
    _support_norms: tuple[Any, npt.NDArray[np.float64]] | None = field(default=None, repr=False, compare=False)

    def _standardised(self, features: npt.NDArray[Any]) -> npt.NDArray[np.float64]:
        X = np.atleast_2d(np.asarray(features, dtype=np.float64))[:, self.relevant]
        return np.asarray((X - self.mean) / self.scale)

    def decision(self, features: npt.NDArray[Any]) -> npt.NDArray[np.float64]:
        """Signed distance to the SVM's hyperplane (> 0: afforded) for full feature vectors (n, d)
        or (d,), plus the corrections learned in execution near the scenes they came from."""
        X = self._standardised(features)
        f = self._svm(X)
        if self.corrections is not None and self.correction_weights is not None and len(self.corrections):
            d2 = ((X[:, None, :] - self.corrections[None, :, :]) ** 2).sum(axis=2)
            f = f + np.exp(-d2 / (2 * self.correction_radius ** 2 * X.shape[1])) @ self.correction_weights
        return np.asarray(f)

    def _svm(self, X: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """The SVM's decision on standardised relevant features (n, n_relevant)."""
        if self.kernel == "linear":
            return np.asarray(X @ self.coef + self.intercept)
        assert self.support is not None and self.dual is not None and self.gamma is not None
        if self._support_norms is None or self._support_norms[0] is not self.support:
            # |support_i|^2, once per support array: a scan's decision then costs one product.
            self._support_norms = (self.support, (self.support * self.support).sum(axis=1))
        return np.asarray(rbf_kernel(X, self.support, self.gamma, self._support_norms[1]) @ self.dual
                          + self.intercept)

    @property
    def n_support(self) -> int:
        """The RBF SVM's support vectors (0 for a linear one)."""
        return 0 if self.support is None else int(self.support.shape[0])

    def update(self, features: npt.NDArray[Any], afforded: bool) -> float:
        """Learns from one experience in execution: the features of the scan a behaviour was chosen
        on, and whether it then succeeded. Where the decision there was not already a margin of 1
        on the right side, a correction centred on this scene is added whose weight brings it to
        exactly that margin; it fades with the distance from the scene (a Gaussian of width
        correction_radius per standardised feature), so that the same mistake in the same place is
        not made again while the answers elsewhere stay what they were. The SVM itself is left as
        it was. Returns the new decision here.
        """
        x = self._standardised(features)
        y = 1.0 if afforded else -1.0
        f = float(self.decision(features)[0])
        if y * f < 1.0 - 1e-9:  # a margin short of 1 (not by rounding alone)
            self.corrections = x if self.corrections is None else np.vstack([self.corrections, x])
            prior = self.correction_weights if self.correction_weights is not None else np.zeros(0)
            self.correction_weights = np.append(prior, y - f)
        return float(self.decision(features)[0])

    def predict(self, features: npt.NDArray[Any]) -> npt.NDArray[np.bool_]:
        return np.asarray(self.decision(features) > 0)

    def probability(self, features: npt.NDArray[Any]) -> npt.NDArray[np.float64]:
        """The calibrated probability that the behaviour is afforded.

        Raises
        ------
        ValueError
            For a model without calibration (learned by an afford before schema version 2).
        """
        if self.calibration is None:
            raise ValueError(f"{self.behaviour}: the model holds no calibration (schema version 1): relearn it "
                             "for probabilities")
        return sigmoid_probability(self.decision(features), *self.calibration)

    def curve(self) -> list[dict[str, Any]]:
        """The cross-validated accuracy of the linear SVM against tau (Figures 6.3, 6.4): at the
        chosen penalty and C; for an RBF model, at the penalty and C of the best linear candidate
        (the search scores the linear form over the whole tau grid first)."""
        linear = [c for c in self.cv_curve if c.get("kernel", "linear") == "linear"]
        C, penalty = self.C, self.penalty
        if self.kernel != "linear" and linear:
            best = max(linear, key=lambda c: c["cv_accuracy"])
            C, penalty = best["C"], best.get("penalty", "l2")
        return sorted((c for c in linear if c.get("C", C) == C and c.get("penalty", penalty) == penalty),
                      key=lambda c: c["tau"])
