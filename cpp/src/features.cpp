#include "afford/features.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace afford {

FeatureLayout::FeatureLayout(int grid_rows, int grid_cols, int bins, int pixels_per_grid)
    : grid_rows_(grid_rows), grid_cols_(grid_cols), bins_(bins), pixels_(pixels_per_grid) {
  if (grid_rows < 1 || grid_cols < 1 || bins < 1 || pixels_per_grid < 1)
    throw std::invalid_argument("feature layout: grid counts, bins and pixels per grid must be >= 1");
}

FeatureLocation FeatureLayout::locate(int index) const {
  if (index < 0 || index >= size())
    throw std::out_of_range("feature index " + std::to_string(index) + " outside [0, " + std::to_string(size()) + ")");
  const int grid = index / per_grid(), k = index % per_grid();
  FeatureLocation f{grid / grid_cols_, grid % grid_cols_, FeatureKind::MinRange, 0};
  if (k < 3)
    f.kind = static_cast<FeatureKind>(k);
  else if (k < 3 + bins_)
    f.kind = FeatureKind::Theta, f.bin = k - 3;
  else
    f.kind = FeatureKind::Phi, f.bin = k - 3 - bins_;
  return f;
}

int FeatureLayout::index(const FeatureLocation& f) const {
  const bool histogram = f.kind == FeatureKind::Theta || f.kind == FeatureKind::Phi;
  if (f.grid_row < 0 || f.grid_row >= grid_rows_ || f.grid_col < 0 || f.grid_col >= grid_cols_ ||
      (histogram ? (f.bin < 0 || f.bin >= bins_) : f.bin != 0))
    throw std::out_of_range("feature location outside the layout (grid " + std::to_string(f.grid_row) + ", " +
                            std::to_string(f.grid_col) + ", bin " + std::to_string(f.bin) + ")");
  const int base = (f.grid_row * grid_cols_ + f.grid_col) * per_grid();
  switch (f.kind) {
    case FeatureKind::MinRange:
      return base;
    case FeatureKind::MaxRange:
      return base + 1;
    case FeatureKind::MeanRange:
      return base + 2;
    case FeatureKind::Theta:
      return base + 3 + f.bin;
    case FeatureKind::Phi:
      return base + 3 + bins_ + f.bin;
  }
  return base;
}

std::string FeatureLayout::name(int index) const {
  const FeatureLocation f = locate(index);
  char grid[32], bin[16];
  std::snprintf(grid, sizeof grid, "g%02d_%02d.", f.grid_row, f.grid_col);
  std::snprintf(bin, sizeof bin, "[%02d]", f.bin);
  switch (f.kind) {
    case FeatureKind::MinRange:
      return std::string(grid) + "min";
    case FeatureKind::MaxRange:
      return std::string(grid) + "max";
    case FeatureKind::MeanRange:
      return std::string(grid) + "mean";
    case FeatureKind::Theta:
      return std::string(grid) + "theta" + bin;
    case FeatureKind::Phi:
      return std::string(grid) + "phi" + bin;
  }
  return grid;
}

