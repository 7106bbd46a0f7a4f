"""``afford bench explore``: complex exploration trials per second on this machine's cores, where
the time of a trial goes, and how often the physics shortcuts change a behaviour's outcome.

The agreement check runs the same trials three ways: with the shortcuts, in full, and in full with
another seed of ODE's solver (which only reorders its constraints). The last pair measures how
often the simulation itself flips an outcome under a perturbation that small; the shortcuts cannot
be expected to agree better than that."""

from __future__ import annotations

from typing import Any

import numpy as np

from afford._core import table_5_1
from afford.exploration import TrialConfig, TrialResult, run_trials
from afford.resources import default_workers


def _collect(config: TrialConfig, n: int, seed: int, workers: int, progress: bool) -> tuple[list[TrialResult], Any]:
    results: list[TrialResult] = []
    summary = run_trials(config, n, seed=seed, workers=workers, progress=progress, on_result=results.append)
    results.sort(key=lambda r: r.index)
    return results, summary


def run(trials: int = 64, workers: int | None = None, agreement: int = 0, seed: int = 0,
        progress: bool = False) -> dict[str, Any]:
    """Trials per second (complex environment, shortcuts on) and the time per stage; with
    `agreement` > 0, outcome agreement of the shortcuts over that many trials."""
    workers = workers if workers is not None else default_workers()
    config = TrialConfig()
    results, summary = _collect(config, trials, seed, workers, progress)
    stages = list(results[0].seconds)
    per_stage = {k: 1e3 * float(np.mean([r.seconds[k] for r in results])) for k in stages}
    out: dict[str, Any] = {
        "suite": "explore", "environment": "complex", "trials": trials, "workers": workers,
        "trials_per_s": summary.ran / summary.wall_s, "wall_s": summary.wall_s,
        "ms_per_trial_in_a_worker": per_stage, "ms_per_trial_total": float(sum(per_stage.values())),
        "simulated_step_fraction": float(np.mean([r.simulated_steps.sum() for r in results])
                                         / sum(b.steps for b in table_5_1())),
        "goal_trials_per_s": 40.0,  # the goal: 10,000 trials in about 4 minutes
    }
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
    lines = [f"explore: {r['trials']} complex trials on {r['workers']} workers: {r['trials_per_s']:.1f} trials/s "
             f"(goal {r['goal_trials_per_s']:.0f}); {r['simulated_step_fraction']:.0%} of the behaviours' control "
             "steps simulated",
             "ms per trial in a worker: " + ", ".join(f"{k} {v:.1f}" for k, v in r["ms_per_trial_in_a_worker"].items())]
    a = r.get("agreement")
    if a:
        lines.append(f"outcome agreement over {a['trials']} trials ({a['outcomes']} outcomes): shortcuts vs full "
                     f"{a['shortcuts_vs_full']:.2%}; full vs full with another solver seed "
                     f"{a['full_vs_full_other_solver_seed']:.2%} (goal {a['goal']:.1%})")
    return "\n".join(lines)
