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

// One instance's weighted differences to its neighbours, for G labelings at once: for each
// feature f < len (a multiple of 16), acc_j = sum over the neighbours q, in order, of w[q][j] *
// |zr[f] - zq[f]| in float (product then sum, as the portable loop does; a labeling of which q is
// no neighbour has w 0, which adds +0 and changes no bit), then out[j][f] += acc_j in double.
// Each sum stays in a register across the neighbours.
#if !defined(__clang__)  // GCC bug 105593 again, in _mm512_extractf64x4_pd and _mm512_cvtps_pd
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
template <int G>
__attribute__((target("avx512f"))) void neighbour_sums_avx512(const float* zr, const float* const* zq, const float* w,
                                                              std::size_t nq, std::size_t len, double* const* out) {
  for (std::size_t f = 0; f < len; f += 16) {
    __m512 acc[G];
    for (int j = 0; j < G; ++j) acc[j] = _mm512_setzero_ps();
    const __m512 a = _mm512_loadu_ps(zr + f);
    for (std::size_t q = 0; q < nq; ++q) {
      const __m512 d = _mm512_abs_ps(_mm512_sub_ps(a, _mm512_loadu_ps(zq[q] + f)));
      for (int j = 0; j < G; ++j) acc[j] = _mm512_add_ps(acc[j], _mm512_mul_ps(_mm512_set1_ps(w[q * G + j]), d));
    }
    for (int j = 0; j < G; ++j) {
      double* o = out[j] + f;
      const __m256 lo = _mm512_castps512_ps256(acc[j]);
      const __m256 hi = _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(acc[j]), 1));
      _mm512_storeu_pd(o, _mm512_add_pd(_mm512_loadu_pd(o), _mm512_cvtps_pd(lo)));
      _mm512_storeu_pd(o + 8, _mm512_add_pd(_mm512_loadu_pd(o + 8), _mm512_cvtps_pd(hi)));
    }
  }
}
#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif

