#include "afford/dynamics.hpp"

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
  dBodySetQuaternion(b, q);
  dBodySetLinearVel(b, s[7], s[8], s[9]);
  dBodySetAngularVel(b, s[10], s[11], s[12]);
  dBodySetForce(b, s[13], s[14], s[15]);
  dBodySetTorque(b, s[16], s[17], s[18]);
}

}  // namespace afford
