// time_curve.hpp: a warp as few Bezier keys, and back.
#include <pybind11/eigen.h>

#include <stdexcept>
#include <string>

#include "convert.hpp"
#include "motion_align/time_curve.hpp"

namespace motion_align::bindings {
namespace {

Eigen::MatrixX2d to_points(const py::object& obj, const char* what) {
  const RowMatrix m = to_matrix(obj, what);
  if (m.cols() != 2) throw std::invalid_argument(std::string(what) + " must be a (K, 2) array");
  return m;
}

}  // namespace

void bind_time_curve(py::module_& m) {
  py::class_<SimplifyOptions>(m, "SimplifyOptions")
      .def(py::init<>())
      .def_readwrite("tolerance", &SimplifyOptions::tolerance)
      .def_readwrite("max_keys", &SimplifyOptions::max_keys);
  py::class_<TimeCurve>(m, "TimeCurve")
      .def_property_readonly("frames", [](const TimeCurve& c) { return to_numpy(c.frames); })
      .def_property_readonly("values", [](const TimeCurve& c) { return to_numpy(c.values); })
      .def_property_readonly("slopes", [](const TimeCurve& c) { return to_numpy(c.slopes); })
      .def_property_readonly("handle_left",
                             [](const TimeCurve& c) -> Eigen::MatrixX2d { return c.handle_left; })
      .def_property_readonly("handle_right",
                             [](const TimeCurve& c) -> Eigen::MatrixX2d { return c.handle_right; })
      .def_readonly("max_error", &TimeCurve::max_error)
      .def_readonly("target_frames", &TimeCurve::target_frames);
  m.def("simplify_warp", &simplify_warp, py::arg("warp"), py::arg("options"));
  m.def(
      "evaluate_time_curve",
      [](const TimeCurve& c, const py::object& frames) {
        return to_numpy(evaluate_time_curve(c, to_vector(frames, "frames")));
      },
      py::arg("curve"), py::arg("frames"));
  m.def("warp_of_curve", &warp_of_curve, py::arg("curve"));
  m.def(
      "time_curve_from_keys",
      [](const py::object& keys, const py::object& left, const py::object& right, int frames) {
        return time_curve_from_keys(to_points(keys, "keys"), to_points(left, "handle_left"),
                                    to_points(right, "handle_right"), frames);
      },
      py::arg("keys"), py::arg("handle_left"), py::arg("handle_right"), py::arg("target_frames"));
}

}  // namespace motion_align::bindings
