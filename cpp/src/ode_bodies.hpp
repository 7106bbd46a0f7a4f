#pragma once
// An ODE body's whole state read and put back bit for bit (BodyDynamics), for the core's sources.
#include <ode/ode.h>

#include <type_traits>

#include "afford/dynamics.hpp"

namespace afford {

static_assert(std::is_same_v<dReal, double>, "afford needs ODE built in double precision");

BodyDynamics body_dynamics(dBodyID body);
// Puts back a state read with body_dynamics bit for bit, so that it steps exactly as it would have.
void set_body_dynamics(dBodyID body, const BodyDynamics& s);
// Sets a body's orientation. A unit quaternion (a state read from a body) is kept bit for bit, with
// the rotation matrix the stepper derives from it; any other is normalised, as dBodySetQuaternion does.
void set_body_quaternion(dBodyID body, const dReal q[4]);

}  // namespace afford
