"""Triangle meshes of what afford simulates, for the 3-D views: each core shape (box, sphere,
cylinder, rounded prism) at its pose, an object from its spec, the robot from its collision solids
(Robot.parts). Frames: the world's (metres; z up)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np
import numpy.typing as npt

from afford._core import (
    ObjectSpec,
    Pose,
    Shape,
    ShapeType,
    World,
)

Mesh = tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]  # vertices (n, 3), triangles (m, 3)


def _ring(radius: float, z: float, n: int) -> npt.NDArray[np.float64]:
    a = np.linspace(0, 2 * math.pi, n, endpoint=False)
    return np.column_stack([radius * np.cos(a), radius * np.sin(a), np.full(n, z)])


def _box(h: npt.NDArray[np.float64]) -> Mesh:
    v = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=np.float64) * h
    f = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    return v, f


def _revolved(profile: Sequence[tuple[float, float]], n: int, poles: tuple[float, float] | None = None) -> Mesh:
    """A solid of revolution about local z from (radius, z) profile points, bottom to top, closed by
    a vertex on the axis at each end (at ``poles``' heights, else flat at the end rings')."""
    rings = [_ring(r, z, n) for r, z in profile]
    low, high = poles if poles is not None else (profile[0][1], profile[-1][1])
    v = np.vstack(rings + [np.array([[0, 0, low], [0, 0, high]])])
    faces = []
    for k in range(len(rings) - 1):
        for i in range(n):
            a, b = k * n + i, k * n + (i + 1) % n
            faces += [[a, b, b + n], [a, b + n, a + n]]
    bottom, top = len(rings) * n, len(rings) * n + 1
    for i in range(n):
        faces += [[bottom, (i + 1) % n, i], [top, (len(rings) - 1) * n + i, (len(rings) - 1) * n + (i + 1) % n]]
    return v, np.array(faces)


def shape_mesh(shape: Shape, pose: Pose, segments: int = 24) -> Mesh:
    """Triangles of a primitive placed at ``pose`` (its offset already applied by the caller)."""
    d = np.asarray(shape.dims, dtype=np.float64)
    if shape.type == ShapeType.BOX:
        v, f = _box(d / 2)
    elif shape.type == ShapeType.SPHERE:
        rows = max(4, segments // 2)
        profile = [(d[0] * math.sin(math.pi * k / rows), -d[0] * math.cos(math.pi * k / rows))
                   for k in range(1, rows)]
        v, f = _revolved(profile, segments, (-d[0], d[0]))
    elif shape.type == ShapeType.CYLINDER:
        v, f = _revolved([(d[0], -d[1] / 2), (d[0], d[1] / 2)], segments)
    else:  # capsule: a cylinder with hemispherical caps
        q = max(2, segments // 6)
        low = [(d[0] * math.sin(math.pi / 2 * k / q), -d[1] / 2 - d[0] * math.cos(math.pi / 2 * k / q))
               for k in range(1, q + 1)]
        high = [(r, -z) for r, z in reversed(low)]
        v, f = _revolved(low + high, segments, (-d[1] / 2 - d[0], d[1] / 2 + d[0]))
    return _moved(v, pose), f


def _moved(v: npt.NDArray[np.float64], pose: Pose) -> npt.NDArray[np.float64]:
    """Vertices of a frame carried into its parent by ``pose``."""
    return np.asarray(v @ np.asarray(pose.rotation_matrix()).T + np.asarray(pose.position), dtype=np.float64)


def pose_of_row(row: Sequence[float]) -> Pose:
    """A recorded pose row (x, y, z, qw, qx, qy, qz) as a Pose."""
    return Pose(tuple(row[:3]), tuple(row[3:7]))


def merge(meshes: Iterable[Mesh]) -> Mesh:
    vs, fs, n = [], [], 0
    for v, f in meshes:
        vs.append(v)
        fs.append(f + n)
        n += len(v)
    if not vs:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    return np.vstack(vs), np.vstack(fs)


def object_mesh(spec: ObjectSpec, pose: Pose | None = None) -> Mesh:
    """An object's shapes as one mesh, at its spec's pose (or ``pose``)."""
    at = pose if pose is not None else spec.pose
    return merge(shape_mesh(s, at.compose(s.offset)) for s in spec.shapes)


def robot_meshes(world: World, segments: int = 24) -> dict[str, Mesh]:
    """The robot's solids by part ("body", "wheel", "scanner"), in the robot frame."""
    to_robot = world.robot.pose().inverse()
    parts: dict[str, list[Mesh]] = {}
    for p in world.robot.parts():
        parts.setdefault(p.part, []).append(shape_mesh(p.shape, to_robot.compose(p.shape.offset), segments))
    return {k: merge(v) for k, v in parts.items()}


def placed(vertices: npt.NDArray[np.float64], row: Sequence[float]) -> npt.NDArray[np.float32]:
    """Robot-frame vertices at a recorded pose row, as float32 (what a frame carries: plotly writes
    numpy arrays as packed binary)."""
    return np.asarray(_moved(vertices, pose_of_row(row)), dtype=np.float32)
