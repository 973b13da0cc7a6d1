// Two different performers: features in the body's own frame or heights only, mirrored takes,
// and the canonical correlation of canonical time warping (CTW, Zhou & De la Torre 2009).
#pragma once

#include <Eigen/Core>
#include <string>

#include "motion_align/matrix.hpp"
#include "motion_align/motion.hpp"
#include "motion_align/skeleton.hpp"
#include "motion_align/warp.hpp"

namespace motion_align {

/// The coordinates the features of align() read (AlignOptions::frame). Motions are compared up
/// to a shift on the floor and a turn about the vertical (the paper's R x SO(2)) in every frame
/// but World.
enum class FeatureFrame {
  /// "auto": Body when the body (the hips and a left and right thigh, upper arm or shoulder) is
  /// found on both motions, else Floor; World for the keyframe method (heights only, already
  /// blind to place and facing). docs/methods.md "Frames" has the measurements behind it.
  Auto,
  World,  ///< "world": the positions as recorded (Z up).
  /// "floor": the target turned about the vertical and shifted on the floor onto the reference,
  /// one turn for the whole take, fitted with the warp: a 2-D Procrustes fit of the horizontal
  /// positions of the frames the warp pairs and a DP in turn (AlignResult::turn).
  Floor,
  Body,    ///< "body": horizontal positions relative to the hips, turned so that the body faces
           ///< +Y at every frame; heights as recorded; divided by the body's mean height (blind
           ///< to turns on the way, a walk with a corner).
  Height,  ///< "height": heights only (x = y = 0), divided by the body's mean height: blind to
           ///< place, facing, turns and mirror images.
};

/// Whether the target is compared with the reference as recorded or as its mirror image
/// (AlignOptions::mirror).
enum class Mirror {
  Off,   ///< "off": as recorded.
  On,    ///< "on": the target's mirror image (mirrored_motion).
  Auto,  ///< "auto": both; the lower energy wins (AlignResult::mirrored says which).
};

const char* feature_frame_name(FeatureFrame frame);
FeatureFrame parse_feature_frame(const std::string& name);  ///< std::invalid_argument if unknown.
const char* mirror_name(Mirror mirror);
Mirror parse_mirror(const std::string& name);  ///< std::invalid_argument if unknown.

/// The name of the joint on the other side: the side token swapped, case kept ("lShldr" <->
/// "rShldr", "LeftArm" <-> "RightArm", "leftEye" <-> "rightEye", "hand.L" <-> "hand.R",
/// "L_knee" <-> "R_knee", "foot_l" <-> "foot_r"); the name itself when it has no side token.
std::string mirrored_name(const std::string& name);

/// Heading of the body at each frame (F): the angle about +Z (radians, unwrapped) by which the
/// body is turned from facing +Y, from the horizontal left-minus-right vector of the hips'
/// and the shoulders' joints (found by map_joints with `overrides`). std::invalid_argument when
/// neither pair is found or the vector vanishes.
Eigen::VectorXd body_heading(const Motion& motion, const JointMapOverrides& overrides = {});

/// Whether body_heading() and the body frame can read `motion`: map_joints (with `overrides`)
/// finds the hips and a left and right thigh, upper arm or shoulder.
bool has_body(const Motion& motion, const JointMapOverrides& overrides = {});

/// The horizontal position of the body's hips at each frame (F x 2; see body_heading).
Eigen::MatrixX2d body_hips(const Motion& motion, const JointMapOverrides& overrides = {});

/// body_heading (F) and body_hips (F x 2) of one motion, from one map_joints.
struct BodyTrack {
  Eigen::VectorXd heading;
  Eigen::MatrixX2d hips;
};
BodyTrack body_track(const Motion& motion, const JointMapOverrides& overrides = {});

/// `motion` in the coordinates features read in `frame` (see FeatureFrame); joint names,
/// parents and fps kept. World and Floor return it as is (the floor's turn is fitted per pair by
/// align()); Auto, resolved per pair, is refused (std::invalid_argument).
/// `track`, when given for the body frame, is body_track(motion, overrides), already known.
Motion motion_in_frame(const Motion& motion, FeatureFrame frame,
                       const JointMapOverrides& overrides = {}, const BodyTrack* track = nullptr);

/// The mirror image of `motion`: each joint takes its other side's name (mirrored_name, when
/// that joint exists) and its position is reflected across the body's sagittal plane at each
/// frame (the vertical plane through the hips normal to the left-right vector). Needs joint
/// names and body_heading's joints (std::invalid_argument otherwise).
Motion mirrored_motion(const Motion& motion, const JointMapOverrides& overrides = {});

/// Canonical time warping's alternation (method "ctw"). Defaults measured on the salsa
/// protocol (docs/methods.md, "Two performers").
struct CtwOptions {
  /// Canonical directions kept, a positive multiple of 3: the projected sequences are taken as
  /// dimensions / 3 trajectories in R^3 for the elastic DP.
  int dimensions = 9;
  /// Ridge added to each covariance, as a fraction of its mean eigenvalue, >= 0.
  double regularization = 0.1;
  /// Most CCA + DP rounds after the srvt_r3 start, >= 0 (0: srvt_r3 itself); they stop earlier
  /// when the energy stops falling.
  int iterations = 5;
  /// Last, the elastic DP of the SRVT of the joints themselves (srvt_r3) inside +-`refine_band`
  /// target frames of the CTW path, >= 0 (0: no refinement). The projections find the path
  /// through what differs; the refinement puts it back on the joints' own timing where it can
  /// (measured: salsa mean 1.54 -> 1.47 %, and the single-performer protocol no worse than
  /// srvt_r3 alone; docs/measurements.md).
  int refine_band = 4;
};

/// A canonical correlation between two feature sequences time-aligned by a warp.
struct CanonicalProjection {
  RowMatrix reference_weights;        ///< d1 x k: reference features -> canonical variates.
  RowMatrix target_weights;           ///< d2 x k: target features -> canonical variates.
  Eigen::RowVectorXd reference_mean;  ///< 1 x d1, subtracted before projecting.
  Eigen::RowVectorXd target_mean;     ///< 1 x d2 (over the warped target frames).
  Eigen::VectorXd correlations;       ///< k canonical correlations, decreasing, in [0, 1].
};

/// The regularised CCA of `reference` (N x d1) and `target` (M x d2), the target sampled at the
/// warp's fractional frames (the warp: N reference frames -> M target frames). `dimensions` in
/// [1, min(d1, d2)]; `regularization` >= 0 as in CtwOptions.
CanonicalProjection canonical_correlation(const RowMatrix& reference, const RowMatrix& target,
                                          const Warp& warp, int dimensions, double regularization);

}  // namespace motion_align
