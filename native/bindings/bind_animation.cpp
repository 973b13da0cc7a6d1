// animation.hpp: keyframed curves evaluated at frames, and the positions of a posed skeleton.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "convert.hpp"
#include "motion_align/animation.hpp"

namespace motion_align::bindings {
namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using IntArray = py::array_t<int, py::array::c_style | py::array::forcecast>;

std::vector<int> to_ints(const py::object& obj, const char* what) {
  IntArray a;
  try {
    a = IntArray::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 1)
    throw std::invalid_argument(std::string(what) + " must be a 1-D int array");
  return std::vector<int>(a.data(), a.data() + a.shape(0));
}

/// A (B, r, c) float array -> B matrices r x c.
std::vector<Eigen::Matrix4d> to_matrices4(const py::object& obj, const char* what) {
  DoubleArray a;
  try {
    a = DoubleArray::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 3 || a.shape(1) != 4 || a.shape(2) != 4)
    throw std::invalid_argument(std::string(what) + " must be a (B, 4, 4) float array");
  std::vector<Eigen::Matrix4d> out(a.shape(0));
  for (py::ssize_t b = 0; b < a.shape(0); ++b)
    out[b] = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(a.data(b, 0, 0));
  return out;
}

template <typename Enum>
std::vector<Enum> to_codes(const py::object& obj, const char* what, int max_code,
                           const char* valid) {
  std::vector<Enum> out;
  for (int code : to_ints(obj, what)) {
    if (code < 0 || code > max_code)
      throw std::invalid_argument(std::string(what) + ": code " + std::to_string(code) +
                                  " is not supported (" + valid + ")");
    out.push_back(static_cast<Enum>(code));
  }
  return out;
}

RestSkeleton to_skeleton(const py::object& rest, const py::object& lengths,
                         const py::object& parents, const std::vector<std::string>& rotation_modes,
                         const py::object& object) {
  RestSkeleton skeleton;
  skeleton.rest = to_matrices4(rest, "rest");
  const Eigen::VectorXd len = to_vector(lengths, "lengths");
  skeleton.lengths.assign(len.data(), len.data() + len.size());
  skeleton.parents = to_ints(parents, "parents");
  for (const auto& name : rotation_modes)
    skeleton.rotation_modes.push_back(parse_rotation_mode(name));
  const RowMatrix obj = to_matrix(object, "object");
  if (obj.rows() != 4 || obj.cols() != 4)
    throw std::invalid_argument("object must be a 4 x 4 matrix");
  skeleton.object = obj;
  return skeleton;
}

}  // namespace

