#include "afford/features.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "afford/simd.hpp"

namespace afford {

FeatureLayout::FeatureLayout(int grid_rows, int grid_cols, int bins, int pixels_per_grid)
    : grid_rows_(grid_rows), grid_cols_(grid_cols), bins_(bins), pixels_(pixels_per_grid) {
  if (grid_rows < 1 || grid_cols < 1 || bins < 1 || pixels_per_grid < 1)
    throw std::invalid_argument("feature layout: grid counts, bins and pixels per grid must be >= 1");
}

int FeatureLayout::grid_of_beam(double row, double col) const {
  if (!std::isfinite(row) || !std::isfinite(col))
    throw std::invalid_argument("beam (" + std::to_string(row) + ", " + std::to_string(col) + ") is not finite");
  const auto beam = [](double v, int n) { return static_cast<int>(std::clamp(std::round(v), 0.0, n - 1.0)); };
  return beam(row, beam_rows()) / beams_per_grid() * grid_cols_ + beam(col, beam_cols()) / beams_per_grid();
}

std::pair<int, int> FeatureLayout::grid_features(int grid) const {
  if (grid < 0 || grid >= grid_rows_ * grid_cols_)
    throw std::out_of_range("grid " + std::to_string(grid) + " outside [0, " + std::to_string(grid_rows_ * grid_cols_) +
                            ")");
  return {grid * per_grid(), (grid + 1) * per_grid()};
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

int FeatureLayout::mirrored(int index) const {
  FeatureLocation f = locate(index);
  f.grid_col = grid_cols_ - 1 - f.grid_col;
  if (f.kind == FeatureKind::Theta) f.bin = bins_ - 1 - f.bin;
  return this->index(f);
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

int detail::features_simd_supported() { return cpu_simd_level(); }

int& detail::features_simd() {
  static int level = features_simd_supported();
  return level;
}

double FeatureLayout::bin_low_deg(FeatureKind kind, int bin) const {
  if (kind == FeatureKind::Theta) return -180.0 + 360.0 * bin / bins_;
  if (kind == FeatureKind::Phi) return 180.0 * bin / bins_;
  throw std::invalid_argument("only theta and phi features have bins");
}

namespace {

// The mean of a 2 x 2 block's returns (beams with no return left out), always summed in the same
// order; kNoReturn when none returned.
__attribute__((always_inline)) inline float mean_of_returns(float v0, float v1, float v2, float v3) {
  const float h0 = v0 != kNoReturn, h1 = v1 != kNoReturn, h2 = v2 != kNoReturn, h3 = v3 != kNoReturn;
  const float count = ((h0 + h1) + h2) + h3;
  const float sum = (((h0 > 0 ? v0 : 0.0f) + (h1 > 0 ? v1 : 0.0f)) + (h2 > 0 ? v2 : 0.0f)) + (h3 > 0 ? v3 : 0.0f);
  return count > 0 ? sum / count : kNoReturn;
}

// theta's pseudo-angle: a function of the direction (hx, hy) that increases with
// theta = atan2(hy, hx) over (-180, 180] deg (the "diamond angle", in (-2, 2]), computed with one
// division. theta >= theta_k iff P(hx, hy) >= P(cos theta_k, sin theta_k), so binning needs no
// arctangent. On the x axis it follows atan2's zeros: P = 0 for theta = 0 (and for (0, 0), whose
// theta is 0 by the definition), 2 for +180, -2 for -180 (hy = -0).
__attribute__((always_inline)) inline double pseudo_angle(double hx, double hy) {
  const double ax = std::abs(hx), ay = std::abs(hy);
  const double sum = ax + ay;
  const double q = sum > 0 ? ay / (sum > 0 ? sum : 1.0) : 0.0;  // in [0, 1] within the quadrant
  const double upper = hx >= 0 ? q : 2.0 - q;                   // theta in [0, 180] for hy >= 0; upper >= 0
  return std::copysign(upper, hy);                              // mirrored below the axis (hy = -0 included)
}

// The bins of a layout. A pixel's bin counts the interior edges at or below its angle:
// phi >= phi_k iff n_z <= cos(phi_k), theta >= theta_k iff P >= P_k. A table over the value gives
// a guess within one bin (its cells are at most half the narrowest bin wide), which one comparison
// with each of the guessed bin's two edges corrects; so the table affects speed, never a bin.
class Binner {
 public:
  explicit Binner(int bins) {
    phi_edge_.push_back(kHuge);  // edges k = 0 .. bins, outer ones unreachable
    theta_edge_.push_back(-kHuge);
    for (int k = 1; k < bins; ++k) {
      phi_edge_.push_back(std::cos(M_PI * k / bins));
      const double e = -M_PI + 2 * M_PI * k / bins;
      theta_edge_.push_back(pseudo_angle(std::cos(e), std::sin(e)));
    }
    phi_edge_.push_back(-kHuge);
    theta_edge_.push_back(kHuge);
    // n_z spans [-1, 1] and P (-2, 2]: cells of at most half the narrowest gap between edges.
    phi_table_ = table(
        phi_edge_, -1.0, 1.0,
        [](double v, const std::vector<double>& e) {
          int b = 0;
          for (size_t k = 1; k + 1 < e.size(); ++k) b += v <= e[k];
          return b;
        },
        phi_scale_);
    theta_table_ = table(
        theta_edge_, -2.0, 2.0,
        [](double v, const std::vector<double>& e) {
          int b = 0;
          for (size_t k = 1; k + 1 < e.size(); ++k) b += v >= e[k];
          return b;
        },
        theta_scale_);
  }

  int phi(double nz) const {
    const int g = phi_table_[cell(nz, -1.0, phi_scale_, phi_table_.size())];
    return g + (nz <= phi_edge_[g + 1]) - (nz > phi_edge_[g]);
  }
  int theta(double p) const {
    const int g = theta_table_[cell(p, -2.0, theta_scale_, theta_table_.size())];
    return g + (p >= theta_edge_[g + 1]) - (p < theta_edge_[g]);
  }

 private:
  static constexpr double kHuge = 1e300;
  static size_t cell(double v, double lo, double scale, size_t n) {
    const double c = (v - lo) * scale;
    return static_cast<size_t>(std::clamp(c, 0.0, static_cast<double>(n - 1)));
  }
  template <class Bin>
  static std::vector<int> table(const std::vector<double>& edges, double lo, double hi, Bin bin, double& scale) {
    double gap = hi - lo;
    for (size_t k = 1; k + 2 < edges.size(); ++k) gap = std::min(gap, std::abs(edges[k + 1] - edges[k]));
    const size_t n = std::min<size_t>(1u << 22, static_cast<size_t>(std::ceil(2.0 * (hi - lo) / gap)) + 1);
    scale = n / (hi - lo);
    std::vector<int> t(n);
    for (size_t q = 0; q < n; ++q) t[q] = bin(lo + (q + 0.5) / scale, edges);  // the bin at the cell's centre
    return t;
  }

  std::vector<double> phi_edge_, theta_edge_;
  std::vector<int> phi_table_, theta_table_;
  double phi_scale_ = 0, theta_scale_ = 0;  // cells per unit of n_z and of P
};

// The per-pixel kernels below are written without branches so that the compiler vectorises them,
// and are compiled three times: for the baseline CPU, AVX2 and AVX-512 (the best the CPU has runs).
// Every copy performs the same IEEE operations in the same order (no fused multiply-adds:
// -ffp-contract=off), so every CPU gives the same bits, and a grid computed alone equals the whole
// image's.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define AFFORD_FEATURES_AVX2 1
#endif
// The loops' outputs alias none of their inputs: GCC needs telling so to vectorise them without
// run-time alias checks (it gives up above ten); clang checks at run time on its own, and a request
// it cannot honour (under the sanitizers) would only warn.
#if defined(__clang__)
#define AFFORD_NO_ALIAS_LOOP
#else
#define AFFORD_NO_ALIAS_LOOP _Pragma("GCC ivdep")
#endif

// Pixels j0 .. j1 - 1 of a downscaled row: the 2 x 2 means of the beams' returns (top and bottom
// rows, from column 2 j + 2 c0) and the points they give in the scanner frame.
struct FillArgs {
  const float *top, *bottom;
  int c0;
  const double *sin_a, *cos_a;
  double sin_b, cos_b;
  float* range;
  double *x, *y, *z, *valid;
};

__attribute__((always_inline)) inline void fill_kernel(const FillArgs& a, int j0, int j1) {
  // Local restrict pointers: the outputs alias neither the inputs nor one another.
  const float* __restrict top = a.top + 2 * a.c0;
  const float* __restrict bottom = a.bottom + 2 * a.c0;
  const double* __restrict sin_a = a.sin_a;
  const double* __restrict cos_a = a.cos_a;
  float* __restrict range = a.range;
  double* __restrict x = a.x, * __restrict y = a.y, * __restrict z = a.z, * __restrict valid = a.valid;
  const double sin_b = a.sin_b, cos_b = a.cos_b;
  AFFORD_NO_ALIAS_LOOP
  for (int j = j0; j < j1; ++j) {
    const float mean = mean_of_returns(top[2 * j], top[2 * j + 1], bottom[2 * j], bottom[2 * j + 1]);
    const bool hit = mean != kNoReturn;
    const double m = hit ? static_cast<double>(mean) : 0.0;
    range[j] = mean;
    valid[j] = hit ? 1.0 : 0.0;
    x[j] = m * (sin_a[j] * cos_b), y[j] = m * cos_a[j], z[j] = m * (-sin_a[j] * sin_b);
  }
}

// The normals of pixels 1 .. w - 2 of the middle row (see Strip::normals for the definition).
struct NormalArgs {
  const double *X, *Y, *Z, *V;      // middle row
  const double *ux, *uy, *uz, *uv;  // row above
  const double *dx, *dy, *dz, *dv;  // row below
  double *nz, *p, *has;
};

__attribute__((always_inline)) inline void normals_kernel(const NormalArgs& args, int w) {
  // Local restrict pointers: the outputs alias neither the inputs nor one another.
  const double* __restrict X = args.X, * __restrict Y = args.Y, * __restrict Z = args.Z, * __restrict V = args.V;
  const double* __restrict ux = args.ux, * __restrict uy = args.uy, * __restrict uz = args.uz, * __restrict uv = args.uv;
  const double* __restrict dx = args.dx, * __restrict dy = args.dy, * __restrict dz = args.dz, * __restrict dv = args.dv;
  double* __restrict out_nz = args.nz, * __restrict out_p = args.p, * __restrict out_has = args.has;
  AFFORD_NO_ALIAS_LOOP
  for (int j = 1; j < w - 1; ++j) {
    const double x = X[j], y = Y[j], z = Z[j];
    // Neighbours relative to p: right, up, left, down.
    const double ax = X[j + 1] - x, ay = Y[j + 1] - y, az = Z[j + 1] - z;
    const double bx = ux[j] - x, by = uy[j] - y, bz = uz[j] - z;
    const double cx = X[j - 1] - x, cy = Y[j - 1] - y, cz = Z[j - 1] - z;
    const double ex = dx[j] - x, ey = dy[j] - y, ez = dz[j] - z;
    const double va = V[j + 1], vb = uv[j], vc = V[j - 1], ve = dv[j];
    // All four pairs: a x b + b x c + c x d + d x a = (a - c) x (b - d), right - left across up - down.
    const double rx = X[j + 1] - X[j - 1], ry = Y[j + 1] - Y[j - 1], rz = Z[j + 1] - Z[j - 1];
    const double sx = ux[j] - dx[j], sy = uy[j] - dy[j], sz = uz[j] - dz[j];
    // Fewer: each counter-clockwise pair weighted 1 when both its neighbours returned, else 0.
    const double w0 = va * vb, w1 = vb * vc, w2 = vc * ve, w3 = ve * va;
    const double nxw =
        ((w0 * (ay * bz - az * by) + w1 * (by * cz - bz * cy)) + w2 * (cy * ez - cz * ey)) + w3 * (ey * az - ez * ay);
    const double nyw =
        ((w0 * (az * bx - ax * bz) + w1 * (bz * cx - bx * cz)) + w2 * (cz * ex - cx * ez)) + w3 * (ez * ax - ex * az);
    const double nzw =
        ((w0 * (ax * by - ay * bx) + w1 * (bx * cy - by * cx)) + w2 * (cx * ey - cy * ex)) + w3 * (ex * ay - ey * ax);
    const bool all = va * vb * vc * ve > 0;
    const double nx = all ? ry * sz - rz * sy : nxw;
    const double ny = all ? rz * sx - rx * sz : nyw;
    const double nz = all ? rx * sy - ry * sx : nzw;
    const double len2 = (nx * nx + ny * ny) + nz * nz;
    const bool ok = len2 > 0;
    const double len = std::sqrt(ok ? len2 : 1.0);
    const double scale = ((nx * x + ny * y) + nz * z > 0 ? -1.0 : 1.0) / len;  // unit, facing the scanner
    out_nz[j] = nz * scale;
    out_p[j] = pseudo_angle(-(nx * scale) + 0.0, ny * scale);
    out_has[j] = ((V[j] != 0) & ok) ? 1.0 : 0.0;
  }
}

// How many of n ranges are metres >= 0 or +inf (NaN and -inf fail r >= 0); counted in 32-bit lanes
// over blocks, so that it vectorises.
__attribute__((always_inline)) inline std::size_t count_kernel(const float* r, std::size_t n) {
  std::size_t ok = 0;
  for (std::size_t b = 0; b < n; b += 1u << 20) {
    const std::size_t e = std::min(n, b + (1u << 20));
    std::uint32_t block = 0;
    for (std::size_t i = b; i < e; ++i) block += r[i] >= 0.0f;
    ok += block;
  }
  return ok;
}

std::size_t count_portable(const float* r, std::size_t n) { return count_kernel(r, n); }
void fill_portable(const FillArgs& a, int j0, int j1) { fill_kernel(a, j0, j1); }
void normals_portable(const NormalArgs& a, int w) { normals_kernel(a, w); }
#ifdef AFFORD_FEATURES_AVX2
__attribute__((target("avx2"))) void fill_avx2(const FillArgs& a, int j0, int j1) { fill_kernel(a, j0, j1); }
__attribute__((target("avx2"))) void normals_avx2(const NormalArgs& a, int w) { normals_kernel(a, w); }
__attribute__((target("avx2"))) std::size_t count_avx2(const float* r, std::size_t n) { return count_kernel(r, n); }
__attribute__((target("avx512f"))) std::size_t count_avx512(const float* r, std::size_t n) {
  return count_kernel(r, n);
}
__attribute__((target("avx512f"))) void fill_avx512(const FillArgs& a, int j0, int j1) { fill_kernel(a, j0, j1); }
__attribute__((target("avx512f"))) void normals_avx512(const NormalArgs& a, int w) { normals_kernel(a, w); }
#endif

std::size_t count_ranges(const float* r, std::size_t n) {
#ifdef AFFORD_FEATURES_AVX2
  if (detail::features_simd() >= 2) return count_avx512(r, n);
  if (detail::features_simd() == 1) return count_avx2(r, n);
#endif
  return count_portable(r, n);
}

void fill_row(const FillArgs& a, int j0, int j1) {
#ifdef AFFORD_FEATURES_AVX2
  if (detail::features_simd() >= 2) return fill_avx512(a, j0, j1);
  if (detail::features_simd() == 1) return fill_avx2(a, j0, j1);
#endif
  fill_portable(a, j0, j1);
}

void normals_row(const NormalArgs& a, int w) {
#ifdef AFFORD_FEATURES_AVX2
  if (detail::features_simd() >= 2) return normals_avx512(a, w);
  if (detail::features_simd() == 1) return normals_avx2(a, w);
#endif
  normals_portable(a, w);
}

// One row of the downscaled image over a window of columns (a margin column on each side): each
// pixel's mean range and point, then its normal's bins. Columns outside the image are invalid.
// Structure of arrays, so that each pass over a row vectorises.
struct PixelRow {
  std::vector<float> range;     // m; kNoReturn when none of the 2 x 2 beams returned
  std::vector<double> x, y, z;  // point in the scanner frame, m (0 when invalid)
  std::vector<double> valid;    // 1 if the pixel returned, else 0
  void resize(int w) { range.resize(w), x.resize(w), y.resize(w), z.resize(w), valid.resize(w); }
};

// The features of a strip of grids (one grid row, grid columns [gc0, gc1)), streamed row by row
// through three rows of points, so nothing larger than a few rows is ever held. Every value is a
// function of its source beams alone, computed by the same arithmetic and accumulated in the same
// order whatever the strip, so a single grid gets exactly what the whole image gives it.
class Strip {
 public:
  Strip(const RangeImage& img, const FeatureLayout& L, const Binner& binner)
      : img_(img), L_(L), binner_(binner), rows_(img.rows / 2), cols_(img.cols / 2) {
    // Each downscaled pixel's angles: the means of its 2 x 2 beams' (rad).
    sin_col_.resize(cols_), cos_col_.resize(cols_), sin_b_.resize(rows_), cos_b_.resize(rows_);
    for (int c = 0; c < cols_; ++c) {
      const double a = 0.5 * (img.alphas[2 * c] + img.alphas[2 * c + 1]);
      sin_col_[c] = std::sin(a), cos_col_[c] = std::cos(a);
    }
    for (int r = 0; r < rows_; ++r) {
      const double b = 0.5 * (img.betas[2 * r] + img.betas[2 * r + 1]);
      sin_b_[r] = std::sin(b), cos_b_[r] = std::cos(b);
    }
  }

  // Writes the strip's grids' 39 features each, back to back, to out.
  void compute(int grid_row, int gc0, int gc1, float* out) {
    const int s = L_.pixels_per_grid(), bins = L_.bins();
    c0_ = gc0 * s - 1;
    w_ = (gc1 - gc0) * s + 2;
    column_angles();
    for (PixelRow& r : buf_) r.resize(w_);
    nz_.resize(w_), p_.resize(w_), has_.resize(w_);
    const int n = gc1 - gc0;
    lo_.assign(n, kNoReturn), hi_.assign(n, -kNoReturn), sum_.assign(n, 0.0);
    returns_.assign(n, 0), normals_.assign(n, 0), hist_.assign(static_cast<size_t>(n) * 2 * bins, 0);
    const int i0 = grid_row * s, i1 = i0 + s;
    PixelRow *up = &buf_[0], *mid = &buf_[1], *down = &buf_[2];
    fill(*up, i0 - 1);
    fill(*mid, i0);
    for (int i = i0; i < i1; ++i) {
      fill(*down, i + 1);
      normals(*up, *mid, *down);
      accumulate(*mid, n);
      std::swap(up, mid);    // mid's row becomes the one above
      std::swap(mid, down);  // and the row below becomes mid; the old up is refilled next
    }
    for (int g = 0; g < n; ++g) {
      float* f = out + static_cast<size_t>(g) * L_.per_grid();
      const float none = static_cast<float>(img_.max_range);  // a grid with no return
      f[0] = returns_[g] ? lo_[g] : none;
      f[1] = returns_[g] ? hi_[g] : none;
      f[2] = returns_[g] ? static_cast<float>(sum_[g] / returns_[g]) : none;
      const int* h = hist_.data() + static_cast<size_t>(g) * 2 * bins;
      for (int b = 0; b < 2 * bins; ++b) f[3 + b] = normals_[g] ? static_cast<float>(h[b]) / normals_[g] : 0.0f;
    }
  }

 private:
  // The window's columns' mirror angles, from the whole image's (computed once per image).
  void column_angles() {
    sin_a_.resize(w_), cos_a_.resize(w_);
    for (int j = 0; j < w_; ++j) {
      const int c = std::clamp(c0_ + j, 0, cols_ - 1);
      sin_a_[j] = sin_col_[c];
      cos_a_[j] = cos_col_[c];
    }
  }

  // Downscaled row r of the window: 2 x 2 means (returns only, summed in a fixed order) and points.
  void fill(PixelRow& row, int r) {
    const int j0 = (r < 0 || r >= rows_) ? w_ : std::max(0, -c0_), j1 = std::max(j0, std::min(w_, cols_ - c0_));
    for (int j = 0; j < w_; ++j) {  // outside the image: no return
      if (j == j0) j = j1;
      if (j >= w_) break;
      row.range[j] = kNoReturn, row.valid[j] = 0.0, row.x[j] = row.y[j] = row.z[j] = 0.0;
    }
    if (j0 >= j1) return;
    const float* top = img_.ranges.data() + static_cast<size_t>(2 * r) * img_.cols;
    fill_row(FillArgs{top, top + img_.cols, c0_, sin_a_.data(), cos_a_.data(), sin_b_[r], cos_b_[r], row.range.data(),
                      row.x.data(), row.y.data(), row.z.data(), row.valid.data()},
             j0, j1);
  }

  // Each inner pixel's unit normal facing the scanner: the sum of the cross products
  // (q_k - p) x (q_l - p) over the counter-clockwise pairs of its neighbours right, up, left, down
  // that both returned (each pair weighted 1 or 0, so the pass has no branch). Stores n_z and the
  // pseudo-angle of (-n_x, n_y); has_ is 0 where the pixel has no return or no normal.
  void normals(const PixelRow& up, const PixelRow& mid, const PixelRow& down) {
    normals_row(NormalArgs{mid.x.data(), mid.y.data(), mid.z.data(), mid.valid.data(), up.x.data(), up.y.data(),
                           up.z.data(), up.valid.data(), down.x.data(), down.y.data(), down.z.data(), down.valid.data(),
                           nz_.data(), p_.data(), has_.data()},
                w_);
  }

  // Adds the pixels of the middle row to the strip's grids.
  void accumulate(const PixelRow& mid, int n) {
    const int s = L_.pixels_per_grid(), bins = L_.bins();
    for (int g = 0; g < n; ++g) {
      int* theta = hist_.data() + static_cast<size_t>(g) * 2 * bins;
      int* phi = theta + bins;
      float lo = lo_[g], hi = hi_[g];
      double sum = sum_[g];
      int returns = 0, normals = 0;
      for (int j = 1 + g * s; j < 1 + (g + 1) * s; ++j) {
        if (mid.valid[j] == 0) continue;
        const float r = mid.range[j];
        lo = std::min(lo, r);
        hi = std::max(hi, r);
        sum += r;
        ++returns;
        if (has_[j] == 0) continue;
        ++phi[binner_.phi(nz_[j])];
        ++theta[binner_.theta(p_[j])];
        ++normals;
      }
      lo_[g] = lo, hi_[g] = hi, sum_[g] = sum;
      returns_[g] += returns, normals_[g] += normals;
    }
  }

  const RangeImage& img_;
  const FeatureLayout& L_;
  const Binner& binner_;
  int rows_, cols_;                                        // the whole downscaled image
  int c0_ = 0, w_ = 0;                                     // the window's first column (margin included) and width
  std::vector<double> sin_col_, cos_col_, sin_b_, cos_b_;  // per image column and row
  std::vector<double> sin_a_, cos_a_;                      // per window column
  PixelRow buf_[3];
  std::vector<double> nz_, p_;  // per column of the middle row
  std::vector<double> has_;     // 1 where the pixel has a normal, else 0
  std::vector<float> lo_, hi_;
  std::vector<double> sum_;
  std::vector<int> returns_, normals_, hist_;
};

void check_size(const RangeImage& image, const FeatureLayout& L) {
  if (image.rows != L.beam_rows() || image.cols != L.beam_cols() ||
      image.ranges.size() != static_cast<size_t>(image.rows) * image.cols ||
      image.alphas.size() != static_cast<size_t>(image.cols) || image.betas.size() != static_cast<size_t>(image.rows))
    throw std::invalid_argument("features need a " + std::to_string(L.beam_rows()) + " x " +
                                std::to_string(L.beam_cols()) + " range image with its angles, got " +
                                std::to_string(image.rows) + " x " + std::to_string(image.cols));
  if (!std::isfinite(image.max_range) || image.max_range <= 0)
    throw std::invalid_argument("max_range must be a finite positive number of metres, got " +
                                std::to_string(image.max_range));
  // Beam angles (rad): a NaN or infinite one would put every normal in no bin at all.
  for (const auto* angles : {&image.alphas, &image.betas})
    for (size_t i = 0; i < angles->size(); ++i)
      if (!std::isfinite((*angles)[i]) || std::abs((*angles)[i]) > 2 * M_PI)
        throw std::invalid_argument(std::string(angles == &image.alphas ? "alphas" : "betas") + "[" +
                                    std::to_string(i) + "] = " + std::to_string((*angles)[i]) +
                                    ": beam angles must be finite radians within +-2 pi");
  if (count_ranges(image.ranges.data(), image.ranges.size()) != image.ranges.size())
    throw std::invalid_argument(
        "range image holds a NaN, negative or -inf range: expected metres >= 0 or +inf "
        "(no return)");
}

}  // namespace

std::vector<float> downscale_ranges(const RangeImage& image) {
  if (image.rows % 2 || image.cols % 2 || image.ranges.size() != static_cast<size_t>(image.rows) * image.cols)
    throw std::invalid_argument("downscaling needs a range image of even rows and cols, got " +
                                std::to_string(image.rows) + " x " + std::to_string(image.cols));
  const int h = image.rows / 2, w = image.cols / 2;
  std::vector<float> out(static_cast<size_t>(h) * w);
  for (int r = 0; r < h; ++r) {
    const float* top = image.ranges.data() + static_cast<size_t>(2 * r) * image.cols;
    const float* bottom = top + image.cols;
    for (int c = 0; c < w; ++c)
      out[static_cast<size_t>(r) * w + c] =
          mean_of_returns(top[2 * c], top[2 * c + 1], bottom[2 * c], bottom[2 * c + 1]);
  }
  return out;
}

std::vector<float> extract_features(const RangeImage& image, const FeatureLayout& layout) {
  check_size(image, layout);
  const Binner binner(layout.bins());
  Strip strip(image, layout, binner);
  std::vector<float> out(layout.size());
  for (int gr = 0; gr < layout.grid_rows(); ++gr)
    strip.compute(gr, 0, layout.grid_cols(),
                  out.data() + static_cast<size_t>(gr) * layout.grid_cols() * layout.per_grid());
  return out;
}

std::vector<float> extract_grid_features(const RangeImage& image, const std::vector<int>& grids,
                                         const FeatureLayout& layout) {
  check_size(image, layout);
  const int n = layout.grid_rows() * layout.grid_cols();
  for (int g : grids)
    if (g < 0 || g >= n)
      throw std::out_of_range("grid " + std::to_string(g) + " outside [0, " + std::to_string(n) + ")");
  const Binner binner(layout.bins());
  Strip strip(image, layout, binner);
  std::vector<float> out(grids.size() * layout.per_grid());
  for (size_t k = 0; k < grids.size(); ++k) {
    const int gr = grids[k] / layout.grid_cols(), gc = grids[k] % layout.grid_cols();
    strip.compute(gr, gc, gc + 1, out.data() + k * layout.per_grid());  // this grid and its margin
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
