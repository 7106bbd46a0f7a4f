#pragma once
// Kurt3D's pitching 2-D laser scanner (thesis 3.3, 4.2.3, Figure 5.5): each row of a range image is
// one 180-degree slice swept by the mirror angle alpha; rows step the pitch angle beta.
//
// Scanner frame (at the laser origin, the scanner hinge's centre, aligned with the robot): x
// forward, y left, z up. A beam (alpha, beta) points along
//     d = (sin(alpha) cos(beta), cos(alpha), -sin(alpha) sin(beta)),
// which is the thesis's p = r (sin a cos b, sin a sin b, cos a) in its frame (x forward, y down,
// z left): alpha = 0 looks left, pi/2 ahead, pi right; beta > 0 looks down. Column 0 is alpha_min
// (left), row 0 is beta_min (up), so the image reads like a picture, the robot's own parts at the
// bottom (Figure 6.6).
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

#include "afford/raycast.hpp"
#include "afford/shapes.hpp"

namespace afford {

class Robot;
class World;

// Where a scan's rays go and what they measure.
struct ScannerConfig {
  int rows = 720;                          // pitch steps (image height)
  int cols = 720;                          // mirror steps per slice (image width)
  double alpha_min = 0.0;                  // rad, column 0 (left)
  double alpha_max = M_PI;                 // rad, last column (right)
  double beta_min = -82.8 * M_PI / 180.0;  // rad, row 0 (up); SICK LMS 200 on Kurt3D sweeps +-82.8 deg
  double beta_max = 82.8 * M_PI / 180.0;   // rad, last row (down)
  int row_begin = 0;                       // first row scanned (a band: rows [row_begin, row_end))
  int row_end = -1;                        // one past the last row scanned; -1 = rows
  double max_range = 8.0;                  // m, longest beam
  double noise_sigma = 0.0025;             // m, Gaussian range noise (thesis 4.2.3); 0 switches it off
  std::uint64_t seed = 0;                  // seed of the noise

  // Throws std::invalid_argument naming the first field out of range.
  void validate() const;
  int band_end() const { return row_end < 0 ? rows : row_end; }
  // Mirror angle of a column and pitch angle of a row (rad).
  double alpha(int col) const;
  double beta(int row) const;
  // Unit beam direction in the scanner frame.
  Eigen::Vector3d direction(double alpha, double beta) const;
  // Every beam's unit direction, row-major (rows x cols x 3 doubles); validates first.
  std::vector<double> directions() const;
  // The inverse: the fractional (row, col) of the beam pointing at `point` (scanner frame, m), or
  // false when no beam of the sweep does (behind the scanner, or outside the angle ranges).
  bool beam_towards(const Eigen::Vector3d& point, double& row, double& col) const;
};

// What a scan measured. ranges is row-major rows x cols, metres; a beam that returned nothing
// within max_range holds kNoReturn, and so do rows outside the scanned band.
struct RangeImage {
  int rows = 0, cols = 0;
  int row_begin = 0, row_end = 0;  // the band actually scanned
  double max_range = 0.0;
  std::vector<float> ranges;   // m
  std::vector<double> alphas;  // rad, per column
  std::vector<double> betas;   // rad, per row
  Pose scanner_pose;           // scanner frame in the world frame at the time of the scan

  float at(int row, int col) const { return ranges[static_cast<size_t>(row) * cols + col]; }
};

// The range of a beam that hit nothing within max_range (or was not scanned): +infinity, which no
// real range equals; features treat it as "no return", never as a distance.
constexpr float kNoReturn = std::numeric_limits<float>::infinity();

// The world-frame point (m) of every beam, row-major rows x cols x 3 (x, y, z): the scanner origin
// plus range times the beam's direction, rotated by the scanner pose; NaN where nothing returned.
std::vector<float> points_in_world(const RangeImage& image);

// How rays are cast.
enum class ScanBackend {
  Analytic,  // exact intersections, slice-culled (the default)
  Ode,       // ODE's own ray geoms and collider, one ray at a time (the thesis's simulator's method)
};

// Casts a scan from `scanner` (scanner frame in the world frame) against every geom of the world:
// ground, objects and the robot's own parts, except the scanner housing whose inside the beams leave
// from. Noise, when on, is added to returns only; the noise of beam (row, col) is a function of
// (config.seed, row, col) alone, so a band scan equals the same rows of a full scan bit for bit.
RangeImage scan(const World& world, const Pose& scanner, const ScannerConfig& config,
                ScanBackend backend = ScanBackend::Analytic);
// A scan from the robot's scanner_frame() of the world it is in, as that world is now (the robot
// does not move during it).
RangeImage scan(const Robot& robot, const ScannerConfig& config = {}, ScanBackend backend = ScanBackend::Analytic);

}  // namespace afford
