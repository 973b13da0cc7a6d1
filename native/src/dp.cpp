#include "motion_align/dp.hpp"
#include "internal/banded.hpp"
#include "internal/cross.hpp"
#include "internal/kernel.hpp"
#include "internal/parallel.hpp"
#include "internal/stencil.hpp"
#include "internal/windows.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace motion_align {
using internal::anchored_window;
using internal::band_view;
using internal::banded_layout;
using internal::BandedMatrix;
using internal::DpCost;
using internal::full_gram_view;
using internal::full_view;
using internal::GridView;
using internal::parallel_for;
using internal::run_kernel;
using internal::slope_stencil;
using internal::Solution;
using internal::StencilTerm;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string no_path_message(int n, int m, int size, const char* where) {
  return "dp: no path from (0, 0) to (" + std::to_string(n - 1) + ", " + std::to_string(m - 1) +
         ")" + where + " with neighbourhood " + std::to_string(size) +
         ": the frame counts differ by more than the steepest slope allows, or the window or "
         "anchors are too narrow";
}

// Rounded, validated anchors.
std::vector<std::pair<int, int>> integer_anchors(const DpOptions& options, int n, int m) {
  std::vector<std::pair<int, int>> out;
  for (std::size_t r = 0; r < options.anchors.size(); ++r) {
    const auto [x, y] = options.anchors[r];
    const std::string which =
        "anchor " + std::to_string(r) + " (" + std::to_string(x) + ", " + std::to_string(y) + ")";
    if (!std::isfinite(x) || !std::isfinite(y)) {
      throw std::invalid_argument(which + " is not finite");
    }
    const int i = static_cast<int>(std::lround(x));
    const int j = static_cast<int>(std::lround(y));
    if (i <= 0 || i >= n - 1 || j <= 0 || j >= m - 1) {
      throw std::invalid_argument(which + " must lie strictly inside the grid (0, " +
                                  std::to_string(n - 1) + ") x (0, " + std::to_string(m - 1) + ")");
    }
    if (!out.empty() && (i <= out.back().first || j <= out.back().second)) {
      throw std::invalid_argument(which +
                                  " is out of order: anchors must increase strictly in "
                                  "both frames");
    }
    out.emplace_back(i, j);
  }
  return out;
}

// The prior's slope dgamma/dt (in unit time) on each of the n - 1 reference intervals: a
// constant rate (target frames per reference frame), else from its samples (n fractional target
// frames, strictly increasing from 0 to m - 1), or 1 everywhere.
Eigen::VectorXd prior_slopes(const DpTerms& terms, int n, int m) {
  const std::vector<double>& prior = terms.slope_prior;
  if (terms.prior_rate > 0) {
    return Eigen::VectorXd::Constant(n - 1, terms.prior_rate * (n - 1.0) / (m - 1.0));
  }
  Eigen::VectorXd p = Eigen::VectorXd::Ones(n - 1);
  if (prior.empty()) return p;
  if (static_cast<int>(prior.size()) != n) {
    throw std::invalid_argument("slope_prior needs one target frame per reference frame (" +
                                std::to_string(n) + "), got " + std::to_string(prior.size()));
  }
  const double scale = (n - 1.0) / (m - 1.0);
  for (int i = 0; i + 1 < n; ++i) {
    const double d = prior[i + 1] - prior[i];
    if (!(std::isfinite(d) && d > 0)) {
      throw std::invalid_argument("slope_prior must increase strictly (at reference frame " +
                                  std::to_string(i) + ")");
    }
    p[i] = d * scale;
  }
  return p;
}

// int (sqrt(gamma') - sqrt(p'))^2 dt along a path on an n x m grid, p the prior.
double path_penalty(const std::vector<std::pair<int, int>>& path, int n, int m,
                    const DpTerms& terms) {
  const double h1 = 1.0 / (n - 1), h2 = 1.0 / (m - 1);
  const Eigen::VectorXd p = prior_slopes(terms, n, m);
  double total = 0.0;
  for (std::size_t q = 1; q < path.size(); ++q) {
    const int i0 = path[q - 1].first, i1 = path[q].first;
    const double slope = (path[q].second - path[q - 1].second) * h2 / ((i1 - i0) * h1);
    for (int i = i0; i < i1; ++i) {
      const double d = std::sqrt(slope) - std::sqrt(p[i]);
      total += h1 * d * d;
    }
  }
  return total;
}

