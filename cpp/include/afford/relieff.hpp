#pragma once
// ReliefF feature weights (thesis Algorithm 2; Kononenko's ReliefF for two classes): for m sampled
// instances, the k nearest hits and the k nearest misses under the Manhattan distance of
// range-normalised features, and
//     w_f = (1 / m) sum_r [ (1/k) sum_misses |x_rf - x_mf| - (1/k) sum_hits |x_rf - x_hf| ] / range_f.
// Features constant over the data weigh 0 and take no part in the distances. With m < n only the
// m sampled instances' distances to all others are computed (memory and time m x n, not n^2).
// Distances and differences use float accumulation for float input (lanes summed in a fixed order,
// so every CPU gives the same bits; distances as sum (2 max(a, b) - a - b), one max and one add an
// element) and double for double input (sum |a - b|).
// A feature constant over the data has range 0 and weight 0.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace afford {

// How far a computation has come, in units of work (a pair's distance over one feature, a
// neighbour's difference over one feature): `total` grows as the work becomes known, `done` as
// it is finished. Another thread may read both while the computation runs.
struct ReliefFProgress {
  std::atomic<std::uint64_t> done{0}, total{0};
};

struct ReliefFConfig {
  int n_neighbors = 10;                 // k: nearest hits and nearest misses per sampled instance
  int n_samples = -1;                   // m: instances sampled (-1: all n, each once, in index order)
  std::uint64_t seed = 0;               // which m instances, when m < n (drawn without replacement)
  int n_threads = 1;                    // worker threads; the weights do not depend on it
  ReliefFProgress* progress = nullptr;  // where to count the work done, if anywhere
};

// Weights of the d features of n instances (row-major n x d, float or double) with labels 0 .. C-1.
// With more than two classes, the k nearest misses of each other class C count with weight
// P(C) / (1 - P(class of r)) (Kononenko's ReliefF). A class with fewer than k other instances
// gives all it has, averaged over its own count (as skrebate does). Throws std::invalid_argument
// naming the problem: non-finite values, a missing label value, one class only, or m outside [1, n].
std::vector<double> relieff_weights(const float* X, std::size_t n, std::size_t d, const std::uint8_t* y,
                                    const ReliefFConfig& config);
std::vector<double> relieff_weights(const double* X, std::size_t n, std::size_t d, const std::uint8_t* y,
                                    const ReliefFConfig& config);

// The weights of several labelings of the same instances (Y: labelings x n, row-major; e.g. the
// outcomes of every behaviour on one set of trials), labelings x d, each equal to its own
// relieff_weights: the pairwise distances, which do not depend on the labels, are computed once.
std::vector<double> relieff_weights_many(const float* X, std::size_t n, std::size_t d, const std::uint8_t* Y,
                                         std::size_t labelings, const ReliefFConfig& config);
std::vector<double> relieff_weights_many(const double* X, std::size_t n, std::size_t d, const std::uint8_t* Y,
                                         std::size_t labelings, const ReliefFConfig& config);

// The weights of several labelings on the whole set of instances and on each of several subsets of
// them (ascending instance indices, e.g. the training parts of cross-validation folds):
// (1 + subsets) x labelings x d, the whole set's first. Each subset's weights are those of
// relieff_weights_many on its instances alone (to rounding: its distances are the whole set's,
// corrected for the features whose range is narrower on the subset), with the subset sampling
// those of the whole set's sampled instances that it holds (all of them when m = n). One
// distance pass serves every subset.
std::vector<double> relieff_weights_subsets(const float* X, std::size_t n, std::size_t d, const std::uint8_t* Y,
                                            std::size_t labelings, const std::vector<std::vector<std::size_t>>& subsets,
                                            const ReliefFConfig& config);
std::vector<double> relieff_weights_subsets(const double* X, std::size_t n, std::size_t d, const std::uint8_t* Y,
                                            std::size_t labelings, const std::vector<std::vector<std::size_t>>& subsets,
                                            const ReliefFConfig& config);

// The instances a config samples from n (ascending when all are used), for reports and tests.
std::vector<std::size_t> relieff_sample(std::size_t n, const ReliefFConfig& config);

namespace detail {
// Which kernels run: 0 portable loops, 1 AVX2, 2 AVX-512 for the distances (AVX2 elsewhere); by
// default the best the CPU has (relieff_simd_supported). Tests step it down to check that every
// level finds the same neighbours.
int relieff_simd_supported();
int& relieff_simd();
// With m < n only the sampled instances' distances are computed (m x n, not all pairs). Tests set
// this to take that path with m = n too, to check that it gives the all-pairs path's bits.
bool& relieff_force_rows_path();
}  // namespace detail

}  // namespace afford
