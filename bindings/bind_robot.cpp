#include "afford/behaviours.hpp"
#include "afford/robot.hpp"
#include "afford/robot_description.hpp"
#include "afford/scanner.hpp"
#include "afford/world.hpp"
#include "bindings.hpp"

namespace afford::bindings {
namespace {
// The names of a struct's fields, from its for_each_field table, in order.
template <class T>
py::tuple field_names() {
  py::list names;
  T::for_each_field([&](const char* name, auto) { names.append(name); });
  return py::tuple(names);
}
}  // namespace

void DeclareRobot(py::module_& m) {
  py::class_<RoundedPrism>(m, "RoundedPrism", "A box with rounded vertical edges (two crossed boxes, four cylinders).");
  py::class_<RobotDescription>(m, "RobotDescription", "Every dimension (m), mass (kg) and motor limit of the robot.");
  py::class_<Behaviour>(m, "Behaviour", "An open-loop behaviour: wheel rim speeds (m/s) held for steps of 80 ms.");
  py::class_<SuccessCriterion>(
      m, "SuccessCriterion",
      "Required displacement in the start frame (m, y left): longitudinal >= "
      "min_longitudinal and, if min_lateral != 0, lateral*sign(min_lateral) >= abs(min_lateral).");
  py::class_<Outcome>(m, "Outcome", "What a behaviour produced; displacement in the start frame (x forward, y left).");
  py::class_<Shortcuts>(m, "Shortcuts",
                        "Ways to reach a behaviour's outcome with less simulation; all off by default. "
                        "Shortcuts.all() turns every one on.");
  py::class_<Robot>(m, "Robot", "The robot inside a World (owned by it).");
  py::class_<Robot::Part>(m, "RobotPart",
                          "One of the robot's solids: its part and its primitive, placed in the world.");
}

void BindRobot(py::module_& m) {
  m.attr("STAYED_PUT") = py::float_(kStayedPut);
  auto prism = declared<RoundedPrism>(m, "RoundedPrism");
  prism.def(py::init<>());
  prism.def_property_readonly_static(
      "FIELDS", [](const py::object&) { return field_names<RoundedPrism>(); }, "Every field's name, in order.");
  RoundedPrism::for_each_field([&](const char* name, auto member) { prism.def_readwrite(name, member); });
  prism.def(py::pickle(
      [](const RoundedPrism& p) {
        py::tuple t(6);
        int i = 0;
        RoundedPrism::for_each_field([&](const char*, auto member) { t[i++] = p.*member; });
        return t;
      },
      [](const py::tuple& t) {
        RoundedPrism p;
        int i = 0, n = 0;
        RoundedPrism::for_each_field([&](const char*, auto) { ++n; });
        if (static_cast<int>(t.size()) != n)
          throw std::invalid_argument("RoundedPrism state must hold " + std::to_string(n) + " numbers");
        RoundedPrism::for_each_field([&](const char*, auto member) { p.*member = t[i++].cast<double>(); });
        return p;
      }));
  auto robot = declared<RobotDescription>(m, "RobotDescription");
  robot.def(py::init<>())
      .def_static("kurt3d", &RobotDescription::kurt3d, "Kurt3D: 45 x 33 x 47 cm, 22.6 kg, 90 W motors.")
      .def("scaled", &RobotDescription::scaled, py::arg("sx"), py::arg("sy"), py::arg("sz"))
      .def("validate", &RobotDescription::validate)
      .def("total_mass", &RobotDescription::total_mass)
      .def("extent", &RobotDescription::extent, "Length, width, height in metres.")
      .def("footprint", &RobotDescription::footprint,
           "Length and width (m) of the ground rectangle the robot covers, centred on its frame's origin.")
      .def("side_torque_at", &RobotDescription::side_torque_at, py::arg("rim_speed"))
      .def_property_readonly_static(
          "FIELDS", [](const py::object&) { return field_names<RobotDescription>(); },
          "Every field's name, in order (what pickling and provenance read).");
  RobotDescription::for_each_field([&](const char* name, auto member) { robot.def_readwrite(name, member); });
  // Pickled field by field (as a dict), so that process pools and Dask workers get the very robot
  // the caller built.
  robot.def(py::pickle(
      [](const RobotDescription& d) {
        py::dict state;
        RobotDescription::for_each_field([&](const char* name, auto member) { state[name] = py::cast(d.*member); });
        return state;
      },
      [](const py::dict& state) {
        RobotDescription d;
        RobotDescription::for_each_field([&](const char* name, auto member) {
          if (!state.contains(name)) throw std::invalid_argument(std::string("RobotDescription state lacks ") + name);
          d.*member = state[name].cast<std::remove_reference_t<decltype(d.*member)>>();
        });
        return d;
      }));
  declared<Robot::Part>(m, "RobotPart")
      .def_readonly("part", &Robot::Part::part, "'body', 'wheel' or 'scanner'")
      .def_readonly("shape", &Robot::Part::shape, "the primitive; its offset is its pose in the world frame");
  declared<Behaviour>(m, "Behaviour")
      .def(py::init([](std::string name, double v_left, double v_right, int steps) {
             return Behaviour{std::move(name), v_left, v_right, steps, 0.0, 0.0};
           }),
           py::arg("name"), py::arg("v_left"), py::arg("v_right"), py::arg("steps"))
      .def_readonly("name", &Behaviour::name)
      .def_readonly("v_left", &Behaviour::v_left)
      .def_readonly("v_right", &Behaviour::v_right)
      .def_readonly("steps", &Behaviour::steps)
      .def_readonly("thesis_d1", &Behaviour::thesis_d1, "Table 5.1's d1 (m).")
      .def_readonly("thesis_d2", &Behaviour::thesis_d2, "Table 5.1's d2 (m), thesis sign: negative = left.")
      .def("__repr__", [](const Behaviour& b) { return "Behaviour('" + b.name + "')"; });
  m.def("table_5_1", &table_5_1, "The seven behaviours of Table 5.1, turn-sharp-left ... turn-sharp-right.");
  m.def("behaviour_named", &behaviour_named, py::arg("name"));

  declared<SuccessCriterion>(m, "SuccessCriterion")
      .def(py::init([](double lon, double lat) {
             return SuccessCriterion{lon, lat};
           }),
           py::arg("min_longitudinal"), py::arg("min_lateral"))
      .def_readwrite("min_longitudinal", &SuccessCriterion::min_longitudinal)
      .def_readwrite("min_lateral", &SuccessCriterion::min_lateral)
      .def("met", &SuccessCriterion::met, py::arg("longitudinal"), py::arg("lateral"));

  declared<Outcome>(m, "Outcome")
      .def_readonly("behaviour", &Outcome::behaviour)
      .def_readonly("longitudinal", &Outcome::longitudinal, "m")
      .def_readonly("lateral", &Outcome::lateral, "m, left positive")
      .def_readonly("heading_change", &Outcome::heading_change, "rad, counter-clockwise positive")
      .def_readonly("final_pose", &Outcome::final_pose)
      .def_property_readonly(
          "path",
          [](const Outcome& o) {
            Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> m(o.path.size(), 3);
            for (size_t i = 0; i < o.path.size(); ++i) m.row(i) = o.path[i].transpose();
            return m;
          },
          "The robot's (x, y, yaw) in the world frame (m, rad) at the start, then after each control step; shape "
          "(steps + 1, 3).")
      .def_readonly("touched", &Outcome::touched, "Objects touched, in first-touch order.")
      .def_readonly("touching_at_end", &Outcome::touching_at_end,
                    "Objects touched in the behaviour's last simulated control step (in contact as it ended), in "
                    "first-touch order; empty when nothing was simulated.")
      .def_readonly("touched_moved", &Outcome::touched_moved,
                    "m each touched object's centre of mass moved from its first touch to the end, in touched order.")
      .def_readonly("blocking_contact", &Outcome::blocking_contact,
                    "Whether a touched object stayed put (moved less than STAYED_PUT m): decided by physics alone.")
      .def_readonly("success", &Outcome::success)
      .def_readonly("duration", &Outcome::duration, "s")
      .def_readonly("simulated_steps", &Outcome::simulated_steps, "control steps actually simulated")
      .def_readonly("shortcut", &Outcome::shortcut, "'' (simulated to the end), 'clear', 'stalled' or 'unreachable'")
      .def_readonly("robot_poses", &Outcome::robot_poses,
                    "With perform(record=True): the robot frame's pose at the start and after each control step.")
      .def_property_readonly(
          "object_poses",
          [](const Outcome& o) {
            py::dict d;
            for (const auto& [name, poses] : o.object_poses) d[py::str(name)] = py::cast(poses);
            return d;
          },
          "With perform(record=True): each portable object that moved, by name, its pose at the same instants.")
      .def("__repr__", [](const Outcome& o) {
        return "Outcome('" + o.behaviour + "', longitudinal=" + std::to_string(o.longitudinal) +
               ", lateral=" + std::to_string(o.lateral) + ", success=" + (o.success ? "True" : "False") + ")";
      });

  using release = py::call_guard<py::gil_scoped_release>;
  declared<Shortcuts>(m, "Shortcuts")
      .def(py::init<>())
      .def_static("all", &Shortcuts::all)
      .def_readwrite("skip_clear_steps", &Shortcuts::skip_clear_steps,
                     "the leading steps before the robot's first touch (contact tests of the free-space run's "
                     "substeps) are taken from the free-space run, bit for bit; all of them (nothing simulated, the "
                     "world left as it was) when it touches nothing")
      .def_readwrite("clearance", &Shortcuts::clearance, "m, kept around the sweep")
      .def_readwrite("settle_steps", &Shortcuts::settle_steps,
                     "control steps simulated before the robot's first touch, for the objects to settle")
      .def_readwrite("sleep_objects", &Shortcuts::sleep_objects, "objects at rest sleep until touched")
      .def_readwrite("stop_when_stalled", &Shortcuts::stop_when_stalled,
                     "end once the robot, touching an object, has stood still for stall_steps control steps")
      .def_readwrite("stall_steps", &Shortcuts::stall_steps)
      .def_readwrite("stall_distance", &Shortcuts::stall_distance, "m")
      .def_readwrite("stall_angle", &Shortcuts::stall_angle, "rad")
      .def_readwrite("stop_when_unreachable", &Shortcuts::stop_when_unreachable,
                     "end as a failure once the remaining steps cannot cover the displacement still required")
      .def_readwrite("reach_margin", &Shortcuts::reach_margin, "times the free-space top speed per step");

  declared<Robot>(m, "Robot")
      .def_property_readonly("description", &Robot::description)
      .def("pose", &Robot::pose, "Robot frame (ground under the body centre) in the world frame.")
      .def("velocity", &Robot::velocity)
      .def("set_wheel_speeds", &Robot::set_wheel_speeds, py::arg("left"), py::arg("right"))
      .def("set_scanner_pitch", &Robot::set_scanner_pitch, py::arg("pitch"))
      .def_property_readonly("scanner_pitch", &Robot::scanner_pitch)
      .def("scanner_pose", &Robot::scanner_pose)
      .def("scanner_frame", &Robot::scanner_frame, "The frame a scan sweeps from: hinge centre, robot-aligned.")
      .def("scan", py::overload_cast<const Robot&, const ScannerConfig&, ScanBackend>(&afford::scan),
           py::arg_v("config", ScannerConfig{}, "ScannerConfig()"),
           py::arg_v("backend", ScanBackend::Analytic, "ScanBackend.ANALYTIC"), release(),
           "A 3-D scan of the world as it is now, from scanner_frame().")
      .def("perform", &Robot::perform, py::arg("behaviour"), py::arg_v("shortcuts", Shortcuts{}, "Shortcuts()"),
           py::arg("record") = false, release(),
           "Runs a whole behaviour open-loop in the core and judges its success from the displacement; shortcuts "
           "may end or skip the simulation (Outcome.shortcut says which); record keeps every control step's robot "
           "and moved-object poses (Outcome.robot_poses, Outcome.object_poses).")
      .def("parts", &Robot::parts,
           "The robot's collision solids as they are now: 'body', 'wheel' or 'scanner', each a Shape whose offset is "
           "its world pose.")
      .def("clear_steps", &Robot::clear_steps, py::arg("behaviour"), py::arg("clearance") = Shortcuts{}.clearance,
           release(),
           "How many leading control steps of the behaviour's free-space sweep from here keep `clearance` (m) from "
           "every object (all of them when the whole sweep is clear).")
      .def("criterion", &Robot::criterion, py::arg("behaviour"), release())
      .def("free_space_outcome", &Robot::free_space_outcome, py::arg("behaviour"), release())
      .def_property("success_fraction", &Robot::success_fraction, &Robot::set_success_fraction);
}

}  // namespace afford::bindings
