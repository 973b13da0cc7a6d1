#include "motion_align/motion.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

namespace motion_align {

void validate_motion(const Motion& motion, const std::string& what, int min_frames) {
  const auto& p = motion.positions;
  if (p.cols() == 0) throw std::invalid_argument(what + ": has zero joints");
  if (p.cols() % 3 != 0) {
    throw std::invalid_argument(what + ": positions must have 3 columns per joint, got " +
                                std::to_string(p.cols()));
  }
  if (p.rows() < min_frames) {
    throw std::invalid_argument(what + ": needs at least " + std::to_string(min_frames) +
                                " frames, got " + std::to_string(p.rows()));
  }
  if (!(std::isfinite(motion.fps) && motion.fps > 0)) {
    throw std::invalid_argument(what + ": fps must be positive and finite");
  }
  for (Eigen::Index k = 0; k < p.rows(); ++k) {
    for (Eigen::Index c = 0; c < p.cols(); ++c) {
      if (!std::isfinite(p(k, c))) {
        std::ostringstream os;
        os << what << ": non-finite position (" << p(k, c) << ") at frame " << k << ", joint "
           << c / 3;
        if (static_cast<std::size_t>(c / 3) < motion.joint_names.size()) {
          os << " '" << motion.joint_names[c / 3] << "'";
        }
        throw std::invalid_argument(os.str());
      }
    }
  }
  if (!motion.joint_names.empty()) {
    if (static_cast<int>(motion.joint_names.size()) != motion.joints()) {
      throw std::invalid_argument(what + ": " + std::to_string(motion.joint_names.size()) +
                                  " joint names for " + std::to_string(motion.joints()) +
                                  " joints");
    }
    std::unordered_set<std::string> seen;
    for (const auto& name : motion.joint_names) {
      if (!seen.insert(name).second) {
        throw std::invalid_argument(what + ": duplicate joint name '" + name + "'");
      }
    }
  }
  if (!motion.parents.empty()) {
    const int n = motion.joints();
    if (static_cast<int>(motion.parents.size()) != n) {
      throw std::invalid_argument(what + ": " + std::to_string(motion.parents.size()) +
                                  " parents for " + std::to_string(n) + " joints");
    }
    for (int j = 0; j < n; ++j) {
      const int p = motion.parents[j];
      if (p < -1 || p >= n || p == j) {
        throw std::invalid_argument(what + ": joint " + std::to_string(j) +
                                    " has an invalid parent " + std::to_string(p));
      }
    }
    for (int j = 0; j < n; ++j) {  // a chain longer than n joints would be a cycle
      int steps = 0;
      for (int a = motion.parents[j]; a >= 0; a = motion.parents[a]) {
        if (++steps > n) {
          throw std::invalid_argument(what + ": the parents of joint " + std::to_string(j) +
                                      " form a cycle");
        }
      }
    }
  }
}

std::vector<int> joint_indices(const Motion& motion, const std::vector<std::string>& names,
                               const std::string& what) {
  std::unordered_map<std::string, int> index;
  for (std::size_t j = 0; j < motion.joint_names.size(); ++j) {
    index.emplace(motion.joint_names[j], static_cast<int>(j));
  }
  std::vector<int> out;
  std::string unknown;
  for (const auto& name : names) {
    auto it = index.find(name);
    if (it == index.end()) {
      unknown += (unknown.empty() ? "'" : ", '") + name + "'";
    } else {
      out.push_back(it->second);
    }
  }
  if (!unknown.empty()) {
    throw std::invalid_argument(what + ": unknown joint name(s) " + unknown);
  }
  return out;
}

Motion select_joints(const Motion& motion, const std::vector<int>& indices) {
  Motion out;
  out.fps = motion.fps;
  out.positions.resize(motion.positions.rows(), 3 * static_cast<Eigen::Index>(indices.size()));
  for (std::size_t n = 0; n < indices.size(); ++n) {
    const int j = indices[n];
    if (j < 0 || j >= motion.joints()) {
      throw std::invalid_argument("select_joints: joint index " + std::to_string(j) +
                                  " out of range");
    }
    out.positions.middleCols(3 * n, 3) = motion.positions.middleCols(3 * j, 3);
    if (!motion.joint_names.empty()) out.joint_names.push_back(motion.joint_names[j]);
  }
  if (!motion.parents.empty()) {
    std::unordered_map<int, int> position;
    for (std::size_t n = 0; n < indices.size(); ++n) position.emplace(indices[n], n);
    for (int j : indices) {
      int a = motion.parents[j];
      while (a >= 0 && position.count(a) == 0) a = motion.parents[a];
      out.parents.push_back(a >= 0 ? position[a] : -1);
    }
  }
  return out;
}

}  // namespace motion_align
