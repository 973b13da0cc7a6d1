// The coarse keyframe procedure of paper 3.1: elevation events matched between two motions.
#pragma once

#include <Eigen/Core>
#include <array>
#include <utility>
#include <vector>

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

/// Matches two extrema sequences in order (an edit-distance DP): a maximum pairs only with a
/// maximum and a minimum with a minimum; a pair costs |tau_a - tau_b| + |v_a - v_b| (tau =
/// frame / (frames - 1), v = value / `value_range`), an unmatched extremum costs `skip`. The
/// matched frames are then filtered as match_keyframes does (strictly increasing, inside).
std::vector<std::pair<double, double>> match_extrema(const std::vector<Extremum>& reference,
                                                     const std::vector<Extremum>& target,
                                                     int reference_frames, int target_frames,
                                                     double value_range, double skip = 0.15);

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
