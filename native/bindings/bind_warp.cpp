// warp.hpp: warps and reparameterisation.
#include <pybind11/stl.h>

#include "convert.hpp"
#include "motion_align/warp.hpp"

namespace motion_align::bindings {

void bind_warp(py::module_& m) {
  py::class_<Warp>(m, "Warp")
      .def(py::init([](const py::object& samples, int target_frames) {
             return Warp(to_vector(samples, "samples"), target_frames);
           }),
           py::arg("samples"), py::arg("target_frames"))
      .def_property_readonly("samples", [](const Warp& w) { return to_numpy(w.samples()); })
      .def_property_readonly("reference_frames", &Warp::reference_frames)
      .def_property_readonly("target_frames", &Warp::target_frames)
      .def("__call__", &Warp::operator(), py::arg("reference_frame"))
      .def("gamma", &Warp::gamma, py::arg("t"))
      .def_static("identity", &Warp::identity, py::arg("frames"))
      .def_static("linear", &Warp::linear, py::arg("reference_frames"), py::arg("target_frames"));
  m.def("inverse", &inverse, py::arg("warp"));
  m.def("compose", &compose, py::arg("outer"), py::arg("inner"));
  m.def("resample", &resample, py::arg("warp"), py::arg("reference_frames"),
        py::arg("target_frames"));
  m.def("l1_distance_percent", &l1_distance_percent, py::arg("gamma"), py::arg("eta"));
  py::class_<RandomWarpOptions>(m, "RandomWarpOptions")
      .def(py::init<>())
      .def_readwrite("strength", &RandomWarpOptions::strength)
      .def_readwrite("modes", &RandomWarpOptions::modes)
      .def_readwrite("seed", &RandomWarpOptions::seed);
  m.def(
      "random_warp",
      [](int reference_frames, int target_frames, double strength, int modes, std::uint64_t seed) {
        RandomWarpOptions o;
        o.strength = strength;
        o.modes = modes;
        o.seed = seed;
        return random_warp(reference_frames, target_frames, o);
      },
      py::arg("reference_frames"), py::arg("target_frames"), py::arg("strength") = 0.5,
      py::arg("modes") = 3, py::arg("seed") = 0);
  m.def("reparameterize", &reparameterize, py::arg("motion"), py::arg("warp"),
        py::call_guard<py::gil_scoped_release>());
}

}  // namespace motion_align::bindings
