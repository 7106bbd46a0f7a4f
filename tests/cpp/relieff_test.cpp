// ReliefF against a plain reference of Algorithm 2 (all pairs, one instance at a time), and its
// contracts: thread-count independence, float/double agreement, constant features, errors.
#include "afford/relieff.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>

using namespace afford;

namespace {

// Algorithm 2 written as plainly as possible, in double.
std::vector<double> reference(const std::vector<double>& X, std::size_t n, std::size_t d, const std::vector<uint8_t>& y,
                              int k, const std::vector<std::size_t>& sample) {
  std::vector<double> lo(d, 1e300), hi(d, -1e300);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t f = 0; f < d; ++f) lo[f] = std::min(lo[f], X[i * d + f]), hi[f] = std::max(hi[f], X[i * d + f]);
  auto diff = [&](std::size_t a, std::size_t b, std::size_t f) {
    return hi[f] > lo[f] ? std::abs(X[a * d + f] - X[b * d + f]) / (hi[f] - lo[f]) : 0.0;
  };
  std::vector<double> w(d, 0.0);
  const int classes = *std::max_element(y.begin(), y.end()) + 1;
  std::vector<double> prior(classes, 0.0);
  for (uint8_t c : y) prior[c] += 1.0 / n;
  for (std::size_t r : sample) {
    std::vector<std::vector<std::pair<double, std::size_t>>> near(classes);
    for (std::size_t j = 0; j < n; ++j) {
      if (j == r) continue;
      double dist = 0;
      for (std::size_t f = 0; f < d; ++f) dist += diff(r, j, f);
      near[y[j]].push_back({dist, j});
    }
    for (int c = 0; c < classes; ++c) {
      std::sort(near[c].begin(), near[c].end());
      const std::size_t kk = std::min<std::size_t>(k, near[c].size());
      const double weight = c == y[r] ? -1.0 : prior[c] / (1.0 - prior[y[r]]);  // Kononenko's ReliefF
      for (std::size_t f = 0; f < d; ++f)
        for (std::size_t q = 0; q < kk; ++q) w[f] += weight * diff(r, near[c][q].second, f) / kk / sample.size();
    }
  }
  return w;
}

struct Data {
  std::size_t n, d;
  std::vector<double> X;
  std::vector<uint8_t> y;
};

// Feature 0 decides the class, feature 1 follows it loosely, the rest are noise; feature 3 is constant.
Data make(std::size_t n, std::size_t d, unsigned seed) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Data s{n, d, std::vector<double>(n * d), std::vector<uint8_t>(n)};
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t f = 0; f < d; ++f) s.X[i * d + f] = u(g);
    s.y[i] = s.X[i * d] > 0.5;
    s.X[i * d + 1] = s.X[i * d] + 0.3 * u(g);
    s.X[i * d + 3] = 2.5;
  }
  return s;
}

}  // namespace

TEST(ReliefF, EqualsThePlainAlgorithm) {
  const Data s = make(97, 45, 1);  // tiles and lanes with remainders
  ReliefFConfig c;
  c.n_neighbors = 5;
  const std::vector<double> w = relieff_weights(s.X.data(), s.n, s.d, s.y.data(), c);
  const std::vector<double> ref = reference(s.X, s.n, s.d, s.y, 5, relieff_sample(s.n, c));
  ASSERT_EQ(w.size(), s.d);
  for (std::size_t f = 0; f < s.d; ++f) EXPECT_NEAR(w[f], ref[f], 1e-12) << f;
  EXPECT_EQ(std::max_element(w.begin(), w.end()) - w.begin(), 0);  // the deciding feature ranks first
  EXPECT_GT(w[1], w[2]);
  EXPECT_EQ(w[3], 0.0);  // constant: weight 0, not NaN
}

TEST(ReliefF, ThreeClassesWeighMissesByTheirPriors) {
  Data s = make(90, 10, 5);
  for (std::size_t i = 0; i < s.n; ++i) s.y[i] = s.X[i * s.d] < 0.3 ? 0 : (s.X[i * s.d] < 0.8 ? 1 : 2);
  ReliefFConfig c;
  c.n_neighbors = 4;
  const std::vector<double> w = relieff_weights(s.X.data(), s.n, s.d, s.y.data(), c);
  const std::vector<double> ref = reference(s.X, s.n, s.d, s.y, 4, relieff_sample(s.n, c));
  for (std::size_t f = 0; f < s.d; ++f) EXPECT_NEAR(w[f], ref[f], 1e-12) << f;
  EXPECT_EQ(std::max_element(w.begin(), w.end()) - w.begin(), 0);
}

