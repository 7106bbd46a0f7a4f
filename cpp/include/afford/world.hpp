#pragma once
// The simulated world: ODE world and collision spaces, ground plane, contact model, objects,
// fixed-step stepping and the supervisor API for changing all of it on the fly. The physics
// engine's own state lives in World::Ode (cpp/src/world_ode.hpp), which only the core's sources see.
#include <Eigen/Core>
#include <array>
#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "afford/dynamics.hpp"
#include "afford/robot_description.hpp"
#include "afford/shapes.hpp"

namespace afford {

class Robot;
class World;

// Marks a World as in use by the calling thread for the scope of one public call that steps,
// changes, scans or reads it. The same thread may nest entries (perform() steps the world);
// another thread gets std::logic_error, so that concurrent calls from Python (the GIL is released
// while stepping and scanning) never race inside ODE.
class WorldEntry {
 public:
  explicit WorldEntry(const World& world);
  ~WorldEntry();
  WorldEntry(const WorldEntry&) = delete;
  WorldEntry& operator=(const WorldEntry&) = delete;

 private:
  const World& w_;
};

// Physics parameters of a world. Defaults are documented in worlds/README.md.
struct PhysicsConfig {
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};  // m/s^2, world frame
  double control_step = 0.08;                // s; one behaviour step of the thesis (Table 5.1)
  int substeps = 8;                          // ODE steps per control step (10 ms each by default)
  int solver_iterations = 30;                // dWorldQuickStep iterations
  double erp = 0.2;                          // joint error reduction
  double cfm = 1e-6;                         // joint constraint force mixing
  double contact_erp = 0.3;                  // contact softness (dContactSoftERP)
  double contact_cfm = 1e-5;                 // contact softness (dContactSoftCFM)
  double ground_friction = 0.6;              // Coulomb mu of the ground plane
  int max_contacts = 8;                      // contact points per geom pair
  double penetration_tolerance = 0.001;      // m; deeper overlap on insert/move is refused
  double max_linear_speed = 30.0;            // m/s; faster is an exploding state
  double max_angular_speed = 300.0;          // rad/s; faster is an exploding state
  std::uint32_t seed = 0;                    // seed of ODE's solver constraint reordering (see World::solve)

  // Throws std::invalid_argument naming the first field out of range.
  void validate() const;
  // Substep length in seconds.
  double dt() const { return control_step / substeps; }
};

// The physical description of an object: one primitive (basic) or several rigidly joined (composite).
struct ObjectSpec {
  std::string name;                      // unique within a world
  std::string label;                     // free text for reports ("sphere", "lying-cylinder"); never read by physics
  std::vector<Shape> shapes;             // offsets in the object frame
  Pose pose;                             // object frame in the world frame
  double mass = 0.0;                     // kg; exactly one of mass and density is > 0
  double density = 0.0;                  // kg/m^3
  double friction = 0.6;                 // Coulomb mu; a pair's mu is the geometric mean of both
  bool fixed = false;                    // attached to the world (no body) or portable
  Eigen::Vector3d color{0.6, 0.6, 0.6};  // RGB in [0, 1], for pictures

  // Throws std::invalid_argument naming the object and what was expected.
  void validate() const;
  // True when made of more than one primitive.
  bool composite() const { return shapes.size() > 1; }
  // Sum of the shapes' volumes (m^3); composites may overlap, which this does not subtract.
  double volume() const;
};

// A whole world as data: what the XML format holds and what World is built from.
struct WorldSpec {
  PhysicsConfig physics;
  std::optional<RobotStart> robot;  // no robot when empty
  std::vector<ObjectSpec> objects;
};

// Force (N) and torque (N m, about the object's centre of mass) that contacts applied to an object,
// averaged over the last control step; world frame.
struct Wrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
};

