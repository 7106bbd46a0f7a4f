#include "afford/scanner.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "afford/error.hpp"
#include "afford/random.hpp"
#include "afford/robot.hpp"
#include "afford/world.hpp"
#include "robot_ode.hpp"
#include "world_ode.hpp"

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

std::vector<double> ScannerConfig::directions() const {
  validate();
  std::vector<double> out;
  out.reserve(static_cast<size_t>(rows) * cols * 3);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) {
      const Eigen::Vector3d d = direction(alpha(j), beta(i));
      out.insert(out.end(), {d.x(), d.y(), d.z()});
    }
  return out;
}

bool ScannerConfig::beam_towards(const Eigen::Vector3d& point, double& row, double& col) const {
  const double len = point.norm();
  if (!(len > 0) || !point.allFinite()) return false;
  const Eigen::Vector3d d = point / len;
  // d = (sin a cos b, cos a, -sin a sin b): a from d_y, b from the other two (any b when sin a = 0).
  const double a = std::acos(std::clamp(d.y(), -1.0, 1.0));
  const double b = (d.x() == 0 && d.z() == 0) ? 0.0 : std::atan2(-d.z(), d.x());
  const double eps = 1e-12;
  if (a < alpha_min - eps || a > alpha_max + eps || b < beta_min - eps || b > beta_max + eps) return false;
  col = cols == 1 ? 0.0 : (a - alpha_min) / (alpha_max - alpha_min) * (cols - 1);
  row = rows == 1 ? 0.0 : (b - beta_min) / (beta_max - beta_min) * (rows - 1);
  return true;
}

namespace {

// One geom of the world as the caster sees it: its primitive, its frame and a bounding sphere.
struct Primitive {
  ShapeType type;
  Eigen::Vector3d dims;
  Eigen::Matrix3d to_local;  // world -> primitive rotation
  Eigen::Vector3d position;  // world
  Eigen::Vector3d half;      // half-sides of the primitive's bounding box in its frame, m
  double radius;             // bounding sphere about position, m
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
        break;
      case dSphereClass:
        p.type = ShapeType::Sphere;
        p.dims = {dGeomSphereGetRadius(g), 0, 0};
        break;
      case dCylinderClass:
        dGeomCylinderGetParams(g, &v[0], &v[1]);
        p.type = ShapeType::Cylinder;
        p.dims = {v[0], v[1], 0};
        break;
      case dCapsuleClass:
        dGeomCapsuleGetParams(g, &v[0], &v[1]);
        p.type = ShapeType::Capsule;
        p.dims = {v[0], v[1], 0};
        break;
      default:
        continue;  // the ground plane is cast analytically on its own
    }
    const Shape shape{p.type, p.dims, {}};
    p.half = shape.half_extents();
    p.radius = shape.bounding_radius();
    const dReal* pos = dGeomGetPosition(g);
    dQuaternion q;
    dGeomGetQuaternion(g, q);
    p.position = {pos[0], pos[1], pos[2]};
    p.to_local = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix().transpose();
    out.push_back(p);
  }
}

// Standard normal deviates by Marsaglia and Tsang's ziggurat (128 layers), drawing its uniform
// bits from a counter-based stream: deviate(key) depends on key alone, so the noise of a beam is
// a function of (seed, row, col) whatever was scanned before. About 99% of deviates cost one hash
// and one multiply; the rest take the exact wedge and tail corrections.
class Ziggurat {
 public:
  Ziggurat() {
    constexpr double m = 2147483648.0;  // 2^31
    double d = kR, t = d;
    const double q = kArea / std::exp(-0.5 * d * d);
    k_[0] = static_cast<std::uint32_t>((d / q) * m);
    k_[1] = 0;
    w_[0] = q / m;
    w_[127] = d / m;
    f_[0] = 1.0;
    f_[127] = std::exp(-0.5 * d * d);
    for (int i = 126; i >= 1; --i) {
      d = std::sqrt(-2.0 * std::log(kArea / d + std::exp(-0.5 * d * d)));
      k_[i + 1] = static_cast<std::uint32_t>((d / t) * m);
      t = d;
      f_[i] = std::exp(-0.5 * d * d);
      w_[i] = d / m;
    }
  }

