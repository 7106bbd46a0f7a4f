#include "afford/world.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "afford/error.hpp"
#include "afford/random.hpp"
#include "afford/robot.hpp"
#include "ode_bodies.hpp"
#include "robot_ode.hpp"
#include "world_ode.hpp"

namespace afford {
namespace {

// ODE's quick-step solver reorders constraints with one process-wide generator. Each World seeds it
// around its solver calls, under this lock, so that worlds stepping in the same process (or thread
// pool) stay bit-deterministic.
std::mutex g_solver_mutex;

std::string fmt_m(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

void to_ode(const Eigen::Quaterniond& q, dReal out[4]) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}

dGeomID create_geom(dSpaceID space, const Shape& s) {
  switch (s.type) {
    case ShapeType::Box:
      return dCreateBox(space, s.dims[0], s.dims[1], s.dims[2]);
    case ShapeType::Sphere:
      return dCreateSphere(space, s.dims[0]);
    case ShapeType::Cylinder:
      return dCreateCylinder(space, s.dims[0], s.dims[1]);
    case ShapeType::Capsule:
      return dCreateCapsule(space, s.dims[0], s.dims[1]);
  }
  return nullptr;
}

// Mass of one primitive of unit density, in its owner's frame.
dMass unit_mass(const Shape& s) {
  dMass m;
  switch (s.type) {
    case ShapeType::Box:
      dMassSetBox(&m, 1.0, s.dims[0], s.dims[1], s.dims[2]);
      break;
    case ShapeType::Sphere:
      dMassSetSphere(&m, 1.0, s.dims[0]);
      break;
    case ShapeType::Cylinder:
      dMassSetCylinder(&m, 1.0, 3, s.dims[0], s.dims[1]);
      break;
    case ShapeType::Capsule:
      dMassSetCapsule(&m, 1.0, 3, s.dims[0], s.dims[1]);
      break;
  }
  dMatrix3 R;
  dQuaternion q;
  to_ode(s.offset.orientation, q);
  dQtoR(q, R);
  dMassRotate(&m, R);
  dMassTranslate(&m, s.offset.position.x(), s.offset.position.y(), s.offset.position.z());
  return m;
}

bool finite3(const dReal* v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }
double norm3(const dReal* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

}  // namespace

WorldEntry::WorldEntry(const World& w) : w_(w) {
  static thread_local char me;
  const void* expected = nullptr;
  if (!w_.owner_.compare_exchange_strong(expected, &me) && expected != &me)
    throw std::logic_error("this World is in use by another thread; use one World per thread");
  ++w_.busy_;
}

WorldEntry::~WorldEntry() {
  if (--w_.busy_ == 0) w_.owner_.store(nullptr);
}

void PhysicsConfig::validate() const {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("physics: ") + what);
  };
  need(gravity.allFinite() && gravity.norm() <= PhysicalBounds::max_gravity,
       "gravity must be 3 finite numbers (m/s^2) of magnitude at most 100");
  need(std::isfinite(control_step) && control_step > 0 && control_step <= 1.0, "control_step must be in (0, 1] s");
  need(substeps >= 1 && substeps <= 1000, "substeps must be an integer in [1, 1000]");
  need(solver_iterations >= 1 && solver_iterations <= 1000, "solver_iterations must be in [1, 1000]");
  need(std::isfinite(erp) && erp > 0 && erp <= 1, "erp must be in (0, 1]");
  need(std::isfinite(cfm) && cfm >= 0 && cfm < 1, "cfm must be in [0, 1)");
  need(std::isfinite(contact_erp) && contact_erp > 0 && contact_erp <= 1, "contact_erp must be in (0, 1]");
  need(std::isfinite(contact_cfm) && contact_cfm >= 0 && contact_cfm < 1, "contact_cfm must be in [0, 1)");
  need(std::isfinite(ground_friction) && ground_friction >= 0, "ground_friction must be finite and >= 0");
  need(max_contacts >= 1 && max_contacts <= 64, "max_contacts must be in [1, 64]");
  need(std::isfinite(penetration_tolerance) && penetration_tolerance >= 0, "penetration_tolerance must be >= 0 m");
  need(std::isfinite(max_linear_speed) && max_linear_speed > 0, "max_linear_speed must be > 0 m/s");
  need(std::isfinite(max_angular_speed) && max_angular_speed > 0, "max_angular_speed must be > 0 rad/s");
}

