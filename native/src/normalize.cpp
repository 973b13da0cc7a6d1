#include "motion_align/normalize.hpp"
#include "internal/median.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace motion_align {
using internal::median_in_place;

namespace {

// Canonical index of `name`, when the map has it, else -1.
int mapped(const JointMap& map, const char* name) {
  const auto& canon = canonical_joints();
  const auto at = static_cast<int>(std::find(canon.begin(), canon.end(), name) - canon.begin());
  return map.joint.empty() || map.joint[at] < 0 ? -1 : at;
}

Eigen::Vector3d ground_pivot(const Motion& m, const JointMap& map) {
  const int hips = mapped(map, "hips");
  Eigen::Vector3d p = hips >= 0 ? mapped_position(m, map, hips, 0) : m.position(0, 0);
  p.z() = 0;
  return p;
}

// Median over frames of the length of joint j's bone (to its parent).
double bone_length(const Motion& m, int j) {
  std::vector<double> lengths(m.frames());
  for (int f = 0; f < m.frames(); ++f) {
    lengths[f] = (m.position(f, j) - m.position(f, m.parents[j])).norm();
  }
  return median_in_place(lengths);
}

}  // namespace

double skeleton_size(const Motion& motion) {
  const int k = motion.frames();
  std::vector<double> lengths(k);
  if (!motion.parents.empty()) {
    double total = 0;
    for (int j = 0; j < motion.joints(); ++j) {
      const int p = motion.parents[j];
      if (p >= 0) total += bone_length(motion, j);
    }
    if (total > 0) return total;
  }
  for (int f = 0; f < k; ++f) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int j = 0; j < motion.joints(); ++j) c += motion.position(f, j);
    c /= motion.joints();
    double s = 0;
    for (int j = 0; j < motion.joints(); ++j) s += (motion.position(f, j) - c).squaredNorm();
    lengths[f] = std::sqrt(s / motion.joints());
  }
  return median_in_place(lengths);
}

std::optional<double> facing(const Motion& motion, const JointMap& map) {
  Eigen::Vector3d left = Eigen::Vector3d::Zero();
  int pairs = 0;
  for (const char* part : {"thigh", "upper_arm", "shoulder"}) {
    const int l = mapped(map, (std::string(part) + ".L").c_str());
    const int r = mapped(map, (std::string(part) + ".R").c_str());
    if (l < 0 || r < 0) continue;
    for (int f = 0; f < motion.frames(); ++f) {
      left += mapped_position(motion, map, l, f) - mapped_position(motion, map, r, f);
    }
    ++pairs;
  }
  left.z() = 0;
  if (pairs == 0 || !(left.norm() > 1e-9 * (1.0 + motion.positions.cwiseAbs().maxCoeff()))) {
    return std::nullopt;
  }
  const Eigen::Vector3d forward = left.cross(Eigen::Vector3d::UnitZ());  // left = up x forward
  return std::atan2(forward.y(), forward.x());
}

Normalization normalization(const Motion& reference, const JointMap& reference_map,
                            const Motion& target, const JointMap& target_map,
                            const NormalizeOptions& options) {
  Normalization n;
  n.pivot_from = ground_pivot(target, target_map);
  n.pivot_to = options.translation ? ground_pivot(reference, reference_map) : n.pivot_from;
  const bool same_tree = !reference.parents.empty() && reference.parents == target.parents;
  if (options.proportions && same_tree) {
    n.bone_scale.assign(target.joints(), 1.0);
    for (int j = 0; j < target.joints(); ++j) {
      if (target.parents[j] < 0) continue;
      const double r = bone_length(reference, j), t = bone_length(target, j);
      if (r > 0 && t > 0 && std::isfinite(r / t)) n.bone_scale[j] = r / t;
    }
  } else if (options.scale) {
    const double r = skeleton_size(reference), t = skeleton_size(target);
    if (r > 0 && t > 0 && std::isfinite(r / t)) n.scale = r / t;
  }
  if (options.heading) {
    const auto a = facing(reference, reference_map), b = facing(target, target_map);
    if (a && b) {
      n.heading_known = true;
      n.heading = std::remainder(*a - *b, 2 * M_PI);
    }
  }
  return n;
}

Motion apply_normalization(const Motion& motion, const Normalization& n) {
  Motion out = motion;
  if (!n.bone_scale.empty()) {
    if (static_cast<int>(n.bone_scale.size()) != motion.joints() ||
        motion.parents.size() != n.bone_scale.size()) {
      throw std::invalid_argument(
          "apply_normalization: bone_scale needs one factor per joint "
          "and the motion's parents");
    }
    // Parents first: a joint is placed once its parent is (any order of joints).
    std::vector<char> placed(motion.joints(), 0);
    for (int j = 0; j < motion.joints(); ++j) {
      std::vector<int> chain;
      for (int a = j; a >= 0 && !placed[a]; a = motion.parents[a]) chain.push_back(a);
      for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
        const int c = *it, p = motion.parents[c];
        if (p >= 0) {
          for (int f = 0; f < motion.frames(); ++f) {
            out.positions.block<1, 3>(f, 3 * c) =
                out.positions.block<1, 3>(f, 3 * p) +
                n.bone_scale[c] * (motion.positions.block<1, 3>(f, 3 * c) -
                                   motion.positions.block<1, 3>(f, 3 * p));
          }
        }
        placed[c] = 1;
      }
    }
  }
  const Motion source = out;
  const Eigen::Matrix3d a =
      n.scale * Eigen::AngleAxisd(n.heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int f = 0; f < motion.frames(); ++f) {
    for (int j = 0; j < motion.joints(); ++j) {
      out.positions.block<1, 3>(f, 3 * j) =
          (n.pivot_to + a * (source.position(f, j) - n.pivot_from)).transpose();
    }
  }
  return out;
}

}  // namespace motion_align
