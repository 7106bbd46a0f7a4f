"""What a store's (or a model's) trials depend on besides their seeds: the configuration, robot,
physics, scanner, feature layout and behaviours, as JSON-able data, and the digest that covers them."""

from __future__ import annotations

import hashlib
import json
from typing import Any

import numpy as np

from afford._core import PhysicsConfig, RobotDescription, ScannerConfig
from afford.exploration.trial import TrialConfig
from afford.perception.feature_layout import layout_json


def plain(obj: Any) -> Any:
    """A core config object's readable fields as JSON-able data (for provenance)."""
    if isinstance(obj, (bool, int, float, str)) or obj is None:
        return obj
    if isinstance(obj, (list, tuple)):
        return [plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    fields = getattr(type(obj), "FIELDS", None)  # the core's own field table, where it has one
    if fields is not None:
        return {name: plain(getattr(obj, name)) for name in fields}
    out = {}
    for name in dir(obj):
        if name.startswith("_"):
            continue
        value = getattr(obj, name)
        if callable(value):
            continue
        out[name] = plain(value)
    return out


def robot_from_plain(fields: Any) -> RobotDescription | None:
    """The RobotDescription whose readable fields are ``fields`` (what plain recorded in a store or
    a model), or None when they do not make one (another layout of fields, a wrong type)."""
    if not isinstance(fields, dict):
        return None
    robot = RobotDescription.kurt3d()
    try:
        for name, value in fields.items():
            if isinstance(value, dict):  # a nested part (the body's prisms): its fields one by one
                part = getattr(robot, name)
                for k, v in value.items():
                    setattr(part, k, v)
                value = part
            setattr(robot, name, value)
    except (AttributeError, TypeError, ValueError):
        return None
    return robot if plain(robot) == fields else None


def provenance(config: TrialConfig, robot: RobotDescription) -> dict[str, Any]:
    """Everything a trial's data depends on, besides its seed."""
    import afford

    return {
        "afford_version": afford.__version__,
        "trial_config": config.to_json(),
        "robot": plain(robot),
        "physics": plain(PhysicsConfig()),
        "scanner": plain(ScannerConfig()),
        "feature_layout": layout_json(),
        "behaviours": [{"name": b.name, "v_left": b.v_left, "v_right": b.v_right, "steps": b.steps}
                       for b in config.tried()],
    }


#: The attributes a store's provenance digest covers: what its trials mean (n_trials is left out,
#: since extending a store changes it and nothing else; the schema is checked on its own).
PROVENANCE = ("run_seed", "chunk", "afford_version", "trial_config", "robot", "physics", "scanner", "feature_layout",
              "behaviours")


def provenance_digest(attrs: dict[str, Any]) -> str:
    """BLAKE2b-128 of the PROVENANCE attributes as canonical JSON (sorted keys, order of lists kept:
    the behaviours' order is what the outcome arrays' columns mean)."""
    text = json.dumps({k: attrs.get(k) for k in PROVENANCE}, sort_keys=True, separators=(",", ":"))
    return hashlib.blake2b(text.encode("utf-8"), digest_size=16).hexdigest()
