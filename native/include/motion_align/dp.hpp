// The elastic dynamic program (docs/architecture.md, "The dynamic program").
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "motion_align/matrix.hpp"
#include "motion_align/warp.hpp"

namespace motion_align {

/// One step of a DP path: `a` reference frames and `b` target frames (both >= 1, coprime).
struct Slope {
  int a;
  int b;
};

/// The coprime steps (a, b) with 1 <= a, b <= size, (1, 1) first. size 7 gives 35 slopes with
/// ratios in [1/7, 7]. Throws std::invalid_argument unless 1 <= size <= 16.
std::vector<Slope> slope_neighbourhood(int size);

/// Per-row column interval of the DP grid: reference frame i may pair with target frames
/// lo[i] .. hi[i] (inclusive). Both of size N; lo and hi non-decreasing, lo[0] = 0,
/// hi[N-1] = M-1, 0 <= lo[i] <= hi[i] <= M-1. Empty vectors mean the full grid.
struct Window {
  std::vector<int> lo;
  std::vector<int> hi;
};

/// The full N x M grid as a Window.
Window full_window(int reference_frames, int target_frames);
/// Throws std::invalid_argument unless `window` is valid for an N x M grid (see Window).
void validate_window(const Window& window, int reference_frames, int target_frames);
/// Number of cells of the window (sum of its row widths).
std::int64_t window_cells(const Window& window);

/// Options of the dynamic program: what a caller chooses (align() passes AlignOptions::dp on as
/// given). What a solve derives for each DP it runs (free ends, the stiffness' penalty and its
/// prior, anchor nodes) is DpTerms, kept apart.
struct DpOptions {
  /// Slope neighbourhood size K (steps (a, b) coprime, 1 <= a, b <= K). Default 7: 35 slopes.
  int neighbourhood = 7;
  /// Cells the path may visit; empty = full grid.
  Window window;
  /// Anchors (reference frame, target frame) the path must pass near, strictly increasing in both
  /// coordinates and strictly inside the grid (fractional frames are rounded to the nearest).
  /// Empty: no anchors.
  std::vector<std::pair<double, double>> anchors;
  /// With anchors: the path has a node on each anchor's reference frame (see
  /// DpTerms::anchor_nodes), within max(1, tolerance * (M - 1)) target frames (+1 for rounding)
  /// of the anchor, in a corridor that widens between anchors (see anchored_window). 0 splits the
  /// grid into independent sub-grids between consecutive anchors, which the path crosses exactly
  /// at the anchors. In [0, 1].
  double tolerance = 0.1;
  /// How fast the corridor widens away from an anchor (anchored_window). >= 0.
  double spread = 1.0;
  /// Sync points: one tolerance per anchor (target frames, finite, >= 0), or empty. Given, each
  /// anchor is a sync point: the path has a node on its reference frame (rounded) at a target
  /// frame within +-tolerance of the anchor's (0: the nearest frame, so within 0.5), and is free
  /// everywhere else (no corridor: `tolerance`, `spread` and DpTerms::anchor_nodes do not apply).
  /// Points no path can join through the slopes are refused, named. align() makes explicit
  /// anchors sync points (tolerance 0 unless given); keyframe anchors keep the corridor.
  std::vector<double> anchor_tolerances;
  /// Keep the accumulated energy of every cell in DpResult::energy_field (N x M).
  bool keep_energy_field = false;
  /// Threads for the independent sub-grids of tolerance-0 anchors, in align() for the per-joint
  /// DPs, and for one DP on a full window of at least 250,000 cells, which runs on two (its left
  /// and right columns; the same result as on one). 0 = hardware concurrency; 1: one thread.
  int threads = 0;

