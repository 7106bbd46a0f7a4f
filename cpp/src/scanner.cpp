#include "afford/scanner.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "afford/error.hpp"
#include "afford/robot.hpp"
#include "afford/world.hpp"

namespace afford {

void ScannerConfig::validate() const {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("scanner: ") + what);
  };
  need(rows >= 1 && rows <= 100000 && cols >= 1 && cols <= 100000, "rows and cols must be in [1, 100000]");
  need(std::isfinite(alpha_min) && std::isfinite(alpha_max) && 0 <= alpha_min && alpha_min <= alpha_max &&
           alpha_max <= M_PI,
       "mirror angles must satisfy 0 <= alpha_min <= alpha_max <= pi (rad)");
  need(std::isfinite(beta_min) && std::isfinite(beta_max) && -M_PI / 2 <= beta_min && beta_min <= beta_max &&
           beta_max <= M_PI / 2,
       "pitch angles must satisfy -pi/2 <= beta_min <= beta_max <= pi/2 (rad)");
  need(row_begin >= 0 && row_begin <= band_end() && band_end() <= rows,
       "the band must satisfy 0 <= row_begin <= row_end <= rows");
  need(std::isfinite(max_range) && max_range > 0, "max_range must be positive (m)");
  need(std::isfinite(noise_sigma) && noise_sigma >= 0, "noise_sigma must be >= 0 (m)");
}

double ScannerConfig::alpha(int col) const {
  return cols == 1 ? alpha_min : alpha_min + (alpha_max - alpha_min) * col / (cols - 1);
}

double ScannerConfig::beta(int row) const {
  return rows == 1 ? beta_min : beta_min + (beta_max - beta_min) * row / (rows - 1);
}

Eigen::Vector3d ScannerConfig::direction(double a, double b) const {
  return {std::sin(a) * std::cos(b), std::cos(a), -std::sin(a) * std::sin(b)};
}

