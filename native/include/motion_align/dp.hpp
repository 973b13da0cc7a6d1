// The elastic dynamic program of DESIGN section 4.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <utility>
#include <vector>

#include "motion_align/features.hpp"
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

/// Options of the dynamic program.
struct DpOptions {
  /// Slope neighbourhood size K (steps (a, b) coprime, 1 <= a, b <= K). Default 7: 35 slopes.
  int neighbourhood = 7;
  /// Cells the path may visit; empty = full grid.
  Window window;
};

/// Result of a dynamic program.
struct DpResult {
  /// Path nodes (reference frame, target frame), from (0, 0) to (N-1, M-1), both strictly
  /// increasing.
  std::vector<std::pair<int, int>> path;
  /// The warp through the path nodes, linear in between.
  Warp warp = Warp::identity(2);
  /// Elastic energy of the path: int |q1 - sqrt(gamma') q2 o gamma|^2 dt, exact for features
  /// constant on frame intervals. >= 0 up to rounding.
  double energy = 0.0;
  /// Cells whose optimal predecessor was computed.
  std::int64_t cells = 0;
};

/// Elastic DP between features constant on frame intervals: q1 is (N-1) x d (reference), q2 is
/// (M-1) x d (target), as made by srvt(). Maximises sum over path edges of
/// sqrt(m) int q1 . q2 o gamma (the only path-dependent term of the energy), with each slope's
/// exact integral a fixed stencil over G = q1 q2^T. Throws std::invalid_argument for empty or
/// mismatched features, non-finite values or an invalid window.
DpResult elastic_dp(const RowMatrix& q1, const RowMatrix& q2, const DpOptions& options = {});

/// The same, from the cross-Gram matrix G = q1 q2^T ((N-1) x (M-1)) and the squared L2 norms
/// |q1|^2 = h1 sum |q1_k|^2, |q2|^2 = h2 sum |q2_l|^2 (used only for the reported energy).
DpResult elastic_dp_gram(const RowMatrix& gram, double q1_norm2, double q2_norm2,
                         const DpOptions& options = {});

/// The warp through increasing path nodes, linear in between.
Warp warp_from_path(const std::vector<std::pair<int, int>>& path);

/// Stencil of one slope: the overlaps of reference cell u (0..a-1) and target cell v (0..b-1)
/// along the straight segment, with weights that include the step's length and sqrt(slope) for
/// an N x M grid. Exposed for tests.
struct StencilTerm {
  int u;
  int v;
  double weight;
};
std::vector<StencilTerm> slope_stencil(const Slope& slope, int reference_frames, int target_frames);

}  // namespace motion_align
