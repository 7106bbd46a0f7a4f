#include "afford/raycast.hpp"

#include <algorithm>
#include <cmath>

namespace afford {
namespace {

// The smallest root of the two in [0, max] that is a crossing; kNoHit when neither is.
double first_in_range(double t0, double t1, double max) {
  if (t0 > t1) std::swap(t0, t1);
  if (t0 >= 0 && t0 <= max) return t0;
  if (t1 >= 0 && t1 <= max) return t1;
  return kNoHit;
}

// Roots of |o + t d|^2 = r^2 restricted to the components selected by `mask` (1 = used).
bool quadratic(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& mask, double r, double& t0,
               double& t1) {
  const Eigen::Vector3d om = o.cwiseProduct(mask), dm = d.cwiseProduct(mask);
  const double a = dm.squaredNorm();
  if (a < 1e-300) return false;
  const double b = om.dot(dm);  // half of the linear coefficient
  const double c = om.squaredNorm() - r * r;
  const double disc = b * b - a * c;
  if (disc < 0) return false;
  // Numerically stable pair of roots.
  const double q = -(b + std::copysign(std::sqrt(disc), b));
  if (q == 0) {
    t0 = t1 = 0;
    return true;
  }
  t0 = q / a;
  t1 = c / q;
  if (t0 > t1) std::swap(t0, t1);
  return true;
}

}  // namespace

double intersect_ground(const Ray& ray) {
  const double oz = ray.origin.z(), dz = ray.direction.z();
  if (dz == 0) return oz == 0 ? 0.0 : kNoHit;
  const double t = -oz / dz;
  return (t >= 0 && t <= ray.max_range) ? t : kNoHit;
}

bool line_box_interval(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, const Eigen::Vector3d& half,
                       double& t_in, double& t_out) {
  // Slabs: entry is the largest near-plane crossing, exit the smallest far-plane crossing.
  t_in = -kNoHit, t_out = kNoHit;
  for (int i = 0; i < 3; ++i) {
    const double o = origin[i], d = direction[i], h = half[i];
    if (d == 0) {
      if (o < -h || o > h) return false;
      continue;
    }
    double a = (-h - o) / d, b = (h - o) / d;
    if (a > b) std::swap(a, b);
    t_in = std::max(t_in, a);
    t_out = std::min(t_out, b);
    if (t_in > t_out) return false;
  }
  return true;
}

double intersect_box(const Ray& ray, const Eigen::Vector3d& sides) {
  double t_in, t_out;
  if (!line_box_interval(ray.origin, ray.direction, sides / 2, t_in, t_out)) return kNoHit;
  return first_in_range(t_in, t_out, ray.max_range);
}

double intersect_sphere(const Ray& ray, double radius) {
  double t0, t1;
  if (!quadratic(ray.origin, ray.direction, Eigen::Vector3d::Ones(), radius, t0, t1)) return kNoHit;
  return first_in_range(t0, t1, ray.max_range);
}

namespace {

// The parameter interval [in, out] in which a line lies inside a solid; false when it never does.
struct Interval {
  double in, out;
};

// Inside the capped cylinder of the given radius about z, |z| <= half_length.
bool capped_cylinder_interval(const Ray& ray, double radius, double half_length, Interval& span) {
  const Eigen::Vector3d& o = ray.origin;
  const Eigen::Vector3d& d = ray.direction;
  double side0, side1;
  if (!quadratic(o, d, Eigen::Vector3d(1, 1, 0), radius, side0, side1)) {
    // Parallel to the axis (or missing the side): inside the circle for all t, or never.
    if (o.x() * o.x() + o.y() * o.y() > radius * radius) return false;
    side0 = -kNoHit;
    side1 = kNoHit;
  }
  double cap0 = -kNoHit, cap1 = kNoHit;
  if (d.z() != 0) {
    cap0 = (-half_length - o.z()) / d.z();
    cap1 = (half_length - o.z()) / d.z();
    if (cap0 > cap1) std::swap(cap0, cap1);
  } else if (std::abs(o.z()) > half_length) {
    return false;
  }
  span = {std::max(side0, cap0), std::min(side1, cap1)};
  return span.in <= span.out;
}

bool sphere_interval(const Ray& ray, const Eigen::Vector3d& centre, double radius, Interval& span) {
  return quadratic(ray.origin - centre, ray.direction, Eigen::Vector3d::Ones(), radius, span.in, span.out);
}

}  // namespace

double intersect_cylinder(const Ray& ray, double radius, double length) {
  Interval span;
  if (!capped_cylinder_interval(ray, radius, length / 2, span)) return kNoHit;
  return first_in_range(span.in, span.out, ray.max_range);
}

double intersect_capsule(const Ray& ray, double radius, double length) {
  // The union of a capped cylinder and a sphere at each end: along the ray, the union of their
  // intervals; the first crossing at t >= 0 is an entry, or the exit of the interval holding t = 0.
  Interval parts[3];
  int n = 0;
  const double h = length / 2;
  if (capped_cylinder_interval(ray, radius, h, parts[n])) ++n;
  if (sphere_interval(ray, Eigen::Vector3d(0, 0, -h), radius, parts[n])) ++n;
  if (sphere_interval(ray, Eigen::Vector3d(0, 0, h), radius, parts[n])) ++n;
  std::sort(parts, parts + n, [](const Interval& a, const Interval& b) { return a.in < b.in; });
  for (int i = 0; i < n;) {
    Interval merged = parts[i++];
    while (i < n && parts[i].in <= merged.out) merged.out = std::max(merged.out, parts[i++].out);
    if (merged.out < 0) continue;  // wholly behind the origin
    return first_in_range(merged.in, merged.out, ray.max_range);
  }
  return kNoHit;
}

double intersect_local(const Ray& local, ShapeType type, const Eigen::Vector3d& dims) {
  switch (type) {
    case ShapeType::Box:
      return intersect_box(local, dims);
    case ShapeType::Sphere:
      return intersect_sphere(local, dims[0]);
    case ShapeType::Cylinder:
      return intersect_cylinder(local, dims[0], dims[1]);
    case ShapeType::Capsule:
      return intersect_capsule(local, dims[0], dims[1]);
  }
  return kNoHit;
}

double intersect(const Ray& ray, const Shape& shape, const Pose& pose) {
  // The ray in the shape's frame.
  const Eigen::Matrix3d Rt = pose.orientation.toRotationMatrix().transpose();
  return intersect_local({Rt * (ray.origin - pose.position), Rt * ray.direction, ray.max_range}, shape.type,
                         shape.dims);
}

}  // namespace afford