template <int G>
__attribute__((target("avx2"))) void neighbour_sums_avx2(const float* zr, const float* const* zq, const float* w,
                                                         std::size_t nq, std::size_t len, double* const* out) {
  const __m256 sign = _mm256_set1_ps(-0.0f);
  for (std::size_t f = 0; f < len; f += 8) {
    __m256 acc[G];
    for (int j = 0; j < G; ++j) acc[j] = _mm256_setzero_ps();
    const __m256 a = _mm256_loadu_ps(zr + f);
    for (std::size_t q = 0; q < nq; ++q) {
      const __m256 d = _mm256_andnot_ps(sign, _mm256_sub_ps(a, _mm256_loadu_ps(zq[q] + f)));
      for (int j = 0; j < G; ++j) acc[j] = _mm256_add_ps(acc[j], _mm256_mul_ps(_mm256_set1_ps(w[q * G + j]), d));
    }
    for (int j = 0; j < G; ++j) {
      double* o = out[j] + f;
      _mm256_storeu_pd(o, _mm256_add_pd(_mm256_loadu_pd(o), _mm256_cvtps_pd(_mm256_castps256_ps128(acc[j]))));
      _mm256_storeu_pd(o + 4, _mm256_add_pd(_mm256_loadu_pd(o + 4), _mm256_cvtps_pd(_mm256_extractf128_ps(acc[j], 1))));
    }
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
// rows' own lane sums: for each pair, lane by lane (2 max - a) - b, then the 16 lanes summed as a
// fixed tree (halves, quarters, ...): the same bits on every CPU, and vector-friendly.
// `ab` subtracts a's sums first; with Both, `ba` subtracts b's first, so that a pair's distance
// can be the one with its lower-indexed row first, whichever side it came in on.
template <bool Both>
void l1_from_lanes(const float m[4][4][kMaxLanes], const float* const a[4], const float* const b[4], float ab[4][4],
                   float ba[4][4]) {
  static_assert(kMaxLanes == 16, "the tree below sums 16 lanes");
  auto tree = [](float t[kMaxLanes]) {
    for (std::size_t w = kMaxLanes / 2; w >= 1; w /= 2)
      for (std::size_t l = 0; l < w; ++l) t[l] += t[l + w];
    return t[0];
  };
  for (int i = 0; i < 4; ++i)
    for (int q = 0; q < 4; ++q) {
      float t[kMaxLanes];
      for (std::size_t l = 0; l < kMaxLanes; ++l) t[l] = (2.0f * m[i][q][l] - a[i][l]) - b[q][l];
      ab[i][q] = tree(t);
      if constexpr (Both) {
        for (std::size_t l = 0; l < kMaxLanes; ++l) t[l] = (2.0f * m[i][q][l] - b[q][l]) - a[i][l];
        ba[i][q] = tree(t);
      }
    }
}

template <int G>
void neighbour_sums_portable(const float* zr, const float* const* zq, const float* w, std::size_t nq, std::size_t len,
                             double* const* out) {
  for (std::size_t f = 0; f < len; ++f) {
    float acc[G] = {};
    for (std::size_t q = 0; q < nq; ++q) {
      const float d = std::abs(zr[f] - zq[q][f]);
      for (int j = 0; j < G; ++j) acc[j] = acc[j] + w[q * G + j] * d;
    }
    for (int j = 0; j < G; ++j) out[j][f] += double(acc[j]);
  }
}

// The kernel for G labelings on this CPU (see neighbour_sums_avx512).
template <int G>
void neighbour_sums_g(const float* zr, const float* const* zq, const float* w, std::size_t nq, std::size_t len,
                      double* const* out) {
#ifdef AFFORD_RELIEFF_AVX2
  if (detail::relieff_simd() >= 2) return neighbour_sums_avx512<G>(zr, zq, w, nq, len, out);
  if (detail::relieff_simd() == 1) return neighbour_sums_avx2<G>(zr, zq, w, nq, len, out);
#endif
  neighbour_sums_portable<G>(zr, zq, w, nq, len, out);
}

// At most 8 labelings a call (their sums fill registers); w is nq x g (more than 8: the first 8).
void neighbour_sums_group(std::size_t g, const float* zr, const float* const* zq, const float* w, std::size_t nq,
                          std::size_t len, double* const* out) {
  using Kernel = void (*)(const float*, const float* const*, const float*, std::size_t, std::size_t, double* const*);
  static constexpr Kernel by_group[8] = {neighbour_sums_g<1>, neighbour_sums_g<2>, neighbour_sums_g<3>,
                                         neighbour_sums_g<4>, neighbour_sums_g<5>, neighbour_sums_g<6>,
                                         neighbour_sums_g<7>, neighbour_sums_g<8>};
  by_group[g >= 1 && g <= 8 ? g - 1 : 7](zr, zq, w, nq, len, out);
}

template <class T>
void l1_1x4(const T* a, const T* b0, const T* b1, const T* b2, const T* b3, std::size_t len, T out[4]) {
#ifdef AFFORD_RELIEFF_AVX2
  if (simd_enabled()) return l1_1x4_avx2(a, b0, b1, b2, b3, len, out);
#endif
  l1_1x4_portable(a, b0, b1, b2, b3, len, out);
}

// Class counts of one labeling of n instances, checked: labels 0 .. C-1, at least two classes
// present, and (unless `gaps` allows classes without instances, as a subset of the instances may
// lack some) every class present. `which` names the labeling in messages ("" when there is one).
std::vector<std::size_t> class_counts(const std::uint8_t* y, std::size_t n, const std::string& which,
                                      bool gaps = false) {
  std::vector<std::size_t> count;
  for (std::size_t i = 0; i < n; ++i) {
    if (y[i] >= count.size()) count.resize(y[i] + 1, 0);
    ++count[y[i]];
  }
  for (std::size_t cls = 0; cls < count.size() && !gaps; ++cls)
    if (count[cls] == 0)
      throw std::invalid_argument(which + "labels must be 0 .. C-1 with every class present; class " +
                                  std::to_string(cls) + " has no instance");
  if (std::count_if(count.begin(), count.end(), [](std::size_t v) { return v > 0; }) < 2)
    throw std::invalid_argument(which + "ReliefF needs instances of at least two classes, got one class only (" +
                                std::to_string(n) + " instances)");
  return count;
}

// Range-normalised, zero-padded rows of some of X's rows and columns: Z[i][k] = (X[rows[i]][cols[k]]
// - lo[k]) * scale[k], and for float each row's lane sums per feature panel (the distances come
// from sums of max(a, b), above).
template <class T>
struct Normalised {
  std::size_t n = 0, stride = 0, panels = 0;
  std::vector<T> Z;
  std::vector<float> lane_sums;
};

template <class T>
Normalised<T> normalise(const T* X, std::size_t d, const std::vector<std::size_t>& rows,
                        const std::vector<std::size_t>& cols, const std::vector<T>& lo, const std::vector<T>& scale,
                        int threads) {
  Normalised<T> N;
  N.n = rows.size();
  N.stride = std::max(kMaxLanes, (cols.size() + kMaxLanes - 1) / kMaxLanes * kMaxLanes);  // both lane counts divide it
  N.panels = (N.stride + kPanel - 1) / kPanel;
  N.Z.assign(N.n * N.stride, T(0));
  parallel_for(N.n, threads, [&](std::size_t i) {
    const T* x = X + rows[i] * d;
    T* z = &N.Z[i * N.stride];
    for (std::size_t k = 0; k < cols.size(); ++k) z[k] = (x[cols[k]] - lo[k]) * scale[k];
  });
  if constexpr (std::is_same_v<T, float>) {
    N.lane_sums.assign(N.n * N.panels * kMaxLanes, 0.0f);
    parallel_for(N.n, threads, [&](std::size_t i) {
      for (std::size_t f = 0; f < N.stride; ++f)
        N.lane_sums[(i * N.panels + f / kPanel) * kMaxLanes + f % kMaxLanes] += N.Z[i * N.stride + f];
    });
  }
  return N;
}

// Manhattan distances between the rows of N, a tile of kTile x kTile rows and a panel of features
// at a time. With `query` empty: every pair (n x n, symmetric, 0 on the diagonal), each computed
// once; else from each query row (indices into N's rows, in their order) to every row (m x n). A
// pair has the same bits either way: its lower-indexed row plays the part of a, and its panels
// are summed in order.
template <class T>
std::vector<double> distances(const Normalised<T>& N, const std::vector<std::size_t>& query, int threads,
                              ReliefFProgress* progress) {
  const std::size_t n = N.n, stride = N.stride, panels = N.panels;
  const bool all = query.empty();
  const std::size_t m = all ? n : query.size();
  auto row_of = [&](std::size_t i) { return all ? i : query[i]; };
  const std::size_t row_tiles = (m + kTile - 1) / kTile, col_tiles = (n + kTile - 1) / kTile;
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t a = 0; a < row_tiles; ++a)
    for (std::size_t b = all ? a : 0; b < col_tiles; ++b) pairs.emplace_back(a, b);
  std::vector<double> D(m * n, 0.0);
  const T* Z = N.Z.data();
  if (progress) progress->total += std::uint64_t(all ? n * (n - 1) / 2 : m * n) * stride;
  parallel_for(pairs.size(), threads, [&](std::size_t t) {
    const std::size_t i0 = pairs[t].first * kTile, j0 = pairs[t].second * kTile;
    const std::size_t i1 = std::min(m, i0 + kTile), j1 = std::min(n, j0 + kTile);
    if (progress) {
      const std::size_t tile = (i1 - i0) * (j1 - j0);
      progress->done += std::uint64_t(all && i0 == j0 ? (i1 - i0) * (i1 - i0 - 1) / 2 : tile) * stride;
    }
    for (std::size_t p = 0; p < stride; p += kPanel) {
      const std::size_t len = std::min(kPanel, stride - p);
      if constexpr (std::is_same_v<T, float>) {
        // Four rows at a time against four: fewer loads per distance. Rows past the tile's end
        // repeat its last row and are dropped, as are the pairs of a row with itself and, for
        // every pair, those with j <= i (the diagonal tiles' lower halves).
        const std::size_t panel = p / kPanel;
        for (std::size_t i = i0; i < i1; i += 4) {
          const float *a[4], *sa[4];  // rows and their lane sums
          std::size_t ri[4];
          for (std::size_t r = 0; r < 4; ++r) {
            ri[r] = row_of(std::min(i + r, i1 - 1));
            a[r] = &Z[ri[r] * stride + p];
            sa[r] = &N.lane_sums[(ri[r] * panels + panel) * kMaxLanes];
          }
          for (std::size_t j = j0; j < j1; j += 4) {
            if (all && j + 3 <= i) continue;  // wholly below the diagonal
            const float *b[4], *sb[4];
            for (std::size_t q = 0; q < 4; ++q) {
              const std::size_t row = std::min(j + q, j1 - 1);
              b[q] = &Z[row * stride + p];
              sb[q] = &N.lane_sums[(row * panels + panel) * kMaxLanes];
            }
            float mx[4][4][kMaxLanes], ab[4][4], ba[4][4];
            max_lanes_4x4(a, b, len, mx);
            if (all)
              l1_from_lanes<false>(mx, sa, sb, ab, ba);  // every pair here has its lower row in a
            else
              l1_from_lanes<true>(mx, sa, sb, ab, ba);
            for (std::size_t r = 0; r < 4 && i + r < i1; ++r)
              for (std::size_t q = 0; q < 4 && j + q < j1; ++q) {
                const std::size_t col = j + q;
                if (all ? col > i + r : col != ri[r]) D[(i + r) * n + col] += ri[r] < col ? ab[r][q] : ba[r][q];
              }
          }
        }
      } else {
        for (std::size_t i = i0; i < i1; ++i) {  // |a - b| = |b - a|: the order of a pair does not matter
          const T* a = &Z[row_of(i) * stride + p];
          double* out_row = &D[i * n];
          std::size_t j = all ? std::max(j0, i + 1) : j0;
          for (; j + 4 <= j1; j += 4) {
            T out[4];
            l1_1x4(a, &Z[j * stride + p], &Z[(j + 1) * stride + p], &Z[(j + 2) * stride + p], &Z[(j + 3) * stride + p],
                   len, out);
            for (int q = 0; q < 4; ++q) out_row[j + q] += out[q];
          }
          for (; j < j1; ++j) {
            T out[4];
            l1_1x4(a, &Z[j * stride + p], &Z[j * stride + p], &Z[j * stride + p], &Z[j * stride + p], len, out);
            out_row[j] += out[0];
          }
          if (!all) out_row[row_of(i)] = 0.0;  // a row and itself
        }
      }
    }
    if (all)
      for (std::size_t i = i0; i < i1; ++i)
        for (std::size_t j = std::max(j0, i + 1); j < j1; ++j) D[j * n + i] = D[i * n + j];
  });
  return D;
}

// A neighbour's weight in the sums of instance r's differences (Kononenko's ReliefF): a hit -1 / kk,
// a miss of class `cls` P(cls) / (1 - P(class of r)) / kk (1 / kk for two classes), kk being the
// neighbours its class gave; `count` holds the labeling's class counts over its n instances.
double neighbour_weight(const std::vector<std::size_t>& count, std::size_t n, std::size_t cls, std::size_t yr,
                        std::size_t kk) {
  const double p_r = double(count[yr]) / double(n);
  return cls == yr ? -1.0 / double(kk) : (double(count[cls]) / double(n)) / (1.0 - p_r) / double(kk);
}

// One pass of ReliefF's neighbours and weight updates over some of the instances: the candidates
// (rows of the full set's normalised matrix, ascending), their labels (labelings x candidates),
// and the sampled instances as positions among the candidates. `distance_row(s, row)` fills the
// distances of sample s to every candidate.
struct Pass {
  std::vector<std::size_t> candidates;
  std::vector<std::uint8_t> labels;
  std::vector<std::vector<std::size_t>> counts;  // per labeling, per class
  std::vector<std::size_t> samples;
};

// Each labeling's sums over the pass's sampled instances of their weighted differences to their
// nearest hits and misses (labelings x stride, the normalised features), in blocks of sampled
// instances whose partial sums are added in block order, so that the result does not depend on
// the thread count. An instance's neighbours in every labeling are found first; its differences
// to them are then summed a panel of features at a time, so that the neighbours' rows (mostly the
// same instances in every labeling) are read from cache. Each feature's sum runs over the
// neighbours in order.
template <class T, class DistanceRow>
std::vector<double> neighbour_sums(const Normalised<T>& N, const Pass& pass, std::size_t labelings, std::size_t k,
                                   int threads, ReliefFProgress* progress, DistanceRow distance_row) {
  const std::size_t stride = N.stride, n = pass.candidates.size(), m = pass.samples.size();
  constexpr std::size_t kBlock = 64;
  const std::size_t blocks = (m + kBlock - 1) / kBlock;
  std::vector<std::vector<double>> partial(blocks);  // labelings x stride each
  // A sample's work: its neighbours' differences, and (as much again per candidate) their search.
  const std::uint64_t per_sample = std::uint64_t(labelings) * (2 * k * stride + n);
  parallel_for(blocks, threads, [&](std::size_t blk) {
    std::vector<double> w(labelings * stride, 0.0);
    std::vector<std::size_t> union_rows;  // float: the neighbours of a group of labelings
    std::vector<float> union_w;
    std::vector<const float*> union_z;
    std::vector<double> dr(n);
    std::vector<std::size_t> order(n);
    std::vector<std::vector<std::size_t>> by_class;
    std::vector<std::vector<std::pair<std::size_t, double>>> near_of(labelings);  // (candidate, signed weight)
    for (std::size_t s = blk * kBlock; s < std::min(m, (blk + 1) * kBlock); ++s) {
      const std::size_t r = pass.samples[s];
      distance_row(s, dr.data());
      // Nearer: by distance, then by index, a strict order, so the k nearest of a class are the
      // first k of that class in the order of all candidates. The nearest few (every labeling's
      // neighbours, as a rule) are found once, in order; a labeling whose classes they do not
      // fill looks through all candidates.
      auto nearer = [&dr](std::size_t a, std::size_t b) { return dr[a] < dr[b] || (dr[a] == dr[b] && a < b); };
      order.resize(n);
      std::iota(order.begin(), order.end(), std::size_t{0});
      order.erase(order.begin() + static_cast<std::ptrdiff_t>(r));
      const std::size_t head = std::min(order.size(), 4 * k + 8);
      std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(head), order.end(), nearer);
      for (std::size_t l = 0; l < labelings; ++l) {
        const std::uint8_t* y = &pass.labels[l * n];
        const std::vector<std::size_t>& count = pass.counts[l];
        const std::size_t classes = count.size();
        by_class.resize(classes);
        for (auto& v : by_class) v.clear();
        // Every class gets min(k, its other instances) neighbours: from the head when it holds them.
        bool filled = true;
        for (std::size_t q = 0; q < head; ++q) {
          const std::size_t j = order[q];
          if (by_class[y[j]].size() < k) by_class[y[j]].push_back(j);
        }
        for (std::size_t cls = 0; cls < classes; ++cls) {
          const std::size_t others = count[cls] - (cls == y[r] ? 1 : 0);
          if (by_class[cls].size() < std::min(k, others)) filled = false;
        }
        if (!filled) {
          for (auto& v : by_class) v.clear();
          for (std::size_t j = 0; j < n; ++j)
            if (j != r) by_class[y[j]].push_back(j);
          for (std::vector<std::size_t>& near : by_class) {
            const std::size_t kk = std::min(k, near.size());
            std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(kk), near.end(), nearer);
            near.resize(kk);
          }
        }
        // Hits count -1, the misses of each other class C count P(C) / (1 - P(class of r)) (Kononenko's
        // ReliefF; 1 for two classes). k of each where there are k; a class with fewer gives all it
        // has, each averaged over its own count, and a class with none adds nothing.
        near_of[l].clear();
        for (std::size_t cls = 0; cls < classes; ++cls) {
          const std::vector<std::size_t>& near = by_class[cls];
          const std::size_t kk = near.size();
          if (kk == 0) continue;
          const double sign_weight = neighbour_weight(count, n, cls, y[r], kk);
          for (std::size_t q = 0; q < kk; ++q) near_of[l].emplace_back(pass.candidates[near[q]], sign_weight);
        }
      }
      const T* zr = &N.Z[pass.candidates[r] * stride];
      if constexpr (std::is_same_v<T, float>) {
        // Every labeling's neighbours, once each, in index order, with their weight in each
        // labeling (0 where they are none of its neighbours): each labeling's sum runs over its
        // neighbours in index order whichever others come with it.
        for (std::size_t l0 = 0; l0 < labelings; l0 += 8) {
          const std::size_t g = std::min<std::size_t>(8, labelings - l0);
          union_rows.clear();
          for (std::size_t l = l0; l < l0 + g; ++l)
            for (const auto& nw : near_of[l]) union_rows.push_back(nw.first);
          std::sort(union_rows.begin(), union_rows.end());
          union_rows.erase(std::unique(union_rows.begin(), union_rows.end()), union_rows.end());
          union_w.assign(union_rows.size() * g, 0.0f);
          for (std::size_t l = l0; l < l0 + g; ++l)
            for (const auto& [q, weight] : near_of[l]) {
              const std::size_t at = std::lower_bound(union_rows.begin(), union_rows.end(), q) - union_rows.begin();
              union_w[at * g + (l - l0)] = static_cast<float>(weight);
            }
          union_z.resize(union_rows.size());
          for (std::size_t u = 0; u < union_rows.size(); ++u) union_z[u] = &N.Z[union_rows[u] * stride];
          double* out[8];
          for (std::size_t j = 0; j < g; ++j) out[j] = &w[(l0 + j) * stride];
          neighbour_sums_group(g, zr, union_z.data(), union_w.data(), union_rows.size(), stride, out);
        }
      } else {
        for (std::size_t l = 0; l < labelings; ++l) {
          double* wl = &w[l * stride];
          for (const auto& [q, weight] : near_of[l]) {
            const T* zq = &N.Z[q * stride];
            for (std::size_t f = 0; f < stride; ++f) wl[f] += weight * std::abs(zr[f] - zq[f]);
          }
        }
      }
    }
    if (progress) progress->done += per_sample * (std::min(m, (blk + 1) * kBlock) - blk * kBlock);
    partial[blk] = std::move(w);
  });
  std::vector<double> out(labelings * stride, 0.0);
  for (std::size_t blk = 0; blk < blocks; ++blk)
    for (std::size_t f = 0; f < out.size(); ++f) out[f] += partial[blk][f];
  return out;
}