double FeatureLayout::bin_low_deg(FeatureKind kind, int bin) const {
  if (kind == FeatureKind::Theta) return -180.0 + 360.0 * bin / bins_;
  if (kind == FeatureKind::Phi) return 180.0 * bin / bins_;
  throw std::invalid_argument("only theta and phi features have bins");
}

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// The downscaled image over a window of pixels (plus a one-pixel margin for the normals), with its
// points. Every value depends on the source beams alone and is computed by the same arithmetic
// whatever the window, so any set of grids sees exactly what the whole image gives.
class Downscaled {
 public:
  Downscaled(const RangeImage& img, int row0, int row1, int col0, int col1)
      : rows_(img.rows / 2),
        cols_(img.cols / 2),
        r0_(std::max(0, row0 - 1)),
        c0_(std::max(0, col0 - 1)),
        h_(std::min(rows_, row1 + 1) - r0_),
        w_(std::min(cols_, col1 + 1) - c0_),
        range_(static_cast<size_t>(h_) * w_),
        point_(static_cast<size_t>(h_) * w_) {
    std::vector<double> sin_a(w_), cos_a(w_);
    for (int j = 0; j < w_; ++j) {
      const int c = c0_ + j;
      const double a = 0.5 * (img.alphas[2 * c] + img.alphas[2 * c + 1]);
      sin_a[j] = std::sin(a);
      cos_a[j] = std::cos(a);
    }
    for (int i = 0; i < h_; ++i) {
      const int r = r0_ + i;
      const double b = 0.5 * (img.betas[2 * r] + img.betas[2 * r + 1]);
      const double sin_b = std::sin(b), cos_b = std::cos(b);
      const float* top = img.ranges.data() + static_cast<size_t>(2 * r) * img.cols;
      const float* bottom = top + img.cols;
      for (int j = 0; j < w_; ++j) {
        const int c = 2 * (c0_ + j);
        // Mean of the 2 x 2 beams' returns, always summed in the same order.
        float sum = 0;
        int n = 0;
        for (float v : {top[c], top[c + 1], bottom[c], bottom[c + 1]})
          if (v != kNoReturn) sum += v, ++n;
        const float mean = n ? sum / n : kNoReturn;
        range_[i * w_ + j] = mean;
        point_[i * w_ + j] = Eigen::Vector3d::Zero();
        if (mean != kNoReturn)
          point_[i * w_ + j] = double(mean) * Eigen::Vector3d(sin_a[j] * cos_b, cos_a[j], -sin_a[j] * sin_b);
      }
    }
  }

  // Mean range of a pixel of the window (kNoReturn if none of its beams returned), metres.
  float range(int i, int j) const { return range_[(i - r0_) * w_ + (j - c0_)]; }
  // The point of a pixel in the scanner frame; false when it has no return or lies outside the image.
  bool point(int i, int j, Eigen::Vector3d& p) const {
    if (i < 0 || j < 0 || i >= rows_ || j >= cols_) return false;
    const size_t k = static_cast<size_t>(i - r0_) * w_ + (j - c0_);
    if (range_[k] == kNoReturn) return false;
    p = point_[k];
    return true;
  }
  // The unit normal of a pixel, facing the scanner; false when no neighbour pair returned.
  bool normal(int i, int j, Eigen::Vector3d& n) const {
    Eigen::Vector3d p, q[4];
    if (!point(i, j, p)) return false;
    // Right, up, left, down: consecutive pairs turn counter-clockwise in the image.
    const bool ok[4] = {point(i, j + 1, q[0]), point(i - 1, j, q[1]), point(i, j - 1, q[2]), point(i + 1, j, q[3])};
    n.setZero();
    int pairs = 0;
    for (int k = 0; k < 4; ++k) {
      const int l = (k + 1) % 4;
      if (!ok[k] || !ok[l]) continue;
      n += (q[k] - p).cross(q[l] - p);
      ++pairs;
    }
    const double len = n.norm();
    if (pairs == 0 || !(len > 0)) return false;
    n /= len;
    if (n.dot(p) > 0) n = -n;  // face the scanner
    return true;
  }

 private:
  int rows_, cols_;      // the whole downscaled image
  int r0_, c0_, h_, w_;  // the window held, margin included
  std::vector<float> range_;
  std::vector<Eigen::Vector3d> point_;
};

// The 39 (3 + 2 bins) features of one grid, written to out.
void grid_features(const Downscaled& d, const FeatureLayout& L, int grid_row, int grid_col, double max_range,
                   float* out) {
  const int s = L.pixels_per_grid(), bins = L.bins();
  float lo = kNoReturn, hi = -kNoReturn;
  double sum = 0;
  int returns = 0, normals = 0;
  std::vector<int> theta(bins, 0), phi(bins, 0);
  for (int i = grid_row * s; i < (grid_row + 1) * s; ++i)
    for (int j = grid_col * s; j < (grid_col + 1) * s; ++j) {
      const float r = d.range(i, j);
      if (r == kNoReturn) continue;
      lo = std::min(lo, r);
      hi = std::max(hi, r);
      sum += r;
      ++returns;
      Eigen::Vector3d n;
      if (!d.normal(i, j, n)) continue;
      const double ph = std::acos(std::clamp(n.z(), -1.0, 1.0)) * kRadToDeg;  // [0, 180]
      const double th = std::atan2(n.y(), -n.x() + 0.0) * kRadToDeg;          // (-180, 180]
      ++phi[std::min(bins - 1, static_cast<int>(ph / (180.0 / bins)))];
      ++theta[std::min(bins - 1, static_cast<int>((th + 180.0) / (360.0 / bins)))];
      ++normals;
    }
  out[0] = returns ? lo : static_cast<float>(max_range);
  out[1] = returns ? hi : static_cast<float>(max_range);
  out[2] = returns ? static_cast<float>(sum / returns) : static_cast<float>(max_range);
  for (int b = 0; b < bins; ++b) {
    out[3 + b] = normals ? static_cast<float>(theta[b]) / normals : 0.0f;
    out[3 + bins + b] = normals ? static_cast<float>(phi[b]) / normals : 0.0f;
  }
}