// `whole` views the (n-1) x (m-1) scores; `sub(i0, j0, sn, sm)` views a sub-grid of them.
// `energy_scale` is the unit of the slope penalty.
template <typename SubView>
Solution run_dp(const GridView& whole, SubView&& sub, DpCost cost, const DpOptions& options,
                const DpTerms& terms, double energy_scale, const internal::FreeEnds& ends = {}) {
  const int n = whole.n;
  const int m = whole.m;
  const std::vector<Slope> slopes = slope_neighbourhood(options.neighbourhood);
  if (!options.window.lo.empty() || !options.window.hi.empty()) {
    validate_window(options.window, n, m);
  }
  std::string error;
  if (!options.IsValid(&error) || !terms.IsValid(&error)) throw std::invalid_argument(error);
  const double h1 = 1.0 / (n - 1);
  const double h2 = 1.0 / (m - 1);
  std::vector<std::vector<StencilTerm>> stencils;
  for (const Slope& s : slopes) stencils.push_back(slope_stencil(s, h1, h2, cost));
  // The slope penalty; the score is the cross term (elastic: energy = S - 2 cross) or minus the
  // cost.
  internal::SlopePenalty penalty;
  Eigen::VectorXd r1, r2;
  if (terms.slope_penalty > 0) {
    penalty.weight = (cost == DpCost::Frame ? 1.0 : 0.5) * terms.slope_penalty * energy_scale;
    for (const Slope& s : slopes) {
      penalty.slope.push_back((s.b * h2) / (s.a * h1));
      penalty.root.push_back(std::sqrt(penalty.slope.back()));
      penalty.span.push_back(s.a * h1);
    }
    const Eigen::VectorXd p = prior_slopes(terms, n, m);
    r1 = r2 = Eigen::VectorXd::Zero(n);
    for (int i = 1; i < n; ++i) {
      r1[i] = r1[i - 1] + h1 * std::sqrt(p[i - 1]);
      r2[i] = r2[i - 1] + h1 * p[i - 1];
    }
    penalty.r1 = r1.data();
    penalty.r2 = r2.data();
  }
  // Sync points: their window (which validates and names them); hard ones only split the grid
  // into independent sub-grids between them, as tolerance 0 does for the corridor's anchors.
  const bool sync = !options.anchor_tolerances.empty() && !options.anchors.empty();
  std::vector<std::pair<int, int>> anchors;
  Window sync_win;
  std::vector<int> sync_rows;
  bool split = false;
  if (sync) {
    sync_win = internal::sync_window(
        options.anchors, options.anchor_tolerances, n, m, options.neighbourhood,
        options.window.lo.empty() ? full_window(n, m) : options.window, &sync_rows);
    split = std::all_of(options.anchor_tolerances.begin(), options.anchor_tolerances.end(),
                        [](double t) { return t == 0.0; });
    if (split) {
      for (int r : sync_rows) anchors.emplace_back(r, sync_win.lo[r]);
    }
  } else {
    anchors = integer_anchors(options, n, m);
    split = !anchors.empty() && options.tolerance == 0;
  }

  Solution out;
  out.best = 0.0;
  if (options.keep_energy_field) out.field = RowMatrix::Constant(n, m, kNaN);
  double* field = options.keep_energy_field ? out.field.data() : nullptr;

  if (!split) {
    Window window = options.window.lo.empty() ? full_window(n, m) : options.window;
    std::vector<int> must_rows;
    if (sync) {
      window = std::move(sync_win);
      must_rows = sync_rows;
    } else if (!anchors.empty()) {
      window = anchored_window(options.anchors, options.tolerance, options.spread, n, m, window);
      if (terms.anchor_nodes) {
        for (const auto& a : anchors) must_rows.push_back(a.first);
      }
    }
    const Solution k = run_kernel(whole, slopes, stencils, window, field, m, must_rows, ends,
                                  penalty, options.threads);
    if (k.path.empty()) {
      throw std::invalid_argument(no_path_message(n, m, options.neighbourhood, ""));
    }
    out.best = k.best;
    out.path = k.path;
    out.cells = k.cells;
    out.window = std::move(window);
    return out;
  }

  // Tolerance 0: independent sub-grids between consecutive anchors.
  std::vector<std::pair<int, int>> nodes{{0, 0}};
  nodes.insert(nodes.end(), anchors.begin(), anchors.end());
  nodes.emplace_back(n - 1, m - 1);
  const int segments = static_cast<int>(nodes.size()) - 1;
  std::vector<Solution> parts(segments);
  parallel_for(segments, options.threads, [&](int s) {
    const auto [i0, j0] = nodes[s];
    const auto [i1, j1] = nodes[s + 1];
    const int sn = i1 - i0 + 1;
    const int sm = j1 - j0 + 1;
    Window w = full_window(sn, sm);
    if (!options.window.lo.empty()) {
      for (int i = 0; i < sn; ++i) {
        w.lo[i] = std::clamp(options.window.lo[i0 + i] - j0, 0, sm - 1);
        w.hi[i] = std::clamp(options.window.hi[i0 + i] - j0, 0, sm - 1);
      }
      if (w.lo[0] != 0 || w.hi[sn - 1] != sm - 1) {
        throw std::invalid_argument("anchor (" + std::to_string(i1) + ", " + std::to_string(j1) +
                                    ") lies outside the window");
      }
    }
    internal::SlopePenalty local = penalty;  // the sub-grid's rows count from i0
    if (local.weight != 0.0) {
      local.r1 += i0;
      local.r2 += i0;
    }
    parts[s] = run_kernel(sub(i0, j0, sn, sm), slopes, stencils, w,
                          field ? field + i0 * m + j0 : nullptr, m, {}, {}, local);
    if (parts[s].path.empty()) {
      throw std::invalid_argument(
          no_path_message(sn, sm, options.neighbourhood,
                          (" between anchors (" + std::to_string(i0) + ", " + std::to_string(j0) +
                           ") and (" + std::to_string(i1) + ", " + std::to_string(j1) + ")")
                              .c_str()));
    }
  });
  out.path.emplace_back(0, 0);
  double offset = 0.0;
  for (int s = 0; s < segments; ++s) {
    const auto [i0, j0] = nodes[s];
    const auto [i1, j1] = nodes[s + 1];
    for (std::size_t p = 1; p < parts[s].path.size(); ++p) {
      out.path.emplace_back(parts[s].path[p].first + i0, parts[s].path[p].second + j0);
    }
    if (field && s > 0) out.field.block(i0, j0, i1 - i0 + 1, j1 - j0 + 1).array() += offset;
    offset += parts[s].best;
    out.cells += parts[s].cells;
  }
  out.best = offset;
  return out;
}

