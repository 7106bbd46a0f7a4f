// Kurt3D as built from its description: mass, size, motors, scanner hinge, free-space motion.
#include "afford/robot.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "afford/world.hpp"
#include "ode_bodies.hpp"  // the core's own view of the robot's bodies (cpp/src)
#include "robot_ode.hpp"

using namespace afford;

namespace {
WorldSpec with_robot() {
  WorldSpec s;
  s.robot = RobotStart{};
  return s;
}
}  // namespace

TEST(Robot, Kurt3dMatchesSection31) {
  const RobotDescription d = RobotDescription::kurt3d();
  EXPECT_NEAR(d.total_mass(), 22.6, 1e-12);
  const Eigen::Vector3d e = d.extent();
  EXPECT_NEAR(e.x(), 0.45, 1e-12);
  EXPECT_NEAR(e.y(), 0.33, 1e-12);
  EXPECT_NEAR(e.z(), 0.47, 1e-12);
  EXPECT_NEAR(2 * d.wheel_radius, 0.11, 1e-12);
  EXPECT_EQ(d.wheel_x.size() * 2, 6u);
}

TEST(Robot, MotorTorqueNeverExceedsPower) {
  const RobotDescription d = RobotDescription::kurt3d();
  for (double v = 0.01; v <= d.max_wheel_speed; v += 0.01) {
    const double omega = v / d.wheel_radius;
    EXPECT_LE(d.side_torque_at(v) * omega, d.motor_power + 1e-9);
    EXPECT_LE(d.side_torque_at(v), d.max_side_torque);
  }
  EXPECT_DOUBLE_EQ(d.side_torque_at(0.0), d.max_side_torque);
}

TEST(Robot, DescriptionValidationNamesTheField) {
  RobotDescription d = RobotDescription::kurt3d();
  d.base.corner_radius = 0.5;
  try {
    d.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("corner_radius"), std::string::npos) << e.what();
  }
  d = RobotDescription::kurt3d();
  d.wheel_track = 0.2;  // wheels inside the base
  EXPECT_THROW(d.validate(), std::invalid_argument);
}

TEST(Robot, ScaledKeepsDensityAndShape) {
  const RobotDescription d = RobotDescription::kurt3d();
  const RobotDescription s = d.scaled(1, 1.4, 1);
  EXPECT_NEAR(s.total_mass(), 1.4 * d.total_mass(), 1e-9);
  EXPECT_NEAR(s.extent().y(), 1.4 * d.extent().y(), 1e-12);
  EXPECT_NO_THROW(s.validate());
  World w(with_robot(), s);
  EXPECT_NEAR(w.robot().free_space_outcome(behaviour_named("move-forward")).longitudinal, 0.8, 0.03);
}

TEST(Robot, RestsOnItsWheels) {
  World w(with_robot());
  w.step(20);
  const Pose p = w.robot().pose();
  EXPECT_NEAR(p.position.z(), 0.0, 2e-3);  // wheels on the ground, soft contact sinks < 2 mm
  EXPECT_NEAR(p.position.head<2>().norm(), 0.0, 5e-3);
}

TEST(Robot, AStateReadAndSetBackStepsExactlyAsBefore) {
  // Mid-turn, every body's state is read and the world stepped on; set back (with the solver's
  // substep number), the same steps give the same bits. ODE's dBodySetQuaternion alone would
  // re-normalise the quaternions and move some of their last bits.
  World w(with_robot());
  Robot& r = w.robot();
  r.set_wheel_speeds(0.1, 0.3);
  w.step(7);
  std::vector<BodyDynamics> then;
  for (dBodyID b : r.ode().bodies) then.push_back(body_dynamics(b));
  const std::uint64_t substep = w.solver_step();
  auto run_on = [&] {
    w.step(12);
    std::vector<BodyDynamics> now;
    for (dBodyID b : r.ode().bodies) now.push_back(body_dynamics(b));
    return now;
  };
  const std::vector<BodyDynamics> first = run_on();
  for (size_t i = 0; i < then.size(); ++i) set_body_dynamics(r.ode().bodies[i], then[i]);
  w.set_solver_step(substep);
  const std::vector<BodyDynamics> second = run_on();
  for (size_t i = 0; i < first.size(); ++i)
    for (size_t k = 0; k < first[i].size(); ++k) EXPECT_EQ(first[i][k], second[i][k]) << "body " << i << " value " << k;
}