namespace {

// One geom of the world as the caster sees it: its primitive, its frame and a bounding sphere.
struct Primitive {
  ShapeType type;
  Eigen::Vector3d dims;
  Eigen::Matrix3d to_local;  // world -> primitive rotation
  Eigen::Vector3d position;  // world
  double radius;             // bounding sphere about position
};

void collect(dSpaceID space, dGeomID skip, std::vector<Primitive>& out) {
  const int n = dSpaceGetNumGeoms(space);
  for (int i = 0; i < n; ++i) {
    dGeomID g = dSpaceGetGeom(space, i);
    if (g == skip) continue;
    if (dGeomIsSpace(g)) {
      collect(reinterpret_cast<dSpaceID>(g), skip, out);
      continue;
    }
    Primitive p;
    dReal v[4];
    switch (dGeomGetClass(g)) {
      case dBoxClass:
        dGeomBoxGetLengths(g, v);
        p.type = ShapeType::Box;
        p.dims = {v[0], v[1], v[2]};
        p.radius = 0.5 * p.dims.norm();
        break;
      case dSphereClass:
        p.type = ShapeType::Sphere;
        p.dims = {dGeomSphereGetRadius(g), 0, 0};
        p.radius = p.dims[0];
        break;
      case dCylinderClass:
        dGeomCylinderGetParams(g, &v[0], &v[1]);
        p.type = ShapeType::Cylinder;
        p.dims = {v[0], v[1], 0};
        p.radius = std::hypot(v[0], v[1] / 2);
        break;
      case dCapsuleClass:
        dGeomCapsuleGetParams(g, &v[0], &v[1]);
        p.type = ShapeType::Capsule;
        p.dims = {v[0], v[1], 0};
        p.radius = v[0] + v[1] / 2;
        break;
      default:
        continue;  // the ground plane is cast analytically on its own
    }
    const dReal* pos = dGeomGetPosition(g);
    dQuaternion q;
    dGeomGetQuaternion(g, q);
    p.position = {pos[0], pos[1], pos[2]};
    p.to_local = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix().transpose();
    out.push_back(p);
  }
}

// A standard normal deviate that depends on (seed, index) alone (splitmix64, then Box-Muller).
double normal_at(std::uint64_t seed, std::uint64_t index) {
  auto mix = [](std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  const std::uint64_t a = mix(seed ^ mix(2 * index)), b = mix(seed ^ mix(2 * index + 1));
  const double u1 = (static_cast<double>(a >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
  const double u2 = static_cast<double>(b >> 11) * 0x1.0p-53;          // [0, 1)
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

void cast_analytic(const std::vector<Primitive>& prims, const Pose& frame, const ScannerConfig& c, RangeImage& img) {
  const Eigen::Matrix3d R = frame.orientation.toRotationMatrix();
  const Eigen::Vector3d& o = frame.position;
  const double da = c.cols > 1 ? (c.alpha_max - c.alpha_min) / (c.cols - 1) : 1.0;
  std::vector<double> sin_a(c.cols), cos_a(c.cols);
  for (int j = 0; j < c.cols; ++j) {
    sin_a[j] = std::sin(img.alphas[j]);
    cos_a[j] = std::cos(img.alphas[j]);
  }
  std::vector<double> best(c.cols);
  for (int i = c.row_begin; i < c.band_end(); ++i) {
    // The slice: beams d(alpha) = sin(alpha) u + cos(alpha) v in the plane through o with normal n.
    const double b = img.betas[i];
    const Eigen::Vector3d u = R * Eigen::Vector3d(std::cos(b), 0, -std::sin(b));
    const Eigen::Vector3d v = R.col(1);
    const Eigen::Vector3d n = u.cross(v);
    // The ground, for every beam of the slice.
    for (int j = 0; j < c.cols; ++j) {
      const double dz = sin_a[j] * u.z() + cos_a[j] * v.z();
      const double t = dz < 0 ? -o.z() / dz : kNoHit;
      best[j] = (t >= 0 && t <= c.max_range) ? t : kNoHit;
    }
    // Each primitive whose bounding sphere meets the slice, over the columns its sphere subtends.
    for (const Primitive& p : prims) {
      const Eigen::Vector3d rel = p.position - o;
      const double off = n.dot(rel);
      if (std::abs(off) > p.radius) continue;
      const double rho = std::sqrt(p.radius * p.radius - off * off);  // bounding circle in the slice
      const double x = u.dot(rel), y = v.dot(rel), dist = std::hypot(x, y);
      if (dist - rho > c.max_range) continue;
      int j0 = 0, j1 = c.cols - 1;
      if (dist > rho) {
        double centre = std::atan2(x, y);            // in (-pi, pi]; beams span [0, pi]
        if (centre < -M_PI / 2) centre += 2 * M_PI;  // behind on the right: next to alpha = pi
        const double half = std::asin(rho / dist);
        j0 = std::max(0, static_cast<int>(std::floor((centre - half - c.alpha_min) / da)));
        j1 = std::min(c.cols - 1, static_cast<int>(std::ceil((centre + half - c.alpha_min) / da)));
      }
      if (j0 > j1) continue;
      Ray local{p.to_local * (o - p.position), Eigen::Vector3d::Zero(), c.max_range};
      const Eigen::Vector3d lu = p.to_local * u, lv = p.to_local * v;
      for (int j = j0; j <= j1; ++j) {
        local.direction = sin_a[j] * lu + cos_a[j] * lv;
        const double t = intersect_local(local, p.type, p.dims);
        if (t < best[j]) best[j] = t;
      }
    }
    float* row = img.ranges.data() + static_cast<size_t>(i) * c.cols;
    for (int j = 0; j < c.cols; ++j) row[j] = best[j] == kNoHit ? kNoReturn : static_cast<float>(best[j]);
  }
}

struct OdeRayHit {
  dGeomID skip;
  double best;
};

void ode_ray_callback(void* data, dGeomID a, dGeomID b) {
  auto* hit = static_cast<OdeRayHit*>(data);
  if (dGeomIsSpace(a) || dGeomIsSpace(b)) {
    dSpaceCollide2(a, b, data, &ode_ray_callback);
    return;
  }
  if (a == hit->skip || b == hit->skip) return;
  dContactGeom contact;
  if (dCollide(a, b, 1, &contact, sizeof(dContactGeom)) && contact.depth < hit->best) hit->best = contact.depth;
}

void cast_ode(const World& world, dGeomID skip, const Pose& frame, const ScannerConfig& c, RangeImage& img) {
  const Eigen::Matrix3d R = frame.orientation.toRotationMatrix();
  dGeomID ray = dCreateRay(nullptr, c.max_range);
  dGeomRaySetClosestHit(ray, 1);
  for (int i = c.row_begin; i < c.band_end(); ++i) {
    for (int j = 0; j < c.cols; ++j) {
      const Eigen::Vector3d d = R * c.direction(img.alphas[j], img.betas[i]);
      dGeomRaySet(ray, frame.position.x(), frame.position.y(), frame.position.z(), d.x(), d.y(), d.z());
      OdeRayHit hit{skip, kNoHit};
      dSpaceCollide2(ray, reinterpret_cast<dGeomID>(world.top_space()), &hit, &ode_ray_callback);
      img.ranges[static_cast<size_t>(i) * c.cols + j] = hit.best == kNoHit ? kNoReturn : static_cast<float>(hit.best);
    }
  }
  dGeomDestroy(ray);
}

}  // namespace

RangeImage scan(const World& world, const Pose& scanner, const ScannerConfig& config, ScanBackend backend) {
  config.validate();
  if (!scanner.position.allFinite() || !scanner.orientation.coeffs().allFinite())
    throw std::invalid_argument("scanner pose must be finite");
  ensure_ode_ready();
  RangeImage img;
  img.rows = config.rows;
  img.cols = config.cols;
  img.row_begin = config.row_begin;
  img.row_end = config.band_end();
  img.max_range = config.max_range;
  img.scanner_pose = scanner;
  img.ranges.assign(static_cast<size_t>(config.rows) * config.cols, kNoReturn);
  img.alphas.resize(config.cols);
  img.betas.resize(config.rows);
  for (int j = 0; j < config.cols; ++j) img.alphas[j] = config.alpha(j);
  for (int i = 0; i < config.rows; ++i) img.betas[i] = config.beta(i);

  dGeomID housing = world.has_robot() ? world.robot().scanner_housing() : nullptr;
  if (backend == ScanBackend::Analytic) {
    std::vector<Primitive> prims;
    collect(world.robot_space(), housing, prims);
    collect(world.object_space(), housing, prims);
    cast_analytic(prims, scanner, config, img);
  } else {
    cast_ode(world, housing, scanner, config, img);
  }
  if (config.noise_sigma > 0) {
    for (int i = img.row_begin; i < img.row_end; ++i)
      for (int j = 0; j < img.cols; ++j) {
        float& r = img.ranges[static_cast<size_t>(i) * img.cols + j];
        if (r == kNoReturn) continue;
        const double noisy =
            r + config.noise_sigma * normal_at(config.seed, static_cast<std::uint64_t>(i) * img.cols + j);
        r = static_cast<float>(std::max(0.0, noisy));
      }
  }
  return img;
}

}  // namespace afford
