// BVH (Biovision hierarchy) reading, forward kinematics and writing.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "motion_align/matrix.hpp"
#include "motion_align/motion.hpp"
#include "motion_align/warp.hpp"

namespace motion_align {

/// A BVH channel.
enum class Channel { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

/// One joint of a BVH hierarchy; End Sites are joints with no channels named "<parent>_end".
struct BvhJoint {
  std::string name;
  int parent = -1;                  ///< index of the parent joint, -1 for a root.
  Eigen::Vector3d offset{0, 0, 0};  ///< offset from the parent, file units, file axes.
  std::vector<Channel> channels;    ///< in file order.
  int first_channel = 0;            ///< column of the first channel in BvhData::channels.
  bool end_site = false;
};

/// A parsed BVH file: hierarchy and per-frame channel values (rotations in degrees).
struct BvhData {
  std::vector<BvhJoint> joints;  ///< parents precede children.
  double frame_time = 1.0 / 30;  ///< seconds per frame (> 0).
  /// F x C channel values, row f = frame f, columns in hierarchy order.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> channels;
  int frames() const { return static_cast<int>(channels.rows()); }
};

/// Parses BVH text: any channel order, any number of roots, End Sites, CRLF or LF, tabs. Every
/// frame line is read, also past the declared `Frames:` (as Blender's importer does); fewer frame
/// lines than declared is an error (a truncated file).
/// Throws std::invalid_argument "<source>:<line>: <problem>" for malformed input.
BvhData parse_bvh(const std::string& text, const std::string& source = "<string>");
/// Reads and parses a file; throws std::invalid_argument if it cannot be read.
BvhData read_bvh(const std::string& path);

/// Forward kinematics: world positions of every joint (End Sites included) at every frame.
/// Each joint's local transform is a translation followed by its rotation channels composed in
/// file order (intrinsic, as in every BVH reader). The translation is the joint's position
/// channels where it has any (they *replace* the OFFSET, an axis without a channel being 0: the
/// root's place in the world; every joint's in MotionBuilder exports), else its OFFSET; Blender's
/// importer (pose location = channel values - rest head) and MotionBuilder read them so. BVH axes
/// are Y up; the result is Z up: (x, y, z)_bvh -> (x, -z, y). fps = 1 / frame_time.
Motion bvh_to_motion(const BvhData& bvh);

/// Each joint's local transform at every frame in the library's axes (Z up), as used by
/// bvh_to_motion: rotations F x J x 4 quaternions (w, x, y, z), continuous in sign over time, and
/// translations F x J x 3 (position channels, or the offset; as bvh_to_motion). With C the axis
/// change (x, y, z) -> (x, -z, y), the local rotation is C R C^T and the translation C t.
struct BvhLocalTransforms {
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rotations;     ///< F x 4J
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> translations;  ///< F x 3J
};
BvhLocalTransforms bvh_local_transforms(const BvhData& bvh);

/// The BVH played on another timeline: frame k of the result is `bvh` at fractional frame
/// warp(k); position channels interpolate linearly, each joint's rotation by quaternion slerp
/// and is written back as Euler angles in its own channel order (the solution nearest to the
/// source angles, so curves stay continuous). Requires warp.target_frames() == bvh.frames().
/// frame_time <= 0 keeps the source's.
BvhData retime_bvh(const BvhData& bvh, const Warp& warp, double frame_time = 0.0);

/// Frames first..last (inclusive) of `bvh`: the same hierarchy over fewer frames (a partial
/// match's target). std::invalid_argument unless 0 <= first <= last < frames.
BvhData crop_bvh(const BvhData& bvh, int first, int last);

/// A BVH of `layout`'s hierarchy (joint names, offsets, channel layout) posed by world rotations:
/// `rotations` F x 4J (J = layout.joints.size(), End Sites included; unit quaternions (w, x, y,
/// z) in the library's Z-up axes), each joint's rotation in the world relative to the rest pose
/// (as transfer() gives a rig's joints), and `root_positions` F x 3 (Z up) where each root joint
/// goes. A joint's rotation channels get the Euler angles of its local rotation (its parent's
/// world rotation's inverse times its own, in the file's axes) in its channel order, nearest the
/// previous frame's; a root's position channels its position; other position channels their
/// offset. frame_time > 0. std::invalid_argument for inconsistent sizes or non-finite values.
BvhData bvh_from_rotations(const BvhData& layout, const Eigen::Ref<const RowMatrix>& rotations,
                           const Eigen::Ref<const RowMatrix>& root_positions, double frame_time);

/// BVH text of `bvh` (6 significant decimals, LF line ends).
std::string format_bvh(const BvhData& bvh);
/// Writes format_bvh(bvh) to `path`; throws std::invalid_argument if it cannot be written.
void write_bvh(const std::string& path, const BvhData& bvh);

}  // namespace motion_align
