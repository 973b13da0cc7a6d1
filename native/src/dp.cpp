#include "motion_align/dp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace motion_align {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();
constexpr std::uint8_t kNoPredecessor = 255;

}  // namespace

std::vector<Slope> slope_neighbourhood(int size) {
  if (size < 1 || size > 16) {
    throw std::invalid_argument("neighbourhood must be in [1, 16], got " + std::to_string(size));
  }
  std::vector<Slope> out{{1, 1}};
  for (int a = 1; a <= size; ++a) {
    for (int b = 1; b <= size; ++b) {
      if ((a != 1 || b != 1) && std::gcd(a, b) == 1) out.push_back({a, b});
    }
  }
  return out;
}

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

std::vector<StencilTerm> slope_stencil(const Slope& slope, int reference_frames,
                                       int target_frames) {
  const double h1 = 1.0 / (reference_frames - 1);
  const double h2 = 1.0 / (target_frames - 1);
  const double root_m = std::sqrt((slope.b * h2) / (slope.a * h1));
  std::vector<StencilTerm> terms;
  // In units of 1/b of a reference cell: reference cell u covers [u b, (u+1) b], target cell v
  // (pulled back along the segment) covers [v a, (v+1) a].
  for (int u = 0; u < slope.a; ++u) {
    for (int v = 0; v < slope.b; ++v) {
      const int overlap =
          std::min((u + 1) * slope.b, (v + 1) * slope.a) - std::max(u * slope.b, v * slope.a);
      if (overlap > 0) {
        terms.push_back({u, v, h1 * root_m * overlap / static_cast<double>(slope.b)});
      }
    }
  }
  return terms;
}

Warp warp_from_path(const std::vector<std::pair<int, int>>& path) {
  if (path.size() < 2 || path.front() != std::pair<int, int>(0, 0)) {
    throw std::invalid_argument("warp_from_path: path must start at (0, 0) and have 2+ nodes");
  }
  const int n = path.back().first + 1;
  Eigen::VectorXd g(n);
  for (std::size_t p = 1; p < path.size(); ++p) {
    const auto [i0, j0] = path[p - 1];
    const auto [i1, j1] = path[p];
    if (i1 <= i0 || j1 <= j0) {
      throw std::invalid_argument("warp_from_path: path must be strictly increasing");
    }
    for (int i = i0; i <= i1; ++i) {
      g[i] = j0 + static_cast<double>(i - i0) * (j1 - j0) / (i1 - i0);
    }
  }
  return Warp(std::move(g), path.back().second + 1);
}

