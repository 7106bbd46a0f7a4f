#include "afford/robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <stdexcept>
#include <type_traits>

#include "afford/error.hpp"
#include "afford/footprint.hpp"
#include "afford/world.hpp"

namespace afford {

// ---------------------------------------------------------------- description

RobotDescription RobotDescription::kurt3d() {
  RobotDescription d;
  d.name = "kurt3d";
  // Base: 45 cm long between the wheels, 3.5 cm ground clearance; bulk stacked on it.
  d.base = {0.45, 0.25, 0.13, 0.04, 0.035, 12.0};
  d.bulk = {0.40, 0.25, 0.12, 0.03, 0.165, 7.0};
  // Six 11 cm wheels, three a side; outer faces at +-16.5 cm make the 33 cm width.
  d.wheel_radius = 0.055;
  d.wheel_width = 0.035;
  d.wheel_mass = 0.3;
  d.wheel_x = {0.17, 0.0, -0.17};
  d.wheel_track = 0.295;
  // One 90 W motor per wheel system; rim speed limit and stall torque at the axles of one side.
  d.motor_power = 90.0;
  d.max_wheel_speed = 0.9;
  d.max_side_torque = 3.0;
  d.wheel_friction = 1.0;
  d.wheel_lateral_friction = 0.05;
  d.body_friction = 0.3;
  // Scanner on a mount at the front of the bulk; its top at 47 cm.
  d.scanner_mount_size = {0.10, 0.20, 0.04};
  d.scanner_mount_mass = 0.3;
  d.scanner_size = {0.14, 0.15, 0.14};
  d.scanner_mass = 1.5;
  d.scanner_x = 0.12;
  d.scanner_z = 0.40;
  d.scanner_min_pitch = -M_PI / 2;
  d.scanner_max_pitch = M_PI / 2;
  d.scanner_motor_torque = 5.0;
  return d;
}

RobotDescription RobotDescription::scaled(double sx, double sy, double sz) const {
  if (!(sx > 0 && sy > 0 && sz > 0 && std::isfinite(sx * sy * sz)))
    throw std::invalid_argument("scale factors must be finite and positive");
  RobotDescription d = *this;
  const double sm = sx * sy * sz;
  auto prism = [&](RoundedPrism& p) {
    p.length *= sx;
    p.width *= sy;
    p.height *= sz;
    p.corner_radius *= std::min(sx, sy);
    p.bottom *= sz;
    p.mass *= sm;
  };
  prism(d.base);
  prism(d.bulk);
  d.wheel_radius *= sz;
  d.wheel_width *= sy;
  d.wheel_mass *= sm;
  for (double& x : d.wheel_x) x *= sx;
  d.wheel_track *= sy;
  d.motor_power *= sm;
  d.max_side_torque *= sm * sz;
  d.scanner_mount_size = d.scanner_mount_size.cwiseProduct(Eigen::Vector3d(sx, sy, sz));
  d.scanner_mount_mass *= sm;
  d.scanner_size = d.scanner_size.cwiseProduct(Eigen::Vector3d(sx, sy, sz));
  d.scanner_mass *= sm;
  d.scanner_x *= sx;
  d.scanner_z *= sz;
  d.scanner_motor_torque *= sm * sz;
  d.name = name + "-scaled";
  return d;
}

void RobotDescription::validate() const {
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("robot description '" + name + "': " + what);
  };
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  for (const auto* p : {&base, &bulk}) {
    const std::string which = p == &base ? "base" : "bulk";
    need(positive(p->length) && positive(p->width) && positive(p->height) && positive(p->mass),
         which + " length, width, height and mass must be positive");
    need(positive(p->corner_radius) && p->corner_radius < 0.5 * std::min(p->length, p->width),
         which + " corner_radius must be in (0, min(length, width) / 2)");
    need(std::isfinite(p->bottom) && p->bottom >= 0, which + " bottom must be >= 0 m");
  }
  need(bulk.bottom >= base.bottom + base.height - 1e-9, "the bulk must sit on or above the base");
  need(positive(wheel_radius) && positive(wheel_width) && positive(wheel_mass),
       "wheel radius, width, mass must be positive");
  need(!wheel_x.empty(), "wheel_x needs at least one axle position");
  for (double x : wheel_x) need(std::isfinite(x), "wheel_x entries must be finite");
  need(base.bottom < 2 * wheel_radius, "the base must clear the ground less than a wheel diameter up");
  need(positive(wheel_track) && wheel_track - wheel_width > base.width,
       "wheel_track minus wheel_width must exceed the base width (wheels outside the base)");
  need(positive(motor_power) && positive(max_wheel_speed) && positive(max_side_torque),
       "motor_power, max_wheel_speed and max_side_torque must be positive");
  need(std::isfinite(wheel_friction) && wheel_friction >= 0 && std::isfinite(wheel_lateral_friction) &&
           wheel_lateral_friction >= 0 && std::isfinite(body_friction) && body_friction >= 0,
       "friction coefficients must be finite and >= 0");
  need(scanner_mount_size.allFinite() && scanner_mount_size.minCoeff() > 0 && positive(scanner_mount_mass),
       "scanner mount size and mass must be positive");
  need(scanner_size.allFinite() && scanner_size.minCoeff() > 0 && positive(scanner_mass),
       "scanner size and mass must be positive");
  need(std::isfinite(scanner_x) && positive(scanner_z), "scanner position must be finite, above the ground");
  need(std::isfinite(scanner_min_pitch) && std::isfinite(scanner_max_pitch) && scanner_min_pitch < scanner_max_pitch &&
           scanner_min_pitch >= -M_PI / 2 - 1e-12 && scanner_max_pitch <= M_PI / 2 + 1e-12,
       "scanner pitch limits must satisfy -pi/2 <= min < max <= pi/2");
  need(positive(scanner_motor_torque), "scanner_motor_torque must be positive");
}

