// The feature kernels' SIMD copies (baseline, AVX2, AVX-512) against each other: the same bits for
// every level the CPU has, on a scan with objects, the robot's own parts, sky and noise, for the
// whole image and for grids computed alone.
#include "afford/features.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "afford/robot.hpp"
#include "afford/scanner.hpp"
#include "afford/world.hpp"
#include "afford/world_xml.hpp"

using namespace afford;

TEST(Features, EverySimdLevelGivesTheSameBits) {
  World world(load_world_xml(std::string(AFFORD_WORLDS_DIR) + "/complex_arena.xml"));
  ScannerConfig c;
  c.seed = 3;
  RangeImage img = scan(world.robot(), c);
  for (int k = 0; k < 2000; ++k) img.ranges[(k * 7919) % img.ranges.size()] = kNoReturn;  // scattered holes
  const std::vector<int> grids = {0, 31, 455, 466, 899, 870, 600};
  const int best = detail::features_simd_supported();
  detail::features_simd() = best;
  const std::vector<float> full = extract_features(img);
  const std::vector<float> some = extract_grid_features(img, grids);
  const FeatureLayout layout;
  for (std::size_t k = 0; k < grids.size(); ++k)  // a grid alone equals the whole image's
    for (int f = 0; f < layout.per_grid(); ++f)
      ASSERT_EQ(some[k * layout.per_grid() + f], full[grids[k] * layout.per_grid() + f]) << grids[k] << " " << f;
  for (int level = 0; level < best; ++level) {
    detail::features_simd() = level;
    EXPECT_EQ(extract_features(img), full) << "level " << level;
    EXPECT_EQ(extract_grid_features(img, grids), some) << "level " << level;
  }
  detail::features_simd() = best;
  // What was compared holds normals: grids whose phi histogram sums to 1 (its shares of pixels).
  int with_normals = 0;
  for (int g = 0; g < 900; ++g) {
    double phi = 0;
    for (int b = 0; b < layout.bins(); ++b) phi += full[g * layout.per_grid() + 3 + layout.bins() + b];
    with_normals += std::abs(phi - 1) < 1e-5;
  }
  EXPECT_GT(with_normals, 300);
  // Said, not passed silently: on a CPU with the portable level only, no two levels were compared.
  if (best == 0) GTEST_SKIP() << "this CPU has only the portable level: no SIMD level to compare it with";
}

TEST(Features, MirroringReflectsGridColumnsAndThetaBins) {
  const FeatureLayout layout;
  // Grid (3, 4)'s minimum range is grid (3, 25)'s mirrored; its theta bin 0 (-180..-160 deg) is
  // bin 17 (160..180 deg) there; its phi bin 2 stays bin 2.
  EXPECT_EQ(layout.mirrored(layout.index({3, 4, FeatureKind::MinRange, 0})),
            layout.index({3, 25, FeatureKind::MinRange, 0}));
  EXPECT_EQ(layout.mirrored(layout.index({3, 4, FeatureKind::Theta, 0})),
            layout.index({3, 25, FeatureKind::Theta, 17}));
  EXPECT_EQ(layout.mirrored(layout.index({3, 4, FeatureKind::Phi, 2})), layout.index({3, 25, FeatureKind::Phi, 2}));
  for (int i = 0; i < layout.size(); ++i) ASSERT_EQ(layout.mirrored(layout.mirrored(i)), i) << layout.name(i);
  EXPECT_THROW(layout.mirrored(layout.size()), std::out_of_range);
}
