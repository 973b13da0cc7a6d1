// Scores stored over a band of columns per row: the memory of banded and coarse-to-fine DP.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "motion_align/dp.hpp"
#include "motion_align/matrix.hpp"
#include "motion_align/motion.hpp"

namespace motion_align::internal {

/// A (rows x cols) matrix stored only over a band of columns per row (linear memory for the
/// windows of banded and coarse-to-fine DP). Row r holds columns col_begin[r] .. col_end[r]
/// (inclusive) at data[offset[r] ...]. Made by banded_layout; filled by the caller.
struct BandedMatrix {
  int rows = 0;
  int cols = 0;
  std::vector<int> col_begin;
  std::vector<int> col_end;
  std::vector<std::int64_t> offset;  ///< rows + 1 entries
  std::vector<double> data;          ///< size() values
  std::size_t size() const { return offset.empty() ? 0 : static_cast<std::size_t>(offset.back()); }
};

/// The layout (no data) of the scores a DP with `window` and `neighbourhood` reads on an N x M
/// grid: (N-1) x (M-1) over frame intervals, or N x M over frames with `on_frames`. Throws
/// std::invalid_argument for an invalid window.
BandedMatrix banded_layout(const Window& window, int neighbourhood, int reference_frames,
                           int target_frames, bool on_frames = false);

/// The same on costs stored in a band (banded_layout of options.window, which must be set).
DpResult frame_cost_dp(const BandedMatrix& cost, const DpOptions& options, const DpTerms& terms);

/// The same costs, only over the band of `costs` (a banded_layout), whose data it fills.
void gram_frame_costs(const Motion& reference, const Motion& target, BandedMatrix& costs);

}  // namespace motion_align::internal
