"""Matplotlib for afford's pictures: figures made without pyplot, so that drawing one never
changes the caller's backend (a notebook keeps its inline plots), and writing them to PNG."""

from __future__ import annotations

from pathlib import Path
from typing import Any


def subplots(*args: Any, figsize: tuple[float, float] | None = None, dpi: float | None = None,
             **kwargs: Any) -> tuple[Any, Any]:
    """A new ``matplotlib.figure.Figure`` and its axes (``Figure.subplots``'s arguments), held by
    no pyplot state."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=dpi)
    return fig, fig.subplots(*args, **kwargs)


def save_figure(fig: Any, path: str | Path, **savefig: Any) -> Path:
    """Writes the figure as a PNG (making its folder) and returns the path."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, **savefig)
    return out