void require_finite(const RowMatrix& a, const char* what) {
  // In memory order: Eigen's allFinite() walks column by column, across the rows of a row-major
  // matrix (5 % of a 1000 x 1000 alignment on its cross-Gram matrix).
  if (!Eigen::Map<const Eigen::ArrayXd>(a.data(), a.size()).allFinite()) {
    throw std::invalid_argument(std::string(what) + ": non-finite values");
  }
}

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

namespace {

/// Prefix sums of h |q|^2 over the nodes (size: intervals + 1, first 0).
Eigen::VectorXd norm_prefix(const Eigen::VectorXd& norm2, double h) {
  Eigen::VectorXd p = Eigen::VectorXd::Zero(norm2.size() + 1);
  for (Eigen::Index k = 0; k < norm2.size(); ++k) p[k + 1] = p[k] + h * norm2[k];
  return p;
}

/// The options' free ends for the kernel (prefix sums kept alive by the caller); checks that
/// they go with the rest of the options.
internal::FreeEnds free_ends_of(const DpOptions& options, const DpTerms& terms,
                                const Eigen::VectorXd& p1, const Eigen::VectorXd& p2) {
  internal::FreeEnds e;
  if (!terms.free_ends()) return e;
  if (!options.anchors.empty())
    throw std::invalid_argument("elastic_dp: free ends do not go with anchors");
  if (options.keep_energy_field)
    throw std::invalid_argument("elastic_dp: free ends do not keep an energy field");
  if (terms.features_on_frames)
    throw std::invalid_argument("elastic_dp: free ends need features on frame intervals");
  e.target_start = terms.free_target_start;
  e.target_end = terms.free_target_end;
  e.reference_start = terms.free_reference_start;
  e.reference_end = terms.free_reference_end;
  e.tau = terms.free_end_weight;
  e.p1 = p1.data();
  e.p2 = p2.data();
  return e;
}

DpResult finish_elastic(Solution s, const Eigen::VectorXd& q1_norm2,
                        const Eigen::VectorXd& q2_norm2, int n, int m, bool keep_field,
                        const DpTerms& terms) {
  const double h1 = 1.0 / (n - 1);
  const double h2 = 1.0 / (m - 1);
  DpResult r;
  r.energy_scale = h1 * q1_norm2.sum() + h2 * q2_norm2.sum();
  r.path = std::move(s.path);
  // The kernel's best is cross - penalty / 2: the cross term alone gives the data energy.
  r.regularization = terms.slope_penalty * r.energy_scale * path_penalty(r.path, n, m, terms);
  s.best += 0.5 * r.regularization;
  r.energy = std::max(0.0, r.energy_scale - 2.0 * s.best);
  r.reference_range = {r.path.front().first, r.path.back().first};
  r.target_range = {r.path.front().second, r.path.back().second};
  if (terms.free_ends()) {
    // The matched parts only: S over them, cross = best + tau S.
    const Eigen::VectorXd p1 = norm_prefix(q1_norm2, h1), p2 = norm_prefix(q2_norm2, h2);
    const double matched = p1[r.reference_range.second] - p1[r.reference_range.first] +
                           p2[r.target_range.second] - p2[r.target_range.first];
    const double cross = s.best + terms.free_end_weight * matched;
    r.energy_scale = matched;
    r.energy = std::max(0.0, matched - 2.0 * cross);
    std::vector<std::pair<int, int>> local = r.path;
    for (auto& [a, b] : local) {
      a -= r.reference_range.first;
      b -= r.target_range.first;
    }
    r.warp = warp_from_path(local);
  } else {
    r.warp = warp_from_path(r.path);
  }
  r.cells = s.cells;
  r.window = std::move(s.window);
  if (keep_field) {
    // Energy of the best path to (i, j): |q1|^2 on [0, t_i] + |q2|^2 on [0, s_j] - 2 cross.
    Eigen::VectorXd p1 = Eigen::VectorXd::Zero(n), p2 = Eigen::VectorXd::Zero(m);
    for (int i = 1; i < n; ++i) p1[i] = p1[i - 1] + h1 * q1_norm2[i - 1];
    for (int j = 1; j < m; ++j) p2[j] = p2[j - 1] + h2 * q2_norm2[j - 1];
    r.energy_field = std::move(s.field);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < m; ++j) {
        double& e = r.energy_field(i, j);
        if (!std::isnan(e)) e = std::max(0.0, p1[i] + p2[j] - 2.0 * e);
      }
    }
  }
  return r;
}