TEST(ReliefF, SampledInstancesAndFewNeighbours) {
  const Data s = make(60, 12, 2);
  ReliefFConfig c;
  c.n_neighbors = 40;  // more than a class holds: all of it, averaged over its count
  c.n_samples = 17;
  c.seed = 9;
  const std::vector<std::size_t> sample = relieff_sample(s.n, c);
  ASSERT_EQ(sample.size(), 17u);
  EXPECT_EQ(std::set<std::size_t>(sample.begin(), sample.end()).size(), 17u);
  const std::vector<double> w = relieff_weights(s.X.data(), s.n, s.d, s.y.data(), c);
  const std::vector<double> ref = reference(s.X, s.n, s.d, s.y, 40, sample);
  for (std::size_t f = 0; f < s.d; ++f) EXPECT_NEAR(w[f], ref[f], 1e-12) << f;
  c.seed = 10;
  EXPECT_NE(relieff_sample(s.n, c), sample);
}

TEST(ReliefF, ThreadsDoNotChangeABitAndFloatAgreesWithDouble) {
  const Data s = make(150, 300, 3);
  ReliefFConfig c;
  const std::vector<double> one = relieff_weights(s.X.data(), s.n, s.d, s.y.data(), c);
  c.n_threads = 3;
  EXPECT_EQ(relieff_weights(s.X.data(), s.n, s.d, s.y.data(), c), one);
  std::vector<float> Xf(s.X.begin(), s.X.end());
  const std::vector<double> wf = relieff_weights(Xf.data(), s.n, s.d, s.y.data(), c);
  for (std::size_t f = 0; f < s.d; ++f) EXPECT_NEAR(wf[f], one[f], 1e-5) << f;
}

// The portable loops (CPUs without AVX2), the AVX2 and the AVX-512 kernels find the same
// neighbours: equal weights, here with several feature panels, an odd instance count (a tile's
// last rows alone) and d not a multiple of the lane count; and float agrees with the double
// reference of Algorithm 2.
TEST(ReliefF, EverySimdLevelGivesTheSameWeights) {
  const Data s = make(75, 2501, 5);
  const std::vector<float> Xf(s.X.begin(), s.X.end());
  ReliefFConfig c;
  c.n_neighbors = 7;
  c.n_threads = 2;
  const std::vector<double> simd = relieff_weights(Xf.data(), s.n, s.d, s.y.data(), c);
  const int best = detail::relieff_simd_supported();
  for (int level = 0; level < best; ++level) {
    detail::relieff_simd() = level;
    EXPECT_EQ(relieff_weights(Xf.data(), s.n, s.d, s.y.data(), c), simd) << "level " << level;
  }
  detail::relieff_simd() = best;
  const std::vector<double> ref = reference(s.X, s.n, s.d, s.y, 7, relieff_sample(s.n, c));
  for (std::size_t f = 0; f < s.d; ++f) EXPECT_NEAR(simd[f], ref[f], 1e-5) << f;
  // Said, not passed silently: on a CPU with the portable level only, no two levels were compared.
  if (best == 0) GTEST_SKIP() << "this CPU has only the portable level: no SIMD level to compare it with";
}

