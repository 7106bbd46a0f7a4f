#pragma once
// The robot as data: every dimension, mass, friction and motor limit of a skid-steer robot with a
// pitching laser scanner. Kurt3D (thesis sections 3.1, 4.2) is the default; other sizes are made by
// editing or scaling a description, never by editing code.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace afford {

// A rectangular prism with rounded vertical edges, built (thesis 4.2.1) as two boxes crossed in a
// plus shape and four upright cylinders in the corners. Robot frame: centred on x = y = 0.
struct RoundedPrism {
  double length = 0.0;         // m, along x
  double width = 0.0;          // m, along y
  double height = 0.0;         // m, along z
  double corner_radius = 0.0;  // m, radius of the vertical edges; 0 < r < min(length, width) / 2
  double bottom = 0.0;         // m, height of the underside above the ground
  double mass = 0.0;           // kg

  // Calls f(name, member pointer) for every field above, in order.
  template <class F>
  static void for_each_field(F&& f) {
    f("length", &RoundedPrism::length);
    f("width", &RoundedPrism::width);
    f("height", &RoundedPrism::height);
    f("corner_radius", &RoundedPrism::corner_radius);
    f("bottom", &RoundedPrism::bottom);
    f("mass", &RoundedPrism::mass);
  }
};

struct RobotDescription {
  std::string name = "kurt3d";

  // Body (thesis 4.2.1): base carries the wheels, bulk sits on it; both rigidly one body.
  RoundedPrism base;
  RoundedPrism bulk;

  // Wheels (thesis 3.1, 4.2.2): cylinders on hinges, axes along y; three a side.
  double wheel_radius = 0.0;    // m
  double wheel_width = 0.0;     // m
  double wheel_mass = 0.0;      // kg, each
  std::vector<double> wheel_x;  // m, axle positions along x (one entry per wheel pair)
  double wheel_track = 0.0;     // m, distance between left and right wheel centre planes

  // Motors, one per wheel system (side), belt-coupled so all wheels of a side turn alike.
  double motor_power = 0.0;      // W per wheel system
  double max_wheel_speed = 0.0;  // m/s at the wheel rim (no-load speed)
  double max_side_torque = 0.0;  // N m, stall torque summed over a side's axles

  // Friction (Coulomb mu; a contact's mu is the geometric mean of its two geoms).
  double wheel_friction = 0.0;          // along the wheel's rolling direction
  double wheel_lateral_friction = 0.0;  // along the wheel's axis (skid)
  double body_friction = 0.0;           // base, bulk and scanner

  // Laser scanner (thesis 4.2.3): a box on a motorised hinge about y, on a mount glued to the bulk.
  Eigen::Vector3d scanner_mount_size = Eigen::Vector3d::Zero();  // m, box on top of the bulk
  double scanner_mount_mass = 0.0;                               // kg
  Eigen::Vector3d scanner_size = Eigen::Vector3d::Zero();        // m, box centred on the hinge axis
  double scanner_mass = 0.0;                                     // kg
  double scanner_x = 0.0;                                        // m, hinge axis position along x
  double scanner_z = 0.0;                                        // m, hinge axis height
  double scanner_min_pitch = 0.0;                                // rad, hinge stop (negative = nose down)
  double scanner_max_pitch = 0.0;                                // rad
  double scanner_motor_torque = 0.0;                             // N m, hinge motor limit

  // Kurt3D: 45 x 33 x 47 cm, 22.6 kg, 11 cm wheels, 90 W motors, scanner hinge limited to +-90 deg.
  static RobotDescription kurt3d();
  // A copy with every length multiplied by (sx along x, sy along y, sz along z) and every mass by
  // sx*sy*sz, so that density stays; motor torque scales with mass times length, power with mass.
  RobotDescription scaled(double sx, double sy, double sz) const;
  // Throws std::invalid_argument naming the first inconsistent field.
  void validate() const;
  // Total mass in kg.
  double total_mass() const;
  // Overall extent in metres: length (x), width (y, wheels included), height (z, scanner included).
  Eigen::Vector3d extent() const;
  // The ground the robot covers: a rectangle of its extent's length x width (m) centred on the robot
  // frame's origin, x forward. SweptFootprint::of places it along a path.
  Eigen::Vector2d footprint() const { return extent().head<2>(); }
  // Torque limit (N m, summed over a side) at a commanded wheel-rim speed (m/s): the stall torque,
  // capped so that torque times wheel angular speed never exceeds the motor power.
  double side_torque_at(double rim_speed) const;

  // Calls f(name, member pointer) for every field above, in order: the one field table that the
  // bindings, pickling, provenance and the free-space calibration's key read.
  template <class F>
  static void for_each_field(F&& f) {
    f("name", &RobotDescription::name);
    f("base", &RobotDescription::base);
    f("bulk", &RobotDescription::bulk);
    f("wheel_radius", &RobotDescription::wheel_radius);
    f("wheel_width", &RobotDescription::wheel_width);
    f("wheel_mass", &RobotDescription::wheel_mass);
    f("wheel_x", &RobotDescription::wheel_x);
    f("wheel_track", &RobotDescription::wheel_track);
    f("motor_power", &RobotDescription::motor_power);
    f("max_wheel_speed", &RobotDescription::max_wheel_speed);
    f("max_side_torque", &RobotDescription::max_side_torque);
    f("wheel_friction", &RobotDescription::wheel_friction);
    f("wheel_lateral_friction", &RobotDescription::wheel_lateral_friction);
    f("body_friction", &RobotDescription::body_friction);
    f("scanner_mount_size", &RobotDescription::scanner_mount_size);
    f("scanner_mount_mass", &RobotDescription::scanner_mount_mass);
    f("scanner_size", &RobotDescription::scanner_size);
    f("scanner_mass", &RobotDescription::scanner_mass);
    f("scanner_x", &RobotDescription::scanner_x);
    f("scanner_z", &RobotDescription::scanner_z);
    f("scanner_min_pitch", &RobotDescription::scanner_min_pitch);
    f("scanner_max_pitch", &RobotDescription::scanner_max_pitch);
    f("scanner_motor_torque", &RobotDescription::scanner_motor_torque);
  }
};

// The robot's start on the ground: position (m) and heading about +z (rad).
struct RobotStart {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

}  // namespace afford
