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

// ReliefF over instances too many to hold at once (a store of tens of thousands of trials), read in
// chunks: the weights of relieff_weights_many with the same config (m sampled instances, their
// neighbours among all n), to rounding, in memory m x d plus one chunk. The labels (labelings x n,
// small) are given whole; the features arrive in three passes over the same chunks, each pass's
// chunks in instance order and together covering 0 .. n-1:
//   1. add_ranges: every feature's range (and a check that every value is finite), and the sampled
//      instances' own rows, kept;
//   2. add_neighbours: the sampled instances' distances to the chunk's instances, and their k
//      nearest hits and misses so far, in every labeling;
//   3. add_differences: the differences to those neighbours that the chunk holds, summed.
// Then weights() (labelings x d). Float input only (the store's dtype). A neighbour's distance
// has the bits it has in relieff_weights_many (its lower-indexed instance plays the part of a),
// so both find the same neighbours; the sums of differences are added in another order.
class ReliefFStream {
 public:
  // n instances of d features; Y: labelings x n labels (0 .. C-1, every class present), copied.
  // Throws std::invalid_argument as relieff_weights_many does for its labels and config.
  ReliefFStream(std::size_t n, std::size_t d, const std::uint8_t* Y, std::size_t labelings,
                const ReliefFConfig& config);
  // The sampled instances, in sampling order (relieff_sample(n, config)).
  const std::vector<std::size_t>& sample() const { return sample_; }
  // Which pass the next chunk belongs to (1, 2 or 3; 4 when every pass is done) and the first
  // instance it must start at.
  int pass() const { return pass_; }
  std::size_t next_instance() const { return next_; }
  // One chunk of `rows` consecutive instances from `first` (row-major rows x d) for the current
  // pass. Throws std::invalid_argument for a chunk out of order or of the wrong pass, naming the
  // instance expected, and (pass 1) for a value that is not finite, naming its instance and feature.
  void add_ranges(const float* X, std::size_t rows, std::size_t first);
  void add_neighbours(const float* X, std::size_t rows, std::size_t first);
  void add_differences(const float* X, std::size_t rows, std::size_t first);
  // labelings x d, once the three passes are done (std::logic_error before).
  std::vector<double> weights() const;

 private:
  struct Near {  // a neighbour candidate: its distance and instance, ordered by both
    double distance;
    std::size_t instance;
  };
  void check_chunk(int pass, std::size_t rows, std::size_t first) const;
  void advance(std::size_t rows);
  std::size_t n_, d_, labelings_, k_;
  ReliefFConfig config_;
  std::vector<std::uint8_t> Y_;
  std::vector<std::vector<std::size_t>> counts_;  // per labeling, per class
  std::vector<std::size_t> sample_, sample_of_;   // sampled instances; instance -> its sample index (or m)
  int pass_ = 1;
  std::size_t next_ = 0;
  std::vector<float> lo_, hi_, raw_;  // pass 1: ranges, and the sampled rows as they came (m x d)
  std::vector<std::size_t> cols_;     // the features that vary
  std::vector<float> shift_, scale_;  // their lows and 1 / ranges
  std::size_t stride_ = 0, panels_ = 0;
  std::vector<float> Zs_, sums_s_;       // the sampled rows normalised, and their lane sums
  std::vector<std::vector<Near>> near_;  // per (sample, labeling, class): the nearest so far
  std::vector<std::size_t> classes_at_;  // where labeling l's classes start in a sample's lists
  std::size_t lists_per_sample_ = 0;
  std::vector<std::vector<double>> partial_;  // pass 3: per block of samples, labelings x stride
};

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
