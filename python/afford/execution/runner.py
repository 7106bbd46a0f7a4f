"""What ``afford navigate`` runs (``navigate``, ``navigate_seeds``): navigation runs of the learned
policy and the baseline, and their pictures and videos (Figure 6.13): top-down trajectories with
wheel trails, side by side, and an MP4 of a run."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from afford._core import ScannerConfig
from afford._moved import moved
from afford.execution.navigation_run import NavigationRun
from afford.execution.navigator import BACK_OFF_M, MAX_STALL_SHARE
from afford.execution.policies import MIN_PROBABILITY
from afford.report import navigation as report  # the pictures and tables of what runs here


@dataclass(frozen=True)
class _Job:
    """One run of navigate: the learned policy ("learned") or the baseline ("baseline"), and
    navigate's settings of it."""

    policy: str
    model: str
    world: str
    steps: int
    seed: int
    heading_deg: float | None
    progress: bool
    bar_position: int | None = None
    online: bool = True
    min_probability: float | None = MIN_PROBABILITY
    back_off_m: float = BACK_OFF_M
    rule: str = "expected"
    networks: str | None = None  # a folder of grid networks perceiving success (NetworkPolicy), or the SVMs


def _navigation_run(job: _Job) -> NavigationRun:
    """One run of navigate (on a process of its own when two run)."""
    policy, seed, back_off_m = job.policy, job.seed, job.back_off_m
    from afford._core import World
    from afford.execution.motivation import Motivation
    from afford.execution.navigator import Navigator
    from afford.execution.network_policy import network_policy
    from afford.execution.policies import AffordancePolicy, ObstacleAvoidance, Policy
    from afford.learning import AffordanceModel
    from afford.worlds import load_world

    first = load_world(job.world)
    chosen: Policy
    if policy != "learned":
        chosen = ObstacleAvoidance()
    elif job.networks is not None:
        chosen = network_policy(job.networks, AffordanceModel.load(job.model), online=job.online)
    else:
        chosen = AffordancePolicy(AffordanceModel.load(job.model), online=job.online,
                                  min_probability=job.min_probability, rule=job.rule)
    motivation = Motivation.forward() if job.heading_deg is None else Motivation.towards(job.heading_deg)
    nav = Navigator(World(first.spec(), first.robot.description), chosen, motivation, seed=seed,
                    back_off_m=back_off_m if policy == "learned" else 0.0)
    return nav.navigate(job.steps, progress=job.progress, bar_position=job.bar_position)


def _networks_folder(model: str | Path, networks: str | Path | None, rule: str) -> str | None:
    """The folder of grid networks navigate's learned policy perceives success through (None: the
    SVMs), checked now (a folder without networks is named before any run)."""
    from afford.execution.network_policy import load_clean_networks, load_networks, model_networks

    if rule == "gate" and networks not in (None, "model"):
        raise ValueError("--networks perceives for the expected-progress rule; --rule gate thresholds the SVMs' "
                         "probabilities (give --no-networks or leave --networks out)")
    folder = None if rule == "gate" or networks is None else \
        (model_networks(model) if networks == "model" else Path(networks))
    if folder is None:
        return None
    load_networks(folder), load_clean_networks(folder)
    return str(folder)