void ObjectSpec::validate() const {
  const std::string who = "object '" + name + "': ";
  if (name.empty()) throw std::invalid_argument("object: name must not be empty");
  if (name == "ground" || name == "robot")
    throw std::invalid_argument(who + "the names 'ground' and 'robot' are reserved");
  if (shapes.empty()) throw std::invalid_argument(who + "needs at least one shape");
  if (shapes.size() > static_cast<size_t>(PhysicalBounds::max_shapes))
    throw std::invalid_argument(who + "has " + std::to_string(shapes.size()) + " shapes, over the limit of " +
                                std::to_string(PhysicalBounds::max_shapes));
  for (const Shape& s : shapes) {
    try {
      s.validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(who + e.what());
    }
  }
  if (!pose.position.allFinite() || !is_unit_quaternion(pose.orientation))
    throw std::invalid_argument(who + "pose must be a finite position and a unit quaternion");
  if (pose.position.cwiseAbs().maxCoeff() > PhysicalBounds::max_length)
    throw std::invalid_argument(who + "position " + fmt_m(pose.position.cwiseAbs().maxCoeff()) +
                                " m from the origin along an axis: at most 1000 m");
  const bool has_mass = mass > 0, has_density = density > 0;
  if (!std::isfinite(mass) || !std::isfinite(density) || mass < 0 || density < 0 || has_mass == has_density)
    throw std::invalid_argument(who + "exactly one of mass (kg) and density (kg/m^3) must be a finite positive number");
  if (has_mass && (mass < PhysicalBounds::min_mass || mass > PhysicalBounds::max_mass))
    throw std::invalid_argument(who + "mass must be in [0.001, 1e6] kg, got " + fmt_m(mass));
  if (has_density && (density < PhysicalBounds::min_density || density > PhysicalBounds::max_density))
    throw std::invalid_argument(who + "density must be in [0.1, 1e5] kg/m^3, got " + fmt_m(density));
  if (!std::isfinite(friction) || friction < 0 || friction > PhysicalBounds::max_friction)
    throw std::invalid_argument(who + "friction must be in [0, 100]");
  if (!color.allFinite() || color.minCoeff() < 0 || color.maxCoeff() > 1)
    throw std::invalid_argument(who + "color must be 3 numbers in [0, 1]");
}

double ObjectSpec::volume() const {
  double v = 0;
  for (const Shape& s : shapes) v += s.volume();
  return v;
}

struct World::Object {
  ObjectSpec spec;  // spec.pose is the home pose
  Twist home_twist;
  int slot = -1;
  dBodyID body = nullptr;
  std::vector<dGeomID> geoms;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  // centre of mass in the object frame
  double body_mass = 0.0;
  dReal home_position[3] = {0, 0, 0};
  dReal home_quaternion[4] = {1, 0, 0, 0};
  Wrench wrench;
  Wrench accumulated;
};

World::World(const WorldSpec& spec, const RobotDescription& robot)
    : physics_(spec.physics), ode_(std::make_unique<Ode>()) {
  ensure_ode_ready();
  physics_.validate();
  ode_->world = dWorldCreate();
  dWorldSetGravity(ode_->world, physics_.gravity.x(), physics_.gravity.y(), physics_.gravity.z());
  dWorldSetERP(ode_->world, physics_.erp);
  dWorldSetCFM(ode_->world, physics_.cfm);
  dWorldSetQuickStepNumIterations(ode_->world, physics_.solver_iterations);
  dWorldSetAutoDisableFlag(ode_->world, 0);
  ode_->top_space = dSimpleSpaceCreate(nullptr);
  ode_->robot_space = dSimpleSpaceCreate(ode_->top_space);
  ode_->object_space = dHashSpaceCreate(ode_->top_space);
  ode_->contact_group = dJointGroupCreate(0);
  ode_->ground = dCreatePlane(ode_->top_space, 0, 0, 1, 0);
  dGeomSetData(ode_->ground, make_tag({GeomTag::Ground, -1, false, physics_.ground_friction}));
  try {
    for (const ObjectSpec& o : spec.objects) insert(o);
    if (spec.robot) {
      robot.validate();
      robot_start_ = *spec.robot;
      robot_ = std::make_unique<Robot>(*this, robot, robot_start_);
      ode_->check_clear(*this, robot_->ode().geoms, "robot");
    }
  } catch (...) {
    destroy();
    throw;
  }
}

World::~World() { destroy(); }

void World::destroy() {
  robot_.reset();
  dJointGroupDestroy(ode_->contact_group);
  dSpaceDestroy(ode_->top_space);  // destroys the nested spaces and every geom
  dWorldDestroy(ode_->world);      // destroys every body and joint
}

World::GeomTag* World::make_tag(GeomTag tag) {
  tags_.push_back(tag);
  return &tags_.back();
}

std::string World::Ode::owner_name(const World& w, dGeomID geom) {
  const auto* tag = static_cast<const GeomTag*>(dGeomGetData(geom));
  if (!tag || tag->kind == GeomTag::Ground) return "ground";
  if (tag->kind == GeomTag::Robot) return "robot";
  return w.slot_name(tag->index);
}

std::string World::slot_name(int slot) const {
  const auto& obj = slots_.at(slot);
  return obj ? obj->spec.name : "?";
}

Eigen::Vector3d World::slot_position(int slot) const {
  const auto& obj = slots_.at(slot);
  if (!obj) return Eigen::Vector3d::Constant(std::nan(""));
  if (!obj->body) return obj->spec.pose.apply(obj->com);  // fixed: where it was placed
  const dReal* p = dBodyGetPosition(obj->body);
  return {p[0], p[1], p[2]};
}

// ---------------------------------------------------------------- objects

