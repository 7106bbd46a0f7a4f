#include "afford/robot.hpp"
#include "afford/world.hpp"
#include "afford/world_xml.hpp"
#include "bindings.hpp"

namespace afford::bindings {

void DeclareWorld(py::module_& m) {
  py::class_<PhysicsConfig>(m, "PhysicsConfig", "Physics parameters of a world (SI units); see worlds/README.md.");
  py::class_<ObjectSpec>(m, "ObjectSpec", "An object as data: one primitive (basic) or several (composite).");
  py::class_<RobotStart>(m, "RobotStart", "The robot's start on the ground: x, y (m), yaw (rad).");
  py::class_<WorldSpec>(m, "WorldSpec", "A whole world as data; what the XML format holds.");
  py::class_<Twist>(m, "Twist", "Linear (m/s) and angular (rad/s) velocity, world frame.");
  py::class_<Wrench>(m, "Wrench", "Contact force (N) and torque (N m, about the centre of mass), world frame.");
  py::class_<ObjectInfo>(m, "ObjectInfo", "What the supervisor reports of an object.");
  py::class_<WorldState>(m, "WorldState",
                         "Everything that moves in a World at one instant (World.state); opaque, for restore_state.");
  py::class_<World>(m, "World",
                    "An ODE world: ground plane at z = 0, objects, at most one robot, and the supervisor API. "
                    "Use one World from one thread at a time.");
}

void BindWorld(py::module_& m) {
  declared<PhysicsConfig>(m, "PhysicsConfig")
      .def(py::init<>())
      .def_readwrite("gravity", &PhysicsConfig::gravity, "m/s^2, world frame")
      .def_readwrite("control_step", &PhysicsConfig::control_step, "s; one behaviour step (80 ms)")
      .def_readwrite("substeps", &PhysicsConfig::substeps, "ODE steps per control step")
      .def_readwrite("solver_iterations", &PhysicsConfig::solver_iterations)
      .def_readwrite("erp", &PhysicsConfig::erp)
      .def_readwrite("cfm", &PhysicsConfig::cfm)
      .def_readwrite("contact_erp", &PhysicsConfig::contact_erp)
      .def_readwrite("contact_cfm", &PhysicsConfig::contact_cfm)
      .def_readwrite("ground_friction", &PhysicsConfig::ground_friction)
      .def_readwrite("max_contacts", &PhysicsConfig::max_contacts)
      .def_readwrite("penetration_tolerance", &PhysicsConfig::penetration_tolerance, "m")
      .def_readwrite("max_linear_speed", &PhysicsConfig::max_linear_speed, "m/s")
      .def_readwrite("max_angular_speed", &PhysicsConfig::max_angular_speed, "rad/s")
      .def_readwrite("seed", &PhysicsConfig::seed)
      .def_property_readonly("dt", &PhysicsConfig::dt, "Substep length in seconds.")
      .def("validate", &PhysicsConfig::validate);

  declared<ObjectSpec>(m, "ObjectSpec")
      .def(py::init<>())
      .def_readwrite("name", &ObjectSpec::name)
      .def_readwrite("label", &ObjectSpec::label, "Free text for reports; never read by physics.")
      .def_readwrite("shapes", &ObjectSpec::shapes, "Primitives in the object frame (assign a new list to change).")
      .def_readwrite("pose", &ObjectSpec::pose)
      .def_readwrite("mass", &ObjectSpec::mass, "kg; exactly one of mass and density is > 0")
      .def_readwrite("density", &ObjectSpec::density, "kg/m^3")
      .def_readwrite("friction", &ObjectSpec::friction, "Coulomb mu")
      .def_readwrite("fixed", &ObjectSpec::fixed, "Attached to the world, or portable.")
      .def_readwrite("color", &ObjectSpec::color, "RGB in [0, 1]")
      .def_property_readonly("composite", &ObjectSpec::composite)
      .def("volume", &ObjectSpec::volume, "Sum of the shapes' volumes in m^3.")
      .def("validate", &ObjectSpec::validate)
      .def("__repr__", [](const ObjectSpec& o) {
        return "ObjectSpec(name='" + o.name + "', label='" + o.label + "', shapes=" + std::to_string(o.shapes.size()) +
               ", fixed=" + (o.fixed ? "True" : "False") + ")";
      });

  declared<RobotStart>(m, "RobotStart")
      .def(py::init([](double x, double y, double yaw) {
             return RobotStart{x, y, yaw};
           }),
           py::arg("x") = 0.0, py::arg("y") = 0.0, py::arg("yaw") = 0.0)
      .def_readwrite("x", &RobotStart::x)
      .def_readwrite("y", &RobotStart::y)
      .def_readwrite("yaw", &RobotStart::yaw);

  declared<WorldSpec>(m, "WorldSpec")
      .def(py::init([](const PhysicsConfig& physics, std::optional<RobotStart> robot, std::vector<ObjectSpec> objects) {
             return WorldSpec{physics, robot, std::move(objects)};
           }),
           py::arg_v("physics", PhysicsConfig{}, "PhysicsConfig()"), py::arg("robot") = std::nullopt,
           py::arg_v("objects", std::vector<ObjectSpec>{}, "[]"))
      .def_readwrite("physics", &WorldSpec::physics)
      .def_readwrite("robot", &WorldSpec::robot)
      .def_readwrite("objects", &WorldSpec::objects);

  declared<Twist>(m, "Twist")
      .def(py::init([](const Eigen::Vector3d& l, const Eigen::Vector3d& a) {
             return Twist{l, a};
           }),
           py::arg_v("linear", Eigen::Vector3d::Zero(), "(0.0, 0.0, 0.0)"),
           py::arg_v("angular", Eigen::Vector3d::Zero(), "(0.0, 0.0, 0.0)"))
      .def_readwrite("linear", &Twist::linear)
      .def_readwrite("angular", &Twist::angular);

  declared<Wrench>(m, "Wrench")
      .def(py::init<>())
      .def_readwrite("force", &Wrench::force)
      .def_readwrite("torque", &Wrench::torque);

  declared<ObjectInfo>(m, "ObjectInfo")
      .def_readonly("spec", &ObjectInfo::spec, "With the current pose.")
      .def_readonly("velocity", &ObjectInfo::velocity)
      .def_readonly("centre_of_mass", &ObjectInfo::centre_of_mass)
      .def_property_readonly("name", [](const ObjectInfo& i) { return i.spec.name; })
      .def_property_readonly("pose", [](const ObjectInfo& i) { return i.spec.pose; })
      .def_readonly("mass", &ObjectInfo::mass, "kg, as the body has it (World.mass)");

  using release = py::call_guard<py::gil_scoped_release>;
  declared<WorldState>(m, "WorldState")
      .def_property_readonly("time", &WorldState::time, "Simulated seconds of the world when the state was taken.");
  declared<World>(m, "World")
      .def(py::init<const WorldSpec&, const RobotDescription&>(), py::arg_v("spec", WorldSpec{}, "WorldSpec()"),
           py::arg_v("robot", RobotDescription::kurt3d(), "RobotDescription.kurt3d()"))
      .def_static(
          "load",
          [](const std::string& path, const RobotDescription& robot) {
            return std::make_unique<World>(load_world_xml(path), robot);
          },
          py::arg("path"), py::arg_v("robot", RobotDescription::kurt3d(), "RobotDescription.kurt3d()"),
          "Builds a world from an XML file.")
      .def("step", &World::step, py::arg("control_steps") = 1, release(),
           "Advances by control steps of physics.control_step seconds.")
      .def("reset", &World::reset, release(), "Robot and objects back to their home state, bit for bit.")
      .def("state", &World::state, "Everything that moves now, for restore_state (try a behaviour, then undo it).")
      .def("restore_state", &World::restore_state, py::arg("state"), release(),
           "Puts a state of this world back bit for bit; ValueError for another world's or an empty state.")
      .def("sleep_objects_at_rest", &World::sleep_objects_at_rest,
           "Objects at rest stop being simulated until something awake touches them.")
      .def("wake_objects", &World::wake_objects)
      .def_property_readonly("sleeping_objects", &World::sleeping_objects)
      .def_property_readonly("time", &World::time, "Simulated seconds since construction or reset().")
      .def_property_readonly("physics", &World::physics)
      .def("insert", &World::insert, py::arg("spec"), "Inserts an object; InterpenetrationError if it overlaps.")
      .def("remove", &World::remove, py::arg("name"))
      .def("__contains__", &World::contains, py::arg("name"))
      .def("names", &World::names, "Object names in insertion order.")
      .def("info", &World::info, py::arg("name"))
      .def("objects", &World::objects, "Every object with type, dimensions, pose and mass.")
      .def("set_pose", &World::set_pose, py::arg("name"), py::arg("pose"))
      .def("pose", &World::pose, py::arg("name"))
      .def("set_dimensions", &World::set_dimensions, py::arg("name"), py::arg("dims"))
      .def("set_mass", &World::set_mass, py::arg("name"), py::arg("mass"))
      .def("set_density", &World::set_density, py::arg("name"), py::arg("density"))
      .def("mass", &World::mass, py::arg("name"))
      .def("set_velocity", &World::set_velocity, py::arg("name"), py::arg("twist"))
      .def("velocity", &World::velocity, py::arg("name"))
      .def("contact_wrench", &World::contact_wrench, py::arg("name"))
      .def_property_readonly("has_robot", &World::has_robot)
      .def_property_readonly("robot", py::overload_cast<>(&World::robot), py::return_value_policy::reference_internal)
      .def("set_robot_start", &World::set_robot_start, py::arg("start"))
      .def_property_readonly("robot_start", &World::robot_start)
      .def("spec", &World::spec, "The world as data (home poses).");

  auto physics = declared<PhysicsConfig>(m, "PhysicsConfig");
  def_equality(physics);
  auto object = declared<ObjectSpec>(m, "ObjectSpec");
  def_equality(object);
  auto world_spec = declared<WorldSpec>(m, "WorldSpec");
  def_equality(world_spec);
}

}  // namespace afford::bindings
