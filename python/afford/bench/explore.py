"""``afford bench explore``: complex exploration trials per second on this machine's cores, where
the time of a trial goes, and how often the physics shortcuts change a behaviour's outcome.

The agreement check runs the same trials three ways: with the shortcuts, in full, and in full with
another seed of ODE's solver (which only reorders its constraints). The last pair measures how
often the simulation itself flips an outcome under a perturbation that small; the shortcuts cannot
be expected to agree better than that."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from afford._core import RobotDescription, WorldSpec, parse_world_xml, table_5_1
from afford.exploration import TrialConfig, TrialResult, run_trials
from afford.resources import default_workers

#: The plain-ODE floor's program (built and run as the anchors are: afford.bench.anchors).
FLOOR_SOURCE = Path(__file__).with_name("ode_floor.cpp")
#: The goal for afford's time per trial over its plain-ODE floor's (physics, scan and features).
GOAL_FLOOR_RATIO = 1.3
_SHAPE_CODES = {"box": 0, "sphere": 1, "cylinder": 2, "capsule": 3}


def floor_input(trials: list[TrialResult], robot: RobotDescription | None = None) -> str:
    """The floor program's input for these trials: the physics settings, the robot as one box on
    its wheels, and per trial its objects and the ODE steps afford simulated for it (its behaviours'
    simulated control steps times the substeps of each)."""
    r = robot or RobotDescription.kurt3d()
    ph = parse_world_xml(trials[0].environment_xml, "trial").physics if trials else WorldSpec().physics
    lines = [f"physics {ph.dt} {ph.solver_iterations} {ph.erp} {ph.cfm} {ph.contact_erp} {ph.contact_cfm} "
             f"{ph.ground_friction} {ph.max_contacts}",
             f"robot {r.base.length} {r.base.width} {r.base.height + r.bulk.height} {r.base.bottom} "
             f"{r.total_mass() - 2 * len(r.wheel_x) * r.wheel_mass} {r.wheel_radius} {r.wheel_width} {r.wheel_mass} "
             f"{r.wheel_track} {r.max_wheel_speed} {r.max_side_torque / len(r.wheel_x)} {r.wheel_friction} "
             f"{len(r.wheel_x)} " + " ".join(str(x) for x in r.wheel_x)]
    for t in trials:
        spec = parse_world_xml(t.environment_xml, f"trial {t.index}")
        steps = int(np.sum(t.simulated_steps)) * spec.physics.substeps
        lines.append(f"scene {steps} {len(spec.objects)}")
        for o in spec.objects:
            mass = 0.0 if o.fixed else (o.mass if o.mass > 0 else o.density * o.volume())
            lines.append(f"object {mass} {o.friction} " + " ".join(map(str, [*o.pose.position, *o.pose.orientation]))
                         + f" {len(o.shapes)}")
            lines += [f"shape {_SHAPE_CODES[str(sh.type.name).lower()]} " + " ".join(map(str, [
                *sh.dims, *sh.offset.position, *sh.offset.orientation])) for sh in o.shapes]
    return "\n".join(lines) + "\n"


def run_floor(*texts: str) -> tuple[int, float, float]:
    """The floor program (built on first use, as the anchors are) on each of ``texts``
    (floor_input's format), one process each, all at once, each on one thread: the ODE steps they
    took, their seconds summed, and the robot's final x (m) in the last scene of the last text.

    Raises
    ------
    RuntimeError
        When g++ or ODE's headers are missing (build_anchor's message), or the program refuses
        its input (its message).
    """
    import subprocess

    from afford.bench.anchors import build_anchor

    binary = build_anchor(FLOOR_SOURCE, ["ode"])
    procs = [subprocess.Popen([str(binary)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True, env={"OMP_NUM_THREADS": "1"}) for _ in texts]
    outs = [p.communicate(text, timeout=1200) for p, text in zip(procs, texts, strict=True)]
    steps, seconds, x = 0, 0.0, 0.0
    for p, (out, err) in zip(procs, outs, strict=True):
        if p.returncode != 0:
            raise RuntimeError(err.strip() or f"{FLOOR_SOURCE.name} exited {p.returncode}")
        words = out.split()
        steps, seconds, x = steps + int(words[1]), seconds + float(words[3]), float(words[5])
    return steps, seconds, x


def floor(trials: list[TrialResult], workers: int = 1) -> dict[str, Any]:
    """The plain-ODE floor of these trials: their ODE steps stepped in bare ODE worlds of the same
    geometry (ode_floor.cpp), on ``workers`` processes at once as the trials ran (so that both
    share the cores alike), plus afford's own scan and features of each trial as measured; beside
    afford's time per trial in a worker, the ratio of the two."""
    parts = [trials[k::workers] for k in range(workers) if trials[k::workers]]
    steps, seconds, _ = run_floor(*(floor_input(p) for p in parts))
    n = len(trials)
    physics_ms = 1e3 * seconds / n
    perception_ms = 1e3 * float(np.mean([t.seconds["scan"] + t.seconds["features"] for t in trials]))
    afford_ms = 1e3 * float(np.mean([sum(t.seconds.values()) for t in trials]))
    return {"ode_steps_per_trial": steps / n, "physics_ms_per_trial": physics_ms, "workers": len(parts),
            "us_per_ode_step": 1e6 * seconds / steps if steps else None,
            "scan_and_features_ms_per_trial": perception_ms, "floor_ms_per_trial": physics_ms + perception_ms,
            "afford_ms_per_trial": afford_ms, "ratio": afford_ms / (physics_ms + perception_ms),
            "goal_ratio": GOAL_FLOOR_RATIO}


