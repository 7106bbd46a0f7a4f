"""What ``afford experiment`` runs: the systematic sweeps (6.4), the apertures (6.6), the
generalisation cases (Table 6.4) and body scaling, with their pictures and tables."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from afford._core import RobotDescription
from afford.experiments.sweeps import (
    SweepResult,
    aperture_sweep,
    centimetres,
    critical_widths,
    run_sweep,
    systematic_sweeps,
)
from afford.figures import save_figure, subplots
from afford.learning import AffordanceModel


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


def _learned_for(model: str | Path, robot: RobotDescription, any_robot: bool) -> AffordanceModel:
    """The model, refused (unless ``any_robot``) when it was learned with another robot or scanner
    than the one the sweeps simulate: its features and outcomes would mean other things."""
    from afford._core import ScannerConfig

    learned = AffordanceModel.load(model)
    learned.check_robot(robot, ScannerConfig(), allow=any_robot)
    return learned


def systematic(model: str | Path, out: str | Path, size: int = 9, progress: bool = True,
               any_robot: bool = False) -> dict[str, Any]:
    """Every sweep of section 6.4 for move-forward, simulated with Kurt3D: a picture each and
    results.json. A model of another robot is refused unless ``any_robot``."""
    learned = _learned_for(model, RobotDescription.kurt3d(), any_robot)
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    results: dict[str, Any] = {"model": str(model), "sweeps": {}}
    for sweep in systematic_sweeps(size):
        r = run_sweep(learned, sweep, progress=progress)
        save_sweep_picture(folder / f"{sweep.name}.png", r)
        results["sweeps"][sweep.name] = r.to_json()
    cells = [np.asarray(r["predicted"]) == np.asarray(r["true"]) for r in results["sweeps"].values()]
    results["agreement"] = float(np.mean(np.concatenate([c.reshape(-1) for c in cells])))
    (folder / "results.json").write_text(json.dumps(results, indent=1) + "\n")
    return results


def apertures(model: str | Path, out: str | Path, robot: RobotDescription | None = None, progress: bool = True,
              any_robot: bool = False) -> dict[str, Any]:
    """The gap sweep: predicted and true critical widths against the robot's width (default
    Kurt3D). A model learned with another robot is refused unless ``any_robot``."""
    robot = robot if robot is not None else RobotDescription.kurt3d()
    learned = _learned_for(model, robot, any_robot)
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    r = run_sweep(learned, aperture_sweep(), robot=robot, progress=progress)
    widths = critical_widths(r, robot)
    save_aperture_picture(folder / "apertures.png", r, float(robot.extent()[1]))
    results = {"model": str(model), **widths, **r.to_json()}
    (folder / "results.json").write_text(json.dumps(results, indent=1) + "\n")
    return results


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


def generalisation(store: str | Path, out: str | Path, jobs: int = 1, seed: int = 0, progress: bool = True
                   ) -> dict[str, Any]:
    """Table 6.4 from a simple-environment store: results.json and the accuracy grid beside the thesis's."""
    from afford.experiments import generalisation as g
    from afford.exploration import Repository

    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    result = g.run(Repository.open(store), seed=seed, n_jobs=jobs, progress=progress)
    g.save_picture(folder / "generalisation.png", result)
    (folder / "results.json").write_text(json.dumps(result, indent=1) + "\n")
    return result


def body_scaling(out: str | Path, scales: list[float], trials: int, workers: int | None, jobs: int, seed: int = 0,
                 progress: bool = True, stores: dict[float, str | Path] | None = None) -> dict[str, Any]:
    """Each width scale explores (or reuses an offered store, see body_scaling.run), learns
    move-forward and faces the gaps; results.json and body_scaling.png."""
    from afford.experiments import body_scaling as b

    result = b.run(out, scales, trials=trials, seed=seed, workers=workers, jobs=jobs, progress=progress,
                   stores=stores)
    (Path(out) / "results.json").write_text(json.dumps(result, indent=1) + "\n")
    return result
