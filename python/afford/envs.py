"""Gymnasium environments (the optional extra ``afford[gym]``): the thesis's problem as a
reinforcement-learning task, with the physics deciding every reward.

* ``AffordanceDecisionEnv``: one decision per episode. Each reset draws an exploration environment
  (complex by default, Table 6.1) from the seed; the observation is the scan's 35,100 features or
  its 360 x 360 downscaled ranges; the action is one of Table 5.1's seven behaviours; the reward is
  1 when the behaviour met its success criterion, else 0. Its optimum is perceiving affordances.
* ``NavigationEnv``: a world (the cluttered room by default) and a preferred heading; each step
  performs one behaviour and rewards the progress along the heading (m); the episode ends at the
  far wall's zone or after ``max_steps``.

Seeded through ``reset(seed=...)``: the environment, the scanner noise and the physics follow it.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

try:
    import gymnasium as gym
    from gymnasium import spaces
except ImportError as e:  # pragma: no cover - exercised only without the extra
    raise ImportError("afford.envs needs gymnasium: pip install 'afford[gym]'") from e

from afford._core import Behaviour, FeatureLayout, ScannerConfig, World, downscale_ranges, extract_features, table_5_1
from afford.exploration.environments import EnvironmentConfig, generate
from afford.worlds import load_world

Observation = npt.NDArray[Any]  # float32 (see the spaces)


def _observe(world: World, kind: str, seed: int) -> Observation:
    cfg = ScannerConfig()
    cfg.seed = seed
    image = world.robot.scan(cfg)
    if kind == "features":
        return np.asarray(extract_features(image, FeatureLayout()), dtype=np.float32)
    down = np.asarray(downscale_ranges(image), dtype=np.float32)
    return np.where(np.isfinite(down), down, np.float32(cfg.max_range)).clip(0, cfg.max_range)  # no return: far


def _space(kind: str) -> spaces.Box:
    # The layout and the scanner are the core's own (FeatureLayout{}, ScannerConfig{}), not restated.
    layout, max_range = FeatureLayout(), ScannerConfig().max_range
    if kind == "features":
        # Ranges are at most max_range (plus noise: twice it bounds them); histogram shares lie in [0, 1].
        return spaces.Box(low=-1.0, high=2.0 * max_range, shape=(layout.size,), dtype=np.float32)
    if kind == "range_image":
        return spaces.Box(low=0.0, high=max_range, shape=(layout.image_rows, layout.image_cols), dtype=np.float32)
    raise ValueError(f"observation must be 'features' or 'range_image', got {kind!r}")


class _BehaviourEnv(gym.Env[Observation, np.int64]):
    """What both environments share: the observation, one action per behaviour of Table 5.1, the
    episode's seed drawn from reset(seed=...), and the action's check."""

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, observation: str) -> None:
        self.kind = observation
        self.observation_space = _space(observation)
        self.behaviours = list(table_5_1())
        self.action_space = spaces.Discrete(len(self.behaviours))
        self._world: World | None = None
        self._seed = 0

    def _new_episode(self, seed: int | None) -> None:
        super().reset(seed=seed)
        self._seed = int(self.np_random.integers(0, 2**62))

    def _world_and_behaviour(self, action: np.int64 | int) -> tuple[World, Behaviour]:
        if self._world is None:
            raise RuntimeError("call reset() before step()")
        # An integer, not a float (3.7 used to become 3), a string ("2") or a bool (True).
        integral = isinstance(action, (int, np.integer)) and not isinstance(action, (bool, np.bool_))
        if not (integral or (isinstance(action, np.ndarray) and action.shape == () and action.dtype.kind in "iu")):
            raise ValueError(f"action must be an integer behaviour index in [0, {len(self.behaviours)}), got "
                             f"{action!r} ({type(action).__name__})")
        if not self.action_space.contains(np.int64(action)):
            raise ValueError(f"action must be a behaviour index in [0, {len(self.behaviours)}), got {action}")
        return self._world, self.behaviours[int(action)]


class AffordanceDecisionEnv(_BehaviourEnv):
    """Scan, choose one behaviour, be rewarded by the physics (see the module's notes)."""

    def __init__(self, environment: EnvironmentConfig | None = None, observation: str = "features") -> None:
        super().__init__(observation)
        self.environment = environment if environment is not None else EnvironmentConfig.complex()

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[Observation, dict[str, Any]]:
        self._new_episode(seed)
        env = generate(self.environment, self._seed)
        self._world = World(env.world_spec())
        return _observe(self._world, self.kind, self._seed), {"environment_seed": self._seed,
                                                               "categories": env.categories()}

    def step(self, action: np.int64 | int) -> tuple[Observation, float, bool, bool, dict[str, Any]]:
        world, b = self._world_and_behaviour(action)
        outcome = world.robot.perform(b)
        obs = _observe(world, self.kind, self._seed + 1)
        info = {"behaviour": b.name, "longitudinal": outcome.longitudinal, "lateral": outcome.lateral,
                "touched": list(outcome.touched)}
        return obs, float(outcome.success), True, False, info


class NavigationEnv(_BehaviourEnv):
    """Drive through a world towards a heading, one behaviour a step (see the module's notes)."""

    def __init__(self, world: str = "cluttered_room", heading_deg: float = 0.0, max_steps: int = 60,
                 goal_m: float = 6.0, observation: str = "features") -> None:
        if max_steps < 1 or not math.isfinite(heading_deg) or not goal_m > 0:
            raise ValueError("max_steps must be >= 1, heading_deg finite and goal_m > 0")
        super().__init__(observation)
        self.world_name, self.heading = world, math.radians(heading_deg)
        self.max_steps, self.goal = max_steps, goal_m
        self._steps = 0
        self._start = np.zeros(2)

    def _along(self) -> float:
        assert self._world is not None
        p = np.asarray(self._world.robot.pose().position)[:2] - self._start
        return float(p[0] * math.cos(self.heading) + p[1] * math.sin(self.heading))

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[Observation, dict[str, Any]]:
        self._new_episode(seed)
        world = load_world(self.world_name)
        spec = world.spec()
        spec.physics.seed = self._seed % 2**31
        self._world = World(spec, world.robot.description)
        self._start = np.asarray(self._world.robot.pose().position)[:2].copy()
        self._steps = 0
        return _observe(self._world, self.kind, self._seed), {}

    def step(self, action: np.int64 | int) -> tuple[Observation, float, bool, bool, dict[str, Any]]:
        world, b = self._world_and_behaviour(action)
        before = self._along()
        outcome = world.robot.perform(b)
        self._steps += 1
        progress = self._along()
        obs = _observe(world, self.kind, self._seed + self._steps)
        info = {"behaviour": b.name, "success": outcome.success, "progress_m": progress,
                "touched": list(outcome.touched)}
        return obs, progress - before, progress >= self.goal, self._steps >= self.max_steps, info
