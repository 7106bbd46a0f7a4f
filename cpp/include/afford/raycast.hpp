#pragma once
// Exact ray intersection with the basic primitives and the ground plane: the kernel of the laser
// scanner (thesis 4.2.3). Distances in metres along a unit direction, world frame.
#include <Eigen/Core>
#include <limits>

#include "afford/shapes.hpp"

namespace afford {

// A ray: origin (m), unit direction, and the length beyond which nothing counts (m).
struct Ray {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
  double max_range = 8.0;
};

// What a ray that hits nothing within max_range returns.
constexpr double kNoHit = std::numeric_limits<double>::infinity();

// Distance to the first crossing of a surface at t >= 0 and t <= max_range, or kNoHit. A ray that
// starts inside a solid returns where it leaves it (as ODE's ray collider does).
double intersect_ground(const Ray& ray);                                  // the plane z = 0, hit from above or below
double intersect_box(const Ray& ray, const Eigen::Vector3d& sides);       // ray in the box's frame, centred
double intersect_sphere(const Ray& ray, double radius);                   // ray in the sphere's frame
double intersect_cylinder(const Ray& ray, double radius, double length);  // axis z, centred, capped
double intersect_capsule(const Ray& ray, double radius, double length);   // axis z, centred, length without caps
// The interval [t_in, t_out] of the whole line origin + t direction (t unbounded) inside the box
// centred at 0 with half-sides `half` (its own frame); false when the line misses it.
bool line_box_interval(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, const Eigen::Vector3d& half,
                       double& t_in, double& t_out);
// A primitive of the given type and dims (see Shape), ray in the primitive's frame.
double intersect_local(const Ray& local, ShapeType type, const Eigen::Vector3d& dims);
// A shape placed at `pose` (its owner's pose composed with the shape's offset), ray in the world frame.
double intersect(const Ray& ray, const Shape& shape, const Pose& pose);

}  // namespace afford
