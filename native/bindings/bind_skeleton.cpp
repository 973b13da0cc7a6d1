// skeleton.hpp and normalize.hpp: the canonical body joints, joint maps, normalisation.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "convert.hpp"
#include "motion_align/normalize.hpp"
#include "motion_align/skeleton.hpp"

namespace motion_align::bindings {

void bind_skeleton(py::module_& m) {
  m.def("canonical_joints", &canonical_joints);
  m.def("canonical_parents", &canonical_parents);
  py::enum_<MapSource>(m, "MapSource")
      .value("none", MapSource::None)
      .value("name", MapSource::Name)
      .value("hierarchy", MapSource::Hierarchy)
      .value("topology", MapSource::Topology)
      .value("override", MapSource::Override)
      .value("markers", MapSource::Markers);
  m.def("map_source_name", &map_source_name, py::arg("source"));
  py::class_<JointMap>(m, "JointMap")
      .def(py::init<>())
      .def_readwrite("joint", &JointMap::joint)
      .def_readwrite("source", &JointMap::source)
      .def_readwrite("centre", &JointMap::centre)
      .def_readwrite("method", &JointMap::method)
      .def_readwrite("sides_guessed", &JointMap::sides_guessed)
      .def("mapped", &JointMap::mapped);
  m.def("map_joints", &map_joints, py::arg("motion"),
        py::arg_v("overrides", JointMapOverrides{}, "JointMapOverrides()"),
        py::call_guard<py::gil_scoped_release>());
  m.def("canonical_motion", &canonical_motion, py::arg("motion"), py::arg("map"));

  py::class_<NormalizeOptions>(m, "NormalizeOptions")
      .def(py::init<>())
      .def_readwrite("scale", &NormalizeOptions::scale)
      .def_readwrite("proportions", &NormalizeOptions::proportions)
      .def_readwrite("translation", &NormalizeOptions::translation)
      .def_readwrite("heading", &NormalizeOptions::heading);
  py::class_<Normalization>(m, "Normalization")
      .def_readonly("scale", &Normalization::scale)
      .def_readonly("bone_scale", &Normalization::bone_scale)
      .def_readonly("heading", &Normalization::heading)
      .def_readonly("heading_known", &Normalization::heading_known)
      .def_readonly("pivot_from", &Normalization::pivot_from)
      .def_readonly("pivot_to", &Normalization::pivot_to);
  m.def("normalization", &normalization, py::arg("reference"), py::arg("reference_map"),
        py::arg("target"), py::arg("target_map"),
        py::arg_v("options", NormalizeOptions{}, "NormalizeOptions()"));
  m.def("apply_normalization", &apply_normalization, py::arg("motion"), py::arg("normalization"));
  m.def("skeleton_size", &skeleton_size, py::arg("motion"));
}

}  // namespace motion_align::bindings
