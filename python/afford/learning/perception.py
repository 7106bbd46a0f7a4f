"""Perception through a learned model (section 5.4): which grids, scan rows and features each
behaviour's SVM reads, what that saves at the thesis's three levels (section 6.2), and perceiving
only that part of a scan."""

from __future__ import annotations

import copy
from typing import TYPE_CHECKING, Any

import numpy as np

from afford._core import (
    FeatureKind,
    FeatureLayout,
    RangeImage,
    Robot,
    ScannerConfig,
    extract_features,
    extract_grid_features,
)

if TYPE_CHECKING:
    from afford.learning.classifier import AffordanceClassifier


class Perception:
    """What a model of several behaviours perceives; AffordanceModel's perceiving half. Needs
    ``behaviours`` (name -> AffordanceClassifier), ``layout`` and ``predict`` of the model."""

    behaviours: dict[str, AffordanceClassifier]
    clean: dict[str, AffordanceClassifier]
    layout: FeatureLayout

    def predict(self, features: Any) -> dict[str, Any]:  # pragma: no cover - AffordanceModel's
        raise NotImplementedError

    def predict_image(self, image: RangeImage) -> dict[str, bool]:
        """Afforded or not, per behaviour, from a range image."""
        out = self.predict(np.asarray(extract_features(image, self.layout)))
        return {name: bool(v[0]) for name, v in out.items()}

    def relevant_grids(self, behaviour: str, clean: bool = False) -> list[int]:
        """Grids (grid_row * grid_cols + grid_col) holding a relevant feature of the behaviour's
        success model (with ``clean``, of its clean model too, where it has one)."""
        cols = self.layout.grid_cols
        models = [self.behaviours[behaviour]] + ([self.clean[behaviour]] if clean and behaviour in self.clean else [])
        return sorted({(loc.grid_row * cols + loc.grid_col) for m in models
                       for loc in (self.layout.locate(int(i)) for i in m.relevant_)})

    def relevant_kinds(self, behaviour: str) -> dict[str, int]:
        """How many relevant features are distances, phi bins and theta bins."""
        kinds = {"distance": 0, "phi": 0, "theta": 0}
        for i in self.behaviours[behaviour].relevant_:
            k = self.layout.locate(int(i)).kind
            kinds["phi" if k == FeatureKind.PHI else "theta" if k == FeatureKind.THETA else "distance"] += 1
        return kinds

    def relevant_angles(self, behaviour: str) -> dict[str, list[list[float]]]:
        """The angle intervals (degrees) that the behaviour's relevant histogram bins cover, per
        channel: runs of adjacent relevant bins merged, e.g. {"phi": [[80, 180]], "theta": [[-20, 20]]}."""
        out: dict[str, list[list[float]]] = {}
        for channel, kind, span in (("phi", FeatureKind.PHI, 180.0), ("theta", FeatureKind.THETA, 360.0)):
            width = span / self.layout.bins
            bins = sorted({loc.bin for loc in (self.layout.locate(int(i)) for i in self.behaviours[behaviour].relevant_)
                           if loc.kind == kind})
            runs: list[list[float]] = []
            for b in bins:
                lo = self.layout.bin_low_deg(kind, b)
                if runs and abs(runs[-1][1] - lo) < 1e-9:
                    runs[-1][1] = lo + width
                else:
                    runs.append([lo, lo + width])
            out[channel] = runs
        return out

    def grids_needed(self, behaviours: list[str] | None = None, clean: bool = False) -> list[int]:
        """The union of the behaviours' relevant grids (all behaviours by default; with ``clean``,
        their clean models' too)."""
        names = behaviours if behaviours is not None else list(self.behaviours)
        return sorted(set().union(*(self.relevant_grids(b, clean) for b in names)))

    def scan_band(self, behaviours: list[str] | None = None, clean: bool = False) -> tuple[int, int]:
        """The beam rows [begin, end) of a full scan that the behaviours' relevant grids need (each
        grid row spans layout.beams_per_grid beam rows): the scanner's vertical range (sensor level)."""
        rows = [g // self.layout.grid_cols for g in self.grids_needed(behaviours, clean)]
        per = self.layout.beams_per_grid
        return min(rows) * per, (max(rows) + 1) * per

    def perceptual_economy(self, behaviour: str) -> dict[str, float]:
        """What the behaviour's perception saves at the thesis's three levels (section 6.2): the scan
        rows outside its band, the grids of that band it need not compute, and the features of its
        grids that the SVM does not read."""
        begin, end = self.scan_band([behaviour])
        per = self.layout.beams_per_grid
        total_rows = self.layout.grid_rows * per
        band_grids = (end - begin) // per * self.layout.grid_cols
        grids = len(self.relevant_grids(behaviour))
        on_grids = grids * self.layout.per_grid
        n = int(self.behaviours[behaviour].relevant_.size)
        return {"scan_rows": end - begin, "scan_saved": 1 - (end - begin) / total_rows,
                "grids": grids, "band_grids": band_grids, "grids_saved": 1 - grids / band_grids,
                "features": n, "features_on_grids": on_grids, "features_saved": 1 - n / on_grids}

    def predict_scan(self, robot: Robot, config: ScannerConfig | None = None,
                     behaviours: list[str] | None = None) -> dict[str, bool]:
        """Afforded or not, perceiving only what was learned relevant: the scanner sweeps only the
        behaviours' band, features are computed only on their grids, and only relevant features
        reach each SVM. Gives exactly what a full scan and full features would (same noise seed).
        """
        return self.perceive_scan(robot, config, behaviours)[0]

    def perceive_scan(self, robot: Robot, config: ScannerConfig | None = None,
                      behaviours: list[str] | None = None, clean: bool = False) -> tuple[dict[str, bool], Any]:
        """predict_scan's answers, and the feature vector they came from (scan_features)."""
        names = behaviours if behaviours is not None else list(self.behaviours)
        full = self.scan_features(robot, config, names, clean)
        return {name: bool(self.behaviours[name].predict(full[None])[0]) for name in names}, full

    def scan_features(self, robot: Robot, config: ScannerConfig | None = None,
                      behaviours: list[str] | None = None, clean: bool = False) -> Any:
        """The feature vector the behaviours decide from, perceiving only their band and grids (full
        layout size; the other grids 0; with ``clean``, the grids of their clean models too, so that
        the vector serves both), without deciding: for a caller that wants probabilities."""
        names = behaviours if behaviours is not None else list(self.behaviours)
        return scan_grids(robot, self.grids_needed(names, clean), self.layout, config)


def scan_grids(robot: Robot, grids: list[int], layout: FeatureLayout, config: ScannerConfig | None = None) -> Any:
    """The features of these grids only (the others 0, full layout size), from a scan of only the
    beam rows their grid rows span (``config``'s other settings and noise seed; default the
    scanner's)."""
    cfg = copy.copy(config) if config is not None else ScannerConfig()  # theirs is left as it was
    rows = [g // layout.grid_cols for g in grids]
    cfg.row_begin, cfg.row_end = min(rows) * layout.beams_per_grid, (max(rows) + 1) * layout.beams_per_grid
    image = robot.scan(cfg)
    values = np.asarray(extract_grid_features(image, grids, layout))
    per = layout.per_grid
    full = np.zeros(layout.size, dtype=np.float32)  # only the computed grids are filled
    for k, g in enumerate(grids):
        full[layout.grid_slice(g)] = values[k * per:(k + 1) * per]
    return full
