// A warp as an editable curve: few cubic Bezier keys, as an animator drags them in a graph editor.
#pragma once

#include <Eigen/Core>

#include "motion_align/warp.hpp"

namespace motion_align {

/// Options of simplify_warp().
struct SimplifyOptions {
  /// Largest distance of the curve from the warp at any reference frame, in target frames;
  /// > 0 and finite. The default is a quarter frame.
  double tolerance = 0.25;
  /// Most keys kept (>= 2), 0 for no limit: the fit stops there even above the tolerance
  /// (TimeCurve::max_error says how far it got).
  int max_keys = 0;
};

/// A monotone piecewise-cubic curve through K keys, each segment a cubic Bezier whose handles sit
/// a third of the way along it (so that frame runs linearly in the curve parameter and the curve
/// is a cubic Hermite spline in the frame): Blender's F-curve Bezier keys with those handles
/// evaluate to exactly this curve. Frames and values are in the warp's units: reference frames
/// (from 0) and fractional target frames.
struct TimeCurve {
  Eigen::VectorXd frames;         ///< (K,) key frames, strictly increasing, first 0, last K_ref - 1
  Eigen::VectorXd values;         ///< (K,) the target frame at each key (non-decreasing)
  Eigen::VectorXd slopes;         ///< (K,) d value / d frame at each key, >= 0
  Eigen::MatrixX2d handle_left;   ///< (K, 2) (frame, value) of each key's left handle
  Eigen::MatrixX2d handle_right;  ///< (K, 2) (frame, value) of each key's right handle
  double max_error = 0.0;         ///< largest |curve - warp| over the reference frames, in frames
  int target_frames = 0;          ///< the warp's target frame count
};

/// The warp as few keys (K >= 2), within options.tolerance of it at every reference frame: keys
/// are added one at a time where the curve is farthest from the warp (starting from both ends),
/// each key's slope the warp's own there (a central difference over +-2 frames) limited as
/// Fritsch and Carlson do so that the curve never runs backwards, then keys whose removal keeps
/// the tolerance are dropped. Throws std::invalid_argument on bad options.
TimeCurve simplify_warp(const Warp& warp, const SimplifyOptions& options = {});

/// The curve at fractional reference frames (N,) (clamped to its first and last key), in target
/// frames.
Eigen::VectorXd evaluate_time_curve(const TimeCurve& curve, const Eigen::VectorXd& frames);

/// The warp a curve plays: sampled at every reference frame 0 .. K_ref - 1. Throws
/// std::invalid_argument (naming the frame) where the curve does not increase strictly, or does
/// not start at target frame 0 and end at the last one.
Warp warp_of_curve(const TimeCurve& curve);

/// A curve from keys and handles as an editor holds them (any Bezier handles, e.g. after an
/// animator dragged them): key frames strictly increasing; handles that reach past a neighbour
/// are shortened as Blender shortens them (evaluate_curves). slopes and max_error are left 0.
/// Throws std::invalid_argument on shapes that disagree, non-finite or unordered keys.
TimeCurve time_curve_from_keys(const Eigen::MatrixX2d& keys, const Eigen::MatrixX2d& handle_left,
                               const Eigen::MatrixX2d& handle_right, int target_frames);

}  // namespace motion_align