// Several labelings at once (one distance pass) give each labeling's own weights, bit for bit,
// whatever the thread count: here three, one of them of three classes, in float and double.
TEST(ReliefF, ManyLabelingsEqualEachAlone) {
  const Data s = make(83, 70, 6);
  std::vector<uint8_t> Y(3 * s.n);
  for (std::size_t i = 0; i < s.n; ++i) {
    Y[i] = s.y[i];
    Y[s.n + i] = s.X[i * s.d + 2] > 0.4;                                             // another feature decides
    Y[2 * s.n + i] = s.X[i * s.d + 5] < 0.3 ? 0 : (s.X[i * s.d + 5] < 0.7 ? 1 : 2);  // three classes
  }
  const std::vector<float> Xf(s.X.begin(), s.X.end());
  ReliefFConfig c;
  c.n_neighbors = 6;
  c.n_threads = 2;
  const std::vector<double> many = relieff_weights_many(s.X.data(), s.n, s.d, Y.data(), 3, c);
  const std::vector<double> many_f = relieff_weights_many(Xf.data(), s.n, s.d, Y.data(), 3, c);
  ASSERT_EQ(many.size(), 3 * s.d);
  for (std::size_t l = 0; l < 3; ++l) {
    c.n_threads = 1;
    const std::vector<double> alone = relieff_weights(s.X.data(), s.n, s.d, Y.data() + l * s.n, c);
    const std::vector<double> alone_f = relieff_weights(Xf.data(), s.n, s.d, Y.data() + l * s.n, c);
    c.n_threads = 2;
    EXPECT_EQ(std::vector<double>(many.begin() + l * s.d, many.begin() + (l + 1) * s.d), alone) << "labeling " << l;
    EXPECT_EQ(std::vector<double>(many_f.begin() + l * s.d, many_f.begin() + (l + 1) * s.d), alone_f) << l;
  }
  // Each labeling's deciding feature ranks first in its own row.
  EXPECT_EQ(std::max_element(many.begin(), many.begin() + s.d) - many.begin(), 0);
  EXPECT_EQ(std::max_element(many.begin() + s.d, many.begin() + 2 * s.d) - (many.begin() + s.d), 2);
  EXPECT_EQ(std::max_element(many.begin() + 2 * s.d, many.end()) - (many.begin() + 2 * s.d), 5);
  // A bad labeling is named by its index.
  std::fill(Y.begin() + s.n, Y.begin() + 2 * s.n, 1);
  try {
    relieff_weights_many(s.X.data(), s.n, s.d, Y.data(), 3, c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("labeling 1"), std::string::npos) << e.what();
  }
}

TEST(ReliefF, BadInputIsNamed) {
  Data s = make(30, 4, 4);
  ReliefFConfig c;
  s.X[5] = std::nan("");
  EXPECT_THROW(relieff_weights(s.X.data(), s.n, s.d, s.y.data(), c), std::invalid_argument);
  s = make(30, 4, 4);
  for (uint8_t& v : s.y) v = v ? 3 : 1;  // classes 0 and 2 absent
  EXPECT_THROW(relieff_weights(s.X.data(), s.n, s.d, s.y.data(), c), std::invalid_argument);
  std::fill(s.y.begin(), s.y.end(), 0);
  try {
    relieff_weights(s.X.data(), s.n, s.d, s.y.data(), c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("one class only"), std::string::npos);
  }
  s = make(30, 4, 4);
  c.n_samples = 31;
  EXPECT_THROW(relieff_weights(s.X.data(), s.n, s.d, s.y.data(), c), std::invalid_argument);
}

// With m < n only the sampled rows' distances are computed; forced onto that path with m = n, the
// weights keep every bit of the all-pairs path's, in float and double, on several threads.
TEST(ReliefF, SampledRowsPathGivesTheAllPairsBits) {
  const Data s = make(77, 1100, 8);  // two feature panels, tiles with remainders
  const std::vector<float> Xf(s.X.begin(), s.X.end());
  ReliefFConfig c;
  c.n_neighbors = 6;
  c.n_threads = 2;
  const std::vector<double> pairs = relieff_weights(s.X.data(), s.n, s.d, s.y.data(), c);
  const std::vector<double> pairs_f = relieff_weights(Xf.data(), s.n, s.d, s.y.data(), c);
  detail::relieff_force_rows_path() = true;
  const std::vector<double> rows = relieff_weights(s.X.data(), s.n, s.d, s.y.data(), c);
  const std::vector<double> rows_f = relieff_weights(Xf.data(), s.n, s.d, s.y.data(), c);
  detail::relieff_force_rows_path() = false;
  EXPECT_EQ(rows, pairs);
  EXPECT_EQ(rows_f, pairs_f);
}

namespace {

// The rows `rows` of s, and the labels of labeling Y (labelings x n) on them.
Data subset_of(const Data& s, const std::vector<std::size_t>& rows) {
  Data out{rows.size(), s.d, {}, {}};
  for (std::size_t r : rows) {
    out.X.insert(out.X.end(), s.X.begin() + r * s.d, s.X.begin() + (r + 1) * s.d);
    out.y.push_back(s.y[r]);
  }
  return out;
}

}  // namespace

