"""What ``afford navigate`` runs (``navigate``, ``navigate_seeds``): navigation runs of the learned
policy and the baseline, and their pictures and videos (Figure 6.13): top-down trajectories with
wheel trails, side by side, and an MP4 of a run."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford._core import ObjectSpec, Pose, RobotDescription, ScannerConfig
from afford.execution.navigator import BACK_OFF_M, NavigationRun
from afford.execution.policies import MIN_PROBABILITY
from afford.figures import save_figure, subplots
from afford.topdown import draw_run, footprint, robot_outline, wheel_trails


def _end_poses(run: NavigationRun) -> dict[str, Pose]:
    return run.steps[-1].object_poses if run.steps else {}


def save_trajectories(path: str | Path, objects: Sequence[ObjectSpec], runs: Sequence[NavigationRun],
                      robot: RobotDescription) -> Path:
    """One panel per run, side by side, each titled with its distance, stalls, pushes and contacts."""
    fig, axes = subplots(1, len(runs), figsize=(6.2 * len(runs), 4.6), dpi=130, squeeze=False)
    xs = [float(o.pose.position[0]) for o in objects] or [0.0]
    ys = [float(o.pose.position[1]) for o in objects] or [0.0]
    for ax, run in zip(axes[0], runs, strict=True):
        m = run.metrics()
        title = (f"{run.policy}: {m['distance_m']:.1f} m in {m['steps']} steps, {m['stalls']} stalls, "
                 f"{m['pushed']} pushed, {m['blocking_contacts']} blocking contacts")
        draw_run(ax, objects, _end_poses(run), run.path(), robot, title, run.events())
        ax.set_xlim(min(xs) - 0.3, max(xs) + 0.3)
        ax.set_ylim(min(ys) - 0.3, max(ys) + 0.3)
    fig.tight_layout()
    return save_figure(fig, path)


def save_video(path: str | Path, objects: Sequence[ObjectSpec], run: NavigationRun, robot: RobotDescription,
               fps: int = 25, pixels_per_m: float = 80.0, every: int = 2) -> Path:
    """An MP4 of the run from above: the robot every ``every`` control steps with its wheel trails
    so far; objects drawn where they stood when the step began. Written with OpenCV.

    Raises
    ------
    RuntimeError
        When OpenCV cannot open an MP4 writer on this machine.
    """
    import cv2

    pts = np.concatenate([footprint(sh, o.pose) for o in objects for sh in o.shapes] + [run.path()[:, :2]])
    lo, hi = pts.min(0) - 0.3, pts.max(0) + 0.3
    w, h = (int(v) // 2 * 2 for v in (hi - lo) * pixels_per_m)  # even sizes for the codec

    def px(xy: np.ndarray) -> np.ndarray:
        q = (np.asarray(xy) - lo) * pixels_per_m
        return np.stack([q[..., 0], h - q[..., 1]], -1).astype(np.int32)

    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    writer = cv2.VideoWriter(str(out), cv2.VideoWriter.fourcc(*"mp4v"), fps, (w, h))
    if not writer.isOpened():
        raise RuntimeError(f"OpenCV could not open an MP4 writer for {out}")
    poses = {o.name: o.pose for o in objects}
    colours = {o.name: tuple(int(255 * c) for c in reversed(list(o.color))) for o in objects}  # BGR
    # The robot's pose in every frame, and the wheel trails through them, in pixels.
    frames = [(step, k) for step in run.steps for k in range(0, len(step.path), every)]
    if frames:
        left, right = (px(t) for t in wheel_trails(np.array([step.path[k] for step, k in frames]), robot))
    try:
        n = 0
        for step in run.steps:
            # The objects where they stood when the step began, drawn once for its frames.
            background = np.full((h, w, 3), 255, np.uint8)
            for o in objects:
                for sh in o.shapes:
                    cv2.fillPoly(background, [px(footprint(sh, poses.get(o.name, o.pose)))], colours[o.name])
            for k in range(0, len(step.path), every):
                frame = background.copy()
                n += 1
                for t in (left, right):
                    cv2.polylines(frame, [t[:n]], False, (180, 120, 30), 1, cv2.LINE_AA)
                x, y, yaw = step.path[k]
                cv2.polylines(frame, [px(robot_outline(x, y, yaw, robot))], True, (0, 0, 0), 2, cv2.LINE_AA)
                cv2.putText(frame, f"step {step.index}: {step.behaviour}", (8, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5,
                            (0, 0, 0), 1, cv2.LINE_AA)
                writer.write(frame)
            poses.update(step.object_poses)
    finally:
        writer.release()
    return out


def _navigation_run(policy: str, model: str, world: str, steps: int, seed: int, heading_deg: float | None,
                    progress: bool, bar_position: int | None = None, online: bool = True,
                    min_probability: float | None = MIN_PROBABILITY, back_off_m: float = BACK_OFF_M,
                    rule: str = "expected") -> NavigationRun:
    """One run of navigate: the learned policy ("learned") or the baseline ("baseline")."""
    from afford._core import World
    from afford.execution.motivation import Motivation
    from afford.execution.navigator import Navigator
    from afford.execution.policies import AffordancePolicy, ObstacleAvoidance, Policy
    from afford.learning import AffordanceModel
    from afford.worlds import load_world

    first = load_world(world)
    chosen: Policy = (AffordancePolicy(AffordanceModel.load(model), online=online, min_probability=min_probability,
                                       rule=rule) if policy == "learned" else ObstacleAvoidance())
    motivation = Motivation.forward() if heading_deg is None else Motivation.towards(heading_deg)
    nav = Navigator(World(first.spec(), first.robot.description), chosen, motivation, seed=seed,
                    back_off_m=back_off_m if policy == "learned" else 0.0)
    return nav.navigate(steps, progress=progress, bar_position=bar_position)


def navigate(model: str | Path, world: str | Path, steps: int, out: str | Path, baseline: bool = False,
             seed: int = 0, heading_deg: float | None = 0.0, video: bool = True, progress: bool = True,
             online: bool = True, any_robot: bool = False, min_probability: float | None = MIN_PROBABILITY,
             back_off_m: float = BACK_OFF_M, rule: str = "expected") -> dict[str, object]:
    """``afford navigate``: the learned policy (and, with ``baseline``, the obstacle-avoidance
    baseline from the same start) for ``steps`` steps in a world; writes trajectory.png,
    navigation.mp4 (and baseline.mp4), results.json and replay.json (what ``afford view`` shows);
    returns the results.

    ``heading_deg`` is the motivation's preferred world heading (None: straight on); ``online``
    lets the learned policy learn from its failed choices; ``rule`` is how it chooses (AffordancePolicy:
    "expected" progress, or "gate", the first behaviour whose calibrated probability is at least
    ``min_probability``; None: the SVM's sign) and ``back_off_m`` how far it
    backs off after a stall (Navigator; the baseline does not). A model learned with
    another robot or scanner than the world's is refused unless ``any_robot``; the results then
    name what differs (``robot_mismatch``)."""
    import json
    import os
    from concurrent.futures import ProcessPoolExecutor

    from afford.learning import AffordanceModel
    from afford.worlds import load_world

    learned = AffordanceModel.load(model)  # a bad model is named now, not after the baseline's run
    first = load_world(world)
    spec, robot = first.spec(), first.robot.description
    mismatch = learned.check_robot(robot, ScannerConfig(), allow=any_robot)
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    policies = ["learned", "baseline"] if baseline else ["learned"]
    jobs = [(p, str(model), str(world), steps, seed, heading_deg, progress, k if baseline else None, online,
             min_probability, back_off_m, rule) for k, p in enumerate(policies)]
    if len(jobs) > 1 and (os.cpu_count() or 1) > 1:
        # The two runs share nothing: each on a process of its own.
        with ProcessPoolExecutor(max_workers=len(jobs)) as pool:
            runs = list(pool.map(_navigation_run, *zip(*jobs, strict=True)))
    else:
        runs = [_navigation_run(*job) for job in jobs]
    save_trajectories(folder / "trajectory.png", spec.objects, runs, robot)
    results: dict[str, object] = dict(runs[0].metrics())
    results.update({"model": str(model), "world": str(world), "seed": seed, "heading_deg": heading_deg,
                    "rule": rule, "min_probability": min_probability, "back_off_m": back_off_m,
                    "robot_mismatch": mismatch})
    if video:
        save_video(folder / "navigation.mp4", spec.objects, runs[0], robot)
    if baseline:
        results["baseline"] = runs[1].metrics()
        if video:
            save_video(folder / "baseline.mp4", spec.objects, runs[1], robot)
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


#: The goals a navigation over several seeds is held to: never stuck, at most this share
#: of its steps a failed afforded behaviour, and more progress than the baseline on every seed.
MAX_STALL_SHARE = 0.10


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


def seeds_table(results: dict[str, Any]) -> str:
    """The README's navigation block: each seed's run beside the baseline, and the goals."""
    lines = [f"| seed ({results['steps']} steps) | progress along the room | baseline's progress | failed afforded "
             "behaviours | of them repeats | backing off | random turns | stuck |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for seed, r in results["runs"].items():
        lines.append(f"| {seed} | {r['progress_m']:.2f} m | {r['baseline_progress_m']:.2f} m | {r['stalls']} "
                     f"({r['stall_share']:.0%} of the steps) | {r['repeated_wrong_predictions']} | {r['back_offs']} | "
                     f"{r['random_turns']} | {'yes' if r['stuck'] else 'no'} |")
    g = results["goals"]
    p = results["min_probability"]
    lines.append("")
    acting = "on the SVM's sign" if p is None else f"from a calibrated probability of success of {p:g}"
    lines.append(f"Acting {acting} and backing off {results['back_off_m'] * 100:.0f} cm after a stall: never stuck: "
                 f"{'yes' if g['never_stuck'] else 'no'}; at most {g['max_stall_share']:.0%} of a run's steps a failed "
                 f"afforded behaviour (goal {MAX_STALL_SHARE:.0%}); more progress than the baseline on every seed: "
                 f"{'yes' if g['beats_baseline_every_seed'] else 'no'}."
                 + (f" Run on {m['cores']} cores of an {m['cpu']} ({m['date']})." if (m := results.get("machine"))
                    else ""))
    return "\n".join(lines)


def format_results(r: dict[str, object]) -> str:
    """The navigation figures as a small table, the baseline beside the learned policy."""
    keys = [("progress_m", "progress along the heading (m)"), ("distance_m", "distance travelled (m)"),
            ("steps", "steps"), ("stalls", "stalls after an afforded choice"),
            ("repeated_wrong_predictions", "of them repeating a mistake in its place"),
            ("online_updates", "online updates of the model"), ("random_turns", "random turns"),
            ("back_offs", "backing off after a stall"),
            ("pushed", "spheres and lying cylinders pushed"),
            ("blocking_contacts", "contacts with boxes, upright cylinders, walls"), ("stuck", "stuck at the end"),
            ("scan_rows_saved", "scan rows saved"), ("features_saved", "features saved")]
    cols: list[tuple[str, dict[str, object]]] = [("learned affordances", r)]
    if isinstance(r.get("baseline"), dict):
        cols.append(("obstacle avoidance", r["baseline"]))  # type: ignore[arg-type]

    def fmt(key: str, v: object) -> str:
        if v is None:
            return "-"
        if isinstance(v, float):
            return f"{v:.1%}" if key.endswith("_saved") else f"{v:.2f}"
        return str(v)

    lines = [f"{'':46s}" + "".join(f"{name:>22s}" for name, _ in cols)]
    for key, label in keys:
        lines.append(f"{label:46s}" + "".join(f"{fmt(key, m.get(key)):>22s}" for _, m in cols))
    return "\n".join(lines)
