// What solve() and prepare()'s estimates run: the DPs of a problem at one resolution (a grid),
// its coarser versions, and free ends by Dinkelbach's iteration. The multiresolution strategy
// that stacks the coarser grids is coarse_to_fine.hpp's.
#pragma once

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "motion_align/align.hpp"
#include "motion_align/problem.hpp"

namespace motion_align::internal {

/// What the DPs of one problem read at one resolution: elastic features on frame intervals, or
/// (frame_cost) the active joints of gram, on an n x m node grid.
struct Grid {
  bool frame_cost = false;
  int n = 0;
  int m = 0;
  std::shared_ptr<const RowMatrix> q1, q2;  ///< elastic: (n-1) x d, (m-1) x d
  std::shared_ptr<const Motion> a, b;       ///< frame cost: n and m frames
  /// Optional: q1 q2^T (elastic) or the (n-1) x (m-1) frame costs, over the full grid.
  std::shared_ptr<const RowMatrix> cross;
  std::int64_t cells() const { return static_cast<std::int64_t>(n) * m; }
};

/// A grid of elastic features (not copied: `q1` and `q2` must outlive it) or of gram motions.
Grid elastic_grid(const RowMatrix& q1, const RowMatrix& q2,
                  std::shared_ptr<const RowMatrix> cross = nullptr);
Grid frame_cost_grid(const Motion& a, const Motion& b,
                     std::shared_ptr<const RowMatrix> cross = nullptr);

/// The same problem on nc x mc nodes: block means of the features (their L2 projection on the
/// coarser intervals), or the motions resampled.
Grid coarse_grid(const Grid& grid, int nc, int mc);

/// The node counts of the coarse grid with at most `cells` cells (each side scaled alike, at
/// least 16 nodes, never more than the grid's).
std::pair<int, int> coarse_size(const Grid& grid, std::int64_t cells);

/// A DP as a solve runs it: the caller's options, with the window and anchors the solve gave
/// them, and the terms it derived (the stiffness' penalty and prior, anchor nodes; the ends are
/// grid_dp's argument). The caller's AlignOptions::dp is only read.
struct DpPlan {
  DpOptions options;
  DpTerms terms;
};

/// What grid_dp found on one grid.
struct LevelResult {
  Warp warp = Warp::identity(2);
  double energy = 0.0;
  double energy_scale = 0.0;
  double normalized_energy = 0.0;  ///< free ends: energy / energy_scale of the match
  double regularization = 0.0;
  std::int64_t cells = 0;
  std::vector<Warp> joint_warps;  ///< per-joint combine
  RowMatrix energy_field;         ///< single DP with keep_energy_field
  Window window;                  ///< the window the (single) DP ran on
  std::vector<std::pair<int, int>> path;
  std::pair<int, int> reference_range{0, 0};
  std::pair<int, int> target_range{0, 0};
};
/// The DPs of a grid: the DP (or per-joint DPs, combined) with the plan's window, anchors and
/// slope penalty, and the ends (Dinkelbach's iteration over DPs when any is free; per-joint
/// methods first find the matched ranges on all joints stacked, then align each joint inside
/// them).
LevelResult grid_dp(const Grid& grid, const DpPlan& plan, Combine combine, Ends ends,
                    Ends reference_ends);

/// The piecewise-linear warp through (0, 0), the anchors and (n-1, m-1), on n reference frames:
/// the slope penalty's prior when there are anchors (their timing, not an even speed).
std::vector<double> anchor_prior(const std::vector<std::pair<double, double>>& anchors, int n,
                                 int m);

/// An unconstrained alignment of the grid on at most `cells` cells without slope penalty (the
/// estimates of prepare()): its warp resampled to the grid's frames (free ends: over the matched
/// ranges, scaled), and its normalised energy.
struct Estimate {
  Warp warp = Warp::identity(2);
  double normalized_energy = 0.0;
  std::int64_t cells = 0;
  std::pair<int, int> reference_range{0, 0};
  std::pair<int, int> target_range{0, 0};
};
Estimate estimate(const Grid& grid, const AlignOptions& options, std::int64_t cells);

/// The grid an estimate on at most `cells` cells runs on: the grid itself where it is no
/// larger, else its coarse version of coarse_size(grid, cells) nodes.
Grid estimate_grid(const Grid& grid, std::int64_t cells);

/// The plan of an estimate: the options' slope neighbourhood and threads, nothing else (no
/// window, anchors or penalty).
DpPlan estimate_plan(const AlignOptions& options);

/// `plan` for a coarser version `level` of `grid`: the anchors, their tolerances (a frame at
/// least) and the slope penalty's prior in the level's frames, no energy field kept.
DpPlan plan_at_level(const DpPlan& plan, const Grid& grid, const Grid& level);

/// The cells prepare()'s estimates run on (the stiffness' mismatch, the floor's last turn round,
/// mirror "auto"): 1 / kEstimateShare of the grid's, but no fewer than kEstimateFloor (coarser,
/// a retimed copy's mismatch grows: 0.005 on the Table 1 pair at full size, 0.018 at 1/16) and
/// no more than options.estimate_cells; the whole grid where it is smaller.
constexpr std::int64_t kEstimateShare = 16;
constexpr std::int64_t kEstimateFloor = 62'500;
std::int64_t estimate_size(const Grid& grid, const AlignOptions& options);

/// The normalised energy of a pinned solve: energy / energy_scale.
inline double ratio(double energy, double scale) {
  return scale > 0 ? energy / scale : 0.0;
}

}  // namespace motion_align::internal
