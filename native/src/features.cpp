#include "motion_align/features.hpp"
#include "internal/banded.hpp"
#include "internal/smoothing.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace motion_align {
using internal::cell_velocities;
using internal::resolved_smoothing;
using internal::savitzky_golay;

namespace {

// SRVT of vectors v (rows) in groups of `group` columns: v / (|v|^2 + eps^2)^(1/4), with eps
// relative to each group's RMS norm.
void srvt_in_place(RowMatrix& v, int group, double guard) {
  for (Eigen::Index c = 0; c < v.cols(); c += group) {
    auto block = v.middleCols(c, group);
    const double rms = std::sqrt(block.rowwise().squaredNorm().mean());
    const double eps = std::max(guard * rms, 1e-12);
    for (Eigen::Index k = 0; k < block.rows(); ++k) {
      const double s2 = block.row(k).squaredNorm();
      block.row(k) /= std::sqrt(std::sqrt(s2 + eps * eps));  // a fourth root, without pow
    }
  }
}

void check_guard(double guard, const char* what) {
  if (!(std::isfinite(guard) && guard >= 0)) {
    throw std::invalid_argument(std::string(what) + " must be finite and >= 0");
  }
}

void check_smoothing(int smoothing) {
  if (smoothing < -1) throw std::invalid_argument("smoothing must be >= 0, or -1 for automatic");
}

Eigen::Vector3d row3(const RowMatrix& m, Eigen::Index k, Eigen::Index j) {
  return m.block<1, 3>(k, 3 * j).transpose();
}

}  // namespace

RowMatrix internal::savitzky_golay(const RowMatrix& signal, int half_window, int degree,
                                   int derivative) {
  if (half_window < 0) throw std::invalid_argument("savitzky_golay: half_window must be >= 0");
  if (degree < 0 || degree > 6) throw std::invalid_argument("savitzky_golay: degree in [0, 6]");
  if (derivative < 0 || derivative > degree) {
    throw std::invalid_argument("savitzky_golay: derivative must be in [0, degree]");
  }
  const int frames = static_cast<int>(signal.rows());
  if (frames < 2) throw std::invalid_argument("savitzky_golay: needs at least 2 frames");
  if (half_window == 0 && derivative == 0) return signal;
  const int len = std::min(std::max(2 * half_window + 1, degree + 1), frames);
  const int p = std::min(degree, len - 1);
  if (derivative > p) return RowMatrix::Zero(signal.rows(), signal.cols());
  const double scale = 0.5 * (len - 1);  // x in [-1, 1] over the window, for conditioning
  double factorial = 1.0;
  for (int i = 2; i <= derivative; ++i) factorial *= i;
  // d-th derivative in t units: c_d d! / scale^d * (K - 1)^d.
  const double unit = factorial * std::pow((frames - 1) / scale, derivative);
  Eigen::MatrixXd weights(len, len);  // row r: the filter evaluated at the r-th frame of a window
  for (int r = 0; r < len; ++r) {
    Eigen::MatrixXd v(len, p + 1);
    for (int i = 0; i < len; ++i) {
      double x = 1.0;
      for (int c = 0; c <= p; ++c) {
        v(i, c) = x;
        x *= (i - r) / scale;
      }
    }
    // Least squares by the normal equations: V^T V is (p+1)^2 and well conditioned, the abscissae
    // being scaled to [-1, 1].
    const Eigen::MatrixXd vt = v.transpose();
    const Eigen::MatrixXd coefficients = (vt * v).ldlt().solve(vt);
    weights.row(r) = unit * coefficients.row(derivative);
  }
  RowMatrix out(signal.rows(), signal.cols());
  for (int k = 0; k < frames; ++k) {
    const int start = std::clamp(k - len / 2, 0, frames - len);
    out.row(k) = weights.row(k - start) * signal.middleRows(start, len);
  }
  return out;
}

RowMatrix internal::cell_velocities(const RowMatrix& signal) {
  if (signal.rows() < 2) throw std::invalid_argument("cell_velocities: needs at least 2 frames");
  const double scale = static_cast<double>(signal.rows() - 1);
  return (signal.bottomRows(signal.rows() - 1) - signal.topRows(signal.rows() - 1)) * scale;
}

