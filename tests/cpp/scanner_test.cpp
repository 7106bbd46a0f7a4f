// The scanner against geometry (a wall, the floor), its noise, its band, the robot's own parts,
// and the analytic caster against ODE's ray collider on random scenes.
#include "afford/scanner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "afford/robot.hpp"
#include "afford/world.hpp"

using namespace afford;

namespace {

Pose at_height(double z) { return Pose{{0, 0, z}}; }

ScannerConfig exact(int rows = 181, int cols = 181) {
  ScannerConfig c;
  c.rows = rows;
  c.cols = cols;
  c.noise_sigma = 0;
  return c;
}

ObjectSpec box(const std::string& name, Eigen::Vector3d size, Eigen::Vector3d at, double yaw = 0, bool fixed = false) {
  ObjectSpec o;
  o.name = name;
  o.shapes = {Shape{ShapeType::Box, size, {}}};
  o.pose = Pose::from_rpy(at, 0, 0, yaw);
  o.density = 2400;
  o.fixed = fixed;
  return o;
}

}  // namespace

TEST(Scanner, FloorRangesAreGeometry) {
  World w;  // no robot: nothing but the ground
  const ScannerConfig c = exact();
  const RangeImage img = scan(w, at_height(0.47), c);
  int ground = 0;
  for (int i = 0; i < c.rows; ++i)
    for (int j = 0; j < c.cols; ++j) {
      const Eigen::Vector3d d = c.direction(c.alpha(j), c.beta(i));
      const double expected = d.z() < 0 ? 0.47 / -d.z() : INFINITY;
      if (expected <= c.max_range) {
        ASSERT_NEAR(img.at(i, j), expected, 1e-6 * expected) << i << "," << j;
        ++ground;
      } else {
        ASSERT_EQ(img.at(i, j), kNoReturn) << i << "," << j;
      }
    }
  EXPECT_GT(ground, c.rows * c.cols / 3);
  // Straight ahead along the horizon the beam never meets the ground; the lowest beam ahead does.
  EXPECT_EQ(img.at(c.rows / 2, c.cols / 2), kNoReturn);
  EXPECT_NEAR(img.at(c.rows - 1, c.cols / 2), 0.47 / std::sin(82.8 * M_PI / 180), 1e-6);
}

TEST(Scanner, WallRangesAreGeometry) {
  WorldSpec s;
  s.objects = {box("wall", {0.2, 6, 3}, {2.1, 0, 1.5}, 0, true)};  // its face at x = 2 m
  World w(s);
  const ScannerConfig c = exact();
  const RangeImage img = scan(w, at_height(0.47), c);
  EXPECT_NEAR(img.at(c.rows / 2, c.cols / 2), 2.0, 1e-6);  // straight ahead
  int on_wall = 0;
  for (int i = 0; i < c.rows; ++i)
    for (int j = 0; j < c.cols; ++j) {
      const Eigen::Vector3d d = c.direction(c.alpha(j), c.beta(i));
      if (d.x() <= 0) continue;
      const double t = 2.0 / d.x();
      const Eigen::Vector3d p = Eigen::Vector3d(0, 0, 0.47) + t * d;
      if (std::abs(p.y()) < 2.9 && p.z() > 0.01 && p.z() < 2.99 && t <= c.max_range) {
        ASSERT_NEAR(img.at(i, j), t, 1e-6 * t) << i << "," << j;
        ++on_wall;
      }
    }
  EXPECT_GT(on_wall, 1000);
}

TEST(Scanner, NoiseHasTheConfiguredSigmaAndIsSeeded) {
  World w;
  ScannerConfig c = exact(360, 360);
  const RangeImage clean = scan(w, at_height(0.47), c);
  c.noise_sigma = 0.0025;
  c.seed = 7;
  const RangeImage noisy = scan(w, at_height(0.47), c);
  double sum = 0, sum2 = 0, sum4 = 0;
  int n = 0, beyond2 = 0, beyond3 = 0, tail = 0;
  for (size_t k = 0; k < clean.ranges.size(); ++k) {
    if (clean.ranges[k] == kNoReturn) {
      ASSERT_EQ(noisy.ranges[k], kNoReturn);  // no noise on a missing return
      continue;
    }
    const double e = double(noisy.ranges[k]) - double(clean.ranges[k]);
    sum += e;
    sum2 += e * e;
    sum4 += e * e * e * e;
    beyond2 += std::abs(e) > 2 * 0.0025;
    beyond3 += std::abs(e) > 3 * 0.0025;
    tail += std::abs(e) > 3.5 * 0.0025;  // the ziggurat's tail starts at 3.44 sigma
    ++n;
  }
  const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
  EXPECT_GT(n, 30000);
  EXPECT_NEAR(sigma, 0.0025, 0.0025 * 0.03);
  EXPECT_NEAR(mean, 0.0, 3 * 0.0025 / std::sqrt(n));
  // Gaussian, tails included (the ziggurat's wedges and tail are where a generator goes wrong):
  // P(|e| > 2 sigma) = 4.55%, P(|e| > 3 sigma) = 0.27%, P(|e| > 3.5 sigma) = 0.047%, kurtosis 3.
  EXPECT_NEAR(double(beyond2) / n, 0.0455, 0.004);
  EXPECT_NEAR(double(beyond3) / n, 0.0027, 0.0007);
  EXPECT_NEAR(double(tail) / n, 0.000465, 0.00025);
  EXPECT_NEAR(sum4 / n / std::pow(sum2 / n, 2), 3.0, 0.15);
  EXPECT_EQ(scan(w, at_height(0.47), c).ranges, noisy.ranges);  // same seed, same bits
  c.seed = 8;
  EXPECT_NE(scan(w, at_height(0.47), c).ranges, noisy.ranges);
}

