// The analytic ray kernels against geometry worked by hand and against ODE's own ray collider
// (the thesis's simulator's method) on many random primitives, poses and rays.
#include "afford/raycast.hpp"

#include <gtest/gtest.h>
#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "afford/error.hpp"

using namespace afford;

namespace {
Ray ray(Eigen::Vector3d o, Eigen::Vector3d d, double max = 8.0) { return {o, d.normalized(), max}; }
}  // namespace

TEST(Raycast, HandWorkedCases) {
  // A wall 2 m ahead: a box of 0.2 m depth centred at x = 2.1 seen from the origin.
  EXPECT_DOUBLE_EQ(intersect_box(ray({-2.1, 0, 0}, {1, 0, 0}), {0.2, 4, 1}), 2.0);
  // The ground from 0.47 m up, looking 45 deg down: 0.47 * sqrt(2).
  EXPECT_NEAR(intersect_ground(ray({0, 0, 0.47}, {1, 0, -1})), 0.47 * std::sqrt(2.0), 1e-15);
  EXPECT_EQ(intersect_ground(ray({0, 0, 0.47}, {1, 0, 0})), kNoHit);
  // A sphere of radius 0.5 at 3 m: 2.5 m; from inside its centre: the radius.
  EXPECT_DOUBLE_EQ(intersect_sphere(ray({-3, 0, 0}, {1, 0, 0}), 0.5), 2.5);
  EXPECT_DOUBLE_EQ(intersect_sphere(ray({0, 0, 0}, {0, 1, 0}), 0.5), 0.5);
  // Out of range.
  EXPECT_EQ(intersect_sphere(ray({-3, 0, 0}, {1, 0, 0}, 2.0), 0.5), kNoHit);
  // A cylinder (r 0.2, length 1 along z) hit on its side and on its cap.
  EXPECT_DOUBLE_EQ(intersect_cylinder(ray({-1, 0, 0}, {1, 0, 0}), 0.2, 1.0), 0.8);
  EXPECT_DOUBLE_EQ(intersect_cylinder(ray({0.1, 0, 2}, {0, 0, -1}), 0.2, 1.0), 1.5);
  EXPECT_EQ(intersect_cylinder(ray({0.3, 0, 2}, {0, 0, -1}), 0.2, 1.0), kNoHit);
  // A capsule (r 0.2, length 1): along its axis the cap's pole is 0.7 from the centre.
  EXPECT_DOUBLE_EQ(intersect_capsule(ray({0, 0, 2}, {0, 0, -1}), 0.2, 1.0), 1.3);
  EXPECT_DOUBLE_EQ(intersect_capsule(ray({-1, 0, 0.3}, {1, 0, 0}), 0.2, 1.0), 0.8);
  EXPECT_DOUBLE_EQ(intersect_capsule(ray({0, 0, 0}, {0, 0, 1}), 0.2, 1.0), 0.7);  // from inside: the exit
}

