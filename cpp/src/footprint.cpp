#include "afford/footprint.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace afford {

SweptFootprint::SweptFootprint(double length, double width, std::vector<Eigen::Vector3d> poses, double margin)
    : length_(length), width_(width), poses_(std::move(poses)), margin_(margin) {
  if (!std::isfinite(length) || length <= 0 || !std::isfinite(width) || width <= 0)
    throw std::invalid_argument("footprint: length and width must be finite metres > 0");
  if (!std::isfinite(margin) || margin < 0) throw std::invalid_argument("footprint: margin must be finite metres >= 0");
  for (size_t k = 0; k < poses_.size(); ++k)
    if (!poses_[k].allFinite())
      throw std::invalid_argument("footprint: pose " + std::to_string(k) + " is not finite (x, y, yaw)");
}

double SweptFootprint::step() const {
  const double corner = 0.5 * std::hypot(length_, width_);
  double step = 0;
  for (size_t k = 1; k < poses_.size(); ++k) {
    const Eigen::Vector3d d = poses_[k] - poses_[k - 1];
    step = std::max(step, std::hypot(d.x(), d.y()) + corner * std::abs(std::remainder(d.z(), 2 * M_PI)));
  }
  return step;
}

std::array<Eigen::Vector2d, 4> SweptFootprint::corners(size_t k) const {
  if (k >= poses_.size())
    throw std::out_of_range("footprint: pose " + std::to_string(k) + " of " + std::to_string(poses_.size()));
  const Eigen::Vector3d& q = poses_[k];
  const double hx = length_ / 2 + margin_, hy = width_ / 2 + margin_, c = std::cos(q.z()), s = std::sin(q.z());
  std::array<Eigen::Vector2d, 4> out;
  const double local[4][2] = {{hx, hy}, {-hx, hy}, {-hx, -hy}, {hx, -hy}};
  for (int i = 0; i < 4; ++i)
    out[i] = {q.x() + c * local[i][0] - s * local[i][1], q.y() + s * local[i][0] + c * local[i][1]};
  return out;
}

size_t SweptFootprint::first_holding(const Eigen::Vector2d& point) const {
  const double hx = length_ / 2 + margin_, hy = width_ / 2 + margin_;
  for (size_t k = 0; k < poses_.size(); ++k) {
    const Eigen::Vector3d& q = poses_[k];
    const double c = std::cos(q.z()), s = std::sin(q.z()), dx = point.x() - q.x(), dy = point.y() - q.y();
    if (std::abs(c * dx + s * dy) <= hx && std::abs(-s * dx + c * dy) <= hy) return k;
  }
  return poses_.size();
}

size_t SweptFootprint::first_reaching(const Shape& shape, const Pose& at, double extra) const {
  const double m = margin_ + extra;
  const double hx = length_ / 2, hy = width_ / 2;
  const Eigen::Vector2d c = at.position.head<2>();
  const Eigen::Matrix3d R = at.orientation.toRotationMatrix();
  const Eigen::Vector3d h = shape.half_extents();
  Eigen::Vector2d axis[3];  // the bounding box's projected half-axes
  for (int i = 0; i < 3; ++i) axis[i] = R.col(i).head<2>() * h[i];
  const bool disc = shape.type == ShapeType::Sphere;
  for (size_t k = 0; k < poses_.size(); ++k) {
    const Eigen::Vector3d& q = poses_[k];
    const Eigen::Vector2d ux(std::cos(q.z()), std::sin(q.z())), uy(-ux.y(), ux.x()), d = c - q.head<2>();
    bool reach;
    if (disc) {  // distance from the centre to the footprint rectangle
      const double lx = std::max(0.0, std::abs(ux.dot(d)) - hx), ly = std::max(0.0, std::abs(uy.dot(d)) - hy);
      reach = std::hypot(lx, ly) < h.x() + m;
    } else {
      // Separating axes of the rectangle grown by m on every side (it holds every point within m of
      // the footprint) and the projected box: the rectangle's two axes and the normals of the box's
      // projected edges. Out of reach when one separates them.
      auto apart = [&](const Eigen::Vector2d& n) {
        const double box = std::abs(axis[0].dot(n)) + std::abs(axis[1].dot(n)) + std::abs(axis[2].dot(n));
        const double rect = (hx + m) * std::abs(ux.dot(n)) + (hy + m) * std::abs(uy.dot(n));
        return std::abs(d.dot(n)) > box + rect;
      };
      reach = !(apart(ux) || apart(uy));
      for (int i = 0; i < 3 && reach; ++i)
        if (axis[i].squaredNorm() > 1e-18) reach = !apart(Eigen::Vector2d(-axis[i].y(), axis[i].x()));
    }
    if (reach) return k;
  }
  return poses_.size();
}

std::vector<Eigen::Vector2d> SweptFootprint::samples(double spacing) const {
  if (!std::isfinite(spacing) || spacing <= 0)
    throw std::invalid_argument("footprint: spacing must be finite metres > 0");
  const double lx = length_ + 2 * margin_, ly = width_ + 2 * margin_;
  const int nx = std::max(2, static_cast<int>(std::ceil(lx / spacing)) + 1);
  const int ny = std::max(2, static_cast<int>(std::ceil(ly / spacing)) + 1);
  std::vector<Eigen::Vector2d> out;
  out.reserve(poses_.size() * nx * ny);
  for (const Eigen::Vector3d& q : poses_) {
    const double c = std::cos(q.z()), s = std::sin(q.z());
    for (int i = 0; i < nx; ++i) {
      const double bx = -lx / 2 + lx * i / (nx - 1);
      for (int j = 0; j < ny; ++j) {
        const double by = -ly / 2 + ly * j / (ny - 1);
        out.emplace_back(q.x() + c * bx - s * by, q.y() + s * bx + c * by);
      }
    }
  }
  return out;
}

}  // namespace afford