bool& force_rows_path() {
  static bool force = false;
  return force;
}

// Weights of every labeling (Y: labelings x n, row-major) on the whole set and on each subset of
// its instances: (1 + subsets) x labelings x d. The features constant over the whole set weigh 0
// and are left out of every distance (they add nothing to one). The distances of the whole set
// are computed once; a subset's differ only in the features whose range is narrower on the
// subset (each difference is divided by the range it has there), and those are added to them.
template <class T>
std::vector<double> weights(const T* X, std::size_t n, std::size_t d, const std::uint8_t* Y, std::size_t labelings,
                            const std::vector<std::vector<std::size_t>>& subsets, const ReliefFConfig& c) {
  // --- what is asked for
  if (n < 2 || d < 1) throw std::invalid_argument("ReliefF needs at least 2 instances and 1 feature");
  if (labelings < 1) throw std::invalid_argument("ReliefF needs at least one labeling of the instances");
  if (c.n_neighbors < 1) throw std::invalid_argument("n_neighbors must be >= 1");
  auto name = [&](std::size_t l) { return labelings > 1 ? "labeling " + std::to_string(l) + ": " : std::string(); };
  Pass whole;
  whole.candidates.resize(n);
  std::iota(whole.candidates.begin(), whole.candidates.end(), std::size_t{0});
  whole.labels.assign(Y, Y + labelings * n);
  for (std::size_t l = 0; l < labelings; ++l) whole.counts.push_back(class_counts(Y + l * n, n, name(l)));
  const std::vector<std::size_t> sample = relieff_sample(n, c);
  const bool all_sampled = sample.size() == n && !force_rows_path();  // every pair's distance is needed
  whole.samples = sample;
  for (std::size_t s = 0; s < subsets.size(); ++s) {
    const std::vector<std::size_t>& sub = subsets[s];
    if (sub.size() < 2) throw std::invalid_argument("subset " + std::to_string(s) + " holds fewer than 2 instances");
    for (std::size_t i = 0; i < sub.size(); ++i)
      if (sub[i] >= n || (i > 0 && sub[i] <= sub[i - 1]))
        throw std::invalid_argument("subset " + std::to_string(s) + " must hold ascending instance indices below " +
                                    std::to_string(n) + " without repeats");
  }
  const std::size_t k = static_cast<std::size_t>(c.n_neighbors);

  // --- ranges: column blocks in parallel; v - v is 0 for a finite v and NaN otherwise, so `probe`
  // flags a non-finite value without a branch in the loop (the first one is then found in order).
  // `rows` null: every row.
  constexpr std::size_t kColumns = 512;
  auto ranges = [&](const std::vector<std::size_t>* rows, const std::vector<std::size_t>& cols, std::vector<T>& lo,
                    std::vector<T>& hi) {
    lo.assign(cols.size(), std::numeric_limits<T>::infinity());
    hi.assign(cols.size(), -std::numeric_limits<T>::infinity());
    std::atomic<bool> finite{true};
    const std::size_t count = rows ? rows->size() : n;
    parallel_for((cols.size() + kColumns - 1) / kColumns, c.n_threads, [&](std::size_t blk) {
      const std::size_t k0 = blk * kColumns, k1 = std::min(cols.size(), k0 + kColumns);
      T probe = 0;
      for (std::size_t i = 0; i < count; ++i) {
        const T* x = X + (rows ? (*rows)[i] : i) * d;
        for (std::size_t q = k0; q < k1; ++q) {
          const T v = x[cols[q]];
          probe += v - v;
          lo[q] = std::min(lo[q], v);
          hi[q] = std::max(hi[q], v);
        }
      }
      if (!(probe == 0)) finite = false;
    });
    return bool(finite);
  };
  std::vector<std::size_t> every(d);
  std::iota(every.begin(), every.end(), std::size_t{0});
  std::vector<T> lo_all, hi_all;
  if (!ranges(nullptr, every, lo_all, hi_all))
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t f = 0; f < d; ++f)
        if (!std::isfinite(X[i * d + f]))
          throw std::invalid_argument("feature " + std::to_string(f) + " of instance " + std::to_string(i) +
                                      " is not finite: ReliefF needs finite values");
  std::vector<std::size_t> cols;  // the features that vary, and their ranges
  std::vector<T> lo, hi, scale;
  for (std::size_t f = 0; f < d; ++f)
    if (hi_all[f] > lo_all[f]) {
      cols.push_back(f);
      lo.push_back(lo_all[f]);
      hi.push_back(hi_all[f]);
      scale.push_back(T(1) / (hi_all[f] - lo_all[f]));
    }
  std::vector<double> out((1 + subsets.size()) * labelings * d, 0.0);
  if (cols.empty()) return out;  // every feature constant: every weight 0
  const Normalised<T> N = normalise(X, d, whole.candidates, cols, lo, scale, c.n_threads);

  // --- the whole set's distances: every pair, or the sampled rows' to every row
  // The work of the neighbour sums, known now; the subsets' corrections are counted when known.
  if (c.progress) {
    std::vector<char> sampled(n, 0);
    for (std::size_t r : sample) sampled[r] = 1;
    std::uint64_t work = std::uint64_t(sample.size()) * (2 * k * N.stride + n);
    for (const auto& sub : subsets) {
      std::uint64_t held = 0;
      for (std::size_t i : sub) held += std::uint64_t(sampled[i]);
      work += held * (2 * k * N.stride + sub.size());
    }
    c.progress->total += work * labelings;
  }
  const std::vector<double> D =
      distances(N, all_sampled ? std::vector<std::size_t>{} : sample, c.n_threads, c.progress);
  // The row of D holding instance i's distances (sampled instances only, when not every pair is known).
  std::vector<std::size_t> d_row(n, n);
  for (std::size_t s = 0; s < sample.size(); ++s) d_row[sample[s]] = all_sampled ? sample[s] : s;

  // Weights from a pass's sums: divided by the sampled count and by each feature's range there
  // relative to the whole set's (`ratio`; 1 for the whole set, 0 for a feature constant there).
  auto finish = [&](const std::vector<double>& sums, std::size_t m, const std::vector<double>& ratio, double* o) {
    const double norm = 1.0 / double(m);
    for (std::size_t l = 0; l < labelings; ++l)
      for (std::size_t q = 0; q < cols.size(); ++q)
        o[l * d + cols[q]] = ratio[q] == 0.0 ? 0.0 : sums[l * N.stride + q] * norm * ratio[q];
  };
  finish(neighbour_sums(N, whole, labelings, k, c.n_threads, c.progress,
                        [&](std::size_t s, double* row) {
                          const double* src = &D[d_row[whole.samples[s]] * n];
                          std::copy(src, src + n, row);
                        }),
         whole.samples.size(), std::vector<double>(cols.size(), 1.0), out.data());

  for (std::size_t s = 0; s < subsets.size(); ++s) {
    Pass pass;
    pass.candidates = subsets[s];
    const std::size_t ns = pass.candidates.size();
    pass.labels.resize(labelings * ns);
    for (std::size_t l = 0; l < labelings; ++l) {
      for (std::size_t j = 0; j < ns; ++j) pass.labels[l * ns + j] = Y[l * n + pass.candidates[j]];
      pass.counts.push_back(class_counts(
          &pass.labels[l * ns], ns, "subset " + std::to_string(s) + ", " + (name(l).empty() ? "" : name(l)), true));
    }
    // The subset samples the whole set's sampled instances that it holds, in their order.
    std::vector<std::size_t> position(n, n);
    for (std::size_t j = 0; j < ns; ++j) position[pass.candidates[j]] = j;
    for (std::size_t r : sample)
      if (position[r] < n) pass.samples.push_back(position[r]);
    if (pass.samples.empty())
      throw std::invalid_argument("subset " + std::to_string(s) + " holds none of the sampled instances");
    // Ranges on the subset; the features whose range is narrower there get the difference of
    // their scales as a correction of the whole set's distances.
    std::vector<T> lo_s, hi_s;
    ranges(&pass.candidates, cols, lo_s, hi_s);
    std::vector<double> ratio(cols.size(), 1.0);
    std::vector<std::size_t> narrower, narrower_cols;
    std::vector<T> narrower_lo, narrower_scale;
    for (std::size_t q = 0; q < cols.size(); ++q) {
      if (!(hi_s[q] > lo_s[q])) {
        ratio[q] = 0.0;  // constant on the subset: no difference among its instances, weight 0
      } else if (hi_s[q] < hi[q] || lo_s[q] > lo[q]) {
        ratio[q] = double(hi[q] - lo[q]) / double(hi_s[q] - lo_s[q]);
        narrower.push_back(q);
        narrower_cols.push_back(cols[q]);
        narrower_lo.push_back(lo[q]);
        narrower_scale.push_back(T(1) / (hi_s[q] - lo_s[q]) - scale[q]);
      }
    }
    std::vector<double> Dc;
    std::vector<std::size_t> c_row(ns, ns);  // the row of Dc holding a subset instance's corrections
    if (!narrower.empty()) {
      const Normalised<T> Nc =
          normalise(X, d, pass.candidates, narrower_cols, narrower_lo, narrower_scale, c.n_threads);
      const std::vector<std::size_t> query = all_sampled ? std::vector<std::size_t>{} : pass.samples;
      Dc = distances(Nc, query, c.n_threads, c.progress);
      for (std::size_t t = 0; t < pass.samples.size(); ++t) c_row[pass.samples[t]] = all_sampled ? pass.samples[t] : t;
    }
    finish(neighbour_sums(N, pass, labelings, k, c.n_threads, c.progress,
                          [&](std::size_t t, double* row) {
                            const std::size_t r = pass.samples[t];
                            const double* whole_row = &D[d_row[pass.candidates[r]] * n];
                            for (std::size_t j = 0; j < ns; ++j) row[j] = whole_row[pass.candidates[j]];
                            if (!Dc.empty()) {
                              const double* corr = &Dc[c_row[r] * ns];
                              for (std::size_t j = 0; j < ns; ++j) row[j] += corr[j];
                            }
                          }),
           pass.samples.size(), ratio, out.data() + (1 + s) * labelings * d);
  }
  return out;
}

}  // namespace