World::Object& World::find(const std::string& name) {
  auto it = by_name_.find(name);
  if (it == by_name_.end()) throw UnknownObjectError("no object named '" + name + "' in the world");
  return *slots_[it->second];
}

const World::Object& World::find(const std::string& name) const { return const_cast<World*>(this)->find(name); }

bool World::contains(const std::string& name) const { return by_name_.count(name) > 0; }

std::vector<std::string> World::names() const {
  std::vector<std::string> out;
  for (const auto& o : slots_)
    if (o) out.push_back(o->spec.name);
  return out;
}

void World::build_object(Object& obj) {
  const ObjectSpec& s = obj.spec;
  dMass total;
  dMassSetZero(&total);
  for (const Shape& sh : s.shapes) {
    dMass m = unit_mass(sh);
    dMassAdd(&total, &m);
  }
  // total now has unit density: scale to the requested density or mass.
  const double volume = total.mass;
  if (s.mass > 0)
    dMassAdjust(&total, s.mass);
  else
    dMassAdjust(&total, s.density * volume);
  obj.com = Eigen::Vector3d(total.c[0], total.c[1], total.c[2]);
  obj.body_mass = total.mass;
  dMassTranslate(&total, -total.c[0], -total.c[1], -total.c[2]);  // ODE wants the centre of mass at the body origin

  const GeomTag tag{GeomTag::Object, obj.slot, false, s.friction};
  GeomTag* t = make_tag(tag);
  if (!s.fixed) {
    obj.body = dBodyCreate(ode_->world);
    dBodySetMass(obj.body, &total);
  }
  for (const Shape& sh : s.shapes) {
    dGeomID g = create_geom(ode_->object_space, sh);
    dGeomSetData(g, t);
    if (obj.body) {
      dGeomSetBody(g, obj.body);
      const Eigen::Vector3d p = sh.offset.position - obj.com;
      dGeomSetOffsetPosition(g, p.x(), p.y(), p.z());
      dQuaternion q;
      to_ode(sh.offset.orientation, q);
      dGeomSetOffsetQuaternion(g, q);
    }
    obj.geoms.push_back(g);
  }
}

void World::destroy_object(Object& obj) {
  for (dGeomID g : obj.geoms) dGeomDestroy(g);
  obj.geoms.clear();
  if (obj.body) dBodyDestroy(obj.body);
  obj.body = nullptr;
}

void World::place_object(Object& obj) {
  const Pose& pose = obj.spec.pose;
  if (obj.body) {
    const Eigen::Vector3d p = pose.apply(obj.com);
    obj.home_position[0] = p.x();
    obj.home_position[1] = p.y();
    obj.home_position[2] = p.z();
    to_ode(pose.orientation, obj.home_quaternion);
    dBodySetPosition(obj.body, obj.home_position[0], obj.home_position[1], obj.home_position[2]);
    dBodySetQuaternion(obj.body, obj.home_quaternion);
    const Twist& v = obj.home_twist;
    dBodySetLinearVel(obj.body, v.linear.x(), v.linear.y(), v.linear.z());
    dBodySetAngularVel(obj.body, v.angular.x(), v.angular.y(), v.angular.z());
    dBodySetForce(obj.body, 0, 0, 0);
    dBodySetTorque(obj.body, 0, 0, 0);
    dBodyEnable(obj.body);
  } else {
    for (size_t i = 0; i < obj.geoms.size(); ++i) {
      const Pose p = pose.compose(obj.spec.shapes[i].offset);
      dGeomSetPosition(obj.geoms[i], p.position.x(), p.position.y(), p.position.z());
      dQuaternion q;
      to_ode(p.orientation, q);
      dGeomSetQuaternion(obj.geoms[i], q);
    }
  }
  obj.wrench = obj.accumulated = Wrench{};
}

namespace {
struct ClearCheck {
  const std::vector<dGeomID>* own;
  int max_contacts;
  double worst = 0.0;
  dGeomID worst_geom = nullptr;
};

void clear_callback(void* data, dGeomID a, dGeomID b) {
  auto* c = static_cast<ClearCheck*>(data);
  if (dGeomIsSpace(a) || dGeomIsSpace(b)) {
    dSpaceCollide2(a, b, data, &clear_callback);
    return;
  }
  const bool own_a = std::find(c->own->begin(), c->own->end(), a) != c->own->end();
  const bool own_b = std::find(c->own->begin(), c->own->end(), b) != c->own->end();
  if (own_a == own_b) return;  // both ours or both foreign: not this check's business
  dContactGeom contacts[64];
  const int n = dCollide(a, b, std::min(c->max_contacts, 64), contacts, sizeof(dContactGeom));
  for (int i = 0; i < n; ++i) {
    if (contacts[i].depth > c->worst) {
      c->worst = contacts[i].depth;
      c->worst_geom = own_a ? b : a;
    }
  }
}
}  // namespace

