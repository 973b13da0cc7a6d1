// DP windows: the full grid, their validation, the anchored corridor and the banded layout.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "internal/banded.hpp"
#include "internal/kernel.hpp"
#include "internal/windows.hpp"

namespace motion_align {

Window full_window(int reference_frames, int target_frames) {
  return Window{std::vector<int>(reference_frames, 0),
                std::vector<int>(reference_frames, target_frames - 1)};
}

void validate_window(const Window& window, int reference_frames, int target_frames) {
  const auto n = static_cast<std::size_t>(reference_frames);
  if (window.lo.size() != n || window.hi.size() != n) {
    throw std::invalid_argument("window: lo and hi must have one entry per reference frame (" +
                                std::to_string(n) + ")");
  }
  for (std::size_t i = 0; i < n; ++i) {
    const int lo = window.lo[i];
    const int hi = window.hi[i];
    if (lo < 0 || hi > target_frames - 1 || lo > hi) {
      throw std::invalid_argument("window: row " + std::to_string(i) + " has invalid interval [" +
                                  std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    if (i > 0 && (lo < window.lo[i - 1] || hi < window.hi[i - 1])) {
      throw std::invalid_argument("window: lo and hi must be non-decreasing (row " +
                                  std::to_string(i) + ")");
    }
  }
  if (window.lo[0] != 0 || window.hi[n - 1] != target_frames - 1) {
    throw std::invalid_argument("window: must contain (0, 0) and (N-1, M-1)");
  }
}

std::int64_t window_cells(const Window& window) {
  std::int64_t cells = 0;
  for (std::size_t i = 0; i < window.lo.size(); ++i) cells += window.hi[i] - window.lo[i] + 1;
  return cells;
}

Window internal::anchored_window(const std::vector<std::pair<double, double>>& anchors,
                                 double tolerance, double spread, int reference_frames,
                                 int target_frames, const Window& base) {
  const int n = reference_frames;
  const int m = target_frames;
  // Knots of the piecewise-linear warp through the anchors.
  std::vector<double> x{0.0}, y{0.0};
  for (const auto& [a, b] : anchors) {
    x.push_back(a);
    y.push_back(b);
  }
  x.push_back(n - 1);
  y.push_back(m - 1);
  Window w = base.lo.empty() ? full_window(n, m) : base;
  std::size_t seg = 0;
  for (int i = 0; i < n; ++i) {
    while (seg + 2 < x.size() && x[seg + 1] <= i) ++seg;
    const double g = y[seg] + (i - x[seg]) * (y[seg + 1] - y[seg]) / (x[seg + 1] - x[seg]);
    // Distance (normalised time) to the nearest knot: the corridor is pinched at the anchors
    // and widens between them.
    const double d = std::min(i - x[seg], x[seg + 1] - i) / (n - 1);
    const double radius = std::max(1.0, (tolerance + spread * d) * (m - 1));
    w.lo[i] = std::max(w.lo[i], static_cast<int>(std::floor(g - radius)));
    w.hi[i] = std::min(w.hi[i], static_cast<int>(std::ceil(g + radius)));
  }
  for (int i = 1; i < n; ++i) w.lo[i] = std::max(w.lo[i], w.lo[i - 1]);
  for (int i = n - 2; i >= 0; --i) w.hi[i] = std::min(w.hi[i], w.hi[i + 1]);
  w.lo[0] = 0;
  w.hi[n - 1] = m - 1;
  for (int i = 0; i < n; ++i) {
    w.lo[i] = std::clamp(w.lo[i], 0, m - 1);
    w.hi[i] = std::clamp(w.hi[i], 0, m - 1);
    if (w.lo[i] > w.hi[i]) {
      throw std::invalid_argument("anchors conflict with the window at reference frame " +
                                  std::to_string(i));
    }
  }
  validate_window(w, n, m);
  return w;
}

internal::BandedMatrix internal::banded_layout(const Window& window, int neighbourhood,
                                               int reference_frames, int target_frames,
                                               bool on_frames) {
  validate_window(window, reference_frames, target_frames);
  const int n = reference_frames;
  const int rows = internal::score_rows(n, on_frames);
  const int k = std::max(1, neighbourhood);
  BandedMatrix band;
  band.rows = rows;
  band.cols = on_frames ? target_frames : target_frames - 1;
  band.col_begin.resize(rows);
  band.col_end.resize(rows);
  band.offset.resize(rows + 1, 0);
  for (int r = 0; r < rows; ++r) {
    // Score row r is read by steps from rows k in (r - K, r] to rows i in (r, r + K]: columns from
    // lo(k) to hi(i) - 1, with lo and hi non-decreasing.
    band.col_begin[r] = std::min(window.lo[std::max(0, r - k + 1)], band.cols - 1);
    band.col_end[r] =
        std::max(band.col_begin[r], std::min(band.cols - 1, window.hi[std::min(n - 1, r + k)] - 1));
    band.offset[r + 1] = band.offset[r] + (band.col_end[r] - band.col_begin[r] + 1);
  }
  return band;
}

}  // namespace motion_align