// What the supervisor reports of one object.
struct ObjectInfo {
  ObjectSpec spec;                                           // with the current pose, dimensions and mass
  Twist velocity;                                            // zero for fixed objects
  Eigen::Vector3d centre_of_mass = Eigen::Vector3d::Zero();  // world frame
  double mass = 0.0;                                         // kg, as the body has it (World::mass)
};

struct WorldStateData;
// Everything that moves in a World at one instant (World::state): opaque, restored by
// World::restore_state into the world it came from.
class WorldState {
 public:
  WorldState() = default;
  // Simulated seconds of the world when the state was taken.
  double time() const;

 private:
  friend class World;
  std::shared_ptr<const WorldStateData> data_;
};

// An ODE world with a ground plane at z = 0, objects and at most one robot.
// Not copyable. One thread at a time may use a World: a second thread calling any public method
// while the first is inside one (step, reset, an edit, a query, a scan, a behaviour) gets
// std::logic_error, not a race. Every edit applies whole or throws leaving the world as it was,
// and reset() always returns to the last home state set through this API.
class World {
 public:
  // Builds the world; throws WorldFormatError-compatible std::invalid_argument or InterpenetrationError.
  explicit World(const WorldSpec& spec = {}, const RobotDescription& robot = RobotDescription::kurt3d());
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // --- stepping ---
  // Advances by n control steps of physics().control_step seconds, each split into substeps.
  // Throws SimulationError on a non-finite or exploding state; the world must then be reset().
  void step(int control_steps = 1);
  // Restores the robot and every object to its home state (the state last set through this API),
  // clears contacts and the time; bit-identical to the state the world had when that home was set.
  void reset();
  // Everything that moves now: every body's state (sleeping or not), the robot's motors, scanner
  // servo and touches, the contact wrenches, the time and the solver's substep number. Restoring it
  // makes the world step on exactly as it would have from here: a behaviour tried and undone.
  WorldState state() const;
  // Puts a state of this world back, bit for bit. Throws std::invalid_argument when the state is
  // empty or the world's objects are no longer those it was taken with (an insert or remove since).
  void restore_state(const WorldState& state);
  // Simulated seconds since construction or the last reset().
  double time() const { return time_; }
  const PhysicsConfig& physics() const { return physics_; }

  // --- supervisor: objects ---
  // Inserts an object; throws InterpenetrationError naming both bodies when it would overlap another.
  void insert(const ObjectSpec& spec);
  // Deletes an object by name; throws std::out_of_range naming it when absent.
  void remove(const std::string& name);
  bool contains(const std::string& name) const;
  // Object names in insertion order.
  std::vector<std::string> names() const;
  ObjectInfo info(const std::string& name) const;
  std::vector<ObjectInfo> objects() const;
  // Moves an object (and makes that its home); refused like insert() when it would overlap.
  void set_pose(const std::string& name, const Pose& pose);
  Pose pose(const std::string& name) const;
  // Changes the dims of a basic object's primitive (see Shape); mass is kept if it was given,
  // otherwise recomputed from density. Refused when the new size would overlap another body.
  void set_dimensions(const std::string& name, const Eigen::Vector3d& dims);
  // Sets total mass (kg), keeping the volume: density follows.
  void set_mass(const std::string& name, double mass);
  // Sets density (kg/m^3), keeping the volume: mass follows.
  void set_density(const std::string& name, double density);
  double mass(const std::string& name) const;
  // Sets an object's velocity (and makes it part of its home state). Fixed objects refuse, and so
  // does a speed over half of physics().max_linear_speed or max_angular_speed (at which a step
  // calls the state exploding: a speed set at the limit crossed it on the next step).
  void set_velocity(const std::string& name, const Twist& twist);
  Twist velocity(const std::string& name) const;
  // Contact force and torque on an object over the last control step.
  Wrench contact_wrench(const std::string& name) const;

  // --- the robot ---
  bool has_robot() const { return robot_ != nullptr; }
  // Throws std::logic_error when the world has no robot.
  Robot& robot();
  const Robot& robot() const;
  // Places the robot on the ground (and makes that its home). Refused when it would overlap.
  void set_robot_start(const RobotStart& start);
  RobotStart robot_start() const { return robot_start_; }

