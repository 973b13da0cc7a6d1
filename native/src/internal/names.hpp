// Reading joint names: sides and body parts.
#pragma once

#include <cctype>
#include <string>
#include <vector>

#include "motion_align/motion.hpp"

namespace motion_align::internal {

inline std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

inline bool starts_with(const std::string& s, const std::string& p) {
  return s.rfind(p, 0) == 0;
}
inline bool ends_with(const std::string& s, const std::string& p) {
  return s.size() >= p.size() && s.compare(s.size() - p.size(), p.size(), p) == 0;
}

// Removes "prefix:" and Rigify's DEF-/ORG-/MCH- prefixes.
inline std::string strip_prefix(const std::string& name) {
  std::string s = name;
  const auto colon = s.rfind(':');
  if (colon != std::string::npos) s = s.substr(colon + 1);
  for (const char* p : {"DEF-", "ORG-", "MCH-", "def-", "org-", "mch-"}) {
    if (starts_with(s, p)) s = s.substr(4);
  }
  return s;
}

/// Vertical range (Z) of joint j over the motion's frames.
double vertical_range(const Motion& m, int j);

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

}  // namespace motion_align::internal