TEST(Robot, FreeSpaceMotionFollowsTheWheelSpeeds) {
  World w(with_robot());
  Robot& r = w.robot();
  // Move-forward: 0.25 m/s for 3.2 s is 0.8 m; the motors reach speed within a few centimetres.
  const Outcome fwd = r.free_space_outcome(behaviour_named("move-forward"));
  EXPECT_NEAR(fwd.longitudinal, 0.8, 0.03);
  EXPECT_NEAR(fwd.lateral, 0.0, 0.02);
  EXPECT_NEAR(fwd.heading_change, 0.0, 0.02);
  // Turns go the way their wheel speeds say, mirror-symmetrically, and never further than an ideal
  // differential drive of the same track would turn.
  const auto& t = table_5_1();
  for (int i = 0; i < 3; ++i) {
    const Outcome l = r.free_space_outcome(t[i]);
    const Outcome rr = r.free_space_outcome(t[6 - i]);
    EXPECT_GT(l.lateral, 0.05) << t[i].name;
    EXPECT_GT(l.heading_change, 0.2) << t[i].name;
    EXPECT_NEAR(l.lateral, -rr.lateral, 0.03) << t[i].name;
    EXPECT_NEAR(l.heading_change, -rr.heading_change, 0.06) << t[i].name;
    const double ideal = (t[i].v_right - t[i].v_left) / r.description().wheel_track * t[i].steps * 0.08;
    EXPECT_LT(l.heading_change, ideal) << t[i].name;
    EXPECT_GT(l.heading_change, 0.75 * ideal) << t[i].name;  // skid costs under a quarter of the turn
  }
}

TEST(Robot, CriterionIsTheFractionOfFreeSpace) {
  World w(with_robot());
  Robot& r = w.robot();
  const Behaviour& b = behaviour_named("turn-left");
  const Outcome free = r.free_space_outcome(b);
  const SuccessCriterion c = r.criterion(b);
  EXPECT_DOUBLE_EQ(c.min_longitudinal, 0.8 * free.longitudinal);
  EXPECT_DOUBLE_EQ(c.min_lateral, 0.8 * free.lateral);
  EXPECT_DOUBLE_EQ(r.criterion(behaviour_named("move-forward")).min_lateral, 0.0);
  EXPECT_TRUE(r.perform(b).success);  // free space affords every behaviour
}

TEST(Robot, WheelSpeedLimit) {
  World w(with_robot());
  EXPECT_THROW(w.robot().set_wheel_speeds(1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(w.robot().set_wheel_speeds(std::nan(""), 0.0), std::invalid_argument);
}

TEST(Robot, ScannerHingeServoAndLimits) {
  World w(with_robot());
  Robot& r = w.robot();
  r.set_scanner_pitch(0.5);
  w.step(10);
  EXPECT_NEAR(r.scanner_pitch(), 0.5, 0.01);
  // Positive pitch lifts the scanner's nose: its x axis points up.
  const Eigen::Vector3d nose = r.scanner_pose().orientation * Eigen::Vector3d::UnitX();
  EXPECT_GT(nose.z(), 0.4);
  EXPECT_THROW(r.set_scanner_pitch(2.0), std::invalid_argument);
  w.reset();
  EXPECT_NEAR(r.scanner_pitch(), 0.0, 1e-12);
}

TEST(Robot, PushesASphereAndIsStoppedByABox) {
  auto outcome = [](ShapeType type) {
    WorldSpec s = with_robot();
    ObjectSpec o;
    o.name = "obj";
    o.density = 2400;
    o.shapes = {Shape{type, type == ShapeType::Box ? Eigen::Vector3d(0.3, 0.3, 0.3) : Eigen::Vector3d(0.15, 0, 0), {}}};
    o.pose.position = {0.625, 0, 0.15};
    s.objects = {o};
    World w(s);
    return w.robot().perform(behaviour_named("move-forward"));
  };
  const Outcome sphere = outcome(ShapeType::Sphere), box = outcome(ShapeType::Box);
  EXPECT_TRUE(sphere.success);
  EXPECT_EQ(sphere.touched, std::vector<std::string>{"obj"});
  EXPECT_FALSE(box.success);
  EXPECT_LT(box.longitudinal, 0.35);  // stopped at the box: 0.625 - 0.15 - 0.225 = 0.25 m of free travel
  EXPECT_GT(box.longitudinal, 0.2);
  // The pushed sphere yielded (rolled on ahead of the robot); the 65 kg box stayed put.
  ASSERT_EQ(sphere.touched_moved.size(), 1u);
  EXPECT_GT(sphere.touched_moved[0], 0.3);
  EXPECT_FALSE(sphere.blocking_contact);
  ASSERT_EQ(box.touched_moved.size(), 1u);
  EXPECT_LT(box.touched_moved[0], kStayedPut);
  EXPECT_TRUE(box.blocking_contact);
}
