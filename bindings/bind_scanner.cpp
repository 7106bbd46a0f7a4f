#include <pybind11/numpy.h>

#include <optional>

#include "afford/random.hpp"
#include "afford/scanner.hpp"
#include "afford/world.hpp"
#include "bindings.hpp"

namespace afford::bindings {

void DeclareScanner(py::module_& m) {
  py::class_<ScannerConfig>(m, "ScannerConfig",
                            "Where a scan's rays go (angles in rad, ranges in m); see afford/scanner.hpp for the "
                            "frame: alpha 0 = left .. pi = right, beta > 0 looks down, row 0 is up.");
  py::class_<RangeImage>(m, "RangeImage",
                         "A scan: ranges (rows x cols, float32 metres, +inf = no return), the angle of each column "
                         "(alpha) and row (beta), and the scanner pose.");
  py::enum_<ScanBackend>(m, "ScanBackend", "How rays are cast.")
      .value("ANALYTIC", ScanBackend::Analytic)
      .value("ODE", ScanBackend::Ode);
}

void BindScanner(py::module_& m) {
  declared<ScannerConfig>(m, "ScannerConfig")
      .def(py::init<>())
      .def("__copy__", [](const ScannerConfig& c) { return c; })
      .def(
          "__deepcopy__", [](const ScannerConfig& c, py::dict) { return c; }, py::arg("memo"))
      .def_readwrite("rows", &ScannerConfig::rows)
      .def_readwrite("cols", &ScannerConfig::cols)
      .def_readwrite("alpha_min", &ScannerConfig::alpha_min, "rad, column 0 (left)")
      .def_readwrite("alpha_max", &ScannerConfig::alpha_max, "rad, last column (right)")
      .def_readwrite("beta_min", &ScannerConfig::beta_min, "rad, row 0 (up)")
      .def_readwrite("beta_max", &ScannerConfig::beta_max, "rad, last row (down)")
      .def_readwrite("row_begin", &ScannerConfig::row_begin, "first row of the band scanned")
      .def_readwrite("row_end", &ScannerConfig::row_end, "one past the band's last row; -1 = rows")
      .def_readwrite("max_range", &ScannerConfig::max_range, "m")
      .def_readwrite("noise_sigma", &ScannerConfig::noise_sigma, "m; 0 switches the noise off")
      .def_readwrite("seed", &ScannerConfig::seed)
      .def("validate", &ScannerConfig::validate)
      .def("alpha", &ScannerConfig::alpha, py::arg("col"), "Mirror angle of a column (rad).")
      .def("beta", &ScannerConfig::beta, py::arg("row"), "Pitch angle of a row (rad).")
      .def("direction", &ScannerConfig::direction, py::arg("alpha"), py::arg("beta"),
           "Unit beam direction in the scanner frame.")
      .def(
          "directions",
          [](const ScannerConfig& c) {
            std::vector<double> d = c.directions();
            py::array_t<double> out(
                {static_cast<py::ssize_t>(c.rows), static_cast<py::ssize_t>(c.cols), py::ssize_t{3}});
            std::copy(d.begin(), d.end(), out.mutable_data());
            return out;
          },
          "Unit direction of every beam in the scanner frame, float64 (rows, cols, 3).")
      .def(
          "beam_towards",
          [](const ScannerConfig& c, const Eigen::Vector3d& point) -> std::optional<std::pair<double, double>> {
            double row, col;
            if (!c.beam_towards(point, row, col)) return std::nullopt;
            return std::make_pair(row, col);
          },
          py::arg("point"),
          "The fractional (row, col) of the beam pointing at a point of the scanner frame (m), or None when no beam "
          "of the sweep does.");

  declared<RangeImage>(m, "RangeImage")
      .def_readonly("rows", &RangeImage::rows)
      .def_readonly("cols", &RangeImage::cols)
      .def_readonly("row_begin", &RangeImage::row_begin)
      .def_readonly("row_end", &RangeImage::row_end)
      .def_readonly("max_range", &RangeImage::max_range)
      .def_readonly("scanner_pose", &RangeImage::scanner_pose)
      .def_property_readonly(
          "ranges",
          [](py::object self) {
            auto& img = self.cast<RangeImage&>();
            // A read-only view that keeps the image alive; copy it to change it.
            py::array_t<float> view({img.rows, img.cols}, {sizeof(float) * img.cols, sizeof(float)}, img.ranges.data(),
                                    self);
            py::detail::array_proxy(view.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
            return view;
          },
          "float32 (rows, cols) view of the ranges in metres; +inf where nothing returned.")
      .def_property_readonly(
          "alphas", [](const RangeImage& img) { return py::array_t<double>(img.alphas.size(), img.alphas.data()); },
          "rad, the mirror angle of each column")
      .def_property_readonly(
          "betas", [](const RangeImage& img) { return py::array_t<double>(img.betas.size(), img.betas.data()); },
          "rad, the pitch angle of each row")
      .def(
          "points",
          [](const RangeImage& img) {
            std::vector<float> p;
            {
              py::gil_scoped_release release;
              p = points_in_world(img);
            }
            auto* owner = new std::vector<float>(std::move(p));
            py::capsule free_when_done(owner, [](void* q) { delete static_cast<std::vector<float>*>(q); });
            const py::ssize_t f = sizeof(float);
            return py::array_t<float>(
                {static_cast<py::ssize_t>(img.rows), static_cast<py::ssize_t>(img.cols), py::ssize_t{3}},
                {img.cols * 3 * f, 3 * f, f}, owner->data(), free_when_done);
          },
          "World-frame points of the beams, float32 (rows, cols, 3) metres; NaN where nothing returned.");

  m.attr("NO_RETURN") = py::float_(kNoReturn);
  m.def("mix64", &mix64, py::arg("z"),
        "splitmix64's mixer of the core's counter-based randomness: a bijection of 64-bit integers.");
  m.def("scan", py::overload_cast<const World&, const Pose&, const ScannerConfig&, ScanBackend>(&scan),
        py::arg("world"), py::arg("scanner"), py::arg_v("config", ScannerConfig{}, "ScannerConfig()"),
        py::arg_v("backend", ScanBackend::Analytic, "ScanBackend.ANALYTIC"), py::call_guard<py::gil_scoped_release>(),
        "Casts a scan from a scanner frame (world frame) against the ground, objects and robot.");
}

}  // namespace afford::bindings