bool& detail::relieff_force_rows_path() { return force_rows_path(); }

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

namespace {

// Distances from some rows A (the sampled instances, `ids_a` their instance indices) to the rows B
// of one chunk (instances first_b ..), both normalised alike (stride, panels, lane sums): na x nb,
// each pair with the bits distances() gives it in a set holding both (the lower-indexed instance
// plays the part of a; panels summed in order; a row and itself 0).
std::vector<double> cross_distances(const float* Za, const float* Sa, const std::vector<std::size_t>& ids_a,
                                    const float* Zb, const float* Sb, std::size_t first_b, std::size_t nb,
                                    std::size_t stride, std::size_t panels, int threads) {
  const std::size_t na = ids_a.size();
  const std::size_t row_tiles = (na + kTile - 1) / kTile, col_tiles = (nb + kTile - 1) / kTile;
  std::vector<double> D(na * nb, 0.0);
  parallel_for(row_tiles * col_tiles, threads, [&](std::size_t t) {
    const std::size_t i0 = (t / col_tiles) * kTile, j0 = (t % col_tiles) * kTile;
    const std::size_t i1 = std::min(na, i0 + kTile), j1 = std::min(nb, j0 + kTile);
    for (std::size_t p = 0; p < stride; p += kPanel) {
      const std::size_t len = std::min(kPanel, stride - p), panel = p / kPanel;
      for (std::size_t i = i0; i < i1; i += 4) {
        const float *a[4], *sa[4];
        for (std::size_t r = 0; r < 4; ++r) {
          const std::size_t row = std::min(i + r, i1 - 1);
          a[r] = &Za[row * stride + p];
          sa[r] = &Sa[(row * panels + panel) * kMaxLanes];
        }
        for (std::size_t j = j0; j < j1; j += 4) {
          const float *b[4], *sb[4];
          for (std::size_t q = 0; q < 4; ++q) {
            const std::size_t row = std::min(j + q, j1 - 1);
            b[q] = &Zb[row * stride + p];
            sb[q] = &Sb[(row * panels + panel) * kMaxLanes];
          }
          float mx[4][4][kMaxLanes], ab[4][4], ba[4][4];
          max_lanes_4x4(a, b, len, mx);
          l1_from_lanes<true>(mx, sa, sb, ab, ba);
          for (std::size_t r = 0; r < 4 && i + r < i1; ++r)
            for (std::size_t q = 0; q < 4 && j + q < j1; ++q) {
              const std::size_t ia = ids_a[i + r], ib = first_b + j + q;
              if (ia != ib) D[(i + r) * nb + j + q] += ia < ib ? ab[r][q] : ba[r][q];
            }
        }
      }
    }
  });
  return D;
}

// A chunk's rows 0 .. rows-1 normalised as normalise() does (the stream's varying features, their
// lows and scales), with their lane sums.
Normalised<float> normalise_chunk(const float* X, std::size_t rows, std::size_t d, const std::vector<std::size_t>& cols,
                                  const std::vector<float>& lo, const std::vector<float>& scale, int threads) {
  std::vector<std::size_t> all(rows);
  std::iota(all.begin(), all.end(), std::size_t{0});
  return normalise(X, d, all, cols, lo, scale, threads);
}

}  // namespace

