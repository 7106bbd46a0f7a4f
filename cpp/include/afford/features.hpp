#pragma once
// The range-image features of the thesis (section 5.2, Figures 5.4-5.8): 35,100 per scan.
//
//  1. 2 x 2 averaging: the 720 x 720 image becomes 360 x 360; a pixel is the mean of its returns
//     (no-return beams excluded; no return if none of the four returned); its angles are the means
//     of its beams' angles.
//  2. Points from (alpha, beta, r) in the scanner frame (x forward, y left, z up):
//     p = r (sin a cos b, cos a, -sin a sin b), the thesis's formulas written in this frame.
//  3. A normal per pixel: the mean of the four cross products (p1 - p) x (p2 - p) over the
//     counter-clockwise pairs of its 4-neighbours (right, up), (up, left), (left, down), (down,
//     right) that both returned; turned to face the scanner; none if no pair returned.
//  4. The normal's angles: phi = its angle from the up axis, in [0, 180] deg (floor 0, wall 90,
//     ceiling 180); theta = the heading of its horizontal part, atan2(n_y, -n_x), in (-180, 180]
//     deg: 0 for a surface faced head-on (normal along -x), +90 for one facing the robot's left
//     (normal along +y), and 0 for a normal with no horizontal part.
//  5. 30 x 30 grids of 12 x 12 pixels; per grid: minimum, maximum and mean range of its returns,
//     then the 18-bin histogram of theta (20-deg bins from -180) and of phi (10-deg bins from 0),
//     as fractions of the grid's pixels that have a normal. A grid with no return has the three
//     ranges at max_range and empty histograms: never a NaN.
#include <string>
#include <utility>
#include <vector>

#include "afford/scanner.hpp"

namespace afford {

// What one feature is.
enum class FeatureKind { MinRange, MaxRange, MeanRange, Theta, Phi };

// Where a feature sits: its grid, its kind and, for histograms, its bin.
struct FeatureLocation {
  int grid_row = 0, grid_col = 0;
  FeatureKind kind = FeatureKind::MinRange;
  int bin = 0;  // 0 for the three ranges
  bool operator==(const FeatureLocation& o) const {
    return grid_row == o.grid_row && grid_col == o.grid_col && kind == o.kind && bin == o.bin;
  }
};

// The layout of the feature vector: grid-major, 39 features a grid (min, max, mean, 18 theta bins,
// 18 phi bins). Every later stage maps indices through it, never by arithmetic of its own.
class FeatureLayout {
 public:
  FeatureLayout(int grid_rows = 30, int grid_cols = 30, int bins = 18, int pixels_per_grid = 12);
  int grid_rows() const { return grid_rows_; }
  int grid_cols() const { return grid_cols_; }
  int bins() const { return bins_; }
  int pixels_per_grid() const { return pixels_; }
  int per_grid() const { return 3 + 2 * bins_; }
  int size() const { return grid_rows_ * grid_cols_ * per_grid(); }
  // The downscaled image the grids tile (rows, cols): a pixel is the mean of 2 x 2 beams.
  int image_rows() const { return grid_rows_ * pixels_; }
  int image_cols() const { return grid_cols_ * pixels_; }
  // The scan the features read: 2 x 2 beams a pixel, so each grid spans beams_per_grid() beams
  // a side, and the range image is beam_rows() x beam_cols().
  int beams_per_grid() const { return 2 * pixels_; }
  int beam_rows() const { return 2 * image_rows(); }
  int beam_cols() const { return 2 * image_cols(); }
  // The grid (grid_row * grid_cols + grid_col) that the beam at (row, col) of the range image falls
  // in: fractional indices go to the nearest beam, and beyond the image to its edge. Throws
  // std::invalid_argument for an index that is not finite.
  int grid_of_beam(double row, double col) const;
  // The feature indices [first, last) of grid g (grid-major); throws std::out_of_range outside the grids.
  std::pair<int, int> grid_features(int grid) const;
  // Index -> location and back; both throw std::out_of_range naming the bad value.
  FeatureLocation locate(int index) const;
  int index(const FeatureLocation& where) const;
  // The feature that feature `index` becomes when the scene is mirrored left to right (y -> -y in
  // the robot frame), for a scan whose mirror angles are symmetric about straight ahead
  // (alpha_min + alpha_max = pi, so beam column j looks where column cols - 1 - j looks mirrored):
  // the grid column reflected (c -> grid_cols - 1 - c), a theta bin reflected (theta -> -theta,
  // bin k -> bins - 1 - k), the ranges and phi unchanged. An involution; throws as locate().
  int mirrored(int index) const;
  // "g03_17.min", "g03_17.theta[05]", ... (grid row, grid col, kind, bin).
  std::string name(int index) const;
  // Bin edges in degrees: theta [-180 + 360 k / bins], phi [180 k / bins].
  double bin_low_deg(FeatureKind kind, int bin) const;

 private:
  int grid_rows_, grid_cols_, bins_, pixels_;
};

// Step 1 alone: the 2 x 2 mean of each block's returns (kNoReturn where none returned), row-major
// (rows / 2) x (cols / 2), metres; exactly the ranges the features see.
std::vector<float> downscale_ranges(const RangeImage& image);
// The features of a range image; the image must be 2 x layout.image_rows() by 2 x image_cols().
// Throws std::invalid_argument naming the expected and the actual sizes.
std::vector<float> extract_features(const RangeImage& image, const FeatureLayout& layout = {});
// Only the features of the given grids (grid_row * grid_cols + grid_col), in that order, each
// grid's 39 values exactly as extract_features computes them; costs in proportion to the grids.
std::vector<float> extract_grid_features(const RangeImage& image, const std::vector<int>& grids,
                                         const FeatureLayout& layout = {});

// Features of n range images stored back to back (n x rows x cols float32, row-major) that share
// their angles and max_range; out receives n x layout.size() floats.
void extract_features_batch(const float* ranges, std::size_t n, const std::vector<double>& alphas,
                            const std::vector<double>& betas, double max_range, const FeatureLayout& layout,
                            float* out);

namespace detail {
// Which copy of the per-pixel kernels runs: 0 the baseline CPU's, 1 AVX2's; by default the best the
// CPU has. Tests step it down to check that both give the same bits.
int features_simd_supported();
int& features_simd();
}  // namespace detail

}  // namespace afford