void World::Ode::check_clear(const World& w, const std::vector<dGeomID>& geoms, const std::string& what) const {
  ensure_ode_ready();
  ClearCheck check{&geoms, w.physics_.max_contacts};
  for (dGeomID g : geoms) dSpaceCollide2(g, reinterpret_cast<dGeomID>(top_space), &check, &clear_callback);
  if (check.worst > w.physics_.penetration_tolerance) {
    throw InterpenetrationError(what + " would interpenetrate " +
                                (owner_name(w, check.worst_geom) == "ground"
                                     ? std::string("the ground")
                                     : "'" + owner_name(w, check.worst_geom) + "'") +
                                " by " + fmt_m(check.worst * 1000.0) + " mm (tolerance " +
                                fmt_m(w.physics_.penetration_tolerance * 1000.0) + " mm): refused");
  }
}

void World::insert(const ObjectSpec& spec) {
  WorldEntry entry(*this);
  ensure_ode_ready();
  spec.validate();
  if (contains(spec.name)) throw std::invalid_argument("an object named '" + spec.name + "' already exists");
  auto obj = std::make_unique<Object>();
  obj->spec = spec;
  obj->slot = static_cast<int>(slots_.size());
  build_object(*obj);
  place_object(*obj);
  try {
    ode_->check_clear(*this, obj->geoms, "object '" + spec.name + "'");
  } catch (...) {
    destroy_object(*obj);
    throw;
  }
  by_name_[spec.name] = obj->slot;
  slots_.push_back(std::move(obj));
}

void World::remove(const std::string& name) {
  WorldEntry entry(*this);
  ensure_ode_ready();
  Object& obj = find(name);
  const int slot = obj.slot;
  destroy_object(obj);
  by_name_.erase(name);
  slots_[slot].reset();
}

Pose World::pose(const std::string& name) const {
  WorldEntry entry(*this);
  const Object& obj = find(name);
  if (!obj.body) return obj.spec.pose;
  const dReal* p = dBodyGetPosition(obj.body);
  const dReal* q = dBodyGetQuaternion(obj.body);
  Pose out;
  out.orientation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  out.position = Eigen::Vector3d(p[0], p[1], p[2]) - out.orientation * obj.com;
  return out;
}

ObjectInfo World::info(const std::string& name) const {
  WorldEntry entry(*this);
  const Object& obj = find(name);
  ObjectInfo info;
  info.spec = obj.spec;
  info.spec.pose = pose(name);
  info.velocity = velocity(name);
  info.centre_of_mass = info.spec.pose.apply(obj.com);
  info.mass = obj.body_mass;
  return info;
}

std::vector<ObjectInfo> World::objects() const {
  WorldEntry entry(*this);
  std::vector<ObjectInfo> out;
  for (const auto& o : slots_)
    if (o) out.push_back(info(o->spec.name));
  return out;
}

void World::set_pose(const std::string& name, const Pose& pose) {
  WorldEntry entry(*this);
  ensure_ode_ready();
  Object& obj = find(name);
  ObjectSpec probe = obj.spec;
  probe.pose = pose;
  probe.validate();
  const Pose old = obj.spec.pose;
  const Motion now = motion(obj);
  obj.spec.pose = pose;
  place_object(obj);
  try {
    ode_->check_clear(*this, obj.geoms, "moving object '" + name + "'");
  } catch (...) {
    obj.spec.pose = old;
    place_object(obj);
    restore_motion(obj, now);
    throw;
  }
}

void World::set_dimensions(const std::string& name, const Eigen::Vector3d& dims) {
  WorldEntry entry(*this);
  ensure_ode_ready();
  Object& obj = find(name);
  if (obj.spec.composite())
    throw std::invalid_argument("object '" + name + "' is composite (" + std::to_string(obj.spec.shapes.size()) +
                                " shapes): only basic objects' dimensions can be set");
  ObjectSpec next = obj.spec;
  next.shapes[0].dims = dims;
  next.validate();
  rebuild(obj, next, "resizing object '" + name + "'");
}

void World::rebuild(Object& obj, const ObjectSpec& next, const std::string& what) {
  // All or nothing: on any failure (ODE refusing the mass, an overlap) the old object is built again
  // with its home pose and velocity, so the world is as it was.
  const ObjectSpec old = obj.spec;
  const Twist twist = obj.home_twist;
  const Motion now = motion(obj);
  destroy_object(obj);
  try {
    obj.spec = next;
    build_object(obj);
    place_object(obj);
    ode_->check_clear(*this, obj.geoms, what);
  } catch (...) {
    destroy_object(obj);
    obj.spec = old;
    obj.home_twist = twist;
    build_object(obj);
    place_object(obj);
    restore_motion(obj, now);
    throw;
  }
}

World::Motion World::motion(const Object& obj) const {
  Motion m;
  m.wrench = obj.wrench;
  m.accumulated = obj.accumulated;
  if (obj.body) {
    m.body = body_dynamics(obj.body);
    m.enabled = dBodyIsEnabled(obj.body);
  }
  return m;
}

void World::restore_motion(Object& obj, const Motion& m) {
  obj.wrench = m.wrench;
  obj.accumulated = m.accumulated;
  if (obj.body && m.body) {
    set_body_dynamics(obj.body, *m.body);
    if (m.enabled)
      dBodyEnable(obj.body);
    else
      dBodyDisable(obj.body);
  }
}

