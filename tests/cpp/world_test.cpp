// The World: supervisor API, interpenetration refusal, contact wrenches, stability guard, ODE's
// error choke point, reset and determinism.
#include "afford/world.hpp"

#include <gtest/gtest.h>
#include <ode/ode.h>  // the ODE error test below calls ODE itself

#include <atomic>
#include <cmath>
#include <thread>

#include "afford/error.hpp"
#include "afford/footprint.hpp"
#include "afford/robot.hpp"
#include "afford/scanner.hpp"
#include "afford/world_xml.hpp"

using namespace afford;

namespace {

ObjectSpec box_at(const std::string& name, double x, double y, double side = 0.3, double density = 2400) {
  ObjectSpec o;
  o.name = name;
  o.shapes = {Shape{ShapeType::Box, {side, side, side}, {}}};
  o.pose.position = {x, y, side / 2};
  o.density = density;
  return o;
}

ObjectSpec sphere_at(const std::string& name, double x, double y, double r) {
  ObjectSpec o;
  o.name = name;
  o.shapes = {Shape{ShapeType::Sphere, {r, 0, 0}, {}}};
  o.pose.position = {x, y, r};
  o.density = 2400;
  return o;
}

}  // namespace

TEST(World, InsertListAndMassFromDensity) {
  World w;
  w.insert(box_at("a", 1, 0, 0.2, 1000));
  w.insert(sphere_at("b", 2, 0, 0.1));
  ASSERT_EQ(w.names(), (std::vector<std::string>{"a", "b"}));
  EXPECT_NEAR(w.mass("a"), 0.2 * 0.2 * 0.2 * 1000, 1e-12);
  EXPECT_NEAR(w.mass("b"), 4.0 / 3.0 * M_PI * 1e-3 * 2400, 1e-9);
  const auto all = w.objects();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[1].spec.shapes[0].type, ShapeType::Sphere);
  EXPECT_DOUBLE_EQ(all[1].spec.pose.position.x(), 2.0);
}

TEST(World, CompositeCentreOfMassAndPoseAreConsistent) {
  // Two equal boxes side by side along x: the centre of mass lies midway, the object frame stays put.
  ObjectSpec o;
  o.name = "dumbbell";
  o.shapes = {Shape{ShapeType::Box, {0.2, 0.2, 0.2}, Pose{{0.0, 0, 0}}},
              Shape{ShapeType::Box, {0.2, 0.2, 0.2}, Pose{{0.6, 0, 0}}}};
  o.pose.position = {1, 0, 0.1};
  o.mass = 10;
  World w;
  w.insert(o);
  const ObjectInfo info = w.info("dumbbell");
  EXPECT_NEAR(info.centre_of_mass.x(), 1.3, 1e-12);
  EXPECT_NEAR(info.spec.pose.position.x(), 1.0, 1e-12);
  EXPECT_NEAR(w.mass("dumbbell"), 10.0, 1e-12);
  w.step(5);  // resting on the ground, it stays where it is
  EXPECT_NEAR(w.pose("dumbbell").position.x(), 1.0, 1e-4);
}

TEST(World, RefusesInterpenetrationNamingBoth) {
  World w;
  w.insert(box_at("first", 1, 0));
  try {
    w.insert(box_at("second", 1.1, 0));
    FAIL() << "overlapping insert was accepted";
  } catch (const InterpenetrationError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'second'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'first'"), std::string::npos) << msg;
  }
  EXPECT_FALSE(w.contains("second"));
  // Sinking into the ground is refused too; resting on it is not.
  ObjectSpec low = box_at("low", 3, 0);
  low.pose.position.z() = 0.1;
  EXPECT_THROW(w.insert(low), InterpenetrationError);
  w.insert(box_at("ok", 3, 0));
  // A move into another object is refused and leaves the object where it was.
  Pose into;
  into.position = {1.05, 0, 0.15};
  EXPECT_THROW(w.set_pose("ok", into), InterpenetrationError);
  EXPECT_DOUBLE_EQ(w.pose("ok").position.x(), 3.0);
}

TEST(World, RefusesRobotOverlap) {
  WorldSpec spec;
  spec.robot = RobotStart{};
  spec.objects = {box_at("in-the-way", 0.1, 0)};
  EXPECT_THROW(World{spec}, InterpenetrationError);
}

