"""afford bench explore's plain-ODE floor: the trials' geometry rebuilt in a bare ODE world
(afford/bench/ode_floor.cpp) and stepped as many ODE steps as afford simulated."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from afford.bench import explore

pytestmark = pytest.mark.skipif(shutil.which("g++") is None, reason="the floor program is built with g++")


def _input(scene: str) -> str:
    """One scene for the floor program, with Kurt3D and afford's default physics (from a real
    trial's input, whose physics and robot lines are these)."""
    from afford.exploration import TrialConfig, run_trials

    results: list = []
    run_trials(TrialConfig(), 1, seed=3, workers=1, progress=False, on_result=results.append)
    head = explore.floor_input(results).splitlines()[:2]
    return "\n".join([*head, scene]) + "\n"


def test_the_floor_steps_real_physics_of_the_geometry_it_is_given() -> None:
    """The bare robot drives forward at its wheels' rim speed in free space, and a fixed wall of
    the input's geometry stops it: the floor simulates the scene, not a stand-in."""
    steps = 200  # 2 s of 10 ms ODE steps
    free = _input(f"scene {steps} 0")
    n, seconds, x_free = explore.run_floor(free)
    assert n == steps and seconds > 0
    assert 1.0 < x_free < 1.9  # 0.9 m/s for 2 s, less the start and the wheels' slip
    # A fixed 10 cm thick wall whose near face is 0.6 m ahead of the robot's centre (the robot's
    # front is 0.225 m ahead of its centre: it stops within the last few centimetres).
    wall = "object 0 0.6 0.65 0 0.25 1 0 0 0 1\nshape 0 0.1 2.0 0.5 0 0 0 1 0 0 0"
    _, _, x_wall = explore.run_floor(_input(f"scene {steps} 1\n{wall}"))
    assert 0.30 < x_wall < 0.6 - 0.225 + 0.01
    # A composite's shapes sit at their offsets: the same wall as a fixed object at the origin
    # whose one shape is offset 0.65 m ahead stops the robot at the same place.
    offset = "object 0 0.6 0 0 0 1 0 0 0 1\nshape 0 0.1 2.0 0.5 0.65 0 0.25 1 0 0 0"
    _, _, x_offset = explore.run_floor(_input(f"scene {steps} 1\n{offset}"))
    assert x_offset == pytest.approx(x_wall, abs=1e-6)
    # Scenes add up; a word it does not know is refused with its message.
    n, _, _ = explore.run_floor(_input("scene 30 0\nscene 20 0"))
    assert n == 50
    with pytest.raises(RuntimeError, match="unexpected 'scenery' in the input"):
        explore.run_floor(_input("scenery 3 0"))


def test_the_floor_input_holds_each_trials_objects_and_the_steps_afford_simulated() -> None:
    from afford._core import parse_world_xml
    from afford.exploration import TrialConfig, run_trials

    results: list = []
    run_trials(TrialConfig(), 6, seed=5, workers=1, progress=False, on_result=results.append)
    results.sort(key=lambda r: r.index)
    lines = explore.floor_input(results).splitlines()
    scenes = [line.split() for line in lines if line.startswith("scene")]
    assert len(scenes) == 6
    for words, r in zip(scenes, results, strict=True):
        spec = parse_world_xml(r.environment_xml, "t")
        assert int(words[1]) == int(np.sum(r.simulated_steps)) * spec.physics.substeps
        assert int(words[2]) == len(spec.objects)
    assert sum(line.startswith("object") for line in lines) == sum(int(w[2]) for w in scenes)
    f = explore.floor(results)
    assert f["ode_steps_per_trial"] == pytest.approx(np.mean([int(w[1]) for w in scenes]))
    assert f["floor_ms_per_trial"] == pytest.approx(f["physics_ms_per_trial"] + f["scan_and_features_ms_per_trial"])
    assert f["ratio"] == pytest.approx(f["afford_ms_per_trial"] / f["floor_ms_per_trial"])
    from afford.bench import table

    row = table.markdown({"explore": {"workers": 1, "trials_per_s": 10.0, "goal_trials_per_s": 40.0, "floor": f},
                          "machine": {"cpu": "x", "cores": 2, "date": "d"}})
    assert f"| {f['afford_ms_per_trial']:.1f} ms | plain-ODE floor {f['floor_ms_per_trial']:.1f} ms (goal <= 1.3x) " \
           f"| {f['ratio']:.2f}x the floor's time |" in row
    assert "plain-ODE floor of the same trials" in explore.format_result(
        {"trials": 6, "workers": 1, "trials_per_s": 10.0, "goal_trials_per_s": 40.0, "simulated_step_fraction": 0.3,
         "ms_per_trial_in_a_worker": {"scan": 1.0}, "floor": f})


def test_repeated_runs_report_the_fastest_with_its_own_floor() -> None:
    """--repeats runs the same trials again and keeps the fastest run, with that run's floor ratio;
    every run's rate is listed, and the table and the printout say how many runs it is the best of."""
    r = explore.run(trials=3, workers=1, repeats=2)
    rates = [x["trials_per_s"] for x in r["repeats"]]
    assert len(rates) == 2 and r["trials_per_s"] == max(rates)
    best = r["repeats"][rates.index(max(rates))]
    assert best["floor_ratio"] == pytest.approx(r["floor"]["ratio"])
    from afford.bench import table

    row = table.markdown({"explore": r, "machine": {"cpu": "x", "cores": 2, "date": "d"}})
    assert "complex exploration trials, 1 workers, the best of 2 runs of 3 |" in row
    assert f"the best of 2 runs ({rates[0]:.1f}, {rates[1]:.1f})" in explore.format_result(r)
    with pytest.raises(ValueError, match="repeats must be at least 1, got 0"):
        explore.run(trials=3, workers=1, repeats=0)


def test_the_committed_exploration_rate_clears_the_issues_goals_as_its_table_says() -> None:
    """bench/results/all.json's explore suite: the best of at least three runs of TRIALS trials on
    two workers, at least 40 trials/s and within 1.3x of its own plain-ODE floor (issue 26), as the
    benchmark page's table says."""
    import json
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    e = json.loads((root / "bench" / "results" / "all.json").read_text())["explore"]
    assert e["trials"] == explore.TRIALS and e["workers"] == 2 and len(e["repeats"]) >= 3
    assert e["trials_per_s"] == max(r["trials_per_s"] for r in e["repeats"])
    assert e["trials_per_s"] >= e["goal_trials_per_s"] == 40.0
    assert e["floor"]["ratio"] <= e["floor"]["goal_ratio"] == explore.GOAL_FLOOR_RATIO == 1.3
    page = (root / "docs" / "guide" / "benchmarks.md").read_text()
    assert f"| {e['trials_per_s']:.1f} trials/s | goal 40 trials/s |" in page