ReliefFStream::ReliefFStream(std::size_t n, std::size_t d, const std::uint8_t* Y, std::size_t labelings,
                             const ReliefFConfig& config)
    : n_(n), d_(d), labelings_(labelings), k_(0), config_(config) {
  if (n < 2 || d < 1) throw std::invalid_argument("ReliefF needs at least 2 instances and 1 feature");
  if (labelings < 1) throw std::invalid_argument("ReliefF needs at least one labeling of the instances");
  if (config.n_neighbors < 1) throw std::invalid_argument("n_neighbors must be >= 1");
  k_ = static_cast<std::size_t>(config.n_neighbors);
  config_.progress = nullptr;
  Y_.assign(Y, Y + labelings * n);
  for (std::size_t l = 0; l < labelings; ++l)
    counts_.push_back(
        class_counts(Y + l * n, n, labelings > 1 ? "labeling " + std::to_string(l) + ": " : std::string()));
  sample_ = relieff_sample(n, config);
  sample_of_.assign(n, sample_.size());
  for (std::size_t s = 0; s < sample_.size(); ++s) sample_of_[sample_[s]] = s;
  for (std::size_t l = 0; l < labelings; ++l) {
    classes_at_.push_back(lists_per_sample_);
    lists_per_sample_ += counts_[l].size();
  }
  lo_.assign(d, std::numeric_limits<float>::infinity());
  hi_.assign(d, -std::numeric_limits<float>::infinity());
  raw_.assign(sample_.size() * d, 0.0f);
}

