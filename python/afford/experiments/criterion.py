"""The success criterion's effect (``afford experiment criterion``): a store's outcomes relabelled
at other fractions of the free-space displacement than the thesis's 80%, and each labelling
learned and tested the same way, so that a reader sees how much of the gap to the thesis's ~94%
the criterion explains.

A behaviour succeeds when the robot got at least ``fraction`` of the displacement the same
behaviour makes in free space (Robot.criterion; the lateral part only where free space moves it
sideways). Relabelling needs each outcome's displacement as the full simulation gives it: the
store's, where the behaviour was simulated to its end, and simulated again in full (no shortcuts)
where a physics shortcut cut it short (its ``remaining_reach`` or ``remaining_turn`` is not 0: the
displacement could still have changed). A store explored with ``--no-shortcuts`` needs no
re-simulation. Nothing here looks at an object's category: every label is the physics'.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from afford._core import RobotDescription, RobotStart, Shortcuts, World, WorldSpec, parse_world_xml, table_5_1
from afford.exploration import Repository

#: The fractions of the free-space displacement relabelled at (the thesis's is 0.8).
FRACTIONS: tuple[float, ...] = (0.5, 0.6, 0.7, 0.8, 0.9)
#: Trials a worker re-simulates per task (a task builds each trial's world once).
TRIALS_PER_TASK = 8


def check_fractions(fractions: Sequence[float], what: str = "fractions") -> list[float]:
    """The fractions as floats, each in (0, 1] of the free-space displacement (NaN is refused).

    Raises
    ------
    ValueError
        For none, or one outside (0, 1], naming ``what`` (the option or argument they came from).
    """
    values = [float(f) for f in fractions]
    if not values or any(not 0 < f <= 1 for f in values):  # NaN fails too
        raise ValueError(f"{what} must each be in (0, 1] (of the free-space displacement), got {list(fractions)}")
    return values


def store_robot(repo: Repository) -> RobotDescription:
    """The robot whose trials the store holds (its recorded description), which relabelling and
    simulating again must use: another robot's free-space displacements are other ones.

    Raises
    ------
    ValueError
        When the store's robot fields do not make a RobotDescription of this afford.
    """
    from afford.exploration.provenance import robot_from_plain

    robot = robot_from_plain(repo.attrs.get("robot"))
    if robot is None:
        raise ValueError(f"{repo.path}: its robot's fields do not make a RobotDescription of this afford")
    return robot


def _resimulate(environments: Sequence[str], wanted: Sequence[Sequence[int]], behaviours: Sequence[str],
                robot: RobotDescription, physics_seed: int) -> list[list[tuple[float, float]]]:
    """A worker's task: in each trial's world, the wanted behaviours (indices into ``behaviours``)
    simulated in full, each from the trial's start; their (longitudinal, lateral) displacements (m)."""
    by_name = {b.name: b for b in table_5_1()}
    out = []
    for xml, which in zip(environments, wanted, strict=True):
        spec = parse_world_xml(xml, "trial.xml")
        spec.physics.seed = physics_seed
        world = World(spec, robot)
        row = []
        for k in which:
            o = world.robot.perform(by_name[behaviours[k]], Shortcuts())
            world.reset()
            row.append((float(o.longitudinal), float(o.lateral)))
        out.append(row)
    return out


