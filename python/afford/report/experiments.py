"""The reports of ``afford experiment``: the sweeps' and apertures' pictures and tables."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from afford.experiments.sweeps import (
    SweepResult,
    centimetres,
)
from afford.pictures.figures import save_figure, subplots


def save_sweep_picture(path: str | Path, result: SweepResult) -> Path:
    """Predicted beside true, in the thesis's marks: circles where the behaviour is afforded, filled
    squares where it is not; cells where the two differ are ringed in red on both panels."""
    s = result.sweep
    X, Y = np.meshgrid(s.x_values, s.y_values)
    fig, axes = subplots(1, 2, figsize=(9, 4), dpi=120, sharey=True)
    wrong = result.predicted != result.true
    for ax, grid, title in ((axes[0], result.predicted, "predicted"), (axes[1], result.true, "true (simulated)")):
        ax.plot(X[grid], Y[grid], "o", markerfacecolor="none", markeredgecolor="tab:green", markersize=7)
        ax.plot(X[~grid], Y[~grid], "s", color="0.15", markersize=6)
        ax.plot(X[wrong], Y[wrong], "o", markerfacecolor="none", markeredgecolor="tab:red", markersize=12)
        ax.set_title(f"{title}", fontsize=9)
        ax.set_xlabel(s.x_label)
    axes[0].set_ylabel(s.y_label)
    fig.suptitle(f"{s.name} (cf. Figure {s.figure}), {result.behaviour}: agreement {result.agreement:.0%}",
                 fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)


def save_aperture_picture(path: str | Path, result: SweepResult, robot_width: float) -> Path:
    """Predicted and true traversability against gap width, with the robot's width (Figure 6.17)."""
    w = np.asarray(result.sweep.x_values)
    fig, ax = subplots(figsize=(7, 3), dpi=120)
    ax.step(w * 100, result.true[0].astype(int) + 0.02, where="mid", label="true (simulated)", color="tab:blue")
    ax.step(w * 100, result.predicted[0].astype(int) - 0.02, where="mid", label="predicted", color="tab:orange")
    ax.axvline(robot_width * 100, color="0.3", linestyle="--", label=f"robot width {robot_width * 100:.0f} cm")
    ax.set_yticks([0, 1], ["not afforded", "afforded"])
    ax.set_xlabel("gap width (cm)")
    ax.set_title(f"{result.behaviour} through a gap between two boxes (cf. Figure 6.17)", fontsize=10)
    ax.legend(fontsize=8, loc="center right")
    fig.tight_layout()
    return save_figure(fig, path)


def format_systematic(r: dict[str, Any]) -> str:
    lines = [f"{'sweep':28s} {'figure':>7s} {'agreement':>10s} {'afforded (pred / true)':>24s}"]
    for name, s in r["sweeps"].items():
        p, t = np.asarray(s["predicted"]), np.asarray(s["true"])
        lines.append(f"{name:28s} {s['figure']:>7s} {s['agreement']:>10.0%} {f'{p.mean():.0%} / {t.mean():.0%}':>24s}")
    lines.append(f"{'all':28s} {'':>7s} {r['agreement']:>10.0%}")
    return "\n".join(lines)


def format_apertures(r: dict[str, Any]) -> str:
    cm = centimetres
    return (f"critical gap width: predicted {cm(r['critical_width_predicted_m'])}, "
            f"true {cm(r['critical_width_true_m'])}, robot width {cm(r['robot_width_m'])}; "
            f"agreement {r['agreement']:.0%} over {len(r['x_values'])} widths")
