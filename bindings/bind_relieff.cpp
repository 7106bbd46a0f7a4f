#include <pybind11/numpy.h>

#include "afford/relieff.hpp"
#include "bindings.hpp"

namespace afford::bindings {

namespace {

// X (float32 or float64, 2-D, row-major) and its labels: one labeling (n,) or several (L, n).
// Returns whether X is float32.
bool check_data(const py::array& X, const py::array& y) {
  const bool f32 = X.dtype().equal(py::dtype::of<float>()), f64 = X.dtype().equal(py::dtype::of<double>());
  if (!f32 && !f64) throw std::invalid_argument("X must be float32 or float64, got " + std::string(py::str(X.dtype())));
  if (X.ndim() != 2)
    throw std::invalid_argument("X must be 2-D (n_samples, n_features), got ndim " + std::to_string(X.ndim()));
  if (!(X.flags() & py::array::c_style))
    throw std::invalid_argument("X must be C-contiguous (row-major); pass numpy.ascontiguousarray(X)");
  if (!y.dtype().equal(py::dtype::of<std::uint8_t>()) || !(y.flags() & py::array::c_style) ||
      (y.ndim() != 1 && y.ndim() != 2) || y.shape(y.ndim() - 1) != X.shape(0))
    throw std::invalid_argument(
        "y must be a contiguous uint8 array of class labels 0 .. C-1: one per row of X (shape (n,)), or one "
        "labeling per row (shape (L, n)) for the weights of L labelings at once");
  return f32;
}

ReliefFConfig config(int n_neighbors, int n_samples, std::uint64_t seed, int n_threads) {
  ReliefFConfig c;
  c.n_neighbors = n_neighbors;
  c.n_samples = n_samples;
  c.seed = seed;
  c.n_threads = n_threads;
  return c;
}

// One chunk of a ReliefFStream's pass: float32, 2-D, row-major, of the stream's d features.
std::size_t check_chunk(const py::array& X, std::size_t d) {
  if (!X.dtype().equal(py::dtype::of<float>()))
    throw std::invalid_argument("a ReliefFStream chunk must be float32 (the store's dtype), got " +
                                std::string(py::str(X.dtype())));
  if (X.ndim() != 2 || static_cast<std::size_t>(X.shape(1)) != d)
    throw std::invalid_argument("a ReliefFStream chunk must be 2-D (rows, " + std::to_string(d) + "), got ndim " +
                                std::to_string(X.ndim()) +
                                (X.ndim() == 2 ? " with " + std::to_string(X.shape(1)) + " columns" : std::string()));
  if (!(X.flags() & py::array::c_style))
    throw std::invalid_argument("a ReliefFStream chunk must be C-contiguous (row-major); pass numpy.ascontiguousarray");
  return static_cast<std::size_t>(X.shape(0));
}

}  // namespace

void BindReliefF(py::module_& m) {
  py::class_<ReliefFProgress>(m, "ReliefFProgress",
                              "How far a ReliefF computation has come, in units of work; read it from another "
                              "thread while relieff_weights_subsets runs.")
      .def(py::init<>())
      .def_property_readonly("done", [](const ReliefFProgress& p) { return p.done.load(); })
      .def_property_readonly("total", [](const ReliefFProgress& p) { return p.total.load(); });
  m.def(
      "relieff_weights",
      [](const py::array& X, const py::array& y, int n_neighbors, int n_samples, std::uint64_t seed, int n_threads) {
        const bool f32 = check_data(X, y);
        const ReliefFConfig c = config(n_neighbors, n_samples, seed, n_threads);
        const auto n = static_cast<std::size_t>(X.shape(0)), d = static_cast<std::size_t>(X.shape(1));
        const auto L = y.ndim() == 2 ? static_cast<std::size_t>(y.shape(0)) : std::size_t{1};
        const auto* labels = static_cast<const std::uint8_t*>(y.data());
        std::vector<double> w;
        {
          py::gil_scoped_release release;
          w = f32 ? relieff_weights_many(static_cast<const float*>(X.data()), n, d, labels, L, c)
                  : relieff_weights_many(static_cast<const double*>(X.data()), n, d, labels, L, c);
        }
        if (y.ndim() == 1) return py::array_t<double>(static_cast<py::ssize_t>(d), w.data());
        return py::array_t<double>({static_cast<py::ssize_t>(L), static_cast<py::ssize_t>(d)}, w.data());
      },
      py::arg("X"), py::arg("y"), py::arg("n_neighbors") = 10, py::arg("n_samples") = -1, py::arg("seed") = 0,
      py::arg("n_threads") = 1,
      "ReliefF weights (thesis Algorithm 2) of X's columns for class labels y: float64 (n_features,) for y of\n"
      "shape (n_samples,), or (L, n_features) for L labelings y of shape (L, n_samples), whose distances are\n"
      "computed once (each row equals the weights of its labeling alone).");
  m.def(
      "relieff_weights_subsets",
      [](const py::array& X, const py::array& Y, const std::vector<std::vector<std::size_t>>& subsets, int n_neighbors,
         int n_samples, std::uint64_t seed, int n_threads, ReliefFProgress* progress) {
        const bool f32 = check_data(X, Y);
        if (Y.ndim() != 2) throw std::invalid_argument("Y must be 2-D (L, n_samples): one labeling per row");
        ReliefFConfig c = config(n_neighbors, n_samples, seed, n_threads);
        c.progress = progress;
        const auto n = static_cast<std::size_t>(X.shape(0)), d = static_cast<std::size_t>(X.shape(1));
        const auto L = static_cast<std::size_t>(Y.shape(0));
        const auto* labels = static_cast<const std::uint8_t*>(Y.data());
        std::vector<double> w;
        {
          py::gil_scoped_release release;
          w = f32 ? relieff_weights_subsets(static_cast<const float*>(X.data()), n, d, labels, L, subsets, c)
                  : relieff_weights_subsets(static_cast<const double*>(X.data()), n, d, labels, L, subsets, c);
        }
        return py::array_t<double>(
            {static_cast<py::ssize_t>(subsets.size() + 1), static_cast<py::ssize_t>(L), static_cast<py::ssize_t>(d)},
            w.data());
      },
      py::arg("X"), py::arg("Y"), py::arg("subsets"), py::arg("n_neighbors") = 10, py::arg("n_samples") = -1,
      py::arg("seed") = 0, py::arg("n_threads") = 1, py::arg("progress") = nullptr,
      "ReliefF weights of L labelings Y (L, n_samples) on all of X's rows and on each subset of them\n"
      "(ascending row indices, e.g. cross-validation folds' training parts): (1 + subsets, L, n_features), all\n"
      "rows first. Each subset's weights are those of relieff_weights on its rows alone (to rounding), from one\n"
      "distance pass; a subset samples the sampled rows it holds. `progress` (a ReliefFProgress) counts the work.");
  using Pass = void (ReliefFStream::*)(const float*, std::size_t, std::size_t);
  auto chunk = [](Pass pass) {
    return [pass](ReliefFStream& stream, std::size_t d, const py::array& X, std::size_t first) {
      const std::size_t rows = check_chunk(X, d);
      py::gil_scoped_release release;
      (stream.*pass)(static_cast<const float*>(X.data()), rows, first);
    };
  };
  // The stream with its d, which its chunks are checked against.
  struct Stream {
    ReliefFStream stream;
    std::size_t d, labelings;
  };
  py::class_<Stream>(m, "ReliefFStream",
                     "ReliefF over instances read in chunks (afford.learning.relieff.relieff_stream drives it): "
                     "three passes over the same chunks in instance order (add_ranges, add_neighbours, "
                     "add_differences), then weights(): those of relieff_weights with the same m, to rounding.")
      .def(py::init([](std::size_t n, std::size_t d, const py::array& Y, int n_neighbors, int n_samples,
                       std::uint64_t seed, int n_threads) {
             if (!Y.dtype().equal(py::dtype::of<std::uint8_t>()) || !(Y.flags() & py::array::c_style) ||
                 Y.ndim() != 2 || static_cast<std::size_t>(Y.shape(1)) != n)
               throw std::invalid_argument("Y must be a contiguous uint8 array (L, n) = (L, " + std::to_string(n) +
                                           ") of class labels 0 .. C-1, one labeling per row");
             const auto L = static_cast<std::size_t>(Y.shape(0));
             return Stream{ReliefFStream(n, d, static_cast<const std::uint8_t*>(Y.data()), L,
                                         config(n_neighbors, n_samples, seed, n_threads)),
                           d, L};
           }),
           py::arg("n"), py::arg("d"), py::arg("Y"), py::arg("n_neighbors") = 10, py::arg("n_samples") = -1,
           py::arg("seed") = 0, py::arg("n_threads") = 1)
      .def_property_readonly("sample",
                             [](const Stream& s) {
                               const auto& v = s.stream.sample();
                               return py::array_t<std::int64_t>(static_cast<py::ssize_t>(v.size()),
                                                                reinterpret_cast<const std::int64_t*>(v.data()));
                             })
      .def_property_readonly("pass_", [](const Stream& s) { return s.stream.pass(); })
      .def_property_readonly("next_instance", [](const Stream& s) { return s.stream.next_instance(); })
      .def(
          "add_ranges",
          [f = chunk(&ReliefFStream::add_ranges)](Stream& s, const py::array& X, std::size_t first) {
            f(s.stream, s.d, X, first);
          },
          py::arg("X"), py::arg("first"))
      .def(
          "add_neighbours",
          [f = chunk(&ReliefFStream::add_neighbours)](Stream& s, const py::array& X, std::size_t first) {
            f(s.stream, s.d, X, first);
          },
          py::arg("X"), py::arg("first"))
      .def(
          "add_differences",
          [f = chunk(&ReliefFStream::add_differences)](Stream& s, const py::array& X, std::size_t first) {
            f(s.stream, s.d, X, first);
          },
          py::arg("X"), py::arg("first"))
      .def("weights", [](const Stream& s) {
        const std::vector<double> w = s.stream.weights();
        return py::array_t<double>({static_cast<py::ssize_t>(s.labelings), static_cast<py::ssize_t>(s.d)}, w.data());
      });
}

}  // namespace afford::bindings
