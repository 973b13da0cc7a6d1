// Coarse-to-fine: the multiresolution strategy of long clips (the grid solved on halved grids,
// each finer one in a band around the coarser path) and the memory guard of the full DP.
#pragma once

#include <cstdint>
#include <functional>

#include "internal/grid_dp.hpp"
#include "motion_align/align.hpp"

namespace motion_align::internal {

/// The band of the multiresolution strategy: the grid solved on grids halved while
/// `too_big(n, m)` (the plan's anchors and prior scaled, free ends kept; at least one halving),
/// each finer one inside +-`band` target frames of the coarser path; returns the finest grid's
/// window and adds the coarse levels and their cells to `levels` and `cells_done`.
Window multiresolution_window(const Grid& grid, const DpPlan& plan, Ends ends, Ends reference_ends,
                              const std::function<bool(int, int)>& too_big, int band, int* levels,
                              std::int64_t* cells_done);

/// Bytes a DP over `cells` cells of an n x m grid allocates (scores, back-pointers, rows).
double dp_bytes(int n, int m, std::int64_t cells, const AlignOptions& options);

/// Throws std::invalid_argument, pointing to coarse-to-fine or a window, when a DP over `cells`
/// cells of an n x m grid would allocate more than options.max_memory_mb.
void check_memory(int n, int m, const AlignOptions& options, std::int64_t cells);

}  // namespace motion_align::internal
