// Proportions and facing: bringing a motion of one rig onto another's size, place and heading.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "motion_align/motion.hpp"
#include "motion_align/skeleton.hpp"

namespace motion_align {

/// What normalization() brings the target onto the reference. Motions are compared up to
/// R x SO(2) (paper): a move and a turn about the vertical axis; scale makes rigs of other sizes
/// compare. Features of srvt_r3 and srvt_s2 change with the heading, gram's with the scale
/// (docs/measurements.md, "Across rigs", has the measurements behind these defaults).
struct NormalizeOptions {
  bool scale = true;  ///< scale the target to the reference's skeleton size.
  /// Give each of the target's bones the reference's length (median over frames), keeping its
  /// direction: the target's pose on the reference's proportions. Needs the same joints with the
  /// same parents on both sides (as canonical motions have); otherwise only `scale` applies.
  bool proportions = true;
  bool translation = true;  ///< move the target's root (frame 0) onto the reference's, in X, Y.
  bool heading = true;      ///< turn the target about Z to face as the reference does.
};

/// What moves the target: its bones rescaled (bone_scale), then the similarity
/// p -> pivot_to + scale * Rz(heading) * (p - pivot_from), with pivots on the ground (z = 0)
/// under the roots' frame-0 positions.
struct Normalization {
  /// Per target joint: its bone's length factor (reference / target), applied first from the
  /// roots down; empty when proportions were not changed.
  std::vector<double> bone_scale;
  double scale = 1.0;    ///< target size -> reference size (> 0), 1 after bone_scale.
  double heading = 0.0;  ///< radians, counter-clockwise about +Z.
  Eigen::Vector3d pivot_from = Eigen::Vector3d::Zero();  ///< target's pivot.
  Eigen::Vector3d pivot_to = Eigen::Vector3d::Zero();    ///< where it goes.
  /// Facing could be read on both motions (left / right thighs, upper arms or shoulders mapped);
  /// when false, no turn is applied.
  bool heading_known = false;
};

/// Size of a skeleton: with motion.parents, the sum over joints of the median distance to the
/// parent (bone lengths, independent of the pose); without, the median over frames of the RMS
/// distance of the joints to their centroid. Same joints on both sides compare.
double skeleton_size(const Motion& motion);

/// Facing direction (radians from +X, counter-clockwise about +Z) of the mapped skeleton: the
/// forward f with left = up x f, where left is the mean over frames of the horizontal
/// left-minus-right vectors of the mapped thighs, upper arms and shoulders. Empty when no pair is
/// mapped or they do not spread sideways.
std::optional<double> facing(const Motion& motion, const JointMap& map);

/// The similarity that brings `target` onto `reference` under `options` (each map from
/// map_joints of its motion; the root is the mapped hips, else joint 0).
Normalization normalization(const Motion& reference, const JointMap& reference_map,
                            const Motion& target, const JointMap& target_map,
                            const NormalizeOptions& options = {});

/// `motion` with its bones rescaled and moved by the similarity.
Motion apply_normalization(const Motion& motion, const Normalization& normalization);

}  // namespace motion_align