DpResult finish_frame(Solution s, bool keep_field, double mean_cost, const DpTerms& terms, int n,
                      int m) {
  DpResult r;
  r.energy_scale = mean_cost;
  r.path = std::move(s.path);
  r.regularization = terms.slope_penalty * mean_cost * path_penalty(r.path, n, m, terms);
  s.best += r.regularization;  // the kernel's best is -(cost + penalty) (+ tau L)
  r.reference_range = {r.path.front().first, r.path.back().first};
  r.target_range = {r.path.front().second, r.path.back().second};
  if (terms.free_ends()) {
    // The matched parts only: their cost (best = tau L - cost) and length L.
    const double length = 0.5 * ((r.reference_range.second - r.reference_range.first) / (n - 1.0) +
                                 (r.target_range.second - r.target_range.first) / (m - 1.0));
    r.energy = std::max(0.0, terms.free_end_weight * length - s.best);
    r.energy_scale = mean_cost * length;
    std::vector<std::pair<int, int>> local = r.path;
    for (auto& [a, b] : local) {
      a -= r.reference_range.first;
      b -= r.target_range.first;
    }
    r.warp = warp_from_path(local);
  } else {
    r.energy = std::max(0.0, -s.best);
    r.warp = warp_from_path(r.path);
  }
  r.cells = s.cells;
  r.window = std::move(s.window);
  if (keep_field) r.energy_field = -s.field;
  return r;
}