double RobotDescription::total_mass() const {
  return base.mass + bulk.mass + scanner_mount_mass + scanner_mass + wheel_mass * 2 * wheel_x.size();
}

Eigen::Vector3d RobotDescription::extent() const {
  double half_len = std::max(base.length, bulk.length) / 2;
  for (double x : wheel_x) half_len = std::max(half_len, std::abs(x) + wheel_radius);
  const double width = std::max({wheel_track + wheel_width, base.width, bulk.width});
  const double height =
      std::max({bulk.bottom + bulk.height + scanner_mount_size.z(), scanner_z + scanner_size.z() / 2});
  return {2 * half_len, width, height};
}

double RobotDescription::side_torque_at(double rim_speed) const {
  const double omega = std::abs(rim_speed) / wheel_radius;  // rad/s at the axle
  if (omega < 1e-9) return max_side_torque;
  return std::min(max_side_torque, motor_power / omega);
}

// ---------------------------------------------------------------- robot

namespace {
const Eigen::Quaterniond kWheelFrame(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()));  // local z -> +y
}

Robot::Robot(World& world, const RobotDescription& description, const RobotStart& start)
    : world_(world), description_(description) {
  description_.validate();
  build();
  place(start);
}

Robot::~Robot() = default;  // bodies, joints and geoms belong to the World's ODE world and space

