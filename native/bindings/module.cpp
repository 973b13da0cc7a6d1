// motion_align._native: the pybind11 module, one bind_* per public header (numpy <-> Eigen,
// shape checks, the GIL released around the work).
#include "convert.hpp"

PYBIND11_MODULE(_native, m) {
  m.doc() = "Compiled core of motion_align (C++17, Eigen). Use the motion_align package API.";
  using namespace motion_align::bindings;
  bind_motion(m);
  bind_warp(m);
  bind_dp(m);
  bind_features(m);
  bind_skeleton(m);
  bind_align(m);
  bind_bvh(m);
  bind_animation(m);
  bind_time_curve(m);
  bind_transfer(m);
}
