#include "motion_align/features.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace motion_align {

RowMatrix savitzky_golay(const RowMatrix& signal, int half_window, int degree) {
  if (half_window < 0) throw std::invalid_argument("savitzky_golay: half_window must be >= 0");
  if (degree < 0) throw std::invalid_argument("savitzky_golay: degree must be >= 0");
  const int k_frames = static_cast<int>(signal.rows());
  const int h = std::min(half_window, (k_frames - 1) / 2);
  if (h == 0) return signal;
  const int len = 2 * h + 1;
  const int p = std::min(degree, len - 1);
  // weights.row(r): the fit on a window of `len` frames evaluated at its r-th frame.
  Eigen::MatrixXd weights(len, len);
  for (int r = 0; r < len; ++r) {
    Eigen::MatrixXd v(len, p + 1);
    for (int i = 0; i < len; ++i) {
      double x = 1.0;
      for (int c = 0; c <= p; ++c) {
        v(i, c) = x;
        x *= static_cast<double>(i - r) / h;  // scaled for conditioning
      }
    }
    const Eigen::MatrixXd pinv = v.completeOrthogonalDecomposition().pseudoInverse();
    weights.row(r) = pinv.row(0);
  }
  RowMatrix out(signal.rows(), signal.cols());
  for (int k = 0; k < k_frames; ++k) {
    const int start = std::clamp(k - h, 0, k_frames - len);
    const int r = k - start;
    out.row(k) = weights.row(r) * signal.middleRows(start, len);
  }
  return out;
}

RowMatrix cell_velocities(const RowMatrix& signal) {
  if (signal.rows() < 2) throw std::invalid_argument("cell_velocities: needs at least 2 frames");
  const double scale = static_cast<double>(signal.rows() - 1);
  return (signal.bottomRows(signal.rows() - 1) - signal.topRows(signal.rows() - 1)) * scale;
}

int resolved_smoothing(const SrvtOptions& options, int frames) {
  if (options.smoothing >= 0) return options.smoothing;
  return std::max(1, static_cast<int>(std::lround(frames / 100.0)));
}

RowMatrix srvt(const RowMatrix& trajectory, const SrvtOptions& options) {
  if (options.smoothing < -1) throw std::invalid_argument("srvt: smoothing must be >= 0 or -1");
  if (!(std::isfinite(options.speed_guard) && options.speed_guard >= 0)) {
    throw std::invalid_argument("srvt: speed_guard must be finite and >= 0");
  }
  const int frames = static_cast<int>(trajectory.rows());
  const RowMatrix smooth = savitzky_golay(trajectory, resolved_smoothing(options, frames), 2);
  RowMatrix v = cell_velocities(smooth);
  const int dim = static_cast<int>(v.cols());
  // Guard per 3-column group (one joint) so that each joint keeps its own scale.
  const int group = dim % 3 == 0 ? 3 : dim;
  for (int c = 0; c < dim; c += group) {
    auto block = v.middleCols(c, group);
    const double rms = std::sqrt(block.rowwise().squaredNorm().mean());
    const double eps = std::max(options.speed_guard * rms, 1e-12);
    for (Eigen::Index k = 0; k < block.rows(); ++k) {
      const double s2 = block.row(k).squaredNorm();
      block.row(k) /= std::pow(s2 + eps * eps, 0.25);
    }
  }
  return v;
}

RowMatrix srvt_r3(const Motion& motion, const SrvtOptions& options) {
  return srvt(motion.positions, options);
}

}  // namespace motion_align
