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

}  // namespace motion_align::internal
