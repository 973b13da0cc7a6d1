// Features of joint trajectories: smoothed velocities and square-root velocity transforms.
#pragma once

#include <Eigen/Core>

#include "motion_align/motion.hpp"

namespace motion_align {

/// Row-major matrix, one row per frame or per frame interval ("cell").
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Savitzky-Golay smoothing along time: each column of `signal` (K x d) is replaced by the value
/// at each frame of the least-squares polynomial of degree `degree` fitted on the 2h+1 frames
/// around it (windows are shifted inwards at the ends, so the output has K rows and the ends are
/// not biased towards zero). h = 0 returns the input. Requires 0 <= h, degree >= 0,
/// 2h + 1 > degree when h > 0.
RowMatrix savitzky_golay(const RowMatrix& signal, int half_window, int degree = 2);

/// Velocity on each frame interval of a K x d signal sampled at t = k / (K - 1):
/// row k (k = 0 .. K-2) is (x[k+1] - x[k]) * (K - 1). Result (K - 1) x d.
RowMatrix cell_velocities(const RowMatrix& signal);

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

/// The half-window `options.smoothing` resolves to for a K-frame motion.
int resolved_smoothing(const SrvtOptions& options, int frames);

/// SRVT q = c' / sqrt(|c'|) of a K x d trajectory (d = 3 for a joint in R^3), on frame
/// intervals: result (K - 1) x d, row k constant on [t_k, t_{k+1}].
RowMatrix srvt(const RowMatrix& trajectory, const SrvtOptions& options = {});

/// The SRVT of every joint of a motion, side by side: (K - 1) x 3N, columns 3j..3j+2 = joint j.
RowMatrix srvt_r3(const Motion& motion, const SrvtOptions& options = {});

}  // namespace motion_align
