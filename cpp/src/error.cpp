#include "afford/error.hpp"

#include <ode/ode.h>

#include <cstdarg>
#include <cstdio>
#include <mutex>

namespace afford {
namespace {

thread_local std::string t_last_message;

std::string format(int code, const char* fmt, va_list ap) {
  char buf[1024];
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  return "ODE error " + std::to_string(code) + ": " + buf;
}

// ODE calls abort() after its error and debug handlers return, so they must not return: the one
// choke point turns both into a C++ exception that unwinds back to the caller of the core.
[[noreturn]] void on_error(int code, const char* fmt, va_list ap) { throw SimulationError(format(code, fmt, ap)); }

void on_message(int code, const char* fmt, va_list ap) { t_last_message = format(code, fmt, ap); }

}  // namespace

void ensure_ode_ready() {
  static std::once_flag once;
  std::call_once(once, [] {
    dInitODE2(0);
    dSetErrorHandler(on_error);
    dSetDebugHandler(on_error);
    dSetMessageHandler(on_message);
  });
  thread_local bool allocated = false;
  if (!allocated) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    allocated = true;
  }
}

std::string last_ode_message() { return t_last_message; }

}  // namespace afford
