// align(): the paper's alignment procedures, each a feature + a dynamic program, with keyframe
// anchors and combination over joints.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "motion_align/dp.hpp"
#include "motion_align/features.hpp"
#include "motion_align/keyframes.hpp"
#include "motion_align/motion.hpp"
#include "motion_align/normalize.hpp"
#include "motion_align/performers.hpp"
#include "motion_align/skeleton.hpp"
#include "motion_align/warp.hpp"

namespace motion_align {

/// The alignment procedures (paper section 3.1; docs/methods.md).
enum class Method {
  Keyframes,     ///< "keyframes": elevation events matched between the motions, no DP.
  SrvtR3,        ///< "srvt_r3": SRVT of every joint trajectory in R^3, elastic DP.
  Gram,          ///< "gram": Procrustes distance of Gram matrices, frame-cost DP.
  MovingFrames,  ///< "moving_frames": SRVT of the Frenet frames' angular velocity, elastic DP.
  SrvtS2,        ///< "srvt_s2": SRVT of each joint's direction on the sphere, elastic DP.
  /// "ctw": canonical time warping: from the srvt_r3 warp, alternately a regularised CCA of the
  /// time-aligned joint positions (canonical_correlation) and the elastic DP of the SRVT of the
  /// projected sequences, while the energy falls (AlignOptions::ctw). For different performers.
  Ctw,
};

/// How the joints of the two motions correspond.
enum class Match {
  /// "auto": Names when `joints` (or, without it, every reference joint) is found in both
  /// motions, or both are unnamed with as many joints (or unnamed without a hierarchy);
  /// Canonical otherwise.
  Auto,
  /// "names": by name (or by position for unnamed motions of as many joints).
  Names,
  /// "canonical": both skeletons mapped onto canonical_joints() by map_joints() (with the
  /// overrides), aligned on the canonical joints both have, after normalisation.
  Canonical,
};

/// How per-joint features or warps become one warp (paper section 3.2).
enum class Combine {
  Stacked,  ///< "stacked": one DP over all joints' features stacked (G summed over joints).
  Median,   ///< "median": one DP per joint, pointwise median of the warps.
  Mean,     ///< "mean": one DP per joint, pointwise mean weighted by each joint's feature norm.
};

/// When the coarse-to-fine DP runs.
enum class CoarseToFine {
  Auto,  ///< "auto": above coarse_to_fine_cells grid cells or max_memory_mb, without a window.
  On,    ///< "on": always (from 8 frames on each side).
  Off,   ///< "off": never (a full DP that would not fit is refused).
};

/// Which elevation events make keyframes.
enum class KeyframeEvents {
  /// "extrema": every prominent extremum of each keyframe joint's elevation, matched
  /// elastically between the motions joint by joint and kept where the joints agree
  /// (match_elevations), falling back to Three when nothing matches.
  Extrema,
  /// "three": the paper's three events per joint (highest, lowest after it, highest after
  /// that), median over joints, paired in order; on repeating motions this pairs the wrong
  /// cycles (docs/measurements.md).
  Three,
};

/// The names of the enums' values, as the Python API and the command line spell them, and back:
/// parse_* throws std::invalid_argument naming the valid values.
const char* method_name(Method method);
Method parse_method(const std::string& name);
const char* match_name(Match match);
Match parse_match(const std::string& name);
const char* combine_name(Combine combine);
Combine parse_combine(const std::string& name);
const char* coarse_to_fine_name(CoarseToFine mode);
CoarseToFine parse_coarse_to_fine(const std::string& name);
const char* keyframe_events_name(KeyframeEvents events);
KeyframeEvents parse_keyframe_events(const std::string& name);

/// The alignment procedures' names: "keyframes", "srvt_r3", "gram", "moving_frames", "srvt_s2",
/// "ctw".
std::vector<std::string> method_names();

/// What each method is and which options apply to it: the one table every surface reads (the
/// Python API, the command line, the Blender panel).
struct MethodTraits {
  Method method;
  const char* name;     ///< method_name()
  const char* label;    ///< a short label in an animator's words
  const char* summary;  ///< what it is good for, one sentence
  const char* paper;    ///< its name in the paper (docs)
  bool dp;              ///< runs a dynamic program (all but keyframes)
  bool elastic;         ///< elastic features (SRVT-type); gram's DP is a frame cost instead
  bool per_joint;       ///< combine "median" / "mean" apply (one DP per joint)
  bool turn_matters;    ///< its features change with a turn about the vertical (frame "floor"
                        ///< fits one; gram and moving frames are blind to it, keyframes read
                        ///< heights)
  double stiffness;     ///< the default of AlignOptions::stiffness (-1 there)
};
/// Every method's traits, in Method order.
const std::vector<MethodTraits>& method_traits();
/// One method's traits.
const MethodTraits& traits_of(Method method);

/// Options of align(). Defaults are the measured best on the project's samples
/// (docs/measurements.md). Which ends of a motion the warp must match (AlignOptions::ends,
/// reference_ends).
enum class Ends {
  Pinned,     ///< "pinned": its first and last frames are matched (the paper's).
  FreeStart,  ///< "free_start": the match may begin after its first frame.
  FreeEnd,    ///< "free_end": the match may end before its last frame.
  Free,       ///< "free": both.
};
const char* ends_name(Ends ends);
Ends parse_ends(const std::string& name);  ///< std::invalid_argument if unknown.

struct AlignOptions {
  Method method = Method::SrvtR3;
  /// How the joints of the two motions correspond (see Match).
  Match match = Match::Auto;
  JointMapOverrides reference_map;  ///< overrides of map_joints(reference) ("canonical").
  JointMapOverrides target_map;     ///< overrides of map_joints(target) ("canonical").
  /// Brings the target onto the reference's size, place and heading before features are computed
  /// ("canonical" only: a rig's own takes are left as recorded; docs/measurements.md has them).
  NormalizeOptions normalize;
  /// Joints to use, by name, looked up in both motions (canonical names with match "canonical").
  /// Empty: every joint of the reference (every shared canonical joint),
  /// matched by name in the target when all its names are there, else by position when both have
  /// as many joints (otherwise std::invalid_argument). For "gram" the default is instead
  /// default_gram_joints(reference).
  std::vector<std::string> joints;
  /// The coordinates the features read (FeatureFrame): every frame but "world" compares the
  /// motions up to a shift on the floor and a turn about the vertical; "body" and "height" are
  /// also blind to size and replace the canonical normalisation's scale, heading and place.
  FeatureFrame frame = FeatureFrame::Auto;
  /// How much the timing may bend, >= 0, or -1 for the method's default (MethodTraits::
  /// stiffness): a penalty on the warp's local slope away from 1, lambda int (sqrt(gamma') - 1)^2
  /// dt (DpTerms::slope_penalty = stiffness x mismatch^2, in units of the energy scale), where
  /// the mismatch is the normalised energy an unconstrained alignment leaves without it
  /// (Problem::mismatch; on 1/16 of the grid, 62,500 to estimate_cells cells). A take
  /// and a retimed copy of itself leave 0.01-0.1, two takes or two people 0.45-0.6 (measured,
  /// docs/measurements.md): the former keep the exact warp, the latter get one whose speed changes
  /// smoothly instead of freezing and skipping. 0: the paper's DP.
  double stiffness = -1.0;
  /// The method's default stiffness (stiffness -1) is halved, at most kStiffnessHalvings times,
  /// while the warp it gives leaves a normalised energy more than this fraction above the
  /// mismatch (the unconstrained alignment's): the penalty then chose the warp's route, not only
  /// its speed. Measured at the default (docs/methods.md, "Stiffness"): 0-14 % on two takes of
  /// one performer, two dancers and two gait trials, where the stiffness smooths; 29 % on the
  /// CMU 131 pair, whose stop it then maps 1.45 s early (0.17 s late at half the stiffness).
  /// Pinned ends compare E / energy_scale, free ends E / S. Not with anchors (sync points, the
  /// anchored DP's), a window or per-joint combine, which raise the energy themselves; a halving
  /// that does not bring the rise down by a quarter is undone; an explicit stiffness is kept as
  /// given. Judged on the solve itself (run again at each halving), except where the estimate's
  /// grid is a 16th of the grid or less and no coarse-to-fine runs (1,000,000 to 4,000,000
  /// cells): there on the estimate's grid, where the mismatch was measured, by trial DPs of a
  /// 16th of the solve each, and the solve runs once. >= 0; inf: never. AlignResult::stiffness
  /// and fallbacks say what ran.
  double stiffness_rise = 0.2;
  /// Grid cells of the coarse alignments prepare() runs for its own estimates (the stiffness'
  /// mismatch, the floor's turn, mirror "auto"): the motions are resampled onto 1/16 of the
  /// grid's cells, but no fewer than 62,500 (the whole grid where smaller) and at most this
  /// many, >= 1000 (the floor's earlier turn rounds on a quarter of that).
  std::int64_t estimate_cells = 250'000;
  /// The target's ends: with any but Pinned the warp may match only part of the target (a take
  /// with a T-pose before, a longer hold after, a move inside a long capture). Every method, no
  /// anchors. The energy is then normalised by the matched parts (elastic: E / S, S = int |q1|^2
  /// + int |q2|^2 over them; gram: the mean cost along the path over the grid's), minimised
  /// exactly by Dinkelbach's iteration over DPs, so that a shorter match is not preferred for
  /// having less motion to explain (keyframes: the warp through the matched keyframes, extended
  /// at their mean rate). AlignResult::target_range says what matched. Automatic smoothing (-1)
  /// means none with free ends (smoothing across the join with the material around a match moves
  /// its ends).
  Ends ends = Ends::Pinned;
  /// The same for the reference (it may leave unmatched frames at its ends); default pinned.
  Ends reference_ends = Ends::Pinned;
  /// Compare the reference with the target's mirror image (Mirror; needs joint names).
  Mirror mirror = Mirror::Off;
  CtwOptions ctw;  ///< method "ctw".
  /// Per-joint methods (srvt_r3, moving_frames, srvt_s2): how joints are combined.
  Combine combine = Combine::Stacked;
  SrvtOptions srvt;           ///< srvt_r3 and srvt_s2 features.
  MovingFrameOptions moving;  ///< moving_frames features.
  /// Slope neighbourhood, window, anchors, tolerance, threads (DpOptions; its threads also run
  /// the per-joint DPs). Explicit anchors are used as given (and imply anchoring).
  DpOptions dp;
  /// Anchor the DP at the keyframe correspondences of the keyframe procedure (paper 3.4), within
  /// dp.tolerance. Only checked anchors are kept (AlignResult::dropped_anchors says why the
  /// others went): confidence at least anchor_confidence, anchor_spacing apart (and from the
  /// ends), reachable through the neighbourhood, not raising the energy of the best path through
  /// its pinch above the unanchored optimum by more than anchor_energy_rise (on a coarse grid of
  /// a sixth of the frames, forward and backward), and not making the DP's path run along the
  /// corridor's edge (the DP then runs again without it). They bound the corridor only: the path
  /// needs no node on their rows. Explicit dp.anchors are always kept, as nodes.
  bool anchored = false;
  /// Check the keyframe anchors as described under `anchored`, and let them bound the corridor
  /// only (false: the paper's anchored DP, every reachable keyframe an anchor the path has a
  /// node on, unchecked; docs/measurements.md measures both).
  bool anchor_checks = true;
  /// Smallest confidence (KeyframePair::confidence) of a keyframe used as an anchor, in [0, 1].
  double anchor_confidence = 0.3;
  /// Smallest distance between two anchors, and between an anchor and an end, as a fraction of
  /// either motion's frames, in [0, 1].
  double anchor_spacing = 0.1;
  /// Largest rise of the coarse energy an anchor may cause, as a fraction of the energy of
  /// matching nothing (AlignResult::energy_scale), >= 0; infinity skips the check. Measured on
  /// the repeating clips (docs/measurements.md): correct anchors off the coarse optimum rise by up
  /// to 0.08 (mostly at 50-70 frames), anchors a sixth of a clip off by 0.02-0.12; dropping a
  /// correct anchor only costs speed, so the bound is low.
  double anchor_energy_rise = 0.005;
  /// Joints of the keyframe procedure; empty: the reference's moving_joints() for "extrema",
  /// default_keyframe_joints(reference) (the most vertical arm) for "three".
  std::vector<std::string> keyframe_joints;
  /// Savitzky-Golay half-window of the elevations (-1: automatic).
  int keyframe_smoothing = -1;
  /// Which elevation events make keyframes (see KeyframeEvents).
  KeyframeEvents keyframe_events = KeyframeEvents::Extrema;
  /// Smallest swing of a prominent extremum, as a fraction of the joint's vertical range (0, 1].
  double keyframe_swing = 0.07;
  /// Coarse-to-fine DP for long clips (see CoarseToFine). It aligns both motions at half
  /// resolution (recursively), then runs the exact DP in a band of +-`band` frames around that
  /// path, in memory linear in the frame count.
  CoarseToFine coarse_to_fine = CoarseToFine::Auto;
  std::int64_t coarse_to_fine_cells = 4'000'000;
  int band = 16;
  /// Memory guard: a full DP that would allocate more than this (MB) is refused with an error
  /// that points to coarse_to_fine or a window, instead of running out of memory.
  double max_memory_mb = 4096;

