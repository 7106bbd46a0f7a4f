"""Body scaling: does the perceived critical aperture scale with the body? (What no peer shows;
the body-scaled pi-numbers of the thesis's chapter 2: Warren's stair climbers, the aperture ratio.)

For robots of other widths (Kurt3D scaled across, every other length kept), each learns move-forward
from scratch in the complex environment (its own exploration, its own ReliefF and SVM), then faces
the gap sweep of Figure 6.17. The widths at which the gap is predicted and truly passable are set
against the body's width; if affordances are body-scaled, their ratio stays the same.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford._core import RobotDescription
from afford._moved import moved
from afford.experiments.sweeps import aperture_sweep, critical_widths, run_sweep
from afford.exploration import EnvironmentConfig, Repository, TrialConfig, run_trials
from afford.learning import AffordanceModel, learn_behaviour

#: Gap widths tried (m): 15-90 cm in 2.5 cm steps, wide enough for a 1.4x Kurt3D.
WIDTHS = [round(0.15 + 0.025 * k, 4) for k in range(31)]


def robot_of_width(scale: float) -> RobotDescription:
    """Kurt3D with every lateral length (body, wheels, track, scanner) multiplied by ``scale``
    (Kurt3D itself at 1)."""
    kurt3d = RobotDescription.kurt3d()
    return kurt3d if scale == 1.0 else kurt3d.scaled(1.0, scale, 1.0)


def reusable(store: str | Path, robot: RobotDescription, trials: int, seed: int) -> bool:
    """Whether an exploration store holds this experiment's trials 0 .. trials - 1 for ``robot``:
    trials of the same provenance (robot, complex environment, run seed, physics, scanner,
    shortcuts, afford version) whatever behaviours they try besides move-forward, and those trials
    committed. Each behaviour starts from the same reset world, so their move-forward outcomes
    are the ones a run of move-forward alone records."""
    repo = Repository.open(store)
    return (not repo.differences(_trial_config(), seed, robot, behaviours=False)
            and "move-forward" in repo.behaviour_names and set(range(trials)) <= set(repo.committed().tolist()))


def _trial_config() -> TrialConfig:
    """The trials of this experiment: the complex environment, move-forward alone."""
    return TrialConfig(EnvironmentConfig.complex(), behaviours=("move-forward",))


def run(out: str | Path, scales: Sequence[float] = (0.7, 1.0, 1.4), trials: int = 1000, seed: int = 0,
        workers: int | None = None, jobs: int = 1, cv: int = 5, progress: bool = True,
        stores: Mapping[float, str | Path] | None = None) -> dict[str, Any]:
    """Explores, learns and sweeps the gap for each width scale; stores go to out/width_<s>.zarr
    (resumed when present), the models to out/width_<s>/. Trials try move-forward alone: it is
    the only behaviour learned.

    ``stores`` offers existing exploration stores by scale (the complex run of ``afford reproduce``
    for 1.0, say): one that holds this experiment's trials (see reusable) is learned from instead
    of exploring them again.

    Why so many parameters: the experiment's sizes (scales, trials, cv) and the run's own settings
    (seed, workers, jobs, progress, stores), each a keyword with a default, as ``afford
    experiment body-scaling`` passes them.
    """
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    rows = []
    for s in scales:
        robot = robot_of_width(s)
        offered = (stores or {}).get(s)
        if offered is not None and reusable(offered, robot, trials, seed):
            store, source = Path(offered), "reused"
        else:
            store, source = folder / f"width_{s:g}.zarr", "explored"
            run_trials(_trial_config(), trials, seed=seed, out=store, robot=robot, workers=workers, progress=progress)
        repo = Repository.open(store)
        X, y = repo.dataset("move-forward", range(trials))
        m = learn_behaviour(X, y, "move-forward", cv=cv, n_jobs=jobs, seed=seed)
        # The robot and scanner it learned with (as afford learn records them), so that navigating
        # the standard Kurt3D with it is refused (AffordanceModel.check_robot).
        model = AffordanceModel({"move-forward": m}, info={"robot_width_scale": s, "trials": trials,
                                                           "store": str(store), "robot": repo.attrs["robot"],
                                                           "scanner": repo.attrs["scanner"]})
        model.save(folder / f"width_{s:g}")
        r = run_sweep(model, aperture_sweep(WIDTHS), robot=robot, progress=progress)
        widths = critical_widths(r, robot)
        width = float(robot.extent()[1])
        pred, true = widths["critical_width_predicted_m"], widths["critical_width_true_m"]
        rows.append({"scale": s, "body_width_m": width, "critical_width_predicted_m": pred,
                     "critical_width_true_m": true, "agreement": r.agreement,
                     "ratio_predicted": None if pred is None else pred / width,
                     "ratio_true": None if true is None else true / width,
                     "n_relevant": int(m.relevant_.size), "train_success_rate": float(np.mean(y)),
                     "trials_from": source,
                     "predicted": r.predicted[0].astype(int).tolist(), "true": r.true[0].astype(int).tolist()})
    result = {"widths_m": WIDTHS, "trials": trials, "robots": rows}
    from afford.report.experiments import save_body_scaling_picture

    save_body_scaling_picture(folder / "body_scaling.png", result)
    return result


#: The reports moved to afford.report.experiments (reports report; this module runs), importable from
#: here for one more release, with a DeprecationWarning.
_MOVED = {"format_table": "format_body_scaling", "save_picture": "save_body_scaling_picture"}
__getattr__ = moved(__name__, {old: f"afford.report.experiments:{new}" for old, new in _MOVED.items()})