void Robot::add_prism(const RoundedPrism& p, dMass& total, std::vector<std::pair<dGeomID, Eigen::Vector3d>>& placed) {
  // Two crossed boxes and four corner cylinders (thesis Figure 4.2), mass shared by volume.
  const double r = p.corner_radius, L = p.length, W = p.width, H = p.height, zc = p.bottom + H / 2;
  struct Part {
    ShapeType type;
    Eigen::Vector3d dims;
    Eigen::Vector3d at;
  };
  std::vector<Part> parts = {{ShapeType::Box, {L, W - 2 * r, H}, {0, 0, zc}},
                             {ShapeType::Box, {L - 2 * r, W, H}, {0, 0, zc}}};
  for (int sx : {-1, 1})
    for (int sy : {-1, 1}) parts.push_back({ShapeType::Cylinder, {r, H, 0}, {sx * (L / 2 - r), sy * (W / 2 - r), zc}});
  double volume = 0;
  for (const Part& part : parts) volume += Shape{part.type, part.dims, {}}.volume();
  const double density = p.mass / volume;
  auto* tag = world_.make_tag({World::GeomTag::Robot, 0, false, description_.body_friction});
  for (const Part& part : parts) {
    dMass m;
    dGeomID g;
    if (part.type == ShapeType::Box) {
      dMassSetBox(&m, density, part.dims.x(), part.dims.y(), part.dims.z());
      g = dCreateBox(world_.robot_space(), part.dims.x(), part.dims.y(), part.dims.z());
    } else {
      dMassSetCylinder(&m, density, 3, part.dims.x(), part.dims.y());
      g = dCreateCylinder(world_.robot_space(), part.dims.x(), part.dims.y());
    }
    dMassTranslate(&m, part.at.x(), part.at.y(), part.at.z());
    dMassAdd(&total, &m);
    dGeomSetData(g, tag);
    placed.emplace_back(g, part.at);
  }
}

