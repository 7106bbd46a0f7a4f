"""One exploration trial (Algorithm 1's exploration phase): build the environment, scan, extract
the features, then perform every behaviour from the same start and record what the physics did.

A trial is a pure function of (index, seed, configuration, robot): workers rebuild their own
simulator from those, and a repeated trial gives the same bits. Of the core, only the robot's
description crosses to the workers (pickled field by field, RobotDescription.FIELDS); worlds,
robots and scans never leave the process that made them.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from afford._core import (
    Behaviour,
    FeatureLayout,
    RobotDescription,
    ScannerConfig,
    Shortcuts,
    World,
    downscale_ranges,
    extract_features,
    mix64,
    table_5_1,
)
from afford.exploration.environments import EnvironmentConfig, EnvironmentSpec, generate


@dataclass(frozen=True)
class TrialConfig:
    """What every trial of a run shares."""

    environment: EnvironmentConfig = field(default_factory=EnvironmentConfig.complex)
    shortcuts: bool = True             # the physics shortcuts of Shortcuts.all() (checked by bench explore)
    noise_sigma: float = 0.0025        # m, range noise of the scanner (seeded per trial)
    save_range_images: bool = False    # keep the 360 x 360 downscaled ranges the features see
    physics_seed: int = 0              # seed of ODE's solver (PhysicsConfig.seed)
    # Which of Table 5.1's behaviours each trial tries, in this order: all seven by default; the
    # thesis's simple environment tries move-forward alone (section 6.1).
    behaviours: tuple[str, ...] = tuple(b.name for b in table_5_1())

    def __post_init__(self) -> None:
        known = [b.name for b in table_5_1()]
        names = tuple(self.behaviours)
        object.__setattr__(self, "behaviours", names)
        unknown = [n for n in names if n not in known]
        if not names or unknown or len(set(names)) != len(names):
            raise ValueError(f"behaviours must be distinct names of Table 5.1 ({', '.join(known)}), got {list(names)}")

    #: What each set-up of Table 6.1 tries by default: the thesis's simple environment tries
    #: move-forward alone, the complex one all seven (section 6.1); the rooms all seven too.
    DEFAULT_BEHAVIOURS = {"simple": ("move-forward",), "complex": tuple(b.name for b in table_5_1()),
                          "room": tuple(b.name for b in table_5_1())}

    @classmethod
    def named(cls, environment: str, **kwargs: Any) -> TrialConfig:
        """The trials of Table 6.1's "simple" or "complex" set-up (or of the "room" set-up), trying
        what the thesis tried there (DEFAULT_BEHAVIOURS) unless ``behaviours`` is given; other
        fields as TrialConfig's."""
        categories = kwargs.pop("categories", None)
        env = EnvironmentConfig.named(environment, *(() if categories is None else (categories,)))
        kwargs.setdefault("behaviours", cls.DEFAULT_BEHAVIOURS[environment])
        return cls(environment=env, **kwargs)

    def tried(self) -> list[Behaviour]:
        """The behaviours each trial performs, in the stored order."""
        by_name = {b.name: b for b in table_5_1()}
        return [by_name[n] for n in self.behaviours]

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["environment"] = self.environment.to_json()
        d["behaviours"] = list(self.behaviours)
        return d

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> TrialConfig:
        d = dict(d)
        d["environment"] = EnvironmentConfig.from_json(d["environment"])
        if "behaviours" in d:
            d["behaviours"] = tuple(d["behaviours"])
        return cls(**d)


def trial_seed(run_seed: int, index: int) -> int:
    """The seed of trial `index` of a run: a 63-bit mix of both by the core's splitmix64 mixer
    (afford._core.mix64), so neighbouring trials and neighbouring runs share no stream."""
    golden = 0x9E3779B97F4A7C15  # the mixer adds it first: the mix of run_seed * golden + index + 1
    return mix64((run_seed * golden + index + 1 - golden) & 0xFFFFFFFFFFFFFFFF) >> 1


