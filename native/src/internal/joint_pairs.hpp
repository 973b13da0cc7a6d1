// Which joints of two motions align() pairs: by name, or by index for unnamed motions.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "motion_align/motion.hpp"

namespace motion_align::internal {

/// The joint index pairs (reference, target) that align() uses, and their labels.
struct JointPairs {
  std::vector<int> reference;
  std::vector<int> target;
  std::vector<std::string> names;
};

/// Joint j's name, or "#j" for an unnamed motion.
std::string joint_label(const Motion& m, int j);

/// The error for unnamed motions of different joint counts (nothing says which joints
/// correspond).
std::invalid_argument unnamed_joint_counts(const Motion& reference, const Motion& target);

/// `joints` by name in both motions; empty: every reference joint by name when the target has
/// them all, else by index when both have as many joints (std::invalid_argument otherwise).
JointPairs resolve_joints(const Motion& reference, const Motion& target,
                          const std::vector<std::string>& joints);

}  // namespace motion_align::internal
