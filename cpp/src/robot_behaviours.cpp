// Running a behaviour open loop (Robot::run, perform), the free-space calibration that the
// shortcuts replay, and the success criterion that judges an outcome.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <stdexcept>
#include <type_traits>

#include "afford/error.hpp"
#include "afford/footprint.hpp"
#include "afford/robot.hpp"
#include "afford/world.hpp"
#include "ode_bodies.hpp"
#include "robot_ode.hpp"
#include "world_ode.hpp"

namespace afford {

namespace {
Robot::BodyState state_of(dBodyID body) {
  const dReal *p = dBodyGetPosition(body), *q = dBodyGetQuaternion(body);
  const dReal *v = dBodyGetLinearVel(body), *w = dBodyGetAngularVel(body);
  return {{p[0], p[1], p[2]}, {v[0], v[1], v[2]}, {w[0], w[1], w[2]}, Eigen::Quaterniond(q[0], q[1], q[2], q[3])};
}
// A path pose (x, y, yaw) carried along with the robot from path pose `from` to path pose `to`.
Eigen::Vector3d carried_pose(const Eigen::Vector3d& q, const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const double dyaw = to.z() - from.z(), c = std::cos(dyaw), s = std::sin(dyaw);
  const double x = q.x() - from.x(), y = q.y() - from.y();
  return {to.x() + c * x - s * y, to.y() + s * x + c * y, std::remainder(q.z() + dyaw, 2 * M_PI)};
}

void set_state(dBodyID body, const Robot::BodyState& s) {
  dBodySetPosition(body, s.position.x(), s.position.y(), s.position.z());
  const dQuaternion q = {s.orientation.w(), s.orientation.x(), s.orientation.y(), s.orientation.z()};
  set_body_quaternion(body, q);
  dBodySetLinearVel(body, s.linear.x(), s.linear.y(), s.linear.z());
  dBodySetAngularVel(body, s.angular.x(), s.angular.y(), s.angular.z());
}
}  // namespace

Robot::BodyState Robot::from_calibration(const BodyState& s, const Pose& start) const {
  // From the calibration's own start (the origin, facing +x) the state is the calibration's bit for
  // bit, so that a fast-forward there continues exactly as the full simulation would.
  if (start.position.x() == 0 && start.position.y() == 0 && start.yaw() == 0) return s;
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(start.yaw(), Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d shift(start.position.x(), start.position.y(), 0.0);  // both starts on the ground
  return {shift + turn * s.position, turn * s.linear, turn * s.angular, (turn * s.orientation).normalized()};
}

Outcome Robot::run(const Behaviour& b, const Shortcuts& shortcuts, int first_step,
                   std::vector<std::vector<BodyState>>* states, const SuccessCriterion* criterion, bool trace) {
  if (b.steps < 0) throw std::invalid_argument("behaviour '" + b.name + "': steps must be >= 0");
  const Pose start = pose();
  const double yaw0 = start.yaw();
  Outcome o;
  o.path.reserve(b.steps + 1);
  o.path.emplace_back(start.position.x(), start.position.y(), yaw0);
  auto record = [&] {
    if (!states) return;
    states->emplace_back();
    for (dBodyID body : ode_->bodies) states->back().push_back(state_of(body));
  };
  record();
  // With `trace`: every portable object's name, and its pose at each recorded instant.
  std::vector<std::string> names;
  if (trace)
    for (const ObjectInfo& obj : world_.objects())
      if (!obj.spec.fixed) names.push_back(obj.spec.name);
  std::vector<std::vector<Pose>> poses(names.size());
  auto record_poses = [&](const Pose& robot) {
    if (!trace) return;
    o.robot_poses.push_back(robot);
    for (size_t i = 0; i < names.size(); ++i) poses[i].push_back(world_.pose(names[i]));
  };
  record_poses(start);
  if (first_step > 0) {
    // Fast-forward: the free-space run's path and body states after first_step steps, moved here.
    const Outcome free = free_space_from_here(b);
    o.path.assign(free.path.begin(), free.path.begin() + first_step + 1);
    for (int k = 1; k <= first_step; ++k)
      record_poses(Pose::from_rpy({o.path[k].x(), o.path[k].y(), start.position.z()}, 0, 0, o.path[k].z()));
    const std::vector<BodyState>& then = calibration(b).states[first_step];
    for (size_t i = 0; i < ode_->bodies.size(); ++i) {
      set_state(ode_->bodies[i], from_calibration(then[i], start));
    }
  }
  set_wheel_speeds(b.v_left, b.v_right);
  touched_slots_.clear();
  touched_from_.clear();
  step_touched_.clear();
  recording_ = true;
  // The most the robot can travel in one control step: its free-space top speed, with a margin.
  double reach_per_step = 0;
  const bool judge_reach = shortcuts.stop_when_unreachable && criterion != nullptr;
  if (judge_reach) {
    const std::vector<Eigen::Vector3d>& free_path = calibration(b).outcome.path;
    for (size_t k = 1; k < free_path.size(); ++k)
      reach_per_step = std::max(
          reach_per_step, std::hypot(free_path[k].x() - free_path[k - 1].x(), free_path[k].y() - free_path[k - 1].y()));
    reach_per_step *= shortcuts.reach_margin;
  }
  // The behaviour's substeps are numbered from its start, fast-forwarded ones included, so the solver
  // draws what the free-space run and the full simulation draw at the same substep.
  world_.set_solver_step(static_cast<std::uint64_t>(first_step) * world_.physics().substeps);
  if (shortcuts.sleep_objects) world_.sleep_objects_at_rest();
  try {
    for (int k = first_step; k < b.steps; ++k) {
      step_touched_.clear();
      world_.step(1);
      ++o.simulated_steps;
      record();
      const Pose p = pose();
      o.path.emplace_back(p.position.x(), p.position.y(), p.yaw());
      record_poses(p);
      // Stalled against an object: the pose over the last stall_steps steps has not changed.
      const int w = shortcuts.stall_steps;
      if (shortcuts.stop_when_stalled && !touched_slots_.empty() && w > 0 && k + 1 >= w && k + 1 < b.steps) {
        const Eigen::Vector3d& now = o.path.back();
        const Eigen::Vector3d& then = o.path[o.path.size() - 1 - w];
        if (std::hypot(now.x() - then.x(), now.y() - then.y()) < shortcuts.stall_distance &&
            std::abs(std::remainder(now.z() - then.z(), 2 * M_PI)) < shortcuts.stall_angle) {
          o.shortcut = "stalled";
          break;
        }
      }
      // Too far behind to meet the criterion in the steps left, even at top speed.
      if (judge_reach && k + 1 < b.steps) {
        const double left = (b.steps - k - 1) * reach_per_step;
        const Eigen::Vector3d& now = o.path.back();
        const double dx = now.x() - start.position.x(), dy = now.y() - start.position.y();
        const double lon = std::cos(yaw0) * dx + std::sin(yaw0) * dy, lat = -std::sin(yaw0) * dx + std::cos(yaw0) * dy;
        const bool lon_out = lon + left < criterion->min_longitudinal;
        const bool lat_out = criterion->min_lateral != 0 &&
                             std::copysign(1.0, criterion->min_lateral) * lat + left < std::abs(criterion->min_lateral);
        if (lon_out || lat_out) {
          o.shortcut = "unreachable";
          break;
        }
      }
    }
  } catch (...) {
    recording_ = false;
    world_.wake_objects();
    throw;
  }
  recording_ = false;
  world_.wake_objects();
  set_wheel_speeds(0, 0);
  const Pose end = pose();
  o.behaviour = b.name;
  const Eigen::Vector3d d = end.position - start.position;
  o.longitudinal = std::cos(yaw0) * d.x() + std::sin(yaw0) * d.y();
  o.lateral = -std::sin(yaw0) * d.x() + std::cos(yaw0) * d.y();
  o.heading_change = std::remainder(end.yaw() - yaw0, 2 * M_PI);
  o.final_pose = end;
  for (size_t i = 0; i < touched_slots_.size(); ++i) {
    o.touched.push_back(world_.slot_name(touched_slots_[i]));
    o.touched_moved.push_back((world_.slot_position(touched_slots_[i]) - touched_from_[i]).norm());
    o.blocking_contact = o.blocking_contact || o.touched_moved.back() < kStayedPut;
    if (std::find(step_touched_.begin(), step_touched_.end(), touched_slots_[i]) != step_touched_.end())
      o.touching_at_end.push_back(o.touched.back());
  }
  // Only the objects that moved: more than 1 mm or 10 mrad from their first recorded pose (objects at
  // rest settle on the ground by less).
  for (size_t i = 0; i < names.size(); ++i) {
    const Pose& first = poses[i].front();
    const bool moved = std::any_of(poses[i].begin(), poses[i].end(), [&](const Pose& q) {
      return (q.position - first.position).norm() > 1e-3 || q.orientation.angularDistance(first.orientation) > 1e-2;
    });
    if (moved) o.object_poses.emplace_back(names[i], std::move(poses[i]));
  }
  o.duration = b.steps * world_.physics().control_step;
  return o;
}

namespace {
// Everything a free-space run depends on, as exact text: the robot, the physics and the behaviour.
std::string calibration_key(const RobotDescription& d, const PhysicsConfig& p, const Behaviour& b) {
  std::string k;
  auto add = [&k](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%a,", v);
    k += buf;
  };
  // Every field of the robot but its name (no physics), whatever its type.
  auto value = [&add](const auto& v) {
    using T = std::decay_t<decltype(v)>;
    if constexpr (std::is_same_v<T, double>) {
      add(v);
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      add(static_cast<double>(v.size()));
      for (double x : v) add(x);
    } else if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
      for (int i = 0; i < 3; ++i) add(v[i]);
    } else if constexpr (std::is_same_v<T, RoundedPrism>) {
      RoundedPrism::for_each_field([&](const char*, auto member) { add(v.*member); });
    } else {
      static_assert(std::is_same_v<T, std::string>, "a RobotDescription field of a type the key does not read");
    }
  };
  RobotDescription::for_each_field([&](const char*, auto member) { value(d.*member); });
  for (int i = 0; i < 3; ++i) add(p.gravity[i]);
  for (double v : {p.control_step, p.erp, p.cfm, p.contact_erp, p.contact_cfm, p.ground_friction,
                   p.penetration_tolerance, p.max_linear_speed, p.max_angular_speed})
    add(v);
  for (double v : {double(p.substeps), double(p.solver_iterations), double(p.max_contacts), double(p.seed), b.v_left,
                   b.v_right, double(b.steps)})
    add(v);
  return k;
}

// Free-space runs are deterministic, so one per (robot, physics, behaviour) serves the whole process.
// Entries are never erased, so references to them stay valid.
std::mutex g_calibration_mutex;
std::map<std::string, Robot::Calibration> g_calibrations;
}  // namespace

const Robot::Calibration& Robot::calibration(const Behaviour& b) {
  const std::string key = calibration_key(description_, world_.physics(), b);
  {
    std::lock_guard<std::mutex> lock(g_calibration_mutex);
    auto it = g_calibrations.find(key);
    if (it != g_calibrations.end()) return it->second;
  }
  WorldSpec empty;
  empty.physics = world_.physics();
  empty.robot = RobotStart{};
  World free(empty, description_);
  Calibration c;
  const std::vector<dBodyID>& bodies = free.robot().ode_->bodies;
  free.set_substep_observer([&] {
    c.substates.emplace_back();
    for (dBodyID body : bodies) c.substates.back().push_back(state_of(body));
  });
  c.outcome = free.robot().run(b, {}, 0, &c.states);
  free.set_substep_observer({});
  c.outcome.success = true;  // free space meets the criterion it defines (success_fraction <= 1)
  std::lock_guard<std::mutex> lock(g_calibration_mutex);
  return g_calibrations.emplace(key, std::move(c)).first->second;
}

Outcome Robot::free_space_outcome(const Behaviour& b) {
  Outcome o = calibration(b).outcome;
  o.behaviour = b.name;
  return o;
}

Outcome Robot::free_space_from_here(const Behaviour& b) {
  Outcome free = free_space_outcome(b);
  // The calibration ran from the origin facing +x: carry its path and end onto this start.
  const Pose start = pose();
  const Eigen::Vector3d first = free.path.front(), here(start.position.x(), start.position.y(), start.yaw());
  for (Eigen::Vector3d& q : free.path) q = carried_pose(q, first, here);
  const Eigen::Vector3d end = free.path.back();
  free.final_pose = Pose::from_rpy({end.x(), end.y(), start.position.z()}, 0, 0, end.z());
  free.touched.clear();
  free.touched_moved.clear();
  free.touching_at_end.clear();
  free.blocking_contact = false;
  free.simulated_steps = 0;
  free.shortcut = "clear";
  return free;
}

bool Robot::free_space_applies(const Behaviour& b) {
  // The free-space run applies only from rest at the start it was calibrated from.
  const std::vector<BodyState>& initial = calibration(b).states.front();
  const Pose here = pose();
  for (size_t i = 0; i < ode_->bodies.size(); ++i) {
    const BodyState expected = from_calibration(initial[i], here), now = state_of(ode_->bodies[i]);
    if ((expected.position - now.position).norm() > 1e-9 || now.linear.norm() > 1e-9 || now.angular.norm() > 1e-9 ||
        expected.orientation.angularDistance(now.orientation) > 1e-9)
      return false;
  }
  for (const ObjectInfo& obj : world_.objects())
    if (obj.velocity.linear.norm() > 1e-9 || obj.velocity.angular.norm() > 1e-9) return false;  // it moves anyway
  return true;
}

int Robot::first_touching_step(const Behaviour& b, int from) {
  const Calibration& cal = calibration(b);
  const int per = world_.physics().substeps;
  const Pose start = pose();
  const Snapshot now = snapshot();
  int k = std::max(0, from);
  for (; k < b.steps; ++k) {
    bool touched = false;
    // The contact test of substep j sees the state that substep j - 1 ended in.
    for (int j = 0; j < per && !touched; ++j) {
      const std::vector<BodyState>& s = j == 0 ? cal.states[k] : cal.substates[static_cast<size_t>(k * per + j - 1)];
      for (size_t i = 0; i < ode_->bodies.size(); ++i) set_state(ode_->bodies[i], from_calibration(s[i], start));
      touched = world_.robot_touches_objects();
    }
    if (touched) break;
  }
  restore(now);
  return k;
}

int Robot::clear_steps(const Behaviour& b, double clearance) {
  return free_space_applies(b) ? swept_clear_steps(b, clearance) : 0;
}

int Robot::swept_clear_steps(const Behaviour& b, double clearance) {
  const Outcome free = free_space_from_here(b);
  const SweptFootprint sweep = SweptFootprint::of(description_, free.path);
  // Checked at the path's poses: the margin holds one step's travel of a footprint corner besides.
  const double margin = clearance + sweep.step();
  size_t first_in_reach = free.path.size();  // the first path pose within reach of an object
  for (const ObjectInfo& obj : world_.objects())
    for (const Shape& shape : obj.spec.shapes)
      first_in_reach =
          std::min(first_in_reach, sweep.first_reaching(shape, obj.spec.pose.compose(shape.offset), margin));
  // Steps 0 .. first_in_reach - 2 move between poses out of reach; the next one may not.
  if (first_in_reach >= free.path.size()) return b.steps;
  return std::max(0, static_cast<int>(first_in_reach) - 1);
}

SuccessCriterion Robot::criterion(const Behaviour& b) {
  const Outcome free = free_space_outcome(b);
  SuccessCriterion c;
  c.min_longitudinal = success_fraction_ * free.longitudinal;
  // A lateral requirement only where free space moves the robot sideways at all (Table 5.1: d2 = 0 forward).
  c.min_lateral = std::abs(free.lateral) >= kMinLateralForCriterion ? success_fraction_ * free.lateral : 0.0;
  return c;
}

void Robot::set_success_fraction(double fraction) {
  if (!std::isfinite(fraction) || fraction <= 0 || fraction > 1)
    throw std::invalid_argument("success fraction must be in (0, 1]");
  success_fraction_ = fraction;
}

Outcome Robot::perform(const Behaviour& b, const Shortcuts& shortcuts, bool record) {
  WorldEntry entry(world_);                 // the whole behaviour, not just each step, belongs to this thread
  const SuccessCriterion c = criterion(b);  // calibrated in a world of its own, before this one moves
  // The swept footprint's margin rules out most steps cheaply; the contact tests of the free-space
  // run's substeps then find the first step at which the robot touches something, and the simulation
  // takes over settle_steps before it.
  int skip = 0;
  if (shortcuts.skip_clear_steps && free_space_applies(b)) {
    skip = swept_clear_steps(b, shortcuts.clearance);
    if (skip < b.steps) {
      const int touch = first_touching_step(b, skip);
      skip = touch >= b.steps ? b.steps : std::max(skip, touch - std::max(0, shortcuts.settle_steps));
    }
  }
  if (skip >= b.steps && b.steps > 0) {
    Outcome o = free_space_from_here(b);
    o.success = c.met(o.longitudinal, o.lateral);
    if (record) {  // the world is left as it was: nothing moves but along the free-space path
      const double z = pose().position.z();
      for (const Eigen::Vector3d& q : o.path) o.robot_poses.push_back(Pose::from_rpy({q.x(), q.y(), z}, 0, 0, q.z()));
    }
    return o;
  }
  Outcome o = run(b, shortcuts, skip, nullptr, &c, record);
  o.success = c.met(o.longitudinal, o.lateral);
  return o;
}

}  // namespace afford
