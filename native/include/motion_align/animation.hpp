// Keyframed curves and forward kinematics: the poses of an animated skeleton at given frames,
// computed from its keys and its rest pose (what a DCC application evaluates frame by frame).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "motion_align/matrix.hpp"
#include "motion_align/motion.hpp"

namespace motion_align {

/// How a key's value goes over to the next key's.
/// The values are Blender's codes (BEZT_IPO_CONST, _LIN, _BEZ); its easing modes are not here.
enum class Interpolation {
  Constant = 0,  ///< the key's value until the next key.
  Linear = 1,    ///< a straight line to the next key.
  Bezier = 2,    ///< the cubic through the key, its right handle, the next key's left handle, it.
};

/// What a curve does before its first key and after its last.
/// The values are Blender's codes (FCURVE_EXTRAPOLATE_CONSTANT, _LINEAR).
enum class Extrapolation {
  Constant = 0,  ///< the first / last key's value.
  Linear,        ///< the line through the end key, with the slope of its handle (Bezier) or of the
                 ///< segment to its neighbour (Linear); Constant end keys stay constant.
};

/// Keyframed curves, many at once: curve c owns keys offsets[c] .. offsets[c + 1] - 1 of the
/// arrays below. Frames and values in the unit of the caller (frames; radians, metres ...).
struct KeyframedCurves {
  RowMatrix co;            ///< n x 2: (frame, value) of each key; frames non-decreasing per curve.
  RowMatrix handle_left;   ///< n x 2: (frame, value) of each key's left Bezier handle.
  RowMatrix handle_right;  ///< n x 2: (frame, value) of each key's right Bezier handle.
  std::vector<Interpolation> interpolation;  ///< n: of the segment from each key to the next.
  std::vector<int> offsets;                  ///< C + 1: first key of each curve, then n.
  std::vector<Extrapolation> extrapolation;  ///< C.

