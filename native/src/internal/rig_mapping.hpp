// What the two mappers of map_joints() share: the canonical joints' indices, name ranking, tree
// helpers and the mean pose.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <initializer_list>
#include <string>
#include <vector>

#include "internal/names.hpp"
#include "motion_align/skeleton.hpp"

namespace motion_align::internal {

enum Canon {
  kHips,
  kSpine,
  kChest,
  kNeck,
  kHead,
  kLimbs,  // first limb joint; per side: + 8 * side + LimbPart
  kCanonCount = kLimbs + 16,
};
enum LimbPart { kShoulder, kUpperArm, kForearm, kHand, kThigh, kShin, kFoot, kToe };

inline int limb(int side, int part) {
  return kLimbs + 8 * side + part;
}

// Rank of a name's prefix: Rigify deform bones first, then plain names, then ORG-; -1 for
// mechanism bones, which are never body joints.
inline int prefix_rank(const std::string& name) {
  const auto colon = name.rfind(':');
  const std::string s = lower(colon == std::string::npos ? name : name.substr(colon + 1));
  if (starts_with(s, "def-")) return 0;
  if (starts_with(s, "org-")) return 2;
  if (starts_with(s, "mch-")) return -1;
  return 1;
}

inline bool one_of(const std::string& part, std::initializer_list<const char*> parts) {
  for (const char* p : parts) {
    if (part == p) return true;
  }
  return false;
}

// The best-ranked joint (prefix rank, then hierarchy order) among those `accept` takes.
template <typename Accept>
inline int best_joint(const std::vector<std::string>& names, const std::vector<int>& rank,
                      Accept accept) {
  int best = -1;
  for (int j = 0; j < static_cast<int>(names.size()); ++j) {
    if (rank[j] < 0 || !accept(j)) continue;
    if (best < 0 || rank[j] < rank[best]) best = j;
  }
  return best;
}

inline std::vector<int> ancestors_and_self(const std::vector<int>& parents, int j) {
  std::vector<int> chain;
  for (int a = j; a >= 0; a = parents[a]) chain.push_back(a);
  return chain;
}

inline int common_ancestor(const std::vector<int>& parents, int a, int b) {
  if (a < 0 || b < 0) return -1;
  const std::vector<int> up = ancestors_and_self(parents, a);
  for (int x = b; x >= 0; x = parents[x]) {
    if (std::find(up.begin(), up.end(), x) != up.end()) return x;
  }
  return -1;
}

inline bool is_ancestor(const std::vector<int>& parents, int a, int j) {
  for (int x = j; x >= 0; x = parents[x]) {
    if (x == a) return true;
  }
  return false;
}

// Path from `from` (exclusive) down to `to` (inclusive); empty unless `from` is an ancestor.
inline std::vector<int> path_down(const std::vector<int>& parents, int from, int to) {
  std::vector<int> path;
  for (int x = to; x >= 0 && x != from; x = parents[x]) path.push_back(x);
  if (from >= 0 && !is_ancestor(parents, from, to)) return {};
  std::reverse(path.begin(), path.end());
  return path;
}

inline bool is_end(const std::string& name) {
  return ends_with(lower(name), "_end") || ends_with(lower(name), "end site");
}

struct Pose {
  Eigen::MatrixXd mean;  // N x 3 mean positions over frames
  double height = 1.0;   // vertical extent of the mean pose (> 0)
};

inline Pose mean_pose(const Motion& m) {
  Pose pose;
  pose.mean.resize(m.joints(), 3);
  const Eigen::RowVectorXd mean = m.positions.colwise().mean();
  for (int j = 0; j < m.joints(); ++j) pose.mean.row(j) = mean.segment<3>(3 * j);
  const double h = pose.mean.col(2).maxCoeff() - pose.mean.col(2).minCoeff();
  const double w = (pose.mean.colwise().maxCoeff() - pose.mean.colwise().minCoeff()).norm();
  pose.height = h > 0 ? h : (w > 0 ? w : 1.0);
  return pose;
}

inline double segment(const Pose& pose, int a, int b) {
  return (pose.mean.row(a) - pose.mean.row(b)).norm();
}

// The spine: among `candidates`, the joint nearest the midpoint of `a` and `b` (-1 if none).
inline int nearest_midpoint(const Pose& pose, const std::vector<int>& candidates, int a, int b) {
  const Eigen::RowVector3d mid = 0.5 * (pose.mean.row(a) + pose.mean.row(b));
  int best = -1;
  for (int j : candidates) {
    if (best < 0 || (pose.mean.row(j) - mid).norm() < (pose.mean.row(best) - mid).norm()) {
      best = j;
    }
  }
  return best;
}

/// Names: limbs by side and body part, then the trunk from names and hierarchy.
JointMap map_by_names(const Motion& m, const Pose& pose);
/// Topology: the hierarchy and the mean pose, without names.
JointMap map_by_topology(const Motion& m, const Pose& pose);

/// Canonical joints from an optical marker set's labels (map_joints()); every joint unmapped when
/// the labels are not a marker set's.
JointMap map_by_markers(const Motion& m);

}  // namespace motion_align::internal
