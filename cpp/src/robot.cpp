// The robot's body in the ODE world: its solids and joints built from a description, placed,
// snapshotted and restored, its motors and scanner pitch, its parts as shapes.
#include "afford/robot.hpp"

#include <cmath>
#include <stdexcept>

#include "afford/error.hpp"
#include "afford/world.hpp"
#include "ode_bodies.hpp"
#include "robot_ode.hpp"
#include "world_ode.hpp"

namespace afford {

namespace {
const Eigen::Quaterniond kWheelFrame(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()));  // local z -> +y
}

Robot::Robot(World& world, const RobotDescription& description, const RobotStart& start)
    : world_(world), description_(description), ode_(std::make_unique<Ode>()) {
  description_.validate();
  build();
  place(start);
}

Robot::~Robot() = default;  // bodies, joints and geoms belong to the World's ODE world and space

void Robot::Ode::add_prism(World& world, const RobotDescription& d, const RoundedPrism& p, dMass& total,
                           std::vector<std::pair<dGeomID, Eigen::Vector3d>>& placed) {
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
  auto* tag = world.make_tag({World::GeomTag::Robot, 0, false, d.body_friction});
  for (const Part& part : parts) {
    dMass m;
    dGeomID g;
    if (part.type == ShapeType::Box) {
      dMassSetBox(&m, density, part.dims.x(), part.dims.y(), part.dims.z());
      g = dCreateBox(world.ode().robot_space, part.dims.x(), part.dims.y(), part.dims.z());
    } else {
      dMassSetCylinder(&m, density, 3, part.dims.x(), part.dims.y());
      g = dCreateCylinder(world.ode().robot_space, part.dims.x(), part.dims.y());
    }
    dMassTranslate(&m, part.at.x(), part.at.y(), part.at.z());
    dMassAdd(&total, &m);
    dGeomSetData(g, tag);
    placed.emplace_back(g, part.at);
  }
}

void Robot::build() {
  const RobotDescription& d = description_;
  dWorldID w = world_.ode().world;

  // Chassis: base, bulk and scanner mount as one rigid body (the thesis's fixed joint, exactly rigid).
  dMass total;
  dMassSetZero(&total);
  std::vector<std::pair<dGeomID, Eigen::Vector3d>> placed;  // geom, centre in the robot frame
  ode_->add_prism(world_, d, d.base, total, placed);
  ode_->add_prism(world_, d, d.bulk, total, placed);
  {
    const Eigen::Vector3d& s = d.scanner_mount_size;
    const Eigen::Vector3d at(d.scanner_x, 0, d.bulk.bottom + d.bulk.height + s.z() / 2);
    dMass m;
    dMassSetBoxTotal(&m, d.scanner_mount_mass, s.x(), s.y(), s.z());
    dMassTranslate(&m, at.x(), at.y(), at.z());
    dMassAdd(&total, &m);
    dGeomID g = dCreateBox(world_.ode().robot_space, s.x(), s.y(), s.z());
    dGeomSetData(g, world_.make_tag({World::GeomTag::Robot, 0, false, d.body_friction}));
    placed.emplace_back(g, at);
  }
  chassis_com_ = Eigen::Vector3d(total.c[0], total.c[1], total.c[2]);
  dMassTranslate(&total, -total.c[0], -total.c[1], -total.c[2]);
  ode_->chassis = dBodyCreate(w);
  dBodySetMass(ode_->chassis, &total);
  dBodySetPosition(ode_->chassis, chassis_com_.x(), chassis_com_.y(), chassis_com_.z());
  for (auto& [g, at] : placed) {
    dGeomSetBody(g, ode_->chassis);
    const Eigen::Vector3d off = at - chassis_com_;
    dGeomSetOffsetPosition(g, off.x(), off.y(), off.z());
    ode_->geoms.push_back(g);
  }
  ode_->bodies.push_back(ode_->chassis);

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
      dGeomID g = dCreateCylinder(world_.ode().robot_space, d.wheel_radius, d.wheel_width);
      dGeomSetData(g, wheel_tag);
      dGeomSetBody(g, wb);
      ode_->geoms.push_back(g);
      dJointID h = dJointCreateHinge(w, nullptr);
      dJointAttach(h, wb, ode_->chassis);
      dJointSetHingeAnchor(h, at.x(), at.y(), at.z());
      dJointSetHingeAxis(h, 0, 1, 0);
      (side > 0 ? ode_->wheels_left : ode_->wheels_right).push_back(wb);
      (side > 0 ? ode_->hinges_left : ode_->hinges_right).push_back(h);
      ode_->bodies.push_back(wb);
    }
  }

  // Scanner: a box centred on its hinge; axis -y so that a positive angle pitches the nose up.
  ode_->scanner = dBodyCreate(w);
  dMass sm;
  dMassSetBoxTotal(&sm, d.scanner_mass, d.scanner_size.x(), d.scanner_size.y(), d.scanner_size.z());
  dBodySetMass(ode_->scanner, &sm);
  scanner_com_ = Eigen::Vector3d(d.scanner_x, 0, d.scanner_z);
  dBodySetPosition(ode_->scanner, scanner_com_.x(), scanner_com_.y(), scanner_com_.z());
  dGeomID sg = dCreateBox(world_.ode().robot_space, d.scanner_size.x(), d.scanner_size.y(), d.scanner_size.z());
  dGeomSetData(sg, world_.make_tag({World::GeomTag::Robot, 2, false, d.body_friction}));
  dGeomSetBody(sg, ode_->scanner);
  ode_->geoms.push_back(sg);
  ode_->scanner_geom = sg;
  ode_->scanner_hinge = dJointCreateHinge(w, nullptr);
  dJointAttach(ode_->scanner_hinge, ode_->scanner, ode_->chassis);
  dJointSetHingeAnchor(ode_->scanner_hinge, scanner_com_.x(), scanner_com_.y(), scanner_com_.z());
  dJointSetHingeAxis(ode_->scanner_hinge, 0, -1, 0);
  dJointSetHingeParam(ode_->scanner_hinge, dParamLoStop, d.scanner_min_pitch);
  dJointSetHingeParam(ode_->scanner_hinge, dParamHiStop, d.scanner_max_pitch);
  dJointSetHingeParam(ode_->scanner_hinge, dParamFMax, d.scanner_motor_torque);
  ode_->bodies.push_back(ode_->scanner);

  // Home poses at the origin; place() moves them to the start.
  for (dBodyID b : ode_->bodies) {
    BodyHome h{{}, {}};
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
  for (size_t i = 0; i < home_.size(); ++i) {
    const BodyHome& h = home_[i];
    dBodyID body = ode_->bodies[i];  // home_ is in the order the bodies were built
    dBodySetPosition(body, h.position[0], h.position[1], h.position[2]);
    dBodySetQuaternion(body, h.quaternion);
    dBodySetLinearVel(body, 0, 0, 0);
    dBodySetAngularVel(body, 0, 0, 0);
    dBodySetForce(body, 0, 0, 0);
    dBodySetTorque(body, 0, 0, 0);
    dBodyEnable(body);
  }
  set_wheel_speeds(0, 0);
  scanner_target_ = 0.0;
  dJointSetHingeParam(ode_->scanner_hinge, dParamVel, 0.0);
  recording_ = false;
  touched_slots_.clear();
  touched_from_.clear();
  step_touched_.clear();
}

