"""Top-down pictures of worlds and robot paths (world frame: x forward at the start, y left; metres)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt

from afford._core import ObjectSpec, Outcome, Pose, RobotDescription, Shape, ShapeType, SweptFootprint
from afford.pictures.figures import save_figure, subplots

FloatArray = npt.NDArray[np.float64]


def _hull(points: FloatArray) -> FloatArray:
    """Convex hull of 2-D points (Andrew's monotone chain), counter-clockwise."""
    pts = sorted(map(tuple, np.round(points, 12)))
    if len(pts) < 3:
        return np.array(pts)

    def cross(o: tuple[float, ...], a: tuple[float, ...], b: tuple[float, ...]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, ...]] = []
    upper: list[tuple[float, ...]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def footprint(shape: Shape, owner: Pose) -> FloatArray:
    """The shape's outline projected on the ground, as an (n, 2) polygon in the world frame."""
    pose = owner.compose(shape.offset)
    R, c = pose.rotation_matrix(), pose.position
    d = shape.dims
    ring = np.linspace(0, 2 * math.pi, 48, endpoint=False)
    if shape.type == ShapeType.BOX:
        signs = (-0.5, 0.5)
        local = np.array([[sx * d[0], sy * d[1], sz * d[2]] for sx in signs for sy in signs for sz in signs])
    elif shape.type == ShapeType.SPHERE:
        local = d[0] * np.stack([np.cos(ring), np.sin(ring), 0 * ring], 1)
        return np.asarray((c + local)[:, :2], dtype=np.float64)
    else:  # cylinder or capsule: both end circles (a capsule's caps add a sphere's outline at each end)
        r, half = d[0], d[1] / 2
        circle = r * np.stack([np.cos(ring), np.sin(ring), 0 * ring], 1)
        local = np.concatenate([circle + [0, 0, -half], circle + [0, 0, half]])
        if shape.type == ShapeType.CAPSULE:
            world_ends = [c + R @ np.array([0, 0, s * half]) for s in (-1, 1)]
            caps = np.concatenate([e[:2] + r * np.stack([np.cos(ring), np.sin(ring)], 1) for e in world_ends])
            return _hull(np.concatenate([(c + local @ R.T)[:, :2], caps]))
    return _hull((c + local @ R.T)[:, :2])


def robot_outline(x: float, y: float, yaw: float, robot: RobotDescription) -> FloatArray:
    """The robot's footprint rectangle at (x, y, yaw): (4, 2) corners, front left first."""
    return np.asarray(SweptFootprint.of(robot, np.array([[x, y, yaw]])).corners(0), dtype=np.float64)


def draw_paths(ax: object, objects: Sequence[ObjectSpec], outcomes: Sequence[Outcome], robot: RobotDescription,
               title: str) -> None:
    """Objects (filled with their colour), the robot at the start, and each outcome's path and end
    pose: solid green where the behaviour succeeded, dashed red where it did not."""
    from matplotlib.axes import Axes
    from matplotlib.patches import Polygon

    assert isinstance(ax, Axes)
    for o in objects:
        for shape in o.shapes:
            ax.add_patch(Polygon(footprint(shape, o.pose), closed=True, facecolor=tuple(o.color), edgecolor="0.2",
                                 linewidth=0.6, alpha=0.85))
    ax.add_patch(Polygon(robot_outline(0, 0, 0, robot), closed=True, facecolor="0.85", edgecolor="black"))
    for out in outcomes:
        path = out.path
        colour, style = ("tab:green", "-") if out.success else ("tab:red", "--")
        ax.plot(path[:, 0], path[:, 1], style, color=colour, linewidth=1.6)
        x, y, yaw = (float(v) for v in path[-1])
        ax.add_patch(Polygon(robot_outline(x, y, yaw, robot), closed=True, fill=False, edgecolor=colour,
                             linestyle=style, linewidth=0.8))
        ax.annotate(out.behaviour.replace("turn-", ""), (x, y), fontsize=6, ha="center", va="center")
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(True, linewidth=0.3)


def save_behaviour_picture(path: str | Path, free: Sequence[Outcome], in_world: Sequence[Outcome],
                           objects: Sequence[ObjectSpec], robot: RobotDescription, world_name: str) -> Path:
    """Two panels side by side, as Figure 5.1 of the thesis and its counterpart among objects."""
    fig, axes = subplots(1, 2, figsize=(11, 5.2), dpi=130)
    draw_paths(axes[0], [], free, robot, "the seven behaviours in free space (cf. Figure 5.1)")
    draw_paths(axes[1], objects, in_world, robot, f"from the same start in {world_name}")
    for ax in axes:
        ax.set_xlim(-0.5, 2.0)
        ax.set_ylim(-1.25, 1.25)
    fig.tight_layout()
    return save_figure(fig, path)


def wheel_trails(path: FloatArray, robot: RobotDescription) -> tuple[FloatArray, FloatArray]:
    """The left and right wheels' ground tracks of a body path (n, 3) x, y, yaw: the path shifted by
    half the wheel track to either side."""
    half = robot.wheel_track / 2
    side = np.stack([-np.sin(path[:, 2]), np.cos(path[:, 2])], 1) * half
    return path[:, :2] + side, path[:, :2] - side


def draw_run(ax: object, objects: Sequence[ObjectSpec], end_poses: dict[str, Pose], path: FloatArray,
             robot: RobotDescription, title: str, events: Sequence[tuple[float, float, str]] = ()) -> None:
    """A navigation run from above (Figure 6.13): each object where it started (dotted outline) and
    where it ended (filled), the wheel trails, and marked events (x, y, kind) with kind "stall" or
    "random-turn"."""
    from matplotlib.axes import Axes
    from matplotlib.patches import Polygon

    assert isinstance(ax, Axes)
    for o in objects:
        end = end_poses.get(o.name, o.pose)
        moved = np.linalg.norm(np.asarray(end.position)[:2] - np.asarray(o.pose.position)[:2]) > 0.01
        for shape in o.shapes:
            if moved:
                ax.add_patch(Polygon(footprint(shape, o.pose), closed=True, fill=False, edgecolor="0.4",
                                     linestyle=":", linewidth=0.7))
            ax.add_patch(Polygon(footprint(shape, end), closed=True, facecolor=tuple(o.color), edgecolor="0.2",
                                 linewidth=0.6, alpha=0.9))
    left, right = wheel_trails(path, robot)
    for trail in (left, right):
        ax.plot(trail[:, 0], trail[:, 1], "-", color="tab:blue", linewidth=0.8)
    x0, y0, yaw0 = path[0]
    ax.add_patch(Polygon(robot_outline(x0, y0, yaw0, robot), closed=True, facecolor="0.85", edgecolor="black"))
    x1, y1, yaw1 = path[-1]
    ax.add_patch(Polygon(robot_outline(x1, y1, yaw1, robot), closed=True, fill=False, edgecolor="tab:blue"))
    marks = {"stall": ("o", "tab:red", "stalled"), "random-turn": ("x", "black", "random turn")}
    for kind, (marker, colour, name) in marks.items():
        pts = np.array([(x, y) for x, y, k in events if k == kind]).reshape(-1, 2)
        if len(pts):
            ax.plot(pts[:, 0], pts[:, 1], marker, color=colour, markersize=5, linestyle="none", label=name)
    if events:
        ax.legend(loc="upper right", fontsize=7)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
