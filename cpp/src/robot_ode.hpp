#pragma once
// The physics engine's side of a Robot, for the core's own sources: its ODE bodies, joints and geoms.
#include <ode/ode.h>

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "afford/robot.hpp"

namespace afford {

struct Robot::Ode {
  dBodyID chassis = nullptr;
  dBodyID scanner = nullptr;
  std::vector<dBodyID> wheels_left, wheels_right;
  std::vector<dJointID> hinges_left, hinges_right;
  dJointID scanner_hinge = nullptr;
  dGeomID scanner_geom = nullptr;  // the scanner housing, which the beams start inside of and so do not see
  std::vector<dGeomID> geoms;
  std::vector<dBodyID> bodies;

  // Adds a rounded prism (two crossed boxes and four corner cylinders) of the chassis to `world`'s
  // robot space: its mass into `total`, each geom with its centre (robot frame) into `placed`.
  void add_prism(World& world, const RobotDescription& d, const RoundedPrism& p, dMass& total,
                 std::vector<std::pair<dGeomID, Eigen::Vector3d>>& placed);
};

}  // namespace afford
