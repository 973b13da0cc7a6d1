// DP windows made from other things: the corridor of anchored DP.
#pragma once

#include <utility>
#include <vector>

#include "motion_align/dp.hpp"

namespace motion_align::internal {

/// The corridor of an anchored DP: around the piecewise-linear warp g through (0, 0), the
/// anchors and (N-1, M-1), row i keeps the target frames within
/// max(1, (tolerance + spread * d(i)) * (M - 1)) of g(i), where d(i) is the normalised time to
/// the nearest knot: pinched to the tolerance at each anchor, wider between anchors. Made
/// monotone and intersected with `base` (empty = full grid). Throws std::invalid_argument if an
/// anchor conflicts with `base`.
Window anchored_window(const std::vector<std::pair<double, double>>& anchors, double tolerance,
                       double spread, int reference_frames, int target_frames,
                       const Window& base = {});

/// The target frames sync point k may take on its reference frame (rounded): [ceil(t - tol),
/// floor(t + tol)], the nearest frame for tol 0, kept strictly inside (1 .. M-2).
std::pair<int, int> sync_interval(double target_frame, double tolerance, int target_frames);

/// The window of sync points (DpOptions::anchor_tolerances): row i of each point keeps its
/// sync_interval, the rest of `base` (empty = full grid) is free, made monotone. Throws
/// std::invalid_argument naming the point when one is not finite, not strictly inside the grid,
/// out of order, outside `base`, or cannot be joined to its neighbours (or the ends) by slopes
/// of the neighbourhood `size` (ratios 1/size .. size). `rows` gets the points' rows.
Window sync_window(const std::vector<std::pair<double, double>>& anchors,
                   const std::vector<double>& tolerances, int reference_frames, int target_frames,
                   int size, const Window& base, std::vector<int>* rows);

}  // namespace motion_align::internal