int internal::resolved_smoothing(int smoothing, int frames, double divisor, int minimum) {
  if (smoothing >= 0) return smoothing;
  return std::max(minimum, static_cast<int>(std::lround(frames / divisor)));
}

RowMatrix srvt(const RowMatrix& trajectory, const SrvtOptions& options) {
  check_smoothing(options.smoothing);
  check_guard(options.speed_guard, "speed_guard");
  const int frames = static_cast<int>(trajectory.rows());
  const int h = resolved_smoothing(options.smoothing, frames);
  RowMatrix v = cell_velocities(savitzky_golay(trajectory, h, 2));
  const int dim = static_cast<int>(v.cols());
  srvt_in_place(v, dim % 3 == 0 ? 3 : dim, options.speed_guard);
  return v;
}

RowMatrix srvt_r3(const Motion& motion, const SrvtOptions& options) {
  return srvt(motion.positions, options);
}

RowMatrix moving_frames(const Motion& motion, const MovingFrameOptions& options) {
  check_smoothing(options.smoothing);
  check_guard(options.torsion_guard, "torsion_guard");
  check_guard(options.speed_guard, "speed_guard");
  const int frames = motion.frames();
  const int joints = motion.joints();
  const int h = resolved_smoothing(options.smoothing, frames, 40.0, 2);
  const RowMatrix d1 = savitzky_golay(motion.positions, h, 4, 1);
  const RowMatrix d2 = savitzky_golay(motion.positions, h, 4, 2);
  const RowMatrix d3 = savitzky_golay(motion.positions, h, 4, 3);
  RowMatrix w(frames, 3 * joints);
  for (int j = 0; j < joints; ++j) {
    // Scales of the guards: RMS of |c'| and of |c' x c''| over the trajectory.
    double speed2 = 0.0, cross2 = 0.0;
    for (int k = 0; k < frames; ++k) {
      speed2 += row3(d1, k, j).squaredNorm();
      cross2 += row3(d1, k, j).cross(row3(d2, k, j)).squaredNorm();
    }
    const double eps_speed = std::max(1e-3 * std::sqrt(speed2 / frames), 1e-12);
    const double eps_cross = std::max(options.torsion_guard * std::sqrt(cross2 / frames), 1e-12);
    for (int k = 0; k < frames; ++k) {
      const Eigen::Vector3d a = row3(d1, k, j);
      const Eigen::Vector3d cr = a.cross(row3(d2, k, j));
      const double speed = a.norm();
      // |c'| tau and |c'| kappa = |c' x c''| / |c'|^2, both regularised.
      const double tau = cr.dot(row3(d3, k, j)) / (cr.squaredNorm() + eps_cross * eps_cross);
      const double kappa_speed = cr.norm() / (speed * speed + eps_speed * eps_speed);
      w.block<1, 3>(k, 3 * j) << speed * tau, 0.0, kappa_speed;
    }
  }
  RowMatrix q = 0.5 * (w.topRows(frames - 1) + w.bottomRows(frames - 1));
  srvt_in_place(q, 3, options.speed_guard);
  return q;
}

RowMatrix srvt_s2(const Motion& motion, const SrvtOptions& options) {
  check_smoothing(options.smoothing);
  check_guard(options.speed_guard, "speed_guard");
  const int frames = motion.frames();
  const int joints = motion.joints();
  const RowMatrix p =
      savitzky_golay(motion.positions, resolved_smoothing(options.smoothing, frames), 2);
  RowMatrix u(frames, 3 * joints);
  for (int k = 0; k < frames; ++k) {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int j = 0; j < joints; ++j) centre += row3(p, k, j);
    centre /= joints;
    for (int j = 0; j < joints; ++j) {
      const Eigen::Vector3d v = row3(p, k, j) - centre;
      const double n = v.norm();
      u.block<1, 3>(k, 3 * j) = (n > 1e-12 ? Eigen::Vector3d(v / n) : Eigen::Vector3d::UnitZ());
    }
  }
  const RowMatrix du = cell_velocities(u);
  RowMatrix q(frames - 1, 3 * joints);
  for (int k = 0; k < frames - 1; ++k) {
    for (int j = 0; j < joints; ++j) {
      Eigen::Vector3d mid = row3(u, k, j) + row3(u, k + 1, j);
      const double n = mid.norm();
      mid = n > 1e-12 ? Eigen::Vector3d(mid / n) : row3(u, k, j);
      // u x u' has norm |u'| (u' is tangent): the SRVT guard below divides by |u'|^(1/2).
      q.block<1, 3>(k, 3 * j) = mid.cross(row3(du, k, j)).transpose();
    }
  }
  srvt_in_place(q, 3, options.speed_guard);
  return q;
}

