// The private extension module afford._core; afford/__init__.py curates the public API.
#include <stdexcept>

#include "afford/error.hpp"
#include "bindings.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "afford's C++ core: ODE world, Kurt3D robot, behaviours, XML worlds.";

  // Core exception types, each a subclass of the Python built-in a user would catch.
  static py::exception<afford::WorldFormatError> world_format(m, "WorldFormatError", PyExc_ValueError);
  static py::exception<afford::InterpenetrationError> interpenetration(m, "InterpenetrationError", PyExc_ValueError);
  static py::exception<afford::SimulationError> simulation(m, "SimulationError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const afford::WorldFormatError& e) {
      py::set_error(world_format, e.what());
    } catch (const afford::InterpenetrationError& e) {
      py::set_error(interpenetration, e.what());
    } catch (const afford::SimulationError& e) {
      py::set_error(simulation, e.what());
    } catch (const afford::UnknownObjectError& e) {
      py::set_error(PyExc_KeyError, e.what());
    } catch (const std::out_of_range& e) {  // an index outside a layout or table
      py::set_error(PyExc_IndexError, e.what());
    } catch (const std::logic_error& e) {
      if (dynamic_cast<const std::invalid_argument*>(&e)) throw;
      py::set_error(PyExc_RuntimeError, e.what());
    }
  });

  using namespace afford::bindings;
  DeclareShapes(m);
  DeclareRobot(m);
  DeclareWorld(m);
  DeclareWorldXml(m);
  DeclareScanner(m);
  DeclareFeatures(m);
  BindShapes(m);
  BindScanner(m);  // before Robot: Robot.scan defaults to a ScannerConfig
  BindRobot(m);    // before World: World's constructor defaults to a RobotDescription
  BindWorld(m);
  BindWorldXml(m);
  BindFeatures(m);
  BindReliefF(m);
}