void World::set_mass(const std::string& name, double mass) {
  if (!std::isfinite(mass) || mass < PhysicalBounds::min_mass || mass > PhysicalBounds::max_mass)
    throw std::invalid_argument("mass must be a finite number of kg in [0.001, 1e6], got " + fmt_m(mass));
  set_material(name, mass, 0.0);
}

void World::set_density(const std::string& name, double density) {
  if (!std::isfinite(density) || density < PhysicalBounds::min_density || density > PhysicalBounds::max_density)
    throw std::invalid_argument("density must be a finite number of kg/m^3 in [0.1, 1e5], got " + fmt_m(density));
  set_material(name, 0.0, density);
}

void World::set_material(const std::string& name, double mass, double density) {
  WorldEntry entry(*this);
  ensure_ode_ready();
  Object& obj = find(name);
  ObjectSpec next = obj.spec;  // ODE bodies take a new mass whole: rebuild with the same geometry and pose
  next.mass = mass;
  next.density = density;
  next.validate();
  rebuild(obj, next, "object '" + name + "'");
}

double World::mass(const std::string& name) const {
  WorldEntry entry(*this);
  return find(name).body_mass;
}

void World::set_velocity(const std::string& name, const Twist& twist) {
  WorldEntry entry(*this);
  Object& obj = find(name);
  if (!obj.body) throw std::invalid_argument("object '" + name + "' is fixed: it has no velocity to set");
  if (!twist.linear.allFinite() || !twist.angular.allFinite())
    throw std::invalid_argument("velocity must be finite (m/s, rad/s)");
  // Half the speeds at which a step calls the world unstable: an object set at the limit itself
  // (300 rad/s) crossed it by rounding on the next step, and every reset() then failed.
  constexpr double kSettableShare = 0.5;
  const double max_linear = kSettableShare * physics_.max_linear_speed;
  const double max_angular = kSettableShare * physics_.max_angular_speed;
  if (twist.linear.norm() > max_linear || twist.angular.norm() > max_angular)
    throw std::invalid_argument("velocity of object '" + name + "' must be at most " + fmt_m(max_linear) + " m/s and " +
                                fmt_m(max_angular) +
                                " rad/s (half the physics max_linear_speed and max_angular_speed, at which a step is "
                                "unstable), got " +
                                fmt_m(twist.linear.norm()) + " m/s and " + fmt_m(twist.angular.norm()) + " rad/s");
  obj.home_twist = twist;
  dBodySetLinearVel(obj.body, twist.linear.x(), twist.linear.y(), twist.linear.z());
  dBodySetAngularVel(obj.body, twist.angular.x(), twist.angular.y(), twist.angular.z());
}

Twist World::velocity(const std::string& name) const {
  WorldEntry entry(*this);
  const Object& obj = find(name);
  Twist t;
  if (!obj.body) return t;
  const dReal* l = dBodyGetLinearVel(obj.body);
  const dReal* a = dBodyGetAngularVel(obj.body);
  t.linear = Eigen::Vector3d(l[0], l[1], l[2]);
  t.angular = Eigen::Vector3d(a[0], a[1], a[2]);
  return t;
}

Wrench World::contact_wrench(const std::string& name) const {
  WorldEntry entry(*this);
  return find(name).wrench;
}

// ---------------------------------------------------------------- robot

Robot& World::robot() {
  if (!robot_) throw std::logic_error("this world has no robot (add a <robot> element)");
  return *robot_;
}

const Robot& World::robot() const { return const_cast<World*>(this)->robot(); }

void World::set_robot_start(const RobotStart& start) {
  WorldEntry entry(*this);
  if (!std::isfinite(start.x) || !std::isfinite(start.y) || !std::isfinite(start.yaw) ||
      std::max(std::abs(start.x), std::abs(start.y)) > PhysicalBounds::max_length)
    throw std::invalid_argument("robot start must be finite, within 1000 m of the origin (x, y in m, yaw in rad)");
  ensure_ode_ready();
  Robot& r = robot();
  const Robot::Snapshot now = r.snapshot();
  r.place(start);
  try {
    ode_->check_clear(*this, r.ode().geoms, "robot");
  } catch (...) {
    r.restore(now);
    throw;
  }
  robot_start_ = start;
}

WorldSpec World::spec() const {
  WorldEntry entry(*this);
  WorldSpec s;
  s.physics = physics_;
  if (robot_) s.robot = robot_start_;
  for (const auto& o : slots_)
    if (o) s.objects.push_back(o->spec);
  return s;
}

// ---------------------------------------------------------------- stepping

void World::Ode::near_callback(void* data, dGeomID a, dGeomID b) {
  if (dGeomIsSpace(a) || dGeomIsSpace(b)) {
    dSpaceCollide2(a, b, data, &Ode::near_callback);
    return;
  }
  World& w = *static_cast<World*>(data);
  w.ode_->collide_pair(w, a, b);
}