namespace {

// Centred interval-midpoint coordinates of both motions and the Procrustes cost between them.
class GramCosts {
 public:
  GramCosts(const Motion& reference, const Motion& target) {
    if (reference.joints() != target.joints()) {
      throw std::invalid_argument("gram: the motions need the same joints");
    }
    for (int a = 0; a < 3; ++a) {
      x1_[a] = midpoints(reference, a);
      x2_[a] = midpoints(target, a);
    }
    n1_ = Eigen::VectorXd::Zero(x1_[0].rows());
    n2_ = Eigen::VectorXd::Zero(x2_[0].rows());
    for (int a = 0; a < 3; ++a) {
      n1_ += x1_[a].rowwise().squaredNorm();
      n2_ += x2_[a].rowwise().squaredNorm();
    }
  }
  Eigen::Index rows() const { return n1_.size(); }
  Eigen::Index cols() const { return n2_.size(); }

  // Costs of reference interval k against target intervals c0 .. c0 + width - 1 into out.
  void row(Eigen::Index k, Eigen::Index c0, Eigen::Index width, double* out) const {
    // cross[a][b][l] = sum_j X1[k][j][a] X2[l][j][b]: the 3 x 3 matrix X1^T X2 of each pair.
    Eigen::VectorXd cross[3][3];
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        cross[a][b] = x2_[b].middleRows(c0, width) * x1_[a].row(k).transpose();
      }
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    for (Eigen::Index l = 0; l < width; ++l) {
      Eigen::Matrix3d m;
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) m(a, b) = cross[a][b][l];
      }
      // Nuclear norm: sum of the singular values = sum of sqrt(eigenvalues of M^T M).
      eig.computeDirect(m.transpose() * m, Eigen::EigenvaluesOnly);
      const double nuclear = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().sum();
      out[l] = std::max(0.0, n1_[k] + n2_[c0 + l] - 2.0 * nuclear);
    }
  }

 private:
  static Eigen::MatrixXd midpoints(const Motion& m, int a) {
    const int joints = m.joints();
    Eigen::MatrixXd x(m.frames() - 1, joints);
    for (int k = 0; k + 1 < m.frames(); ++k) {
      for (int j = 0; j < joints; ++j) {
        x(k, j) = 0.5 * (m.positions(k, 3 * j + a) + m.positions(k + 1, 3 * j + a));
      }
    }
    x.colwise() -= x.rowwise().mean();
    return x;
  }
  Eigen::MatrixXd x1_[3], x2_[3];
  Eigen::VectorXd n1_, n2_;
};

}  // namespace

RowMatrix gram_frame_costs(const Motion& reference, const Motion& target) {
  const GramCosts g(reference, target);
  RowMatrix cost(g.rows(), g.cols());
  for (Eigen::Index k = 0; k < cost.rows(); ++k) g.row(k, 0, cost.cols(), cost.row(k).data());
  return cost;
}

void internal::gram_frame_costs(const Motion& reference, const Motion& target,
                                internal::BandedMatrix& costs) {
  const GramCosts g(reference, target);
  if (costs.rows != g.rows() || costs.cols != g.cols()) {
    throw std::invalid_argument("gram: banded costs of the wrong size");
  }
  costs.data.resize(costs.size());
  for (int k = 0; k < costs.rows; ++k) {
    g.row(k, costs.col_begin[k], costs.col_end[k] - costs.col_begin[k] + 1,
          costs.data.data() + costs.offset[k]);
  }
}

}  // namespace motion_align