  /// Whether the options that do not depend on the grid are in range (neighbourhood in 1..16,
  /// tolerance in [0, 1], spread finite and >= 0, threads >= 0); the window and the anchors are
  /// checked against the grid by the DP. On false, `error` (if not null) says why.
  bool IsValid(std::string* error) const;
};

/// The terms of one DP besides its data, and where its path may start and end: what align()'s
/// solve sets for each DP it runs (from the stiffness, the ends, the anchors it checked), never
/// the caller's DpOptions. A caller of the DP functions below poses its own problem with them;
/// the defaults are the paper's DP.
struct DpTerms {
  /// With anchors and tolerance > 0: the path has a node on each anchor's reference frame (no
  /// step jumps over it). False keeps only the corridor, so that a path the corridor contains is
  /// not bent (align() uses it for the keyframe anchors it checked itself).
  bool anchor_nodes = true;
  /// elastic_dp only: the features are sampled at the frames (N x d and M x d, linear in
  /// between) instead of constant on frame intervals ((N-1) x d); the energy is exact for that
  /// model too.
  bool features_on_frames = false;
  /// Free ends (features on intervals, no anchors, no energy field): the path may start at any
  /// target frame of the first reference frame (free_target_start) or at any reference frame of
  /// the first target frame (free_reference_start), and end likewise on the last reference frame
  /// or the last target frame. The elastic DP then maximises cross - tau * S over the matched
  /// parts, with S = int |q1|^2 + int |q2|^2 over them and tau = free_end_weight; align() finds
  /// the tau of the smallest normalised energy (E / S) by Dinkelbach's iteration.
  bool free_target_start = false;
  bool free_target_end = false;
  bool free_reference_start = false;
  bool free_reference_end = false;
  /// tau above, in [0, 0.5] (cross <= S / 2: 0.5 makes every match worth nothing). For
  /// frame_cost_dp the free ends maximise tau * L - cost over the matched parts instead, L their
  /// length (dt + dgamma) / 2, tau in [0, the largest cost]: align() finds the tau of the
  /// smallest mean cost the same way.
  double free_end_weight = 0.0;
  /// A penalty on each step's slope away from the prior's, lambda int (sqrt(gamma') -
  /// sqrt(p'))^2 dt added to what the DP minimises (the squared Fisher-Rao distance of the warps
  /// over the step; with the identity prior, fdasrsf's `lam`; no extra DP state), with lambda =
  /// slope_penalty x the energy scale (DpResult::energy_scale: int |q1|^2 + int |q2|^2, or the
  /// mean cost), so that it is dimensionless. >= 0 and finite; 0: none (the paper's DP).
  /// align() sets it from AlignOptions::stiffness. DpResult::energy stays the data term;
  /// DpResult::regularization is the penalty.
  double slope_penalty = 0.0;
  /// The prior warp p of the slope penalty: N fractional target frames, strictly increasing from
  /// 0 to M - 1 (a Warp's samples; its slope is constant on each reference interval). Empty: the
  /// linear warp (an even speed). align() uses the warp through the anchors when there are any.
  std::vector<double> slope_prior;
  /// > 0: the prior is instead the constant speed of this many target frames per reference
  /// frame. With free ends the matched frames are not known beforehand, and the linear warp
  /// over the whole grid would favour matching the whole target (align() sets the motions' own
  /// rate: the target's fps over the reference's). 0: slope_prior. >= 0 and finite.
  double prior_rate = 0.0;
  /// Whether any end is free.
  bool free_ends() const {
    return free_target_start || free_target_end || free_reference_start || free_reference_end;
  }

