// The robot as data (RobotDescription): Kurt3D's numbers, scaling, the checks, mass and extent.
#include "afford/robot_description.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace afford {

RobotDescription RobotDescription::kurt3d() {
  RobotDescription d;
  d.name = "kurt3d";
  // Base: 45 cm long between the wheels, 3.5 cm ground clearance; bulk stacked on it.
  d.base = {0.45, 0.25, 0.13, 0.04, 0.035, 12.0};
  d.bulk = {0.40, 0.25, 0.12, 0.03, 0.165, 7.0};
  // Six 11 cm wheels, three a side; outer faces at +-16.5 cm make the 33 cm width.
  d.wheel_radius = 0.055;
  d.wheel_width = 0.035;
  d.wheel_mass = 0.3;
  d.wheel_x = {0.17, 0.0, -0.17};
  d.wheel_track = 0.295;
  // One 90 W motor per wheel system; rim speed limit and stall torque at the axles of one side.
  d.motor_power = 90.0;
  d.max_wheel_speed = 0.9;
  d.max_side_torque = 3.0;
  d.wheel_friction = 1.0;
  d.wheel_lateral_friction = 0.05;
  d.body_friction = 0.3;
  // Scanner on a mount at the front of the bulk; its top at 47 cm.
  d.scanner_mount_size = {0.10, 0.20, 0.04};
  d.scanner_mount_mass = 0.3;
  d.scanner_size = {0.14, 0.15, 0.14};
  d.scanner_mass = 1.5;
  d.scanner_x = 0.12;
  d.scanner_z = 0.40;
  d.scanner_min_pitch = -M_PI / 2;
  d.scanner_max_pitch = M_PI / 2;
  d.scanner_motor_torque = 5.0;
  return d;
}

RobotDescription RobotDescription::scaled(double sx, double sy, double sz) const {
  if (!(sx > 0 && sy > 0 && sz > 0 && std::isfinite(sx * sy * sz)))
    throw std::invalid_argument("scale factors must be finite and positive");
  RobotDescription d = *this;
  const double sm = sx * sy * sz;
  auto prism = [&](RoundedPrism& p) {
    p.length *= sx;
    p.width *= sy;
    p.height *= sz;
    p.corner_radius *= std::min(sx, sy);
    p.bottom *= sz;
    p.mass *= sm;
  };
  prism(d.base);
  prism(d.bulk);
  d.wheel_radius *= sz;
  d.wheel_width *= sy;
  d.wheel_mass *= sm;
  for (double& x : d.wheel_x) x *= sx;
  d.wheel_track *= sy;
  d.motor_power *= sm;
  d.max_side_torque *= sm * sz;
  d.scanner_mount_size = d.scanner_mount_size.cwiseProduct(Eigen::Vector3d(sx, sy, sz));
  d.scanner_mount_mass *= sm;
  d.scanner_size = d.scanner_size.cwiseProduct(Eigen::Vector3d(sx, sy, sz));
  d.scanner_mass *= sm;
  d.scanner_x *= sx;
  d.scanner_z *= sz;
  d.scanner_motor_torque *= sm * sz;
  d.name = name + "-scaled";
  return d;
}

void RobotDescription::validate() const {
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("robot description '" + name + "': " + what);
  };
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  for (const auto* p : {&base, &bulk}) {
    const std::string which = p == &base ? "base" : "bulk";
    need(positive(p->length) && positive(p->width) && positive(p->height) && positive(p->mass),
         which + " length, width, height and mass must be positive");
    need(positive(p->corner_radius) && p->corner_radius < 0.5 * std::min(p->length, p->width),
         which + " corner_radius must be in (0, min(length, width) / 2)");
    need(std::isfinite(p->bottom) && p->bottom >= 0, which + " bottom must be >= 0 m");
  }
  need(bulk.bottom >= base.bottom + base.height - 1e-9, "the bulk must sit on or above the base");
  need(positive(wheel_radius) && positive(wheel_width) && positive(wheel_mass),
       "wheel radius, width, mass must be positive");
  need(!wheel_x.empty(), "wheel_x needs at least one axle position");
  for (double x : wheel_x) need(std::isfinite(x), "wheel_x entries must be finite");
  need(base.bottom < 2 * wheel_radius, "the base must clear the ground less than a wheel diameter up");
  need(positive(wheel_track) && wheel_track - wheel_width > base.width,
       "wheel_track minus wheel_width must exceed the base width (wheels outside the base)");
  need(positive(motor_power) && positive(max_wheel_speed) && positive(max_side_torque),
       "motor_power, max_wheel_speed and max_side_torque must be positive");
  need(std::isfinite(wheel_friction) && wheel_friction >= 0 && std::isfinite(wheel_lateral_friction) &&
           wheel_lateral_friction >= 0 && std::isfinite(body_friction) && body_friction >= 0,
       "friction coefficients must be finite and >= 0");
  need(scanner_mount_size.allFinite() && scanner_mount_size.minCoeff() > 0 && positive(scanner_mount_mass),
       "scanner mount size and mass must be positive");
  need(scanner_size.allFinite() && scanner_size.minCoeff() > 0 && positive(scanner_mass),
       "scanner size and mass must be positive");
  need(std::isfinite(scanner_x) && positive(scanner_z), "scanner position must be finite, above the ground");
  need(std::isfinite(scanner_min_pitch) && std::isfinite(scanner_max_pitch) && scanner_min_pitch < scanner_max_pitch &&
           scanner_min_pitch >= -M_PI / 2 - 1e-12 && scanner_max_pitch <= M_PI / 2 + 1e-12,
       "scanner pitch limits must satisfy -pi/2 <= min < max <= pi/2");
  need(positive(scanner_motor_torque), "scanner_motor_torque must be positive");
}

double RobotDescription::total_mass() const {
  return base.mass + bulk.mass + scanner_mount_mass + scanner_mass + wheel_mass * 2 * wheel_x.size();
}

Eigen::Vector3d RobotDescription::extent() const {
  double half_len = std::max(base.length, bulk.length) / 2;
  for (double x : wheel_x) half_len = std::max(half_len, std::abs(x) + wheel_radius);
  const double width = std::max({wheel_track + wheel_width, base.width, bulk.width});
  const double height =
      std::max({bulk.bottom + bulk.height + scanner_mount_size.z(), scanner_z + scanner_size.z() / 2});
  return {2 * half_len, width, height};
}

double RobotDescription::side_torque_at(double rim_speed) const {
  const double omega = std::abs(rim_speed) / wheel_radius;  // rad/s at the axle
  if (omega < 1e-9) return max_side_torque;
  return std::min(max_side_torque, motor_power / omega);
}

}  // namespace afford