void ReliefFStream::check_chunk(int pass, std::size_t rows, std::size_t first) const {
  static const char* const names[] = {"", "add_ranges", "add_neighbours", "add_differences"};
  if (pass_ != pass)
    throw std::invalid_argument(
        std::string(names[pass]) + ": the stream is " +
        (pass_ > 3 ? std::string("done") : "in pass " + std::to_string(pass_) + " (" + names[pass_] + ")"));
  if (first != next_ || rows == 0 || rows > n_ - next_)
    throw std::invalid_argument(std::string(names[pass]) + ": expected a chunk of 1 to " + std::to_string(n_ - next_) +
                                " instances from instance " + std::to_string(next_) + ", got " + std::to_string(rows) +
                                " from " + std::to_string(first));
}

void ReliefFStream::advance(std::size_t rows) {
  next_ += rows;
  if (next_ < n_) return;
  next_ = 0;
  ++pass_;
  if (pass_ == 2) {
    // Ranges known: the features that vary, and the sampled rows normalised once.
    for (std::size_t f = 0; f < d_; ++f)
      if (hi_[f] > lo_[f]) cols_.push_back(f);
    for (std::size_t f : cols_) {
      shift_.push_back(lo_[f]);
      scale_.push_back(1.0f / (hi_[f] - lo_[f]));
    }
    Normalised<float> N = normalise_chunk(raw_.data(), sample_.size(), d_, cols_, shift_, scale_, config_.n_threads);
    std::vector<float>().swap(raw_);
    stride_ = N.stride;
    panels_ = N.panels;
    Zs_ = std::move(N.Z);
    sums_s_ = std::move(N.lane_sums);
    near_.assign(sample_.size() * lists_per_sample_, {});
  }
  if (pass_ == 3) {
    // Pass 3 sums in fixed blocks of sampled instances (at most 32), added in block order: the
    // weights do not depend on the thread count.
    const std::size_t m = sample_.size(), block = std::max<std::size_t>(64, (m + 31) / 32);
    partial_.assign((m + block - 1) / block, std::vector<double>(cols_.empty() ? 0 : labelings_ * stride_, 0.0));
  }
}