void Robot::build() {
  const RobotDescription& d = description_;
  dWorldID w = world_.ode_world();

  // Chassis: base, bulk and scanner mount as one rigid body (the thesis's fixed joint, exactly rigid).
  dMass total;
  dMassSetZero(&total);
  std::vector<std::pair<dGeomID, Eigen::Vector3d>> placed;  // geom, centre in the robot frame
  add_prism(d.base, total, placed);
  add_prism(d.bulk, total, placed);
  {
    const Eigen::Vector3d& s = d.scanner_mount_size;
    const Eigen::Vector3d at(d.scanner_x, 0, d.bulk.bottom + d.bulk.height + s.z() / 2);
    dMass m;
    dMassSetBoxTotal(&m, d.scanner_mount_mass, s.x(), s.y(), s.z());
    dMassTranslate(&m, at.x(), at.y(), at.z());
    dMassAdd(&total, &m);
    dGeomID g = dCreateBox(world_.robot_space(), s.x(), s.y(), s.z());
    dGeomSetData(g, world_.make_tag({World::GeomTag::Robot, 0, false, d.body_friction}));
    placed.emplace_back(g, at);
  }
  chassis_com_ = Eigen::Vector3d(total.c[0], total.c[1], total.c[2]);
  dMassTranslate(&total, -total.c[0], -total.c[1], -total.c[2]);
  chassis_ = dBodyCreate(w);
  dBodySetMass(chassis_, &total);
  dBodySetPosition(chassis_, chassis_com_.x(), chassis_com_.y(), chassis_com_.z());
  for (auto& [g, at] : placed) {
    dGeomSetBody(g, chassis_);
    const Eigen::Vector3d off = at - chassis_com_;
    dGeomSetOffsetPosition(g, off.x(), off.y(), off.z());
    geoms_.push_back(g);
  }
  bodies_.push_back(chassis_);

  // Wheels on hinges about y; body1 = wheel so that the hinge rate is the wheel's spin.
  auto* wheel_tag = world_.make_tag({World::GeomTag::Robot, 1, true, d.wheel_friction});
  for (int side : {+1, -1}) {  // +1 left (y > 0), -1 right
    for (double x : d.wheel_x) {
      dBodyID wb = dBodyCreate(w);
      dMass m;
      dMassSetCylinderTotal(&m, d.wheel_mass, 3, d.wheel_radius, d.wheel_width);
      dBodySetMass(wb, &m);
      const Eigen::Vector3d at(x, side * d.wheel_track / 2, d.wheel_radius);
      dBodySetPosition(wb, at.x(), at.y(), at.z());
      dQuaternion q = {kWheelFrame.w(), kWheelFrame.x(), kWheelFrame.y(), kWheelFrame.z()};
      dBodySetQuaternion(wb, q);
      dGeomID g = dCreateCylinder(world_.robot_space(), d.wheel_radius, d.wheel_width);
      dGeomSetData(g, wheel_tag);
      dGeomSetBody(g, wb);
      geoms_.push_back(g);
      dJointID h = dJointCreateHinge(w, nullptr);
      dJointAttach(h, wb, chassis_);
      dJointSetHingeAnchor(h, at.x(), at.y(), at.z());
      dJointSetHingeAxis(h, 0, 1, 0);
      (side > 0 ? wheels_left_ : wheels_right_).push_back(wb);
      (side > 0 ? hinges_left_ : hinges_right_).push_back(h);
      bodies_.push_back(wb);
    }
  }

  // Scanner: a box centred on its hinge; axis -y so that a positive angle pitches the nose up.
  scanner_ = dBodyCreate(w);
  dMass sm;
  dMassSetBoxTotal(&sm, d.scanner_mass, d.scanner_size.x(), d.scanner_size.y(), d.scanner_size.z());
  dBodySetMass(scanner_, &sm);
  scanner_com_ = Eigen::Vector3d(d.scanner_x, 0, d.scanner_z);
  dBodySetPosition(scanner_, scanner_com_.x(), scanner_com_.y(), scanner_com_.z());
  dGeomID sg = dCreateBox(world_.robot_space(), d.scanner_size.x(), d.scanner_size.y(), d.scanner_size.z());
  dGeomSetData(sg, world_.make_tag({World::GeomTag::Robot, 2, false, d.body_friction}));
  dGeomSetBody(sg, scanner_);
  geoms_.push_back(sg);
  scanner_geom_ = sg;
  scanner_hinge_ = dJointCreateHinge(w, nullptr);
  dJointAttach(scanner_hinge_, scanner_, chassis_);
  dJointSetHingeAnchor(scanner_hinge_, scanner_com_.x(), scanner_com_.y(), scanner_com_.z());
  dJointSetHingeAxis(scanner_hinge_, 0, -1, 0);
  dJointSetHingeParam(scanner_hinge_, dParamLoStop, d.scanner_min_pitch);
  dJointSetHingeParam(scanner_hinge_, dParamHiStop, d.scanner_max_pitch);
  dJointSetHingeParam(scanner_hinge_, dParamFMax, d.scanner_motor_torque);
  bodies_.push_back(scanner_);

  // Home poses at the origin; place() moves them to the start.
  for (dBodyID b : bodies_) {
    BodyHome h{b, {}, {}};
    const dReal* p = dBodyGetPosition(b);
    const dReal* q = dBodyGetQuaternion(b);
    std::copy(p, p + 3, h.position);
    std::copy(q, q + 4, h.quaternion);
    home_.push_back(h);
  }
}

void Robot::place(const RobotStart& start) {
  // Each body's pose relative to the robot frame is fixed at build time (home_ at the origin the
  // first time); re-derive it from the current home and the previous start.
  static_assert(sizeof(dReal) == sizeof(double), "afford needs ODE built in double precision");
  if (placed_local_.empty()) {
    for (const BodyHome& h : home_)
      placed_local_.push_back({Eigen::Vector3d(h.position[0], h.position[1], h.position[2]),
                               Eigen::Quaterniond(h.quaternion[0], h.quaternion[1], h.quaternion[2], h.quaternion[3])});
  }
  const Pose frame = Pose::from_rpy(Eigen::Vector3d(start.x, start.y, 0), 0, 0, start.yaw);
  for (size_t i = 0; i < home_.size(); ++i) {
    const Pose p = frame.compose(placed_local_[i]);
    home_[i].position[0] = p.position.x();
    home_[i].position[1] = p.position.y();
    home_[i].position[2] = p.position.z();
    home_[i].quaternion[0] = p.orientation.w();
    home_[i].quaternion[1] = p.orientation.x();
    home_[i].quaternion[2] = p.orientation.y();
    home_[i].quaternion[3] = p.orientation.z();
  }
  restore_home();
}

