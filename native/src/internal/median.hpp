// The median of a set of numbers, shared by the core's sources.
#pragma once

#include <algorithm>
#include <vector>

namespace motion_align::internal {

/// Median of `values` (mean of the two middle ones for an even count; 0 when empty). Reorders
/// `values` in place, so that a caller in a loop can reuse one buffer.
inline double median_in_place(std::vector<double>& values) {
  if (values.empty()) return 0.0;
  const std::size_t half = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + half, values.end());
  const double upper = values[half];
  if (values.size() % 2) return upper;
  return 0.5 * (*std::max_element(values.begin(), values.begin() + half) + upper);
}

}  // namespace motion_align::internal
