"""The report of ``afford navigate``: trajectories top-down, the MP4 video, and the tables of one
run and of several seeds."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford._core import ObjectSpec, Pose, RobotDescription
from afford.execution.navigation_run import NavigationRun
from afford.execution.navigator import MAX_STALL_SHARE
from afford.pictures.figures import save_figure, subplots
from afford.pictures.topdown import draw_run, footprint, robot_outline, wheel_trails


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
    if r.get("networks"):
        lines.append(f"the learned policy perceived success through the grid networks in {r['networks']}")
    return "\n".join(lines)