@dataclass
class TrialResult:
    """What one trial produced. Outcome arrays are per behaviour, in TrialConfig.behaviours order."""

    index: int
    seed: int
    environment_xml: str
    categories: list[str]
    features: npt.NDArray[np.float32]                 # (35100,)
    success: npt.NDArray[np.bool_]                    # (behaviours,), 7 by default
    longitudinal: npt.NDArray[np.float32]             # (behaviours,) m
    lateral: npt.NDArray[np.float32]                  # (behaviours,) m, left positive
    heading_change: npt.NDArray[np.float32]           # (behaviours,) rad
    touched: npt.NDArray[np.int16]                    # (behaviours,) objects touched
    # (behaviours,) whether a touched object stayed put (Outcome.blocking_contact: it moved less
    # than STAYED_PUT m); the thesis's success criterion does not look at it
    blocking_contact: npt.NDArray[np.bool_]
    simulated_steps: npt.NDArray[np.int16]            # (behaviours,) control steps simulated
    # How far (m) and how much (rad) the outcome could still differ from the full simulation's: the
    # control steps a shortcut cut off (stalled or unreachable) at the top speed of the robot's
    # wheels; 0 where the behaviour was simulated to its end (or its sweep was clear).
    remaining_reach: npt.NDArray[np.float32]          # (behaviours,) m
    remaining_turn: npt.NDArray[np.float32]           # (behaviours,) rad
    range_image: npt.NDArray[np.float32] | None       # (360, 360) m, +inf no return; when asked for
    seconds: dict[str, float]                         # wall time of each stage


def run_trial(index: int, run_seed: int, config: TrialConfig, robot: RobotDescription | None = None) -> TrialResult:
    """Trial `index` of the run seeded `run_seed`."""
    times: dict[str, float] = {}
    t = time.perf_counter()
    seed = trial_seed(run_seed, index)
    env: EnvironmentSpec = generate(config.environment, seed, robot)
    spec = env.world_spec()
    spec.physics.seed = config.physics_seed
    body = robot if robot is not None else RobotDescription.kurt3d()
    world = World(spec, body)
    times["build"] = time.perf_counter() - t

    t = time.perf_counter()
    scanner = ScannerConfig()
    scanner.noise_sigma = config.noise_sigma
    scanner.seed = seed
    image = world.robot.scan(scanner)
    times["scan"] = time.perf_counter() - t

    t = time.perf_counter()
    features = np.asarray(extract_features(image, FeatureLayout()), dtype=np.float32)
    downscaled = np.asarray(downscale_ranges(image), dtype=np.float32) if config.save_range_images else None
    times["features"] = time.perf_counter() - t

    shortcuts = Shortcuts.all() if config.shortcuts else Shortcuts()
    rows: list[Any] = []
    reach: list[tuple[float, float]] = []
    for b in config.tried():
        t = time.perf_counter()
        o = world.robot.perform(b, shortcuts)
        world.reset()
        times[b.name] = time.perf_counter() - t
        rows.append(o)
        # The steps a shortcut cut off, at the fastest the robot's own wheels can move it: straight at
        # their top speed, or turning on the spot with the two sides opposite (the robot's kinematic
        # reach; a bound from its free-space path would not hold against pushed objects).
        cut = b.steps - (len(o.path) - 1) if o.shortcut in ("stalled", "unreachable") else 0
        seconds = cut * spec.physics.control_step
        reach.append((seconds * body.max_wheel_speed, seconds * 2 * body.max_wheel_speed / body.wheel_track))
    return TrialResult(
        index=index,
        seed=seed,
        environment_xml=env.to_xml(),
        categories=env.categories(),
        features=features,
        success=np.array([o.success for o in rows], dtype=bool),
        longitudinal=np.array([o.longitudinal for o in rows], dtype=np.float32),
        lateral=np.array([o.lateral for o in rows], dtype=np.float32),
        heading_change=np.array([o.heading_change for o in rows], dtype=np.float32),
        touched=np.array([len(o.touched) for o in rows], dtype=np.int16),
        blocking_contact=np.array([o.blocking_contact for o in rows], dtype=bool),
        simulated_steps=np.array([o.simulated_steps for o in rows], dtype=np.int16),
        remaining_reach=np.array([r[0] for r in reach], dtype=np.float32),
        remaining_turn=np.array([r[1] for r in reach], dtype=np.float32),
        range_image=downscaled,
        seconds=times,
    )
