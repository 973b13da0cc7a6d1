// transfer.hpp: motion transfer between rigs, foot contacts, leg lengths.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <limits>
#include <stdexcept>
#include <string>

#include "convert.hpp"
#include "motion_align/transfer.hpp"

namespace motion_align::bindings {

void bind_transfer(py::module_& m) {
  py::enum_<FeetMode>(m, "FeetMode")
      .value("Planted", FeetMode::Planted)
      .value("Free", FeetMode::Free);
  py::enum_<RootMode>(m, "RootMode")
      .value("Scaled", RootMode::Scaled)
      .value("Source", RootMode::Source)
      .value("InPlace", RootMode::InPlace);
  m.def("feet_mode_name", &feet_mode_name, py::arg("mode"));
  m.def("parse_feet_mode", &parse_feet_mode, py::arg("name"));
  m.def("root_mode_name", &root_mode_name, py::arg("mode"));
  m.def("parse_root_mode", &parse_root_mode, py::arg("name"));

  py::class_<TransferSkeleton>(m, "TransferSkeleton",
                               "Joints at rest for motion transfer (names, parents, rest N x 3, "
                               "optional directions N x 3; Z up); transfer.hpp")
      .def(py::init<>())
      .def_readwrite("names", &TransferSkeleton::names)
      .def_readwrite("parents", &TransferSkeleton::parents)
      .def_readwrite("rest", &TransferSkeleton::rest)
      .def_readwrite("directions", &TransferSkeleton::directions)
      .def_property_readonly("joints", &TransferSkeleton::joints);
  py::class_<TransferTake>(m, "TransferTake",
                           "A skeleton with F x 3N positions and F x 4N world rotations "
                           "(relative to rest, w x y z); transfer.hpp")
      .def(py::init<>())
      .def_readwrite("skeleton", &TransferTake::skeleton)
      .def_property(
          "positions", [](const TransferTake& t) { return from_positions(t.positions); },
          [](TransferTake& t, const py::object& p) { t.positions = to_positions(p, "positions"); })
      .def_readwrite("rotations", &TransferTake::rotations)
      .def_readwrite("fps", &TransferTake::fps);
  py::class_<ContactOptions>(m, "ContactOptions")
      .def(py::init<>())
      .def_readwrite("height", &ContactOptions::height)
      .def_readwrite("speed", &ContactOptions::speed)
      .def_readwrite("frames", &ContactOptions::frames)
      .def_readwrite("gap", &ContactOptions::gap)
      .def_readwrite("release", &ContactOptions::release);
  py::class_<Contact>(m, "Contact")
      .def(py::init<>())
      .def_readwrite("foot", &Contact::foot)
      .def_readwrite("first", &Contact::first)
      .def_readwrite("last", &Contact::last);
  py::class_<TransferOptions>(m, "TransferOptions")
      .def(py::init<>())
      .def_readwrite("feet", &TransferOptions::feet)
      .def_readwrite("root", &TransferOptions::root)
      .def_readwrite("contacts", &TransferOptions::contacts)
      .def_readwrite("blend", &TransferOptions::blend)
      .def_readwrite("take_map", &TransferOptions::take_map)
      .def_readwrite("rig_map", &TransferOptions::rig_map);
  py::class_<TransferResult>(m, "TransferResult")
      .def_property_readonly("positions",
                             [](const TransferResult& r) { return from_positions(r.positions); })
      .def_readonly("rotations", &TransferResult::rotations)
      .def_readonly("take_map", &TransferResult::take_map)
      .def_readonly("rig_map", &TransferResult::rig_map)
      .def_readonly("source", &TransferResult::source)
      .def_readonly("how", &TransferResult::how)
      .def_readonly("scale", &TransferResult::scale)
      .def_readonly("travel_scale", &TransferResult::travel_scale)
      .def_readonly("take_leg", &TransferResult::take_leg)
      .def_readonly("rig_leg", &TransferResult::rig_leg)
      .def_readonly("take_ground", &TransferResult::take_ground)
      .def_readonly("heading", &TransferResult::heading)
      .def_readonly("contacts", &TransferResult::contacts)
      .def_property_readonly(
          "take_foot",
          [](const TransferResult& r) { return py::make_tuple(r.take_foot[0], r.take_foot[1]); })
      .def_property_readonly(
          "rig_foot",
          [](const TransferResult& r) { return py::make_tuple(r.rig_foot[0], r.rig_foot[1]); })
      .def_property_readonly(
          "rig_ankle",
          [](const TransferResult& r) { return py::make_tuple(r.rig_ankle[0], r.rig_ankle[1]); })
      .def_readonly("unreachable", &TransferResult::unreachable);

  m.def("transfer", &transfer, py::arg("take"), py::arg("rig"),
        py::arg_v("options", TransferOptions{}, "TransferOptions()"),
        py::call_guard<py::gil_scoped_release>());
  m.def(
      "foot_contacts",
      [](const py::object& track, double leg, double fps, int foot, const ContactOptions& options,
         double low) {
        const RowMatrix t = to_matrix(track, "track");
        py::gil_scoped_release release;
        return foot_contacts(t, leg, fps, foot, options, low);
      },
      py::arg("track"), py::arg("leg"), py::arg("fps"), py::arg("foot"),
      py::arg_v("options", ContactOptions{}, "ContactOptions()"),
      py::arg("low") = std::numeric_limits<double>::quiet_NaN());
  m.def(
      "foot_low_level",
      [](const py::object& track) { return foot_low_level(to_matrix(track, "track")); },
      py::arg("track"));
  m.def(
      "leg_length",
      [](const py::object& positions, const JointMap& map) {
        const Positions p = to_positions(positions, "positions");
        return leg_length(p, static_cast<int>(p.cols() / 3), map);
      },
      py::arg("positions"), py::arg("map"));
  m.def("unit_in_metres", &unit_in_metres, py::arg("leg"),
        "The length unit of a skeleton in metres from its leg length in its units (metres, "
        "centimetres, millimetres, inches, CMU's 1/0.45 inch).");
}

}  // namespace motion_align::bindings
