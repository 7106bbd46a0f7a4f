#pragma once
// The seven open-loop behaviours of Table 5.1 and what performing one produced.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "afford/shapes.hpp"

namespace afford {

// An open-loop behaviour: both wheel systems held at fixed rim speeds for a number of control steps.
struct Behaviour {
  std::string name;
  double v_left = 0.0;   // m/s, left wheel system rim speed
  double v_right = 0.0;  // m/s, right wheel system rim speed
  int steps = 0;         // control steps of 80 ms (PhysicsConfig::control_step)
  // Table 5.1's required displacements, in the thesis's own sign: d2 < 0 is to the LEFT.
  // Kept only for comparison; success criteria are calibrated per robot (see SuccessCriterion).
  double thesis_d1 = 0.0;  // m, longitudinal
  double thesis_d2 = 0.0;  // m, lateral, thesis sign (right positive)
};

// The seven behaviours of Table 5.1 in the thesis's order 0..6, turn-sharp-left ... turn-sharp-right.
const std::vector<Behaviour>& table_5_1();
// One of them by name ("move-forward"); throws std::invalid_argument listing the names.
const Behaviour& behaviour_named(const std::string& name);

// What a behaviour must achieve, in the robot's start frame (x forward, y left, metres):
// success iff longitudinal >= min_longitudinal and, when min_lateral != 0,
// lateral * sign(min_lateral) >= |min_lateral|.
struct SuccessCriterion {
  double min_longitudinal = 0.0;
  double min_lateral = 0.0;
  // The criterion applied to a displacement.
  bool met(double longitudinal, double lateral) const;
};

// What performing a behaviour produced. Displacement of the robot frame's origin, in the robot's
// start frame (x forward, y left); heading change in radians, counter-clockwise positive.
struct Outcome {
  std::string behaviour;
  double longitudinal = 0.0;    // m
  double lateral = 0.0;         // m, left positive (Table 5.1's d2 has the opposite sign)
  double heading_change = 0.0;  // rad
  Pose final_pose;              // robot frame in the world frame
  std::vector<Eigen::Vector3d>
      path;  // robot (x, y, yaw) in the world frame (m, rad) at the start and after each control step
  std::vector<std::string> touched;  // objects the robot touched, in first-touch order
  bool success = false;              // judged from the displacement alone
  double duration = 0.0;             // simulated seconds
};

}  // namespace afford
