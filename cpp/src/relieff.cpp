#include "afford/relieff.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <thread>
#include <type_traits>

#include "afford/random.hpp"
#include "afford/simd.hpp"

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace afford {
namespace {

// Runs task(i) for i in [0, n) on `threads` threads; which thread runs a task never changes what
// it computes, only when.
template <class Task>
void parallel_for(std::size_t n, int threads, Task task) {
  const int t = std::max(1, std::min<int>(threads, static_cast<int>(std::min<std::size_t>(n, 1024))));
  if (t == 1) {
    for (std::size_t i = 0; i < n; ++i) task(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> pool;
  std::exception_ptr error;
  std::atomic<bool> failed{false};
  for (int k = 0; k < t; ++k)
    pool.emplace_back([&] {
      for (std::size_t i; !failed && (i = next++) < n;) {
        try {
          task(i);
        } catch (...) {
          if (!failed.exchange(true)) error = std::current_exception();
        }
      }
    });
  for (std::thread& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

constexpr std::size_t kTile = 32;      // instances per side of a distance tile
constexpr std::size_t kPanel = 1024;   // features per panel (a tile's two panels stay in L2)
constexpr std::size_t kLanes = 8;      // independent partial sums per distance (double)
constexpr std::size_t kMaxLanes = 16;  // the same for float's sums of max(a, b)

// Manhattan distances from row a to rows b0..b3 over `len` features (a multiple of kLanes), each
// summed in kLanes fixed lanes (lane l holds features f with f % kLanes == l, in order) and then
// lane by lane: the portable loop and the AVX2 one below give the same bits.
template <class T>
void l1_1x4_portable(const T* a, const T* b0, const T* b1, const T* b2, const T* b3, std::size_t len, T out[4]) {
  T s[4][kLanes] = {};
  for (std::size_t f = 0; f < len; f += kLanes)
    for (std::size_t l = 0; l < kLanes; ++l) {
      const T v = a[f + l];
      s[0][l] += std::abs(v - b0[f + l]);
      s[1][l] += std::abs(v - b1[f + l]);
      s[2][l] += std::abs(v - b2[f + l]);
      s[3][l] += std::abs(v - b3[f + l]);
    }
  for (int q = 0; q < 4; ++q) {
    T r = 0;
    for (std::size_t l = 0; l < kLanes; ++l) r += s[q][l];
    out[q] = r;
  }
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define AFFORD_RELIEFF_AVX2 1
// Lane sums of max(a_r[f], b_q[f]) for four rows a_r and four rows b_q over `len` features (a
// multiple of kMaxLanes): out[r][q][l] sums the features f % kMaxLanes == l in order, as the
// portable loop does, so every path gives the same bits. With the rows' own lane sums,
// sum_f |a - b| = sum_f (2 max(a, b) - a - b): one max and one add an element instead of a
// subtraction, a mask and an add.
// GCC 12's own _mm512_max_ps trips -Wmaybe-uninitialized on its internal _mm512_undefined_ps
// (GCC bug 105593); nothing here is uninitialised.
#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
__attribute__((target("avx512f"))) void max_lanes_4x4_avx512(const float* const a[4], const float* const b[4],
                                                             std::size_t len, float out[4][4][kMaxLanes]) {
  __m512 s[4][4];
  for (auto& row : s)
    for (__m512& v : row) v = _mm512_setzero_ps();
  for (std::size_t f = 0; f < len; f += 16) {
    const __m512 v0 = _mm512_loadu_ps(a[0] + f), v1 = _mm512_loadu_ps(a[1] + f), v2 = _mm512_loadu_ps(a[2] + f),
                 v3 = _mm512_loadu_ps(a[3] + f);
    for (int q = 0; q < 4; ++q) {
      const __m512 w = _mm512_loadu_ps(b[q] + f);
      s[0][q] = _mm512_add_ps(s[0][q], _mm512_max_ps(v0, w));
      s[1][q] = _mm512_add_ps(s[1][q], _mm512_max_ps(v1, w));
      s[2][q] = _mm512_add_ps(s[2][q], _mm512_max_ps(v2, w));
      s[3][q] = _mm512_add_ps(s[3][q], _mm512_max_ps(v3, w));
    }
  }
  for (int r = 0; r < 4; ++r)
    for (int q = 0; q < 4; ++q) _mm512_storeu_ps(out[r][q], s[r][q]);
}
#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif

// The same lanes with AVX2: lanes 0-7 and 8-15 in two registers, one row a at a time.
__attribute__((target("avx2"))) void max_lanes_4x4_avx2(const float* const a[4], const float* const b[4],
                                                        std::size_t len, float out[4][4][kMaxLanes]) {
  for (int r = 0; r < 4; ++r) {
    __m256 lo[4], hi[4];
    for (int q = 0; q < 4; ++q) lo[q] = hi[q] = _mm256_setzero_ps();
    for (std::size_t f = 0; f < len; f += 16) {
      const __m256 vl = _mm256_loadu_ps(a[r] + f), vh = _mm256_loadu_ps(a[r] + f + 8);
      for (int q = 0; q < 4; ++q) {
        lo[q] = _mm256_add_ps(lo[q], _mm256_max_ps(vl, _mm256_loadu_ps(b[q] + f)));
        hi[q] = _mm256_add_ps(hi[q], _mm256_max_ps(vh, _mm256_loadu_ps(b[q] + f + 8)));
      }
    }
    for (int q = 0; q < 4; ++q) _mm256_storeu_ps(out[r][q], lo[q]), _mm256_storeu_ps(out[r][q] + 8, hi[q]);
  }
}

// acc[f] += weight * |a[f] - b[f]| for f < len (a multiple of 8), product then sum, as the
// portable loop does.
__attribute__((target("avx2"))) void add_weighted_abs_diff_avx2(float* acc, const float* a, const float* b,
                                                                float weight, std::size_t len) {
  const __m256 sign = _mm256_set1_ps(-0.0f), w = _mm256_set1_ps(weight);
  for (std::size_t f = 0; f < len; f += 8) {
    const __m256 d = _mm256_andnot_ps(sign, _mm256_sub_ps(_mm256_loadu_ps(a + f), _mm256_loadu_ps(b + f)));
    _mm256_storeu_ps(acc + f, _mm256_add_ps(_mm256_loadu_ps(acc + f), _mm256_mul_ps(w, d)));
  }
}

__attribute__((target("avx2"))) void l1_1x4_avx2(const double* a, const double* b0, const double* b1, const double* b2,
                                                 const double* b3, std::size_t len, double out[4]) {
  const __m256d sign = _mm256_set1_pd(-0.0);
  __m256d lo[4], hi[4];  // lanes 0-3 and 4-7
  for (int q = 0; q < 4; ++q) lo[q] = hi[q] = _mm256_setzero_pd();
  const double* b[4] = {b0, b1, b2, b3};
  for (std::size_t f = 0; f < len; f += 8) {
    const __m256d vl = _mm256_loadu_pd(a + f), vh = _mm256_loadu_pd(a + f + 4);
    for (int q = 0; q < 4; ++q) {
      lo[q] = _mm256_add_pd(lo[q], _mm256_andnot_pd(sign, _mm256_sub_pd(vl, _mm256_loadu_pd(b[q] + f))));
      hi[q] = _mm256_add_pd(hi[q], _mm256_andnot_pd(sign, _mm256_sub_pd(vh, _mm256_loadu_pd(b[q] + f + 4))));
    }
  }
  for (int q = 0; q < 4; ++q) {
    alignas(32) double lanes[8];
    _mm256_store_pd(lanes, lo[q]), _mm256_store_pd(lanes + 4, hi[q]);
    double r = 0;
    for (int l = 0; l < 8; ++l) r += lanes[l];
    out[q] = r;
  }
}
#endif

}  // namespace

int detail::relieff_simd_supported() { return cpu_simd_level(); }

int& detail::relieff_simd() {
  static int level = relieff_simd_supported();
  return level;
}

namespace {

bool simd_enabled() { return detail::relieff_simd() >= 1; }

void max_lanes_4x4(const float* const a[4], const float* const b[4], std::size_t len, float out[4][4][kMaxLanes]) {
#ifdef AFFORD_RELIEFF_AVX2
  if (detail::relieff_simd() >= 2) return max_lanes_4x4_avx512(a, b, len, out);
  if (detail::relieff_simd() == 1) return max_lanes_4x4_avx2(a, b, len, out);
#endif
  float s[4][4][kMaxLanes] = {};
  for (std::size_t f = 0; f < len; f += kMaxLanes)
    for (int r = 0; r < 4; ++r)
      for (int q = 0; q < 4; ++q)
        for (std::size_t l = 0; l < kMaxLanes; ++l) s[r][q][l] += std::max(a[r][f + l], b[q][f + l]);
  std::copy(&s[0][0][0], &s[0][0][0] + 16 * kMaxLanes, &out[0][0][0]);
}

// One panel's distances of four rows a to four rows b from the lane sums of max(a, b) and the
// rows' own lane sums: each pair's lanes combined in order (the same bits on every CPU), the 16
// pairs interleaved so that their sums do not wait on one another.
void l1_from_lanes(const float m[4][4][kMaxLanes], const float* const a[4], const float* const b[4], float out[4][4]) {
  float r[4][4] = {};
  for (std::size_t l = 0; l < kMaxLanes; ++l)
    for (int i = 0; i < 4; ++i)
      for (int q = 0; q < 4; ++q) r[i][q] += (2.0f * m[i][q][l] - a[i][l]) - b[q][l];
  std::copy(&r[0][0], &r[0][0] + 16, &out[0][0]);
}

void add_weighted_abs_diff(float* acc, const float* a, const float* b, float weight, std::size_t len) {
#ifdef AFFORD_RELIEFF_AVX2
  if (simd_enabled()) return add_weighted_abs_diff_avx2(acc, a, b, weight, len);
#endif
  for (std::size_t f = 0; f < len; ++f) {
    const float d = std::abs(a[f] - b[f]);
    acc[f] = acc[f] + weight * d;
  }
}

template <class T>
void l1_1x4(const T* a, const T* b0, const T* b1, const T* b2, const T* b3, std::size_t len, T out[4]) {
#ifdef AFFORD_RELIEFF_AVX2
  if (simd_enabled()) return l1_1x4_avx2(a, b0, b1, b2, b3, len, out);
#endif
  l1_1x4_portable(a, b0, b1, b2, b3, len, out);
}

// Class counts of one labeling of n instances, checked: labels 0 .. C-1, every class present, C >= 2.
// `which` names the labeling in messages ("" when there is one).
std::vector<std::size_t> class_counts(const std::uint8_t* y, std::size_t n, const std::string& which) {
  std::vector<std::size_t> count;
  for (std::size_t i = 0; i < n; ++i) {
    if (y[i] >= count.size()) count.resize(y[i] + 1, 0);
    ++count[y[i]];
  }
  for (std::size_t cls = 0; cls < count.size(); ++cls)
    if (count[cls] == 0)
      throw std::invalid_argument(which + "labels must be 0 .. C-1 with every class present; class " +
                                  std::to_string(cls) + " has no instance");
  if (count.size() < 2)
    throw std::invalid_argument(which + "ReliefF needs instances of at least two classes, got one class only (" +
                                std::to_string(n) + " instances)");
  return count;
}

// Weights of every labeling (Y: labelings x n, row-major), labelings x d: the distances, which do
// not depend on the labels, are computed once for all of them.
template <class T>
std::vector<double> weights(const T* X, std::size_t n, std::size_t d, const std::uint8_t* Y, std::size_t labelings,
                            const ReliefFConfig& c) {
  // --- what is asked for
  if (n < 2 || d < 1) throw std::invalid_argument("ReliefF needs at least 2 instances and 1 feature");
  if (labelings < 1) throw std::invalid_argument("ReliefF needs at least one labeling of the instances");
  if (c.n_neighbors < 1) throw std::invalid_argument("n_neighbors must be >= 1");
  std::vector<std::vector<std::size_t>> counts(labelings);
  for (std::size_t l = 0; l < labelings; ++l)
    counts[l] = class_counts(Y + l * n, n, labelings > 1 ? "labeling " + std::to_string(l) + ": " : "");
  const std::size_t k = static_cast<std::size_t>(c.n_neighbors);
  const std::vector<std::size_t> sample = relieff_sample(n, c);
  const std::size_t m = sample.size();

  // --- range normalisation: (x - min) / range, 0 for a constant feature; rows padded with zeros
  // Column blocks in parallel; v - v is 0 for a finite v and NaN otherwise, so `probe` flags a
  // non-finite value without a branch in the loop (the first one is then found in order).
  std::vector<T> lo(d, std::numeric_limits<T>::infinity()), hi(d, -std::numeric_limits<T>::infinity());
  constexpr std::size_t kColumns = 512;
  std::atomic<bool> finite{true};
  parallel_for((d + kColumns - 1) / kColumns, c.n_threads, [&](std::size_t blk) {
    const std::size_t f0 = blk * kColumns, f1 = std::min(d, f0 + kColumns);
    T probe = 0;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t f = f0; f < f1; ++f) {
        const T v = X[i * d + f];
        probe += v - v;
        lo[f] = std::min(lo[f], v);
        hi[f] = std::max(hi[f], v);
      }
    if (!(probe == 0)) finite = false;
  });
  if (!finite)
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t f = 0; f < d; ++f)
        if (!std::isfinite(X[i * d + f]))
          throw std::invalid_argument("feature " + std::to_string(f) + " of instance " + std::to_string(i) +
                                      " is not finite: ReliefF needs finite values");
  std::vector<T> scale(d);
  for (std::size_t f = 0; f < d; ++f) scale[f] = hi[f] > lo[f] ? T(1) / (hi[f] - lo[f]) : T(0);
  const std::size_t stride = (d + kMaxLanes - 1) / kMaxLanes * kMaxLanes;  // a multiple of both lane counts
  std::vector<T> Z(n * stride, T(0));
  parallel_for(n, c.n_threads, [&](std::size_t i) {
    for (std::size_t f = 0; f < d; ++f) Z[i * stride + f] = (X[i * d + f] - lo[f]) * scale[f];
  });

  // Each row's lane sums per panel (float: the distances come from sums of max(a, b), above)
  const std::size_t panels = (stride + kPanel - 1) / kPanel;
  std::vector<float> lane_sums;
  if constexpr (std::is_same_v<T, float>) {
    lane_sums.assign(n * panels * kMaxLanes, 0.0f);
    parallel_for(n, c.n_threads, [&](std::size_t i) {
      for (std::size_t f = 0; f < stride; ++f)
        lane_sums[(i * panels + f / kPanel) * kMaxLanes + f % kMaxLanes] += Z[i * stride + f];
    });
  }

  // --- every pairwise distance, a tile of kTile x kTile instances at a time (upper triangle)
  const std::size_t tiles = (n + kTile - 1) / kTile;
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t a = 0; a < tiles; ++a)
    for (std::size_t b = a; b < tiles; ++b) pairs.emplace_back(a, b);
  std::vector<double> D(n * n, 0.0);
  parallel_for(pairs.size(), c.n_threads, [&](std::size_t t) {
    const std::size_t i0 = pairs[t].first * kTile, j0 = pairs[t].second * kTile;
    const std::size_t i1 = std::min(n, i0 + kTile), j1 = std::min(n, j0 + kTile);
    for (std::size_t p = 0; p < stride; p += kPanel) {
      const std::size_t len = std::min(kPanel, stride - p);
      std::size_t i = i0;
      if constexpr (std::is_same_v<T, float>) {
        // Four rows at a time against four: fewer loads per distance. Rows past the tile's end
        // repeat its last row and are dropped, as are pairs with j <= i (the diagonal tiles'
        // lower halves).
        const std::size_t panel = p / kPanel;
        for (; i < i1; i += 4) {
          const float *a[4], *sa[4];  // rows and their lane sums
          for (std::size_t r = 0; r < 4; ++r) {
            const std::size_t row = std::min(i + r, i1 - 1);
            a[r] = &Z[row * stride + p];
            sa[r] = &lane_sums[(row * panels + panel) * kMaxLanes];
          }
          for (std::size_t j = j0; j < j1; j += 4) {
            if (j + 3 <= i) continue;  // wholly below the diagonal
            const float *b[4], *sb[4];
            for (std::size_t q = 0; q < 4; ++q) {
              const std::size_t row = std::min(j + q, j1 - 1);
              b[q] = &Z[row * stride + p];
              sb[q] = &lane_sums[(row * panels + panel) * kMaxLanes];
            }
            float m[4][4][kMaxLanes], dist[4][4];
            max_lanes_4x4(a, b, len, m);
            l1_from_lanes(m, sa, sb, dist);
            for (std::size_t r = 0; r < 4 && i + r < i1; ++r)
              for (std::size_t q = 0; q < 4 && j + q < j1; ++q)
                if (j + q > i + r) D[(i + r) * n + j + q] += dist[r][q];
          }
        }
      } else {
        for (; i < i1; ++i) {
          const T* a = &Z[i * stride + p];
          std::size_t j = std::max(j0, i + 1);
          for (; j + 4 <= j1; j += 4) {
            T out[4];
            l1_1x4(a, &Z[j * stride + p], &Z[(j + 1) * stride + p], &Z[(j + 2) * stride + p], &Z[(j + 3) * stride + p],
                   len, out);
            for (int q = 0; q < 4; ++q) D[i * n + j + q] += out[q];
          }
          for (; j < j1; ++j) {
            T out[4];
            l1_1x4(a, &Z[j * stride + p], &Z[j * stride + p], &Z[j * stride + p], &Z[j * stride + p], len, out);
            D[i * n + j] += out[0];
          }
        }
      }
    }
    for (std::size_t i = i0; i < i1; ++i)
      for (std::size_t j = std::max(j0, i + 1); j < j1; ++j) D[j * n + i] = D[i * n + j];
  });

  // --- neighbours and weight updates, in blocks of sampled instances whose partial weights are
  // summed in block order, so the result does not depend on the thread count. An instance's
  // neighbours in every labeling are found first; its differences to them are then summed a panel
  // of features at a time, so that the neighbours' rows (mostly the same instances in every
  // labeling) are read from cache. Each feature's sum still runs over the neighbours in order.
  constexpr std::size_t kBlock = 64;
  constexpr std::size_t kUpdatePanel = 2048;  // features per panel of the updates (8 KB of floats)
  const std::size_t blocks = (m + kBlock - 1) / kBlock;
  std::vector<std::vector<double>> partial(blocks);  // labelings x d each
  parallel_for(blocks, c.n_threads, [&](std::size_t blk) {
    std::vector<double> w(labelings * d, 0.0);
    std::vector<float> acc(std::is_same_v<T, float> ? labelings * stride : 0, 0.0f);
    std::vector<std::vector<std::size_t>> by_class;
    std::vector<std::vector<std::pair<std::size_t, double>>> near_of(labelings);  // (instance, signed weight)
    for (std::size_t s = blk * kBlock; s < std::min(m, (blk + 1) * kBlock); ++s) {
      const std::size_t r = sample[s];
      const double* dr = &D[r * n];
      auto nearer = [dr](std::size_t a, std::size_t b) { return dr[a] < dr[b] || (dr[a] == dr[b] && a < b); };
      for (std::size_t l = 0; l < labelings; ++l) {
        const std::uint8_t* y = Y + l * n;
        const std::vector<std::size_t>& count = counts[l];
        const std::size_t classes = count.size();
        by_class.resize(classes);
        for (auto& v : by_class) v.clear();
        for (std::size_t j = 0; j < n; ++j)
          if (j != r) by_class[y[j]].push_back(j);
        // Hits count -1, the misses of each other class C count P(C) / (1 - P(class of r)) (Kononenko's
        // ReliefF; 1 for two classes). k of each where there are k; a class with fewer gives all it
        // has, each averaged over its own count, and a class with none adds nothing.
        const double p_r = double(count[y[r]]) / double(n);
        near_of[l].clear();
        for (std::size_t cls = 0; cls < classes; ++cls) {
          std::vector<std::size_t>& near = by_class[cls];
          const std::size_t kk = std::min(k, near.size());
          if (kk == 0) continue;
          std::partial_sort(near.begin(), near.begin() + kk, near.end(), nearer);
          const double sign_weight =
              cls == y[r] ? -1.0 / double(kk) : (double(count[cls]) / double(n)) / (1.0 - p_r) / double(kk);
          for (std::size_t q = 0; q < kk; ++q) near_of[l].emplace_back(near[q], sign_weight);
        }
      }
      const T* zr = &Z[r * stride];
      if constexpr (std::is_same_v<T, float>) {
        for (std::size_t p = 0; p < stride; p += kUpdatePanel) {
          const std::size_t len = std::min(kUpdatePanel, stride - p);
          for (std::size_t l = 0; l < labelings; ++l)
            for (const auto& [q, weight] : near_of[l])
              add_weighted_abs_diff(&acc[l * stride + p], zr + p, &Z[q * stride + p], static_cast<float>(weight), len);
        }
        for (std::size_t l = 0; l < labelings; ++l) {  // one instance's sum in float, then into the double total
          float* a = &acc[l * stride];
          double* wl = &w[l * d];
          for (std::size_t f = 0; f < d; ++f) wl[f] += double(a[f]);
          std::fill(a, a + stride, 0.0f);
        }
      } else {
        for (std::size_t l = 0; l < labelings; ++l) {
          double* wl = &w[l * d];
          for (const auto& [q, weight] : near_of[l]) {
            const T* zq = &Z[q * stride];
            for (std::size_t f = 0; f < d; ++f) wl[f] += weight * std::abs(zr[f] - zq[f]);
          }
        }
      }
    }
    partial[blk] = std::move(w);
  });
  std::vector<double> out(labelings * d, 0.0);
  const double norm = 1.0 / double(m);
  for (std::size_t l = 0; l < labelings; ++l) {
    double* o = &out[l * d];
    for (std::size_t blk = 0; blk < blocks; ++blk)
      for (std::size_t f = 0; f < d; ++f) o[f] += partial[blk][l * d + f];
    for (std::size_t f = 0; f < d; ++f) o[f] = scale[f] == T(0) ? 0.0 : o[f] * norm;
  }
  return out;
}

}  // namespace

std::vector<std::size_t> relieff_sample(std::size_t n, const ReliefFConfig& c) {
  if (c.n_samples == -1 || static_cast<std::size_t>(c.n_samples) == n) {
    std::vector<std::size_t> all(n);
    std::iota(all.begin(), all.end(), std::size_t{0});
    return all;
  }
  if (c.n_samples < 1 || static_cast<std::size_t>(c.n_samples) > n)
    throw std::invalid_argument("n_samples must be in [1, " + std::to_string(n) + "] or -1 (all), got " +
                                std::to_string(c.n_samples));
  // A seeded partial Fisher-Yates shuffle (splitmix64), drawn in order.
  std::vector<std::size_t> idx(n);
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  // Draw i is mix64(seed + i * golden ratio): splitmix64's stream from the seed.
  std::uint64_t draw = 0;
  auto next = [&] { return mix64(c.seed + 0x9e3779b97f4a7c15ULL * draw++); };
  const std::size_t m = static_cast<std::size_t>(c.n_samples);
  for (std::size_t i = 0; i < m; ++i) std::swap(idx[i], idx[i + next() % (n - i)]);
  idx.resize(m);
  return idx;
}

std::vector<double> relieff_weights(const float* X, std::size_t n, std::size_t d, const std::uint8_t* y,
                                    const ReliefFConfig& config) {
  return weights(X, n, d, y, 1, config);
}

std::vector<double> relieff_weights(const double* X, std::size_t n, std::size_t d, const std::uint8_t* y,
                                    const ReliefFConfig& config) {
  return weights(X, n, d, y, 1, config);
}

std::vector<double> relieff_weights_many(const float* X, std::size_t n, std::size_t d, const std::uint8_t* Y,
                                         std::size_t labelings, const ReliefFConfig& config) {
  return weights(X, n, d, Y, labelings, config);
}

std::vector<double> relieff_weights_many(const double* X, std::size_t n, std::size_t d, const std::uint8_t* Y,
                                         std::size_t labelings, const ReliefFConfig& config) {
  return weights(X, n, d, Y, labelings, config);
}

}  // namespace afford
