#include "motion_align/keyframes.hpp"
#include "internal/median.hpp"
#include "internal/smoothing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace motion_align {
using internal::median_in_place;
using internal::resolved_smoothing;
using internal::savitzky_golay;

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

// Elevations (K x J, a column per joint) smoothed by the keyframes' Savitzky-Golay window.
RowMatrix smoothed_elevations(const RowMatrix& z_raw, int smoothing) {
  const int k_frames = static_cast<int>(z_raw.rows());
  if (k_frames < 3) throw std::invalid_argument("keyframes: needs at least 3 frames");
  if (!z_raw.allFinite()) throw std::invalid_argument("keyframes: non-finite elevation");
  if (smoothing < -1) throw std::invalid_argument("smoothing must be >= 0, or -1 for automatic");
  const int half = resolved_smoothing(smoothing, k_frames, 50.0, 1);
  return half == 0 ? z_raw : savitzky_golay(z_raw, half, 2);
}

Eigen::VectorXd smoothed_elevation(const Eigen::VectorXd& z_raw, int smoothing) {
  return smoothed_elevations(z_raw, smoothing).col(0);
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
                                                     double value_range,
                                                     const ExtremaMatchOptions& options) {
  if (!(std::isfinite(value_range) && value_range > 0)) {
    throw std::invalid_argument("match_extrema: value_range must be positive");
  }
  if (!(options.time_weight >= 0 && options.skip >= 0 && options.context >= 0)) {
    throw std::invalid_argument("match_extrema: costs and context must be >= 0");
  }
  const long n = static_cast<long>(reference.size()), m = static_cast<long>(target.size());
  const double inf = std::numeric_limits<double>::infinity();
  const double tn = std::max(reference_frames - 1, 1), tm = std::max(target_frames - 1, 1);
  // The cost of pairing reference extremum i with target extremum j: their values and their
  // neighbours' (the shape of the curve around them), and a weak time term.
  auto pair_cost = [&](long i, long j) {
    double c = options.time_weight * std::abs(reference[i].frame / tn - target[j].frame / tm);
    for (long k = -options.context; k <= options.context; ++k) {
      const bool in_r = i + k >= 0 && i + k < n, in_t = j + k >= 0 && j + k < m;
      const double w = 1.0 / (1.0 + std::abs(static_cast<double>(k)));
      if (in_r && in_t) {
        c += w * std::abs(reference[i + k].value - target[j + k].value) / value_range;
      } else if (in_r != in_t) {
        c += 0.3 * w;
      }
    }
    return c;
  };
  // cost(i, j): best cost of matching the first i reference and first j target extrema.
  RowMatrix cost = RowMatrix::Constant(n + 1, m + 1, inf);
  Eigen::Matrix<char, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> move(n + 1, m + 1);
  move.setZero();
  cost(0, 0) = 0.0;
  for (long i = 0; i <= n; ++i) {
    for (long j = 0; j <= m; ++j) {
      if (i > 0 && cost(i - 1, j) + options.skip < cost(i, j)) {
        cost(i, j) = cost(i - 1, j) + options.skip;
        move(i, j) = 'r';
      }
      if (j > 0 && cost(i, j - 1) + options.skip < cost(i, j)) {
        cost(i, j) = cost(i, j - 1) + options.skip;
        move(i, j) = 't';
      }
      if (i > 0 && j > 0 && reference[i - 1].maximum == target[j - 1].maximum) {
        const double c = cost(i - 1, j - 1) + pair_cost(i - 1, j - 1);
        if (c < cost(i, j)) {
          cost(i, j) = c;
          move(i, j) = 'm';
        }
      }
    }
  }
  std::vector<std::pair<double, double>> pairs;
  for (long i = n, j = m; i > 0 || j > 0;) {
    const char mv = move(i, j);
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
  return pairs;
}

std::vector<KeyframePair> match_elevations(const Eigen::MatrixXd& reference,
                                           const Eigen::MatrixXd& target, double swing,
                                           int smoothing, const ExtremaMatchOptions& options) {
  if (reference.cols() != target.cols() || reference.cols() == 0) {
    throw std::invalid_argument("keyframes: one elevation per joint on each side needed");
  }
  if (!(std::isfinite(swing) && swing > 0 && swing <= 1)) {
    throw std::invalid_argument("keyframes: swing must be in (0, 1]");
  }
  const int n = static_cast<int>(reference.rows()), m = static_cast<int>(target.rows());
  // Each joint's matched extrema.
  std::vector<std::vector<std::pair<double, double>>> per_joint;
  const RowMatrix sr = smoothed_elevations(reference, smoothing);
  const RowMatrix st = smoothed_elevations(target, smoothing);
  for (Eigen::Index j = 0; j < reference.cols(); ++j) {
    const Eigen::VectorXd zr = sr.col(j), zt = st.col(j);
    const double range =
        std::max(zr.maxCoeff(), zt.maxCoeff()) - std::min(zr.minCoeff(), zt.minCoeff());
    if (!(range > 0)) continue;
    auto pairs = match_extrema(elevation_extrema(zr, swing * range, 0),
                               elevation_extrema(zt, swing * range, 0), n, m, range, options);
    if (!pairs.empty()) per_joint.push_back(std::move(pairs));
  }
  if (per_joint.empty()) return {};
  // Support: the joints whose own pairs, read as a warp (linear between them, through (0, 0)
  // and (N-1, M-1)), pass near each pair (itself included). Different joints peak at different
  // times, so their extrema rarely coincide, but on one motion their warps agree.
  const double radius_r = std::max(2.0, 0.03 * (n - 1)), radius_t = std::max(2.0, 0.03 * (m - 1));
  std::vector<std::vector<double>> xs(per_joint.size()), ys(per_joint.size());
  for (std::size_t b = 0; b < per_joint.size(); ++b) {
    xs[b].push_back(0.0);
    ys[b].push_back(0.0);
    for (const auto& [r, t] : per_joint[b]) {
      if (r > xs[b].back() && t > ys[b].back() && r < n - 1 && t < m - 1) {
        xs[b].push_back(r);
        ys[b].push_back(t);
      }
    }
    xs[b].push_back(n - 1.0);
    ys[b].push_back(m - 1.0);
  }
  auto interpolate = [](const std::vector<double>& x, const std::vector<double>& y, double v) {
    const std::size_t k =
        std::min<std::size_t>(std::upper_bound(x.begin(), x.end(), v) - x.begin(), x.size() - 1);
    const std::size_t k0 = k == 0 ? 0 : k - 1;
    const double u = x[k] > x[k0] ? (v - x[k0]) / (x[k] - x[k0]) : 0.0;
    return y[k0] + u * (y[k] - y[k0]);
  };
  // Near on both sides (so that swapping the motions swaps nothing else).
  auto near = [&](std::size_t b, double r, double t) {
    return std::abs(interpolate(xs[b], ys[b], r) - t) <= radius_t &&
           std::abs(interpolate(ys[b], xs[b], t) - r) <= radius_r;
  };
  struct Candidate {
    double r, t, support;
  };
  std::vector<Candidate> candidates;
  for (std::size_t a = 0; a < per_joint.size(); ++a) {
    for (const auto& [r, t] : per_joint[a]) {
      double support = 1.0;
      for (std::size_t b = 0; b < per_joint.size(); ++b) {
        if (b != a && near(b, r, t)) support += 1.0;
      }
      const bool interior = r > 0.5 && r < n - 1.5 && t > 0.5 && t < m - 1.5;
      if (interior) candidates.push_back({r, t, support});
    }
  }
  // With three joints or more, pairs no other joint agrees with count little (they fill gaps
  // between agreed ones), and without any agreed pair the extrema say nothing.
  if (candidates.empty()) return {};
  const bool voting = per_joint.size() >= 3;
  if (voting) {
    const bool any_agreed = std::any_of(candidates.begin(), candidates.end(),
                                        [](const Candidate& c) { return c.support >= 2; });
    if (!any_agreed) return {};
  }
  // Equal totals are common (supports are counts): the pair nearer the diagonal wins, which
  // reads the same whichever motion is the reference.
  auto weight = [&](const Candidate& c) {
    const double off_diagonal = std::abs(c.r / std::max(n - 1, 1) - c.t / std::max(m - 1, 1));
    return (voting ? c.support - 0.9 : c.support) - 1e-3 * off_diagonal;
  };
  // The strictly increasing chain (a frame apart on both sides) of greatest total support.
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    return x.r < y.r || (x.r == y.r && x.t < y.t);
  });
  const std::size_t count = candidates.size();
  std::vector<double> best(count);
  std::vector<long> previous(count, -1);
  for (std::size_t i = 0; i < count; ++i) {
    const double w = weight(candidates[i]);
    const double r = candidates[i].r, t = candidates[i].t;
    double from = 0.0;
    for (std::size_t k = 0; k < i && candidates[k].r <= r - 1; ++k) {
      if (candidates[k].t <= t - 1 && best[k] > from) {
        from = best[k];
        previous[i] = static_cast<long>(k);
      }
    }
    best[i] = from + w;
  }
  std::vector<KeyframePair> chain;
  const double joints = static_cast<double>(per_joint.size());
  for (long i = std::max_element(best.begin(), best.end()) - best.begin(); i >= 0;
       i = previous[i]) {
    chain.push_back({candidates[i].r, candidates[i].t, candidates[i].support / joints});
  }
  std::reverse(chain.begin(), chain.end());
  return chain;
}

std::vector<int> moving_joints(const Motion& motion, int count, double max_correlation,
                               double min_range) {
  const int joints = motion.joints();
  if (joints == 0 || motion.frames() == 0) {
    throw std::invalid_argument("moving_joints: the motion has no joints or frames");
  }
  Eigen::MatrixXd z(motion.frames(), joints);
  for (int j = 0; j < joints; ++j) z.col(j) = motion.positions.col(3 * j + 2);
  const Eigen::VectorXd range = (z.colwise().maxCoeff() - z.colwise().minCoeff()).transpose();
  z.rowwise() -= z.colwise().mean();
  std::vector<int> order(joints);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return range[a] > range[b]; });
  std::vector<int> chosen;
  for (int j : order) {
    if (static_cast<int>(chosen.size()) >= std::max(count, 1)) break;
    if (!chosen.empty() && !(range[j] >= min_range * range[order[0]])) break;
    const bool alike = std::any_of(chosen.begin(), chosen.end(), [&](int c) {
      const double norms = z.col(j).norm() * z.col(c).norm();
      return norms > 0 && std::abs(z.col(j).dot(z.col(c))) > max_correlation * norms;
    });
    if (!alike) chosen.push_back(j);
  }
  return chosen;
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