  /// Whether every option is in range (those that do not depend on the motions: windows,
  /// anchors and joint names are checked by align() against them). On false, `error` (if not
  /// null) says which option and why; align() throws std::invalid_argument with that text.
  bool IsValid(std::string* error) const;
};

/// A keyframe correspondence the anchored DP did not use.
struct DroppedAnchor {
  double reference = 0.0;  ///< reference frame
  double target = 0.0;     ///< target frame
  double confidence = 0.0;
  /// "weak" (confidence below anchor_confidence), "crowded" (within anchor_spacing of a more
  /// confident anchor or of an end), "unreachable" (no path through the slope
  /// neighbourhood joins it to its neighbours), "energy" (the best path through it costs more
  /// than anchor_energy_rise above the optimum) or "corridor" (the anchored DP's path ran along
  /// the corridor's edge near it: the corridor, not the motion, decided the path there).
  std::string reason;
  /// With "energy": the rise, as a fraction of the energy of matching nothing.
  double energy_rise = 0.0;
};

/// How the target was turned and moved onto the reference on the floor (AlignResult::turn).
struct Turn {
  /// How: Floor (one turn and shift for the whole take, fitted with the warp), Body (the body's
  /// own heading at every frame; heading and translation are their mean over the aligned
  /// frames), World or Height (none: every value 0).
  FeatureFrame frame = FeatureFrame::World;
  /// Radians counter-clockwise about +Z that turn the target's facing onto the reference's.
  double heading = 0.0;
  /// Where the turned target's centre (Floor: of its joints over the aligned frames; Body: its
  /// hips) goes on the floor, relative to where it was (the unit of the positions).
  Eigen::Vector2d translation = Eigen::Vector2d::Zero();
  int rounds = 0;  ///< Floor: Procrustes + DP rounds until the turn settled.
};

/// What align() computed.
struct AlignResult {
  Warp warp = Warp::identity(2);  ///< reference frames -> fractional target frames.
  /// Energy: of the DP (stacked or frame cost), or the sum of the per-joint energies; 0 for
  /// keyframes.
  double energy = 0.0;
  /// The scale of `energy` (DpResult::energy_scale, summed over per-joint DPs; 0 for keyframes).
  double energy_scale = 0.0;
  /// DP cells computed, over all the DPs of the solve (prepare()'s estimates: Problem::cells).
  std::int64_t cells = 0;
  std::vector<std::string> joints_used;  ///< reference joint names (or "#j") in order.
  std::vector<Warp> joint_warps;         ///< per-joint warps (median / mean only).
  /// Keyframe correspondences (reference frame, target frame): the keyframe warp's knots, or
  /// the anchors of an anchored DP (empty otherwise).
  std::vector<std::pair<double, double>> keyframes;
  /// Each keyframe's confidence (KeyframePair::confidence; 1 for explicit anchors).
  std::vector<double> keyframe_confidence;
  /// Anchored DP: the keyframes left out as anchors, and why.
  std::vector<DroppedAnchor> dropped_anchors;
  std::vector<std::string> keyframe_joints;  ///< joints the keyframes were read from.
  /// With dp.keep_energy_field and a single DP (stacked or gram): its N x M energy field (with
  /// stiffness, each cell's best energy includes the slope penalty of its path: the last cell
  /// holds energy + regularization).
  RowMatrix energy_field;
  /// Coarse-to-fine levels above the final one (0: a single DP on the full grid or window).
  int coarse_levels = 0;
  /// Names or Canonical: how the joints corresponded (AlignOptions::match resolved).
  Match match = Match::Names;
  /// The joints used on each side, in the order of joints_used (joints_used holds the canonical
  /// names with "canonical", the reference names otherwise).
  std::vector<std::string> reference_joints;
  std::vector<std::string> target_joints;
  JointMap reference_map;       ///< "canonical": map_joints(reference) with its overrides.
  JointMap target_map;          ///< "canonical": map_joints(target) with its overrides.
  Normalization normalization;  ///< "canonical": what moved the target onto the reference.
  /// First and last frame matched on each side ((0, N-1) and (0, M-1) with pinned ends); with
  /// free ends `warp` runs from reference_range.first to reference_range.second and its target
  /// frames count from target_range.first.
  std::pair<int, int> reference_range{0, 0};
  std::pair<int, int> target_range{0, 0};
  /// Free ends: the normalised energy E / S of the match, in [0, 1] (0: identical features).
  double normalized_energy = 0.0;
  /// Whether the target was compared as its mirror image (AlignOptions::mirror, Auto resolved).
  bool mirrored = false;
  /// "ctw": the CCA + DP rounds kept (0: the srvt_r3 start was not improved on), and the
  /// canonical correlations of the last round kept.
  int ctw_rounds = 0;
  Eigen::VectorXd ctw_correlations;
  /// The frame the features read (AlignOptions::frame, Auto resolved), and the turn and shift
  /// that brought the target onto the reference.
  FeatureFrame frame = FeatureFrame::World;
  Turn turn;
  /// Stiffness: the mismatch it was scaled by (Problem::mismatch) and the slope penalty the DP
  /// ran with (stiffness x mismatch; 0 without stiffness), and the penalty of the warp, in the
  /// unit of `energy` (not part of it).
  double mismatch = 0.0;
  double slope_penalty = 0.0;
  double regularization = 0.0;
  /// The stiffness the solve ran with: stiffness_of(options), or less (stiffness_rise).
  double stiffness = 0.0;
  /// What the solve fell back to, each "what: why" (empty: none): a lower stiffness
  /// (stiffness_rise), the anchored DP run as the plain DP (no keyframe passed the anchor
  /// checks), the keyframe method's linear warp (no keyframe kept).
  std::vector<std::string> fallbacks;
  /// The smallest and largest local speed of the target as the warp plays it: target seconds
  /// per reference second over windows of max(1, round(reference fps / 24)) reference frames
  /// (1: the target plays at its own speed).
  std::pair<double, double> speed_range{1.0, 1.0};
};

/// Aligns `target` to `reference`: returns gamma with target o gamma ~ reference. Both motions
/// are validated (std::invalid_argument names the problem; a motion in which no joint moves is
/// refused, having no timing to align); the result is strictly increasing with exact endpoints.
/// The same as solve(prepare(reference, target, options)) (problem.hpp).
AlignResult align(const Motion& reference, const Motion& target, const AlignOptions& options = {});

/// The stiffness align() starts from: options.stiffness, or the method's default for -1.
double stiffness_of(const AlignOptions& options);
/// How many times the default stiffness may be halved (AlignOptions::stiffness_rise).
constexpr int kStiffnessHalvings = 3;

/// How align() pairs the joints of these two motions: options.match, with Auto resolved (see
/// Match). The Blender add-on asks it too, so that every surface has one rule.
Match resolved_match(const Motion& reference, const Motion& target, const AlignOptions& options);

/// Keyframe correspondences of the keyframe procedure between two motions, with the keyframe
/// options of `options` (keyframe_joints, keyframe_smoothing, keyframe_events, keyframe_swing).
/// `used` receives the joint names.
std::vector<KeyframePair> keyframe_correspondences(const Motion& reference, const Motion& target,
                                                   const AlignOptions& options,
                                                   std::vector<std::string>* used = nullptr);

/// Pointwise median or weighted mean of warps with the same frame counts (weights >= 0, not all
/// zero, for the mean). Both keep strict monotonicity.
Warp combine_warps(const std::vector<Warp>& warps, Combine combine,
                   const std::vector<double>& weights = {});

}  // namespace motion_align
