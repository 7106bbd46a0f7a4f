#include <pybind11/numpy.h>

#include <cmath>
#include <iomanip>
#include <sstream>

#include "afford/footprint.hpp"
#include "afford/shapes.hpp"
#include "afford/world_xml.hpp"  // exact operator== of the specs
#include "bindings.hpp"

namespace afford::bindings {

namespace {
Eigen::Quaterniond quaternion_from(const Eigen::Vector4d& wxyz) {
  if (!is_unit_quaternion(wxyz[0], wxyz[1], wxyz[2], wxyz[3])) {
    std::ostringstream s;
    s << "orientation must be a unit quaternion (w, x, y, z), got norm " << std::setprecision(10) << wxyz.norm();
    throw std::invalid_argument(s.str());
  }
  return Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
}
Eigen::Vector4d wxyz_of(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }
}  // namespace

void DeclareShapes(py::module_& m) {
  py::class_<Pose>(
      m, "Pose",
      "A rigid transform: position (m) and unit quaternion (w, x, y, z); world frame x forward, y left, z up.");
  py::class_<Shape>(m, "Shape",
                    "A primitive in its owner's frame. dims (m): box = sides (x, y, z); sphere = (radius, 0, 0); "
                    "cylinder/capsule = (radius, length along local z, 0).");
  py::enum_<ShapeType>(m, "ShapeType", "The basic collision primitives.")
      .value("BOX", ShapeType::Box)
      .value("SPHERE", ShapeType::Sphere)
      .value("CYLINDER", ShapeType::Cylinder)
      .value("CAPSULE", ShapeType::Capsule);
  py::class_<SweptFootprint>(m, "SweptFootprint",
                             "The ground a length x width footprint sweeps along a path of (x, y, yaw) poses (m, rad), "
                             "grown by a margin (m): the one swept-area query of the shortcuts, the baseline and the "
                             "footprint grids.");
}

namespace {
using Points2 = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;
using Poses = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

// An (n, k) float64 array's rows, or an error naming the array and the shape expected.
template <int K>
std::vector<Eigen::Matrix<double, K, 1>> rows_of(const py::array& a, const char* name, const char* what) {
  const auto arr = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!arr || arr.ndim() != 2 || arr.shape(1) != K) {
    std::ostringstream s;
    s << name << " must be an (n, " << K << ") array of " << what << ", got shape (";
    for (py::ssize_t i = 0; arr && i < arr.ndim(); ++i) s << (i ? ", " : "") << arr.shape(i);
    s << ")";
    throw std::invalid_argument(s.str());
  }
  std::vector<Eigen::Matrix<double, K, 1>> out(arr.shape(0));
  const double* d = arr.data();
  for (size_t i = 0; i < out.size(); ++i)
    for (int j = 0; j < K; ++j) out[i][j] = d[i * K + j];
  return out;
}
}  // namespace

