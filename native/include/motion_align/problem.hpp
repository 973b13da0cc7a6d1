// The alignment pipeline in two stages: prepare() a pair of motions once, solve() it under
// constraints as many times as needed (sync points that move, a window, free ends). align() is
// solve(prepare(...)). Ceres's Problem / Solve is the model: the problem holds everything that
// does not depend on the constraints.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "motion_align/align.hpp"

namespace motion_align {

/// A pair of motions prepared for solve(): the correspondence of their joints, the frame, the
/// mirror image and the features, once. Copies share the cached cross products.
struct Problem {
  /// The options prepare() was given; solve() reads the constraints' defaults and the DP,
  /// anchoring and coarse-to-fine settings from them.
  AlignOptions options;
  int reference_frames = 0;  ///< N
  int target_frames = 0;     ///< M
  double reference_fps = 30.0;
  double target_fps = 30.0;
  Match match = Match::Names;                ///< options.match resolved
  FeatureFrame frame = FeatureFrame::World;  ///< options.frame resolved (Auto: Body or Floor)
  bool mirrored = false;                     ///< options.mirror resolved
  /// The joints the features read: labels (canonical names with Canonical, reference names
  /// otherwise), and each side's joint names (or "#j"), in the order of the feature columns.
  std::vector<std::string> joints_used, reference_joints, target_joints;
  JointMap reference_map, target_map;  ///< Canonical: map_joints() of each motion (overrides in)
  Normalization normalization;         ///< Canonical with World or Floor: target -> reference
  Turn turn;  ///< Floor: the fitted turn and shift (Body: solve() fills it from the warp)
  /// The features of the elastic methods (srvt_r3, srvt_s2, moving_frames; ctw: the canonical
  /// projections of its last round): (N-1) x d and (M-1) x d, constant on frame intervals, three
  /// columns per joint. Empty for gram and keyframes.
  RowMatrix q1, q2;
  /// ctw: the joints' own srvt_r3 features, for the refinement in a band (CtwOptions).
  RowMatrix joint_q1, joint_q2;
  /// gram: the active joints of both motions (frame costs are made where the DP reads them).
  Motion gram_reference, gram_target;
  /// The keyframe method's correspondences (keyframes, or the candidates of `anchored`), and
  /// the joints they were read from.
  std::vector<KeyframePair> keyframes;
  std::vector<std::string> keyframe_joints;
  /// The elevations the keyframe method compares (its joints' heights, N x k and M x k): the
  /// warp through the keyframes is kept only where it matches them better than the linear one.
  Eigen::MatrixXd keyframe_reference, keyframe_target;
  /// With stiffness: the normalised energy (E / S) an unconstrained alignment without it leaves
  /// on 1/16 of the grid (at least 62,500 cells, at most options.estimate_cells); the slope penalty
  /// is stiffness x mismatch^2.
  double mismatch = 0.0;
  int ctw_rounds = 0;
  Eigen::VectorXd ctw_correlations;
  /// Body: each motion's heading (radians) and hips (horizontal) per frame, for AlignResult::turn.
  Eigen::VectorXd reference_heading, target_heading;
  Eigen::MatrixX2d reference_hips, target_hips;
  std::int64_t cells = 0;  ///< DP cells prepare() computed (its estimates, ctw's rounds)
  /// The stacked cross products q1 q2^T (elastic) or the frame costs (gram) over the full grid,
  /// kept when the grid has at most options.coarse_to_fine_cells cells.
  std::shared_ptr<const RowMatrix> cross;
};

/// The constraints of one solve: each one given replaces the problem's options' own.
struct Constraints {
  /// Anchors (reference frame, target frame): DpOptions::anchors (options.dp.anchors).
  std::optional<std::vector<std::pair<double, double>>> anchors;
  /// Their tolerances in target frames (DpOptions::anchor_tolerances); unset or empty with
  /// anchors given: 0 each (pinned).
  std::optional<std::vector<double>> anchor_tolerances;
  /// The DP window (options.dp.window); an empty Window is the full grid.
  std::optional<Window> window;
  std::optional<Ends> ends;            ///< options.ends
  std::optional<Ends> reference_ends;  ///< options.reference_ends
};

/// Prepares `target` for alignment to `reference` with `options`: validates both (as align()),
/// resolves how the joints correspond (map_joints, the canonical normalisation), the frame
/// (Auto: Body where both bodies are found, else Floor, whose turn it fits), the mirror image,
/// the features and the keyframes, and the stiffness' mismatch. std::invalid_argument names any
/// problem.
Problem prepare(const Motion& reference, const Motion& target, const AlignOptions& options = {});

/// Solves a prepared problem under `constraints` (unset ones: the problem's options): the window,
/// the anchors (explicit, or checked keyframe anchors with options.anchored), the ends, the
/// coarse-to-fine strategy and the stiffness. Equal to align() with the same options and
/// constraints. std::invalid_argument for constraints that do not fit the problem.
AlignResult solve(const Problem& problem, const Constraints& constraints = {});

}  // namespace motion_align
