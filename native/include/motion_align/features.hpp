// Features of joint trajectories: SRVTs in R^3, on SO(3) and on S^2, and the Gram-matrix frame
// cost.
#pragma once

#include <Eigen/Core>

#include "motion_align/matrix.hpp"
#include "motion_align/motion.hpp"

namespace motion_align {

/// Options of the SRVT features.
struct SrvtOptions {
  /// Half-width in frames of the Savitzky-Golay window (degree 2) applied to positions before
  /// differentiation (mocap is noisy). 0 disables smoothing. -1 (the default) chooses
  /// round(K / 100), at least 1, so that the window covers the same share of the motion whatever
  /// the frame count.
  int smoothing = -1;
  /// Small-speed guard: q = v / (|v|^2 + eps^2)^(1/4) with eps = speed_guard times the RMS speed
  /// of the trajectory (or 1e-12 if it does not move), so q stays finite and smooth where the
  /// joint stops. Must be >= 0.
  double speed_guard = 1e-3;
};

/// SRVT q = c' / sqrt(|c'|) of a K x d trajectory (d = 3 for a joint in R^3), on frame
/// intervals: result (K - 1) x d, row k constant on [t_k, t_{k+1}]. With d a multiple of 3 the
/// guard applies per 3-column group (per joint).
RowMatrix srvt(const RowMatrix& trajectory, const SrvtOptions& options = {});

/// The SRVT of every joint of a motion, side by side: (K - 1) x 3N, columns 3j..3j+2 = joint j.
RowMatrix srvt_r3(const Motion& motion, const SrvtOptions& options = {});

/// Options of the moving-frame features.
struct MovingFrameOptions {
  /// Half-width of the Savitzky-Golay window (degree 4) giving the first three derivatives
  /// (-1: automatic, round(K / 40), at least 2).
  int smoothing = -1;
  /// Torsion regulariser: tau = ((c' x c'') . c''') / (|c' x c''|^2 + eps^2) with eps = this
  /// times the RMS of |c' x c''| over the trajectory, so tau stays bounded where the curvature
  /// vanishes. Must be >= 0.
  double torsion_guard = 0.1;
  /// SRVT small-speed guard on |w|, relative to its RMS (see SrvtOptions::speed_guard).
  double speed_guard = 1e-3;
};

/// Moving frames in SO(3) (paper section 3.1): for each joint trajectory c, the Frenet frame
/// F = [T N B] has body angular velocity w = |c'| (tau, 0, kappa); the feature is the SRVT on the
/// Lie group q = w / sqrt(|w|), on frame intervals (mean of the two frames' w). Result
/// (K - 1) x 3N, columns 3j..3j+2 = joint j.
RowMatrix moving_frames(const Motion& motion, const MovingFrameOptions& options = {});

/// Directions u_j = (p_j - c) / |p_j - c| of every joint from the body centre c (the mean of all
/// joints at each frame), as curves on the sphere, and their SRVT for homogeneous spaces:
/// q = (u x u') / sqrt(|u'|), on frame intervals. Result (K - 1) x 3N.
RowMatrix srvt_s2(const Motion& motion, const SrvtOptions& options = {});

/// Frame costs of the Gram-matrix procedure between the joints of two motions (same N): for
/// frame intervals k and l, X1 and X2 are the N x 3 positions at the interval midpoints, centred
/// on their mean; the cost is the Procrustes (Bures-Wasserstein) distance between the Gram
/// matrices X X^T: |X1|^2 + |X2|^2 - 2 ||X1^T X2||_* (nuclear norm), >= 0. Result
/// (K1 - 1) x (K2 - 1).
RowMatrix gram_frame_costs(const Motion& reference, const Motion& target);
}  // namespace motion_align