void World::Ode::static_callback(void* data, dGeomID a, dGeomID b) {
  if (dGeomIsSpace(a) || dGeomIsSpace(b)) {
    dSpaceCollide2(a, b, data, &Ode::static_callback);
    return;
  }
  if (dGeomGetBody(a) && dGeomGetBody(b)) return;  // only the static partners of a woken body
  World& w = *static_cast<World*>(data);
  w.ode_->collide_pair(w, a, b);
}

void World::Ode::collide_pair(World& w, dGeomID a, dGeomID b) {
  dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
  if (!ba && !bb) return;  // static against static
  if (ba == bb) return;    // parts of one composite
  const bool awake_a = ba && dBodyIsEnabled(ba), awake_b = bb && dBodyIsEnabled(bb);
  if (!awake_a && !awake_b) return;  // sleeping against sleeping or static: nothing moves
  for (dBodyID sleeper : {awake_a ? nullptr : ba, awake_b ? nullptr : bb})
    if (sleeper && std::find(woken.begin(), woken.end(), sleeper) == woken.end()) woken.push_back(sleeper);
  if (!ba) {  // keep the moving body first so body1 is never null
    std::swap(a, b);
    std::swap(ba, bb);
  }
  const auto* ta = static_cast<const GeomTag*>(dGeomGetData(a));
  const auto* tb = static_cast<const GeomTag*>(dGeomGetData(b));
  if (ta->kind == GeomTag::Robot && tb->kind == GeomTag::Robot) return;

  dContact contact[64];
  const int n = dCollide(a, b, w.physics_.max_contacts, &contact[0].geom, sizeof(dContact));
  if (n == 0) return;

  const double mu = std::sqrt(ta->friction * tb->friction);
  const GeomTag* wheel = ta->wheel ? ta : (tb->wheel ? tb : nullptr);
  const dGeomID wheel_geom = ta->wheel ? a : b;
  for (int i = 0; i < n; ++i) {
    dSurfaceParameters& s = contact[i].surface;
    s.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    s.soft_erp = w.physics_.contact_erp;
    s.soft_cfm = w.physics_.contact_cfm;
    s.mu = mu;
    if (wheel) {
      // Skid-steer wheels: mu along the rolling direction (axis x normal), a lower mu along the axis.
      const dReal* R = dGeomGetRotation(wheel_geom);
      const Eigen::Vector3d axis(R[2], R[6], R[10]);  // the cylinder's local z
      const dReal* nrm = contact[i].geom.normal;
      Eigen::Vector3d dir = axis.cross(Eigen::Vector3d(nrm[0], nrm[1], nrm[2]));
      if (dir.norm() > 1e-9) {
        dir.normalize();
        const GeomTag* other = (wheel == ta) ? tb : ta;
        s.mode |= dContactMu2 | dContactFDir1;
        s.mu = std::sqrt(w.robot_->description().wheel_friction * other->friction);
        s.mu2 = std::sqrt(w.robot_->description().wheel_lateral_friction * other->friction);
        contact[i].fdir1[0] = dir.x();
        contact[i].fdir1[1] = dir.y();
        contact[i].fdir1[2] = dir.z();
      }
    }
    dJointID j = dJointCreateContact(world, contact_group, &contact[i]);
    dJointAttach(j, ba, bb);
    // Record the contact's force on each object it involves, for contact_wrench().
    const Eigen::Vector3d point(contact[i].geom.pos[0], contact[i].geom.pos[1], contact[i].geom.pos[2]);
    if (ta->kind == GeomTag::Object || tb->kind == GeomTag::Object) {
      feedback.emplace_back();
      dJointFeedback* fb = &feedback.back();
      dJointSetFeedback(j, fb);
      if (ta->kind == GeomTag::Object) contacts.push_back({fb, ta->index, 1, point});
      if (tb->kind == GeomTag::Object) contacts.push_back({fb, tb->index, bb ? 2 : 0, point});
    }
  }
  if (w.robot_) {
    if (ta->kind == GeomTag::Robot && tb->kind == GeomTag::Object) w.robot_->note_touch(tb->index);
    if (tb->kind == GeomTag::Robot && ta->kind == GeomTag::Object) w.robot_->note_touch(ta->index);
  }
}

