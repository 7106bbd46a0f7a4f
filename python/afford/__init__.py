"""afford: a simulated mobile robot that learns traversability affordances from 3D range images.

The C++ core (``afford._core``) holds the ODE world, the Kurt3D robot and its behaviours; this
package curates its public API and adds the orchestration, the command line and the benchmarks.

>>> import afford
>>> world = afford.load_world("complex_arena")
>>> outcome = world.robot.perform(afford.behaviour_named("move-forward"))
>>> world.reset()
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from afford._core import (
    NO_RETURN,
    STAYED_PUT,
    Behaviour,
    FeatureKind,
    FeatureLayout,
    FeatureLocation,
    InterpenetrationError,
    ObjectInfo,
    ObjectSpec,
    Outcome,
    PhysicsConfig,
    Pose,
    RangeImage,
    Robot,
    RobotDescription,
    RobotStart,
    RoundedPrism,
    ScanBackend,
    ScannerConfig,
    Shape,
    ShapeType,
    Shortcuts,
    SimulationError,
    SuccessCriterion,
    Twist,
    World,
    WorldFormatError,
    WorldSpec,
    WorldState,
    Wrench,
    XmlLimits,
    behaviour_named,
    downscale_ranges,
    extract_features,
    extract_features_batch,
    extract_grid_features,
    load_world_xml,
    parse_world_xml,
    save_world_xml,
    scan,
    table_5_1,
    world_to_xml,
)
from afford.objects import CONCRETE_DENSITY, OBJECT_FRICTION, box, cylinder, lying_cylinder, sphere
from afford.perception.range_images import (
    footprint_grids,
    grid_overlay,
    save_grid_overlay,
    save_range_image,
    to_colour,
    to_grey,
)
from afford.worlds import load_world, world_path, worlds_dir

try:
    __version__ = version("afford")
except PackageNotFoundError:  # pragma: no cover - running from a source tree without install
    __version__ = "0.0.0"

#: The seven behaviours of Table 5.1, in the thesis's order (turn-sharp-left ... turn-sharp-right).
BEHAVIOURS: tuple[Behaviour, ...] = tuple(table_5_1())

__all__ = [
    "BEHAVIOURS",
    "NO_RETURN",
    "STAYED_PUT",
    "RangeImage",
    "ScanBackend",
    "ScannerConfig",
    "scan",
    "FeatureKind",
    "FeatureLayout",
    "FeatureLocation",
    "downscale_ranges",
    "extract_features",
    "extract_features_batch",
    "extract_grid_features",
    "save_range_image",
    "footprint_grids",
    "grid_overlay",
    "save_grid_overlay",
    "to_colour",
    "to_grey",
    "CONCRETE_DENSITY",
    "OBJECT_FRICTION",
    "Behaviour",
    "InterpenetrationError",
    "ObjectInfo",
    "ObjectSpec",
    "Outcome",
    "Shortcuts",
    "PhysicsConfig",
    "Pose",
    "Robot",
    "RobotDescription",
    "RobotStart",
    "RoundedPrism",
    "Shape",
    "ShapeType",
    "SimulationError",
    "SuccessCriterion",
    "Twist",
    "World",
    "WorldFormatError",
    "WorldSpec",
    "WorldState",
    "Wrench",
    "XmlLimits",
    "__version__",
    "behaviour_named",
    "box",
    "cylinder",
    "load_world",
    "load_world_xml",
    "lying_cylinder",
    "parse_world_xml",
    "save_world_xml",
    "sphere",
    "table_5_1",
    "world_path",
    "world_to_xml",
    "worlds_dir",
]