void BindShapes(py::module_& m) {
  declared<Pose>(m, "Pose")
      .def(py::init([](const Eigen::Vector3d& position, const Eigen::Vector4d& orientation) {
             return Pose{position, quaternion_from(orientation)};
           }),
           py::arg_v("position", Eigen::Vector3d::Zero(), "(0.0, 0.0, 0.0)"),
           py::arg_v("orientation", Eigen::Vector4d(1, 0, 0, 0), "(1.0, 0.0, 0.0, 0.0)"))
      .def_static("from_rpy", &Pose::from_rpy, py::arg("position"), py::arg("roll"), py::arg("pitch"), py::arg("yaw"),
                  "Pose from a position (m) and roll, pitch, yaw (rad), R = Rz(yaw) Ry(pitch) Rx(roll).")
      .def_readwrite("position", &Pose::position, "Position in metres.")
      .def_property(
          "orientation", [](const Pose& p) { return wxyz_of(p.orientation); },
          [](Pose& p, const Eigen::Vector4d& q) { p.orientation = quaternion_from(q); },
          "Unit quaternion (w, x, y, z).")
      .def("rpy", &Pose::rpy, "Roll, pitch, yaw in radians.")
      .def_property_readonly("yaw", &Pose::yaw, "Heading about +z in radians.")
      .def("apply", &Pose::apply, py::arg("point"), "A point of this pose's frame, in the parent frame.")
      .def("compose", &Pose::compose, py::arg("child"), "This pose followed by a pose in its frame.")
      .def("inverse", &Pose::inverse, "The inverse transform: parent-frame points into this pose's frame.")
      .def("rotation_matrix", [](const Pose& p) { return Eigen::Matrix3d(p.orientation.toRotationMatrix()); })
      // Pickled as (position, (w, x, y, z)), so results holding poses cross to and from worker processes.
      .def(py::pickle([](const Pose& p) { return py::make_tuple(p.position, wxyz_of(p.orientation)); },
                      [](const py::tuple& t) {
                        if (t.size() != 2) throw std::invalid_argument("Pose state must be (position, orientation)");
                        return Pose{t[0].cast<Eigen::Vector3d>(), quaternion_from(t[1].cast<Eigen::Vector4d>())};
                      }))
      .def("__repr__", [](const Pose& p) {
        std::ostringstream s;
        s << "Pose(position=(" << p.position.x() << ", " << p.position.y() << ", " << p.position.z()
          << "), orientation=(" << p.orientation.w() << ", " << p.orientation.x() << ", " << p.orientation.y() << ", "
          << p.orientation.z() << "))";
        return s.str();
      });

  declared<Shape>(m, "Shape")
      .def(py::init([](ShapeType type, const Eigen::Vector3d& dims, const Pose& offset) {
             Shape s{type, dims, offset};
             s.validate();
             return s;
           }),
           py::arg("type"), py::arg("dims"), py::arg_v("offset", Pose{}, "Pose()"))
      .def_readwrite("type", &Shape::type)
      .def_readwrite("dims", &Shape::dims)
      .def_readwrite("offset", &Shape::offset)
      .def("volume", &Shape::volume, "Volume in m^3.")
      .def("validate", &Shape::validate, "Raises ValueError when a dimension is not as the type needs.");

  auto pose = declared<Pose>(m, "Pose");
  def_equality(pose);
  auto shape = declared<Shape>(m, "Shape");
  def_equality(shape);
  declared<SweptFootprint>(m, "SweptFootprint")
      .def(py::init([](double length, double width, const py::array& poses, double margin) {
             std::vector<Eigen::Vector3d> p = rows_of<3>(poses, "poses", "(x, y, yaw)");
             return SweptFootprint(length, width, std::move(p), margin);
           }),
           py::arg("length"), py::arg("width"), py::arg("poses"), py::arg("margin") = 0.0)
      .def_static(
          "of",
          [](const RobotDescription& robot, const py::array& poses, double margin) {
            return SweptFootprint::of(robot, rows_of<3>(poses, "poses", "(x, y, yaw)"), margin);
          },
          py::arg("robot"), py::arg("poses"), py::arg("margin") = 0.0,
          "The robot's own footprint (RobotDescription.footprint) along an (n, 3) path of (x, y, yaw).")
      .def(
          "corners",
          [](const SweptFootprint& f, size_t k) {
            const auto c = f.corners(k);
            Points2 out(4, 2);
            for (int i = 0; i < 4; ++i) out.row(i) = c[i].transpose();
            return out;
          },
          py::arg("k"), "(4, 2) corners of pose k's rectangle: front left, rear left, rear right, front right (m).")
      .def_property_readonly("length", &SweptFootprint::length, "m")
      .def_property_readonly("width", &SweptFootprint::width, "m")
      .def_property_readonly("margin", &SweptFootprint::margin, "m, on every side")
      .def_property_readonly(
          "poses",
          [](const SweptFootprint& f) {
            Poses out(f.poses().size(), 3);
            for (size_t i = 0; i < f.poses().size(); ++i) out.row(i) = f.poses()[i].transpose();
            return out;
          },
          "(n, 3) x, y, yaw (m, rad)")
      .def("step", &SweptFootprint::step, "The longest travel of a footprint corner between two poses (m).")
      .def("grown", &SweptFootprint::grown, py::arg("margin"), "The same path with another margin.")
      .def("first_holding", &SweptFootprint::first_holding, py::arg("point"),
           "Index of the first pose whose rectangle holds (x, y); len(poses) if none.")
      .def(
          "holds",
          [](const SweptFootprint& f, const py::array& points) {
            const std::vector<Eigen::Vector2d> p = rows_of<2>(points, "points", "(x, y)");
            py::array_t<bool> out(static_cast<py::ssize_t>(p.size()));
            bool* o = out.mutable_data();
            {
              py::gil_scoped_release release;
              for (size_t i = 0; i < p.size(); ++i) o[i] = f.holds(p[i]);
            }
            return out;
          },
          py::arg("points"), "For each (x, y) of an (n, 2) array: whether some pose's rectangle holds it.")
      .def("first_reaching", &SweptFootprint::first_reaching, py::arg("shape"), py::arg("at"), py::arg("extra") = 0.0,
           "Index of the first pose whose rectangle, grown by extra (m), meets the shape's horizontal projection "
           "placed at `at`; len(poses) if none.")
      .def(
          "samples",
          [](const SweptFootprint& f, double spacing) {
            const std::vector<Eigen::Vector2d> s = f.samples(spacing);
            Points2 out(s.size(), 2);
            for (size_t i = 0; i < s.size(); ++i) out.row(i) = s[i].transpose();
            return out;
          },
          py::arg("spacing"), "(n, 2) points every `spacing` (m) over each pose's rectangle, pose by pose.");
}

}  // namespace afford::bindings
