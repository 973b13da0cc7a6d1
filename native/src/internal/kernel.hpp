// The DP kernel: views of score matrices (full, sub-blocks, bands) and the pass over a window.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "internal/banded.hpp"
#include "internal/stencil.hpp"
#include "motion_align/dp.hpp"

namespace motion_align::internal {

/// The scores of an n x m node grid: score row r (the cells between frames r and r+1), column c
/// is rows[r][c - col0[r]]. Full matrices, sub-blocks and bands are all views of this kind.
struct GridView {
  std::vector<const double*> rows;
  std::vector<int> col0;
  int n;
  int m;
};

/// Score rows of an n-node grid: n - 1 over frame intervals, n over frames.
int score_rows(int n, bool on_frames);
/// A view of a dense row-major score matrix (`stride` per row), from node (i0, j0).
GridView full_view(const double* data, Eigen::Index stride, int n, int m, int i0 = 0, int j0 = 0,
                   bool on_frames = false);
/// A view of a banded score matrix, from node (i0, j0) over an n x m sub-grid (-1: all of it).
GridView band_view(const BandedMatrix& band, bool on_frames, int i0 = 0, int j0 = 0, int n = -1,
                   int m = -1);
/// A view of the sub-grid of a dense (N-1) x (M-1) matrix from node (i0, j0).
GridView full_gram_view(const RowMatrix& g, int i0, int j0, int sn, int sm);

/// What a DP solved, before its energy is made: the best score, the path, the cells computed,
/// and (the whole DP only) the per-cell scores kept and the window it ran on.
struct Solution {
  double best = -std::numeric_limits<double>::infinity();
  std::vector<std::pair<int, int>> path;  ///< empty: no path through the window
  std::int64_t cells = 0;
  RowMatrix field;  ///< best score per cell (NaN outside), if kept
  Window window;
};

/// Free ends of a kernel pass (DpTerms::free_*): where the path may start and end, and the
/// cost tau of the matched parts' measure, as prefix sums over the nodes (p1: n values, p2: m
/// values; p[0] = 0): the features' squared norms (elastic, tau >= 0), or minus the length (frame
/// cost: a reward for length).
struct FreeEnds {
  bool target_start = false, target_end = false, reference_start = false, reference_end = false;
  double tau = 0.0;
  const double* p1 = nullptr;
  const double* p2 = nullptr;
  bool any() const { return target_start || target_end || reference_start || reference_end; }
};

/// The slope penalty of a kernel pass (DpTerms::slope_penalty): a step from row k to row i of
/// slope m (in unit time) costs weight * int_{t_k}^{t_i} (sqrt(m) - sqrt(p(t)))^2 dt, p the prior's
/// slope, constant on each reference interval: weight * (m (t_i - t_k) - 2 sqrt(m) (r1[i] - r1[k])
/// + (r2[i] - r2[k])), with r1, r2 the prefix sums over the nodes of h1 sqrt(p) and h1 p.
struct SlopePenalty {
  double weight = 0.0;        ///< 0: none
  std::vector<double> slope;  ///< per slope of the neighbourhood: m
  std::vector<double> root;   ///< per slope: sqrt(m)
  std::vector<double> span;   ///< per slope: t_i - t_k = a h1
  const double* r1 = nullptr;
  const double* r2 = nullptr;
  double step(std::size_t s, int k, int i) const {
    return weight * (slope[s] * span[s] - 2.0 * root[s] * (r1[i] - r1[k]) + (r2[i] - r2[k]));
  }
};

/// Maximises the sum over path edges of sum_t weight_t * score[k + u_t][l + v_t], less each
/// step's slope penalty, from (0, 0) to (n-1, m-1) inside `window`, with a node on every row of
/// `must_rows` (no step jumps over one). Writes each window cell's best score to `field` (row
/// stride `field_stride`) when not null. `threads` other than 1 (0: as many as the CPU has) lets
/// a full window of at least 250,000 cells run on two threads, the left columns ahead of the
/// right: the same cells, scores and path as on one.
Solution run_kernel(const GridView& score, const std::vector<Slope>& slopes,
                    const std::vector<std::vector<StencilTerm>>& stencils, const Window& window,
                    double* field, Eigen::Index field_stride,
                    const std::vector<int>& must_rows = {}, const FreeEnds& ends = {},
                    const SlopePenalty& penalty = {}, int threads = 1);

}  // namespace motion_align::internal
