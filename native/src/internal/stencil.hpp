// The DP kernel's stencils: what each slope's edge scores, as weights over the score matrix.
#pragma once

#include <vector>

#include "motion_align/dp.hpp"

namespace motion_align::internal {

/// What a DP path's edges score.
enum class DpCost {
  /// Elastic (SRVT-type features): maximise sum sqrt(m) int q1 . q2 o gamma; the matrix is
  /// G = q1 q2^T over frame intervals.
  Elastic,
  /// Frame cost: minimise int C(t, gamma(t)) (dt + dgamma) / 2; the matrix is C over frame
  /// intervals (cost between reference interval k and target interval l).
  Frame,
  /// Elastic with features sampled at the frames and linear in between (fdasrsf's
  /// discretisation); the matrix is G = Q1 Q2^T over frames, N x M.
  ElasticFrames,
};

/// Stencil of one slope: the overlaps of reference cell u (0..a-1) and target cell v (0..b-1)
/// along the straight segment, with weights for grid spacings h1 = 1/(N-1), h2 = 1/(M-1):
/// Elastic, h1 * overlap * sqrt(m); Frame, h1 * overlap * (1 + m) / 2, with m = b h2 / (a h1)
/// and overlap in reference-cell units. ElasticFrames: reference frame u (0..a) and target frame
/// v (0..b), weight h1 sqrt(m) times the integral of the product of their hat functions along
/// the segment.
struct StencilTerm {
  int u;
  int v;
  double weight;
};
std::vector<StencilTerm> slope_stencil(const Slope& slope, double h1, double h2,
                                       DpCost cost = DpCost::Elastic);

}  // namespace motion_align::internal