DpResult elastic_dp_gram(const RowMatrix& gram, double q1_norm2, double q2_norm2,
                         const DpOptions& options) {
  if (gram.rows() < 1 || gram.cols() < 1) {
    throw std::invalid_argument("elastic_dp: features need at least 2 frames on each side");
  }
  const int n = static_cast<int>(gram.rows()) + 1;
  const int m = static_cast<int>(gram.cols()) + 1;
  if (!gram.allFinite() || !std::isfinite(q1_norm2) || !std::isfinite(q2_norm2)) {
    throw std::invalid_argument("elastic_dp: non-finite feature values");
  }
  const std::vector<Slope> slopes = slope_neighbourhood(options.neighbourhood);
  const Window window = options.window.lo.empty() ? full_window(n, m) : options.window;
  validate_window(window, n, m);

  std::vector<std::vector<StencilTerm>> stencils;
  stencils.reserve(slopes.size());
  int max_a = 1;
  for (const Slope& s : slopes) {
    stencils.push_back(slope_stencil(s, n, m));
    max_a = std::max(max_a, s.a);
  }

  // Rolling buffer of the last max_a + 1 rows of energies (full width, -inf outside windows).
  const int rows = max_a + 1;
  std::vector<double> energy(static_cast<std::size_t>(rows) * m, kNegInf);
  auto row_of = [&](int i) { return energy.data() + static_cast<std::size_t>(i % rows) * m; };
  // One byte of back-pointer per window cell.
  std::vector<std::int64_t> offset(n + 1, 0);
  for (int i = 0; i < n; ++i) offset[i + 1] = offset[i] + (window.hi[i] - window.lo[i] + 1);
  std::vector<std::uint8_t> back(static_cast<std::size_t>(offset[n]), kNoPredecessor);
  std::vector<double> candidate(m);

  row_of(0)[0] = 0.0;
  for (int i = 1; i < n; ++i) {
    double* cur = row_of(i);
    std::fill(cur, cur + m, kNegInf);
    const int lo = window.lo[i];
    const int hi = window.hi[i];
    std::uint8_t* bp = back.data() + offset[i] - lo;
    for (std::size_t s = 0; s < slopes.size(); ++s) {
      const int a = slopes[s].a;
      const int b = slopes[s].b;
      if (i - a < 0) continue;
      const int k = i - a;
      const int j_begin = std::max(lo, window.lo[k] + b);
      const int j_end = std::min(hi, window.hi[k] + b);  // inclusive
      if (j_begin > j_end) continue;
      const double* prev = row_of(k);
      double* cand = candidate.data();
      for (int j = j_begin; j <= j_end; ++j) cand[j] = prev[j - b];
      for (const StencilTerm& t : stencils[s]) {
        const double* g = gram.data() + static_cast<std::size_t>(k + t.u) * gram.cols() + t.v - b;
        const double w = t.weight;
        for (int j = j_begin; j <= j_end; ++j) cand[j] += w * g[j];
      }
      for (int j = j_begin; j <= j_end; ++j) {
        if (cand[j] > cur[j]) {
          cur[j] = cand[j];
          bp[j] = static_cast<std::uint8_t>(s);
        }
      }
    }
  }

  const double best = row_of(n - 1)[m - 1];
  if (best == kNegInf) {
    throw std::invalid_argument("elastic_dp: no path from (0, 0) to (" + std::to_string(n - 1) +
                                ", " + std::to_string(m - 1) +
                                ") within the window and neighbourhood " +
                                std::to_string(options.neighbourhood) +
                                " (frame counts too different or window too narrow)");
  }
  DpResult result;
  int i = n - 1;
  int j = m - 1;
  result.path.emplace_back(i, j);
  while (i > 0 || j > 0) {
    const std::uint8_t s = back[offset[i] + j - window.lo[i]];
    if (s == kNoPredecessor) throw std::logic_error("elastic_dp: broken back-pointer chain");
    i -= slopes[s].a;
    j -= slopes[s].b;
    result.path.emplace_back(i, j);
  }
  std::reverse(result.path.begin(), result.path.end());
  result.warp = warp_from_path(result.path);
  result.energy = std::max(0.0, q1_norm2 + q2_norm2 - 2.0 * best);
  result.cells = offset[n] - offset[1];
  return result;
}

DpResult elastic_dp(const RowMatrix& q1, const RowMatrix& q2, const DpOptions& options) {
  if (q1.cols() != q2.cols()) {
    throw std::invalid_argument("elastic_dp: features have " + std::to_string(q1.cols()) + " and " +
                                std::to_string(q2.cols()) + " columns");
  }
  if (q1.cols() == 0) throw std::invalid_argument("elastic_dp: features have zero columns");
  if (q1.rows() < 1 || q2.rows() < 1) {
    throw std::invalid_argument("elastic_dp: features need at least 2 frames on each side");
  }
  if (!q1.allFinite() || !q2.allFinite()) {
    throw std::invalid_argument("elastic_dp: non-finite feature values");
  }
  const RowMatrix gram = q1 * q2.transpose();
  const double q1n = q1.squaredNorm() / static_cast<double>(q1.rows());
  const double q2n = q2.squaredNorm() / static_cast<double>(q2.rows());
  return elastic_dp_gram(gram, q1n, q2n, options);
}

}  // namespace motion_align