void bind_animation(py::module_& m) {
  m.def(
      "evaluate_curves",
      [](const py::object& co, const py::object& handle_left, const py::object& handle_right,
         const py::object& interpolation, const py::object& offsets,
         const py::object& extrapolation, const py::object& frames) {
        KeyframedCurves curves;
        curves.co = to_matrix(co, "co");
        curves.handle_left = to_matrix(handle_left, "handle_left");
        curves.handle_right = to_matrix(handle_right, "handle_right");
        curves.interpolation = to_codes<Interpolation>(interpolation, "interpolation", 2,
                                                       "0 constant, 1 linear, 2 Bezier");
        curves.offsets = to_ints(offsets, "offsets");
        curves.extrapolation =
            to_codes<Extrapolation>(extrapolation, "extrapolation", 1, "0 constant, 1 linear");
        const Eigen::VectorXd at = to_vector(frames, "frames");
        py::gil_scoped_release release;
        return evaluate_curves(curves, at);
      },
      py::arg("co"), py::arg("handle_left"), py::arg("handle_right"), py::arg("interpolation"),
      py::arg("offsets"), py::arg("extrapolation"), py::arg("frames"),
      "Values (F, C) of C keyframed curves at F frames, evaluated as Blender evaluates F-curves. "
      "Keys of all curves are concatenated: co, handles (n, 2); interpolation (n,) codes; "
      "offsets (C + 1,) the first key of each curve, then n; extrapolation (C,) codes.");
  m.def(
      "pose_positions",
      [](const py::object& rest, const py::object& lengths, const py::object& parents,
         const std::vector<std::string>& rotation_modes, const py::object& object,
         const py::object& location, const py::object& rotation, const py::object& scale,
         const py::object& tail_bones) {
        const RestSkeleton skeleton = to_skeleton(rest, lengths, parents, rotation_modes, object);
        PoseChannels channels;
        channels.location = to_matrix(location, "location");
        channels.rotation = to_matrix(rotation, "rotation");
        channels.scale = to_matrix(scale, "scale");
        const std::vector<int> tails = to_ints(tail_bones, "tail_bones");
        Positions p;
        {
          py::gil_scoped_release release;
          p = pose_positions(skeleton, channels, tails);
        }
        return from_positions(p);
      },
      py::arg("rest"), py::arg("lengths"), py::arg("parents"), py::arg("rotation_modes"),
      py::arg("object"), py::arg("location"), py::arg("rotation"), py::arg("scale"),
      py::arg("tail_bones"),
      "World positions (F, B + T, 3) of every bone's head, then the tails of tail_bones, by "
      "forward kinematics: rest (B, 4, 4) armature-space rest matrices, lengths (B,), parents "
      "(B,), rotation_modes (B names), object (4, 4); channels location (F, 3B), rotation "
      "(F, 4B), scale (F, 3B).");
  m.def(
      "pose_from_positions",
      [](const py::object& rest, const py::object& lengths, const py::object& parents,
         const std::vector<std::string>& rotation_modes, const py::object& object,
         const py::object& guide_bones, const py::object& guide_rest,
         const py::object& guide_tracks, const py::object& head_tracks, const py::object& targets) {
        const RestSkeleton skeleton = to_skeleton(rest, lengths, parents, rotation_modes, object);
        const std::vector<int> bones = to_ints(guide_bones, "guide_bones");
        const std::vector<int> tracks = to_ints(guide_tracks, "guide_tracks");
        const RowMatrix points = to_matrix(guide_rest, "guide_rest");
        if (points.cols() != 3 || static_cast<std::size_t>(points.rows()) != bones.size() ||
            tracks.size() != bones.size())
          throw std::invalid_argument(
              "guide_bones (G,), guide_rest (G, 3) and guide_tracks (G,) must agree");
        std::vector<PoseGuide> guides(bones.size());
        for (std::size_t g = 0; g < bones.size(); ++g) {
          guides[g].bone = bones[g];
          guides[g].rest = points.row(static_cast<Eigen::Index>(g)).transpose();
          guides[g].track = tracks[g];
        }
        const std::vector<int> heads = to_ints(head_tracks, "head_tracks");
        const Positions p = to_positions(targets, "targets");
        PoseChannels c;
        {
          py::gil_scoped_release release;
          c = pose_from_positions(skeleton, guides, heads, p);
        }
        return py::make_tuple(c.location, c.rotation, c.scale);
      },
      py::arg("rest"), py::arg("lengths"), py::arg("parents"), py::arg("rotation_modes"),
      py::arg("object"), py::arg("guide_bones"), py::arg("guide_rest"), py::arg("guide_tracks"),
      py::arg("head_tracks"), py::arg("targets"),
      "Channels (location (F, 3B), rotation (F, 4B), scale (F, 3B)) posing the skeleton so that "
      "each guide point (its bone, its rest point (G, 3) in armature space, its target track) "
      "follows targets (F, T, 3) world positions; head_tracks (B,): the track each bone's head "
      "is moved onto, -1 none.");
  m.def(
      "pose_from_rotations",
      [](const py::object& rest, const py::object& lengths, const py::object& parents,
         const std::vector<std::string>& rotation_modes, const py::object& rotations,
         const py::object& head_tracks, const py::object& targets) {
        const RestSkeleton skeleton =
            to_skeleton(rest, lengths, parents, rotation_modes,
                        py::cast(Eigen::Matrix4d(Eigen::Matrix4d::Identity())));
        const RowMatrix q = to_matrix(rotations, "rotations");
        const std::vector<int> heads = to_ints(head_tracks, "head_tracks");
        const Positions p = to_positions(targets, "targets");
        PoseChannels c;
        {
          py::gil_scoped_release release;
          c = pose_from_rotations(skeleton, q, heads, p);
        }
        return py::make_tuple(c.location, c.rotation, c.scale);
      },
      py::arg("rest"), py::arg("lengths"), py::arg("parents"), py::arg("rotation_modes"),
      py::arg("rotations"), py::arg("head_tracks"), py::arg("targets"),
      "Channels (location (F, 3B), rotation (F, 4B), scale (F, 3B)) giving each bone the "
      "rotation rotations (F, 4B: armature-space rotations relative to rest, w x y z) and, for "
      "head_tracks (B,) >= 0, its head on targets (F, T, 3) in armature space.");
}

}  // namespace motion_align::bindings
