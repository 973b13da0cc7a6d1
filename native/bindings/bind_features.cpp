// features.hpp and keyframes.hpp: the methods' features and the keyframe procedure's pieces.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <stdexcept>

#include "convert.hpp"
#include "motion_align/features.hpp"
#include "motion_align/keyframes.hpp"

namespace motion_align::bindings {

void bind_features(py::module_& m) {
  py::class_<SrvtOptions>(m, "SrvtOptions")
      .def(py::init<>())
      .def_readwrite("smoothing", &SrvtOptions::smoothing)
      .def_readwrite("speed_guard", &SrvtOptions::speed_guard);
  py::class_<MovingFrameOptions>(m, "MovingFrameOptions")
      .def(py::init<>())
      .def_readwrite("smoothing", &MovingFrameOptions::smoothing)
      .def_readwrite("torsion_guard", &MovingFrameOptions::torsion_guard)
      .def_readwrite("speed_guard", &MovingFrameOptions::speed_guard);
  m.def(
      "srvt",
      [](const py::object& trajectory, const SrvtOptions& options) {
        const RowMatrix x = to_matrix(trajectory, "trajectory");
        if (x.rows() < 2) throw std::invalid_argument("trajectory: needs at least 2 frames");
        py::gil_scoped_release release;
        return srvt(x, options);
      },
      py::arg("trajectory"), py::arg_v("options", SrvtOptions{}, "SrvtOptions()"));
  m.def(
      "elevation_events",
      [](const py::object& z, int smoothing) {
        return elevation_events(to_vector(z, "z"), smoothing);
      },
      py::arg("z"), py::arg("smoothing") = -1);
  py::class_<KeyframePair>(m, "KeyframePair")
      .def_readonly("reference", &KeyframePair::reference)
      .def_readonly("target", &KeyframePair::target)
      .def_readonly("confidence", &KeyframePair::confidence);
  m.def("moving_joints", &moving_joints, py::arg("motion"), py::arg("count") = 8,
        py::arg("max_correlation") = 0.98, py::arg("min_range") = 0.05);
}

}  // namespace motion_align::bindings