  int curves() const { return static_cast<int>(offsets.size()) - 1; }
};

/// The curves' values at `frames` (F): F x C. Evaluated as Blender evaluates F-curves: a frame
/// within 0.01 of a key takes the key's value; a Bezier segment's handles are first shortened so
/// that the segment is a function of the frame (their frame extents scaled to fit between the
/// keys), then the cubic's parameter is solved for the frame. A curve without keys is 0.
/// Throws std::invalid_argument naming the problem for inconsistent sizes or offsets, frames
/// decreasing within a curve, or non-finite keys, handles or frames.
RowMatrix evaluate_curves(const KeyframedCurves& curves, const Eigen::VectorXd& frames);

/// How a bone's rotation channels are read (Blender's rotation modes).
enum class RotationMode {
  Quaternion,  ///< (w, x, y, z), normalised before use.
  AxisAngle,   ///< (angle, x, y, z): radians about the normalised axis (identity for a 0 axis).
  EulerXYZ,    ///< (x, y, z, unused) radians, applied X first, then Y, then Z: R = Rz Ry Rx.
  EulerXZY,    ///< R = Ry Rz Rx.
  EulerYXZ,    ///< R = Rz Rx Ry.
  EulerYZX,    ///< R = Rx Rz Ry.
  EulerZXY,    ///< R = Ry Rx Rz.
  EulerZYX,    ///< R = Rx Ry Rz.
};

/// The mode named "QUATERNION", "AXIS_ANGLE", "XYZ", "XZY", "YXZ", "YZX", "ZXY" or "ZYX";
/// std::invalid_argument naming the valid names otherwise.
RotationMode parse_rotation_mode(const std::string& name);

/// The rotation of the 4 rotation channel values in `mode` (see RotationMode).
Eigen::Matrix3d rotation_matrix(RotationMode mode, const Eigen::Vector4d& values);

/// A skeleton at rest: B bones, each a frame in armature space whose origin is the bone's head
/// and whose Y axis runs along the bone to its tail.
struct RestSkeleton {
  std::vector<Eigen::Matrix4d> rest;         ///< B: each bone's rest matrix in armature space.
  std::vector<double> lengths;               ///< B: head-to-tail lengths at rest (>= 0).
  std::vector<int> parents;                  ///< B: parent bone index, -1 for a root; no cycle.
  std::vector<RotationMode> rotation_modes;  ///< B.
  Eigen::Matrix4d object = Eigen::Matrix4d::Identity();  ///< armature space -> world.
};

/// Each bone's local transform (relative to its rest frame) at F frames.
struct PoseChannels {
  RowMatrix location;  ///< F x 3B: bone b's translation in columns 3b .. 3b + 2.
  RowMatrix rotation;  ///< F x 4B: bone b's 4 rotation values (see RotationMode), 4b .. 4b + 3.
  RowMatrix scale;     ///< F x 3B: bone b's scale.
};

/// World positions of every bone's head, then the tails of `tail_bones`, at each frame:
/// F x 3(B + T), as Motion::positions. Forward kinematics with full inheritance of the parent's
/// transform (a bone's pose matrix = its parent's pose matrix x the bone's rest offset from its
/// parent x translation x rotation x scale of its channels); the tail is the pose matrix applied
/// to (0, length, 0). Throws std::invalid_argument naming the problem for inconsistent sizes,
/// parent indices out of range or cyclic, negative lengths, tail bones out of range, or
/// non-finite values.
Positions pose_positions(const RestSkeleton& skeleton, const PoseChannels& channels,
                         const std::vector<int>& tail_bones);

/// A point a bone carries: the head of a child, a tail, a marker. pose_from_positions turns the
/// bone so that its points land on their target tracks.
struct PoseGuide {
  int bone = -1;                  ///< the bone whose rotation moves the point (0 .. B - 1)
  Eigen::Vector3d rest{0, 0, 0};  ///< the point at rest, in armature space
  int track = -1;                 ///< its target: columns 3 track .. 3 track + 2 of `targets`
};

/// The inverse of pose_positions: channels that pose `skeleton` so that its guide points follow
/// `targets` (F x 3T world positions, skeleton.object applied as pose_positions applies it).
/// Bones are posed parents first. A bone with a head track (head_tracks[b] >= 0; a root, or
/// any bone whose head should move) is translated so that its head lands on that track. Its
/// rotation, about the posed head, is the least-squares rotation (Kabsch) carrying its guides'
/// rest offsets onto their targets' offsets; with one guide, or guides on one line, the smallest
/// rotation pointing them there (the bone keeps the twist its parent gives it); without guides,
/// none (it follows its parent). Written in each bone's rotation mode: quaternions continuous in
/// sign, Euler angles the solution nearest the previous frame's. Scale 1. Exact (to rounding)
/// when the targets are positions the skeleton can reach, such as its own pose_positions.
/// Throws std::invalid_argument naming the problem for inconsistent sizes, bones or tracks out of
/// range, cyclic parents, or non-finite targets.
PoseChannels pose_from_positions(const RestSkeleton& skeleton, const std::vector<PoseGuide>& guides,
                                 const std::vector<int>& head_tracks, const Positions& targets);

/// Channels that pose `skeleton` so that each bone's pose matrix in armature space has the
/// rotation q_b R_b, with q_b the bone's rotation in the armature's space relative to its rest
/// pose (`rotations`: F x 4B unit quaternions (w, x, y, z), as transfer() gives them for a rig's
/// joints) and R_b its rest rotation; a bone with a head track (head_tracks[b] >= 0) is also
/// translated so that its head lands on that track (`targets`: F x 3T in armature space).
/// Written in each bone's rotation mode as pose_from_positions writes them; scale 1. Throws
/// std::invalid_argument naming the problem for inconsistent sizes, tracks out of range or
/// non-finite values.
PoseChannels pose_from_rotations(const RestSkeleton& skeleton, const RowMatrix& rotations,
                                 const std::vector<int>& head_tracks, const Positions& targets);

}  // namespace motion_align
