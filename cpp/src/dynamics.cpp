#include <algorithm>
#include <cmath>

#include "ode_bodies.hpp"

namespace afford {

BodyDynamics body_dynamics(dBodyID b) {
  BodyDynamics s{};
  const dReal* parts[6] = {dBodyGetPosition(b),   dBodyGetQuaternion(b), dBodyGetLinearVel(b),
                           dBodyGetAngularVel(b), dBodyGetForce(b),      dBodyGetTorque(b)};
  const int sizes[6] = {3, 4, 3, 3, 3, 3};
  int k = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < sizes[i]; ++j) s[k++] = parts[i][j];
  return s;
}

void set_body_dynamics(dBodyID b, const BodyDynamics& s) {
  dBodySetPosition(b, s[0], s[1], s[2]);
  const dReal q[4] = {s[3], s[4], s[5], s[6]};
  set_body_quaternion(b, q);
  dBodySetLinearVel(b, s[7], s[8], s[9]);
  dBodySetAngularVel(b, s[10], s[11], s[12]);
  dBodySetForce(b, s[13], s[14], s[15]);
  dBodySetTorque(b, s[16], s[17], s[18]);
}

// dBodySetQuaternion normalises, and ODE's normalisation of an already normalised quaternion moves
// its last bit about a third of the time (62% of random unit quaternions keep every bit). So the body's
// own quaternion is written back as given, and its rotation matrix recomputed from it as the stepper
// does (dQtoR); both accessors point into the body, which is not const.
void set_body_quaternion(dBodyID b, const dReal q[4]) {
  dBodySetQuaternion(b, q);
  const double norm2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  dReal* own = const_cast<dReal*>(dBodyGetQuaternion(b));
  if (std::abs(norm2 - 1.0) > 1e-12 || std::equal(q, q + 4, own)) return;
  std::copy(q, q + 4, own);
  dQtoR(own, const_cast<dReal*>(dBodyGetRotation(b)));
  const dReal* p = dBodyGetPosition(b);
  dBodySetPosition(b, p[0], p[1], p[2]);  // tells the body's geoms that it moved
}

}  // namespace afford