  // Sleeping: objects at rest (speed below 1e-9) stop being simulated, so their ground contacts cost
  // nothing, until something awake touches them; then they wake within that substep, with their
  // contacts. A shortcut for behaviours (see Shortcuts); reset() and wake_objects() end it.
  void sleep_objects_at_rest();
  void wake_objects();
  // Objects asleep now.
  int sleeping_objects() const;

  // The world as data (current poses and dimensions; robot start as last set).
  WorldSpec spec() const;

  // --- for the core's own modules (robot, scanner) ---
  // Numbers the solver's substeps from `substep` on: the seed of each substep's constraint order is a
  // function of (physics().seed, this number) alone. reset() sets 0; Robot::perform numbers each
  // behaviour's substeps from its start, so an outcome depends on the state it starts from only.
  void set_solver_step(std::uint64_t substep) { solver_step_ = substep; }
  std::uint64_t solver_step() const { return solver_step_; }
  // Called after every substep (the robot's calibration records its bodies there); empty: nothing.
  void set_substep_observer(std::function<void()> observer) { substep_observer_ = std::move(observer); }
  // Whether a robot solid touches an object as they stand now (the contact test of a substep).
  bool robot_touches_objects() const;
  // The ODE world, its collision spaces and the contact state of a substep (cpp/src/world_ode.hpp).
  struct Ode;
  Ode& ode() const { return *ode_; }
  // What a geom belongs to, set through dGeomSetData on every geom the world creates.
  struct GeomTag {
    enum Kind { Ground, Robot, Object } kind;
    int index;        // object slot for Object, robot part for Robot
    bool wheel;       // robot wheels get anisotropic friction
    double friction;  // Coulomb mu of this geom
  };
  // Name of the object in a slot (GeomTag::index); "?" once it was removed.
  std::string slot_name(int slot) const;
  // Centre of mass of the object in a slot now (world frame, m).
  Eigen::Vector3d slot_position(int slot) const;
  // A tag owned by the world, stable for its lifetime.
  GeomTag* make_tag(GeomTag tag);

 private:
  struct Object;

  void destroy();
  // Sets mass or density (the other 0) and rebuilds the body.
  void set_material(const std::string& name, double mass, double density);
  // Rebuilds an object as `next` (validated); on any failure, rebuilds it as it was and rethrows.
  void rebuild(Object& obj, const ObjectSpec& next, const std::string& what);
  // An object's motion now (body state, contact wrenches), which a refused edit puts back.
  struct Motion {
    std::optional<BodyDynamics> body;
    bool enabled = true;
    Wrench wrench, accumulated;
  };
  Motion motion(const Object& obj) const;
  void restore_motion(Object& obj, const Motion& m);
  void substep();
  // One solver call per substep for the robot's island and one for every other awake island.
  void solve();
  void check_state();
  Object& find(const std::string& name);
  const Object& find(const std::string& name) const;
  void build_object(Object& obj);
  void destroy_object(Object& obj);
  void place_object(Object& obj);

  PhysicsConfig physics_;
  std::unique_ptr<Ode> ode_;
  std::deque<GeomTag> tags_;
  std::vector<std::unique_ptr<Object>> slots_;  // insertion order; removed objects leave nullptr
  std::unordered_map<std::string, int> by_name_;
  std::unique_ptr<Robot> robot_;
  RobotStart robot_start_;
  std::uint64_t solver_step_ = 0;  // substeps numbered for the solver's seeds; see set_solver_step
  std::function<void()> substep_observer_;
  double time_ = 0.0;
  bool broken_ = false;
  mutable std::atomic<int> busy_{0};  // depth of the calling thread's nested entries; see WorldEntry
  mutable std::atomic<const void*> owner_{nullptr};
  friend class WorldEntry;
  friend struct WorldStateData;
  std::string broken_reason_;
};

}  // namespace afford
