// The memory guard of the full DP (the multiresolution strategy is solver.hpp's).
#pragma once

#include <cstdint>

#include "motion_align/align.hpp"

namespace motion_align::internal {

/// Bytes a DP over `cells` cells of an n x m grid allocates (scores, back-pointers, rows).
double dp_bytes(int n, int m, std::int64_t cells, const AlignOptions& options);

/// Throws std::invalid_argument, pointing to coarse-to-fine or a window, when a DP over `cells`
/// cells of an n x m grid would allocate more than options.max_memory_mb.
void check_memory(int n, int m, const AlignOptions& options, std::int64_t cells);

}  // namespace motion_align::internal
