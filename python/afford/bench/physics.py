"""``afford bench physics``: ODE stepping cost of Kurt3D performing behaviours among objects,
beside the ``physbench.cpp`` anchor (a bare six-wheel robot in ODE) run in the same process tree."""

from __future__ import annotations

import math
import random
import re
from typing import Any

from afford._core import InterpenetrationError, RobotStart, World, WorldSpec, table_5_1
from afford.bench.anchors import build_anchor, find_anchors, run_anchor
from afford.bench.timing import best_of
from afford.objects import box, cylinder, lying_cylinder, sphere

OBJECT_COUNTS = (0, 10, 40)


def scene(n_objects: int, seed: int = 7) -> WorldSpec:
    """The anchors' scene: n objects of the four categories in turn, 20-40 cm, at random angles in
    the frontal +-90 deg and 0.5-2.0 m from the robot's centre, none overlapping another."""
    rng = random.Random(seed)
    spec = WorldSpec(robot=RobotStart())
    world = World(spec)
    makers = (
        lambda name, s, x, y, yaw: box(name, (s, s, s), x, y, yaw),
        lambda name, s, x, y, yaw: sphere(name, s, x, y, yaw),
        lambda name, s, x, y, yaw: cylinder(name, s, s, x, y, yaw),
        lambda name, s, x, y, yaw: lying_cylinder(name, s, s, x, y, yaw),
    )
    placed = 0
    while placed < n_objects:
        ang = (rng.random() - 0.5) * math.pi
        d = 0.5 + 1.5 * rng.random()
        s = 0.2 + 0.2 * rng.random()
        obj = makers[placed % 4](f"obj{placed}", s, d * math.cos(ang), d * math.sin(ang), rng.random() * math.pi)
        try:
            world.insert(obj)
        except InterpenetrationError:
            continue
        placed += 1
    return world.spec()


def measure_afford(repeats: int = 3) -> dict[str, Any]:
    """Milliseconds per behaviour and microseconds per substep for each object count, and trials per
    second for one trial (build the world, seven behaviours with resets) among 10 objects; one core."""
    behaviours = table_5_1()
    ms_per_behaviour: dict[str, float] = {}
    us_per_substep: dict[str, float] = {}
    for n in OBJECT_COUNTS:
        world = World(scene(n))
        for b in behaviours:  # calibrate the success criteria outside the timed region
            world.robot.criterion(b)

        def seven(world: World = world) -> None:
            for b in behaviours:
                world.robot.perform(b)
                world.reset()

        t = best_of(repeats, seven)
        substeps = sum(b.steps for b in behaviours) * world.physics.substeps
        ms_per_behaviour[str(n)] = 1e3 * t / len(behaviours)
        us_per_substep[str(n)] = 1e6 * t / substeps
    spec10 = scene(10)

    def trial() -> None:
        world = World(spec10)
        for b in behaviours:
            world.robot.perform(b)
            world.reset()

    trial()  # warm the calibration cache
    t_trial = best_of(repeats, trial)
    return {
        "ms_per_behaviour": ms_per_behaviour,
        "us_per_substep": us_per_substep,
        "substep_s": World(spec10).physics.dt,
        "trials_per_s": 1.0 / t_trial,
        "trial_objects": 10,
    }


_US = re.compile(r"([0-9.]+) us/step")
_MS = re.compile(r"= ([0-9.]+) ms")


def measure_anchor(anchors: str | None) -> dict[str, Any] | None:
    """The physbench anchor with 10 and 40 objects, at its own 5 ms step and at afford's 10 ms."""
    folder = find_anchors(anchors)
    if folder is None or not (folder / "physbench.cpp").is_file():
        return None
    binary = build_anchor(folder / "physbench.cpp", ["ode"])
    out: dict[str, Any] = {"source": str(folder / "physbench.cpp")}
    for dt in ("0.005", "0.01"):
        for n in ("10", "40"):
            text = run_anchor(binary, n, dt)
            us, ms = _US.search(text), _MS.search(text)
            if us is None or ms is None:
                raise RuntimeError(f"unexpected physbench output: {text!r}")
            out[f"dt_{dt}"] = out.get(f"dt_{dt}", {})
            out[f"dt_{dt}"][n] = {"us_per_step": float(us.group(1)), "ms_per_behaviour": float(ms.group(1))}
    return out


def run(repeats: int = 3, anchors: str | None = None) -> dict[str, Any]:
    """The whole suite: afford's figures, the anchor's, and their ratios."""
    result: dict[str, Any] = {"suite": "physics", **measure_afford(repeats)}
    anchor = measure_anchor(anchors)
    result["anchor"] = anchor
    if anchor is not None:
        same_step = anchor["dt_0.01"]
        # Cost per simulated step at the same step length: afford's full Kurt3D (base, bulk, six
        # wheels, scanner hinge, rounded composites) against the anchor's box-and-wheels robot.
        result["ratio_us_per_substep_vs_anchor"] = {
            n: result["us_per_substep"][n] / same_step[n]["us_per_step"] for n in ("10", "40")
        }
    return result


def format_result(r: dict[str, Any]) -> str:
    """A readable summary of run()."""
    lines = [f"physics: substep {r['substep_s'] * 1e3:.0f} ms, behaviours of 2.4-3.2 s simulated, one core"]
    lines.append(f"{'objects':>8s} {'ms/behaviour':>13s} {'us/substep':>11s} "
                 f"{'anchor us/step (10 ms)':>23s} {'ratio':>6s}")
    for n in r["ms_per_behaviour"]:
        anchor = r["anchor"]["dt_0.01"].get(n) if r.get("anchor") else None
        a = f"{anchor['us_per_step']:.1f}" if anchor else "-"
        ratio = f"{r['ratio_us_per_substep_vs_anchor'][n]:.2f}" if anchor else "-"
        lines.append(f"{n:>8s} {r['ms_per_behaviour'][n]:13.2f} {r['us_per_substep'][n]:11.1f} {a:>23s} {ratio:>6s}")
    lines.append(f"one trial (world build + 7 behaviours with resets, {r['trial_objects']} objects): "
                 f"{r['trials_per_s']:.1f} trials/s on one core")
    if not r.get("anchor"):
        lines.append("anchor not found (pass --anchors DIR or set AFFORD_ANCHORS): no side-by-side figure")
    return "\n".join(lines)
