#include <pybind11/numpy.h>

#include "afford/relieff.hpp"
#include "bindings.hpp"

namespace afford::bindings {

void BindReliefF(py::module_& m) {
  m.def(
      "relieff_weights",
      [](const py::array& X, const py::array& y, int n_neighbors, int n_samples, std::uint64_t seed, int n_threads) {
        const bool f32 = X.dtype().equal(py::dtype::of<float>()), f64 = X.dtype().equal(py::dtype::of<double>());
        if (!f32 && !f64)
          throw std::invalid_argument("X must be float32 or float64, got " + std::string(py::str(X.dtype())));
        if (X.ndim() != 2)
          throw std::invalid_argument("X must be 2-D (n_samples, n_features), got ndim " + std::to_string(X.ndim()));
        if (!(X.flags() & py::array::c_style))
          throw std::invalid_argument("X must be C-contiguous (row-major); pass numpy.ascontiguousarray(X)");
        // y: one labeling (n,) -> weights (d,), or several (L, n) -> (L, d) sharing the distances
        if (!y.dtype().equal(py::dtype::of<std::uint8_t>()) || !(y.flags() & py::array::c_style) ||
            (y.ndim() != 1 && y.ndim() != 2) || y.shape(y.ndim() - 1) != X.shape(0))
          throw std::invalid_argument(
              "y must be a contiguous uint8 array of class labels 0 .. C-1: one per row of X (shape (n,)), or one "
              "labeling per row (shape (L, n)) for the weights of L labelings at once");
        ReliefFConfig c;
        c.n_neighbors = n_neighbors;
        c.n_samples = n_samples;
        c.seed = seed;
        c.n_threads = n_threads;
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
}

}  // namespace afford::bindings
