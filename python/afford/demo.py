"""``afford demo``: the seven behaviours of Table 5.1, each from the same start, in one world."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from afford._core import Outcome, Robot, World, table_5_1
from afford.worlds import load_world, world_path


@dataclass(frozen=True)
class BehaviourRow:
    """One behaviour's line of the demo table. Displacements in metres in the start frame
    (x forward, y left); turns in degrees, counter-clockwise positive."""

    behaviour: str
    v_left: float
    v_right: float
    steps: int
    thesis_d1: float
    thesis_d2_left: float  # Table 5.1's d2 in afford's sign (left positive)
    free_longitudinal: float
    free_lateral: float
    free_turn_deg: float
    required_longitudinal: float
    required_lateral: float
    longitudinal: float
    lateral: float
    turn_deg: float
    touched: tuple[str, ...]
    success: bool


def perform_all(world: World) -> tuple[list[Outcome], list[Outcome]]:
    """Free-space outcomes and outcomes in `world` of every behaviour of Table 5.1, each from the
    world's home state (reset in between)."""
    free, here = [], []
    for b in table_5_1():
        free.append(world.robot.free_space_outcome(b))
        here.append(world.robot.perform(b))
        world.reset()
    return free, here


def behaviour_rows(world: World, outcomes: tuple[list[Outcome], list[Outcome]] | None = None) -> list[BehaviourRow]:
    """The demo table's rows: Table 5.1, free space, the calibrated criterion and what happened here."""
    robot: Robot = world.robot
    free_all, here_all = outcomes if outcomes is not None else perform_all(world)
    rows = []
    for b, free, out in zip(table_5_1(), free_all, here_all, strict=True):
        crit = robot.criterion(b)
        rows.append(BehaviourRow(
            behaviour=b.name, v_left=b.v_left, v_right=b.v_right, steps=b.steps,
            thesis_d1=b.thesis_d1, thesis_d2_left=-b.thesis_d2 + 0.0,
            free_longitudinal=free.longitudinal, free_lateral=free.lateral,
            free_turn_deg=math.degrees(free.heading_change),
            required_longitudinal=crit.min_longitudinal, required_lateral=crit.min_lateral,
            longitudinal=out.longitudinal, lateral=out.lateral, turn_deg=math.degrees(out.heading_change),
            touched=tuple(out.touched), success=out.success,
        ))
    return rows


def format_table(rows: list[BehaviourRow]) -> str:
    """The rows as a fixed-width text table."""
    head = (
        f"{'behaviour':18s} {'V_l':>5s} {'V_r':>5s} {'t':>3s} | {'Table 5.1':^11s} | {'free space':^17s} |"
        f" {'required':^11s} | {'in this world':^17s} | {'success':7s} touched\n"
        f"{'':18s} {'m/s':>5s} {'m/s':>5s} {'80ms':>3s} | {'d1':>5s} {'d2':>5s} | {'dx':>5s} {'dy':>5s} {'turn':>5s} |"
        f" {'dx':>5s} {'dy':>5s} | {'dx':>5s} {'dy':>5s} {'turn':>5s} |"
    )
    lines = [head, "-" * len(head.splitlines()[0])]
    for r in rows:
        lines.append(
            f"{r.behaviour:18s} {r.v_left:5.2f} {r.v_right:5.2f} {r.steps:3d} |"
            f" {r.thesis_d1:5.2f} {r.thesis_d2_left:+5.2f} |"
            f" {r.free_longitudinal:5.2f} {r.free_lateral:+5.2f} {r.free_turn_deg:+5.0f} |"
            f" {r.required_longitudinal:5.2f} {r.required_lateral:+5.2f} |"
            f" {r.longitudinal:5.2f} {r.lateral:+5.2f} {r.turn_deg:+5.0f} |"
            f" {'yes' if r.success else 'no':7s} {', '.join(r.touched) or '-'}"
        )
    return "\n".join(lines)


def run_demo(world_name: str = "complex_arena", picture: str | Path | None = None) -> tuple[str, list[BehaviourRow]]:
    """Loads a world, performs the seven behaviours and returns the report text and the rows; with
    `picture`, also draws their paths top-down beside the free-space ones (PNG)."""
    path: Path = world_path(world_name)
    world = load_world(path)
    outcomes = perform_all(world)
    rows = behaviour_rows(world, outcomes)
    if picture is not None:
        from afford.pictures.topdown import save_behaviour_picture

        save_behaviour_picture(picture, outcomes[0], outcomes[1], world.spec().objects, world.robot.description,
                               path.name)
    n = len(world.names())
    succeeded = sum(r.success for r in rows)
    text = "\n".join([
        "afford demo: Kurt3D performs the seven behaviours of Table 5.1, each from the same start,",
        f"in {path.name} ({n} objects). Success is judged from the displacement alone: at least",
        f"{world.robot.success_fraction:.0%} of what the behaviour achieves in free space (d2 is shown left-positive;",
        "the thesis writes left as negative).",
        "",
        format_table(rows),
        "",
        f"{succeeded} of {len(rows)} behaviours afforded here; the physics decided each one.",
    ] + ([f"paths drawn in {picture}"] if picture is not None else []))
    return text, rows


def rows_as_json(rows: list[BehaviourRow]) -> list[dict[str, object]]:
    """The rows as JSON-ready dictionaries."""
    return [asdict(r) for r in rows]


def markdown_table(rows: list[dict[str, Any]]) -> str:
    """The README's Table 5.1 block, from ``afford behaviours --json`` (rows_as_json): each
    behaviour's wheel speeds and steps, its free-space displacement (lateral left-positive) beside
    the thesis's d1, d2 (its sign turned to left-positive)."""
    lines = ["| behaviour | V_l, V_r (m/s) | steps | afford dx, dy (m) | Table 5.1 d1, d2 (m) |",
             "| --- | --- | --- | --- | --- |"]
    for r in rows:
        lines.append(f"| {r['behaviour']} | {r['v_left']:.2f}, {r['v_right']:.2f} | {r['steps']} | "
                     f"{r['free_longitudinal']:.2f}, {r['free_lateral']:+.2f} | "
                     f"{r['thesis_d1']:.2f}, {r['thesis_d2_left']:+.2f} |")
    return "\n".join(lines).replace("+-", "-")
