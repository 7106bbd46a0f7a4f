"""What ``afford experiment`` runs: the systematic sweeps (6.4), the apertures (6.6), the
generalisation cases (Table 6.4), body scaling and the success criterion's effect, with their
pictures and tables."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from afford._core import RobotDescription
from afford._moved import moved
from afford.experiments.sweeps import (
    aperture_sweep,
    critical_widths,
    run_sweep,
    systematic_sweeps,
)
from afford.learning import AffordanceModel
from afford.report import experiments as report  # the pictures and tables of what runs here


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
        report.save_sweep_picture(folder / f"{sweep.name}.png", r)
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
    report.save_aperture_picture(folder / "apertures.png", r, float(robot.extent()[1]))
    results = {"model": str(model), **widths, **r.to_json()}
    (folder / "results.json").write_text(json.dumps(results, indent=1) + "\n")
    return results


def generalisation(store: str | Path, out: str | Path, jobs: int = 1, seed: int = 0, progress: bool = True
                   ) -> dict[str, Any]:
    """Table 6.4 from a simple-environment store: results.json and the accuracy grid beside the thesis's."""
    from afford.experiments import generalisation as g
    from afford.exploration import Repository

    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    result = g.run(Repository.open(store), seed=seed, n_jobs=jobs, progress=progress)
    report.save_generalisation_picture(folder / "generalisation.png", result)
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


def criterion(store: str | Path, out: str | Path, fractions: list[float], progress: bool = True,
              **options: Any) -> dict[str, Any]:
    """The store relabelled at each fraction of the free-space displacement and each labelling
    learned (experiments.criterion.run, with its ``options``): results.json and criterion.png."""
    from afford.experiments import criterion as c
    from afford.exploration import Repository

    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    result = c.run(Repository.open(store), fractions, progress=progress, **options)
    (folder / "results.json").write_text(json.dumps(result, indent=1) + "\n")
    report.save_criterion_picture(folder / "criterion.png", result)
    return result


#: The names moved to afford.report.experiments (reports report; this module runs), importable from here
#: for one more release, with a DeprecationWarning.
_MOVED = (
    "save_sweep_picture", "save_aperture_picture", "format_systematic", "format_apertures",
)
__getattr__ = moved(__name__, dict.fromkeys(_MOVED, "afford.report.experiments"))