// Free ends of a frame-cost DP: the matched length (dt + dgamma) / 2 as prefix sums over the
// nodes, rewarded at tau = free_end_weight (the kernel subtracts tau times the measure).
internal::FreeEnds frame_free_ends(const DpOptions& options, const DpTerms& terms,
                                   Eigen::VectorXd& p1, Eigen::VectorXd& p2, int n, int m) {
  internal::FreeEnds e;
  if (!terms.free_ends()) return e;
  if (!options.anchors.empty())
    throw std::invalid_argument("frame_cost_dp: free ends do not go with anchors");
  if (options.keep_energy_field)
    throw std::invalid_argument("frame_cost_dp: free ends do not keep an energy field");
  p1 = Eigen::VectorXd::LinSpaced(n, 0.0, 0.5);
  p2 = Eigen::VectorXd::LinSpaced(m, 0.0, 0.5);
  e.target_start = terms.free_target_start;
  e.target_end = terms.free_target_end;
  e.reference_start = terms.free_reference_start;
  e.reference_end = terms.free_reference_end;
  e.tau = -terms.free_end_weight;
  e.p1 = p1.data();
  e.p2 = p2.data();
  return e;
}

void check_features(const RowMatrix& q1, const RowMatrix& q2) {
  if (q1.cols() != q2.cols()) {
    throw std::invalid_argument("elastic_dp: features have " + std::to_string(q1.cols()) + " and " +
                                std::to_string(q2.cols()) + " columns");
  }
  if (q1.cols() == 0) throw std::invalid_argument("elastic_dp: features have zero columns");
  if (q1.rows() < 1 || q2.rows() < 1) {
    throw std::invalid_argument("elastic_dp: features need at least 2 frames on each side");
  }
  require_finite(q1, "elastic_dp: features");
  require_finite(q2, "elastic_dp: features");
}

}  // namespace

DpResult elastic_dp_gram(const RowMatrix& gram, const Eigen::VectorXd& q1_norm2,
                         const Eigen::VectorXd& q2_norm2, const DpOptions& options,
                         const DpTerms& terms) {
  if (gram.rows() < 1 || gram.cols() < 1) {
    throw std::invalid_argument("elastic_dp: features need at least 2 frames on each side");
  }
  if (q1_norm2.size() != gram.rows() || q2_norm2.size() != gram.cols()) {
    throw std::invalid_argument("elastic_dp: one squared norm per frame interval needed");
  }
  require_finite(gram, "elastic_dp: features");
  if (!q1_norm2.allFinite() || !q2_norm2.allFinite()) {
    throw std::invalid_argument("elastic_dp: features: non-finite values");
  }
  const int n = static_cast<int>(gram.rows()) + 1;
  const int m = static_cast<int>(gram.cols()) + 1;
  const Eigen::VectorXd p1 = norm_prefix(q1_norm2, 1.0 / (n - 1));
  const Eigen::VectorXd p2 = norm_prefix(q2_norm2, 1.0 / (m - 1));
  Solution s = run_dp(
      full_view(gram.data(), gram.cols(), n, m),
      [&](int i0, int j0, int sn, int sm) { return full_gram_view(gram, i0, j0, sn, sm); },
      DpCost::Elastic, options, terms, p1[n - 1] + p2[m - 1], free_ends_of(options, terms, p1, p2));
  return finish_elastic(std::move(s), q1_norm2, q2_norm2, n, m, options.keep_energy_field, terms);
}

namespace {

// Integral of |q|^2 over each frame interval, in units of the interval: |q_k|^2 for features
// constant on intervals, (|Q_k|^2 + Q_k.Q_k+1 + |Q_k+1|^2) / 3 for features linear between frames.
Eigen::VectorXd interval_norms(const RowMatrix& q, bool on_frames) {
  if (!on_frames) return q.rowwise().squaredNorm();
  const Eigen::Index cells = q.rows() - 1;
  Eigen::VectorXd out(cells);
  for (Eigen::Index k = 0; k < cells; ++k) {
    out[k] =
        (q.row(k).squaredNorm() + q.row(k).dot(q.row(k + 1)) + q.row(k + 1).squaredNorm()) / 3.0;
  }
  return out;
}

}  // namespace

