// Long clips: the band of the coarse-to-fine DP, and the memory guard of the full DP.
#pragma once

#include <cstdint>

#include "motion_align/align.hpp"

namespace motion_align::internal {

/// The band of the coarse-to-fine DP: aligns both motions at half resolution (recursively) with
/// `options` and returns the window of +-options.band target frames around the projected path.
/// Adds the coarse levels' cells and count to `result`.
Window coarse_window(const Motion& reference, const Motion& target, const AlignOptions& options,
                     AlignResult* result);

/// Bytes a DP over `cells` cells of an n x m grid allocates (scores, back-pointers, rows).
double dp_bytes(int n, int m, std::int64_t cells, const AlignOptions& options);

/// Throws std::invalid_argument, pointing to coarse-to-fine or a window, when a DP over `cells`
/// cells of an n x m grid would allocate more than options.max_memory_mb.
void check_memory(int n, int m, const AlignOptions& options, std::int64_t cells);

}  // namespace motion_align::internal