  /// Whether the terms are in range (free_end_weight, slope_penalty and prior_rate finite and
  /// >= 0). On false, `error` (if not null) says why.
  bool IsValid(std::string* error) const;
};

/// Result of a dynamic program.
struct DpResult {
  /// Path nodes (reference frame, target frame), from (0, 0) to (N-1, M-1), both strictly
  /// increasing.
  std::vector<std::pair<int, int>> path;
  /// The warp through the path nodes, linear in between.
  Warp warp = Warp::identity(2);
  /// Energy of the path, >= 0. Elastic: int |q1 - sqrt(gamma') q2 o gamma|^2 dt, exact for
  /// features constant on frame intervals. Frame: int C (dt + dgamma) / 2.
  double energy = 0.0;
  /// The energy of matching nothing, the scale of `energy`: elastic, int |q1|^2 + int |q2|^2 (the
  /// energy of a path along which the features never meet); frame cost, the mean cost (of the
  /// cells computed).
  double energy_scale = 0.0;
  /// Cells whose optimal predecessor was computed (the DP's work).
  std::int64_t cells = 0;
  /// The slope penalty of the path, lambda int (sqrt(gamma') - sqrt(p'))^2 dt
  /// (DpTerms::slope_penalty; 0 without one), in the unit of `energy`, which does not include
  /// it.
  double regularization = 0.0;
  /// With keep_energy_field: N x M, the energy of the best path from (0, 0) to each cell (same
  /// unit as `energy`), NaN at cells outside the window or unreachable. Else empty.
  RowMatrix energy_field;
  /// The window the DP ran on (after anchors), or empty for the full grid / split sub-grids.
  Window window;
  /// First and last reference / target frame the path matches: (0, N-1) / (0, M-1) with pinned
  /// ends. With free ends `warp` runs over these ranges (its frames counted from their first),
  /// and `energy` / `energy_scale` are those of the matched parts.
  std::pair<int, int> reference_range{0, 0};
  std::pair<int, int> target_range{0, 0};
};

/// Elastic DP between features constant on frame intervals: q1 is (N-1) x d (reference), q2 is
/// (M-1) x d (target), as made by srvt(). Maximises sum over path edges of
/// sqrt(m) int q1 . q2 o gamma (the only path-dependent term of the energy), with each slope's
/// exact integral a fixed stencil over G = q1 q2^T. With a window of less than half the grid,
/// G is computed only where the DP reads it (memory linear in the window). Throws
/// std::invalid_argument for empty or mismatched features, non-finite values, an invalid window
/// or infeasible anchors.
DpResult elastic_dp(const RowMatrix& q1, const RowMatrix& q2, const DpOptions& options = {},
                    const DpTerms& terms = {});

/// The same from the cross-Gram matrix G = q1 q2^T ((N-1) x (M-1)) and the squared norms of the
/// features on each interval, |q1_k|^2 (N-1) and |q2_l|^2 (M-1), which give the reported energy.
DpResult elastic_dp_gram(const RowMatrix& gram, const Eigen::VectorXd& q1_norm2,
                         const Eigen::VectorXd& q2_norm2, const DpOptions& options = {},
                         const DpTerms& terms = {});

/// Frame-cost DP: `cost` is (N-1) x (M-1), finite and >= 0, the cost between reference interval
/// k and target interval l; the path minimises int C(t, gamma(t)) (dt + dgamma) / 2 with the same
/// slope neighbourhood (so the warp stays strictly increasing). Free ends as for elastic_dp, with
/// the length reward of DpTerms::free_end_weight; `energy` and `energy_scale` are then those
/// of the matched parts (the cost integral and its length).
DpResult frame_cost_dp(const RowMatrix& cost, const DpOptions& options = {},
                       const DpTerms& terms = {});
/// The warp through increasing path nodes, linear in between.
Warp warp_from_path(const std::vector<std::pair<int, int>>& path);

/// The instruction set the DP kernel's inner loop runs on: "avx512", "avx2" or "default"
/// (x86-64's SSE2, or the compiler's default elsewhere); by default the widest this CPU runs.
/// Every one gives the same scores bit for bit (no fused multiply-add).
std::string dp_instruction_set();

/// Makes the DP run on one instruction set ("" for the widest this CPU runs), for the whole
/// process: for benchmarks and tests. Throws std::invalid_argument naming the sets this CPU runs
/// for one it cannot run or does not know.
void set_dp_instruction_set(const std::string& name);

}  // namespace motion_align
