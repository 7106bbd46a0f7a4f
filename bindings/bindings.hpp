#pragma once
// Shared declarations of the binding units: one Bind* function per header group of the core.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

namespace py = pybind11;

namespace afford::bindings {

// Every class is declared (named, documented) before any is defined, so that each signature names
// the Python type of its arguments whatever the order of definition.
void DeclareShapes(py::module_& m);
void DeclareWorld(py::module_& m);
void DeclareRobot(py::module_& m);
void DeclareWorldXml(py::module_& m);
void DeclareScanner(py::module_& m);
void DeclareFeatures(py::module_& m);
void BindShapes(py::module_& m);
void BindWorld(py::module_& m);
void BindRobot(py::module_& m);
void BindWorldXml(py::module_& m);
void BindScanner(py::module_& m);
void BindFeatures(py::module_& m);
void BindReliefF(py::module_& m);

// The class a Declare* function registered under `name`.
template <class T>
py::class_<T> declared(py::module_& m, const char* name) {
  return py::reinterpret_borrow<py::class_<T>>(m.attr(name));
}

// Python equality from the core's exact operator==; other types compare unequal, as in Python.
template <class T>
void def_equality(py::class_<T>& cls) {
  cls.def(
      "__eq__",
      [](const T& a, const py::object& b) -> py::object {
        if (!py::isinstance<T>(b)) return py::reinterpret_borrow<py::object>(Py_NotImplemented);
        return py::bool_(a == b.cast<const T&>());
      },
      py::arg("other"));
}

}  // namespace afford::bindings