  double operator()(std::uint64_t key) const {
    std::uint64_t draw = 0;
    auto next = [&] { return mix64(key + 0xd1b54a32d192ed03ULL * ++draw); };
    auto uniform = [&] { return (static_cast<double>(next() >> 11) + 1.0) * 0x1.0p-53; };  // (0, 1]
    for (;;) {
      const std::uint64_t h = next();
      const auto hz = static_cast<std::int32_t>(static_cast<std::uint32_t>(h >> 32));  // value bits
      const int iz = static_cast<int>(h & 127);                                        // layer bits
      const double x = hz * w_[iz];
      if (static_cast<std::uint32_t>(std::abs(static_cast<std::int64_t>(hz))) < k_[iz]) return x;  // inside
      if (iz == 0) {                                                                               // the tail beyond r
        double tx, ty;
        do {
          tx = -std::log(uniform()) / kR;
          ty = -std::log(uniform());
        } while (ty + ty < tx * tx);
        return hz > 0 ? kR + tx : -kR - tx;
      }
      if (f_[iz] + uniform() * (f_[iz - 1] - f_[iz]) < std::exp(-0.5 * x * x)) return x;  // the wedge
    }
  }

 private:
  static constexpr double kR = 3.442619855899;          // start of the tail
  static constexpr double kArea = 9.91256303526217e-3;  // area of each layer
  std::uint32_t k_[128];
  double w_[128], f_[128];
};

const Ziggurat& ziggurat() {
  static const Ziggurat z;
  return z;
}

// The mirror angles (rad) at which the beams of a slice can meet a primitive, from the section of
// its bounding box by the slice's plane: that section is a convex polygon, and the beams that reach
// it are those between its extreme vertex angles, over its part with s >= 0 (beams have
// s = sin(alpha) >= 0). The slice plane is o + s u + t v, given in the primitive's frame (lo, lu,
// lv, normal ln). False when no beam can reach it; lo and hi span [0, pi] when the origin is inside.
bool section_angles(const Primitive& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& lu, const Eigen::Vector3d& lv,
                    const Eigen::Vector3d& ln, double& lo_angle, double& hi_angle) {
  const Eigen::Vector3d& h = p.half;
  Eigen::Vector3d corner[8];
  double f[8];  // signed distance of each corner from the plane
  for (int k = 0; k < 8; ++k) {
    corner[k] = {(k & 1) ? h.x() : -h.x(), (k & 2) ? h.y() : -h.y(), (k & 4) ? h.z() : -h.z()};
    f[k] = ln.dot(corner[k] - lo);
  }
  lo_angle = kNoHit, hi_angle = -kNoHit;
  auto vertex = [&](const Eigen::Vector3d& q) {
    const Eigen::Vector3d r = q - lo;
    const double su = lu.dot(r);
    if (su < 0) return;  // behind the beams' half-plane
    const double a = std::atan2(su, lv.dot(r));
    lo_angle = std::min(lo_angle, a), hi_angle = std::max(hi_angle, a);
  };
  for (int k = 0; k < 8; ++k)
    for (int bit : {1, 2, 4}) {
      if (k & bit) continue;
      const int l = k | bit;  // the edge from corner k to corner l
      if (f[k] == 0) vertex(corner[k]);
      if (f[l] == 0) vertex(corner[l]);
      if ((f[k] < 0 && f[l] > 0) || (f[k] > 0 && f[l] < 0))
        vertex(corner[k] + (corner[l] - corner[k]) * (f[k] / (f[k] - f[l])));
    }
  // Where the section crosses s = 0, the line lo + t lv: its ends are vertices at alpha = 0 (t > 0)
  // or pi (t < 0) of the part with s >= 0.
  double t_in, t_out;
  if (line_box_interval(lo, lv, h, t_in, t_out)) {
    if (t_in <= 0 && t_out >= 0) {  // the origin is inside the box: every beam may hit
      lo_angle = 0, hi_angle = M_PI;
      return true;
    }
    if (t_out > 0) lo_angle = std::min(lo_angle, 0.0), hi_angle = std::max(hi_angle, 0.0);
    if (t_in < 0) lo_angle = std::min(lo_angle, M_PI), hi_angle = std::max(hi_angle, M_PI);
  }
  return lo_angle <= hi_angle;
}

