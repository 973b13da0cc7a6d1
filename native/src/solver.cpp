// The DPs of a problem at one resolution, the coarser grids of the multiresolution strategy,
// free ends by Dinkelbach's iteration, and the estimates prepare() runs.
#include "internal/solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "internal/anchors.hpp"
#include "internal/banded.hpp"
#include "internal/parallel.hpp"
#include "internal/windows.hpp"

namespace motion_align::internal {
namespace {

bool frees_start(Ends e) {
  return e == Ends::FreeStart || e == Ends::Free;
}
bool frees_end(Ends e) {
  return e == Ends::FreeEnd || e == Ends::Free;
}

// Not owned: the caller keeps the matrix alive.
std::shared_ptr<const RowMatrix> borrowed(const RowMatrix& m) {
  return std::shared_ptr<const RowMatrix>(std::shared_ptr<const RowMatrix>(), &m);
}

// The single DP of a grid (stacked elastic features, or the frame costs).
DpResult single_dp(const Grid& grid, const DpOptions& dp) {
  const std::int64_t cells = grid.cells();
  const bool narrow = !dp.window.lo.empty() && window_cells(dp.window) < cells / 2;
  if (!grid.frame_cost) {
    if (grid.cross && !narrow) {
      return elastic_dp_gram(*grid.cross, grid.q1->rowwise().squaredNorm(),
                             grid.q2->rowwise().squaredNorm(), dp);
    }
    return elastic_dp(*grid.q1, *grid.q2, dp);
  }
  if (narrow) {
    BandedMatrix costs = banded_layout(dp.window, dp.neighbourhood, grid.n, grid.m);
    internal::gram_frame_costs(*grid.a, *grid.b, costs);
    return internal::frame_cost_dp(costs, dp);
  }
  if (grid.cross) return frame_cost_dp(*grid.cross, dp);
  return frame_cost_dp(gram_frame_costs(*grid.a, *grid.b), dp);
}

// Per-joint DPs (3 feature columns each), in parallel, and their warps combined; joints that
// barely move carry no timing and are left out of the combination.
LevelResult per_joint(const Grid& grid, const DpOptions& dp, Combine combine) {
  const RowMatrix& q1 = *grid.q1;
  const RowMatrix& q2 = *grid.q2;
  const int joints = static_cast<int>(q1.cols() / 3);
  std::vector<DpResult> solved(joints);
  DpOptions joint_dp = dp;
  joint_dp.threads = 1;  // parallel over joints instead
  joint_dp.keep_energy_field = false;
  parallel_for(joints, dp.threads, [&](int j) {
    solved[j] = elastic_dp(q1.middleCols(3 * j, 3), q2.middleCols(3 * j, 3), joint_dp);
  });
  std::vector<double> weight(joints);
  for (int j = 0; j < joints; ++j) {
    const auto a = q1.middleCols(3 * j, 3), b = q2.middleCols(3 * j, 3);
    weight[j] = std::sqrt(a.squaredNorm() / a.rows() * b.squaredNorm() / b.rows());
  }
  const double max_weight = *std::max_element(weight.begin(), weight.end());
  LevelResult out;
  std::vector<Warp> warps;
  std::vector<double> kept;
  for (int j = 0; j < joints; ++j) {
    out.energy += solved[j].energy;
    out.energy_scale += solved[j].energy_scale;
    out.regularization += solved[j].regularization;
    out.cells += solved[j].cells;
    out.joint_warps.push_back(solved[j].warp);
    if (weight[j] > 1e-6 * max_weight) {
      warps.push_back(solved[j].warp);
      kept.push_back(weight[j]);
    }
  }
  out.warp = warps.empty() ? Warp::linear(grid.n, grid.m) : combine_warps(warps, combine, kept);
  out.reference_range = {0, grid.n - 1};
  out.target_range = {0, grid.m - 1};
  out.normalized_energy = ratio(out.energy, out.energy_scale);
  return out;
}

LevelResult from_dp(DpResult r) {
  LevelResult out;
  out.warp = std::move(r.warp);
  out.energy = r.energy;
  out.energy_scale = r.energy_scale;
  out.normalized_energy = ratio(r.energy, r.energy_scale);
  out.regularization = r.regularization;
  out.cells = r.cells;
  out.energy_field = std::move(r.energy_field);
  out.window = std::move(r.window);
  out.path = std::move(r.path);
  out.reference_range = r.reference_range;
  out.target_range = r.target_range;
  return out;
}

// The grid restricted to nodes r0..r1 x t0..t1.
Grid cropped(const Grid& grid, std::pair<int, int> rows, std::pair<int, int> cols) {
  Grid g;
  g.frame_cost = grid.frame_cost;
  g.n = rows.second - rows.first + 1;
  g.m = cols.second - cols.first + 1;
  if (!grid.frame_cost) {
    g.q1 = std::make_shared<const RowMatrix>(grid.q1->middleRows(rows.first, g.n - 1));
    g.q2 = std::make_shared<const RowMatrix>(grid.q2->middleRows(cols.first, g.m - 1));
  } else {
    auto crop = [](const Motion& m, int first, int count) {
      Motion out = m;
      out.positions = m.positions.middleRows(first, count);
      return out;
    };
    g.a = std::make_shared<const Motion>(crop(*grid.a, rows.first, g.n));
    g.b = std::make_shared<const Motion>(crop(*grid.b, cols.first, g.m));
  }
  return g;
}

// The matched length (dt + dgamma) / 2 of a path over the given ranges of an n x m grid.
double matched_length(const DpResult& r, int n, int m) {
  return 0.5 * ((r.reference_range.second - r.reference_range.first) / (n - 1.0) +
                (r.target_range.second - r.target_range.first) / (m - 1.0));
}

// Free ends: Dinkelbach's iteration over DPs for the smallest normalised energy of the match.
// Elastic: maximise cross - tau S, tau raised to the last match's cross / S until F(tau) = 0.
// Frame cost: maximise w L - C, w lowered to the last match's mean cost C / L from the pinned
// path's until it holds.
LevelResult free_ends(const Grid& grid, DpOptions dp) {
  dp.keep_energy_field = false;
  constexpr int kRounds = 30;
  std::int64_t cells = 0;
  DpResult best;
  if (!grid.frame_cost) {
    double tau = 0.0;
    for (int round = 0; round < kRounds; ++round) {
      dp.free_end_weight = tau;
      DpResult r = single_dp(grid, dp);
      cells += r.cells;
      const double cross = 0.5 * (r.energy_scale - r.energy);
      const double next = r.energy_scale > 0 ? std::min(0.5, cross / r.energy_scale) : 0.0;
      best = std::move(r);
      if (next <= tau * (1.0 + 1e-9) + 1e-15) break;
      tau = next;
    }
  } else {
    DpOptions pinned = dp;
    pinned.free_target_start = pinned.free_target_end = false;
    pinned.free_reference_start = pinned.free_reference_end = false;
    pinned.free_end_weight = 0.0;
    const DpResult start = single_dp(grid, pinned);
    cells += start.cells;
    double w = std::max(start.energy, 1e-300);  // the pinned path's length is 1
    for (int round = 0; round < kRounds; ++round) {
      dp.free_end_weight = w;
      DpResult r = single_dp(grid, dp);
      cells += r.cells;
      const double length = matched_length(r, grid.n, grid.m);
      const double next = length > 0 ? r.energy / length : w;
      best = std::move(r);
      if (next >= w * (1.0 - 1e-9)) break;
      w = next;
    }
  }
  LevelResult out = from_dp(std::move(best));
  out.cells = cells;
  return out;
}

}  // namespace

Grid elastic_grid(const RowMatrix& q1, const RowMatrix& q2,
                  std::shared_ptr<const RowMatrix> cross) {
  Grid g;
  g.n = static_cast<int>(q1.rows()) + 1;
  g.m = static_cast<int>(q2.rows()) + 1;
  g.q1 = borrowed(q1);
  g.q2 = borrowed(q2);
  g.cross = std::move(cross);
  return g;
}

Grid frame_cost_grid(const Motion& a, const Motion& b, std::shared_ptr<const RowMatrix> cross) {
  Grid g;
  g.frame_cost = true;
  g.n = a.frames();
  g.m = b.frames();
  g.a = std::shared_ptr<const Motion>(std::shared_ptr<const Motion>(), &a);
  g.b = std::shared_ptr<const Motion>(std::shared_ptr<const Motion>(), &b);
  g.cross = std::move(cross);
  return g;
}

Grid coarse_grid(const Grid& grid, int nc, int mc) {
  Grid g;
  g.frame_cost = grid.frame_cost;
  g.n = nc;
  g.m = mc;
  if (!grid.frame_cost) {
    g.q1 = std::make_shared<const RowMatrix>(coarse_rows(*grid.q1, nc));
    g.q2 = std::make_shared<const RowMatrix>(coarse_rows(*grid.q2, mc));
  } else {
    g.a = std::make_shared<const Motion>(reparameterize(*grid.a, Warp::linear(nc, grid.n)));
    g.b = std::make_shared<const Motion>(reparameterize(*grid.b, Warp::linear(mc, grid.m)));
  }
  return g;
}

std::pair<int, int> coarse_size(const Grid& grid, std::int64_t cells) {
  if (grid.cells() <= cells) return {grid.n, grid.m};
  const double f = std::sqrt(static_cast<double>(grid.cells()) / static_cast<double>(cells));
  const int nc = std::min(grid.n, std::max(16, static_cast<int>(std::floor(grid.n / f))));
  const int mc = std::min(grid.m, std::max(16, static_cast<int>(std::floor(grid.m / f))));
  return {nc, mc};
}

LevelResult solve_grid(const Grid& grid, const DpOptions& dp, Combine combine, Ends ends,
                       Ends reference_ends) {
  DpOptions o = dp;
  o.free_target_start = frees_start(ends);
  o.free_target_end = frees_end(ends);
  o.free_reference_start = frees_start(reference_ends);
  o.free_reference_end = frees_end(reference_ends);
  const bool per_joint_dps = !grid.frame_cost && combine != Combine::Stacked;
  if (!o.free_ends()) {
    if (per_joint_dps) return per_joint(grid, o, combine);
    return from_dp(single_dp(grid, o));
  }
  LevelResult matched = free_ends(grid, o);
  if (!per_joint_dps) return matched;
  // Per joint: the ranges found on all joints stacked, then each joint pinned inside them.
  const Grid inside = cropped(grid, matched.reference_range, matched.target_range);
  DpOptions pinned = o;
  pinned.free_target_start = pinned.free_target_end = false;
  pinned.free_reference_start = pinned.free_reference_end = false;
  pinned.window = {};
  LevelResult out = per_joint(inside, pinned, combine);
  out.cells += matched.cells;
  out.reference_range = matched.reference_range;
  out.target_range = matched.target_range;
  return out;
}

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

Window multiresolution_window(const Grid& grid, const DpOptions& dp, Ends ends, Ends reference_ends,
                              const std::function<bool(int, int)>& too_big, int band, int* levels,
                              std::int64_t* cells_done) {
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
    DpOptions o = dp;
    o.keep_energy_field = false;
    o.window = window;
    for (auto& [a, b] : o.anchors) {
      a *= (g.n - 1.0) / (grid.n - 1);
      b *= (g.m - 1.0) / (grid.m - 1);
    }
    if (!o.anchor_tolerances.empty()) {  // a frame of play at least; points that meet, once
      std::vector<std::pair<double, double>> kept;
      std::vector<double> tolerances;
      for (std::size_t k = 0; k < o.anchors.size() && k < o.anchor_tolerances.size(); ++k) {
        const auto [a, b] = o.anchors[k];
        if (!kept.empty() &&
            (std::lround(a) <= std::lround(kept.back().first) || b - kept.back().second < 1.0)) {
          continue;
        }
        kept.emplace_back(a, b);
        tolerances.push_back(std::max(1.0, o.anchor_tolerances[k] * (g.m - 1.0) / (grid.m - 1)));
      }
      o.anchors = std::move(kept);
      o.anchor_tolerances = std::move(tolerances);
    }
    if (o.prior_rate > 0) {  // the same speed in frames at a level of other frame counts
      o.prior_rate *= ((g.m - 1.0) / (grid.m - 1)) / ((g.n - 1.0) / (grid.n - 1));
    }
    if (!o.slope_prior.empty()) {
      const Warp prior(Eigen::Map<const Eigen::VectorXd>(dp.slope_prior.data(),
                                                         static_cast<Eigen::Index>(grid.n)),
                       grid.m);
      const Eigen::VectorXd at_level = resample(prior, g.n, g.m).samples();
      o.slope_prior.assign(at_level.data(), at_level.data() + at_level.size());
    }
    coarse = solve_grid(g, o, Combine::Stacked, ends, reference_ends);  // the band's centre
    *cells_done += coarse.cells;
    ++*levels;
  }
  return window;
}