// The weights on subsets (cross-validation folds' training parts) from one distance pass equal
// Algorithm 2 run on each subset's instances alone, its ranges its own: here a subset on which a
// feature's range narrows (its extremes left out), one on which a feature is constant, with all
// instances sampled and with m < n (the subset samples the whole set's sampled instances it holds).
TEST(ReliefF, SubsetsEqualThePlainAlgorithmOnTheirOwnInstances) {
  Data s = make(91, 40, 9);
  s.X[0 * s.d + 4] = 9.0, s.X[1 * s.d + 4] = -9.0;  // feature 4's extremes: instances 0 and 1
  s.X[2 * s.d + 6] = 5.0;                           // feature 6 varies on instance 2 alone
  for (std::size_t i = 0; i < s.n; ++i)
    if (i != 2) s.X[i * s.d + 6] = 1.0;
  std::vector<std::vector<std::size_t>> subsets(3);
  for (std::size_t i = 0; i < s.n; ++i) {
    if (i % 5 != 0 && i > 2) subsets[0].push_back(i);  // without 0, 1, 2: feature 4 narrower, 6 constant
    if (i % 3 != 1) subsets[1].push_back(i);
    if (i >= 20) subsets[2].push_back(i);
  }
  for (int m : {-1, 50}) {
    ReliefFConfig c;
    c.n_neighbors = 5;
    c.n_threads = 2;
    c.n_samples = m;
    c.seed = 3;
    const std::vector<double> w = relieff_weights_subsets(s.X.data(), s.n, s.d, s.y.data(), 1, subsets, c);
    ASSERT_EQ(w.size(), 4 * s.d);
    const std::vector<std::size_t> sample = relieff_sample(s.n, c);
    const std::vector<double> whole = reference(s.X, s.n, s.d, s.y, 5, sample);
    for (std::size_t f = 0; f < s.d; ++f) EXPECT_NEAR(w[f], whole[f], 1e-12) << f;
    for (std::size_t k = 0; k < subsets.size(); ++k) {
      const Data sub = subset_of(s, subsets[k]);
      std::vector<std::size_t> local;  // the whole set's sample, among the subset's instances
      for (std::size_t r : sample) {
        auto it = std::find(subsets[k].begin(), subsets[k].end(), r);
        if (it != subsets[k].end()) local.push_back(static_cast<std::size_t>(it - subsets[k].begin()));
      }
      const std::vector<double> ref = reference(sub.X, sub.n, sub.d, sub.y, 5, local);
      for (std::size_t f = 0; f < s.d; ++f)
        EXPECT_NEAR(w[(1 + k) * s.d + f], ref[f], 1e-12) << "subset " << k << " " << f;
      if (m == -1) {  // and, all sampled, the same as relieff_weights on the subset's own copy
        const std::vector<double> own = relieff_weights(sub.X.data(), sub.n, sub.d, sub.y.data(), c);
        for (std::size_t f = 0; f < s.d; ++f) EXPECT_NEAR(w[(1 + k) * s.d + f], own[f], 1e-12) << k << " " << f;
      }
    }
    EXPECT_EQ(w[1 * s.d + 6], 0.0);  // constant on subset 0
    EXPECT_NE(w[0 * s.d + 6], 0.0);
  }
  // Float: the same to float precision.
  const std::vector<float> Xf(s.X.begin(), s.X.end());
  ReliefFConfig c;
  c.n_neighbors = 5;
  const std::vector<double> wd = relieff_weights_subsets(s.X.data(), s.n, s.d, s.y.data(), 1, subsets, c);
  const std::vector<double> wf = relieff_weights_subsets(Xf.data(), s.n, s.d, s.y.data(), 1, subsets, c);
  for (std::size_t f = 0; f < wd.size(); ++f) EXPECT_NEAR(wf[f], wd[f], 1e-5) << f;
  // Subsets that are not ascending indices of the instances are named.
  subsets[2] = {5, 3};
  EXPECT_THROW(relieff_weights_subsets(s.X.data(), s.n, s.d, s.y.data(), 1, subsets, c), std::invalid_argument);
  subsets[2] = {5, 91};
  EXPECT_THROW(relieff_weights_subsets(s.X.data(), s.n, s.d, s.y.data(), 1, subsets, c), std::invalid_argument);
}

