#pragma once
// The exception types of the core and the single choke point for ODE's own errors.
#include <stdexcept>
#include <string>

namespace afford {

// A world file or world spec that breaks the format; the message names file:line and what was expected.
class WorldFormatError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// An insertion or move that would put one body inside another; the message names both.
class InterpenetrationError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A name that no object of the world has (Python: KeyError).
class UnknownObjectError : public std::out_of_range {
 public:
  using std::out_of_range::out_of_range;
};

// A step that produced a non-finite or exploding state, or an error raised inside ODE.
// The world refuses to step again until reset().
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Routes ODE's error, debug and message handlers to this module (installed once, thread-safe) and
// allocates ODE's per-thread collision data for the calling thread. Every entry point that calls ODE
// calls this first. ODE errors become SimulationError instead of abort().
void ensure_ode_ready();

// The last warning ODE printed through its message handler on this thread ("" if none).
std::string last_ode_message();

}  // namespace afford