TEST(World, SupervisorEditsOnTheFly) {
  World w;
  w.insert(box_at("b", 1, 0, 0.2, 1000));
  w.set_dimensions("b", {0.4, 0.2, 0.2});
  EXPECT_NEAR(w.mass("b"), 0.4 * 0.2 * 0.2 * 1000, 1e-12);  // density kept, mass follows
  w.set_mass("b", 3.0);
  EXPECT_NEAR(w.mass("b"), 3.0, 1e-12);
  w.set_dimensions("b", {0.2, 0.2, 0.2});
  EXPECT_NEAR(w.mass("b"), 3.0, 1e-12);  // mass kept when it was given
  w.set_density("b", 500);
  EXPECT_NEAR(w.mass("b"), 0.2 * 0.2 * 0.2 * 500, 1e-12);
  EXPECT_THROW(w.set_dimensions("b", {0.2, -1, 0.2}), std::invalid_argument);
  EXPECT_THROW(w.set_mass("b", std::nan("")), std::invalid_argument);
  w.remove("b");
  EXPECT_FALSE(w.contains("b"));
  EXPECT_THROW(w.remove("b"), std::out_of_range);
}

TEST(World, VelocityDrivesASphereAndFixedObjectsRefuse) {
  WorldSpec spec;
  spec.physics.gravity = {0, 0, 0};
  World w(spec);
  ObjectSpec s = sphere_at("s", 0, 0, 0.1);
  s.pose.position.z() = 1.0;  // floating, no gravity, no contacts
  w.insert(s);
  w.set_velocity("s", Twist{{0.5, 0, 0}, {0, 0, 0}});
  w.step(10);  // 0.8 s at 0.5 m/s
  EXPECT_NEAR(w.pose("s").position.x(), 0.4, 1e-9);
  ObjectSpec f = box_at("f", 3, 0);
  f.fixed = true;
  w.insert(f);
  EXPECT_THROW(w.set_velocity("f", Twist{}), std::invalid_argument);
}

TEST(World, ContactForceOfARestingBoxIsItsWeight) {
  World w;
  w.insert(box_at("b", 1, 0, 0.3, 1000));
  w.step(10);
  const Wrench f = w.contact_wrench("b");
  EXPECT_NEAR(f.force.z(), 27.0 * 9.81, 27.0 * 9.81 * 0.01);
  EXPECT_NEAR(f.force.x(), 0.0, 0.5);
  EXPECT_NEAR(f.torque.norm(), 0.0, 0.5);
}

