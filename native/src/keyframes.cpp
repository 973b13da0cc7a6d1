#include "motion_align/keyframes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "median.hpp"
#include "motion_align/features.hpp"

namespace motion_align {
namespace {

// Parabolic refinement of an extremum at interior frame k.
double refine(const Eigen::VectorXd& z, int k) {
  if (k <= 0 || k >= z.size() - 1) return k;
  const double a = z[k - 1], b = z[k], c = z[k + 1];
  const double curvature = a - 2 * b + c;
  if (std::abs(curvature) < 1e-300) return k;
  return k + std::clamp(0.5 * (a - c) / curvature, -0.5, 0.5);
}

// Keeps the correspondences that are strictly inside the grid and at least one frame after the
// previous kept one on both sides.
std::vector<std::pair<double, double>> filter_keyframes(
    const std::vector<std::pair<double, double>>& candidates, int reference_frames,
    int target_frames) {
  std::vector<std::pair<double, double>> out;
  for (const auto& [rm, tm] : candidates) {
    const bool interior =
        rm > 0.5 && rm < reference_frames - 1.5 && tm > 0.5 && tm < target_frames - 1.5;
    const bool after = out.empty() || (rm >= out.back().first + 1 && tm >= out.back().second + 1);
    if (interior && after) out.emplace_back(rm, tm);
  }
  return out;
}

Eigen::VectorXd smoothed_elevation(const Eigen::VectorXd& z_raw, int smoothing) {
  const int k_frames = static_cast<int>(z_raw.size());
  if (k_frames < 3) throw std::invalid_argument("keyframes: needs at least 3 frames");
  if (!z_raw.allFinite()) throw std::invalid_argument("keyframes: non-finite elevation");
  if (smoothing < -1) throw std::invalid_argument("smoothing must be >= 0, or -1 for automatic");
  const RowMatrix smoothed =
      savitzky_golay(z_raw, resolved_smoothing(smoothing, k_frames, 50.0, 1), 2);
  return smoothed.col(0);
}

}  // namespace

std::vector<Extremum> elevation_extrema(const Eigen::VectorXd& z_raw, double swing, int smoothing) {
  if (!(std::isfinite(swing) && swing > 0)) {
    throw std::invalid_argument("keyframes: swing must be positive");
  }
  const Eigen::VectorXd z = smoothed_elevation(z_raw, smoothing);
  const int k_frames = static_cast<int>(z.size());
  std::vector<Extremum> out;
  int trend = 0;  // +1 rising (tracking a maximum), -1 falling (tracking a minimum)
  int hi = 0, lo = 0;
  for (int k = 1; k < k_frames; ++k) {
    if (trend == 0) {
      if (z[k] > z[hi]) hi = k;
      if (z[k] < z[lo]) lo = k;
      if (z[k] - z[lo] >= swing && lo < k) {
        out.push_back({refine(z, lo), z[lo], false});
        trend = +1;
        hi = k;
      } else if (z[hi] - z[k] >= swing && hi < k) {
        out.push_back({refine(z, hi), z[hi], true});
        trend = -1;
        lo = k;
      }
    } else if (trend > 0) {
      if (z[k] > z[hi]) {
        hi = k;
      } else if (z[hi] - z[k] >= swing) {
        out.push_back({refine(z, hi), z[hi], true});
        trend = -1;
        lo = k;
      }
    } else {
      if (z[k] < z[lo]) {
        lo = k;
      } else if (z[k] - z[lo] >= swing) {
        out.push_back({refine(z, lo), z[lo], false});
        trend = +1;
        hi = k;
      }
    }
  }
  return out;
}

std::vector<std::pair<double, double>> match_extrema(const std::vector<Extremum>& reference,
                                                     const std::vector<Extremum>& target,
                                                     int reference_frames, int target_frames,
                                                     double value_range, double skip) {
  const std::size_t n = reference.size(), m = target.size();
  const double inf = std::numeric_limits<double>::infinity();
  const double vr = value_range > 0 ? value_range : 1.0;
  // cost[i][j]: best cost of matching the first i reference and first j target extrema.
  std::vector<std::vector<double>> cost(n + 1, std::vector<double>(m + 1, inf));
  std::vector<std::vector<char>> move(n + 1, std::vector<char>(m + 1, 0));
  cost[0][0] = 0.0;
  for (std::size_t i = 0; i <= n; ++i) {
    for (std::size_t j = 0; j <= m; ++j) {
      if (i > 0 && cost[i - 1][j] + skip < cost[i][j]) {
        cost[i][j] = cost[i - 1][j] + skip;
        move[i][j] = 'r';
      }
      if (j > 0 && cost[i][j - 1] + skip < cost[i][j]) {
        cost[i][j] = cost[i][j - 1] + skip;
        move[i][j] = 't';
      }
      if (i > 0 && j > 0 && reference[i - 1].maximum == target[j - 1].maximum) {
        const double pair = std::abs(reference[i - 1].frame / (reference_frames - 1) -
                                     target[j - 1].frame / (target_frames - 1)) +
                            std::abs(reference[i - 1].value - target[j - 1].value) / vr;
        if (cost[i - 1][j - 1] + pair < cost[i][j]) {
          cost[i][j] = cost[i - 1][j - 1] + pair;
          move[i][j] = 'm';
        }
      }
    }
  }
  std::vector<std::pair<double, double>> pairs;
  for (std::size_t i = n, j = m; i > 0 || j > 0;) {
    const char mv = move[i][j];
    if (mv == 'm') {
      pairs.emplace_back(reference[i - 1].frame, target[j - 1].frame);
      --i;
      --j;
    } else if (mv == 'r') {
      --i;
    } else {
      --j;
    }
  }
  std::reverse(pairs.begin(), pairs.end());
  return filter_keyframes(pairs, reference_frames, target_frames);
}

std::array<double, 3> elevation_events(const Eigen::VectorXd& z_raw, int smoothing) {
  const Eigen::VectorXd z = smoothed_elevation(z_raw, smoothing);
  const int k_frames = static_cast<int>(z.size());
  // prefix[k]: first argmax of z[0..k]; suffix[k]: first argmax of z[k..K-1].
  std::vector<int> prefix(k_frames), suffix(k_frames);
  prefix[0] = 0;
  for (int k = 1; k < k_frames; ++k) prefix[k] = z[k] > z[prefix[k - 1]] ? k : prefix[k - 1];
  suffix[k_frames - 1] = k_frames - 1;
  for (int k = k_frames - 2; k >= 0; --k) suffix[k] = z[k] >= z[suffix[k + 1]] ? k : suffix[k + 1];
  int best = 1;
  double best_score = -std::numeric_limits<double>::infinity();
  for (int k = 1; k + 1 < k_frames; ++k) {
    const double score = z[prefix[k - 1]] + z[suffix[k + 1]] - 2 * z[k];
    if (score > best_score) {
      best_score = score;
      best = k;
    }
  }
  return {refine(z, prefix[best - 1]), refine(z, best), refine(z, suffix[best + 1])};
}

std::vector<std::pair<double, double>> match_keyframes(
    const std::vector<std::array<double, 3>>& reference_events,
    const std::vector<std::array<double, 3>>& target_events, int reference_frames,
    int target_frames) {
  if (reference_events.size() != target_events.size() || reference_events.empty()) {
    throw std::invalid_argument("keyframes: one set of events per joint on each side needed");
  }
  std::vector<std::pair<double, double>> candidates;
  for (int e = 0; e < 3; ++e) {
    std::vector<double> r, t;
    for (std::size_t j = 0; j < reference_events.size(); ++j) {
      r.push_back(reference_events[j][e]);
      t.push_back(target_events[j][e]);
    }
    candidates.emplace_back(median_in_place(r), median_in_place(t));
  }
  return filter_keyframes(candidates, reference_frames, target_frames);
}

Warp keyframe_warp(const std::vector<std::pair<double, double>>& correspondences,
                   int reference_frames, int target_frames) {
  std::vector<double> x{0.0}, y{0.0};
  for (const auto& [r, t] : correspondences) {
    if (!(r > x.back() && t > y.back() && r < reference_frames - 1 && t < target_frames - 1)) {
      throw std::invalid_argument(
          "keyframe_warp: correspondences must increase strictly inside "
          "the grid");
    }
    x.push_back(r);
    y.push_back(t);
  }
  x.push_back(reference_frames - 1);
  y.push_back(target_frames - 1);
  Eigen::VectorXd g(reference_frames);
  std::size_t seg = 0;
  for (int k = 0; k < reference_frames; ++k) {
    while (seg + 2 < x.size() && x[seg + 1] <= k) ++seg;
    g[k] = y[seg] + (k - x[seg]) * (y[seg + 1] - y[seg]) / (x[seg + 1] - x[seg]);
  }
  g[0] = 0.0;
  g[reference_frames - 1] = target_frames - 1;
  return Warp(std::move(g), target_frames);
}

}  // namespace motion_align