// Casts the beams [j0, j1] of a slice at one primitive (its frame), keeping the nearest return per
// beam; `near` bounds any hit on it from below, so beams already nearer are skipped.
template <ShapeType Type>
void cast_columns(const Primitive& p, Ray local, const Eigen::Vector3d& lu, const Eigen::Vector3d& lv,
                  const double* sin_a, const double* cos_a, int j0, int j1, double near, double* best) {
  for (int j = j0; j <= j1; ++j) {
    if (best[j] <= near) continue;
    local.direction = sin_a[j] * lu + cos_a[j] * lv;
    double t;
    if constexpr (Type == ShapeType::Box)
      t = intersect_box(local, p.dims);
    else if constexpr (Type == ShapeType::Sphere)
      t = intersect_sphere(local, p.dims[0]);
    else if constexpr (Type == ShapeType::Cylinder)
      t = intersect_cylinder(local, p.dims[0], p.dims[1]);
    else
      t = intersect_capsule(local, p.dims[0], p.dims[1]);
    if (t < best[j]) best[j] = t;
  }
}

void cast_analytic(std::vector<Primitive> prims, const Pose& frame, const ScannerConfig& c, RangeImage& img) {
  const Eigen::Matrix3d R = frame.orientation.toRotationMatrix();
  const Eigen::Vector3d& o = frame.position;
  const double da = c.cols > 1 ? (c.alpha_max - c.alpha_min) / (c.cols - 1) : 1.0;
  // Nearest first, so that beams stopped by near surfaces skip what lies behind them.
  std::sort(prims.begin(), prims.end(), [&](const Primitive& a, const Primitive& b) {
    return (a.position - o).norm() - a.radius < (b.position - o).norm() - b.radius;
  });
  std::vector<double> sin_a(c.cols), cos_a(c.cols);
  for (int j = 0; j < c.cols; ++j) {
    sin_a[j] = std::sin(img.alphas[j]);
    cos_a[j] = std::cos(img.alphas[j]);
  }
  // Beyond this many columns a primitive's exact section is worth computing (about as costly as
  // a few dozen beam tests) to narrow its bounding circle's columns.
  constexpr int kSectionColumns = 32;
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
    // Each primitive whose bounding sphere meets the slice's half-plane, over the columns it subtends.
    for (const Primitive& p : prims) {
      const Eigen::Vector3d rel = p.position - o;
      const double off = n.dot(rel);
      if (std::abs(off) > p.radius) continue;
      const double rho = std::sqrt(p.radius * p.radius - off * off);  // bounding circle in the slice
      const double x = u.dot(rel), y = v.dot(rel), dist = std::hypot(x, y);
      if (x < -rho || dist - rho > c.max_range) continue;  // wholly behind the beams, or out of range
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
      if (j1 - j0 > kSectionColumns) {
        double a0, a1;
        if (!section_angles(p, local.origin, lu, lv, p.to_local * n, a0, a1)) continue;
        j0 = std::max(j0, static_cast<int>(std::floor((a0 - c.alpha_min) / da)) - 1);
        j1 = std::min(j1, static_cast<int>(std::ceil((a1 - c.alpha_min) / da)) + 1);
        if (j0 > j1) continue;
      }
      const double near = std::max(0.0, dist - rho);
      switch (p.type) {
        case ShapeType::Box:
          cast_columns<ShapeType::Box>(p, local, lu, lv, sin_a.data(), cos_a.data(), j0, j1, near, best.data());
          break;
        case ShapeType::Sphere:
          cast_columns<ShapeType::Sphere>(p, local, lu, lv, sin_a.data(), cos_a.data(), j0, j1, near, best.data());
          break;
        case ShapeType::Cylinder:
          cast_columns<ShapeType::Cylinder>(p, local, lu, lv, sin_a.data(), cos_a.data(), j0, j1, near, best.data());
          break;
        case ShapeType::Capsule:
          cast_columns<ShapeType::Capsule>(p, local, lu, lv, sin_a.data(), cos_a.data(), j0, j1, near, best.data());
          break;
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
      dSpaceCollide2(ray, reinterpret_cast<dGeomID>(world.ode().top_space), &hit, &ode_ray_callback);
      img.ranges[static_cast<size_t>(i) * c.cols + j] = hit.best == kNoHit ? kNoReturn : static_cast<float>(hit.best);
    }
  }
  dGeomDestroy(ray);
}

}  // namespace

