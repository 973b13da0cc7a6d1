#include "internal/coarse_to_fine.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace motion_align::internal {

double dp_bytes(int n, int m, std::int64_t cells, const AlignOptions& options) {
  double bytes = 8.0 * static_cast<double>(cells) + static_cast<double>(cells) +
                 8.0 * (options.dp.neighbourhood + 2) * m;
  if (options.dp.keep_energy_field) bytes += 8.0 * n * m;
  return bytes;
}

void check_memory(int n, int m, const AlignOptions& options, std::int64_t cells) {
  const double mb = dp_bytes(n, m, cells, options) / (1024.0 * 1024.0);
  if (mb > options.max_memory_mb) {
    throw std::invalid_argument(
        "the dynamic program over " + std::to_string(n) + " x " + std::to_string(m) +
        " frames needs about " + std::to_string(static_cast<long>(mb)) +
        " MB, above max_memory_mb = " + std::to_string(static_cast<long>(options.max_memory_mb)) +
        "; use coarse_to_fine='auto' (or 'on'), a narrower window, or raise max_memory_mb");
  }
}

}  // namespace motion_align::internal
