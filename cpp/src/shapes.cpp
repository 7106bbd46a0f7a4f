#include "afford/shapes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace afford {

Pose Pose::from_rpy(const Eigen::Vector3d& position, double roll, double pitch, double yaw) {
  Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                         Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                         Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  return {position, q.normalized()};
}

Eigen::Vector3d Pose::rpy() const {
  const Eigen::Matrix3d R = orientation.toRotationMatrix();
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

double Pose::yaw() const {
  const Eigen::Vector3d x = orientation * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

const char* shape_type_name(ShapeType type) {
  switch (type) {
    case ShapeType::Box:
      return "box";
    case ShapeType::Sphere:
      return "sphere";
    case ShapeType::Cylinder:
      return "cylinder";
    case ShapeType::Capsule:
      return "capsule";
  }
  return "?";
}

ShapeType parse_shape_type(const std::string& name) {
  if (name == "box") return ShapeType::Box;
  if (name == "sphere") return ShapeType::Sphere;
  if (name == "cylinder") return ShapeType::Cylinder;
  if (name == "capsule") return ShapeType::Capsule;
  throw std::invalid_argument("unknown shape '" + name + "': expected one of box, sphere, cylinder, capsule");
}

int Shape::dims_used(ShapeType type) {
  switch (type) {
    case ShapeType::Box:
      return 3;
    case ShapeType::Sphere:
      return 1;
    default:
      return 2;
  }
}

void Shape::validate() const {
  static const char* meaning[4] = {"x, y, z side lengths", "radius", "radius, length", "radius, length"};
  const int used = dims_used(type);
  for (int i = 0; i < 3; ++i) {
    const double v = dims[i];
    const bool ok =
        i < used ? (std::isfinite(v) && v >= PhysicalBounds::min_length && v <= PhysicalBounds::max_length) : v == 0.0;
    if (!ok) {
      char got[32];
      std::snprintf(got, sizeof got, "%.6g", v);
      throw std::invalid_argument(std::string(shape_type_name(type)) + " dimensions must be " + std::to_string(used) +
                                  " lengths from 1 mm to 1 km (" + meaning[static_cast<int>(type)] +
                                  ", metres), got dims[" + std::to_string(i) + "] = " + got);
    }
  }
  if (!offset.position.allFinite() || !is_unit_quaternion(offset.orientation) ||
      offset.position.cwiseAbs().maxCoeff() > PhysicalBounds::max_length) {
    throw std::invalid_argument("shape offset must be a position within 1 km and a unit quaternion");
  }
}

double Shape::volume() const {
  const double r = dims[0];
  switch (type) {
    case ShapeType::Box:
      return dims[0] * dims[1] * dims[2];
    case ShapeType::Sphere:
      return 4.0 / 3.0 * M_PI * r * r * r;
    case ShapeType::Cylinder:
      return M_PI * r * r * dims[1];
    case ShapeType::Capsule:
      return M_PI * r * r * dims[1] + 4.0 / 3.0 * M_PI * r * r * r;
  }
  return 0.0;
}

double Shape::lowest_z(const Pose& owner) const {
  const Pose p = owner.compose(offset);
  const Eigen::Matrix3d R = p.orientation.toRotationMatrix();
  const Eigen::Vector3d zrow = R.row(2).transpose();  // z of each local axis
  const double c = p.position.z();
  switch (type) {
    case ShapeType::Box:
      return c - 0.5 * (std::abs(zrow.x()) * dims[0] + std::abs(zrow.y()) * dims[1] + std::abs(zrow.z()) * dims[2]);
    case ShapeType::Sphere:
      return c - dims[0];
    case ShapeType::Cylinder: {
      const double az = std::abs(zrow.z());
      return c - 0.5 * dims[1] * az - dims[0] * std::sqrt(std::max(0.0, 1.0 - az * az));
    }
    case ShapeType::Capsule:
      return c - 0.5 * dims[1] * std::abs(zrow.z()) - dims[0];
  }
  return c;
}

double Shape::bounding_radius() const {
  switch (type) {
    case ShapeType::Box:
      return 0.5 * dims.norm();
    case ShapeType::Sphere:
      return dims[0];
    case ShapeType::Cylinder:
      return std::hypot(dims[0], dims[1] / 2);
    case ShapeType::Capsule:
      return dims[0] + dims[1] / 2;
  }
  return 0.0;
}

Eigen::Vector3d Shape::half_extents() const {
  switch (type) {
    case ShapeType::Box:
      return dims / 2;
    case ShapeType::Sphere:
      return Eigen::Vector3d::Constant(dims[0]);
    case ShapeType::Cylinder:
      return {dims[0], dims[0], dims[1] / 2};
    case ShapeType::Capsule:
      return {dims[0], dims[0], dims[0] + dims[1] / 2};
  }
  return Eigen::Vector3d::Zero();
}

}  // namespace afford