void ReliefFStream::add_ranges(const float* X, std::size_t rows, std::size_t first) {
  check_chunk(1, rows, first);
  for (std::size_t i = 0; i < rows; ++i) {
    const float* x = X + i * d_;
    for (std::size_t f = 0; f < d_; ++f) {
      if (!std::isfinite(x[f]))
        throw std::invalid_argument("feature " + std::to_string(f) + " of instance " + std::to_string(first + i) +
                                    " is not finite: ReliefF needs finite values");
      lo_[f] = std::min(lo_[f], x[f]);
      hi_[f] = std::max(hi_[f], x[f]);
    }
    const std::size_t s = sample_of_[first + i];
    if (s < sample_.size()) std::copy(x, x + d_, &raw_[s * d_]);
  }
  advance(rows);
}

void ReliefFStream::add_neighbours(const float* X, std::size_t rows, std::size_t first) {
  check_chunk(2, rows, first);
  if (!cols_.empty()) {
    const Normalised<float> N = normalise_chunk(X, rows, d_, cols_, shift_, scale_, config_.n_threads);
    const std::vector<double> D = cross_distances(Zs_.data(), sums_s_.data(), sample_, N.Z.data(), N.lane_sums.data(),
                                                  first, rows, stride_, panels_, config_.n_threads);
    // Each sampled instance's nearest of every class so far: by distance, then by instance (a
    // strict order; the chunks come in instance order, so a later tie never displaces).
    parallel_for(sample_.size(), config_.n_threads, [&](std::size_t s) {
      const std::size_t self = sample_[s];
      for (std::size_t j = 0; j < rows; ++j) {
        const std::size_t inst = first + j;
        if (inst == self) continue;
        const Near c{D[s * rows + j], inst};
        for (std::size_t l = 0; l < labelings_; ++l) {
          std::vector<Near>& near = near_[s * lists_per_sample_ + classes_at_[l] + Y_[l * n_ + inst]];
          if (near.size() == k_ && !(c.distance < near.back().distance)) continue;
          if (near.size() < k_)
            near.push_back(c);
          else
            near.back() = c;
          for (std::size_t q = near.size() - 1; q > 0 && c.distance < near[q - 1].distance; --q)
            std::swap(near[q], near[q - 1]);
        }
      }
    });
  }
  advance(rows);
}

