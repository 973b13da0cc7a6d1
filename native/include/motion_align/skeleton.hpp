// Reading joint names: sides, body parts, and the default joint sets of the methods.
#pragma once

#include <string>
#include <vector>

#include "motion_align/motion.hpp"

namespace motion_align {

/// Side of a joint as its name tells it.
enum class Side { None, Left, Right };

/// Side of a joint name: "LeftArm", "left_arm", "l_arm", "arm.L", "arm_L", "LArm" (capital L or
/// R followed by a capital), "lhand" (l or r followed by a known body part), with any
/// "prefix:" (Mixamo) and "DEF-"/"ORG-"/"MCH-" (Rigify) stripped.
Side joint_side(const std::string& name);

/// The name without prefix and side, lower case, without separators: "mixamorig:LeftForeArm" ->
/// "forearm", "DEF-upper_arm.L" -> "upperarm", "lhand" -> "hand", "RightHand_end" -> "handend".
std::string body_part(const std::string& name);

/// Joints of the arm (shoulder or collar to hand) on each side, in hierarchy order, and the side
/// whose joints move most in elevation (mean vertical range, Z).
struct ArmChains {
  std::vector<int> left;
  std::vector<int> right;
  Side most_vertical = Side::None;  ///< None when no arm was found by name.
};
ArmChains find_arms(const Motion& motion);

/// Default joints of the keyframe procedure: the arm with the largest vertical range ("the arm
/// holding the racket"); without arm names, the 3 joints with the largest vertical range.
std::vector<std::string> default_keyframe_joints(const Motion& motion);

/// Default active joints of the Gram procedure, the paper's 10 where names allow: ankles, knees,
/// hips, low and high spine, the most vertical arm's hand and the joint after it (its tip).
/// All joints when fewer than 6 of them are found.
std::vector<std::string> default_gram_joints(const Motion& motion);

}  // namespace motion_align
