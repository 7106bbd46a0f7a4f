"""The Gymnasium environments pass gymnasium's own checks, are seeded through reset(seed=...), and
pay out what the physics did."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import afford
from afford.envs import AffordanceDecisionEnv, NavigationEnv
from afford.exploration import EnvironmentConfig, generate


@pytest.mark.parametrize("observation", ["features", "range_image"])
def test_decision_env_passes_check_env_and_pays_the_physics(observation: str) -> None:
    env = AffordanceDecisionEnv(EnvironmentConfig.simple(), observation=observation)
    check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=7)
    again, _ = env.reset(seed=7)
    assert np.array_equal(obs, again) and env.observation_space.contains(obs)
    forward = [b.name for b in env.behaviours].index("move-forward")
    _, reward, terminated, truncated, step_info = env.step(forward)
    assert terminated and not truncated
    # The same world rebuilt by hand from the episode's seed: the reward is its outcome.
    world = afford.World(generate(EnvironmentConfig.simple(), info["environment_seed"]).world_spec())
    assert reward == float(world.robot.perform(afford.behaviour_named("move-forward")).success)
    assert step_info["behaviour"] == "move-forward"
    with pytest.raises(ValueError, match="behaviour index"):
        env.step(7)


def test_navigation_env_rewards_progress_along_the_heading() -> None:
    env = NavigationEnv(max_steps=3)
    check_env(env, skip_render_check=True)
    env.reset(seed=1)
    total, truncated, info = 0.0, False, {}
    while not truncated:
        _, reward, terminated, truncated, info = env.step(3)  # move-forward
        total += reward
        assert not terminated
    assert total == pytest.approx(info["progress_m"]) and info["progress_m"] > 0.5
    with pytest.raises(ValueError, match="max_steps"):
        NavigationEnv(max_steps=0)


def test_actions_must_be_integer_behaviour_indices() -> None:
    """Action 3.7 used to be truncated to 3, and "2" and True accepted."""
    env = AffordanceDecisionEnv()
    env.reset(seed=0)
    for bad in (3.7, "2", True, np.float64(1.0), 7, -1):
        with pytest.raises(ValueError, match="behaviour index in \\[0, 7\\)"):
            env.step(bad)  # type: ignore[arg-type]
    _, reward, terminated, _, info = env.step(np.int64(3))
    assert info["behaviour"] == "move-forward" and terminated and reward in (0.0, 1.0)
    env.reset(seed=0)
    assert env.step(np.array(3))[4]["behaviour"] == "move-forward"  # a 0-d integer array, as samplers give