RangeImage scan(const Robot& robot, const ScannerConfig& config, ScanBackend backend) {
  WorldEntry entry(robot.world());  // the robot's pose and the world it scans stay this thread's for the scan
  return scan(robot.world(), robot.scanner_frame(), config, backend);
}

RangeImage scan(const World& world, const Pose& scanner, const ScannerConfig& config, ScanBackend backend) {
  WorldEntry entry(world);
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

  dGeomID housing = world.has_robot() ? world.robot().ode().scanner_geom : nullptr;
  if (backend == ScanBackend::Analytic) {
    std::vector<Primitive> prims;
    collect(world.ode().robot_space, housing, prims);
    collect(world.ode().object_space, housing, prims);
    cast_analytic(std::move(prims), scanner, config, img);
  } else {
    cast_ode(world, housing, scanner, config, img);
  }
  if (config.noise_sigma > 0) {
    const Ziggurat& zig = ziggurat();
    for (int i = img.row_begin; i < img.row_end; ++i)
      for (int j = 0; j < img.cols; ++j) {
        float& r = img.ranges[static_cast<size_t>(i) * img.cols + j];
        if (r == kNoReturn) continue;
        const std::uint64_t key = mix64(config.seed ^ mix64(static_cast<std::uint64_t>(i) * img.cols + j));
        const double noisy = r + config.noise_sigma * zig(key);
        r = static_cast<float>(std::max(0.0, noisy));
      }
  }
  return img;
}

std::vector<float> points_in_world(const RangeImage& image) {
  const std::size_t rows = static_cast<std::size_t>(image.rows), cols = static_cast<std::size_t>(image.cols);
  if (image.ranges.size() != rows * cols || image.alphas.size() != cols || image.betas.size() != rows)
    throw std::invalid_argument("range image: ranges, alphas and betas do not match rows x cols");
  std::vector<float> out(rows * cols * 3, std::numeric_limits<float>::quiet_NaN());
  const Eigen::Matrix3d R = image.scanner_pose.orientation.toRotationMatrix();
  const Eigen::Vector3d& o = image.scanner_pose.position;
  const ScannerConfig geometry;  // direction() depends on the angles alone
  for (std::size_t i = 0; i < rows; ++i)
    for (std::size_t j = 0; j < cols; ++j) {
      const float r = image.ranges[i * cols + j];
      if (!std::isfinite(r)) continue;
      const Eigen::Vector3d p = o + R * (double(r) * geometry.direction(image.alphas[j], image.betas[i]));
      for (int k = 0; k < 3; ++k) out[(i * cols + j) * 3 + k] = static_cast<float>(p[k]);
    }
  return out;
}

}  // namespace afford
