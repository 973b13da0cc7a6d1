// motion.hpp: Motion and the numpy conversions every binding uses.
#include <pybind11/stl.h>

#include <algorithm>
#include <stdexcept>
#include <string>

#include "convert.hpp"

namespace motion_align::bindings {
namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

DoubleArray as_array(const py::object& obj) {
  try {
    return DoubleArray::ensure(obj);
  } catch (const py::error_already_set&) {
    return DoubleArray();
  }
}

}  // namespace

Positions to_positions(const py::object& obj, const char* what) {
  const DoubleArray a = as_array(obj);
  if (!a) throw std::invalid_argument(std::string(what) + ": positions must be a float array");
  if (a.ndim() != 3 || a.shape(2) != 3) {
    throw std::invalid_argument(std::string(what) + ": positions must have shape (K, N, 3), got " +
                                shape_of(a));
  }
  Positions p(a.shape(0), 3 * a.shape(1));
  if (p.size() > 0) std::copy(a.data(), a.data() + p.size(), p.data());
  return p;
}

py::array_t<double> from_positions(const Positions& p) {
  py::array_t<double> out({static_cast<py::ssize_t>(p.rows()),
                           static_cast<py::ssize_t>(p.cols() / 3), static_cast<py::ssize_t>(3)});
  if (p.size() > 0) std::copy(p.data(), p.data() + p.size(), out.mutable_data());
  return out;
}

Eigen::VectorXd to_vector(const py::object& obj, const char* what) {
  const DoubleArray a = as_array(obj);
  if (!a || a.ndim() != 1) {
    throw std::invalid_argument(std::string(what) + " must be a 1-D float array");
  }
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
}

py::array_t<double> to_numpy(const Eigen::VectorXd& v) {
  py::array_t<double> out(v.size());
  std::copy(v.data(), v.data() + v.size(), out.mutable_data());
  return out;
}

RowMatrix to_matrix(const py::object& obj, const char* what) {
  const DoubleArray a = as_array(obj);
  if (!a || a.ndim() != 2) throw std::invalid_argument(std::string(what) + " must be a 2-D array");
  return Eigen::Map<const RowMatrix>(a.data(), a.shape(0), a.shape(1));
}

void bind_motion(py::module_& m) {
  py::class_<Motion>(m, "Motion",
                     "Joint positions over frames (K x N x 3, Z up), names, fps, "
                     "parents; motion.hpp")
      .def(py::init([](const py::object& positions, const std::vector<std::string>& joint_names,
                       double fps, const std::vector<int>& parents) {
             Motion mo;
             mo.positions = to_positions(positions, "motion");
             mo.joint_names = joint_names;
             mo.fps = fps;
             mo.parents = parents;
             return mo;
           }),
           py::arg("positions"), py::arg("joint_names") = std::vector<std::string>{},
           py::arg("fps") = 30.0, py::arg("parents") = std::vector<int>{})
      .def_property_readonly("positions",
                             [](const Motion& mo) { return from_positions(mo.positions); })
      .def_readonly("joint_names", &Motion::joint_names)
      .def_readonly("fps", &Motion::fps)
      .def_readonly("parents", &Motion::parents)
      .def_property_readonly("frames", &Motion::frames)
      .def_property_readonly("joints", &Motion::joints);
  m.def("validate_motion", &validate_motion, py::arg("motion"), py::arg("what") = "motion",
        py::arg("min_frames") = 3);
  m.def("select_joints", &select_joints, py::arg("motion"), py::arg("indices"));
}

}  // namespace motion_align::bindings