void World::substep() {
  ode_->contacts.clear();
  ode_->feedback.clear();
  if (robot_) robot_->before_substep();
  ode_->woken.clear();
  dSpaceCollide(ode_->top_space, this, &Ode::near_callback);     // ground, robot and objects against each other
  dSpaceCollide(ode_->object_space, this, &Ode::near_callback);  // objects among themselves
  // Bodies woken by a touch in this pass: awake now, with the contacts that their sleep skipped
  // (ground and fixed objects; sleeping neighbours wake at their own first touch).
  for (size_t i = 0; i < ode_->woken.size(); ++i) {
    dBodyEnable(ode_->woken[i]);
    for (dGeomID g = dBodyGetFirstGeom(ode_->woken[i]); g; g = dBodyGetNextGeom(g))
      dSpaceCollide2(g, reinterpret_cast<dGeomID>(ode_->top_space), this, &Ode::static_callback);
  }
  solve();
  // Contact forces the solver found, onto the objects they act on.
  for (const Ode::ContactRecord& c : ode_->contacts) {
    auto& obj = slots_[c.object];
    if (!obj) continue;
    const dJointFeedback& f = *c.feedback;
    Eigen::Vector3d force, torque;
    if (c.side == 1) {
      force = {f.f1[0], f.f1[1], f.f1[2]};
      torque = {f.t1[0], f.t1[1], f.t1[2]};
    } else if (c.side == 2) {
      force = {f.f2[0], f.f2[1], f.f2[2]};
      torque = {f.t2[0], f.t2[1], f.t2[2]};
    } else {  // a fixed object: the reaction to the force on the moving body, applied at the contact
      force = -Eigen::Vector3d(f.f1[0], f.f1[1], f.f1[2]);
      torque = (c.point - obj->spec.pose.apply(obj->com)).cross(force);
    }
    obj->accumulated.force += force;
    obj->accumulated.torque += torque;
  }
  dJointGroupEmpty(ode_->contact_group);
  time_ += physics_.dt();
  check_state();
  if (substep_observer_) substep_observer_();
}

namespace {
void touch_callback(void* data, dGeomID a, dGeomID b) {
  bool& touched = *static_cast<bool*>(data);
  if (touched) return;
  if (dGeomIsSpace(a) || dGeomIsSpace(b)) {
    dSpaceCollide2(a, b, data, &touch_callback);
    return;
  }
  dContactGeom contact;
  touched = dCollide(a, b, 1, &contact, sizeof(dContactGeom)) > 0;
}
}  // namespace

bool World::robot_touches_objects() const {
  bool touched = false;
  // Geom by geom, so that each one's bounding box is brought up to date against the objects' space.
  for (int i = 0, n = dSpaceGetNumGeoms(ode_->robot_space); i < n && !touched; ++i)
    dSpaceCollide2(dSpaceGetGeom(ode_->robot_space, i), reinterpret_cast<dGeomID>(ode_->object_space), &touched,
                   &touch_callback);
  return touched;
}

// ODE's quick-step reorders each island's constraints at random, islands one after another from one
// stream. Seeded once per world step, the robot's draws would still depend on how many other islands
// are awake (sleeping objects draw nothing) and on the draws of steps not simulated (a fast-forward).
// So the robot's island (every body joined to the robot's by hinges or contacts) is solved alone,
// from a seed of (physics seed, substep number), and then the other awake islands from another.
// Each body is integrated once per substep either way; the shortcuts then give the robot the draws
// of the full simulation.
void World::solve() {
  std::lock_guard<std::mutex> lock(g_solver_mutex);
  // One solver call over the awake bodies, its random order seeded by (physics seed, phase, substep).
  const auto quick_step = [&](std::uint64_t phase) {
    dRandSetSeed(static_cast<unsigned long>(
        mix64(mix64((static_cast<std::uint64_t>(physics_.seed) << 1) | phase) ^ solver_step_) & 0xffffffffULL));
    dWorldQuickStep(ode_->world, physics_.dt());
  };
  ++solver_step_;
  if (!robot_) {
    quick_step(0);
    return;
  }
  // The robot's island, as ODE's island search would find it: through enabled joints, whether the
  // body at the other end is awake or not (a joint wakes it).
  ode_->island.assign(robot_->ode().bodies.begin(), robot_->ode().bodies.end());
  for (size_t i = 0; i < ode_->island.size(); ++i) {
    const int n = dBodyGetNumJoints(ode_->island[i]);
    for (int k = 0; k < n; ++k) {
      const dJointID j = dBodyGetJoint(ode_->island[i], k);
      if (!dJointIsEnabled(j)) continue;
      for (int end = 0; end < 2; ++end) {
        const dBodyID b = dJointGetBody(j, end);
        if (b && std::find(ode_->island.begin(), ode_->island.end(), b) == ode_->island.end())
          ode_->island.push_back(b);
      }
    }
  }
  ode_->others.clear();
  for (const auto& o : slots_)
    if (o && o->body && dBodyIsEnabled(o->body) &&
        std::find(ode_->island.begin(), ode_->island.end(), o->body) == ode_->island.end())
      ode_->others.push_back(o->body);
  for (dBodyID b : ode_->others) dBodyDisable(b);
  quick_step(0);
  for (dBodyID b : ode_->others) dBodyEnable(b);
  if (ode_->others.empty()) return;
  // The island's awake bodies sit out the second call (the first woke every body it joins).
  ode_->island.erase(
      std::remove_if(ode_->island.begin(), ode_->island.end(), [](dBodyID b) { return !dBodyIsEnabled(b); }),
      ode_->island.end());
  for (dBodyID b : ode_->island) dBodyDisable(b);
  quick_step(1);
  for (dBodyID b : ode_->island) dBodyEnable(b);
}

