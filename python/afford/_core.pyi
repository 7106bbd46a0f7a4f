"""
afford's C++ core: ODE world, Kurt3D robot, behaviours, XML worlds.
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Behaviour', 'FeatureKind', 'FeatureLayout', 'FeatureLocation', 'InterpenetrationError', 'NO_RETURN', 'ObjectInfo', 'ObjectSpec', 'Outcome', 'PhysicsConfig', 'Pose', 'RangeImage', 'ReliefFProgress', 'ReliefFStream', 'Robot', 'RobotDescription', 'RobotPart', 'RobotStart', 'RoundedPrism', 'STAYED_PUT', 'ScanBackend', 'ScannerConfig', 'Shape', 'ShapeType', 'Shortcuts', 'SimulationError', 'SuccessCriterion', 'SweptFootprint', 'Twist', 'World', 'WorldFormatError', 'WorldSpec', 'WorldState', 'Wrench', 'XmlLimits', 'behaviour_named', 'downscale_ranges', 'extract_features', 'extract_features_batch', 'extract_grid_features', 'load_world_xml', 'mix64', 'parse_world_xml', 'relieff_weights', 'relieff_weights_subsets', 'save_world_xml', 'scan', 'table_5_1', 'world_to_xml']
class WorldFormatError(ValueError):
    pass
class InterpenetrationError(ValueError):
    pass
class SimulationError(RuntimeError):
    pass
class Pose:
    """
    A rigid transform: position (m) and unit quaternion (w, x, y, z); world frame x forward, y left, z up.
    """
    __hash__: typing.ClassVar[None] = None
    @staticmethod
    def from_rpy(position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], roll: typing.SupportsFloat | typing.SupportsIndex, pitch: typing.SupportsFloat | typing.SupportsIndex, yaw: typing.SupportsFloat | typing.SupportsIndex) -> Pose:
        """
        Pose from a position (m) and roll, pitch, yaw (rad), R = Rz(yaw) Ry(pitch) Rx(roll).
        """
    def __eq__(self, other: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]]:
        ...
    def __init__(self, position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = (0.0, 0.0, 0.0), orientation: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"] = (1.0, 0.0, 0.0, 0.0)) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def apply(self, point: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        A point of this pose's frame, in the parent frame.
        """
    def compose(self, child: Pose) -> Pose:
        """
        This pose followed by a pose in its frame.
        """
    def inverse(self) -> Pose:
        """
        The inverse transform: parent-frame points into this pose's frame.
        """
    def rotation_matrix(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        ...
    def rpy(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Roll, pitch, yaw in radians.
        """
    @property
    def orientation(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        """
        Unit quaternion (w, x, y, z).
        """
    @orientation.setter
    def orientation(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"]) -> None:
        ...
    @property
    def position(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Position in metres.
        """
    @position.setter
    def position(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def yaw(self) -> float:
        """
        Heading about +z in radians.
        """
class Shape:
    """
    A primitive in its owner's frame. dims (m): box = sides (x, y, z); sphere = (radius, 0, 0); cylinder/capsule = (radius, length along local z, 0).
    """
    __hash__: typing.ClassVar[None] = None
    offset: Pose
    type: ShapeType
    def __eq__(self, other: typing.Any) -> typing.Any:
        ...
    def __init__(self, type: ShapeType, dims: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], offset: Pose = ...) -> None:
        ...
    def validate(self) -> None:
        """
        Raises ValueError when a dimension is not as the type needs.
        """
    def volume(self) -> float:
        """
        Volume in m^3.
        """
    @property
    def dims(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @dims.setter
    def dims(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
class ShapeType:
    """
    The basic collision primitives.
    
    Members:
    
      BOX
    
      SPHERE
    
      CYLINDER
    
      CAPSULE
    """
    BOX: typing.ClassVar[ShapeType]
    CAPSULE: typing.ClassVar[ShapeType]
    CYLINDER: typing.ClassVar[ShapeType]
    SPHERE: typing.ClassVar[ShapeType]
    __members__: typing.ClassVar[dict[str, ShapeType]]
    @typing.overload
    def __eq__(self, other: ShapeType) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: ShapeType) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class SweptFootprint:
    """
    The ground a length x width footprint sweeps along a path of (x, y, yaw) poses (m, rad), grown by a margin (m): the one swept-area query of the shortcuts, the baseline and the footprint grids.
    """
    @staticmethod
    def of(robot: RobotDescription, poses: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], margin: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> SweptFootprint:
        """
        The robot's own footprint (RobotDescription.footprint) along an (n, 3) path of (x, y, yaw).
        """
    def __init__(self, length: typing.SupportsFloat | typing.SupportsIndex, width: typing.SupportsFloat | typing.SupportsIndex, poses: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], margin: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def corners(self, k: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        """
        (4, 2) corners of pose k's rectangle: front left, rear left, rear right, front right (m).
        """
    def first_holding(self, point: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> int:
        """
        Index of the first pose whose rectangle holds (x, y); len(poses) if none.
        """
    def first_reaching(self, shape: Shape, at: Pose, extra: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> int:
        """
        Index of the first pose whose rectangle, grown by extra (m), meets the shape's horizontal projection placed at `at`; len(poses) if none.
        """
    def grown(self, margin: typing.SupportsFloat | typing.SupportsIndex) -> SweptFootprint:
        """
        The same path with another margin.
        """
    def holds(self, points: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]) -> numpy.typing.NDArray[numpy.bool]:
        """
        For each (x, y) of an (n, 2) array: whether some pose's rectangle holds it.
        """
    def samples(self, spacing: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        """
        (n, 2) points every `spacing` (m) over each pose's rectangle, pose by pose.
        """
    def step(self) -> float:
        """
        The longest travel of a footprint corner between two poses (m).
        """
    @property
    def length(self) -> float:
        """
        m
        """
    @property
    def margin(self) -> float:
        """
        m, on every side
        """
    @property
    def poses(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        (n, 3) x, y, yaw (m, rad)
        """
    @property
    def width(self) -> float:
        """
        m
        """
class RoundedPrism:
    """
    A box with rounded vertical edges (two crossed boxes, four cylinders).
    """
    FIELDS: typing.ClassVar[tuple] = ('length', 'width', 'height', 'corner_radius', 'bottom', 'mass')
    def __getstate__(self) -> tuple:
        ...
    def __init__(self) -> None:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    @property
    def bottom(self) -> float:
        ...
    @bottom.setter
    def bottom(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def corner_radius(self) -> float:
        ...
    @corner_radius.setter
    def corner_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def height(self) -> float:
        ...
    @height.setter
    def height(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def length(self) -> float:
        ...
    @length.setter
    def length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def mass(self) -> float:
        ...
    @mass.setter
    def mass(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def width(self) -> float:
        ...
    @width.setter
    def width(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class RobotDescription:
    """
    Every dimension (m), mass (kg) and motor limit of the robot.
    """
    FIELDS: typing.ClassVar[tuple] = ('name', 'base', 'bulk', 'wheel_radius', 'wheel_width', 'wheel_mass', 'wheel_x', 'wheel_track', 'motor_power', 'max_wheel_speed', 'max_side_torque', 'wheel_friction', 'wheel_lateral_friction', 'body_friction', 'scanner_mount_size', 'scanner_mount_mass', 'scanner_size', 'scanner_mass', 'scanner_x', 'scanner_z', 'scanner_min_pitch', 'scanner_max_pitch', 'scanner_motor_torque')
    base: RoundedPrism
    bulk: RoundedPrism
    name: str
    @staticmethod
    def kurt3d() -> RobotDescription:
        """
        Kurt3D: 45 x 33 x 47 cm, 22.6 kg, 90 W motors.
        """
    def __getstate__(self) -> dict:
        ...
    def __init__(self) -> None:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def extent(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Length, width, height in metres.
        """
    def footprint(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        Length and width (m) of the ground rectangle the robot covers, centred on its frame's origin.
        """
    def scaled(self, sx: typing.SupportsFloat | typing.SupportsIndex, sy: typing.SupportsFloat | typing.SupportsIndex, sz: typing.SupportsFloat | typing.SupportsIndex) -> RobotDescription:
        ...
    def side_torque_at(self, rim_speed: typing.SupportsFloat | typing.SupportsIndex) -> float:
        ...
    def total_mass(self) -> float:
        ...
    def validate(self) -> None:
        ...
    @property
    def body_friction(self) -> float:
        ...
    @body_friction.setter
    def body_friction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_side_torque(self) -> float:
        ...
    @max_side_torque.setter
    def max_side_torque(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_wheel_speed(self) -> float:
        ...
    @max_wheel_speed.setter
    def max_wheel_speed(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def motor_power(self) -> float:
        ...
    @motor_power.setter
    def motor_power(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def scanner_mass(self) -> float:
        ...
    @scanner_mass.setter
    def scanner_mass(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def scanner_max_pitch(self) -> float:
        ...
    @scanner_max_pitch.setter
    def scanner_max_pitch(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def scanner_min_pitch(self) -> float:
        ...
    @scanner_min_pitch.setter
    def scanner_min_pitch(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def scanner_motor_torque(self) -> float:
        ...
    @scanner_motor_torque.setter
    def scanner_motor_torque(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def scanner_mount_mass(self) -> float:
        ...
    @scanner_mount_mass.setter
    def scanner_mount_mass(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def scanner_mount_size(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @scanner_mount_size.setter
    def scanner_mount_size(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def scanner_size(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @scanner_size.setter
    def scanner_size(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def scanner_x(self) -> float:
        ...
    @scanner_x.setter
    def scanner_x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def scanner_z(self) -> float:
        ...
    @scanner_z.setter
    def scanner_z(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def wheel_friction(self) -> float:
        ...
    @wheel_friction.setter
    def wheel_friction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def wheel_lateral_friction(self) -> float:
        ...
    @wheel_lateral_friction.setter
    def wheel_lateral_friction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def wheel_mass(self) -> float:
        ...
    @wheel_mass.setter
    def wheel_mass(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def wheel_radius(self) -> float:
        ...
    @wheel_radius.setter
    def wheel_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def wheel_track(self) -> float:
        ...
    @wheel_track.setter
    def wheel_track(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def wheel_width(self) -> float:
        ...
    @wheel_width.setter
    def wheel_width(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def wheel_x(self) -> list[float]:
        ...
    @wheel_x.setter
    def wheel_x(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
class Behaviour:
    """
    An open-loop behaviour: wheel rim speeds (m/s) held for steps of 80 ms.
    """
    def __init__(self, name: str, v_left: typing.SupportsFloat | typing.SupportsIndex, v_right: typing.SupportsFloat | typing.SupportsIndex, steps: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def steps(self) -> int:
        ...
    @property
    def thesis_d1(self) -> float:
        """
        Table 5.1's d1 (m).
        """
    @property
    def thesis_d2(self) -> float:
        """
        Table 5.1's d2 (m), thesis sign: negative = left.
        """
    @property
    def v_left(self) -> float:
        ...
    @property
    def v_right(self) -> float:
        ...
class SuccessCriterion:
    """
    Required displacement in the start frame (m, y left): longitudinal >= min_longitudinal and, if min_lateral != 0, lateral*sign(min_lateral) >= abs(min_lateral).
    """
    def __init__(self, min_longitudinal: typing.SupportsFloat | typing.SupportsIndex, min_lateral: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def met(self, longitudinal: typing.SupportsFloat | typing.SupportsIndex, lateral: typing.SupportsFloat | typing.SupportsIndex) -> bool:
        ...
    @property
    def min_lateral(self) -> float:
        ...
    @min_lateral.setter
    def min_lateral(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_longitudinal(self) -> float:
        ...
    @min_longitudinal.setter
    def min_longitudinal(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Outcome:
    """
    What a behaviour produced; displacement in the start frame (x forward, y left).
    """
    def __repr__(self) -> str:
        ...
    @property
    def behaviour(self) -> str:
        ...
    @property
    def blocking_contact(self) -> bool:
        """
        Whether a touched object stayed put (moved less than STAYED_PUT m): decided by physics alone.
        """
    @property
    def duration(self) -> float:
        """
        s
        """
    @property
    def final_pose(self) -> Pose:
        ...
    @property
    def heading_change(self) -> float:
        """
        rad, counter-clockwise positive
        """
    @property
    def lateral(self) -> float:
        """
        m, left positive
        """
    @property
    def longitudinal(self) -> float:
        """
        m
        """
    @property
    def object_poses(self) -> dict:
        """
        With perform(record=True): each portable object that moved, by name, its pose at the same instants.
        """
    @property
    def path(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        The robot's (x, y, yaw) in the world frame (m, rad) at the start, then after each control step; shape (steps + 1, 3).
        """
    @property
    def robot_poses(self) -> list[Pose]:
        """
        With perform(record=True): the robot frame's pose at the start and after each control step.
        """
    @property
    def shortcut(self) -> str:
        """
        '' (simulated to the end), 'clear', 'stalled' or 'unreachable'
        """
    @property
    def simulated_steps(self) -> int:
        """
        control steps actually simulated
        """
    @property
    def success(self) -> bool:
        ...
    @property
    def touched(self) -> list[str]:
        """
        Objects touched, in first-touch order.
        """
    @property
    def touched_moved(self) -> list[float]:
        """
        m each touched object's centre of mass moved from its first touch to the end, in touched order.
        """
    @property
    def touching_at_end(self) -> list[str]:
        """
        Objects touched in the behaviour's last simulated control step (in contact as it ended), in first-touch order; empty when nothing was simulated.
        """
class Shortcuts:
    """
    Ways to reach a behaviour's outcome with less simulation; all off by default. Shortcuts.all() turns every one on.
    """
    @staticmethod
    def all() -> Shortcuts:
        ...
    def __init__(self) -> None:
        ...
    @property
    def clearance(self) -> float:
        """
        m, kept around the sweep
        """
    @clearance.setter
    def clearance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def reach_margin(self) -> float:
        """
        times the free-space top speed per step
        """
    @reach_margin.setter
    def reach_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def settle_steps(self) -> int:
        """
        control steps simulated before the robot's first touch, for the objects to settle
        """
    @settle_steps.setter
    def settle_steps(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def skip_clear_steps(self) -> bool:
        """
        the leading steps before the robot's first touch (contact tests of the free-space run's substeps) are taken from the free-space run, bit for bit; all of them (nothing simulated, the world left as it was) when it touches nothing
        """
    @skip_clear_steps.setter
    def skip_clear_steps(self, arg0: bool) -> None:
        ...
    @property
    def sleep_objects(self) -> bool:
        """
        objects at rest sleep until touched
        """
    @sleep_objects.setter
    def sleep_objects(self, arg0: bool) -> None:
        ...
    @property
    def stall_angle(self) -> float:
        """
        rad
        """
    @stall_angle.setter
    def stall_angle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stall_distance(self) -> float:
        """
        m
        """
    @stall_distance.setter
    def stall_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stall_steps(self) -> int:
        ...
    @stall_steps.setter
    def stall_steps(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def stop_when_stalled(self) -> bool:
        """
        end once the robot, touching an object, has stood still for stall_steps control steps
        """
    @stop_when_stalled.setter
    def stop_when_stalled(self, arg0: bool) -> None:
        ...
    @property
    def stop_when_unreachable(self) -> bool:
        """
        end as a failure once the remaining steps cannot cover the displacement still required
        """
    @stop_when_unreachable.setter
    def stop_when_unreachable(self, arg0: bool) -> None:
        ...
class Robot:
    """
    The robot inside a World (owned by it).
    """
    def clear_steps(self, behaviour: Behaviour, clearance: typing.SupportsFloat | typing.SupportsIndex = 0.03) -> int:
        """
        How many leading control steps of the behaviour's free-space sweep from here keep `clearance` (m) from every object (all of them when the whole sweep is clear).
        """
    def criterion(self, behaviour: Behaviour) -> SuccessCriterion:
        ...
    def free_space_outcome(self, behaviour: Behaviour) -> Outcome:
        ...
    def parts(self) -> list[RobotPart]:
        """
        The robot's collision solids as they are now: 'body', 'wheel' or 'scanner', each a Shape whose offset is its world pose.
        """
    def perform(self, behaviour: Behaviour, shortcuts: Shortcuts = ..., record: bool = False) -> Outcome:
        """
        Runs a whole behaviour open-loop in the core and judges its success from the displacement; shortcuts may end or skip the simulation (Outcome.shortcut says which); record keeps every control step's robot and moved-object poses (Outcome.robot_poses, Outcome.object_poses).
        """
    def pose(self) -> Pose:
        """
        Robot frame (ground under the body centre) in the world frame.
        """
    def scan(self, config: ScannerConfig = ..., backend: ScanBackend = ...) -> RangeImage:
        """
        A 3-D scan of the world as it is now, from scanner_frame().
        """
    def scanner_frame(self) -> Pose:
        """
        The frame a scan sweeps from: hinge centre, robot-aligned.
        """
    def scanner_pose(self) -> Pose:
        ...
    def set_scanner_pitch(self, pitch: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def set_wheel_speeds(self, left: typing.SupportsFloat | typing.SupportsIndex, right: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def velocity(self) -> Twist:
        ...
    @property
    def description(self) -> RobotDescription:
        ...
    @property
    def scanner_pitch(self) -> float:
        ...
    @property
    def success_fraction(self) -> float:
        ...
    @success_fraction.setter
    def success_fraction(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class RobotPart:
    """
    One of the robot's solids: its part and its primitive, placed in the world.
    """
    @property
    def part(self) -> str:
        """
        'body', 'wheel' or 'scanner'
        """
    @property
    def shape(self) -> Shape:
        """
        the primitive; its offset is its pose in the world frame
        """
class PhysicsConfig:
    """
    Physics parameters of a world (SI units); see worlds/README.md.
    """
    __hash__: typing.ClassVar[None] = None
    def __eq__(self, other: typing.Any) -> typing.Any:
        ...
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        ...
    @property
    def cfm(self) -> float:
        ...
    @cfm.setter
    def cfm(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def contact_cfm(self) -> float:
        ...
    @contact_cfm.setter
    def contact_cfm(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def contact_erp(self) -> float:
        ...
    @contact_erp.setter
    def contact_erp(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def control_step(self) -> float:
        """
        s; one behaviour step (80 ms)
        """
    @control_step.setter
    def control_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def dt(self) -> float:
        """
        Substep length in seconds.
        """
    @property
    def erp(self) -> float:
        ...
    @erp.setter
    def erp(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gravity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        m/s^2, world frame
        """
    @gravity.setter
    def gravity(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def ground_friction(self) -> float:
        ...
    @ground_friction.setter
    def ground_friction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_angular_speed(self) -> float:
        """
        rad/s
        """
    @max_angular_speed.setter
    def max_angular_speed(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_contacts(self) -> int:
        ...
    @max_contacts.setter
    def max_contacts(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_linear_speed(self) -> float:
        """
        m/s
        """
    @max_linear_speed.setter
    def max_linear_speed(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def penetration_tolerance(self) -> float:
        """
        m
        """
    @penetration_tolerance.setter
    def penetration_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def solver_iterations(self) -> int:
        ...
    @solver_iterations.setter
    def solver_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def substeps(self) -> int:
        """
        ODE steps per control step
        """
    @substeps.setter
    def substeps(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class ObjectSpec:
    """
    An object as data: one primitive (basic) or several (composite).
    """
    __hash__: typing.ClassVar[None] = None
    name: str
    pose: Pose
    def __eq__(self, other: typing.Any) -> typing.Any:
        ...
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def validate(self) -> None:
        ...
    def volume(self) -> float:
        """
        Sum of the shapes' volumes in m^3.
        """
    @property
    def color(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        RGB in [0, 1]
        """
    @color.setter
    def color(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def composite(self) -> bool:
        ...
    @property
    def density(self) -> float:
        """
        kg/m^3
        """
    @density.setter
    def density(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def fixed(self) -> bool:
        """
        Attached to the world, or portable.
        """
    @fixed.setter
    def fixed(self, arg0: bool) -> None:
        ...
    @property
    def friction(self) -> float:
        """
        Coulomb mu
        """
    @friction.setter
    def friction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def label(self) -> str:
        """
        Free text for reports; never read by physics.
        """
    @label.setter
    def label(self, arg0: str) -> None:
        ...
    @property
    def mass(self) -> float:
        """
        kg; exactly one of mass and density is > 0
        """
    @mass.setter
    def mass(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def shapes(self) -> list[Shape]:
        """
        Primitives in the object frame (assign a new list to change).
        """
    @shapes.setter
    def shapes(self, arg0: collections.abc.Sequence[Shape]) -> None:
        ...
class RobotStart:
    """
    The robot's start on the ground: x, y (m), yaw (rad).
    """
    def __init__(self, x: typing.SupportsFloat | typing.SupportsIndex = 0.0, y: typing.SupportsFloat | typing.SupportsIndex = 0.0, yaw: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    @property
    def x(self) -> float:
        ...
    @x.setter
    def x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def y(self) -> float:
        ...
    @y.setter
    def y(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def yaw(self) -> float:
        ...
    @yaw.setter
    def yaw(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class WorldSpec:
    """
    A whole world as data; what the XML format holds.
    """
    __hash__: typing.ClassVar[None] = None
    physics: PhysicsConfig
    robot: RobotStart | None
    def __eq__(self, other: typing.Any) -> typing.Any:
        ...
    def __init__(self, physics: PhysicsConfig = ..., robot: RobotStart | None = None, objects: collections.abc.Sequence[ObjectSpec] = []) -> None:
        ...
    @property
    def objects(self) -> list[ObjectSpec]:
        ...
    @objects.setter
    def objects(self, arg0: collections.abc.Sequence[ObjectSpec]) -> None:
        ...
class Twist:
    """
    Linear (m/s) and angular (rad/s) velocity, world frame.
    """
    def __init__(self, linear: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = (0.0, 0.0, 0.0), angular: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = (0.0, 0.0, 0.0)) -> None:
        ...
    @property
    def angular(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @angular.setter
    def angular(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def linear(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @linear.setter
    def linear(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
class Wrench:
    """
    Contact force (N) and torque (N m, about the centre of mass), world frame.
    """
    def __init__(self) -> None:
        ...
    @property
    def force(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @force.setter
    def force(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def torque(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @torque.setter
    def torque(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
class ObjectInfo:
    """
    What the supervisor reports of an object.
    """
    @property
    def centre_of_mass(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def mass(self) -> float:
        """
        kg, as the body has it (World.mass)
        """
    @property
    def name(self) -> str:
        ...
    @property
    def pose(self) -> Pose:
        ...
    @property
    def spec(self) -> ObjectSpec:
        """
        With the current pose.
        """
    @property
    def velocity(self) -> Twist:
        ...
class WorldState:
    """
    Everything that moves in a World at one instant (World.state); opaque, for restore_state.
    """
    @property
    def time(self) -> float:
        """
        Simulated seconds of the world when the state was taken.
        """
class World:
    """
    An ODE world: ground plane at z = 0, objects, at most one robot, and the supervisor API. Use one World from one thread at a time.
    """
    @staticmethod
    def load(path: str, robot: RobotDescription = ...) -> World:
        """
        Builds a world from an XML file.
        """
    def __contains__(self, name: str) -> bool:
        ...
    def __init__(self, spec: WorldSpec = ..., robot: RobotDescription = ...) -> None:
        ...
    def contact_wrench(self, name: str) -> Wrench:
        ...
    def info(self, name: str) -> ObjectInfo:
        ...
    def insert(self, spec: ObjectSpec) -> None:
        """
        Inserts an object; InterpenetrationError if it overlaps.
        """
    def mass(self, name: str) -> float:
        ...
    def names(self) -> list[str]:
        """
        Object names in insertion order.
        """
    def objects(self) -> list[ObjectInfo]:
        """
        Every object with type, dimensions, pose and mass.
        """
    def pose(self, name: str) -> Pose:
        ...
    def remove(self, name: str) -> None:
        ...
    def reset(self) -> None:
        """
        Robot and objects back to their home state, bit for bit.
        """
    def restore_state(self, state: WorldState) -> None:
        """
        Puts a state of this world back bit for bit; ValueError for another world's or an empty state.
        """
    def set_density(self, name: str, density: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def set_dimensions(self, name: str, dims: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    def set_mass(self, name: str, mass: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def set_pose(self, name: str, pose: Pose) -> None:
        ...
    def set_robot_start(self, start: RobotStart) -> None:
        ...
    def set_velocity(self, name: str, twist: Twist) -> None:
        ...
    def sleep_objects_at_rest(self) -> None:
        """
        Objects at rest stop being simulated until something awake touches them.
        """
    def spec(self) -> WorldSpec:
        """
        The world as data (home poses).
        """
    def state(self) -> WorldState:
        """
        Everything that moves now, for restore_state (try a behaviour, then undo it).
        """
    def step(self, control_steps: typing.SupportsInt | typing.SupportsIndex = 1) -> None:
        """
        Advances by control steps of physics.control_step seconds.
        """
    def velocity(self, name: str) -> Twist:
        ...
    def wake_objects(self) -> None:
        ...
    @property
    def has_robot(self) -> bool:
        ...
    @property
    def physics(self) -> PhysicsConfig:
        ...
    @property
    def robot(self) -> Robot:
        ...
    @property
    def robot_start(self) -> RobotStart:
        ...
    @property
    def sleeping_objects(self) -> int:
        ...
    @property
    def time(self) -> float:
        """
        Simulated seconds since construction or reset().
        """
class XmlLimits:
    """
    What a world file may ask of the reader.
    """
    def __init__(self) -> None:
        ...
    @property
    def max_element_depth(self) -> int:
        ...
    @max_element_depth.setter
    def max_element_depth(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_extent(self) -> float:
        ...
    @max_extent.setter
    def max_extent(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_file_bytes(self) -> int:
        ...
    @max_file_bytes.setter
    def max_file_bytes(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_include_depth(self) -> int:
        ...
    @max_include_depth.setter
    def max_include_depth(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_objects(self) -> int:
        ...
    @max_objects.setter
    def max_objects(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class ScannerConfig:
    """
    Where a scan's rays go (angles in rad, ranges in m); see afford/scanner.hpp for the frame: alpha 0 = left .. pi = right, beta > 0 looks down, row 0 is up.
    """
    def __copy__(self) -> ScannerConfig:
        ...
    def __deepcopy__(self, memo: dict) -> ScannerConfig:
        ...
    def __init__(self) -> None:
        ...
    def alpha(self, col: typing.SupportsInt | typing.SupportsIndex) -> float:
        """
        Mirror angle of a column (rad).
        """
    def beam_towards(self, point: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> tuple[float, float] | None:
        """
        The fractional (row, col) of the beam pointing at a point of the scanner frame (m), or None when no beam of the sweep does.
        """
    def beta(self, row: typing.SupportsInt | typing.SupportsIndex) -> float:
        """
        Pitch angle of a row (rad).
        """
    def direction(self, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Unit beam direction in the scanner frame.
        """
    def directions(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Unit direction of every beam in the scanner frame, float64 (rows, cols, 3).
        """
    def validate(self) -> None:
        ...
    @property
    def alpha_max(self) -> float:
        """
        rad, last column (right)
        """
    @alpha_max.setter
    def alpha_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def alpha_min(self) -> float:
        """
        rad, column 0 (left)
        """
    @alpha_min.setter
    def alpha_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def beta_max(self) -> float:
        """
        rad, last row (down)
        """
    @beta_max.setter
    def beta_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def beta_min(self) -> float:
        """
        rad, row 0 (up)
        """
    @beta_min.setter
    def beta_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def cols(self) -> int:
        ...
    @cols.setter
    def cols(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_range(self) -> float:
        """
        m
        """
    @max_range.setter
    def max_range(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def noise_sigma(self) -> float:
        """
        m; 0 switches the noise off
        """
    @noise_sigma.setter
    def noise_sigma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def row_begin(self) -> int:
        """
        first row of the band scanned
        """
    @row_begin.setter
    def row_begin(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def row_end(self) -> int:
        """
        one past the band's last row; -1 = rows
        """
    @row_end.setter
    def row_end(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def rows(self) -> int:
        ...
    @rows.setter
    def rows(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class RangeImage:
    """
    A scan: ranges (rows x cols, float32 metres, +inf = no return), the angle of each column (alpha) and row (beta), and the scanner pose.
    """
    def points(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        World-frame points of the beams, float32 (rows, cols, 3) metres; NaN where nothing returned.
        """
    @property
    def alphas(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        rad, the mirror angle of each column
        """
    @property
    def betas(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        rad, the pitch angle of each row
        """
    @property
    def cols(self) -> int:
        ...
    @property
    def max_range(self) -> float:
        ...
    @property
    def ranges(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        float32 (rows, cols) view of the ranges in metres; +inf where nothing returned.
        """
    @property
    def row_begin(self) -> int:
        ...
    @property
    def row_end(self) -> int:
        ...
    @property
    def rows(self) -> int:
        ...
    @property
    def scanner_pose(self) -> Pose:
        ...
class ScanBackend:
    """
    How rays are cast.
    
    Members:
    
      ANALYTIC
    
      ODE
    """
    ANALYTIC: typing.ClassVar[ScanBackend]
    ODE: typing.ClassVar[ScanBackend]
    __members__: typing.ClassVar[dict[str, ScanBackend]]
    @typing.overload
    def __eq__(self, other: ScanBackend) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: ScanBackend) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class FeatureKind:
    """
    What a feature is.
    
    Members:
    
      MIN_RANGE
    
      MAX_RANGE
    
      MEAN_RANGE
    
      THETA
    
      PHI
    """
    MAX_RANGE: typing.ClassVar[FeatureKind]
    MEAN_RANGE: typing.ClassVar[FeatureKind]
    MIN_RANGE: typing.ClassVar[FeatureKind]
    PHI: typing.ClassVar[FeatureKind]
    THETA: typing.ClassVar[FeatureKind]
    __members__: typing.ClassVar[dict[str, FeatureKind]]
    @typing.overload
    def __eq__(self, other: FeatureKind) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: FeatureKind) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class FeatureLocation:
    """
    A feature's grid (row, col), kind and histogram bin.
    """
    __hash__: typing.ClassVar[None] = None
    def __eq__(self, other: typing.Any) -> typing.Any:
        ...
    def __init__(self, grid_row: typing.SupportsInt | typing.SupportsIndex, grid_col: typing.SupportsInt | typing.SupportsIndex, kind: FeatureKind, bin: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    @property
    def bin(self) -> int:
        ...
    @property
    def grid_col(self) -> int:
        ...
    @property
    def grid_row(self) -> int:
        ...
    @property
    def kind(self) -> FeatureKind:
        ...
class FeatureLayout:
    """
    The feature vector's layout: grid-major, 39 a grid (min, max, mean, 18 theta bins, 18 phi bins). Map indices through it, never by arithmetic of your own.
    """
    def __init__(self, grid_rows: typing.SupportsInt | typing.SupportsIndex = 30, grid_cols: typing.SupportsInt | typing.SupportsIndex = 30, bins: typing.SupportsInt | typing.SupportsIndex = 18, pixels_per_grid: typing.SupportsInt | typing.SupportsIndex = 12) -> None:
        ...
    def __len__(self) -> int:
        ...
    def bin_low_deg(self, kind: FeatureKind, bin: typing.SupportsInt | typing.SupportsIndex) -> float:
        ...
    def grid_of_beam(self, row: typing.SupportsFloat | typing.SupportsIndex, col: typing.SupportsFloat | typing.SupportsIndex) -> int:
        """
        The grid (grid_row * grid_cols + grid_col) the beam at (row, col) falls in (nearest beam, edge beyond).
        """
    def grid_slice(self, grid: typing.SupportsInt | typing.SupportsIndex) -> slice:
        """
        The slice of the feature vector that holds grid g's features.
        """
    def index(self, location: FeatureLocation) -> int:
        ...
    def locate(self, index: typing.SupportsInt | typing.SupportsIndex) -> FeatureLocation:
        ...
    def mirror_permutation(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        mirrored() of every feature as an int64 array P: a mirrored scene's features are features[P].
        """
    def mirrored(self, index: typing.SupportsInt | typing.SupportsIndex) -> int:
        """
        The feature that feature `index` becomes when the scene is mirrored left to right: its grid column and theta bin reflected (scanner symmetric about straight ahead).
        """
    def name(self, index: typing.SupportsInt | typing.SupportsIndex) -> str:
        ...
    @property
    def beam_cols(self) -> int:
        """
        Its columns.
        """
    @property
    def beam_rows(self) -> int:
        """
        Rows of the range image the features read.
        """
    @property
    def beams_per_grid(self) -> int:
        """
        Beams a grid spans on each side.
        """
    @property
    def bins(self) -> int:
        ...
    @property
    def grid_cols(self) -> int:
        ...
    @property
    def grid_rows(self) -> int:
        ...
    @property
    def image_cols(self) -> int:
        """
        Its columns.
        """
    @property
    def image_rows(self) -> int:
        """
        Rows of the downscaled image the grids tile (a pixel: the mean of 2 x 2 beams).
        """
    @property
    def per_grid(self) -> int:
        ...
    @property
    def pixels_per_grid(self) -> int:
        ...
    @property
    def size(self) -> int:
        ...
class ReliefFProgress:
    """
    How far a ReliefF computation has come, in units of work; read it from another thread while relieff_weights_subsets runs.
    """
    def __init__(self) -> None:
        ...
    @property
    def done(self) -> int:
        ...
    @property
    def total(self) -> int:
        ...
class ReliefFStream:
    """
    ReliefF over instances read in chunks (afford.learning.relieff.relieff_stream drives it): three passes over the same chunks in instance order (add_ranges, add_neighbours, add_differences), then weights(): those of relieff_weights with the same m, to rounding.
    """
    def __init__(self, n: typing.SupportsInt | typing.SupportsIndex, d: typing.SupportsInt | typing.SupportsIndex, Y: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], n_neighbors: typing.SupportsInt | typing.SupportsIndex = 10, n_samples: typing.SupportsInt | typing.SupportsIndex = -1, seed: typing.SupportsInt | typing.SupportsIndex = 0, n_threads: typing.SupportsInt | typing.SupportsIndex = 1) -> None:
        ...
    def add_differences(self, X: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], first: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def add_neighbours(self, X: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], first: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def add_ranges(self, X: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], first: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def weights(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def next_instance(self) -> int:
        ...
    @property
    def pass_(self) -> int:
        ...
    @property
    def sample(self) -> numpy.typing.NDArray[numpy.int64]:
        ...
def behaviour_named(name: str) -> Behaviour:
    ...
def downscale_ranges(image: RangeImage) -> numpy.typing.NDArray[numpy.float32]:
    """
    The 2 x 2 means of the returns, (rows/2, cols/2) float32 metres, +inf where none returned: the ranges the features see.
    """
def extract_features(image: RangeImage, layout: FeatureLayout = ...) -> numpy.typing.NDArray[numpy.float32]:
    """
    The 35,100 features of a 720 x 720 range image (float32).
    """
def extract_features_batch(ranges: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], alphas: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], betas: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], max_range: typing.SupportsFloat | typing.SupportsIndex = 8.0, layout: FeatureLayout = ...) -> numpy.typing.NDArray[numpy.float32]:
    """
    Features of many range images (n x rows x cols float32, sharing their angles): (n, 35100) float32.
    """
def extract_grid_features(image: RangeImage, grids: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], layout: FeatureLayout = ...) -> numpy.typing.NDArray[numpy.float32]:
    """
    Only the given grids' features (grid_row * grid_cols + grid_col), each exactly as extract_features gives it.
    """
def load_world_xml(path: str, limits: XmlLimits = ...) -> WorldSpec:
    """
    Reads a world file; WorldFormatError names file:line and what was expected.
    """
def mix64(z: typing.SupportsInt | typing.SupportsIndex) -> int:
    """
    splitmix64's mixer of the core's counter-based randomness: a bijection of 64-bit integers.
    """
def parse_world_xml(text: str, path: str, limits: XmlLimits = ...) -> WorldSpec:
    """
    Reads a world from text; path names it and anchors relative includes.
    """
def relieff_weights(X: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], y: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], n_neighbors: typing.SupportsInt | typing.SupportsIndex = 10, n_samples: typing.SupportsInt | typing.SupportsIndex = -1, seed: typing.SupportsInt | typing.SupportsIndex = 0, n_threads: typing.SupportsInt | typing.SupportsIndex = 1) -> numpy.typing.NDArray[numpy.float64]:
    """
    ReliefF weights (thesis Algorithm 2) of X's columns for class labels y: float64 (n_features,) for y of
    shape (n_samples,), or (L, n_features) for L labelings y of shape (L, n_samples), whose distances are
    computed once (each row equals the weights of its labeling alone).
    """
def relieff_weights_subsets(X: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], Y: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], subsets: collections.abc.Sequence[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]], n_neighbors: typing.SupportsInt | typing.SupportsIndex = 10, n_samples: typing.SupportsInt | typing.SupportsIndex = -1, seed: typing.SupportsInt | typing.SupportsIndex = 0, n_threads: typing.SupportsInt | typing.SupportsIndex = 1, progress: ReliefFProgress = None) -> numpy.typing.NDArray[numpy.float64]:
    """
    ReliefF weights of L labelings Y (L, n_samples) on all of X's rows and on each subset of them
    (ascending row indices, e.g. cross-validation folds' training parts): (1 + subsets, L, n_features), all
    rows first. Each subset's weights are those of relieff_weights on its rows alone (to rounding), from one
    distance pass; a subset samples the sampled rows it holds. `progress` (a ReliefFProgress) counts the work.
    """
def save_world_xml(spec: WorldSpec, path: str) -> None:
    ...
def scan(world: World, scanner: Pose, config: ScannerConfig = ..., backend: ScanBackend = ...) -> RangeImage:
    """
    Casts a scan from a scanner frame (world frame) against the ground, objects and robot.
    """
def table_5_1() -> list[Behaviour]:
    """
    The seven behaviours of Table 5.1, turn-sharp-left ... turn-sharp-right.
    """
def world_to_xml(spec: WorldSpec) -> str:
    """
    Fully resolved, exact XML of a world spec.
    """
NO_RETURN: float
STAYED_PUT: float = 0.01