void check_size(const RangeImage& image, const FeatureLayout& L) {
  if (image.rows != 2 * L.image_rows() || image.cols != 2 * L.image_cols() ||
      image.ranges.size() != static_cast<size_t>(image.rows) * image.cols ||
      image.alphas.size() != static_cast<size_t>(image.cols) || image.betas.size() != static_cast<size_t>(image.rows))
    throw std::invalid_argument("features need a " + std::to_string(2 * L.image_rows()) + " x " +
                                std::to_string(2 * L.image_cols()) + " range image with its angles, got " +
                                std::to_string(image.rows) + " x " + std::to_string(image.cols));
  for (float r : image.ranges)
    if (std::isnan(r) || r < 0 || (std::isinf(r) && r != kNoReturn))
      throw std::invalid_argument(
          "range image holds a NaN, negative or -inf range: expected metres >= 0 or +inf "
          "(no return)");
}

}  // namespace

std::vector<float> extract_features(const RangeImage& image, const FeatureLayout& layout) {
  check_size(image, layout);
  const Downscaled d(image, 0, layout.image_rows(), 0, layout.image_cols());
  std::vector<float> out(layout.size());
  for (int gr = 0; gr < layout.grid_rows(); ++gr)
    for (int gc = 0; gc < layout.grid_cols(); ++gc)
      grid_features(d, layout, gr, gc, image.max_range,
                    out.data() + (gr * layout.grid_cols() + gc) * layout.per_grid());
  return out;
}

std::vector<float> extract_grid_features(const RangeImage& image, const std::vector<int>& grids,
                                         const FeatureLayout& layout) {
  check_size(image, layout);
  const int n = layout.grid_rows() * layout.grid_cols();
  for (int g : grids)
    if (g < 0 || g >= n)
      throw std::out_of_range("grid " + std::to_string(g) + " outside [0, " + std::to_string(n) + ")");
  std::vector<float> out(grids.size() * layout.per_grid());
  const int s = layout.pixels_per_grid();
  for (size_t k = 0; k < grids.size(); ++k) {
    const int gr = grids[k] / layout.grid_cols(), gc = grids[k] % layout.grid_cols();
    const Downscaled d(image, gr * s, (gr + 1) * s, gc * s, (gc + 1) * s);  // this grid and its margin
    grid_features(d, layout, gr, gc, image.max_range, out.data() + k * layout.per_grid());
  }
  return out;
}

void extract_features_batch(const float* ranges, std::size_t n, const std::vector<double>& alphas,
                            const std::vector<double>& betas, double max_range, const FeatureLayout& layout,
                            float* out) {
  RangeImage img;
  img.rows = static_cast<int>(betas.size());
  img.cols = static_cast<int>(alphas.size());
  img.row_begin = 0;
  img.row_end = img.rows;
  img.max_range = max_range;
  img.alphas = alphas;
  img.betas = betas;
  const std::size_t per = static_cast<std::size_t>(img.rows) * img.cols;
  for (std::size_t k = 0; k < n; ++k) {
    img.ranges.assign(ranges + k * per, ranges + (k + 1) * per);
    const std::vector<float> f = extract_features(img, layout);
    std::copy(f.begin(), f.end(), out + k * layout.size());
  }
}

}  // namespace afford
