// bvh.hpp: reading, forward kinematics, retiming and writing BVH.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <algorithm>

#include "convert.hpp"
#include "motion_align/bvh.hpp"

namespace motion_align::bindings {

void bind_bvh(py::module_& m) {
  py::class_<BvhData>(m, "BvhData")
      .def_property_readonly("frames", &BvhData::frames)
      .def_property_readonly("frame_time", [](const BvhData& b) { return b.frame_time; })
      .def_property_readonly("joint_names",
                             [](const BvhData& b) {
                               std::vector<std::string> names;
                               for (const auto& j : b.joints) names.push_back(j.name);
                               return names;
                             })
      .def_property_readonly("channels", [](const BvhData& b) { return b.channels; })
      .def_property_readonly("joints", [](const BvhData& b) {
        static const char* kNames[] = {"Xposition", "Yposition", "Zposition",
                                       "Xrotation", "Yrotation", "Zrotation"};
        py::list out;
        for (const auto& j : b.joints) {
          py::dict d;
          d["name"] = j.name;
          d["parent"] = j.parent;
          d["offset"] = std::vector<double>{j.offset.x(), j.offset.y(), j.offset.z()};
          d["end_site"] = j.end_site;
          std::vector<std::string> channels;
          for (Channel c : j.channels) channels.push_back(kNames[static_cast<int>(c)]);
          d["channels"] = channels;
          d["position_channels"] =
              std::count_if(j.channels.begin(), j.channels.end(), [](Channel c) {
                return c == Channel::Xposition || c == Channel::Yposition ||
                       c == Channel::Zposition;
              });
          out.append(d);
        }
        return out;
      });
  m.def(
      "bvh_local_transforms",
      [](const BvhData& bvh) {
        const BvhLocalTransforms t = bvh_local_transforms(bvh);
        const py::ssize_t f = bvh.frames(), j = static_cast<py::ssize_t>(bvh.joints.size());
        py::array_t<double> rot({f, j, static_cast<py::ssize_t>(4)});
        py::array_t<double> tra({f, j, static_cast<py::ssize_t>(3)});
        std::copy(t.rotations.data(), t.rotations.data() + t.rotations.size(), rot.mutable_data());
        std::copy(t.translations.data(), t.translations.data() + t.translations.size(),
                  tra.mutable_data());
        return py::make_tuple(rot, tra);
      },
      py::arg("bvh"));
  m.def("read_bvh", &read_bvh, py::arg("path"), py::call_guard<py::gil_scoped_release>());
  m.def(
      "bvh_from_rotations",
      [](const BvhData& layout, const py::object& rotations, const py::object& root_positions,
         double frame_time) {
        const RowMatrix q = to_matrix(rotations, "rotations");
        const RowMatrix r = to_matrix(root_positions, "root_positions");
        py::gil_scoped_release release;
        return bvh_from_rotations(layout, q, r, frame_time);
      },
      py::arg("layout"), py::arg("rotations"), py::arg("root_positions"), py::arg("frame_time"));
  m.def("parse_bvh", &parse_bvh, py::arg("text"), py::arg("source") = "<string>",
        py::call_guard<py::gil_scoped_release>());
  m.def("bvh_to_motion", &bvh_to_motion, py::arg("bvh"), py::call_guard<py::gil_scoped_release>());
  m.def("crop_bvh", &crop_bvh, py::arg("bvh"), py::arg("first"), py::arg("last"));
  m.def("retime_bvh", &retime_bvh, py::arg("bvh"), py::arg("warp"), py::arg("frame_time") = 0.0,
        py::call_guard<py::gil_scoped_release>());
  m.def("format_bvh", &format_bvh, py::arg("bvh"));
  m.def("write_bvh", &write_bvh, py::arg("path"), py::arg("bvh"),
        py::call_guard<py::gil_scoped_release>());
}

}  // namespace motion_align::bindings
