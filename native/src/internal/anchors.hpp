// The anchors of the anchored DP: keyframes checked before the DP, and a corridor that bends the
// DP's path found after it.
#pragma once

#include <functional>
#include <utility>
#include <vector>

#include "motion_align/align.hpp"

namespace motion_align::internal {

/// Drops anchors that no path through the slope neighbourhood `size` can join to their
/// neighbours (and to the ends of the n x m grid).
std::vector<std::pair<double, double>> feasible_anchors(
    const std::vector<std::pair<double, double>>& anchors, int n, int m, int size);

/// The frame counts of the anchor check's coarse grid: a sixth of the frames, at least 16 (two
/// such DPs cost about 1/18 of the full one).
int anchor_check_frames(int frames);

/// The mean of the rows of `q` (features on the N - 1 frame intervals) over groups of
/// intervals: the same features on `coarse_frames` frames (their L2 projection on the coarser
/// intervals).
RowMatrix coarse_rows(const RowMatrix& q, int coarse_frames);

/// The DP of the problem being aligned on the anchor check's coarse grid, forward or with both
/// motions reversed in time, keeping its energy field.
using CoarseDp = std::function<DpResult(bool reversed)>;

/// The anchors of an anchored DP from the keyframe correspondences, each checked: confident,
/// `anchor_spacing` apart (the most confident first, and from the ends), reachable through the
/// slope neighbourhood, and not raising the energy of the coarse problem's best path through its
/// pinch above the optimum by more than anchor_energy_rise. The others go to
/// result->dropped_anchors with their reason; result->keyframe_confidence gets the kept ones'.
std::vector<std::pair<double, double>> checked_anchors(int n, int m, const AlignOptions& options,
                                                       const std::vector<KeyframePair>& matched,
                                                       const CoarseDp& coarse_dp,
                                                       AlignResult* result);

/// The first reference frame at which a DP's path has a node on the edge of its window (not on
/// the grid's own edge), or -1: there the window, not the motion, decided the path.
int window_edge_row(const DpResult& result, int target_frames);

}  // namespace motion_align::internal