void ReliefFStream::add_differences(const float* X, std::size_t rows, std::size_t first) {
  check_chunk(3, rows, first);
  if (!cols_.empty()) {
    const std::vector<float> Z = normalise_chunk(X, rows, d_, cols_, shift_, scale_, config_.n_threads).Z;
    const std::size_t m = sample_.size(), blocks = partial_.size(), block = (m + blocks - 1) / blocks;
    parallel_for(blocks, config_.n_threads, [&](std::size_t blk) {
      std::vector<double>& w = partial_[blk];
      std::vector<std::size_t> union_rows;
      std::vector<float> union_w;
      std::vector<const float*> union_z;
      for (std::size_t s = blk * block; s < std::min(m, (blk + 1) * block); ++s) {
        const std::size_t r = sample_[s];
        for (std::size_t l0 = 0; l0 < labelings_; l0 += 8) {
          const std::size_t g = std::min<std::size_t>(8, labelings_ - l0);
          // This chunk's neighbours of the group's labelings, in instance order, each with its weight
          // in each labeling (neighbour_weight, as relieff_weights_many weighs them).
          union_rows.clear();
          for (std::size_t l = l0; l < l0 + g; ++l)
            for (std::size_t c = 0; c < counts_[l].size(); ++c)
              for (const Near& nb : near_[s * lists_per_sample_ + classes_at_[l] + c])
                if (nb.instance >= first && nb.instance < first + rows) union_rows.push_back(nb.instance);
          if (union_rows.empty()) continue;
          std::sort(union_rows.begin(), union_rows.end());
          union_rows.erase(std::unique(union_rows.begin(), union_rows.end()), union_rows.end());
          union_w.assign(union_rows.size() * g, 0.0f);
          for (std::size_t l = l0; l < l0 + g; ++l) {
            const std::vector<std::size_t>& count = counts_[l];
            const std::uint8_t yr = Y_[l * n_ + r];
            for (std::size_t c = 0; c < count.size(); ++c) {
              const std::vector<Near>& near = near_[s * lists_per_sample_ + classes_at_[l] + c];
              if (near.empty()) continue;
              const double weight = neighbour_weight(count, n_, c, yr, near.size());
              for (const Near& nb : near)
                if (nb.instance >= first && nb.instance < first + rows) {
                  const std::size_t at =
                      std::lower_bound(union_rows.begin(), union_rows.end(), nb.instance) - union_rows.begin();
                  union_w[at * g + (l - l0)] = static_cast<float>(weight);
                }
            }
          }
          union_z.resize(union_rows.size());
          for (std::size_t u = 0; u < union_rows.size(); ++u) union_z[u] = &Z[(union_rows[u] - first) * stride_];
          double* out[8];
          for (std::size_t j = 0; j < g; ++j) out[j] = &w[(l0 + j) * stride_];
          neighbour_sums_group(g, &Zs_[s * stride_], union_z.data(), union_w.data(), union_rows.size(), stride_, out);
        }
      }
    });
  }
  advance(rows);
}

std::vector<double> ReliefFStream::weights() const {
  if (pass_ != 4)
    throw std::logic_error("ReliefFStream::weights: the three passes are not done (in pass " + std::to_string(pass_) +
                           ", at instance " + std::to_string(next_) + ")");
  std::vector<double> out(labelings_ * d_, 0.0);
  if (cols_.empty()) return out;
  const double norm = 1.0 / double(sample_.size());
  for (std::size_t l = 0; l < labelings_; ++l)
    for (std::size_t q = 0; q < cols_.size(); ++q) {
      double sum = 0.0;
      for (const std::vector<double>& w : partial_) sum += w[l * stride_ + q];
      out[l * d_ + cols_[q]] = sum * norm;
    }
  return out;
}

std::vector<double> relieff_weights(const float* X, std::size_t n, std::size_t d, const std::uint8_t* y,
                                    const ReliefFConfig& config) {
  return weights(X, n, d, y, 1, {}, config);
}

std::vector<double> relieff_weights(const double* X, std::size_t n, std::size_t d, const std::uint8_t* y,
                                    const ReliefFConfig& config) {
  return weights(X, n, d, y, 1, {}, config);
}

std::vector<double> relieff_weights_many(const float* X, std::size_t n, std::size_t d, const std::uint8_t* Y,
                                         std::size_t labelings, const ReliefFConfig& config) {
  return weights(X, n, d, Y, labelings, {}, config);
}

std::vector<double> relieff_weights_many(const double* X, std::size_t n, std::size_t d, const std::uint8_t* Y,
                                         std::size_t labelings, const ReliefFConfig& config) {
  return weights(X, n, d, Y, labelings, {}, config);
}

std::vector<double> relieff_weights_subsets(const float* X, std::size_t n, std::size_t d, const std::uint8_t* Y,
                                            std::size_t labelings, const std::vector<std::vector<std::size_t>>& subsets,
                                            const ReliefFConfig& config) {
  return weights(X, n, d, Y, labelings, subsets, config);
}

std::vector<double> relieff_weights_subsets(const double* X, std::size_t n, std::size_t d, const std::uint8_t* Y,
                                            std::size_t labelings, const std::vector<std::vector<std::size_t>>& subsets,
                                            const ReliefFConfig& config) {
  return weights(X, n, d, Y, labelings, subsets, config);
}

}  // namespace afford
