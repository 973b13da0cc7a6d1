// Smoothed derivatives of sampled signals, shared by the features and the keyframes.
#pragma once

#include "motion_align/matrix.hpp"

namespace motion_align::internal {

/// Savitzky-Golay filter along time: each column of `signal` (K x d, frames at t = k / (K - 1))
/// is replaced at each frame by the `derivative`-th time derivative (in units of t, so scaled by
/// (K - 1)^derivative) of the least-squares polynomial of degree `degree` fitted on the 2h+1
/// frames around it. Windows are shifted inwards at the ends, so the output has K rows and the
/// ends are not biased. The window is widened to at least degree + 1 frames and clipped to K
/// (the degree drops if K is smaller). h = 0 with derivative 0 returns the input. Requires
/// h >= 0, 0 <= derivative <= degree <= 6, K >= 2.
RowMatrix savitzky_golay(const RowMatrix& signal, int half_window, int degree = 2,
                         int derivative = 0);

/// Velocity on each frame interval of a K x d signal sampled at t = k / (K - 1):
/// row k (k = 0 .. K-2) is (x[k+1] - x[k]) * (K - 1). Result (K - 1) x d.
RowMatrix cell_velocities(const RowMatrix& signal);

/// The half-window `smoothing` resolves to for a K-frame motion (-1: round(K / divisor), at
/// least `minimum`).
int resolved_smoothing(int smoothing, int frames, double divisor = 100.0, int minimum = 1);

}  // namespace motion_align::internal
