// The coarse keyframe procedure of paper 3.1: elevation events matched between two motions.
#pragma once

#include <Eigen/Core>
#include <array>
#include <utility>
#include <vector>

#include "motion_align/motion.hpp"
#include "motion_align/warp.hpp"

namespace motion_align {

/// The three elevation events of a vertical coordinate z (K frames): the highest frame, the
/// lowest frame after it, and the highest frame after that, read robustly as the k1 < k2 < k3
/// maximising (z[k1] - z[k2]) + (z[k3] - z[k2]) (O(K) with prefix and suffix maxima, first
/// frame on ties). Each is refined to a fractional frame by a parabola through its neighbours.
/// z is smoothed first by a Savitzky-Golay window of half-width `smoothing` (-1: round(K/50),
/// at least 1). Requires K >= 3, finite values.
std::array<double, 3> elevation_events(const Eigen::VectorXd& z, int smoothing = -1);

/// One prominent extremum of an elevation curve.
struct Extremum {
  double frame;  ///< fractional frame (parabolic refinement)
  double value;  ///< elevation there (smoothed)
  bool maximum;  ///< true for a maximum, false for a minimum
};

/// The prominent extrema of z (K frames), alternating maxima and minima: a zig-zag filter keeps
/// an extremum once z has moved away from it by at least `swing` (same unit as z). z is smoothed
/// first as in elevation_events. Requires swing > 0.
std::vector<Extremum> elevation_extrema(const Eigen::VectorXd& z, double swing, int smoothing = -1);

/// Costs of the elastic matching of two extrema sequences (match_extrema).
struct ExtremaMatchOptions {
  /// Cost per unit of normalised time between the paired extrema, |tau_a - tau_b| with
  /// tau = frame / (frames - 1). Weak on purpose: on a repeating motion the cycles look alike and
  /// a time shift of a whole cycle is common, so order and shape decide, time only breaks ties.
  double time_weight = 0.25;
  /// Cost of leaving one extremum unmatched (an event one side has and the other lacks).
  double skip = 0.3;
  /// Neighbouring extrema compared on each side of a pair (their shape around it), >= 0.
  int context = 2;
};

/// Matches two extrema sequences elastically (an edit-distance DP): a maximum pairs only with a
/// maximum, a minimum with a minimum, in order; an extremum either side lacks is skipped at cost
/// `skip`, so an extra or missing event does not shift every later pair. A pair costs the
/// difference of its values and of its `context` neighbours' on each side (weight 1 / (1 + k)
/// for the k-th neighbour, 0.3 / (1 + k) where only one side has it), in units of
/// `value_range`, plus time_weight |tau_a - tau_b|. Returns the pairs (reference frame, target
/// frame) in order; value_range > 0.
std::vector<std::pair<double, double>> match_extrema(const std::vector<Extremum>& reference,
                                                     const std::vector<Extremum>& target,
                                                     int reference_frames, int target_frames,
                                                     double value_range,
                                                     const ExtremaMatchOptions& options = {});

/// A keyframe correspondence and the evidence for it.
struct KeyframePair {
  double reference = 0.0;  ///< fractional reference frame
  double target = 0.0;     ///< fractional target frame
  /// Fraction of the joints with matched extrema that have a pair within the support radius of
  /// this one on both sides (max(1.5, K / 100) frames), in (0, 1].
  double confidence = 1.0;
};

/// Keyframe correspondences from the elevations of several joints (column j of `reference` and
/// `target`: joint j's vertical coordinate, K_ref and K_tgt frames). Each joint's elevation is
/// smoothed (Savitzky-Golay half-width `smoothing`, -1: round(K / 50)), its prominent extrema
/// (swings of at least `swing` times its vertical range over both motions) are found on both
/// sides and matched (match_extrema); every pair is supported by the joints that have a pair
/// near it, and the strictly increasing chain of pairs of greatest total support is kept (at
/// least a frame apart, strictly inside the grid). swing in (0, 1].
std::vector<KeyframePair> match_elevations(const Eigen::MatrixXd& reference,
                                           const Eigen::MatrixXd& target, double swing,
                                           int smoothing = -1,
                                           const ExtremaMatchOptions& options = {});

/// The joints whose elevation says most about timing: by decreasing vertical range, skipping a
/// joint whose elevation correlates above `max_correlation` with one already chosen (a finger
/// beside its hand) and those whose range is below `min_range` of the largest, at most `count`.
/// Indices into the motion's joints; at least one. Eight joints match keyframes about as well as
/// ten on the repeating clips (0.52 against 0.49 % mean error) at a fifth less cost.
std::vector<int> moving_joints(const Motion& motion, int count = 8, double max_correlation = 0.98,
                               double min_range = 0.05);

/// Keyframe correspondences (reference frame, target frame) from per-joint events: the median
/// over joints of each event's frame on each side. Keyframes on (within half a frame of) an end
/// frame, closer than one frame to the previous kept one, or out of order between the two motions
/// are dropped, so the result is strictly increasing in both coordinates and strictly inside the
/// grid. `reference_events[j]` and `target_events[j]` are joint j's events.
std::vector<std::pair<double, double>> match_keyframes(
    const std::vector<std::array<double, 3>>& reference_events,
    const std::vector<std::array<double, 3>>& target_events, int reference_frames,
    int target_frames);

/// The piecewise-linear warp through (0, 0), the correspondences and (N - 1, M - 1), sampled on
/// the reference frames. Correspondences must be strictly increasing and inside the grid.
Warp keyframe_warp(const std::vector<std::pair<double, double>>& correspondences,
                   int reference_frames, int target_frames);

}  // namespace motion_align
