"""``afford bench features``: milliseconds from a 720 x 720 scan to its 35,100 features, for the
whole vector and for 45 grids (as many as the thesis's move-forward behaviour needs, section 6.2),
beside the numpy implementation of the same definitions; one thread."""

from __future__ import annotations

from typing import Any

import numpy as np

from afford._core import ScannerConfig, extract_features, extract_grid_features
from afford.bench.numpy_features import features as numpy_features
from afford.bench.timing import best_of
from afford.worlds import load_world

# 45 grids, as many as the thesis's move-forward behaviour uses (its grids are not listed there): a
# band ahead, rows 13-15, columns 8-22. The cost is per grid, so which 45 hardly matters.
RELEVANT_GRIDS = [r * 30 + c for r in range(13, 16) for c in range(8, 23)]


def run(repeats: int = 3) -> dict[str, Any]:
    """Best of 10 x ``repeats`` calls for afford (milliseconds each: the least disturbed of many),
    one call of numpy."""
    image = load_world("complex_arena").robot.scan(ScannerConfig())
    ranges, alphas, betas = np.asarray(image.ranges), np.asarray(image.alphas), np.asarray(image.betas)
    full = best_of(10 * repeats, lambda: extract_features(image))
    relevant = best_of(10 * repeats, lambda: extract_grid_features(image, RELEVANT_GRIDS))
    numpy_s = best_of(1, lambda: numpy_features(ranges, alphas, betas, image.max_range))
    return {"suite": "features", "features": 35100, "relevant_grids": len(RELEVANT_GRIDS),
            "afford_full_ms": 1e3 * full, "afford_relevant_ms": 1e3 * relevant, "numpy_ms": 1e3 * numpy_s,
            "afford_vs_numpy": numpy_s / full}


def format_result(r: dict[str, Any]) -> str:
    return (f"features: full vector {r['afford_full_ms']:.1f} ms, {r['relevant_grids']} relevant grids "
            f"{r['afford_relevant_ms']:.2f} ms, numpy {r['numpy_ms']:.0f} ms ({r['afford_vs_numpy']:.0f}x); one thread")