// The progress counter ends with all the work it announced done, and counting does not change a bit.
TEST(ReliefF, ProgressCountsTheWholeWork) {
  const Data s = make(70, 60, 10);
  std::vector<std::vector<std::size_t>> subsets(2);
  for (std::size_t i = 0; i < s.n; ++i) subsets[i % 2].push_back(i);
  for (int m : {-1, 30}) {
    ReliefFConfig c;
    c.n_neighbors = 4;
    c.n_threads = 2;
    c.n_samples = m;
    const std::vector<double> plain = relieff_weights_subsets(s.X.data(), s.n, s.d, s.y.data(), 1, subsets, c);
    ReliefFProgress progress;
    c.progress = &progress;
    EXPECT_EQ(relieff_weights_subsets(s.X.data(), s.n, s.d, s.y.data(), 1, subsets, c), plain);
    EXPECT_GT(progress.total.load(), 0u);
    EXPECT_EQ(progress.done.load(), progress.total.load()) << "m = " << m;
  }
}

// The stream, fed in chunks of every size from 1 instance up, against the plain algorithm (two
// labelings, m sampled) and against relieff_weights_many on the same instances held at once.
TEST(ReliefFStream, ChunksGiveTheWeightsOfAllAtOnce) {
  const Data s = make(83, 37, 5);
  std::vector<float> Xf(s.X.begin(), s.X.end());
  std::vector<uint8_t> Y(s.y);
  for (std::size_t i = 0; i < s.n; ++i) Y.push_back(s.X[i * s.d + 2] > 0.4);  // a second labeling
  ReliefFConfig c;
  c.n_neighbors = 4;
  c.n_samples = 29;
  c.seed = 11;
  c.n_threads = 2;
  const std::vector<double> all = relieff_weights_many(Xf.data(), s.n, s.d, Y.data(), 2, c);
  std::vector<uint8_t> y2(Y.begin() + s.n, Y.end());
  const std::vector<double> plain0 = reference(s.X, s.n, s.d, s.y, 4, relieff_sample(s.n, c));
  const std::vector<double> plain1 = reference(s.X, s.n, s.d, y2, 4, relieff_sample(s.n, c));
  for (std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{32}, s.n}) {
    ReliefFStream stream(s.n, s.d, Y.data(), 2, c);
    EXPECT_EQ(stream.sample(), relieff_sample(s.n, c));
    for (int pass = 1; pass <= 3; ++pass) {
      ASSERT_EQ(stream.pass(), pass);
      for (std::size_t a = 0; a < s.n; a += chunk) {
        const std::size_t rows = std::min(chunk, s.n - a);
        if (pass == 1) stream.add_ranges(&Xf[a * s.d], rows, a);
        if (pass == 2) stream.add_neighbours(&Xf[a * s.d], rows, a);
        if (pass == 3) stream.add_differences(&Xf[a * s.d], rows, a);
      }
    }
    const std::vector<double> w = stream.weights();
    for (std::size_t f = 0; f < s.d; ++f) {
      EXPECT_NEAR(w[f], all[f], 1e-6) << "chunk " << chunk << ", feature " << f;
      EXPECT_NEAR(w[s.d + f], all[s.d + f], 1e-6) << "chunk " << chunk << ", feature " << f;
      EXPECT_NEAR(w[f], plain0[f], 1e-5) << "feature " << f;
      EXPECT_NEAR(w[s.d + f], plain1[f], 1e-5) << "feature " << f;
    }
    EXPECT_EQ(w[3], 0.0);  // the constant feature
  }
}

TEST(ReliefFStream, ChunksOutOfOrderOrNotFiniteAreNamed) {
  const Data s = make(20, 6, 2);
  std::vector<float> Xf(s.X.begin(), s.X.end());
  ReliefFConfig c;
  c.n_neighbors = 2;
  ReliefFStream stream(s.n, s.d, s.y.data(), 1, c);
  EXPECT_THROW(stream.add_neighbours(Xf.data(), 5, 0), std::invalid_argument);        // pass 1 first
  EXPECT_THROW(stream.add_ranges(Xf.data() + 5 * s.d, 5, 5), std::invalid_argument);  // instance 0 first
  EXPECT_THROW(stream.add_ranges(Xf.data(), 21, 0), std::invalid_argument);           // past the end
  EXPECT_THROW(stream.weights(), std::logic_error);
  Xf[7 * s.d + 4] = std::nanf("");
  try {
    stream.add_ranges(Xf.data(), 20, 0);
    FAIL() << "a NaN was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("feature 4 of instance 7"), std::string::npos) << e.what();
  }
  std::vector<uint8_t> one(s.n, 0);
  EXPECT_THROW(ReliefFStream(s.n, s.d, one.data(), 1, c), std::invalid_argument);  // one class
}
