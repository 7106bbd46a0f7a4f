#pragma once
// Rigid-body motion shared by the world and the robot: velocities, and an ODE body's whole state.
#include <ode/ode.h>

#include <Eigen/Core>
#include <array>

namespace afford {

// Linear and angular velocity of a body (world frame, m/s and rad/s).
struct Twist {
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();
};

// A rigid body's whole dynamic state: position, quaternion, linear and angular velocity, force
// and torque (world frame). What a refused edit puts back.
using BodyDynamics = std::array<dReal, 19>;
BodyDynamics body_dynamics(dBodyID body);
// Puts back a state read with body_dynamics bit for bit, so that it steps exactly as it would have.
void set_body_dynamics(dBodyID body, const BodyDynamics& s);
// Sets a body's orientation. A unit quaternion (a state read from a body) is kept bit for bit, with
// the rotation matrix the stepper derives from it; any other is normalised, as dBodySetQuaternion does.
void set_body_quaternion(dBodyID body, const dReal q[4]);

}  // namespace afford
