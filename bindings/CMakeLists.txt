find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(_core MODULE
  module.cpp
  bind_shapes.cpp
  bind_world.cpp
  bind_robot.cpp
  bind_world_xml.cpp
  bind_scanner.cpp
  bind_features.cpp
  bind_relieff.cpp
)
target_link_libraries(_core PRIVATE afford_core)
install(TARGETS _core LIBRARY DESTINATION afford)
