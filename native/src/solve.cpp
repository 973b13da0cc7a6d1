// solve(): a prepared problem under its constraints: the keyframe warp, or the window, the
// anchors, the ends, the multiresolution strategy, the stiffness and canonical time warping's
// refinement; then what the result reports (speeds, the turn).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "internal/anchors.hpp"
#include "internal/coarse_to_fine.hpp"
#include "internal/grid_dp.hpp"
#include "motion_align/problem.hpp"

namespace motion_align {
namespace {

using internal::Grid;
using internal::LevelResult;

bool free_ends(Ends ends, Ends reference_ends) {
  return ends != Ends::Pinned || reference_ends != Ends::Pinned;
}

Grid grid_of(const Problem& p) {
  return p.options.method == Method::Gram
             ? internal::frame_cost_grid(p.gram_reference, p.gram_target, p.cross)
             : internal::elastic_grid(p.q1, p.q2, p.cross);
}

// The mean squared difference of the keyframe joints' elevations, each in units of its range
// over both motions, between the reference and the target played through `warp`.
double elevation_mismatch(const Problem& p, const Warp& warp) {
  const Eigen::MatrixXd& a = p.keyframe_reference;
  const Eigen::MatrixXd& b = p.keyframe_target;
  double total = 0.0;
  for (Eigen::Index j = 0; j < a.cols(); ++j) {
    const double lo = std::min(a.col(j).minCoeff(), b.col(j).minCoeff());
    const double hi = std::max(a.col(j).maxCoeff(), b.col(j).maxCoeff());
    const double range = std::max(hi - lo, 1e-12);
    for (Eigen::Index k = 0; k < a.rows(); ++k) {
      const double t = warp.samples()[k];
      const Eigen::Index i0 = std::min<Eigen::Index>(static_cast<Eigen::Index>(t), b.rows() - 1);
      const Eigen::Index i1 = std::min<Eigen::Index>(i0 + 1, b.rows() - 1);
      const double f = t - static_cast<double>(i0);
      const double d = (a(k, j) - ((1.0 - f) * b(i0, j) + f * b(i1, j))) / range;
      total += d * d;
    }
  }
  return a.size() ? total / static_cast<double>(a.size()) : 0.0;
}

// The keyframe method: the warp through the keyframes, kept only where it matches the keyframe
// joints' elevations better than the linear warp (keyframes are dropped, least helpful first,
// until it does; none left: the linear warp). Free ends: the warp is extended beyond the first
// and last keyframe at their mean rate, as far as the motions go.
void keyframe_solve(const Problem& p, Ends ends, Ends reference_ends, AlignResult& result) {
  const int n = p.reference_frames, m = p.target_frames;
  std::vector<KeyframePair> kept = p.keyframes;
  std::vector<std::pair<double, double>> knots;
  auto warp_of = [&](const std::vector<KeyframePair>& ks) {
    std::vector<std::pair<double, double>> pairs;
    for (const KeyframePair& k : ks) pairs.emplace_back(k.reference, k.target);
    return keyframe_warp(pairs, n, m);
  };
  if (!free_ends(ends, reference_ends)) {
    const double linear = elevation_mismatch(p, Warp::linear(n, m));
    double current = elevation_mismatch(p, warp_of(kept));
    while (!kept.empty() && current > linear) {
      std::size_t drop = 0;
      double after = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < kept.size(); ++i) {
        std::vector<KeyframePair> fewer = kept;
        fewer.erase(fewer.begin() + static_cast<long>(i));
        const double e = elevation_mismatch(p, warp_of(fewer));
        if (e < after) {
          after = e;
          drop = i;
        }
      }
      result.dropped_anchors.push_back(
          {kept[drop].reference, kept[drop].target, kept[drop].confidence, "mismatch", 0.0});
      kept.erase(kept.begin() + static_cast<long>(drop));
      current = after;
    }
  }
  for (const KeyframePair& k : kept) {
    result.keyframes.emplace_back(k.reference, k.target);
    result.keyframe_confidence.push_back(k.confidence);
  }
  if (kept.empty()) {
    const std::string why = p.keyframes.empty()
                                ? "no keyframes were found"
                                : "no keyframe matched the elevations better than the linear "
                                  "warp (dropped_anchors)";
    result.fallbacks.push_back(free_ends(ends, reference_ends)
                                   ? "own rate: " + why + "; the target plays at its own rate"
                                   : "linear: " + why);
  }
  if (!free_ends(ends, reference_ends)) {
    result.warp = warp_of(kept);
    result.reference_range = {0, n - 1};
    result.target_range = {0, m - 1};
    return;
  }
  // Free ends: extend from the outer keyframes at their mean rate (1 keyframe or none: the
  // frame rates' ratio).
  double rate = p.target_fps > 0 ? (p.reference_fps / p.target_fps) : 1.0;
  rate = 1.0 / rate;  // target frames per reference frame at the same speed
  if (kept.size() >= 2) {
    rate = (kept.back().target - kept.front().target) /
           std::max(1e-9, kept.back().reference - kept.front().reference);
  }
  const double r_first = kept.empty() ? 0.0 : kept.front().reference;
  const double t_first = kept.empty() ? 0.0 : kept.front().target;
  const double r_last = kept.empty() ? n - 1.0 : kept.back().reference;
  const double t_last = kept.empty() ? std::min(m - 1.0, (n - 1.0) * rate) : kept.back().target;
  const bool free_t0 = ends == Ends::FreeStart || ends == Ends::Free;
  const bool free_t1 = ends == Ends::FreeEnd || ends == Ends::Free;
  const bool free_r0 = reference_ends == Ends::FreeStart || reference_ends == Ends::Free;
  const bool free_r1 = reference_ends == Ends::FreeEnd || reference_ends == Ends::Free;
  // Start: the target frame at reference 0 (free target start), or the reference frame at
  // target 0 (free reference start).
  double r0 = 0.0, t0 = 0.0;
  if (free_t0) t0 = std::max(0.0, t_first - r_first * rate);
  if (free_r0 && t0 <= 0.0) r0 = std::max(0.0, r_first - t_first / rate);
  double r1 = n - 1.0, t1 = m - 1.0;
  if (free_t1) t1 = std::min(m - 1.0, t_last + (n - 1.0 - r_last) * rate);
  if (free_r1 && t1 >= m - 1.0) r1 = std::min(n - 1.0, r_last + (m - 1.0 - t_last) / rate);
  const int ri0 = static_cast<int>(std::lround(r0)), ri1 = static_cast<int>(std::lround(r1));
  const int ti0 = static_cast<int>(std::lround(t0)), ti1 = static_cast<int>(std::lround(t1));
  if (ri1 - ri0 < 2 || ti1 - ti0 < 2) {
    throw std::invalid_argument("keyframes with free ends: the matched part is too short");
  }
  std::vector<std::pair<double, double>> inner;
  for (const KeyframePair& k : kept) {
    const double a = k.reference - ri0, b = k.target - ti0;
    if (a > 0 && b > 0 && a < ri1 - ri0 && b < ti1 - ti0) inner.emplace_back(a, b);
  }
  result.warp = keyframe_warp(inner, ri1 - ri0 + 1, ti1 - ti0 + 1);
  result.reference_range = {ri0, ri1};
  result.target_range = {ti0, ti1};
}

// stiffness_rise: a halving of the stiffness is kept only where the rise falls below this share
// of what it was (else the rise was not the penalty's: anchors, a window).
constexpr double kHalvedRiseShare = 0.75;

// The coarse DP of the anchor check: the grid on anchor_check_frames nodes, forward or with
// both motions reversed in time, keeping its energy field.
internal::CoarseDp coarse_check(const Grid& grid, const DpOptions& options) {
  DpOptions o;
  o.neighbourhood = options.neighbourhood;
  o.keep_energy_field = true;
  const int nc = internal::anchor_check_frames(grid.n), mc = internal::anchor_check_frames(grid.m);
  const Grid coarse = internal::coarse_grid(grid, nc, mc);
  if (grid.frame_cost) {
    const RowMatrix costs = gram_frame_costs(*coarse.a, *coarse.b);
    return [costs, o](bool reversed) {
      return frame_cost_dp(reversed ? RowMatrix(costs.reverse()) : costs, o);
    };
  }
  const RowMatrix c1 = *coarse.q1, c2 = *coarse.q2;
  return [c1, c2, o](bool reversed) {
    return reversed ? elastic_dp(c1.colwise().reverse(), c2.colwise().reverse(), o)
                    : elastic_dp(c1, c2, o);
  };
}

// The target's local speed over windows of the reference, in target seconds per reference
// second: the smallest and the largest.
std::pair<double, double> speed_range(const Warp& warp, double reference_fps, double target_fps) {
  const int k = warp.reference_frames();
  const int w = std::max(1, static_cast<int>(std::lround(reference_fps / 24.0)));
  if (k <= w) return {1.0, 1.0};
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  const double scale = reference_fps / target_fps;
  for (int i = 0; i + w < k; ++i) {
    const double s = (warp.samples()[i + w] - warp.samples()[i]) / w * scale;
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
  return {lo, hi};
}

// The body frame's turn and shift: their mean over the frames the warp pairs.
Turn body_turn(const Problem& p, const Warp& warp, int r0, int t0) {
  Turn turn;
  turn.frame = FeatureFrame::Body;
  const int count = warp.reference_frames();
  double sx = 0.0, sy = 0.0;
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  std::vector<double> diffs(count);
  for (int k = 0; k < count; ++k) {
    const double t = t0 + warp.samples()[k];
    const int lo = std::min(static_cast<int>(t), p.target_frames - 1);
    const int hi = std::min(lo + 1, p.target_frames - 1);
    const double f = t - lo;
    const double h = (1 - f) * p.target_heading[lo] + f * p.target_heading[hi];
    diffs[k] = p.reference_heading[r0 + k] - h;
    sx += std::cos(diffs[k]);
    sy += std::sin(diffs[k]);
  }
  turn.heading = std::atan2(sy, sx);
  const double c = std::cos(turn.heading), s = std::sin(turn.heading);
  for (int k = 0; k < count; ++k) {
    const double t = t0 + warp.samples()[k];
    const int lo = std::min(static_cast<int>(t), p.target_frames - 1);
    const int hi = std::min(lo + 1, p.target_frames - 1);
    const double f = t - lo;
    const Eigen::Vector2d h =
        ((1 - f) * p.target_hips.row(lo) + f * p.target_hips.row(hi)).transpose();
    const Eigen::Vector2d turned(c * h.x() - s * h.y(), s * h.x() + c * h.y());
    shift += p.reference_hips.row(r0 + k).transpose() - turned;
  }
  turn.translation = shift / count;
  return turn;
}

}  // namespace

AlignResult solve(const Problem& problem, const Constraints& constraints) {
  const AlignOptions& o = problem.options;
  const int n = problem.reference_frames, m = problem.target_frames;
  const Ends ends = constraints.ends.value_or(o.ends);
  const Ends reference_ends = constraints.reference_ends.value_or(o.reference_ends);
  // The plan of this solve: the caller's DP options under the constraints, and the terms derived
  // from the stiffness, the anchors and the ends; o.dp itself is only read.
  internal::DpPlan plan;
  plan.options = o.dp;
  DpOptions& dp = plan.options;
  DpTerms& terms = plan.terms;
  if (constraints.anchors) {
    dp.anchors = *constraints.anchors;
    dp.anchor_tolerances = constraints.anchor_tolerances.value_or(std::vector<double>{});
  }
  // Explicit anchors are the user's sync points: pinned unless given a tolerance.
  if (!dp.anchors.empty() && dp.anchor_tolerances.empty()) {
    dp.anchor_tolerances.assign(dp.anchors.size(), 0.0);
  }
  if (constraints.window) dp.window = *constraints.window;
  const bool user_window = !dp.window.lo.empty() || !dp.window.hi.empty();
  if (user_window) validate_window(dp.window, n, m);
  const bool freed = free_ends(ends, reference_ends);
  if (freed && (o.anchored || !dp.anchors.empty())) {
    throw std::invalid_argument("ends other than 'pinned' do not go with anchors");
  }
  if (freed && o.method == Method::Keyframes && user_window) {
    throw std::invalid_argument("the keyframe method takes no window");
  }

  AlignResult result;
  result.match = problem.match;
  result.joints_used = problem.joints_used;
  result.reference_joints = problem.reference_joints;
  result.target_joints = problem.target_joints;
  if (problem.match == Match::Canonical) {
    result.reference_map = problem.reference_map;
    result.target_map = problem.target_map;
    result.normalization = problem.normalization;
  }
  result.mirrored = problem.mirrored;
  result.frame = problem.frame;
  result.turn = problem.turn;
  result.ctw_rounds = problem.ctw_rounds;
  result.ctw_correlations = problem.ctw_correlations;
  result.keyframe_joints = problem.keyframe_joints;
  result.mismatch = problem.mismatch;

  if (o.method == Method::Keyframes) {
    keyframe_solve(problem, ends, reference_ends, result);
    result.joints_used = result.reference_joints = result.target_joints = problem.keyframe_joints;
  } else {
    const Grid grid = grid_of(problem);
    // The stiffness' penalty, on top of any fixed one of the DP options.
    result.stiffness = stiffness_of(o);
    terms.slope_penalty = result.stiffness * problem.mismatch * problem.mismatch;
    result.slope_penalty = terms.slope_penalty;
    // Anchors: explicit ones as given (nodes of the path); keyframes checked (bounding the
    // corridor only) or, without anchor_checks, every reachable one a node (the paper's).
    const bool keyframe_anchors = o.anchored && dp.anchors.empty();
    const bool check_anchors = keyframe_anchors && o.anchor_checks;
    if (!dp.anchors.empty()) {
      result.keyframes = dp.anchors;
      result.keyframe_confidence.assign(dp.anchors.size(), 1.0);
    } else if (keyframe_anchors) {
      for (const KeyframePair& k : problem.keyframes) {
        result.keyframes.emplace_back(k.reference, k.target);
        result.keyframe_confidence.push_back(k.confidence);
      }
      if (check_anchors) {
        dp.anchors =
            internal::checked_anchors(n, m, o, problem.keyframes, coarse_check(grid, dp), &result);
        terms.anchor_nodes = false;
      } else {
        dp.anchors = internal::feasible_anchors(result.keyframes, n, m, dp.neighbourhood);
        result.keyframe_confidence.assign(dp.anchors.size(), 1.0);
      }
      result.keyframes = dp.anchors;
    }
    // With explicit anchors (the user's sync points) the slope penalty keeps the warp near their
    // timing, not an even speed; keyframe anchors are guesses and leave it at an even speed.
    if (terms.slope_penalty > 0 && !dp.anchors.empty() && !keyframe_anchors) {
      std::vector<std::pair<double, double>> hard;
      for (std::size_t k = 0; k < dp.anchors.size(); ++k) {
        if (dp.anchor_tolerances.empty() || dp.anchor_tolerances[k] == 0)
          hard.push_back(dp.anchors[k]);
      }
      terms.slope_prior = internal::anchor_prior(hard, n, m);
    }
    // Free ends: the matched frames are unknown, so the even speed is the motions' own rate (a
    // take played as recorded), not the linear warp over the whole grid.
    if (terms.slope_penalty > 0 && dp.anchors.empty() && free_ends(ends, reference_ends)) {
      terms.prior_rate = problem.reference_fps > 0 && problem.target_fps > 0
                             ? problem.target_fps / problem.reference_fps
                             : 1.0;
    }
    // Long clips: solve coarser grids first, then exactly inside a band around their path.
    const std::int64_t cells = static_cast<std::int64_t>(n) * m;
    const bool too_big = cells > o.coarse_to_fine_cells ||
                         internal::dp_bytes(n, m, cells, o) > o.max_memory_mb * 1024 * 1024;
    const bool coarse = !user_window && n >= 8 && m >= 8 &&
                        (o.coarse_to_fine == CoarseToFine::On ||
                         (o.coarse_to_fine == CoarseToFine::Auto && too_big));
    if (!coarse) internal::check_memory(n, m, o, user_window ? window_cells(dp.window) : cells);
    // Checked anchors only bound the corridor: where the best path inside it runs along its
    // edge, the corridor, not the motion, decided the path there; the anchor nearest goes and
    // the DP runs again. The check reads the DP without slope penalty (which keeps a path off
    // the edge, and so would keep a wrong anchor); the penalty then runs with the anchors kept.
    const bool corridor_check = check_anchors && !coarse && !user_window &&
                                (grid.frame_cost || o.combine == Combine::Stacked);
    // The DP(s) of the plan at its slope penalty: the window of the coarse levels, the corridor
    // check, then the DP.
    auto run = [&]() {
      if (coarse) {
        const auto level_too_big = [&](int ln, int lm) {
          const std::int64_t c = static_cast<std::int64_t>(ln) * lm;
          return c > o.coarse_to_fine_cells ||
                 internal::dp_bytes(ln, lm, c, o) > o.max_memory_mb * 1024 * 1024;
        };
        result.coarse_levels = 0;
        dp.window =
            internal::multiresolution_window(grid, plan, ends, reference_ends, level_too_big,
                                             o.band, &result.coarse_levels, &result.cells);
      }
      internal::DpPlan checking = plan;
      if (corridor_check) checking.terms.slope_penalty = 0.0;
      LevelResult solved = internal::grid_dp(grid, checking, o.combine, ends, reference_ends);
      if (corridor_check) {
        while (!checking.options.anchors.empty()) {
          DpResult probe;
          probe.path = solved.path;
          probe.window = solved.window;
          const int row = internal::window_edge_row(probe, m);
          if (row < 0) break;
          auto& anchors = checking.options.anchors;
          std::size_t nearest = 0;
          for (std::size_t a = 1; a < anchors.size(); ++a) {
            if (std::abs(anchors[a].first - row) < std::abs(anchors[nearest].first - row)) {
              nearest = a;
            }
          }
          result.dropped_anchors.push_back({anchors[nearest].first, anchors[nearest].second,
                                            result.keyframe_confidence[nearest], "corridor", 0.0});
          anchors.erase(anchors.begin() + static_cast<long>(nearest));
          result.keyframe_confidence.erase(result.keyframe_confidence.begin() +
                                           static_cast<long>(nearest));
          result.cells += solved.cells;  // the discarded DP's work
          solved = internal::grid_dp(grid, checking, o.combine, ends, reference_ends);
        }
        dp.anchors = checking.options.anchors;
        result.keyframes = dp.anchors;
        if (terms.slope_penalty > 0) {
          result.cells += solved.cells;
          solved = internal::grid_dp(grid, plan, o.combine, ends, reference_ends);
        }
      }
      return solved;
    };
    // The default stiffness halved while its warp's energy rises more than stiffness_rise above
    // the mismatch (the unconstrained alignment's): the penalty then chose the route.
    // Anchors and windows raise the energy themselves: only a free DP is judged. A halving that
    // does not bring the rise down by a quarter is undone (the rise was not the penalty's).
    // Where the estimate's grid is a 16th of the grid or less (1,000,000 cells and more) and the
    // solve runs on the whole grid, the rise is judged there, where the mismatch was measured: a
    // trial DP costs a 16th of the solve, and the solve runs once, at the stiffness chosen.
    // Elsewhere (smaller grids, coarse-to-fine) the solve itself is judged and run again.
    auto relaxable_now = [&] {  // after run(): the corridor check may have dropped every anchor
      return o.stiffness < 0 && terms.slope_penalty > 0 && problem.mismatch > 0 &&
             dp.anchors.empty() && !user_window &&
             (grid.frame_cost || o.combine == Combine::Stacked);
    };
    auto rise_of = [&](const LevelResult& r) {
      const double e = freed ? r.normalized_energy : internal::ratio(r.energy, r.energy_scale);
      return e / problem.mismatch - 1.0;
    };
    const std::int64_t estimate_cells = internal::estimate_size(grid, o);
    const bool on_estimate =
        relaxable_now() && !coarse && estimate_cells * internal::kEstimateShare <= grid.cells();
    internal::Grid trial_grid;
    if (on_estimate) trial_grid = internal::estimate_grid(grid, estimate_cells);
    // The rise at a slope penalty, on the estimate's grid.
    auto trial = [&](double penalty) {
      internal::DpPlan t = internal::estimate_plan(o);
      t.terms = terms;
      t.terms.slope_penalty = penalty;
      t = internal::plan_at_level(t, grid, trial_grid);
      const LevelResult r =
          internal::grid_dp(trial_grid, t, Combine::Stacked, ends, reference_ends);
      result.cells += r.cells;
      return rise_of(r);
    };
    LevelResult solved;
    double rise = 0.0;
    if (!on_estimate) solved = run();
    const bool relaxable = on_estimate || relaxable_now();
    if (relaxable) rise = on_estimate ? trial(terms.slope_penalty) : rise_of(solved);
    for (int halving = 0; relaxable && halving < kStiffnessHalvings; ++halving) {
      if (!(rise > o.stiffness_rise)) break;
      const double before = result.stiffness;
      terms.slope_penalty /= 2;
      LevelResult relaxed;
      const double relaxed_rise =
          on_estimate ? trial(terms.slope_penalty) : rise_of(relaxed = run());
      if (!(relaxed_rise < kHalvedRiseShare * rise)) {
        result.cells += relaxed.cells;  // undone
        terms.slope_penalty *= 2;
        break;
      }
      result.cells += solved.cells;  // the stiffer solve's work
      solved = std::move(relaxed);
      result.stiffness /= 2;
      result.slope_penalty = terms.slope_penalty;
      char why[240];
      std::snprintf(why, sizeof why,
                    "stiffness %g -> %g: at %g the warp's energy rose %.0f %% above the "
                    "unconstrained alignment's (stiffness_rise %.0f %%): the penalty chose its "
                    "route",
                    before, result.stiffness, before, 100 * rise, 100 * o.stiffness_rise);
      result.fallbacks.emplace_back(why);
      rise = relaxed_rise;
    }
    if (on_estimate) solved = run();
    if (check_anchors && result.keyframes.empty()) {
      result.fallbacks.emplace_back(
          "dp: no keyframe passed the anchor checks (dropped_anchors says why), so the anchored "
          "DP ran as the plain DP");
    }
    // ctw's refinement: the joints' own features inside +-refine_band target frames of the path.
    if (o.method == Method::Ctw && problem.ctw_rounds > 0 && o.ctw.refine_band > 0 &&
        !user_window) {
      result.cells += solved.cells;
      const auto [r0, r1] = solved.reference_range;
      const auto [t0, t1] = solved.target_range;
      Window band = full_window(n, m);
      for (int i = 0; i < n; ++i) {
        const double c =
            std::clamp(static_cast<double>(i), static_cast<double>(r0), static_cast<double>(r1));
        const double t = t0 + solved.warp(c - r0);
        band.lo[i] = std::max(0, static_cast<int>(std::floor(t)) - o.ctw.refine_band);
        band.hi[i] = std::min(m - 1, static_cast<int>(std::ceil(t)) + o.ctw.refine_band);
      }
      for (int i = 1; i < n; ++i) band.lo[i] = std::max(band.lo[i], band.lo[i - 1]);
      for (int i = n - 2; i >= 0; --i) band.hi[i] = std::min(band.hi[i], band.hi[i + 1]);
      band.lo[0] = 0;
      band.hi[n - 1] = m - 1;
      internal::DpPlan refine = plan;
      refine.options.window = band;
      refine.options.keep_energy_field = false;
      solved = internal::grid_dp(internal::elastic_grid(problem.joint_q1, problem.joint_q2), refine,
                                 Combine::Stacked, ends, reference_ends);
    }
    result.warp = solved.warp;
    result.energy = solved.energy;
    result.energy_scale = solved.energy_scale;
    result.regularization = solved.regularization;
    result.cells += solved.cells;
    result.joint_warps = std::move(solved.joint_warps);
    result.energy_field = std::move(solved.energy_field);
    result.reference_range = solved.reference_range;
    result.target_range = solved.target_range;
    if (freed) result.normalized_energy = solved.normalized_energy;
  }
  if (!freed) {
    result.reference_range = {0, n - 1};
    result.target_range = {0, m - 1};
  }
  result.speed_range = speed_range(result.warp, problem.reference_fps, problem.target_fps);
  if (problem.frame == FeatureFrame::Body && problem.reference_heading.size() == n) {
    result.turn =
        body_turn(problem, result.warp, result.reference_range.first, result.target_range.first);
  }
  return result;
}

}  // namespace motion_align
