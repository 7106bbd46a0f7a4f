#pragma once
// Rigid-body motion shared by the world and the robot: velocities, and a body's whole state.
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
// Read and put back by cpp/src/ode_bodies.hpp (ODE runs in double precision).
using BodyDynamics = std::array<double, 19>;

}  // namespace afford
