#include <pybind11/numpy.h>

#include "afford/features.hpp"
#include "afford/scanner.hpp"
#include "bindings.hpp"

namespace afford::bindings {

namespace {
py::array_t<float> to_numpy(std::vector<float>&& v) {
  auto* owner = new std::vector<float>(std::move(v));
  py::capsule free_when_done(owner, [](void* p) { delete static_cast<std::vector<float>*>(p); });
  return py::array_t<float>({owner->size()}, {sizeof(float)}, owner->data(), free_when_done);
}
}  // namespace

void DeclareFeatures(py::module_& m) {
  py::enum_<FeatureKind>(m, "FeatureKind", "What a feature is.")
      .value("MIN_RANGE", FeatureKind::MinRange)
      .value("MAX_RANGE", FeatureKind::MaxRange)
      .value("MEAN_RANGE", FeatureKind::MeanRange)
      .value("THETA", FeatureKind::Theta)
      .value("PHI", FeatureKind::Phi);
  py::class_<FeatureLocation>(m, "FeatureLocation", "A feature's grid (row, col), kind and histogram bin.");
  py::class_<FeatureLayout>(m, "FeatureLayout",
                            "The feature vector's layout: grid-major, 39 a grid (min, max, mean, 18 theta bins, 18 phi "
                            "bins). Map indices through it, never by arithmetic of your own.");
}

void BindFeatures(py::module_& m) {
  auto location = declared<FeatureLocation>(m, "FeatureLocation");
  location
      .def(py::init([](int r, int c, FeatureKind k, int bin) {
             return FeatureLocation{r, c, k, bin};
           }),
           py::arg("grid_row"), py::arg("grid_col"), py::arg("kind"), py::arg("bin") = 0)
      .def_readonly("grid_row", &FeatureLocation::grid_row)
      .def_readonly("grid_col", &FeatureLocation::grid_col)
      .def_readonly("kind", &FeatureLocation::kind)
      .def_readonly("bin", &FeatureLocation::bin);
  def_equality(location);

  const FeatureLayout layout_defaults;  // the core's defaults, not restated
  declared<FeatureLayout>(m, "FeatureLayout")
      .def(py::init<int, int, int, int>(), py::arg("grid_rows") = layout_defaults.grid_rows(),
           py::arg("grid_cols") = layout_defaults.grid_cols(), py::arg("bins") = layout_defaults.bins(),
           py::arg("pixels_per_grid") = layout_defaults.pixels_per_grid())
      .def_property_readonly("grid_rows", &FeatureLayout::grid_rows)
      .def_property_readonly("grid_cols", &FeatureLayout::grid_cols)
      .def_property_readonly("bins", &FeatureLayout::bins)
      .def_property_readonly("pixels_per_grid", &FeatureLayout::pixels_per_grid)
      .def_property_readonly("per_grid", &FeatureLayout::per_grid)
      .def_property_readonly("image_rows", &FeatureLayout::image_rows,
                             "Rows of the downscaled image the grids tile (a pixel: the mean of 2 x 2 beams).")
      .def_property_readonly("image_cols", &FeatureLayout::image_cols, "Its columns.")
      .def_property_readonly("beams_per_grid", &FeatureLayout::beams_per_grid, "Beams a grid spans on each side.")
      .def_property_readonly("beam_rows", &FeatureLayout::beam_rows, "Rows of the range image the features read.")
      .def_property_readonly("beam_cols", &FeatureLayout::beam_cols, "Its columns.")
      .def_property_readonly("size", &FeatureLayout::size)
      .def("__len__", &FeatureLayout::size)
      .def("grid_of_beam", &FeatureLayout::grid_of_beam, py::arg("row"), py::arg("col"),
           "The grid (grid_row * grid_cols + grid_col) the beam at (row, col) falls in (nearest beam, edge beyond).")
      .def(
          "grid_slice",
          [](const FeatureLayout& l, int grid) {
            const auto [first, last] = l.grid_features(grid);
            return py::slice(first, last, 1);
          },
          py::arg("grid"), "The slice of the feature vector that holds grid g's features.")
      .def("locate", &FeatureLayout::locate, py::arg("index"))
      .def("index", &FeatureLayout::index, py::arg("location"))
      .def("mirrored", &FeatureLayout::mirrored, py::arg("index"),
           "The feature that feature `index` becomes when the scene is mirrored left to right: its grid column and "
           "theta bin reflected (scanner symmetric about straight ahead).")
      .def(
          "mirror_permutation",
          [](const FeatureLayout& l) {
            py::array_t<std::int64_t> out(l.size());
            auto o = out.mutable_unchecked<1>();
            for (int i = 0; i < l.size(); ++i) o(i) = l.mirrored(i);
            return out;
          },
          "mirrored() of every feature as an int64 array P: a mirrored scene's features are features[P].")
      .def("name", &FeatureLayout::name, py::arg("index"))
      .def("bin_low_deg", &FeatureLayout::bin_low_deg, py::arg("kind"), py::arg("bin"));

  m.def(
      "extract_features",
      [](const RangeImage& img, const FeatureLayout& layout) {
        std::vector<float> f;
        {
          py::gil_scoped_release release;
          f = extract_features(img, layout);
        }
        return to_numpy(std::move(f));
      },
      py::arg("image"), py::arg_v("layout", FeatureLayout{}, "FeatureLayout()"),
      "The 35,100 features of a 720 x 720 range image (float32).");
  m.def(
      "downscale_ranges",
      [](const RangeImage& img) {
        std::vector<float> r;
        {
          py::gil_scoped_release release;
          r = downscale_ranges(img);
        }
        const auto h = static_cast<py::ssize_t>(img.rows / 2), w = static_cast<py::ssize_t>(img.cols / 2);
        auto* owner = new std::vector<float>(std::move(r));
        py::capsule free_when_done(owner, [](void* p) { delete static_cast<std::vector<float>*>(p); });
        return py::array_t<float>(
            {h, w}, {w * static_cast<py::ssize_t>(sizeof(float)), static_cast<py::ssize_t>(sizeof(float))},
            owner->data(), free_when_done);
      },
      py::arg("image"),
      "The 2 x 2 means of the returns, (rows/2, cols/2) float32 metres, +inf where none returned: the ranges the "
      "features see.");
  m.def(
      "extract_grid_features",
      [](const RangeImage& img, const std::vector<int>& grids, const FeatureLayout& layout) {
        std::vector<float> f;
        {
          py::gil_scoped_release release;
          f = extract_grid_features(img, grids, layout);
        }
        return to_numpy(std::move(f));
      },
      py::arg("image"), py::arg("grids"), py::arg_v("layout", FeatureLayout{}, "FeatureLayout()"),
      "Only the given grids' features (grid_row * grid_cols + grid_col), each exactly as extract_features gives it.");
  m.def(
      "extract_features_batch",
      [](const py::array& ranges, const std::vector<double>& alphas, const std::vector<double>& betas, double max_range,
         const FeatureLayout& layout) {
        const py::ssize_t rows = static_cast<py::ssize_t>(betas.size()), cols = static_cast<py::ssize_t>(alphas.size());
        if (!ranges.dtype().equal(py::dtype::of<float>()))
          throw std::invalid_argument("ranges must be float32 (metres), got " + std::string(py::str(ranges.dtype())));
        if (ranges.ndim() != 3 || ranges.shape(1) != rows || ranges.shape(2) != cols) {
          std::string shape = "(";
          for (py::ssize_t d = 0; d < ranges.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(ranges.shape(d));
          throw std::invalid_argument("ranges must have shape (n, " + std::to_string(rows) + ", " +
                                      std::to_string(cols) + ") to match the " + std::to_string(rows) + " betas and " +
                                      std::to_string(cols) + " alphas, got shape " + shape +
                                      (ranges.ndim() == 1 ? ",)" : ")"));
        }
        if (!(ranges.flags() & py::array::c_style))
          throw std::invalid_argument("ranges must be C-contiguous (row-major); pass numpy.ascontiguousarray(ranges)");
        const std::size_t n = static_cast<std::size_t>(ranges.shape(0));
        py::array_t<float> out({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(layout.size())});
        const float* in = static_cast<const float*>(ranges.data());
        float* o = out.mutable_data();
        {
          py::gil_scoped_release release;
          extract_features_batch(in, n, alphas, betas, max_range, layout, o);
        }
        return out;
      },
      py::arg("ranges"), py::arg("alphas"), py::arg("betas"), py::arg("max_range") = ScannerConfig{}.max_range,
      py::arg_v("layout", FeatureLayout{}, "FeatureLayout()"),
      "Features of many range images (n x rows x cols float32, sharing their angles): (n, 35100) float32.");
}

}  // namespace afford::bindings