Robot::Snapshot Robot::snapshot() const {
  Snapshot s;
  for (dBodyID b : ode_->bodies) {
    s.bodies.push_back(body_dynamics(b));
    s.enabled.push_back(dBodyIsEnabled(b));
  }
  for (const auto* hinges : {&ode_->hinges_left, &ode_->hinges_right})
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
  for (size_t i = 0; i < ode_->bodies.size(); ++i) {
    set_body_dynamics(ode_->bodies[i], s.bodies[i]);
    if (s.enabled[i])
      dBodyEnable(ode_->bodies[i]);
    else
      dBodyDisable(ode_->bodies[i]);
  }
  size_t k = 0;
  for (const auto* hinges : {&ode_->hinges_left, &ode_->hinges_right})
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
  const dReal* p = dBodyGetPosition(ode_->chassis);
  const dReal* q = dBodyGetQuaternion(ode_->chassis);
  Pose out;
  out.orientation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  out.position = Eigen::Vector3d(p[0], p[1], p[2]) - out.orientation * chassis_com_;
  return out;
}

Twist Robot::velocity() const {
  const dReal* l = dBodyGetLinearVel(ode_->chassis);
  const dReal* a = dBodyGetAngularVel(ode_->chassis);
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
  drive(ode_->hinges_left, left);
  drive(ode_->hinges_right, right);
}

void Robot::set_scanner_pitch(double pitch) {
  if (!std::isfinite(pitch) || pitch < description_.scanner_min_pitch || pitch > description_.scanner_max_pitch)
    throw std::invalid_argument("scanner pitch must be within the hinge limits [" +
                                std::to_string(description_.scanner_min_pitch) + ", " +
                                std::to_string(description_.scanner_max_pitch) + "] rad");
  scanner_target_ = pitch;
}

double Robot::scanner_pitch() const { return dJointGetHingeAngle(ode_->scanner_hinge); }

Pose Robot::scanner_pose() const {
  const dReal* p = dBodyGetPosition(ode_->scanner);
  const dReal* q = dBodyGetQuaternion(ode_->scanner);
  return {Eigen::Vector3d(p[0], p[1], p[2]), Eigen::Quaterniond(q[0], q[1], q[2], q[3])};
}

Pose Robot::scanner_frame() const {
  const Pose robot = pose();
  return {robot.apply(Eigen::Vector3d(description_.scanner_x, 0, description_.scanner_z)), robot.orientation};
}

void Robot::before_substep() {
  // Position servo of the scanner hinge: rate proportional to the error, limited to 3 rad/s.
  const double error = scanner_target_ - dJointGetHingeAngle(ode_->scanner_hinge);
  dJointSetHingeParam(ode_->scanner_hinge, dParamVel, std::clamp(20.0 * error, -3.0, 3.0));
}

void Robot::note_touch(int slot) {
  if (!recording_) return;
  if (std::find(step_touched_.begin(), step_touched_.end(), slot) == step_touched_.end()) step_touched_.push_back(slot);
  if (std::find(touched_slots_.begin(), touched_slots_.end(), slot) != touched_slots_.end()) return;
  touched_slots_.push_back(slot);
  touched_from_.push_back(world_.slot_position(slot));
}

std::vector<Robot::Part> Robot::parts() const {
  WorldEntry entry(world_);
  std::vector<Part> out;
  for (dGeomID g : ode_->geoms) {
    const auto* tag = static_cast<const World::GeomTag*>(dGeomGetData(g));
    Part p;
    p.part = tag->wheel ? "wheel" : (g == ode_->scanner_geom ? "scanner" : "body");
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

}  // namespace afford
