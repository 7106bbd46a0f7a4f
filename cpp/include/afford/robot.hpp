#pragma once
// The simulated robot inside a World: its bodies, joints and motors, and performing behaviours. The
// physics engine's bodies, joints and geoms live in Robot::Ode (cpp/src/robot_ode.hpp).
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "afford/behaviours.hpp"
#include "afford/dynamics.hpp"
#include "afford/robot_description.hpp"
#include "afford/shapes.hpp"

namespace afford {

class World;

class Robot {
 public:
  // One body's state: position, linear and angular velocity (world frame), orientation.
  struct BodyState {
    Eigen::Vector3d position, linear, angular;
    Eigen::Quaterniond orientation;
  };
  // The calibration of a behaviour: its free-space outcome and every body's state after each
  // control step (index 0: the start), in the calibration world (start at the origin, facing +x).
  struct Calibration {
    Outcome outcome;
    std::vector<std::vector<BodyState>> states;
    // Every body's state after each substep: substates[k * substeps + j] ends substep j of step k.
    std::vector<std::vector<BodyState>> substates;
  };
  // Built by World; `start` places the robot frame (ground level, centre of the footprint).
  Robot(World& world, const RobotDescription& description, const RobotStart& start);
  ~Robot();
  Robot(const Robot&) = delete;
  Robot& operator=(const Robot&) = delete;

  const RobotDescription& description() const { return description_; }
  // The world the robot is in (a scan of it from the robot: afford::scan(robot) in scanner.hpp).
  const World& world() const { return world_; }
  // Robot frame (origin on the ground under the body centre, x forward, y left) in the world frame.
  Pose pose() const;
  // Velocity of the chassis (world frame).
  Twist velocity() const;
  // Holds both wheel systems at rim speeds (m/s); throws std::invalid_argument above the motor's limit.
  void set_wheel_speeds(double left, double right);
  // Drives the scanner hinge towards a pitch (rad, within the hinge limits; positive = nose up).
  void set_scanner_pitch(double pitch);
  // Current scanner hinge angle (rad).
  double scanner_pitch() const;
  // Laser origin (scanner hinge centre) and orientation in the world frame.
  Pose scanner_pose() const;
  // The scanner frame a scan sweeps from: the hinge centre, aligned with the robot (pitch 0).
  Pose scanner_frame() const;

  // Runs a whole behaviour open-loop inside the core (b.steps control steps), then stops the wheels.
  // Success is judged from the displacement alone against criterion(b). `shortcuts` may end the
  // simulation early or skip it (Outcome::shortcut says which); objects are awake afterwards.
  // With `record`, the outcome also holds every control step's robot and moved-object poses.
  Outcome perform(const Behaviour& b, const Shortcuts& shortcuts = {}, bool record = false);
  // One of the robot's collision solids as it is now: its part ("body", "wheel" or "scanner") and its
  // primitive, placed in the world frame (Shape::offset is the solid's world pose).
  struct Part {
    std::string part;
    Shape shape;
  };
  std::vector<Part> parts() const;
  // How many leading control steps of the behaviour's free-space sweep from here keep `clearance`
  // (m, plus one step's travel) from every object: b.steps when the whole sweep is clear; 0 when an
  // object moves or the robot is not at rest at its start (the free-space run does not apply).
  int clear_steps(const Behaviour& b, double clearance);
  // The first control step, from `from` on, at one of whose substeps a robot solid of the free-space
  // run from here would touch an object (b.steps when none does). Until then the robot's path in the
  // full simulation is the free-space run's, solver draw for solver draw (World::solve). The robot is
  // left as it was.
  int first_touching_step(const Behaviour& b, int from);
  // The success criterion of a behaviour for this robot, calibrated once from a free-space run in an
  // empty world with the same physics: each required displacement is success_fraction() of the
  // displacement achieved there.
  SuccessCriterion criterion(const Behaviour& b);
  // The free-space outcome the criterion was calibrated from (computed once per process for each
  // robot description, physics configuration and behaviour).
  Outcome free_space_outcome(const Behaviour& b);
  double success_fraction() const { return success_fraction_; }
  // Sets the fraction (0, 1] of the free-space displacement that counts as success.
  void set_success_fraction(double fraction);

  // --- for World ---
  // A body's home pose (position, quaternion w x y z): one per body, in the order they were built.
  struct BodyHome {
    double position[3];
    double quaternion[4];
  };
  // The robot's ODE bodies, joints and geoms (cpp/src/robot_ode.hpp).
  struct Ode;
  Ode& ode() const { return *ode_; }
  // Puts every body at the given start (bodies at rest, wheels stopped) and makes it home.
  void place(const RobotStart& start);
  // Restores every body to its home state bit for bit.
  void restore_home();
  // Everything that moves or drives the robot now (bodies, motors, scanner servo, touches, home):
  // what an edit that is refused puts back.
  struct Snapshot {
    std::vector<BodyDynamics> bodies;
    std::vector<int> enabled;
    std::vector<std::array<double, 2>> motors;  // each hinge's dParamVel and dParamFMax
    std::vector<BodyHome> home;
    double scanner_target = 0.0;
    bool recording = false;
    std::vector<int> touched;
    std::vector<Eigen::Vector3d> touched_from;
  };
  Snapshot snapshot() const;
  void restore(const Snapshot& s);
  // Called from collision handling when a robot geom touches object slot `slot`.
  void note_touch(int slot);
  // Called by World before every physics substep (the scanner hinge's position servo).
  void before_substep();

  // Free-space lateral displacement (m) below which a behaviour gets no lateral requirement.
  static constexpr double kMinLateralForCriterion = 0.05;

 private:
  void build();
  const Calibration& calibration(const Behaviour& b);
  // Drives the behaviour and measures the displacement, without judging success; with first_step
  // > 0 the robot is first put in the free-space run's state after that many steps (moved here).
  // `states`, when given, receives every body's state at the start and after each simulated step.
  // `criterion` is needed by Shortcuts::stop_when_unreachable.
  Outcome run(const Behaviour& b, const Shortcuts& shortcuts = {}, int first_step = 0,
              std::vector<std::vector<BodyState>>* states = nullptr, const SuccessCriterion* criterion = nullptr,
              bool trace = false);
  // The free-space outcome moved to start from the current pose.
  Outcome free_space_from_here(const Behaviour& b);
  // Whether the free-space run applies from here: the robot at rest where a start puts it, and every
  // object at rest.
  bool free_space_applies(const Behaviour& b);
  // clear_steps once the free-space run is known to apply: the swept footprint's test alone.
  int swept_clear_steps(const Behaviour& b, double clearance);
  // Maps a calibration-frame body state onto a start (robot frame in the world frame).
  BodyState from_calibration(const BodyState& s, const Pose& start) const;

  World& world_;
  RobotDescription description_;
  std::unique_ptr<Ode> ode_;
  std::vector<BodyHome> home_;
  std::vector<Pose> placed_local_;                         // each body's pose in the robot frame
  Eigen::Vector3d chassis_com_ = Eigen::Vector3d::Zero();  // robot frame
  Eigen::Vector3d scanner_com_ = Eigen::Vector3d::Zero();  // robot frame (hinge centre)
  double scanner_target_ = 0.0;                            // rad
  double success_fraction_ = 0.8;
  bool recording_ = false;
  std::vector<int> touched_slots_;             // object slots in first-touch order
  std::vector<Eigen::Vector3d> touched_from_;  // each one's centre of mass at its first touch (world, m)
  std::vector<int> step_touched_;              // object slots touched in the current control step
};

}  // namespace afford