DpResult elastic_dp(const RowMatrix& q1, const RowMatrix& q2, const DpOptions& options,
                    const DpTerms& terms) {
  check_features(q1, q2);
  const bool on_frames = terms.features_on_frames;
  if (on_frames && (q1.rows() < 2 || q2.rows() < 2)) {
    throw std::invalid_argument("elastic_dp: features on frames need at least 2 frames each");
  }
  const int n = static_cast<int>(q1.rows()) + (on_frames ? 0 : 1);
  const int m = static_cast<int>(q2.rows()) + (on_frames ? 0 : 1);
  const DpCost cost = on_frames ? DpCost::ElasticFrames : DpCost::Elastic;
  const Eigen::VectorXd norms1 = interval_norms(q1, on_frames);
  const Eigen::VectorXd norms2 = interval_norms(q2, on_frames);
  const Eigen::VectorXd p1 = norm_prefix(norms1, 1.0 / (n - 1));
  const Eigen::VectorXd p2 = norm_prefix(norms2, 1.0 / (m - 1));
  const internal::FreeEnds ends = free_ends_of(options, terms, p1, p2);
  const bool narrow = !options.window.lo.empty() &&
                      window_cells(options.window) < static_cast<std::int64_t>(n) * m / 2;
  if (!narrow) {
    const RowMatrix gram = internal::cross_products(q1, q2, options.threads);
    Solution s = run_dp(
        full_view(gram.data(), gram.cols(), n, m, 0, 0, on_frames),
        [&](int i0, int j0, int sn, int sm) {
          return full_view(gram.data(), gram.cols(), sn, sm, i0, j0, on_frames);
        },
        cost, options, terms, p1[n - 1] + p2[m - 1], ends);
    return finish_elastic(std::move(s), norms1, norms2, n, m, options.keep_energy_field, terms);
  }
  // A narrow window: compute G = q1 q2^T only where the DP reads it (linear memory).
  BandedMatrix band = banded_layout(options.window, options.neighbourhood, n, m, on_frames);
  band.data.resize(band.size());
  const RowMatrix q2t = q2.transpose();
  for (int r = 0; r < band.rows; ++r) {
    const int c0 = band.col_begin[r], width = band.col_end[r] - c0 + 1;
    internal::cross_row(q1, r, q2t, c0, width, band.data.data() + band.offset[r]);
  }
  Solution s = run_dp(
      band_view(band, on_frames),
      [&](int i0, int j0, int sn, int sm) { return band_view(band, on_frames, i0, j0, sn, sm); },
      cost, options, terms, p1[n - 1] + p2[m - 1], ends);
  return finish_elastic(std::move(s), norms1, norms2, n, m, options.keep_energy_field, terms);
}

DpResult frame_cost_dp(const RowMatrix& cost, const DpOptions& options, const DpTerms& terms) {
  if (cost.rows() < 1 || cost.cols() < 1) {
    throw std::invalid_argument("frame_cost_dp: needs at least 2 frames on each side");
  }
  require_finite(cost, "frame_cost_dp: cost");
  if ((cost.array() < 0).any()) throw std::invalid_argument("frame_cost_dp: negative cost");
  const RowMatrix score = -cost;
  const int n = static_cast<int>(cost.rows()) + 1;
  const int m = static_cast<int>(cost.cols()) + 1;
  Eigen::VectorXd p1, p2;
  const internal::FreeEnds ends = frame_free_ends(options, terms, p1, p2, n, m);
  Solution s = run_dp(
      full_view(score.data(), score.cols(), n, m),
      [&](int i0, int j0, int sn, int sm) { return full_gram_view(score, i0, j0, sn, sm); },
      DpCost::Frame, options, terms, cost.mean(), ends);
  return finish_frame(std::move(s), options.keep_energy_field, cost.mean(), terms, n, m);
}

DpResult internal::frame_cost_dp(const BandedMatrix& cost, const DpOptions& options,
                                 const DpTerms& terms) {
  if (cost.rows < 1 || cost.cols < 1 || cost.data.size() != cost.size()) {
    throw std::invalid_argument("frame_cost_dp: banded cost of the wrong size");
  }
  BandedMatrix score = cost;
  double total = 0.0;
  for (double& v : score.data) {
    if (!std::isfinite(v) || v < 0) {
      throw std::invalid_argument("frame_cost_dp: costs must be finite and >= 0");
    }
    total += v;
    v = -v;
  }
  const int n = cost.rows + 1, m = cost.cols + 1;
  const double mean = score.data.empty() ? 0.0 : total / static_cast<double>(score.data.size());
  Eigen::VectorXd p1, p2;
  const internal::FreeEnds ends = frame_free_ends(options, terms, p1, p2, n, m);
  Solution s = run_dp(
      band_view(score, false),
      [&](int i0, int j0, int sn, int sm) { return band_view(score, false, i0, j0, sn, sm); },
      DpCost::Frame, options, terms, mean, ends);
  return finish_frame(std::move(s), options.keep_energy_field, mean, terms, n, m);
}

}  // namespace motion_align