def full_displacements(repo: Repository, trials: npt.ArrayLike, workers: int | None = None, progress: bool = True,
                       robot: RobotDescription | None = None
                       ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """Every outcome's (longitudinal, lateral) displacement (m), (n, behaviours) each, as the full
    simulation gives it, and which outcomes were simulated again for it (a shortcut had cut them),
    with ``robot`` (default: the store's own, store_robot).

    Raises
    ------
    ValueError
        For a store explored with shortcuts that keeps no ``remaining_reach`` (an afford before
        it was recorded: which outcomes were cut is unknown), or whose robot is not one this
        afford can build.
    """
    from concurrent.futures import ProcessPoolExecutor

    from tqdm import tqdm

    from afford.resources import die_with_parent

    config = repo.attrs["trial_config"]
    shortcuts = bool(config.get("shortcuts", True))
    if shortcuts and "remaining_reach" not in repo.array_names():
        raise ValueError(f"{repo.path} was explored with shortcuts and keeps no remaining_reach (an afford before it "
                         "was recorded): which outcomes a shortcut cut short is unknown; explore the store again, or "
                         "with --no-shortcuts")
    idx = np.asarray(trials, dtype=np.int64)
    lon = np.asarray(repo.read("longitudinal", idx), dtype=np.float64)
    lat = np.asarray(repo.read("lateral", idx), dtype=np.float64)
    cut = np.zeros(lon.shape, dtype=bool)
    if shortcuts:
        cut = (np.asarray(repo.read("remaining_reach", idx)) > 0) | (np.asarray(repo.read("remaining_turn", idx)) > 0)
    rows = np.flatnonzero(cut.any(axis=1))
    if rows.size:
        robot = robot if robot is not None else store_robot(repo)
        envs = [str(e) for e in repo.read("environments", idx[rows])]
        wanted = [np.flatnonzero(cut[r]).tolist() for r in rows]
        names, seed = repo.behaviour_names, int(config.get("physics_seed", 0))
        tasks = [(envs[i:i + TRIALS_PER_TASK], wanted[i:i + TRIALS_PER_TASK], names, robot, seed)
                 for i in range(0, len(rows), TRIALS_PER_TASK)]
        bar = tqdm(total=int(cut.sum()), desc="criterion: cut outcomes simulated in full", unit="outcome",
                   disable=not progress)
        n_workers = max(1, min(workers or os.cpu_count() or 1, len(tasks)))
        with ProcessPoolExecutor(max_workers=n_workers, initializer=die_with_parent, initargs=(os.getpid(),)) as pool:
            for t, done in enumerate(pool.map(_resimulate, *zip(*tasks, strict=True))):
                for r, which, row in zip(rows[t * TRIALS_PER_TASK:], wanted[t * TRIALS_PER_TASK:], done, strict=False):
                    for k, (dl, dlat) in zip(which, row, strict=True):
                        lon[r, k], lat[r, k] = dl, dlat
                    bar.update(len(which))
        bar.close()
    return lon, lat, cut


def relabel(longitudinal: npt.ArrayLike, lateral: npt.ArrayLike, behaviours: Sequence[str], fraction: float,
            robot: RobotDescription | None = None) -> npt.NDArray[np.bool_]:
    """Each outcome's success (n, behaviours) under the criterion at ``fraction`` of the free-space
    displacement, for this robot (default Kurt3D): Robot.criterion and SuccessCriterion.met, the
    definition the trials themselves were judged by.

    Raises
    ------
    ValueError
        For a fraction outside (0, 1], or displacements not (n, behaviours).
    """
    lon, lat = np.asarray(longitudinal, dtype=np.float64), np.asarray(lateral, dtype=np.float64)
    if lon.shape != lat.shape or lon.ndim != 2 or lon.shape[1] != len(behaviours):
        raise ValueError(f"displacements must be (n, {len(behaviours)}) each, got {lon.shape} and {lat.shape}")
    world = World(WorldSpec(robot=RobotStart()), robot or RobotDescription.kurt3d())
    world.robot.success_fraction = fraction  # ValueError outside (0, 1]
    by_name = {b.name: b for b in table_5_1()}
    out = np.zeros(lon.shape, dtype=bool)
    for k, name in enumerate(behaviours):
        c = world.robot.criterion(by_name[name])
        out[:, k] = [c.met(a, b) for a, b in zip(lon[:, k].tolist(), lat[:, k].tolist(), strict=True)]
    return out


def _scores(models: dict[str, Any], Xt: npt.NDArray[Any], yt: npt.NDArray[np.bool_], names: Sequence[str],
            y: npt.NDArray[np.bool_]) -> dict[str, dict[str, float]]:
    """Per behaviour: held-out accuracy, balanced accuracy, the test trials' success rate (the
    base rate), the majority baseline (the training trials' majority) and the features kept."""
    from sklearn.metrics import balanced_accuracy_score

    out = {}
    for k, name in enumerate(names):
        pred = models[name].predict(Xt)
        majority = bool(y[:, k].mean() >= 0.5)
        out[name] = {"accuracy": float(np.mean(pred == yt[:, k])),
                     "balanced_accuracy": float(balanced_accuracy_score(yt[:, k], pred)),
                     "base_rate": float(yt[:, k].mean()), "majority_baseline": float(np.mean(yt[:, k] == majority)),
                     "n_relevant": int(models[name].relevant_.size)}
    return out


def run(repo: Repository, fractions: Sequence[float] = FRACTIONS, n_train: int = 2000, n_test: int | None = 1000,
        seed: int = 0, mirror: bool = True, workers: int | None = None, progress: bool = True,
        **settings: Any) -> dict[str, Any]:
    """Relabels the split's outcomes at each fraction and learns each labelling (the search of
    ``afford learn``: SearchConfig's ``settings``, its kernel by default DEFAULT_KERNEL, whose
    linear SVMs are tested beside it), held-out accuracy and balanced accuracy beside the base
    rates; and how the relabelling at the store's own fraction agrees with its stored labels.

    Raises
    ------
    ValueError
        For a fraction outside (0, 1], a split the store cannot give, a store full_displacements
        or store_robot refuses, or a labelling that cannot be learned (a behaviour that always or never succeeds
        on the training trials).
    """
    import time

    from afford.learning.grid import DEFAULT_KERNEL, SearchConfig
    from afford.learning.search import learn_behaviours
    from afford.learning.symmetry import Mirror

    fractions = check_fractions(fractions)
    t = time.perf_counter()
    names, robot = repo.behaviour_names, store_robot(repo)
    train, test = repo.split(n_train, n_test, seed=seed)
    split = np.concatenate([train, test])
    lon, lat, cut = full_displacements(repo, split, workers=workers, progress=progress, robot=robot)
    resimulation_s = time.perf_counter() - t
    features, successes = repo.datasets(names, split)  # one read of the split, checked
    X, Xt = features[:len(train)], features[len(train):]
    stored = np.column_stack([successes[n] for n in names])
    config = SearchConfig(**{"kernel": DEFAULT_KERNEL, "seed": seed, **settings,
                             "mirror": Mirror.of(names, scanner=repo.attrs.get("scanner")) if mirror else None})
    store_fraction = World(WorldSpec(robot=RobotStart()), robot).robot.success_fraction
    again = relabel(lon, lat, names, store_fraction, robot)
    by_fraction = []
    for f in fractions:
        labels = relabel(lon, lat, names, f, robot)
        y, yt = labels[:len(train)], labels[len(train):]
        linear: dict[str, Any] = {}
        models = learn_behaviours(X, {n: y[:, k] for k, n in enumerate(names)}, config, progress=progress,
                                  linear_models=linear if config.kernel != "linear" else None)
        row: dict[str, Any] = {"fraction": f, "behaviours": _scores(models, Xt, yt, names, y)}
        if linear:
            row["linear"] = _scores(linear, Xt, yt, names, y)
        for key in ("accuracy", "balanced_accuracy", "base_rate"):
            row[f"mean_{key}"] = float(np.mean([b[key] for b in row["behaviours"].values()]))
        by_fraction.append(row)
    # The stored labels against the relabelling at their own fraction: where the full simulation and
    # a shortcut disagreed, and (from float32 displacements) outcomes on the threshold itself.
    agreement: dict[str, float | None] = {"all": float(np.mean(again == stored))}
    for part, mask in (("simulated_to_the_end", ~cut), ("resimulated", cut)):
        agreement[part] = float(np.mean(again[mask] == stored[mask])) if mask.any() else None
    return {"schema": "afford.criterion", "schema_version": 1, "store": str(repo.path), "trials": len(repo),
            "train": int(len(train)), "test": int(len(test)), "seed": seed, "kernel": config.kernel,
            "mirror": mirror, "behaviours": names, "store_fraction": store_fraction,
            "outcomes": int(cut.size), "resimulated": int(cut.sum()), "agreement_at_store_fraction": agreement,
            "fractions": by_fraction, "resimulation_s": resimulation_s, "seconds": time.perf_counter() - t}
