"""``afford bench scan``: rays per second of afford's analytic caster, of its ODE backend (the
thesis's simulator's method) and of Embree (embreex, the same scene tessellated), on the anchors'
scene (ground plus 10 or 40 objects ahead, origin 0.47 m up, 720 x 720 rays of 8 m), one thread."""

from __future__ import annotations

import math
import re
from functools import partial
from typing import Any

import numpy as np
import numpy.typing as npt

from afford._core import Pose, ScanBackend, ScannerConfig, Shape, ShapeType, World, WorldSpec, scan
from afford.bench.anchors import build_anchor, find_anchors, run_anchor
from afford.bench.physics import scene
from afford.bench.timing import best_of

ORIGIN_Z = 0.47  # m, the anchors' scanner height


def _tessellate(shape: Shape, pose: Pose, segments: int = 32) -> npt.NDArray[np.float32]:
    """Triangles (n, 3, 3) of a primitive at `pose`: 12 for a box, UV meshes for the round ones."""
    d = shape.dims
    tris: list[list[list[float]]] = []
    if shape.type == ShapeType.BOX:
        h = np.asarray(d) / 2
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
        faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
        for a, b, c, e in faces:
            tris += [[corners[a], corners[b], corners[c]], [corners[a], corners[c], corners[e]]]
    else:
        r = d[0]
        half = d[1] / 2 if shape.type in (ShapeType.CYLINDER, ShapeType.CAPSULE) else 0.0
        ring = np.linspace(0, 2 * math.pi, segments + 1)
        if shape.type == ShapeType.CYLINDER:
            for a0, a1 in zip(ring[:-1], ring[1:], strict=True):
                p0, p1 = [r * math.cos(a0), r * math.sin(a0)], [r * math.cos(a1), r * math.sin(a1)]
                tris += [[[*p0, -half], [*p1, -half], [*p1, half]], [[*p0, -half], [*p1, half], [*p0, half]],
                         [[0, 0, half], [*p0, half], [*p1, half]], [[0, 0, -half], [*p1, -half], [*p0, -half]]]
        else:  # sphere, or capsule = sphere split at its equator and stretched by `half`
            lat = np.linspace(-math.pi / 2, math.pi / 2, segments // 2 + 1)

            def point(la: float, lo: float) -> list[float]:
                z = r * math.sin(la)
                return [r * math.cos(la) * math.cos(lo), r * math.cos(la) * math.sin(lo), z + math.copysign(half, z)]

            for l0, l1 in zip(lat[:-1], lat[1:], strict=True):
                for a0, a1 in zip(ring[:-1], ring[1:], strict=True):
                    tris += [[point(l0, a0), point(l0, a1), point(l1, a1)],
                             [point(l0, a0), point(l1, a1), point(l1, a0)]]
            if shape.type == ShapeType.CAPSULE:
                for a0, a1 in zip(ring[:-1], ring[1:], strict=True):
                    p0, p1 = [r * math.cos(a0), r * math.sin(a0)], [r * math.cos(a1), r * math.sin(a1)]
                    tris += [[[*p0, -half], [*p1, -half], [*p1, half]], [[*p0, -half], [*p1, half], [*p0, half]]]
    local = np.asarray(tris, dtype=np.float64)
    world = local @ pose.rotation_matrix().T + pose.position
    return np.asarray(world, dtype=np.float32)


def embree_scene(spec: WorldSpec) -> Any:
    """The ground (a 40 m square) and every object of the spec, tessellated, in an Embree scene."""
    from embreex import rtcore_scene as rtcs
    from embreex.mesh_construction import TriangleMesh

    meshes = [np.array([[[-20, -20, 0], [20, -20, 0], [20, 20, 0]], [[-20, -20, 0], [20, 20, 0], [-20, 20, 0]]],
                       dtype=np.float32)]
    for o in spec.objects:
        for s in o.shapes:
            meshes.append(_tessellate(s, o.pose.compose(s.offset)))
    embree = rtcs.EmbreeScene()
    TriangleMesh(embree, np.concatenate(meshes))
    return embree


def _directions(cfg: ScannerConfig) -> npt.NDArray[np.float32]:
    alphas = np.linspace(cfg.alpha_min, cfg.alpha_max, cfg.cols)
    betas = np.linspace(cfg.beta_min, cfg.beta_max, cfg.rows)
    A, B = np.meshgrid(alphas, betas)
    d = np.stack([np.sin(A) * np.cos(B), np.cos(A), -np.sin(A) * np.sin(B)], -1).reshape(-1, 3)
    return d.astype(np.float32)


_ANCHOR_LINES = {
    "ode_ms": re.compile(r"ODE\s+dSpaceCollide2: ([0-9.]+) s per"),
    "embree1_ms": re.compile(r"Embree rtcIntersect1 .*?: ([0-9.]+) s per"),
    "embree16_ms": re.compile(r"Embree rtcIntersect16 coherent .*?: ([0-9.]+) s per"),
}


def measure_anchor(anchors: str | None, object_counts: tuple[int, ...]) -> dict[str, Any] | None:
    """The raybench anchor (ODE, Embree per ray and Embree's coherent 16-ray packets, its own scene
    of the same make-up) for each object count; None without the anchors folder. Needs Embree 3
    (apt-get install libembree-dev); without it the reason is returned instead of figures."""
    folder = find_anchors(anchors)
    if folder is None or not (folder / "raybench.cpp").is_file():
        return None
    try:
        binary = build_anchor(folder / "raybench.cpp", ["ode"], link=("-lembree3",))
    except RuntimeError as e:
        return {"skipped": f"raybench did not build (Embree 3 comes from apt-get install libembree-dev): {e}"}
    out: dict[str, Any] = {"source": str(folder / "raybench.cpp")}
    for n in object_counts:
        text = run_anchor(binary, str(n))
        row = {}
        for key, pattern in _ANCHOR_LINES.items():
            m = pattern.search(text)
            if m is None:
                raise RuntimeError(f"unexpected raybench output (no {key}): {text!r}")
            row[key] = 1e3 * float(m.group(1))
        out[str(n)] = row
    return out


def run(repeats: int = 3, object_counts: tuple[int, ...] = (10, 40), anchors: str | None = None) -> dict[str, Any]:
    """ms per 720 x 720 scan for each backend and scene, with rays per second and ratios, beside the
    raybench anchor run in the same process tree."""
    cfg = ScannerConfig()
    cfg.noise_sigma = 0.0  # geometry only: the casters are compared, not the noise generator
    rays = cfg.rows * cfg.cols
    origin = Pose([0.0, 0.0, ORIGIN_Z])
    dirs = _directions(cfg)
    origins = np.zeros_like(dirs)
    origins[:, 2] = ORIGIN_Z
    out: dict[str, Any] = {"suite": "scan", "rays": rays, "threads": 1, "scenes": {}}
    try:
        import embreex  # noqa: F401

        have_embree = True
    except ImportError:
        have_embree = False
    for n in object_counts:
        spec = scene(n)
        spec.robot = None  # the anchors' scene: ground and objects only
        world = World(spec)
        afford_s = best_of(repeats, partial(scan, world, origin, cfg))
        ode_s = best_of(1, partial(scan, world, origin, cfg, ScanBackend.ODE))
        row: dict[str, Any] = {"afford_ms": 1e3 * afford_s, "ode_ms": 1e3 * ode_s,
                               "afford_mrays_per_s": rays / afford_s / 1e6, "ode_mrays_per_s": rays / ode_s / 1e6,
                               "afford_vs_ode": ode_s / afford_s}
        if have_embree:
            embree = embree_scene(spec)
            embree_s = best_of(repeats, partial(embree.run, origins, dirs, output=1))
            row.update({"embree_ms": 1e3 * embree_s, "embree_mrays_per_s": rays / embree_s / 1e6,
                        "afford_vs_embree": embree_s / afford_s})
        # The same scan with Kurt3D in the scene (its own parts are seen too, as in a real scan).
        with_robot = scene(n)
        robot_world = World(with_robot)
        row["afford_with_robot_ms"] = 1e3 * best_of(repeats, partial(robot_world.robot.scan, cfg))
        out["scenes"][str(n)] = row
    out["embree"] = "embreex (rtcIntersect1 per ray)" if have_embree else None
    anchor = measure_anchor(anchors, object_counts)
    out["anchor"] = anchor
    if anchor is not None and "skipped" not in anchor:
        for n, row in out["scenes"].items():
            a = anchor[n]
            row["anchor_embree16_ms"] = a["embree16_ms"]
            row["afford_vs_anchor_embree16"] = a["embree16_ms"] / row["afford_ms"]
            row["afford_vs_anchor_ode"] = a["ode_ms"] / row["afford_ms"]
    return out


def format_result(r: dict[str, Any]) -> str:
    lines = [f"scan: {r['rays']} rays of 8 m per scan, one thread (ms per scan; x = afford's speed-up)"]
    lines.append(f"{'objects':>8s} {'afford':>8s} {'ODE':>8s} {'Embree':>8s} {'vs ODE':>7s} {'vs Embree':>10s} "
                 f"{'afford+robot':>13s}")
    for n, s in r["scenes"].items():
        emb = f"{s['embree_ms']:8.1f}" if "embree_ms" in s else f"{'-':>8s}"
        vs_emb = f"{s['afford_vs_embree']:9.2f}x" if "afford_vs_embree" in s else f"{'-':>10s}"
        lines.append(f"{n:>8s} {s['afford_ms']:8.1f} {s['ode_ms']:8.1f} {emb} {s['afford_vs_ode']:6.1f}x {vs_emb} "
                     f"{s['afford_with_robot_ms']:13.1f}")
    anchor = r.get("anchor")
    if anchor is None:
        lines.append("anchor not found (pass --anchors DIR or set AFFORD_ANCHORS): no side-by-side figure")
    elif "skipped" in anchor:
        lines.append(f"anchor: {anchor['skipped'].splitlines()[0]}")
    else:
        lines.append("anchor raybench, same run (its own scene of the same make-up; ms per scan):")
        lines.append(f"{'objects':>8s} {'ODE':>8s} {'Embree1':>8s} {'Embree16':>9s} {'afford vs Embree16':>19s}")
        for n, s in r["scenes"].items():
            a = anchor[n]
            lines.append(f"{n:>8s} {a['ode_ms']:8.1f} {a['embree1_ms']:8.1f} {a['embree16_ms']:9.1f} "
                         f"{s['afford_vs_anchor_embree16']:18.2f}x")
    return "\n".join(lines)
