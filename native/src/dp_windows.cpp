// DP windows: the full grid, their validation, the anchored corridor and the banded layout.
#include <algorithm>
#include <cmath>
#include <cstdio>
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

std::pair<int, int> internal::sync_interval(double target_frame, double tolerance,
                                            int target_frames) {
  const double eps = 1e-9;
  int lo = static_cast<int>(std::lround(target_frame)), hi = lo;
  if (tolerance > 0) {
    lo = static_cast<int>(std::ceil(target_frame - tolerance - eps));
    hi = static_cast<int>(std::floor(target_frame + tolerance + eps));
  }
  return {std::max(lo, 1), std::min(hi, target_frames - 2)};
}

namespace {

std::string frames_text(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", x);
  return buffer;
}

std::string sync_name(std::size_t k, const std::pair<double, double>& a, double tolerance) {
  std::string out = "sync point " + std::to_string(k) + " (reference frame " +
                    frames_text(a.first) + ", target frame " + frames_text(a.second);
  if (tolerance > 0) out += " +-" + frames_text(tolerance);
  return out + ")";
}

}  // namespace

Window internal::sync_window(const std::vector<std::pair<double, double>>& anchors,
                             const std::vector<double>& tolerances, int reference_frames,
                             int target_frames, int size, const Window& base,
                             std::vector<int>* rows) {
  const int n = reference_frames, m = target_frames;
  if (tolerances.size() != anchors.size()) {
    throw std::invalid_argument("anchor_tolerances needs one tolerance per anchor (" +
                                std::to_string(anchors.size()) + "), got " +
                                std::to_string(tolerances.size()));
  }
  Window w = base.lo.empty() ? full_window(n, m) : base;
  // Each point as a row and an interval of target frames; the ends are points too.
  struct Node {
    int row, lo, hi;
  };
  std::vector<Node> nodes{{0, 0, 0}};
  for (std::size_t k = 0; k < anchors.size(); ++k) {
    const auto [x, y] = anchors[k];
    const double tol = tolerances[k];
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(tol) || tol < 0) {
      throw std::invalid_argument(sync_name(k, anchors[k], tol) +
                                  ": frames and tolerance must be finite, tolerance >= 0");
    }
    const int i = static_cast<int>(std::lround(x));
    auto [lo, hi] = sync_interval(y, tol, m);
    if (i <= 0 || i >= n - 1 || lo > hi) {
      throw std::invalid_argument(sync_name(k, anchors[k], tol) +
                                  " must lie strictly inside the grid: reference frames 1.." +
                                  std::to_string(n - 2) + ", target frames 1.." +
                                  std::to_string(m - 2));
    }
    if (i <= nodes.back().row || hi <= nodes.back().lo) {
      throw std::invalid_argument(
          sync_name(k, anchors[k], tol) +
          " is out of order: sync points must increase in both "
          "frames" +
          (k > 0 ? " (after " + sync_name(k - 1, anchors[k - 1], tolerances[k - 1]) + ")"
                 : std::string()));
    }
    lo = std::max(lo, w.lo[i]);
    hi = std::min(hi, w.hi[i]);
    if (lo > hi) {
      throw std::invalid_argument(sync_name(k, anchors[k], tol) + " lies outside the window");
    }
    nodes.push_back({i, lo, hi});
  }
  nodes.push_back({n - 1, m - 1, m - 1});
  // Reachable: some pair of frames of consecutive nodes is joined by steps of slopes in
  // [1/size, size].
  for (std::size_t k = 1; k < nodes.size(); ++k) {
    const Node &a = nodes[k - 1], &b = nodes[k];
    const long di = b.row - a.row;
    const long lo = std::max<long>({b.lo - a.hi, 1, (di + size - 1) / size});
    const long hi = std::min<long>(b.hi - a.lo, static_cast<long>(size) * di);
    if (lo > hi) {
      const std::string from = k == 1 ? std::string("the start (0, 0)")
                                      : sync_name(k - 2, anchors[k - 2], tolerances[k - 2]);
      const std::string to =
          k + 1 == nodes.size()
              ? "the end (" + std::to_string(n - 1) + ", " + std::to_string(m - 1) + ")"
              : sync_name(k - 1, anchors[k - 1], tolerances[k - 1]);
      throw std::invalid_argument(
          to + " cannot be reached from " + from + ": " + std::to_string(di) +
          " reference frames against " + std::to_string(std::max<long>(b.lo - a.hi, 0)) + ".." +
          std::to_string(b.hi - a.lo) + " target frames, and the slopes span 1/" +
          std::to_string(size) + " to " + std::to_string(size));
    }
  }
  for (std::size_t k = 1; k + 1 < nodes.size(); ++k) {
    w.lo[nodes[k].row] = nodes[k].lo;
    w.hi[nodes[k].row] = nodes[k].hi;
    if (rows) rows->push_back(nodes[k].row);
  }
  for (int i = 1; i < n; ++i) w.lo[i] = std::max(w.lo[i], w.lo[i - 1]);
  for (int i = n - 2; i >= 0; --i) w.hi[i] = std::min(w.hi[i], w.hi[i + 1]);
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
