#include "motion_align/warp.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace motion_align {
namespace {

constexpr double kEndpointTolerance = 1e-9;

// Index k with s[k] <= x <= s[k+1] for a strictly increasing s (x clamped to its range).
Eigen::Index segment_of(const Eigen::VectorXd& s, double x) {
  const double* begin = s.data();
  const double* end = begin + s.size();
  const double* it = std::upper_bound(begin, end, x);
  Eigen::Index k = (it - begin) - 1;
  return std::clamp<Eigen::Index>(k, 0, s.size() - 2);
}

// Piecewise-linear interpolation of values v at strictly increasing knots s.
double interpolate(const Eigen::VectorXd& s, const Eigen::VectorXd& v, double x) {
  const Eigen::Index k = segment_of(s, x);
  const double u = (x - s[k]) / (s[k + 1] - s[k]);
  return v[k] + u * (v[k + 1] - v[k]);
}

// A standard normal from a uniform 64-bit generator (Box-Muller): portable, unlike
// std::normal_distribution whose algorithm is implementation-defined.
double portable_normal(std::mt19937_64& rng) {
  constexpr double kTwoPi = 6.283185307179586;
  const double u1 = (static_cast<double>(rng() >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
  const double u2 = static_cast<double>(rng() >> 11) * 0x1.0p-53;          // [0, 1)
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

void require_frames(int frames, const char* what) {
  if (frames < 2) {
    throw std::invalid_argument(std::string(what) + " must be at least 2, got " +
                                std::to_string(frames));
  }
}

}  // namespace

Warp::Warp(Eigen::VectorXd samples, int target_frames)
    : samples_(std::move(samples)), target_frames_(target_frames) {
  require_frames(target_frames_, "warp: target frame count");
  if (samples_.size() < 2) {
    throw std::invalid_argument("warp: needs at least 2 samples, got " +
                                std::to_string(samples_.size()));
  }
  const double last = target_frames_ - 1;
  for (Eigen::Index k = 0; k < samples_.size(); ++k) {
    if (!std::isfinite(samples_[k])) {
      throw std::invalid_argument("warp: non-finite sample at frame " + std::to_string(k));
    }
  }
  if (std::abs(samples_[0]) > kEndpointTolerance) {
    throw std::invalid_argument("warp: first sample must be 0, got " + std::to_string(samples_[0]));
  }
  if (std::abs(samples_[samples_.size() - 1] - last) > kEndpointTolerance * (1 + last)) {
    throw std::invalid_argument(
        "warp: last sample must be target_frames - 1 = " + std::to_string(target_frames_ - 1) +
        ", got " + std::to_string(samples_[samples_.size() - 1]));
  }
  samples_[0] = 0.0;
  samples_[samples_.size() - 1] = last;
  for (Eigen::Index k = 1; k < samples_.size(); ++k) {
    if (!(samples_[k] > samples_[k - 1])) {
      throw std::invalid_argument("warp: samples must be strictly increasing (frame " +
                                  std::to_string(k) + ")");
    }
  }
}

Warp Warp::identity(int frames) {
  return linear(frames, frames);
}

Warp Warp::linear(int reference_frames, int target_frames) {
  require_frames(reference_frames, "warp: reference frame count");
  require_frames(target_frames, "warp: target frame count");
  Eigen::VectorXd s = Eigen::VectorXd::LinSpaced(reference_frames, 0.0, target_frames - 1.0);
  return Warp(std::move(s), target_frames);
}

double Warp::operator()(double reference_frame) const {
  const double last = reference_frames() - 1;
  if (!(reference_frame >= -kEndpointTolerance && reference_frame <= last + kEndpointTolerance)) {
    throw std::invalid_argument("warp: reference frame " + std::to_string(reference_frame) +
                                " outside [0, " + std::to_string(reference_frames() - 1) + "]");
  }
  const double x = std::clamp(reference_frame, 0.0, last);
  const Eigen::Index k = std::min<Eigen::Index>(static_cast<Eigen::Index>(x), samples_.size() - 2);
  return samples_[k] + (x - k) * (samples_[k + 1] - samples_[k]);
}

double Warp::gamma(double t) const {
  return (*this)(t * (reference_frames() - 1)) / (target_frames_ - 1);
}

Warp inverse(const Warp& warp) {
  const Eigen::VectorXd& s = warp.samples();
  const int m = warp.target_frames();
  Eigen::VectorXd h(m);
  Eigen::Index k = 0;
  for (int j = 0; j < m; ++j) {
    while (k + 2 < s.size() && s[k + 1] <= j) ++k;
    h[j] = k + (j - s[k]) / (s[k + 1] - s[k]);
  }
  h[0] = 0.0;
  h[m - 1] = warp.reference_frames() - 1;
  return Warp(std::move(h), warp.reference_frames());
}

Warp compose(const Warp& outer, const Warp& inner) {
  if (inner.target_frames() != outer.reference_frames()) {
    throw std::invalid_argument(
        "compose: inner warp ends on " + std::to_string(inner.target_frames()) +
        " frames but outer warp starts on " + std::to_string(outer.reference_frames()));
  }
  Eigen::VectorXd h(inner.reference_frames());
  for (Eigen::Index k = 0; k < h.size(); ++k) h[k] = outer(inner.samples()[k]);
  return Warp(std::move(h), outer.target_frames());
}

Warp resample(const Warp& warp, int reference_frames, int target_frames) {
  require_frames(reference_frames, "resample: reference frame count");
  require_frames(target_frames, "resample: target frame count");
  Eigen::VectorXd h(reference_frames);
  for (int k = 0; k < reference_frames; ++k) {
    h[k] = (target_frames - 1) * warp.gamma(static_cast<double>(k) / (reference_frames - 1));
  }
  h[0] = 0.0;
  h[reference_frames - 1] = target_frames - 1;
  return Warp(std::move(h), target_frames);
}

double l1_distance_percent(const Warp& gamma, const Warp& eta) {
  // Breakpoints of both piecewise-linear functions on [0, 1]; the difference is linear between
  // consecutive ones, and |linear| integrates exactly (splitting at its root).
  const int n1 = gamma.reference_frames();
  const int n2 = eta.reference_frames();
  std::vector<double> t;
  t.reserve(n1 + n2);
  for (int k = 0; k < n1; ++k) t.push_back(static_cast<double>(k) / (n1 - 1));
  for (int k = 0; k < n2; ++k) t.push_back(static_cast<double>(k) / (n2 - 1));
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  double total = 0.0;
  double d0 = gamma.gamma(t[0]) - eta.gamma(t[0]);
  for (std::size_t n = 1; n < t.size(); ++n) {
    const double d1 = gamma.gamma(t[n]) - eta.gamma(t[n]);
    const double h = t[n] - t[n - 1];
    if ((d0 >= 0) == (d1 >= 0) || d0 == 0 || d1 == 0) {
      total += 0.5 * h * (std::abs(d0) + std::abs(d1));
    } else {
      total += 0.5 * h * (d0 * d0 + d1 * d1) / (std::abs(d0) + std::abs(d1));
    }
    d0 = d1;
  }
  return 100.0 * total;
}

Warp random_warp(int reference_frames, int target_frames, const RandomWarpOptions& options) {
  require_frames(reference_frames, "random_warp: reference frame count");
  require_frames(target_frames, "random_warp: target frame count");
  if (!(std::isfinite(options.strength) && options.strength >= 0 && options.strength <= 3)) {
    throw std::invalid_argument("random_warp: strength must be in [0, 3]");
  }
  if (options.modes < 1 || options.modes > 32) {
    throw std::invalid_argument("random_warp: modes must be in [1, 32]");
  }
  std::mt19937_64 rng(options.seed);
  std::vector<double> a(options.modes), b(options.modes);
  double variance = 0.0;
  for (int n = 0; n < options.modes; ++n) {
    a[n] = portable_normal(rng) / (n + 1);
    b[n] = portable_normal(rng) / (n + 1);
    variance += 1.0 / ((n + 1.0) * (n + 1.0));  // E[a^2 cos^2 + b^2 sin^2] per mode
  }
  const double scale = options.strength / std::sqrt(variance);
  // Cumulative trapezoid of exp(f) on a fine uniform grid, then normalise.
  constexpr double kTwoPi = 6.283185307179586;
  const int fine = std::max(4096, 16 * reference_frames);
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(fine, 0.0, 1.0);
  Eigen::VectorXd cum(fine);
  double prev = 0.0;
  cum[0] = 0.0;
  for (int i = 0; i < fine; ++i) {
    double f = 0.0;
    for (int n = 0; n < options.modes; ++n) {
      f += a[n] * std::cos(kTwoPi * (n + 1) * t[i]) + b[n] * std::sin(kTwoPi * (n + 1) * t[i]);
    }
    const double e = std::exp(scale * f);
    if (i > 0) cum[i] = cum[i - 1] + 0.5 * (prev + e) * (t[i] - t[i - 1]);
    prev = e;
  }
  cum /= cum[fine - 1];
  Eigen::VectorXd s(reference_frames);
  for (int k = 0; k < reference_frames; ++k) {
    s[k] =
        (target_frames - 1) * interpolate(t, cum, static_cast<double>(k) / (reference_frames - 1));
  }
  s[0] = 0.0;
  s[reference_frames - 1] = target_frames - 1;
  return Warp(std::move(s), target_frames);
}

Motion reparameterize(const Motion& motion, const Warp& warp) {
  if (warp.target_frames() != motion.frames()) {
    throw std::invalid_argument("reparameterize: warp targets " +
                                std::to_string(warp.target_frames()) +
                                " frames but the motion has " + std::to_string(motion.frames()));
  }
  Motion out;
  out.joint_names = motion.joint_names;
  out.parents = motion.parents;
  out.fps = motion.fps;
  const int k_out = warp.reference_frames();
  out.positions.resize(k_out, motion.positions.cols());
  const int last = motion.frames() - 1;
  for (int k = 0; k < k_out; ++k) {
    const double x = warp.samples()[k];
    const int f = std::min(static_cast<int>(x), last - 1);
    const double u = x - f;
    out.positions.row(k) = (1.0 - u) * motion.positions.row(f) + u * motion.positions.row(f + 1);
  }
  return out;
}

}  // namespace motion_align