std::vector<double> anchor_prior(const std::vector<std::pair<double, double>>& anchors, int n,
                                 int m) {
  std::vector<std::pair<double, double>> knots{{0.0, 0.0}};
  for (const auto& a : anchors) knots.push_back(a);
  knots.emplace_back(n - 1.0, m - 1.0);
  std::vector<double> out(n);
  std::size_t k = 1;
  for (int i = 0; i < n; ++i) {
    while (k + 1 < knots.size() && knots[k].first < i) ++k;
    const auto [x0, y0] = knots[k - 1];
    const auto [x1, y1] = knots[k];
    out[i] = x1 > x0 ? y0 + (i - x0) * (y1 - y0) / (x1 - x0) : y1;
  }
  out.front() = 0.0;
  out.back() = m - 1.0;
  for (int i = 1; i < n; ++i) out[i] = std::max(out[i], out[i - 1] + 1e-9);
  out.back() = m - 1.0;
  return out;
}

Estimate estimate(const Grid& grid, const AlignOptions& options, std::int64_t cells) {
  const auto [nc, mc] = coarse_size(grid, cells);
  const Grid g = nc == grid.n && mc == grid.m ? grid : coarse_grid(grid, nc, mc);
  DpOptions dp;
  dp.neighbourhood = options.dp.neighbourhood;
  dp.threads = options.dp.threads;
  const LevelResult r = solve_grid(g, dp, Combine::Stacked, options.ends, options.reference_ends);
  Estimate out;
  out.cells = r.cells;
  out.normalized_energy = r.normalized_energy;
  const double fr = (grid.n - 1.0) / (g.n - 1), ft = (grid.m - 1.0) / (g.m - 1);
  out.reference_range = {static_cast<int>(std::lround(r.reference_range.first * fr)),
                         static_cast<int>(std::lround(r.reference_range.second * fr))};
  out.target_range = {static_cast<int>(std::lround(r.target_range.first * ft)),
                      static_cast<int>(std::lround(r.target_range.second * ft))};
  const int rn = out.reference_range.second - out.reference_range.first + 1;
  const int tm = out.target_range.second - out.target_range.first + 1;
  out.warp = resample(r.warp, std::max(2, rn), std::max(2, tm));
  return out;
}

}  // namespace motion_align::internal
