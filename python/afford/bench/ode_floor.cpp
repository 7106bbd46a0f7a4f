// The plain-ODE floor of exploration trials (afford bench explore): each trial's geometry rebuilt
// in a bare ODE world, with none of afford (no World, no callbacks of its own, no shortcuts, no
// outcome bookkeeping), and stepped as many ODE steps as afford simulated for that trial. What it
// costs is what the trials' physics costs at the least; afford's own time over it is afford's
// overhead. Objects start asleep (disabled), as afford's trials do with their shortcuts on.
// Built and run like the anchors of shared/anchors (g++ -O3 -march=native, one thread).
//
// Input (stdin, whitespace-separated; lengths m, masses kg, angles as unit quaternions w x y z):
//   physics DT ITERATIONS ERP CFM CONTACT_ERP CONTACT_CFM GROUND_MU MAX_CONTACTS
//   robot LENGTH WIDTH HEIGHT BOTTOM MASS WHEEL_R WHEEL_W WHEEL_MASS TRACK RIM_SPEED TORQUE MU N X1 .. XN
//   scene STEPS N_OBJECTS, then per object:
//     object MASS MU PX PY PZ QW QX QY QZ N_SHAPES, then per shape:
//       shape TYPE D0 D1 D2 OX OY OZ OQW OQX OQY OQZ    (TYPE 0 box, 1 sphere, 2 cylinder, 3 capsule)
//   (MASS 0: the object is fixed, geoms without a body)
// Output: one line "steps S seconds T robot_x X" for all scenes' stepping (building excluded), X
// the robot's final x (m) in the last scene (what a test checks the physics by).
#include <ode/ode.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

namespace {

struct Physics {
  double dt = 0.01, erp = 0.2, cfm = 1e-6, contact_erp = 0.3, contact_cfm = 1e-5, ground_mu = 0.6;
  int iterations = 30, max_contacts = 8;
};

struct Scene {
  dWorldID world;
  dSpaceID space;
  dJointGroupID contacts;
  const Physics* physics;
};

// A geom's Coulomb mu, kept in its data pointer (the pair's mu is the geometric mean, as afford's).
double mu_of(dGeomID g) { return *static_cast<const double*>(dGeomGetData(g)); }

void near(void* data, dGeomID a, dGeomID b) {
  auto* s = static_cast<Scene*>(data);
  dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
  if (!ba && !bb) return;
  if (ba && bb && dAreConnected(ba, bb)) return;
  std::vector<dContact> c(s->physics->max_contacts);
  int n = dCollide(a, b, s->physics->max_contacts, &c[0].geom, sizeof(dContact));
  for (int i = 0; i < n; ++i) {
    c[i].surface.mode = dContactApprox1 | dContactSoftCFM | dContactSoftERP;
    c[i].surface.mu = std::sqrt(mu_of(a) * mu_of(b));
    c[i].surface.soft_cfm = s->physics->contact_cfm;
    c[i].surface.soft_erp = s->physics->contact_erp;
    dJointAttach(dJointCreateContact(s->world, s->contacts, &c[i]), ba, bb);
  }
}

dGeomID make_geom(dSpaceID space, int type, const double d[3]) {
  switch (type) {
    case 0:
      return dCreateBox(space, d[0], d[1], d[2]);
    case 1:
      return dCreateSphere(space, d[0]);
    case 2:
      return dCreateCylinder(space, d[0], d[1]);
    default:
      return dCreateCapsule(space, d[0], d[1]);
  }
}

void set_pose(dGeomID g, const double p[3], const double q[4]) {
  dQuaternion dq = {q[0], q[1], q[2], q[3]};
  dGeomSetPosition(g, p[0], p[1], p[2]);
  dGeomSetQuaternion(g, dq);
}

}  // namespace