void Robot::restore_home() {
  for (const BodyHome& h : home_) {
    dBodySetPosition(h.body, h.position[0], h.position[1], h.position[2]);
    dBodySetQuaternion(h.body, h.quaternion);
    dBodySetLinearVel(h.body, 0, 0, 0);
    dBodySetAngularVel(h.body, 0, 0, 0);
    dBodySetForce(h.body, 0, 0, 0);
    dBodySetTorque(h.body, 0, 0, 0);
    dBodyEnable(h.body);
  }
  set_wheel_speeds(0, 0);
  scanner_target_ = 0.0;
  dJointSetHingeParam(scanner_hinge_, dParamVel, 0.0);
  recording_ = false;
  touched_slots_.clear();
  touched_from_.clear();
  step_touched_.clear();
}

Robot::Snapshot Robot::snapshot() const {
  Snapshot s;
  for (dBodyID b : bodies_) {
    s.bodies.push_back(body_dynamics(b));
    s.enabled.push_back(dBodyIsEnabled(b));
  }
  for (const auto* hinges : {&hinges_left_, &hinges_right_})
    for (dJointID h : *hinges)
      s.motors.push_back({dJointGetHingeParam(h, dParamVel), dJointGetHingeParam(h, dParamFMax)});
  s.home = home_;
  s.scanner_target = scanner_target_;
  s.recording = recording_;
  s.touched = touched_slots_;
  s.touched_from = touched_from_;
  return s;
}

void Robot::restore(const Snapshot& s) {
  for (size_t i = 0; i < bodies_.size(); ++i) {
    set_body_dynamics(bodies_[i], s.bodies[i]);
    if (s.enabled[i])
      dBodyEnable(bodies_[i]);
    else
      dBodyDisable(bodies_[i]);
  }
  size_t k = 0;
  for (const auto* hinges : {&hinges_left_, &hinges_right_})
    for (dJointID h : *hinges) {
      dJointSetHingeParam(h, dParamVel, s.motors[k][0]);
      dJointSetHingeParam(h, dParamFMax, s.motors[k][1]);
      ++k;
    }
  home_ = s.home;
  scanner_target_ = s.scanner_target;
  recording_ = s.recording;
  touched_slots_ = s.touched;
  touched_from_ = s.touched_from;
}

Pose Robot::pose() const {
  WorldEntry entry(world_);
  const dReal* p = dBodyGetPosition(chassis_);
  const dReal* q = dBodyGetQuaternion(chassis_);
  Pose out;
  out.orientation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  out.position = Eigen::Vector3d(p[0], p[1], p[2]) - out.orientation * chassis_com_;
  return out;
}

Twist Robot::velocity() const {
  const dReal* l = dBodyGetLinearVel(chassis_);
  const dReal* a = dBodyGetAngularVel(chassis_);
  return {Eigen::Vector3d(l[0], l[1], l[2]), Eigen::Vector3d(a[0], a[1], a[2])};
}

void Robot::set_wheel_speeds(double left, double right) {
  const double vmax = description_.max_wheel_speed;
  if (!std::isfinite(left) || !std::isfinite(right) || std::abs(left) > vmax || std::abs(right) > vmax)
    throw std::invalid_argument("wheel speeds must be finite and within +-" + std::to_string(vmax) +
                                " m/s (the motor's limit), got " + std::to_string(left) + ", " + std::to_string(right));
  auto drive = [&](const std::vector<dJointID>& hinges, double v) {
    const double torque = description_.side_torque_at(v) / hinges.size();  // the belt shares it evenly
    for (dJointID h : hinges) {
      dJointSetHingeParam(h, dParamVel, v / description_.wheel_radius);
      dJointSetHingeParam(h, dParamFMax, torque);
    }
  };
  drive(hinges_left_, left);
  drive(hinges_right_, right);
}