namespace {

// ODE's answer for the same ray and primitive: the depth of its closest contact, or kNoHit.
double ode_ray(const Ray& r, const Shape& s, const Pose& p) {
  dGeomID g = nullptr;
  switch (s.type) {
    case ShapeType::Box:
      g = dCreateBox(nullptr, s.dims[0], s.dims[1], s.dims[2]);
      break;
    case ShapeType::Sphere:
      g = dCreateSphere(nullptr, s.dims[0]);
      break;
    case ShapeType::Cylinder:
      g = dCreateCylinder(nullptr, s.dims[0], s.dims[1]);
      break;
    case ShapeType::Capsule:
      g = dCreateCapsule(nullptr, s.dims[0], s.dims[1]);
      break;
  }
  dGeomSetPosition(g, p.position.x(), p.position.y(), p.position.z());
  const dQuaternion q = {p.orientation.w(), p.orientation.x(), p.orientation.y(), p.orientation.z()};
  dGeomSetQuaternion(g, q);
  dGeomID ray = dCreateRay(nullptr, r.max_range);
  dGeomRaySet(ray, r.origin.x(), r.origin.y(), r.origin.z(), r.direction.x(), r.direction.y(), r.direction.z());
  dGeomRaySetClosestHit(ray, 1);
  dContactGeom c;
  const int n = dCollide(ray, g, 1, &c, sizeof(dContactGeom));
  dGeomDestroy(ray);
  dGeomDestroy(g);
  return n ? c.depth : kNoHit;
}

struct Agreement {
  int compared = 0, both_hit = 0, disagree = 0, ode_missed = 0, off_surface = 0;
};

// Signed distance (m) of a point in the shape's frame from its surface: 0 on it.
double surface_distance(const Shape& s, const Eigen::Vector3d& q) {
  const double r = s.dims[0], h = s.dims[1] / 2;
  switch (s.type) {
    case ShapeType::Box:
      return (q.cwiseAbs() - s.dims / 2).maxCoeff();
    case ShapeType::Sphere:
      return q.norm() - r;
    case ShapeType::Cylinder:
      return std::max(std::hypot(q.x(), q.y()) - r, std::abs(q.z()) - h);
    case ShapeType::Capsule: {
      const Eigen::Vector3d on_axis(0, 0, std::clamp(q.z(), -h, h));
      return (q - on_axis).norm() - r;
    }
  }
  return 0;
}

Agreement compare(ShapeType type, bool origins_outside, unsigned seed) {
  ensure_ode_ready();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1), S(0.1, 0.5);
  Agreement a;
  for (int i = 0; i < 4000; ++i) {
    Shape s{type, {S(rng), 0, 0}, {}};
    if (type == ShapeType::Box) s.dims = {S(rng), S(rng), S(rng)};
    if (type == ShapeType::Cylinder || type == ShapeType::Capsule) s.dims[1] = 2 * S(rng);
    const Pose p = Pose::from_rpy({U(rng), U(rng), U(rng)}, M_PI * U(rng), M_PI * U(rng), M_PI * U(rng));
    // Aim at a random point near the shape so that about half the rays hit.
    const Eigen::Vector3d origin = p.position + Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized() * 2.0;
    const Eigen::Vector3d target = p.position + 0.4 * Eigen::Vector3d(U(rng), U(rng), U(rng));
    Ray r{origins_outside ? origin : p.position + 0.02 * Eigen::Vector3d(U(rng), U(rng), U(rng)),
          (target - origin).normalized(), 8.0};
    const double mine = intersect(r, s, p), theirs = ode_ray(r, s, p);
    ++a.compared;
    if (mine != kNoHit && theirs != kNoHit) {
      ++a.both_hit;
      if (std::abs(mine - theirs) > 1e-6) ++a.disagree;
    } else if (mine != kNoHit && theirs == kNoHit && !origins_outside) {
      ++a.ode_missed;  // judged against the geometry below instead
    } else if ((mine == kNoHit) != (theirs == kNoHit)) {
      ++a.disagree;
    }
    if (mine != kNoHit) {
      const double off = surface_distance(s, p.orientation.inverse() * (r.origin + mine * r.direction - p.position));
      if (std::abs(off) > 1e-9) ++a.off_surface;
    } else if (!origins_outside) {
      ++a.off_surface;  // a ray from inside a bounded solid must leave it
    }
  }
  return a;
}

}  // namespace

class RaycastVsOde : public ::testing::TestWithParam<ShapeType> {};

TEST_P(RaycastVsOde, RaysFromOutsideAgreeTo1e6) {
  const Agreement a = compare(GetParam(), true, 11);
  EXPECT_GT(a.both_hit, a.compared / 5) << "too few hits to compare";
  EXPECT_EQ(a.off_surface, 0) << "hit points off the surface";
  EXPECT_EQ(a.disagree, 0) << a.disagree << " of " << a.compared << " rays disagree (" << a.both_hit << " hit both)";
}

TEST_P(RaycastVsOde, RaysFromInsideReportTheExit) {
  // From inside, every ray leaves the solid at a point on its surface; where ODE reports a hit it
  // agrees. ODE's ray-capsule collider misses some near-axis rays from inside (3 in 4000 here);
  // those are held to the geometry alone.
  const Agreement a = compare(GetParam(), false, 12);
  EXPECT_EQ(a.off_surface, 0);
  EXPECT_EQ(a.disagree, 0) << a.disagree << " of " << a.compared << " rays disagree (" << a.both_hit << " hit both)";
  EXPECT_LE(a.ode_missed, GetParam() == ShapeType::Capsule ? 10 : 0);
}

INSTANTIATE_TEST_SUITE_P(Primitives, RaycastVsOde,
                         ::testing::Values(ShapeType::Box, ShapeType::Sphere, ShapeType::Cylinder, ShapeType::Capsule),
                         [](const auto& info) { return std::string(shape_type_name(info.param)); });