TEST(World, ExplodingStateRaisesAndResetRecovers) {
  WorldSpec spec;
  spec.physics.max_linear_speed = 5.0;  // m/s: a sphere set falling at 2.5 m/s (half of it) passes it in 4 steps
  World w(spec);
  ObjectSpec s = sphere_at("s", 1, 0, 0.1);
  s.pose.position.z() = 2.0;
  w.insert(s);
  w.set_velocity("s", Twist{{0, 0, -2.5}, {0, 0, 0}});
  try {
    w.step(5);
    FAIL() << "an exploding state was not caught";
  } catch (const SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("'s'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(w.step(1), SimulationError);  // refuses until reset
  w.set_velocity("s", Twist{});
  w.reset();
  w.step(2);
  EXPECT_NEAR(w.pose("s").position.x(), 1.0, 1e-6);
}

TEST(World, AbsurdEditsAreRefusedAndLeaveTheWorldAsItWas) {
  // Issue 17's fourth reproduction: a failed edit kept a radius of 1e-300 and a mass of 0, and
  // reset() restored a velocity of 1e9 m/s or a mass of 1e300 kg that exploded again.
  World w;
  w.insert(sphere_at("ball", 1, 0, 0.1));
  const WorldSpec before = w.spec();
  const double mass = w.mass("ball");
  EXPECT_THROW(w.set_dimensions("ball", {1e-300, 0, 0}), std::invalid_argument);
  EXPECT_THROW(w.set_dimensions("ball", {2e3, 0, 0}), std::invalid_argument);
  EXPECT_THROW(w.set_mass("ball", 1e300), std::invalid_argument);
  EXPECT_THROW(w.set_density("ball", 1e308), std::invalid_argument);
  EXPECT_THROW(w.set_velocity("ball", Twist{{1e9, 0, 0}, {0, 0, 0}}), std::invalid_argument);
  EXPECT_THROW(w.set_velocity("ball", Twist{{0, 0, 0}, {0, 0, 1e4}}), std::invalid_argument);
  // At the instability limit itself (300 rad/s): the next step would cross it by rounding.
  EXPECT_THROW(w.set_velocity("ball", Twist{{0, 0, 0}, {0, 0, 300}}), std::invalid_argument);
  Pose far;
  far.position = {1e9, 0, 0.1};
  EXPECT_THROW(w.set_pose("ball", far), std::invalid_argument);
  EXPECT_TRUE(w.spec() == before);
  EXPECT_EQ(w.mass("ball"), mass);
  EXPECT_EQ(w.velocity("ball").linear.norm(), 0.0);
  // An overlap refused after the body was rebuilt with the new radius: rebuilt as it was, whole.
  w.insert(sphere_at("other", 1.5, 0, 0.1));
  EXPECT_THROW(w.set_dimensions("ball", {0.45, 0, 0}), InterpenetrationError);
  EXPECT_EQ(w.info("ball").spec.shapes[0].dims.x(), 0.1);
  EXPECT_EQ(w.mass("ball"), mass);
  w.step(3);
  w.reset();
  EXPECT_TRUE(w.pose("ball") == before.objects[0].pose);
}

TEST(World, PhysicalBoundsAreRefusedNamingTheValue) {
  auto message = [](const ObjectSpec& o) {
    try {
      o.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  ObjectSpec o = sphere_at("s", 0, 0, 0.1);
  o.density = 1e308;
  EXPECT_NE(message(o).find("density must be in [0.1, 1e5] kg/m^3"), std::string::npos) << message(o);
  o.density = 0;
  o.mass = 1e-9;
  EXPECT_NE(message(o).find("mass must be in [0.001, 1e6] kg"), std::string::npos) << message(o);
  o = sphere_at("s", 0, 0, 0.0005);
  EXPECT_NE(message(o).find("from 1 mm to 1 km"), std::string::npos) << message(o);
  o = sphere_at("s", 0, 0, 0.1);
  o.shapes.assign(65, o.shapes[0]);
  EXPECT_NE(message(o).find("65 shapes, over the limit of 64"), std::string::npos) << message(o);
  WorldSpec spec;
  spec.physics.gravity = {0, 0, -1e300};
  EXPECT_THROW(World{spec}, std::invalid_argument);
}

TEST(World, OdeErrorsBecomeExceptionsNotAborts) {
  ensure_ode_ready();
  dWorldID ode = dWorldCreate();
  dBodyID b = dBodyCreate(ode);
  dJointID j = dJointCreateHinge(ode, nullptr);
  EXPECT_THROW(dJointAttach(j, b, b), SimulationError);  // ODE's "can't have body1==body2"
  dWorldDestroy(ode);
}

TEST(World, ResetAndRebuildAreBitIdentical) {
  WorldSpec spec;
  spec.robot = RobotStart{};
  spec.objects = {sphere_at("s", 0.6, 0.05, 0.15), box_at("b", 1.2, -0.5)};
  auto run = [](World& w) {
    std::vector<double> state;
    for (const Behaviour& b : table_5_1()) {
      const Outcome o = w.robot().perform(b);
      state.insert(state.end(), {o.longitudinal, o.lateral, o.heading_change});
      for (const auto& n : w.names())
        for (int i = 0; i < 3; ++i) state.push_back(w.pose(n).position[i]);
      w.reset();
    }
    return state;
  };
  World a(spec), b(spec);
  const auto first = run(a);
  EXPECT_EQ(first, run(a));  // after resets
  EXPECT_EQ(first, run(b));  // a fresh world from the same spec
}

TEST(World, ARestoredStateStepsOnExactlyAsTheOneItWasTakenFrom) {
  WorldSpec spec;
  spec.robot = RobotStart{};
  spec.objects = {sphere_at("ball", 0.6, 0.05, 0.12), box_at("crate", 1.4, -0.3)};
  World w(spec);
  w.robot().perform(behaviour_named("move-forward"));  // the ball rolling, the robot not at rest
  const WorldState state = w.state();
  const Outcome tried = w.robot().perform(behaviour_named("turn-right"));
  const Pose ball = w.pose("ball");
  w.restore_state(state);
  EXPECT_EQ(w.time(), state.time());
  const Outcome again = w.robot().perform(behaviour_named("turn-right"));
  ASSERT_EQ(tried.path.size(), again.path.size());
  for (size_t k = 0; k < tried.path.size(); ++k) EXPECT_EQ(tried.path[k], again.path[k]) << "step " << k;
  EXPECT_EQ(w.pose("ball").position, ball.position);
  EXPECT_THROW(w.restore_state(WorldState{}), std::invalid_argument);
  w.remove("crate");
  EXPECT_THROW(w.restore_state(state), std::invalid_argument);
}

TEST(World, PhysicsConfigValidation) {
  WorldSpec spec;
  spec.physics.substeps = 0;
  EXPECT_THROW(World{spec}, std::invalid_argument);
  spec.physics = PhysicsConfig{};
  spec.physics.control_step = std::nan("");
  EXPECT_THROW(World{spec}, std::invalid_argument);
}

TEST(World, SecondThreadIsRefusedWhileOneSteps) {
  WorldSpec spec;
  spec.robot = RobotStart{};
  World w(spec);
  w.robot().criterion(behaviour_named("move-forward"));  // calibrate outside the race
  std::atomic<bool> done{false};
  std::atomic<int> refused{0};
  std::thread performer([&] {
    for (int i = 0; i < 5; ++i) {
      try {
        w.robot().perform(behaviour_named("move-forward"));
      } catch (const std::logic_error&) {
        ++refused;
      }
    }
    done = true;
  });
  while (!done) {
    try {
      w.step(1);
    } catch (const std::logic_error& e) {
      EXPECT_NE(std::string(e.what()).find("in use by another thread"), std::string::npos);
      ++refused;
    }
  }
  performer.join();
  EXPECT_GT(refused.load(), 0);
  // Nested entries of one thread are fine: perform() steps the world it already holds.
  EXPECT_NO_THROW(w.robot().perform(behaviour_named("move-forward")));
}

TEST(World, ScansAndQueriesAreRefusedWhileAnotherThreadPerforms) {
  // Issue 17's sixth reproduction: scan() raced with perform() ("Bad argument(s) in dGeomIsSpace").
  WorldSpec spec;
  spec.robot = RobotStart{};
  World w(spec);
  w.insert(sphere_at("ball", 0.6, 0, 0.1));
  w.robot().criterion(behaviour_named("move-forward"));
  ScannerConfig small;
  small.rows = small.cols = 60;
  std::atomic<bool> done{false};
  std::atomic<int> refused{0}, scanned{0};
  std::atomic<int> performed{0};
  std::thread performer([&] {
    while (performed < 3) {
      try {
        w.robot().perform(behaviour_named("move-forward"));
        ++performed;
      } catch (const std::logic_error&) {  // the main thread held the world: try again
      }
    }
    done = true;
  });
  while (!done) {
    try {
      const RangeImage img = scan(w.robot(), small);
      ++scanned;
      EXPECT_EQ(img.ranges.size(), 3600u);
    } catch (const std::logic_error& e) {
      EXPECT_NE(std::string(e.what()).find("in use by another thread"), std::string::npos);
      ++refused;
    }
    for (auto query : {0, 1, 2, 3}) {
      try {
        if (query == 0) (void)w.objects();
        if (query == 1) (void)w.pose("ball");
        if (query == 2) (void)w.contact_wrench("ball");
        if (query == 3) (void)w.robot().pose();
      } catch (const std::logic_error&) {
        ++refused;
      }
    }
  }
  performer.join();
  EXPECT_GT(refused.load(), 0);
  EXPECT_EQ(scan(w.robot(), small).ranges.size(), 3600u);  // free again once the behaviour ended
}

TEST(Shapes, OneQuaternionCheckForEveryEntryPoint) {
  // Norm within PhysicalBounds::quaternion_tolerance of 1: accepted; beyond, or not finite: refused,
  // by the check itself, a shape's offset and an object's pose alike.
  EXPECT_TRUE(afford::is_unit_quaternion(1 + 5e-7, 0, 0, 0));
  EXPECT_FALSE(afford::is_unit_quaternion(1 + 2e-6, 0, 0, 0));
  EXPECT_FALSE(afford::is_unit_quaternion(std::nan(""), 0, 0, 0));
  EXPECT_FALSE(afford::is_unit_quaternion(INFINITY, 0, 0, 0));
  afford::Shape s{afford::ShapeType::Box, {0.2, 0.2, 0.2}, {}};
  s.offset.orientation = Eigen::Quaterniond(1 + 2e-6, 0, 0, 0);
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s.offset.orientation = Eigen::Quaterniond(1 + 5e-7, 0, 0, 0);
  EXPECT_NO_THROW(s.validate());
}

TEST(Footprint, TheRobotsRectangleAndItsCorners) {
  const afford::RobotDescription kurt = afford::RobotDescription::kurt3d();
  const Eigen::Vector3d extent = kurt.extent();
  EXPECT_EQ(kurt.footprint(), extent.head<2>());
  const afford::SweptFootprint f = afford::SweptFootprint::of(kurt, {{1.0, 2.0, M_PI / 2}}, 0.1);
  EXPECT_EQ(f.length(), extent.x());
  EXPECT_EQ(f.width(), extent.y());
  // Turned a quarter: the front left corner lies forward along +y and to the left along -x.
  const auto c = f.corners(0);
  EXPECT_NEAR(c[0].x(), 1.0 - (extent.y() / 2 + 0.1), 1e-12);
  EXPECT_NEAR(c[0].y(), 2.0 + (extent.x() / 2 + 0.1), 1e-12);
  EXPECT_NEAR(c[2].x(), 1.0 + (extent.y() / 2 + 0.1), 1e-12);
  EXPECT_NEAR(c[2].y(), 2.0 - (extent.x() / 2 + 0.1), 1e-12);
  EXPECT_THROW(f.corners(1), std::out_of_range);
}
