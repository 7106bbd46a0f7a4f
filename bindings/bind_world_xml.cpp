#include "afford/world_xml.hpp"
#include "bindings.hpp"

namespace afford::bindings {

void DeclareWorldXml(py::module_& m) {
  py::class_<XmlLimits>(m, "XmlLimits", "What a world file may ask of the reader.");
}

void BindWorldXml(py::module_& m) {
  declared<XmlLimits>(m, "XmlLimits")
      .def(py::init<>())
      .def_readwrite("max_file_bytes", &XmlLimits::max_file_bytes)
      .def_readwrite("max_include_depth", &XmlLimits::max_include_depth)
      .def_readwrite("max_element_depth", &XmlLimits::max_element_depth)
      .def_readwrite("max_objects", &XmlLimits::max_objects)
      .def_readwrite("max_extent", &XmlLimits::max_extent);
  m.def("load_world_xml", &load_world_xml, py::arg("path"), py::arg_v("limits", XmlLimits{}, "XmlLimits()"),
        "Reads a world file; WorldFormatError names file:line and what was expected.");
  m.def("parse_world_xml", &parse_world_xml, py::arg("text"), py::arg("path"),
        py::arg_v("limits", XmlLimits{}, "XmlLimits()"),
        "Reads a world from text; path names it and anchors relative includes.");
  m.def("world_to_xml", &world_to_xml, py::arg("spec"), "Fully resolved, exact XML of a world spec.");
  m.def("save_world_xml", &save_world_xml, py::arg("spec"), py::arg("path"));
}

}  // namespace afford::bindings
