#pragma once
// The physics engine's side of a World, for the core's own sources: the ODE world, its collision
// spaces, the ground, and the contacts of the current substep. The public headers name none of it.
#include <ode/ode.h>

#include <Eigen/Core>
#include <deque>
#include <string>
#include <vector>

#include "afford/world.hpp"

namespace afford {

struct World::Ode {
  dWorldID world = nullptr;
  dSpaceID top_space = nullptr;     // the ground, the robot's space and the objects' space
  dSpaceID robot_space = nullptr;   // the robot's geoms
  dSpaceID object_space = nullptr;  // every object's geoms
  dJointGroupID contact_group = nullptr;
  dGeomID ground = nullptr;

  // One contact's force on an object, recorded for World::contact_wrench.
  struct ContactRecord {
    const dJointFeedback* feedback;  // filled by the solver
    int object;                      // object slot receiving the wrench
    int side;                        // 1 or 2: which end of the joint the object is on (0: fixed object)
    Eigen::Vector3d point;           // contact point, world frame
  };
  std::deque<dJointFeedback> feedback;  // stable addresses while the solver writes them
  std::vector<ContactRecord> contacts;
  std::vector<dBodyID> woken;           // sleeping bodies touched in this substep's collision pass
  std::vector<dBodyID> island, others;  // solve()'s scratch: the robot's island, the other awake bodies

  // dSpaceCollide's callbacks: every pair of geoms that may touch, and for a body woken in this
  // pass its static partners only; `data` is the World.
  static void near_callback(void* data, dGeomID a, dGeomID b);
  static void static_callback(void* data, dGeomID a, dGeomID b);
  // The contact joints of one pair of geoms of `w`, their forces recorded on the objects involved.
  void collide_pair(World& w, dGeomID a, dGeomID b);
  // Throws InterpenetrationError when any geom of `geoms` overlaps a geom not in `geoms` deeper than
  // the world's tolerance.
  void check_clear(const World& w, const std::vector<dGeomID>& geoms, const std::string& what) const;
  // Name of the object a geom belongs to ("ground", "robot" or the object's name).
  static std::string owner_name(const World& w, dGeomID geom);
};

}  // namespace afford
