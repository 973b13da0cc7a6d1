// The methods' default joint sets (their policy, read from names).
#pragma once

#include <string>
#include <vector>

#include "motion_align/motion.hpp"

namespace motion_align::internal {

/// Default joints of the keyframe procedure: the arm with the largest vertical range ("the arm
/// holding the racket"); without arm names, the 3 joints with the largest vertical range.
std::vector<std::string> default_keyframe_joints(const Motion& motion);

/// Default active joints of the Gram procedure, the paper's 10 where names allow: ankles, knees,
/// hips, low and high spine, the most vertical arm's hand and the joint after it (its tip).
/// All joints when fewer than 6 of them are found.
std::vector<std::string> default_gram_joints(const Motion& motion);

}  // namespace motion_align::internal
