#pragma once
// Shared declarations of the binding units: one Bind* function per header group of the core.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

namespace py = pybind11;

namespace afford::bindings {
void BindShapes(py::module_& m);
void BindWorld(py::module_& m);
void BindRobot(py::module_& m);
void BindWorldXml(py::module_& m);
}  // namespace afford::bindings