void World::check_state() {
  auto check = [&](dBodyID b, const std::string& who) {
    const dReal* p = dBodyGetPosition(b);
    const dReal* q = dBodyGetQuaternion(b);
    const dReal* v = dBodyGetLinearVel(b);
    const dReal* w = dBodyGetAngularVel(b);
    std::string why;
    if (!finite3(p) || !std::isfinite(q[3]) || !finite3(q) || !finite3(v) || !finite3(w))
      why = "a non-finite state (NaN or Inf)";
    else if (norm3(v) > physics_.max_linear_speed)
      why = "linear speed " + fmt_m(norm3(v)) + " m/s (limit " + fmt_m(physics_.max_linear_speed) + ")";
    else if (norm3(w) > physics_.max_angular_speed)
      why = "angular speed " + fmt_m(norm3(w)) + " rad/s (limit " + fmt_m(physics_.max_angular_speed) + ")";
    if (!why.empty())
      throw SimulationError("simulation became unstable at t = " + fmt_m(time_) + " s: " + who + " has " + why +
                            "; call reset() before stepping again");
  };
  if (robot_)
    for (dBodyID b : robot_->ode().bodies) check(b, "the robot");
  for (const auto& o : slots_)
    if (o && o->body) check(o->body, "object '" + o->spec.name + "'");
}

void World::step(int control_steps) {
  if (control_steps < 0) throw std::invalid_argument("control_steps must be >= 0");
  WorldEntry entry(*this);
  if (broken_)
    throw SimulationError("the world is broken (" + broken_reason_ + "); call reset() before stepping again");
  ensure_ode_ready();
  try {
    for (int k = 0; k < control_steps; ++k) {
      for (auto& o : slots_)
        if (o) o->accumulated = Wrench{};
      for (int s = 0; s < physics_.substeps; ++s) substep();
      for (auto& o : slots_) {
        if (!o) continue;
        o->wrench.force = o->accumulated.force / physics_.substeps;
        o->wrench.torque = o->accumulated.torque / physics_.substeps;
      }
    }
  } catch (const std::exception& e) {
    dJointGroupEmpty(ode_->contact_group);
    broken_ = true;
    broken_reason_ = e.what();
    throw;
  }
}

void World::sleep_objects_at_rest() {
  for (auto& o : slots_) {
    if (!o || !o->body) continue;
    if (norm3(dBodyGetLinearVel(o->body)) < 1e-9 && norm3(dBodyGetAngularVel(o->body)) < 1e-9) dBodyDisable(o->body);
  }
}

void World::wake_objects() {
  for (auto& o : slots_)
    if (o && o->body) dBodyEnable(o->body);
}

int World::sleeping_objects() const {
  int n = 0;
  for (const auto& o : slots_) n += o && o->body && !dBodyIsEnabled(o->body);
  return n;
}

// What World::state holds: each slot's object (by name, to check it is still the same one) and its
// motion, the robot's snapshot, the clock and the solver's substep number.
struct WorldStateData {
  std::vector<std::string> names;  // per slot; "" for a removed slot
  std::vector<World::Motion> motions;
  std::optional<Robot::Snapshot> robot;
  double time = 0.0;
  std::uint64_t solver_step = 0;
};

double WorldState::time() const {
  if (!data_) throw std::invalid_argument("an empty WorldState (not taken by World.state())");
  return data_->time;
}

WorldState World::state() const {
  WorldEntry entry(*this);
  auto d = std::make_shared<WorldStateData>();
  for (const auto& o : slots_) {
    d->names.push_back(o ? o->spec.name : "");
    d->motions.push_back(o ? motion(*o) : Motion{});
  }
  if (robot_) d->robot = robot_->snapshot();
  d->time = time_;
  d->solver_step = solver_step_;
  WorldState s;
  s.data_ = std::move(d);
  return s;
}

void World::restore_state(const WorldState& state) {
  WorldEntry entry(*this);
  if (!state.data_) throw std::invalid_argument("an empty WorldState: take one with World.state()");
  const WorldStateData& d = *state.data_;
  bool same = d.names.size() == slots_.size() && d.robot.has_value() == (robot_ != nullptr);
  for (size_t i = 0; same && i < slots_.size(); ++i) same = d.names[i] == (slots_[i] ? slots_[i]->spec.name : "");
  if (same && robot_) same = d.robot->bodies.size() == robot_->ode().bodies.size();
  if (!same)
    throw std::invalid_argument(
        "the state was taken of another world, or of this one before an object was inserted or removed");
  ensure_ode_ready();
  dJointGroupEmpty(ode_->contact_group);
  ode_->contacts.clear();
  ode_->feedback.clear();
  for (size_t i = 0; i < slots_.size(); ++i)
    if (slots_[i]) restore_motion(*slots_[i], d.motions[i]);
  if (robot_) robot_->restore(*d.robot);
  time_ = d.time;
  solver_step_ = d.solver_step;
  broken_ = false;
  broken_reason_.clear();
}

void World::reset() {
  WorldEntry entry(*this);
  ensure_ode_ready();
  dJointGroupEmpty(ode_->contact_group);
  ode_->contacts.clear();
  ode_->feedback.clear();
  for (auto& o : slots_)
    if (o) place_object(*o);
  if (robot_) robot_->restore_home();
  solver_step_ = 0;
  time_ = 0.0;
  broken_ = false;
  broken_reason_.clear();
}

}  // namespace afford
