// Warp: a time reparameterisation between a reference and a target motion.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "motion_align/motion.hpp"

namespace motion_align {

/// An increasing map gamma: [0,1] -> [0,1] with gamma(0) = 0 and gamma(1) = 1 such that
/// target o gamma ~ reference. Stored sampled on the reference frames: samples()[k] is the
/// fractional target frame that plays at reference frame k (k = 0 .. reference_frames() - 1),
/// with samples()[0] = 0, samples()[K_ref - 1] = K_tgt - 1, strictly increasing. Between samples
/// the warp is piecewise linear, so its inverse is cheap and exact at the target frames.
class Warp {
 public:
  /// Validates and takes `samples` (size >= 2, finite, strictly increasing, first 0 and last
  /// target_frames - 1 up to 1e-9 frames, which are then made exact). Throws
  /// std::invalid_argument otherwise.
  Warp(Eigen::VectorXd samples, int target_frames);

  /// The identity between two motions of `frames` frames.
  static Warp identity(int frames);
  /// The linear warp between K_ref and K_tgt frames (gamma(t) = t).
  static Warp linear(int reference_frames, int target_frames);

  const Eigen::VectorXd& samples() const { return samples_; }
  int reference_frames() const { return static_cast<int>(samples_.size()); }
  int target_frames() const { return target_frames_; }

  /// Fractional target frame at fractional reference frame `reference_frame` in
  /// [0, K_ref - 1]; throws std::invalid_argument outside that range.
  double operator()(double reference_frame) const;
  /// Normalised gamma(t) for t in [0, 1].
  double gamma(double t) const;

 private:
  Eigen::VectorXd samples_;
  int target_frames_;
};

/// The inverse warp, sampled on the target frames: inverse(w).samples()[j] is the exact
/// fractional reference frame x with w(x) = j (linear in between, like every warp).
Warp inverse(const Warp& warp);

/// outer o inner: reference frame k -> inner(k) -> outer(inner(k)). Requires
/// inner.target_frames() == outer.reference_frames().
Warp compose(const Warp& outer, const Warp& inner);

/// The same normalised gamma sampled between other frame counts (each >= 2).
Warp resample(const Warp& warp, int reference_frames, int target_frames);

/// L1 distance between the normalised warps: mean over t in [0, 1] of |gamma(t) - eta(t)|, in
/// percent of the unit interval (the paper's Table 1 unit). Computed exactly for piecewise-linear
/// warps. The warps may have different frame counts.
double l1_distance_percent(const Warp& gamma, const Warp& eta);

/// Options of random_warp.
struct RandomWarpOptions {
  /// Standard deviation of the warp's log-slope log(gamma'). 0 gives the linear warp; 0.5 gives
  /// slopes mostly between 0.37 and 2.7. Must be finite and in [0, 3].
  double strength = 0.5;
  /// Number of Fourier modes of the log-slope (>= 1, <= 32): higher is wigglier.
  int modes = 3;
  /// Seed of the generator (mt19937_64 with a portable normal transform: the same seed gives the
  /// same warp on every platform).
  std::uint64_t seed = 0;
};

/// A seeded smooth random diffeomorphism of [0, 1]: gamma(t) = int_0^t exp(f) / int_0^1 exp(f),
/// where f is a random trigonometric series with `modes` modes and standard deviation
/// `strength`. Sampled on `reference_frames` frames, valued in target frames.
Warp random_warp(int reference_frames, int target_frames, const RandomWarpOptions& options = {});

/// The motion played at another rate: result frame k is `motion` at fractional frame warp(k),
/// positions linearly interpolated in time. Requires warp.target_frames() == motion.frames(); the
/// result has warp.reference_frames() frames, the same joints and fps. With warp = the alignment
/// of a reference to `motion`, the result plays in sync with the reference.
Motion reparameterize(const Motion& motion, const Warp& warp);

}  // namespace motion_align
