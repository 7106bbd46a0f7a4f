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

// An object the robot touched "stayed put" when its centre of mass moved less than this (m) between
// the first touch and the behaviour's end: a box scraped or a cylinder met along its axis, not a
// sphere pushed ahead.
constexpr double kStayedPut = 0.01;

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
  // How far (m) the centre of mass of each touched object moved from the robot's first touch of it
  // to the behaviour's end, in `touched` order (0 for fixed objects).
  std::vector<double> touched_moved;
  // Objects the robot touched in the behaviour's last simulated control step: in contact as it
  // ended (a stall pressed against one), in first-touch order. Empty when nothing was simulated.
  std::vector<std::string> touching_at_end;
  // Whether the robot touched an object that stayed put (moved less than kStayedPut): a contact
  // that did not yield, decided by the physics alone; execution prefers behaviours without one.
  bool blocking_contact = false;
  bool success = false;     // judged from the displacement alone
  double duration = 0.0;    // seconds of the behaviour (its steps x the control step)
  int simulated_steps = 0;  // control steps actually simulated (fewer when a shortcut applied)
  std::string shortcut;     // "" (simulated to the end), "clear" (nothing simulated), "stalled" or "unreachable"
  // Recorded only when perform() is asked to (record = true), for replaying what the physics did:
  // the robot frame's pose (world frame) at the start and after each control step, and the poses of
  // every portable object that moved (more than 1 mm or 10 mrad), at the same instants. Steps a shortcut
  // fast-forwarded get the free-space path's pose, flat on the ground; a shortcut that ended early ends the lists
  // early.
  std::vector<Pose> robot_poses;
  std::vector<std::pair<std::string, std::vector<Pose>>> object_poses;
};

// Ways to reach a behaviour's outcome with less simulation. All off by default: perform() then
// simulates every step. Each is checked against the full simulation (bench explore, tests).
struct Shortcuts {
  // The leading control steps in which the robot touches nothing are not simulated: until its first
  // touch the robot's path is the free-space run's, solver draw for solver draw (World::solve), so
  // the robot starts from the free-space run's state after them. Which steps those are: the
  // free-space sweep (the robot's footprint along its free-space path, widened by `clearance` plus
  // one control step's travel) rules out most cheaply, then the contact test of every substep of the
  // free-space run finds the first touch. The simulation takes over settle_steps control steps
  // before it, so that the objects it wakes there have settled on the ground as in the full
  // simulation (a resting object sinks about 0.2 mm into it within the first step). When the robot
  // touches nothing, the outcome is the free-space one and nothing is simulated (the world is left
  // as it was). Applies only with every object at rest and the robot at rest at its start.
  bool skip_clear_steps = false;
  double clearance = 0.03;  // m
  int settle_steps = 1;
  // Objects at rest sleep until something awake touches them (World::sleep_objects_at_rest).
  bool sleep_objects = false;
  // End the behaviour once the robot, touching an object, has moved less than stall_distance (m)
  // and turned less than stall_angle (rad) over the last stall_steps control steps: open-loop
  // wheels against something that does not yield stay where they are.
  bool stop_when_stalled = false;
  int stall_steps = 6;
  double stall_distance = 0.002;
  double stall_angle = 0.002;
  // End the behaviour as a failure once the displacement still required exceeds what the remaining
  // steps can cover at reach_margin times the robot's top speed in free space (per control step).
  // The wheels are servoed to the behaviour's rim speeds, so what the robot touches holds it back
  // rather than speeds it up: on 500 complex trials 17 of 3,500 outcomes differ from the full
  // simulation at reach_margin 1, as at 1.25, with 9% fewer steps simulated.
  bool stop_when_unreachable = false;
  double reach_margin = 1.0;

  // Every shortcut on, with the defaults above.
  static Shortcuts all() {
    Shortcuts s;
    s.skip_clear_steps = s.sleep_objects = s.stop_when_stalled = s.stop_when_unreachable = true;
    return s;
  }
};

}  // namespace afford