void Robot::set_scanner_pitch(double pitch) {
  if (!std::isfinite(pitch) || pitch < description_.scanner_min_pitch || pitch > description_.scanner_max_pitch)
    throw std::invalid_argument("scanner pitch must be within the hinge limits [" +
                                std::to_string(description_.scanner_min_pitch) + ", " +
                                std::to_string(description_.scanner_max_pitch) + "] rad");
  scanner_target_ = pitch;
}

double Robot::scanner_pitch() const { return dJointGetHingeAngle(scanner_hinge_); }

Pose Robot::scanner_pose() const {
  const dReal* p = dBodyGetPosition(scanner_);
  const dReal* q = dBodyGetQuaternion(scanner_);
  return {Eigen::Vector3d(p[0], p[1], p[2]), Eigen::Quaterniond(q[0], q[1], q[2], q[3])};
}

Pose Robot::scanner_frame() const {
  const Pose robot = pose();
  return {robot.apply(Eigen::Vector3d(description_.scanner_x, 0, description_.scanner_z)), robot.orientation};
}

void Robot::before_substep() {
  // Position servo of the scanner hinge: rate proportional to the error, limited to 3 rad/s.
  const double error = scanner_target_ - dJointGetHingeAngle(scanner_hinge_);
  dJointSetHingeParam(scanner_hinge_, dParamVel, std::clamp(20.0 * error, -3.0, 3.0));
}

void Robot::note_touch(int slot) {
  if (!recording_) return;
  if (std::find(step_touched_.begin(), step_touched_.end(), slot) == step_touched_.end()) step_touched_.push_back(slot);
  if (std::find(touched_slots_.begin(), touched_slots_.end(), slot) != touched_slots_.end()) return;
  touched_slots_.push_back(slot);
  touched_from_.push_back(world_.slot_position(slot));
}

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
    for (dBodyID body : bodies_) states->back().push_back(state_of(body));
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
    for (size_t i = 0; i < bodies_.size(); ++i) {
      set_state(bodies_[i], from_calibration(then[i], start));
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
  const std::vector<dBodyID>& bodies = free.robot().bodies_;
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
  for (size_t i = 0; i < bodies_.size(); ++i) {
    const BodyState expected = from_calibration(initial[i], here), now = state_of(bodies_[i]);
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
      for (size_t i = 0; i < bodies_.size(); ++i) set_state(bodies_[i], from_calibration(s[i], start));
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

std::vector<Robot::Part> Robot::parts() const {
  WorldEntry entry(world_);
  std::vector<Part> out;
  for (dGeomID g : geoms_) {
    const auto* tag = static_cast<const World::GeomTag*>(dGeomGetData(g));
    Part p;
    p.part = tag->wheel ? "wheel" : (g == scanner_geom_ ? "scanner" : "body");
    if (dGeomGetClass(g) == dBoxClass) {
      dVector3 l;
      dGeomBoxGetLengths(g, l);
      p.shape.type = ShapeType::Box;
      p.shape.dims = {l[0], l[1], l[2]};
    } else {
      dReal r, len;
      dGeomCylinderGetParams(g, &r, &len);
      p.shape.type = ShapeType::Cylinder;
      p.shape.dims = {r, len, 0};
    }
    const dReal* pos = dGeomGetPosition(g);
    dQuaternion q;
    dGeomGetQuaternion(g, q);
    p.shape.offset = {{pos[0], pos[1], pos[2]}, Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized()};
    out.push_back(std::move(p));
  }
  return out;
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