def navigate(model: str | Path, world: str | Path, steps: int, out: str | Path, baseline: bool = False,
             seed: int = 0, heading_deg: float | None = 0.0, video: bool = True, progress: bool = True,
             online: bool = True, any_robot: bool = False, min_probability: float | None = MIN_PROBABILITY,
             back_off_m: float = BACK_OFF_M, rule: str = "expected",
             networks: str | Path | None = "model") -> dict[str, object]:
    """``afford navigate``: the learned policy (and, with ``baseline``, the obstacle-avoidance
    baseline from the same start) for ``steps`` steps in a world; writes trajectory.png,
    navigation.mp4 (and baseline.mp4), results.json and replay.json (what ``afford view`` shows);
    returns the results.

    ``heading_deg`` is the motivation's preferred world heading (None: straight on); ``online``
    lets the learned policy learn from its failed choices; ``rule`` is how it chooses (AffordancePolicy:
    "expected" progress, or "gate", the first behaviour whose calibrated probability is at least
    ``min_probability``; None: the SVM's sign) and ``back_off_m`` how far it
    backs off after a stall (Navigator; the baseline does not). ``networks``: a folder of grid
    networks (afford bench network --out) from which the expected-progress rule perceives success,
    with the model's clean models (NetworkPolicy); "model" (the default) the model's own
    ``networks/`` when it has some, as ``complex`` has, and its SVMs otherwise; None its SVMs
    (rule "gate" always asks the SVMs: it thresholds their calibrated probability). A model learned with
    another robot or scanner than the world's is refused unless ``any_robot``; the results then
    name what differs (``robot_mismatch``).

    Why so many parameters: each is an option of ``afford navigate`` with a default, independent
    of the others, given by name."""
    import json
    import os
    from concurrent.futures import ProcessPoolExecutor

    from afford.learning import AffordanceModel
    from afford.worlds import load_world

    learned = AffordanceModel.load(model)  # a bad model is named now, not after the baseline's run
    nets = _networks_folder(model, networks, rule)
    first = load_world(world)
    spec, robot = first.spec(), first.robot.description
    mismatch = learned.check_robot(robot, ScannerConfig(), allow=any_robot)
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    policies = ["learned", "baseline"] if baseline else ["learned"]
    jobs = [_Job(p, str(model), str(world), steps, seed, heading_deg, progress, k if baseline else None, online,
                 min_probability, back_off_m, rule, nets) for k, p in enumerate(policies)]
    if len(jobs) > 1 and (os.cpu_count() or 1) > 1:
        # The two runs share nothing: each on a process of its own.
        with ProcessPoolExecutor(max_workers=len(jobs)) as pool:
            runs = list(pool.map(_navigation_run, jobs))
    else:
        runs = [_navigation_run(job) for job in jobs]
    report.save_trajectories(folder / "trajectory.png", spec.objects, runs, robot)
    results: dict[str, object] = dict(runs[0].metrics())
    results.update({"model": str(model), "world": str(world), "seed": seed, "heading_deg": heading_deg,
                    "rule": rule, "min_probability": min_probability, "back_off_m": back_off_m,
                    "networks": nets, "robot_mismatch": mismatch})
    if video:
        report.save_video(folder / "navigation.mp4", spec.objects, runs[0], robot)
    if baseline:
        results["baseline"] = runs[1].metrics()
        if video:
            report.save_video(folder / "baseline.mp4", spec.objects, runs[1], robot)
    (folder / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    write_replay(folder / "replay.json", first, runs)
    return results


#: What replay.json holds (afford view RUN_DIR reads it).
REPLAY_SCHEMA = "afford.replay"


def write_replay(path: Path, world: Any, runs: Sequence[NavigationRun]) -> Path:
    """replay.json: the world as XML, the robot, and each run's per-control-step poses and decisions."""
    import json

    from afford._core import world_to_xml
    from afford.exploration.provenance import plain

    data = {"schema": REPLAY_SCHEMA, "schema_version": 1, "world_xml": str(world_to_xml(world.spec())),
            "robot": plain(world.robot.description), "runs": [r.replay() for r in runs]}
    path.write_text(json.dumps(data, separators=(",", ":")) + "\n")
    return path



def navigate_seeds(model: str | Path, world: str | Path, steps: int, out: str | Path, seeds: Sequence[int],
                   **kwargs: Any) -> dict[str, Any]:
    """``afford navigate --seeds``: navigate() with the baseline for each seed (into out/seed-N),
    and how the runs meet the goals: per seed progress beside the baseline's, the share of steps
    that were a failed afforded behaviour, stuck or not; results.json in out."""
    import json

    runs = {}
    for seed in seeds:
        r: Any = navigate(model, world, steps, Path(out) / f"seed-{seed}", baseline=True, seed=seed, **kwargs)
        b: Any = r["baseline"]
        runs[str(seed)] = {"progress_m": r["progress_m"], "baseline_progress_m": b["progress_m"],
                           "steps": r["steps"], "stalls": r["stalls"], "stall_share": r["stalls"] / r["steps"],
                           "repeated_wrong_predictions": r["repeated_wrong_predictions"],
                           "random_turns": r["random_turns"], "back_offs": r["back_offs"], "stuck": r["stuck"],
                           "baseline_stuck": b["stuck"]}
    from afford.resources import machine

    results = {"model": str(model), "world": str(world), "steps": steps, "seeds": list(seeds), "machine": machine(),
               "min_probability": kwargs.get("min_probability", MIN_PROBABILITY),
               "back_off_m": kwargs.get("back_off_m", BACK_OFF_M), "runs": runs,
               "goals": {"never_stuck": not any(r["stuck"] for r in runs.values()),
                         "max_stall_share": max(r["stall_share"] for r in runs.values()),
                         "stall_share_met": all(r["stall_share"] <= MAX_STALL_SHARE for r in runs.values()),
                         "beats_baseline_every_seed": all(r["progress_m"] > r["baseline_progress_m"]
                                                          for r in runs.values())}}
    Path(out).mkdir(parents=True, exist_ok=True)
    (Path(out) / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    return results


#: The names moved to afford.report.navigation (reports report; this module runs), importable from here
#: for one more release, with a DeprecationWarning.
_MOVED = (
    "save_trajectories", "save_video", "seeds_table", "format_results",
)
__getattr__ = moved(__name__, dict.fromkeys(_MOVED, "afford.report.navigation"))
