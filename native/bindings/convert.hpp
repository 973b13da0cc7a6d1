// numpy <-> Eigen for the bindings: positions (K, N, 3) <-> K x 3N, vectors, matrices.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>

#include "motion_align/matrix.hpp"
#include "motion_align/motion.hpp"

namespace motion_align::bindings {

namespace py = pybind11;

/// (K, N, 3) float array -> K x 3N positions; std::invalid_argument for anything else.
Positions to_positions(const py::object& obj, const char* what);
/// K x 3N positions -> a new (K, N, 3) array.
py::array_t<double> from_positions(const Positions& p);
/// A 1-D float array -> a vector; std::invalid_argument otherwise.
Eigen::VectorXd to_vector(const py::object& obj, const char* what);
/// A vector -> a new 1-D array.
py::array_t<double> to_numpy(const Eigen::VectorXd& v);
/// A 2-D float array -> a matrix; std::invalid_argument otherwise.
RowMatrix to_matrix(const py::object& obj, const char* what);

void bind_motion(py::module_& m);
void bind_warp(py::module_& m);
void bind_dp(py::module_& m);
void bind_features(py::module_& m);
void bind_skeleton(py::module_& m);
void bind_align(py::module_& m);
void bind_bvh(py::module_& m);
void bind_animation(py::module_& m);
void bind_time_curve(py::module_& m);
void bind_transfer(py::module_& m);

}  // namespace motion_align::bindings