#: Trials timed by default: at 64 the workers' start and a few long trials move the rate by 10-15%
#: (the same quiet machine: 43 trials/s at 64, 49-50 at 600 and 1,000); 600 take about 15 s on 2 cores.
TRIALS = 600


def _collect(config: TrialConfig, n: int, seed: int, workers: int, progress: bool) -> tuple[list[TrialResult], Any]:
    results: list[TrialResult] = []
    summary = run_trials(config, n, seed=seed, workers=workers, progress=progress, on_result=results.append)
    results.sort(key=lambda r: r.index)
    return results, summary


def run(trials: int = TRIALS, workers: int | None = None, agreement: int = 0, seed: int = 0,
        progress: bool = False, with_floor: bool = True, repeats: int = 1) -> dict[str, Any]:
    """Trials per second (complex environment, shortcuts on) and the time per stage; with
    ``with_floor``, the same trials' plain-ODE floor (:func:`floor`) and afford's ratio to it, in
    the same run; with `agreement` > 0, outcome agreement of the shortcuts over that many trials.

    With ``repeats`` > 1 the same trials run that many times, each followed by its floor, and the
    fastest is reported (as the other suites keep their best time: on a shared machine a slower
    run measures the neighbours); every repeat's rate and ratio are kept (``repeats``)."""
    if repeats < 1:
        raise ValueError(f"repeats must be at least 1, got {repeats}")
    workers = workers if workers is not None else default_workers()
    config = TrialConfig()
    runs = []
    for _ in range(repeats):
        results, summary = _collect(config, trials, seed, workers, progress)
        runs.append((summary.ran / summary.wall_s, results, summary, floor(results, workers) if with_floor else None))
    rate, results, summary, best_floor = max(runs, key=lambda r: r[0])
    stages = list(results[0].seconds)
    per_stage = {k: 1e3 * float(np.mean([r.seconds[k] for r in results])) for k in stages}
    out: dict[str, Any] = {
        "suite": "explore", "environment": "complex", "trials": trials, "workers": workers,
        "trials_per_s": rate, "wall_s": summary.wall_s,
        "ms_per_trial_in_a_worker": per_stage, "ms_per_trial_total": float(sum(per_stage.values())),
        "simulated_step_fraction": float(np.mean([r.simulated_steps.sum() for r in results])
                                         / sum(b.steps for b in table_5_1())),
        "goal_trials_per_s": 40.0,  # the goal: 10,000 trials in about 4 minutes
        "repeats": [{"trials_per_s": r[0], **({"floor_ratio": r[3]["ratio"]} if r[3] else {})} for r in runs],
    }
    if best_floor is not None:
        out["floor"] = best_floor
    if agreement > 0:
        fast, _ = _collect(config, agreement, seed + 1, workers, progress)
        full, _ = _collect(TrialConfig(shortcuts=False), agreement, seed + 1, workers, progress)
        other, _ = _collect(TrialConfig(shortcuts=False, physics_seed=1), agreement, seed + 1, workers, progress)
        s_fast = np.stack([r.success for r in fast])
        s_full = np.stack([r.success for r in full])
        s_other = np.stack([r.success for r in other])
        names = [b.name for b in table_5_1()]
        out["agreement"] = {
            "trials": agreement, "outcomes": int(s_full.size),
            "shortcuts_vs_full": float(np.mean(s_fast == s_full)),
            "full_vs_full_other_solver_seed": float(np.mean(s_other == s_full)),
            "shortcuts_vs_full_per_behaviour": {n: float(np.mean(s_fast[:, k] == s_full[:, k]))
                                                for k, n in enumerate(names)},
            "goal": 0.99,  # the shortcuts agree with the full simulation as often as a reseeded solver
        }
    return out


def format_result(r: dict[str, Any]) -> str:
    reps = r.get("repeats", [])
    best = f", the best of {len(reps)} runs (" + ", ".join(f"{x['trials_per_s']:.1f}" for x in reps) + ")" \
        if len(reps) > 1 else ""
    lines = [f"explore: {r['trials']} complex trials on {r['workers']} workers: {r['trials_per_s']:.1f} trials/s{best} "
             f"(goal {r['goal_trials_per_s']:.0f}); {r['simulated_step_fraction']:.0%} of the behaviours' control "
             "steps simulated",
             "ms per trial in a worker: " + ", ".join(f"{k} {v:.1f}" for k, v in r["ms_per_trial_in_a_worker"].items())]
    f = r.get("floor")
    if f:
        lines.append(f"plain-ODE floor of the same trials on {f.get('workers', 1)} processes: "
                     f"{f['floor_ms_per_trial']:.1f} ms per trial "
                     f"({f['physics_ms_per_trial']:.1f} physics, {f['ode_steps_per_trial']:.0f} ODE steps at "
                     f"{f['us_per_ode_step']:.0f} us; {f['scan_and_features_ms_per_trial']:.1f} scan and features); "
                     f"afford {f['afford_ms_per_trial']:.1f} ms: {f['ratio']:.2f}x the floor (goal "
                     f"<= {f['goal_ratio']:g}x)")
    a = r.get("agreement")
    if a:
        lines.append(f"outcome agreement over {a['trials']} trials ({a['outcomes']} outcomes): shortcuts vs full "
                     f"{a['shortcuts_vs_full']:.2%}; full vs full with another solver seed "
                     f"{a['full_vs_full_other_solver_seed']:.2%} (goal {a['goal']:.1%})")
    return "\n".join(lines)

