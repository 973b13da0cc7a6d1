// Coarse-to-fine: the multiresolution strategy (a pyramid of halved grids, each finer one
// solved in a band around the coarser path) and the memory guard of the full DP.
#include "internal/coarse_to_fine.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "internal/windows.hpp"

namespace motion_align::internal {
namespace {

// The coarse result's target frame at fine reference frame i, on the fine grid: along its
// matched ranges, clamped outside them.
double projected(const LevelResult& coarse, int nc, int mc, int i, int n, int m) {
  const double c = i * (nc - 1.0) / (n - 1);
  const auto [r0, r1] = coarse.reference_range;
  const auto [t0, t1] = coarse.target_range;
  double t;
  if (c <= r0) {
    t = t0;
  } else if (c >= r1) {
    t = t1;
  } else {
    t = t0 + coarse.warp(c - r0);
  }
  return t * (m - 1.0) / (mc - 1);
}

}  // namespace

Window multiresolution_window(const Grid& grid, const DpPlan& plan, Ends ends, Ends reference_ends,
                              const std::function<bool(int, int)>& too_big, int band, int* levels,
                              std::int64_t* cells_done) {
  const DpOptions& dp = plan.options;
  std::vector<Grid> pyramid{grid};
  while ((pyramid.size() == 1 || too_big(pyramid.back().n, pyramid.back().m)) &&
         pyramid.back().n >= 16 && pyramid.back().m >= 16) {
    const Grid& g = pyramid.back();
    pyramid.push_back(coarse_grid(g, (g.n + 1) / 2, (g.m + 1) / 2));
  }
  if (pyramid.size() < 2) return {};
  const double radius = std::max(2, band);
  LevelResult coarse;
  Window window;
  for (std::size_t level = pyramid.size() - 1;; --level) {
    const Grid& g = pyramid[level];
    if (level + 1 < pyramid.size()) {
      const Grid& c = pyramid[level + 1];
      window = full_window(g.n, g.m);
      for (int i = 0; i < g.n; ++i) {
        const double t = projected(coarse, c.n, c.m, i, g.n, g.m);
        window.lo[i] = std::clamp(static_cast<int>(std::floor(t - radius)), 0, g.m - 1);
        window.hi[i] = std::clamp(static_cast<int>(std::ceil(t + radius)), 0, g.m - 1);
      }
      for (int i = 1; i < g.n; ++i) window.lo[i] = std::max(window.lo[i], window.lo[i - 1]);
      for (int i = g.n - 2; i >= 0; --i) window.hi[i] = std::min(window.hi[i], window.hi[i + 1]);
      window.lo[0] = 0;
      window.hi[g.n - 1] = g.m - 1;
      // Sync points keep their whole interval at every level, whatever the coarser path did.
      if (!dp.anchor_tolerances.empty()) {
        const double sr = (g.n - 1.0) / (grid.n - 1), st = (g.m - 1.0) / (grid.m - 1);
        for (std::size_t k = 0; k < dp.anchors.size() && k < dp.anchor_tolerances.size(); ++k) {
          const int row =
              std::clamp(static_cast<int>(std::lround(dp.anchors[k].first * sr)), 0, g.n - 1);
          const auto [lo, hi] =
              internal::sync_interval(dp.anchors[k].second * st, dp.anchor_tolerances[k] * st, g.m);
          for (int i = 0; i <= row; ++i) window.lo[i] = std::min(window.lo[i], lo);
          for (int i = row; i < g.n; ++i) window.hi[i] = std::max(window.hi[i], hi);
        }
      }
    }
    if (level == 0) break;
    DpPlan level_plan = plan_at_level(plan, grid, g);
    level_plan.options.window = window;
    coarse = grid_dp(g, level_plan, Combine::Stacked, ends, reference_ends);  // the band's centre
    *cells_done += coarse.cells;
    ++*levels;
  }
  return window;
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
