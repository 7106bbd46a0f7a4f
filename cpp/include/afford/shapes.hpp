#pragma once
// Geometric primitives and poses: the vocabulary shared by objects, the robot and the XML format.
#include <Eigen/Geometry>
#include <cmath>
#include <string>

namespace afford {

// What a world may hold: beyond these, a value is refused as physically absurd (ODE's own checks
// would end in an assertion, or a state that explodes). worlds/README.md documents them.
struct PhysicalBounds {
  static constexpr double min_length = 1e-3;            // m: every dimension of a shape
  static constexpr double max_length = 1000.0;          // m: every dimension, and |coordinate| of a position
  static constexpr double min_mass = 1e-3;              // kg: an object's given mass
  static constexpr double max_mass = 1e6;               // kg
  static constexpr double min_density = 0.1;            // kg/m^3: an object's given density
  static constexpr double max_density = 1e5;            // kg/m^3 (osmium: 22,590)
  static constexpr double max_friction = 100.0;         // Coulomb mu
  static constexpr double max_gravity = 100.0;          // m/s^2: |gravity|
  static constexpr int max_shapes = 64;                 // primitives of one composite object
  static constexpr double quaternion_tolerance = 1e-6;  // how far |q| may be from 1 for an orientation
};

// Whether (w, x, y, z) is an orientation: finite, of norm 1 within PhysicalBounds::quaternion_tolerance.
// The one check every entry point (shapes, objects, XML, bindings) makes of a quaternion.
inline bool is_unit_quaternion(double w, double x, double y, double z) {
  const double n2 = w * w + x * x + y * y + z * z;
  return std::isfinite(n2) && std::abs(std::sqrt(n2) - 1.0) <= PhysicalBounds::quaternion_tolerance;
}
inline bool is_unit_quaternion(const Eigen::Quaterniond& q) { return is_unit_quaternion(q.w(), q.x(), q.y(), q.z()); }

// A rigid transform. In the world frame: x forward (robot start), y left, z up; metres.
struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // unit quaternion, w x y z

  // The transform applied to a point expressed in this pose's frame.
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return position + orientation * p; }
  // The inverse transform: parent-frame points into this pose's frame.
  Pose inverse() const {
    const Eigen::Quaterniond q = orientation.conjugate();
    return {-(q * position), q};
  }
  // This pose composed with a pose expressed in its frame.
  Pose compose(const Pose& child) const {
    return {apply(child.position), (orientation * child.orientation).normalized()};
  }
  // Pose from a position and roll-pitch-yaw angles (radians, R = Rz(yaw) Ry(pitch) Rx(roll)).
  static Pose from_rpy(const Eigen::Vector3d& position, double roll, double pitch, double yaw);
  // Roll, pitch, yaw (radians) of the orientation, inverse of from_rpy.
  Eigen::Vector3d rpy() const;
  // Heading about +z (radians, in (-pi, pi]) of the frame's x axis projected on the ground.
  double yaw() const;
};

// The basic collision primitives.
enum class ShapeType { Box, Sphere, Cylinder, Capsule };

// "box", "sphere", "cylinder", "capsule".
const char* shape_type_name(ShapeType type);
// Inverse of shape_type_name; throws std::invalid_argument naming the accepted names.
ShapeType parse_shape_type(const std::string& name);

// One primitive placed in its owner's frame.
// dims (metres): box = full side lengths (x, y, z); sphere = (radius, 0, 0);
// cylinder and capsule = (radius, length along local z, 0), a capsule's length excluding its caps.
struct Shape {
  ShapeType type = ShapeType::Box;
  Eigen::Vector3d dims = Eigen::Vector3d::Zero();
  Pose offset;  // in the owner's frame

  // Throws std::invalid_argument if a used dimension is not finite and positive or an unused one is not 0.
  void validate() const;
  // Volume in m^3.
  double volume() const;
  // Lowest z (metres) of the shape when its owner is at `owner` (exact for all four primitives).
  double lowest_z(const Pose& owner) const;
  // Radius (m) of a sphere about the shape's centre that holds all of it.
  double bounding_radius() const;
  // Half-sides (m) of the smallest box in the shape's own frame that holds all of it.
  Eigen::Vector3d half_extents() const;
  // How many entries of dims the type uses (box 3, sphere 1, cylinder/capsule 2).
  static int dims_used(ShapeType type);
};

}  // namespace afford
