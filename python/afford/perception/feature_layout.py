"""The feature layout as data, for the files that record which layout their features follow."""

from __future__ import annotations

from afford._core import FeatureLayout


def layout_json(layout: FeatureLayout | None = None) -> dict[str, int]:
    """A layout's defining numbers (default: FeatureLayout()), as stores and models record them."""
    layout = layout if layout is not None else FeatureLayout()
    return {"grid_rows": layout.grid_rows, "grid_cols": layout.grid_cols, "bins": layout.bins,
            "pixels_per_grid": layout.pixels_per_grid, "size": layout.size}
