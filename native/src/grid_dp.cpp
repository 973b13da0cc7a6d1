// The DPs of a problem at one resolution, its coarser versions, free ends by Dinkelbach's
// iteration, and the estimates prepare() runs.
#include "internal/grid_dp.hpp"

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
DpResult single_dp(const Grid& grid, const DpPlan& plan) {
  const DpOptions& dp = plan.options;
  const std::int64_t cells = grid.cells();
  const bool narrow = !dp.window.lo.empty() && window_cells(dp.window) < cells / 2;
  if (!grid.frame_cost) {
    if (grid.cross && !narrow) {
      return elastic_dp_gram(*grid.cross, grid.q1->rowwise().squaredNorm(),
                             grid.q2->rowwise().squaredNorm(), dp, plan.terms);
    }
    return elastic_dp(*grid.q1, *grid.q2, dp, plan.terms);
  }
  if (narrow) {
    BandedMatrix costs = banded_layout(dp.window, dp.neighbourhood, grid.n, grid.m);
    internal::gram_frame_costs(*grid.a, *grid.b, costs);
    return internal::frame_cost_dp(costs, dp, plan.terms);
  }
  if (grid.cross) return frame_cost_dp(*grid.cross, dp, plan.terms);
  return frame_cost_dp(gram_frame_costs(*grid.a, *grid.b), dp, plan.terms);
}

// Per-joint DPs (3 feature columns each), in parallel, and their warps combined; joints that
// barely move carry no timing and are left out of the combination.
LevelResult per_joint(const Grid& grid, const DpPlan& plan, Combine combine) {
  const RowMatrix& q1 = *grid.q1;
  const RowMatrix& q2 = *grid.q2;
  const int joints = static_cast<int>(q1.cols() / 3);
  std::vector<DpResult> solved(joints);
  DpOptions joint_dp = plan.options;
  joint_dp.threads = 1;  // parallel over joints instead
  joint_dp.keep_energy_field = false;
  parallel_for(joints, plan.options.threads, [&](int j) {
    solved[j] = elastic_dp(q1.middleCols(3 * j, 3), q2.middleCols(3 * j, 3), joint_dp, plan.terms);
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
LevelResult free_ends(const Grid& grid, DpPlan plan) {
  plan.options.keep_energy_field = false;
  DpTerms& terms = plan.terms;
  constexpr int kRounds = 30;
  std::int64_t cells = 0;
  DpResult best;
  if (!grid.frame_cost) {
    double tau = 0.0;
    for (int round = 0; round < kRounds; ++round) {
      terms.free_end_weight = tau;
      DpResult r = single_dp(grid, plan);
      cells += r.cells;
      const double cross = 0.5 * (r.energy_scale - r.energy);
      const double next = r.energy_scale > 0 ? std::min(0.5, cross / r.energy_scale) : 0.0;
      best = std::move(r);
      if (next <= tau * (1.0 + 1e-9) + 1e-15) break;
      tau = next;
    }
  } else {
    DpPlan pinned = plan;
    pinned.terms.free_target_start = pinned.terms.free_target_end = false;
    pinned.terms.free_reference_start = pinned.terms.free_reference_end = false;
    pinned.terms.free_end_weight = 0.0;
    const DpResult start = single_dp(grid, pinned);
    cells += start.cells;
    double w = std::max(start.energy, 1e-300);  // the pinned path's length is 1
    for (int round = 0; round < kRounds; ++round) {
      terms.free_end_weight = w;
      DpResult r = single_dp(grid, plan);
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

LevelResult grid_dp(const Grid& grid, const DpPlan& plan, Combine combine, Ends ends,
                    Ends reference_ends) {
  DpPlan o = plan;
  o.terms.free_target_start = frees_start(ends);
  o.terms.free_target_end = frees_end(ends);
  o.terms.free_reference_start = frees_start(reference_ends);
  o.terms.free_reference_end = frees_end(reference_ends);
  const bool per_joint_dps = !grid.frame_cost && combine != Combine::Stacked;
  if (!o.terms.free_ends()) {
    if (per_joint_dps) return per_joint(grid, o, combine);
    return from_dp(single_dp(grid, o));
  }
  LevelResult matched = free_ends(grid, o);
  if (!per_joint_dps) return matched;
  // Per joint: the ranges found on all joints stacked, then each joint pinned inside them.
  const Grid inside = cropped(grid, matched.reference_range, matched.target_range);
  DpPlan pinned = o;
  pinned.terms.free_target_start = pinned.terms.free_target_end = false;
  pinned.terms.free_reference_start = pinned.terms.free_reference_end = false;
  pinned.options.window = {};
  LevelResult out = per_joint(inside, pinned, combine);
  out.cells += matched.cells;
  out.reference_range = matched.reference_range;
  out.target_range = matched.target_range;
  return out;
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

std::int64_t estimate_size(const Grid& grid, const AlignOptions& options) {
  const std::int64_t share = std::max(kEstimateFloor, grid.cells() / kEstimateShare);
  return std::min({grid.cells(), share, options.estimate_cells});
}

Grid estimate_grid(const Grid& grid, std::int64_t cells) {
  const auto [nc, mc] = coarse_size(grid, cells);
  return nc == grid.n && mc == grid.m ? grid : coarse_grid(grid, nc, mc);
}

DpPlan estimate_plan(const AlignOptions& options) {
  DpPlan plan;
  plan.options.neighbourhood = options.dp.neighbourhood;
  plan.options.threads = options.dp.threads;
  return plan;
}

DpPlan plan_at_level(const DpPlan& plan, const Grid& grid, const Grid& level) {
  DpPlan out = plan;
  DpOptions& o = out.options;
  DpTerms& terms = out.terms;
  o.keep_energy_field = false;
  const double sr = (level.n - 1.0) / (grid.n - 1), st = (level.m - 1.0) / (grid.m - 1);
  for (auto& [a, b] : o.anchors) {
    a *= sr;
    b *= st;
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
      tolerances.push_back(std::max(1.0, o.anchor_tolerances[k] * st));
    }
    o.anchors = std::move(kept);
    o.anchor_tolerances = std::move(tolerances);
  }
  if (terms.prior_rate > 0) terms.prior_rate *= st / sr;  // the same speed in the level's frames
  if (!terms.slope_prior.empty()) {
    const Warp prior(Eigen::Map<const Eigen::VectorXd>(plan.terms.slope_prior.data(),
                                                       static_cast<Eigen::Index>(grid.n)),
                     grid.m);
    const Eigen::VectorXd at_level = resample(prior, level.n, level.m).samples();
    terms.slope_prior.assign(at_level.data(), at_level.data() + at_level.size());
  }
  return out;
}

Estimate estimate(const Grid& grid, const AlignOptions& options, std::int64_t cells) {
  const Grid g = estimate_grid(grid, cells);
  const LevelResult r =
      grid_dp(g, estimate_plan(options), Combine::Stacked, options.ends, options.reference_ends);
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
