#pragma once
// The ground a robot's footprint sweeps along a path: the one swept-area query behind the physics
// shortcuts (Robot::clear_steps), the obstacle-avoidance baseline and the footprint grids.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "afford/robot_description.hpp"
#include "afford/shapes.hpp"

namespace afford {

// A length x width rectangle centred on the robot frame's origin (x forward), placed at each pose of
// a path (x, y, yaw: metres and radians, in one frame, usually the world's) and grown by `margin` (m)
// on every side. The poses are samples: between two of them the rectangle is not tested.
class SweptFootprint {
 public:
  // Throws std::invalid_argument for a size or margin that is not finite and positive (margin >= 0)
  // or a pose that is not finite.
  SweptFootprint(double length, double width, std::vector<Eigen::Vector3d> poses, double margin = 0.0);
  // The robot's own footprint (RobotDescription::footprint) along the path: the one place its
  // rectangle is made from its description.
  static SweptFootprint of(const RobotDescription& robot, std::vector<Eigen::Vector3d> poses, double margin = 0.0) {
    const Eigen::Vector2d size = robot.footprint();
    return {size.x(), size.y(), std::move(poses), margin};
  }

  const std::vector<Eigen::Vector3d>& poses() const { return poses_; }
  double length() const { return length_; }
  double width() const { return width_; }
  double margin() const { return margin_; }
  // The longest travel of a footprint corner between two consecutive poses (m): a margin this wide
  // more covers the ground swept between the samples.
  double step() const;
  // The same path with another margin.
  SweptFootprint grown(double margin) const { return {length_, width_, poses_, margin}; }

  // The corners of pose k's rectangle (margin included): front left, rear left, rear right, front
  // right. Throws std::out_of_range for k >= poses().size().
  std::array<Eigen::Vector2d, 4> corners(size_t k) const;
  // The index of the first pose whose rectangle holds the point (x, y); poses().size() if none does.
  size_t first_holding(const Eigen::Vector2d& point) const;
  // Whether some pose's rectangle holds the point.
  bool holds(const Eigen::Vector2d& point) const { return first_holding(point) < poses_.size(); }
  // The index of the first pose whose rectangle, grown by `extra` (m) more, meets the horizontal
  // projection of a shape placed at `at` (a disc for a sphere, else the projection of its bounding
  // box); poses().size() if none does. Exact for the projections: the separating-axis test.
  size_t first_reaching(const Shape& shape, const Pose& at, double extra = 0.0) const;
  // Points sampled every `spacing` (m, at least the corners) over each pose's rectangle (margin
  // included), pose by pose: the ground the footprint covers.
  std::vector<Eigen::Vector2d> samples(double spacing) const;

 private:
  double length_, width_;
  std::vector<Eigen::Vector3d> poses_;
  double margin_;
};

}  // namespace afford
