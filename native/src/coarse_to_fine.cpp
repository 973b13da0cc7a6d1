#include "internal/coarse_to_fine.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace motion_align::internal {

Window coarse_window(const Motion& reference, const Motion& target, const AlignOptions& options,
                     AlignResult* result) {
  const int n = reference.frames();
  const int m = target.frames();
  const int nc = (n + 1) / 2;
  const int mc = (m + 1) / 2;
  AlignOptions half = options;
  half.coarse_to_fine = CoarseToFine::Auto;  // recurse while the half grid is still large
  half.dp.keep_energy_field = false;
  half.dp.window = {};
  for (auto& [a, b] : half.dp.anchors) {
    a *= (nc - 1.0) / (n - 1);
    b *= (mc - 1.0) / (m - 1);
  }
  const AlignResult c = align(reparameterize(reference, Warp::linear(nc, n)),
                              reparameterize(target, Warp::linear(mc, m)), half);
  Window w = full_window(n, m);
  const double radius = std::max(2, options.band);
  for (int i = 0; i < n; ++i) {
    const double g = c.warp(i * (nc - 1.0) / (n - 1)) * (m - 1.0) / (mc - 1);
    w.lo[i] = std::clamp(static_cast<int>(std::floor(g - radius)), 0, m - 1);
    w.hi[i] = std::clamp(static_cast<int>(std::ceil(g + radius)), 0, m - 1);
  }
  for (int i = 1; i < n; ++i) w.lo[i] = std::max(w.lo[i], w.lo[i - 1]);
  for (int i = n - 2; i >= 0; --i) w.hi[i] = std::min(w.hi[i], w.hi[i + 1]);
  w.lo[0] = 0;
  w.hi[n - 1] = m - 1;
  result->coarse_levels = c.coarse_levels + 1;
  result->cells += c.cells;
  return w;
}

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
