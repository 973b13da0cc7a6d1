// A warp as few cubic Bezier keys (simplify_warp), and back (warp_of_curve).
#include "motion_align/time_curve.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "motion_align/animation.hpp"

namespace motion_align {
namespace {

// The warp's own slope at reference frame k: a central difference over +-2 frames (one-sided at
// the ends), in target frames per reference frame.
double warp_slope(const Eigen::VectorXd& g, int k) {
  const int n = static_cast<int>(g.size());
  const int a = std::max(0, k - 2), b = std::min(n - 1, k + 2);
  return (g[b] - g[a]) / static_cast<double>(b - a);
}

// Fritsch-Carlson: a slope that keeps both neighbouring Hermite segments monotone (0 <= m <=
// 3 x each secant; 0 where either secant is 0).
double limited(double m, double left_secant, double right_secant) {
  double bound = 3.0 * std::min(left_secant, right_secant);
  if (!(bound > 0.0)) return 0.0;
  return std::clamp(m, 0.0, bound);
}

struct Fit {
  std::vector<int> keys;  // reference frames of the keys, increasing
  Eigen::VectorXd g;      // the warp's samples
};

std::vector<double> slopes_of(const Fit& f) {
  const std::size_t k = f.keys.size();
  std::vector<double> m(k);
  for (std::size_t i = 0; i < k; ++i) {
    const int x = f.keys[i];
    const double left = i > 0 ? (f.g[x] - f.g[f.keys[i - 1]]) / (x - f.keys[i - 1]) : INFINITY;
    const double right = i + 1 < k ? (f.g[f.keys[i + 1]] - f.g[x]) / (f.keys[i + 1] - x) : INFINITY;
    m[i] = limited(warp_slope(f.g, x), left, right);
  }
  return m;
}

// The curve at every reference frame, and the frame farthest from the warp.
double curve_error(const Fit& f, const std::vector<double>& m, int* worst) {
  double max_error = 0.0;
  *worst = -1;
  for (std::size_t i = 0; i + 1 < f.keys.size(); ++i) {
    const int x0 = f.keys[i], x1 = f.keys[i + 1];
    const double h = x1 - x0, y0 = f.g[x0], y1 = f.g[x1];
    for (int x = x0 + 1; x < x1; ++x) {
      const double t = (x - x0) / h, t2 = t * t, t3 = t2 * t;
      const double y = (2 * t3 - 3 * t2 + 1) * y0 + (t3 - 2 * t2 + t) * h * m[i] +
                       (-2 * t3 + 3 * t2) * y1 + (t3 - t2) * h * m[i + 1];
      const double e = std::abs(y - f.g[x]);
      if (e > max_error) {
        max_error = e;
        *worst = x;
      }
    }
  }
  return max_error;
}

TimeCurve curve_of(const Fit& f, const std::vector<double>& m, double max_error) {
  const int k = static_cast<int>(f.keys.size());
  TimeCurve c;
  c.frames.resize(k);
  c.values.resize(k);
  c.slopes.resize(k);
  c.handle_left.resize(k, 2);
  c.handle_right.resize(k, 2);
  for (int i = 0; i < k; ++i) {
    const double x = f.keys[i], y = f.g[f.keys[i]];
    c.frames[i] = x;
    c.values[i] = y;
    c.slopes[i] = m[i];
    const double hl = i > 0 ? (x - f.keys[i - 1]) / 3.0 : (k > 1 ? (f.keys[1] - x) / 3.0 : 1.0);
    const double hr = i + 1 < k ? (f.keys[i + 1] - x) / 3.0 : hl;
    c.handle_left.row(i) << x - hl, y - m[i] * hl;
    c.handle_right.row(i) << x + hr, y + m[i] * hr;
  }
  c.max_error = max_error;
  return c;
}

}  // namespace

TimeCurve simplify_warp(const Warp& warp, const SimplifyOptions& options) {
  if (!(options.tolerance > 0.0) || !std::isfinite(options.tolerance)) {
    throw std::invalid_argument("simplify: tolerance must be a finite number of frames > 0, got " +
                                std::to_string(options.tolerance));
  }
  if (options.max_keys != 0 && options.max_keys < 2) {
    throw std::invalid_argument("simplify: max_keys must be 0 (no limit) or >= 2, got " +
                                std::to_string(options.max_keys));
  }
  Fit f{{0, warp.reference_frames() - 1}, warp.samples()};
  const std::size_t most =
      options.max_keys ? static_cast<std::size_t>(options.max_keys) : f.g.size();
  std::vector<double> m = slopes_of(f);
  int worst = -1;
  double error = curve_error(f, m, &worst);
  // Greedy: a key where the curve is farthest, until within the tolerance.
  while (error > options.tolerance && worst >= 0 && f.keys.size() < most) {
    f.keys.insert(std::upper_bound(f.keys.begin(), f.keys.end(), worst), worst);
    m = slopes_of(f);
    error = curve_error(f, m, &worst);
  }
  // Then drop the keys the curve does without (one pass, latest added first would need history;
  // in frame order is as good: each removal is checked against the whole curve).
  if (error <= options.tolerance) {
    for (std::size_t i = 1; i + 1 < f.keys.size();) {
      Fit trial = f;
      trial.keys.erase(trial.keys.begin() + static_cast<std::ptrdiff_t>(i));
      const std::vector<double> tm = slopes_of(trial);
      int w = -1;
      const double e = curve_error(trial, tm, &w);
      if (e <= options.tolerance) {
        f = std::move(trial);
        m = tm;
        error = e;
      } else {
        ++i;
      }
    }
  }
  TimeCurve out = curve_of(f, m, error);
  out.target_frames = warp.target_frames();
  return out;
}

Eigen::VectorXd evaluate_time_curve(const TimeCurve& curve, const Eigen::VectorXd& frames) {
  const Eigen::Index k = curve.frames.size();
  if (k < 2 || curve.values.size() != k || curve.handle_left.rows() != k ||
      curve.handle_right.rows() != k) {
    throw std::invalid_argument("time curve: needs >= 2 keys with a value and two handles each");
  }
  KeyframedCurves c;
  c.co.resize(k, 2);
  c.co.col(0) = curve.frames;
  c.co.col(1) = curve.values;
  c.handle_left = curve.handle_left;
  c.handle_right = curve.handle_right;
  c.interpolation.assign(static_cast<std::size_t>(k), Interpolation::Bezier);
  c.offsets = {0, static_cast<int>(k)};
  c.extrapolation = {Extrapolation::Constant};
  return evaluate_curves(c, frames).col(0);
}

Warp warp_of_curve(const TimeCurve& curve) {
  const Eigen::Index k = curve.frames.size();
  if (k < 2) throw std::invalid_argument("time curve: needs at least 2 keys");
  const double first = curve.frames[0], last = curve.frames[k - 1];
  if (std::abs(first) > 1e-6 || std::abs(last - std::round(last)) > 1e-6 || last < 1) {
    throw std::invalid_argument("time curve: its keys must run from reference frame 0 to the last");
  }
  const int n = static_cast<int>(std::lround(last)) + 1;
  Eigen::VectorXd g = evaluate_time_curve(curve, Eigen::VectorXd::LinSpaced(n, 0.0, n - 1.0));
  const double tgt_last = curve.target_frames - 1.0;
  if (std::abs(g[0]) > 1e-3 || std::abs(g[n - 1] - tgt_last) > 1e-3) {
    throw std::invalid_argument(
        "time curve: it must start at the target's first frame and end at its last (it runs " +
        std::to_string(g[0]) + " to " + std::to_string(g[n - 1]) + ", the target 0 to " +
        std::to_string(tgt_last) + ")");
  }
  g[0] = 0.0;
  g[n - 1] = tgt_last;
  for (int i = 1; i < n; ++i) {
    if (!(g[i] > g[i - 1])) {
      throw std::invalid_argument(
          "time curve: it must always move forward, but at reference frame " + std::to_string(i) +
          " it goes from target frame " + std::to_string(g[i - 1]) + " to " + std::to_string(g[i]));
    }
  }
  return Warp(g, curve.target_frames);
}

TimeCurve time_curve_from_keys(const Eigen::MatrixX2d& keys, const Eigen::MatrixX2d& handle_left,
                               const Eigen::MatrixX2d& handle_right, int target_frames) {
  const Eigen::Index k = keys.rows();
  if (k < 2 || handle_left.rows() != k || handle_right.rows() != k) {
    throw std::invalid_argument("time curve: keys and both handles must be (K, 2) with K >= 2");
  }
  if (target_frames < 2) throw std::invalid_argument("time curve: target_frames must be >= 2");
  if (!keys.allFinite() || !handle_left.allFinite() || !handle_right.allFinite()) {
    throw std::invalid_argument("time curve: keys and handles must be finite");
  }
  for (Eigen::Index i = 1; i < k; ++i) {
    if (!(keys(i, 0) > keys(i - 1, 0))) {
      throw std::invalid_argument("time curve: key frames must increase (key " + std::to_string(i) +
                                  ")");
    }
  }
  TimeCurve c;
  c.frames = keys.col(0);
  c.values = keys.col(1);
  c.slopes = Eigen::VectorXd::Zero(k);
  c.handle_left = handle_left;
  c.handle_right = handle_right;
  c.target_frames = target_frames;
  return c;
}

}  // namespace motion_align