int main() {
  dInitODE2(0);
  std::string word;
  Physics ph;
  double rl = 0, rw = 0, rh = 0, rbottom = 0, rmass = 0, wr = 0, ww = 0, wmass = 0, track = 0, rim = 0, torque = 0,
         rmu = 1;
  std::vector<double> axles;
  std::vector<double> mus;  // every geom's mu, addressed by its data pointer (reserved: never moves)
  mus.reserve(1 << 20);
  long total_steps = 0;
  double seconds = 0, robot_x = 0;
  while (std::cin >> word) {
    if (word == "physics") {
      std::cin >> ph.dt >> ph.iterations >> ph.erp >> ph.cfm >> ph.contact_erp >> ph.contact_cfm >> ph.ground_mu >>
          ph.max_contacts;
    } else if (word == "robot") {
      int n = 0;
      std::cin >> rl >> rw >> rh >> rbottom >> rmass >> wr >> ww >> wmass >> track >> rim >> torque >> rmu >> n;
      axles.resize(n);
      for (double& x : axles) std::cin >> x;
    } else if (word == "scene") {
      long steps = 0;
      int n_objects = 0;
      std::cin >> steps >> n_objects;
      Scene s{dWorldCreate(), dHashSpaceCreate(nullptr), dJointGroupCreate(0), &ph};
      dWorldSetGravity(s.world, 0, 0, -9.81);
      dWorldSetERP(s.world, ph.erp);
      dWorldSetCFM(s.world, ph.cfm);
      dWorldSetQuickStepNumIterations(s.world, ph.iterations);
      mus.clear();
      mus.push_back(ph.ground_mu);
      dGeomSetData(dCreatePlane(s.space, 0, 0, 1, 0), &mus.back());
      mus.push_back(rmu);
      double* robot_mu = &mus.back();
      // The robot: one body box on six motorised wheels, as Kurt3D stands (its start at the origin).
      dBodyID body = dBodyCreate(s.world);
      dMass m;
      dMassSetBoxTotal(&m, rmass, rl, rw, rh);
      dBodySetMass(body, &m);
      dBodySetPosition(body, 0, 0, rbottom + rh / 2);
      dGeomID bg = dCreateBox(s.space, rl, rw, rh);
      dGeomSetBody(bg, body);
      dGeomSetData(bg, robot_mu);
      for (int side = -1; side <= 1; side += 2) {
        for (double x : axles) {
          dBodyID w = dBodyCreate(s.world);
          dMass wm;
          dMassSetCylinderTotal(&wm, wmass, 2, wr, ww);
          dBodySetMass(w, &wm);
          dMatrix3 R;
          dRFromAxisAndAngle(R, 1, 0, 0, M_PI / 2);
          dBodySetRotation(w, R);
          dBodySetPosition(w, x, side * track / 2, wr);
          dGeomID g = dCreateCylinder(s.space, wr, ww);
          dGeomSetBody(g, w);
          dGeomSetData(g, robot_mu);
          dJointID h = dJointCreateHinge(s.world, nullptr);
          dJointAttach(h, body, w);
          dJointSetHingeAnchor(h, x, side * track / 2, wr);
          dJointSetHingeAxis(h, 0, 1, 0);
          dJointSetHingeParam(h, dParamFMax, torque);
          dJointSetHingeParam(h, dParamVel, -rim / wr);
        }
      }
      for (int i = 0; i < n_objects; ++i) {
        double mass = 0, mu = 0, p[3], q[4];
        int n_shapes = 0;
        std::cin >> word >> mass >> mu >> p[0] >> p[1] >> p[2] >> q[0] >> q[1] >> q[2] >> q[3] >> n_shapes;
        mus.push_back(mu);
        dBodyID b = nullptr;
        if (mass > 0) {
          b = dBodyCreate(s.world);
          dBodySetPosition(b, p[0], p[1], p[2]);
          dQuaternion dq = {q[0], q[1], q[2], q[3]};
          dBodySetQuaternion(b, dq);
        }
        dMass total;
        dMassSetZero(&total);
        for (int k = 0; k < n_shapes; ++k) {
          int type = 0;
          double d[3], o[3], oq[4];
          std::cin >> word >> type >> d[0] >> d[1] >> d[2] >> o[0] >> o[1] >> o[2] >> oq[0] >> oq[1] >> oq[2] >> oq[3];
          dGeomID g = make_geom(s.space, type, d);
          dGeomSetData(g, &mus.back());
          if (b) {
            dMass sm;
            dMassSetBoxTotal(&sm, mass / n_shapes, type == 0 ? d[0] : 2 * d[0], type == 0 ? d[1] : 2 * d[0],
                             type == 0 ? d[2] : (type == 1 ? 2 * d[0] : d[1]));
            dMassAdd(&total, &sm);
            dGeomSetBody(g, b);
            dGeomSetOffsetPosition(g, o[0], o[1], o[2]);
            dQuaternion dq = {oq[0], oq[1], oq[2], oq[3]};
            dGeomSetOffsetQuaternion(g, dq);
          } else {
            // A fixed object's shape in the world: the object's pose composed with the shape's offset.
            dQuaternion oqd = {oq[0], oq[1], oq[2], oq[3]}, qd = {q[0], q[1], q[2], q[3]}, wq;
            dQMultiply0(wq, qd, oqd);
            dMatrix3 R;
            dQtoR(qd, R);
            double wp[3];
            for (int r = 0; r < 3; ++r) wp[r] = p[r] + R[4 * r] * o[0] + R[4 * r + 1] * o[1] + R[4 * r + 2] * o[2];
            const double wqd[4] = {wq[0], wq[1], wq[2], wq[3]};
            set_pose(g, wp, wqd);
          }
        }
        if (b) {
          dBodySetMass(b, &total);
          // At rest, it sleeps until the robot touches it: ODE's own disabling, which its island
          // step undoes for a body an enabled one is in contact with (what afford's shortcut does).
          dBodyDisable(b);
        }
      }
      auto t0 = std::chrono::steady_clock::now();
      for (long k = 0; k < steps; ++k) {
        dSpaceCollide(s.space, &s, near);
        dWorldQuickStep(s.world, ph.dt);
        dJointGroupEmpty(s.contacts);
      }
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      total_steps += steps;
      robot_x = dBodyGetPosition(body)[0];
      dJointGroupDestroy(s.contacts);
      dSpaceDestroy(s.space);
      dWorldDestroy(s.world);
    } else {
      std::fprintf(stderr, "ode_floor: unexpected '%s' in the input\n", word.c_str());
      return 2;
    }
  }
  std::printf("steps %ld seconds %.9f robot_x %.6f\n", total_steps, seconds, robot_x);
  dCloseODE();
  return 0;
}