TEST(Scanner, BandIsTheSameRowsOfAFullScan) {
  WorldSpec s;
  s.robot = RobotStart{};
  s.objects = {box("b", {0.3, 0.3, 0.3}, {1.0, 0.2, 0.15}, 0.4)};
  World w(s);
  ScannerConfig c;  // 720 x 720 with noise
  c.rows = 240;
  c.cols = 240;
  const RangeImage full = scan(w, w.robot().scanner_frame(), c);
  c.row_begin = 120;
  c.row_end = 200;
  const RangeImage band = scan(w, w.robot().scanner_frame(), c);
  for (int i = 0; i < c.rows; ++i)
    for (int j = 0; j < c.cols; ++j) {
      if (i >= 120 && i < 200)
        ASSERT_EQ(band.at(i, j), full.at(i, j)) << i << "," << j;
      else
        ASSERT_EQ(band.at(i, j), kNoReturn);
    }
}

TEST(Scanner, SeesTheRobotsOwnPartsAtTheBottom) {
  WorldSpec with;
  with.robot = RobotStart{};
  World w(with);
  const ScannerConfig c = exact();
  const RangeImage img = scan(w, w.robot().scanner_frame(), c);
  const RangeImage bare = scan(World{}, w.robot().scanner_frame(), c);
  // The lowest rows ahead hit the mount and the bulk, far nearer than the ground would be.
  int own = 0;
  for (int j = c.cols / 3; j < 2 * c.cols / 3; ++j) {
    EXPECT_LT(img.at(c.rows - 1, j), 0.2f) << j;
    own += img.at(c.rows - 1, j) < bare.at(c.rows - 1, j) - 0.1f;
  }
  EXPECT_EQ(own, c.cols / 3);
  // The housing itself is not seen: straight ahead at the horizon there is nothing.
  EXPECT_EQ(img.at(c.rows / 2, c.cols / 2), kNoReturn);
}

TEST(Scanner, AnalyticEqualsOdeOnRandomScenes) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  int compared = 0, disagree = 0, both = 0;
  for (int scene = 0; scene < 6; ++scene) {
    WorldSpec s;
    s.robot = RobotStart{};
    World w(s);
    int placed = 0;
    for (int tries = 0; placed < 12 && tries < 500; ++tries) {
      const double ang = (U(rng) - 0.5) * M_PI, d = 0.5 + 1.5 * U(rng), size = 0.2 + 0.2 * U(rng);
      ObjectSpec o;
      o.name = "o" + std::to_string(placed);
      o.density = 2400;
      const int kind = placed % 4;
      const Eigen::Vector3d xy(d * std::cos(ang), d * std::sin(ang), 0);
      if (kind == 0) o.shapes = {Shape{ShapeType::Box, {size, size * 0.8, size * 1.2}, {}}};
      if (kind == 1) o.shapes = {Shape{ShapeType::Sphere, {size / 2, 0, 0}, {}}};
      if (kind == 2) o.shapes = {Shape{ShapeType::Cylinder, {size / 2, size, 0}, {}}};
      if (kind == 3)
        o.shapes = {Shape{ShapeType::Capsule, {size / 4, size, 0}, Pose::from_rpy({0, 0, 0}, M_PI / 2, 0, 0)}};
      const double z = kind == 0 ? size * 0.6 : kind == 1 ? size / 2 : kind == 2 ? size / 2 : size / 4;
      o.pose = Pose::from_rpy(xy + Eigen::Vector3d(0, 0, z), 0, 0, U(rng) * M_PI);
      try {
        w.insert(o);
        ++placed;
      } catch (const std::invalid_argument&) {
      }
    }
    ScannerConfig c = exact(120, 120);
    const RangeImage a = scan(w, w.robot().scanner_frame(), c, ScanBackend::Analytic);
    const RangeImage b = scan(w, w.robot().scanner_frame(), c, ScanBackend::Ode);
    for (size_t k = 0; k < a.ranges.size(); ++k) {
      ++compared;
      const bool ha = a.ranges[k] != kNoReturn, hb = b.ranges[k] != kNoReturn;
      if (ha && hb) {
        ++both;
        disagree += std::abs(a.ranges[k] - b.ranges[k]) > 1e-6f;
      } else {
        disagree += ha != hb;
      }
    }
  }
  EXPECT_GT(both, compared / 3);
  EXPECT_EQ(disagree, 0) << disagree << " of " << compared << " beams";
}

TEST(Scanner, RejectsBadConfigs) {
  World w;
  ScannerConfig c;
  c.rows = 0;
  EXPECT_THROW(scan(w, at_height(0.5), c), std::invalid_argument);
  c = ScannerConfig{};
  c.row_begin = 500;
  c.row_end = 100;
  EXPECT_THROW(scan(w, at_height(0.5), c), std::invalid_argument);
  c = ScannerConfig{};
  c.max_range = std::nan("");
  EXPECT_THROW(scan(w, at_height(0.5), c), std::invalid_argument);
}
