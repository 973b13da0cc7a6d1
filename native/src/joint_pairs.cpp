#include "internal/joint_pairs.hpp"

#include <algorithm>
#include <unordered_set>

namespace motion_align::internal {

std::string joint_label(const Motion& m, int j) {
  return m.joint_names.empty() ? "#" + std::to_string(j) : m.joint_names[j];
}

std::invalid_argument unnamed_joint_counts(const Motion& reference, const Motion& target) {
  return std::invalid_argument(
      "reference has " + std::to_string(reference.joints()) + " joints and target " +
      std::to_string(target.joints()) +
      ": the joint counts differ and the motions do not name their joints, so nothing says which "
      "joints correspond; give both motions joint names (or parents, to map their skeletons by "
      "topology)");
}

namespace {

JointPairs pairs_by_name(const Motion& reference, const Motion& target,
                         const std::vector<std::string>& joints) {
  std::unordered_set<std::string> seen;
  for (const auto& name : joints) {
    if (!seen.insert(name).second) {
      throw std::invalid_argument("joints: '" + name + "' is listed twice");
    }
  }
  return {joint_indices(reference, joints, "reference"), joint_indices(target, joints, "target"),
          joints};
}

}  // namespace

JointPairs resolve_joints(const Motion& reference, const Motion& target,
                          const std::vector<std::string>& joints) {
  if (!joints.empty()) return pairs_by_name(reference, target, joints);
  JointPairs pairs;
  const bool named = !reference.joint_names.empty() && !target.joint_names.empty();
  if (named) {
    std::unordered_set<std::string> target_names(target.joint_names.begin(),
                                                 target.joint_names.end());
    const bool all_there =
        std::all_of(reference.joint_names.begin(), reference.joint_names.end(),
                    [&](const std::string& n) { return target_names.count(n) > 0; });
    if (all_there) return pairs_by_name(reference, target, reference.joint_names);
  }
  if (reference.joints() != target.joints()) {
    if (!named) throw unnamed_joint_counts(reference, target);
    throw std::invalid_argument("reference has " + std::to_string(reference.joints()) +
                                " joints and target " + std::to_string(target.joints()) +
                                " with different names; pass joints=[...] to choose shared "
                                "joints");
  }
  for (int j = 0; j < reference.joints(); ++j) {
    pairs.reference.push_back(j);
    pairs.target.push_back(j);
    pairs.names.push_back(joint_label(reference, j));
  }
  return pairs;
}

}  // namespace motion_align::internal
