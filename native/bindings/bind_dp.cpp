// dp.hpp: the dynamic program's options and result, and the elastic DP on given features.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <stdexcept>
#include <string>

#include "convert.hpp"
#include "motion_align/dp.hpp"

namespace motion_align::bindings {

void bind_dp(py::module_& m) {
  py::class_<Window>(m, "Window")
      .def(py::init<>())
      .def_readwrite("lo", &Window::lo)
      .def_readwrite("hi", &Window::hi);
  py::class_<DpOptions>(m, "DpOptions")
      .def(py::init<>())
      .def_readwrite("neighbourhood", &DpOptions::neighbourhood)
      .def_readwrite("window", &DpOptions::window)
      .def_readwrite("anchors", &DpOptions::anchors)
      .def_readwrite("anchor_tolerances", &DpOptions::anchor_tolerances)
      .def_readwrite("tolerance", &DpOptions::tolerance)
      .def_readwrite("spread", &DpOptions::spread)
      .def_readwrite("keep_energy_field", &DpOptions::keep_energy_field)
      .def_readwrite("threads", &DpOptions::threads)
      .def("is_valid", [](const DpOptions& o) {
        std::string error;
        const bool ok = o.IsValid(&error);
        return py::make_tuple(ok, error);
      });
  py::class_<DpTerms>(m, "DpTerms")
      .def(py::init<>())
      .def_readwrite("anchor_nodes", &DpTerms::anchor_nodes)
      .def_readwrite("features_on_frames", &DpTerms::features_on_frames)
      .def_readwrite("free_target_start", &DpTerms::free_target_start)
      .def_readwrite("free_target_end", &DpTerms::free_target_end)
      .def_readwrite("free_reference_start", &DpTerms::free_reference_start)
      .def_readwrite("free_reference_end", &DpTerms::free_reference_end)
      .def_readwrite("free_end_weight", &DpTerms::free_end_weight)
      .def_readwrite("slope_penalty", &DpTerms::slope_penalty)
      .def_readwrite("slope_prior", &DpTerms::slope_prior)
      .def_readwrite("prior_rate", &DpTerms::prior_rate)
      .def("is_valid", [](const DpTerms& t) {
        std::string error;
        const bool ok = t.IsValid(&error);
        return py::make_tuple(ok, error);
      });
  py::class_<DpResult>(m, "DpResult")
      .def_readonly("path", &DpResult::path)
      .def_readonly("warp", &DpResult::warp)
      .def_readonly("energy", &DpResult::energy)
      .def_readonly("energy_scale", &DpResult::energy_scale)
      .def_readonly("cells", &DpResult::cells)
      .def_readonly("regularization", &DpResult::regularization)
      .def_readonly("energy_field", &DpResult::energy_field)
      .def_readonly("window", &DpResult::window)
      .def_readonly("reference_range", &DpResult::reference_range)
      .def_readonly("target_range", &DpResult::target_range);
  m.def("dp_instruction_set", &dp_instruction_set,
        "The instruction set the DP kernel runs on: 'avx512', 'avx2' or 'default' (the same "
        "bits on every one).");
  m.def("set_dp_instruction_set", &set_dp_instruction_set, py::arg("name"),
        "Makes the DP run on one instruction set ('' for the widest this CPU runs), for the whole "
        "process: for benchmarks and tests. ValueError for one this CPU cannot run.");
  m.def(
      "elastic_dp",
      [](const py::object& q1, const py::object& q2, const DpOptions& options,
         const DpTerms& terms) {
        const RowMatrix a = to_matrix(q1, "q1");
        const RowMatrix b = to_matrix(q2, "q2");
        py::gil_scoped_release release;
        return elastic_dp(a, b, options, terms);
      },
      py::arg("q1"), py::arg("q2"), py::arg_v("options", DpOptions{}, "DpOptions()"),
      py::arg_v("terms", DpTerms{}, "DpTerms()"));
}

}  // namespace motion_align::bindings
