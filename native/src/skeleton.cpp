#include "motion_align/skeleton.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numeric>

namespace motion_align {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool starts_with(const std::string& s, const std::string& p) {
  return s.rfind(p, 0) == 0;
}
bool ends_with(const std::string& s, const std::string& p) {
  return s.size() >= p.size() && s.compare(s.size() - p.size(), p.size(), p) == 0;
}

// Removes "prefix:" and Rigify's DEF-/ORG-/MCH- prefixes.
std::string strip_prefix(const std::string& name) {
  std::string s = name;
  const auto colon = s.rfind(':');
  if (colon != std::string::npos) s = s.substr(colon + 1);
  for (const char* p : {"DEF-", "ORG-", "MCH-", "def-", "org-", "mch-"}) {
    if (starts_with(s, p)) s = s.substr(4);
  }
  return s;
}

const char* const kParts[] = {"hip",      "thigh", "upleg", "leg",     "knee",   "shin",
                              "calf",     "foot",  "ankle", "toe",     "collar", "clavicle",
                              "shoulder", "arm",   "elbow", "forearm", "hand",   "wrist",
                              "finger",   "thumb", "upper", "lower",   "index"};

bool starts_with_part(const std::string& lower_rest) {
  for (const char* p : kParts) {
    if (starts_with(lower_rest, p)) return true;
  }
  return false;
}

// Side and the name with the side marker removed (original case).
std::pair<Side, std::string> split_side(const std::string& name) {
  const std::string s = strip_prefix(name);
  const std::string l = lower(s);
  auto found = [&](Side side, std::size_t pos, std::size_t len) {
    return std::make_pair(side, s.substr(0, pos) + s.substr(pos + len));
  };
  if (starts_with(l, "left")) return found(Side::Left, 0, 4);
  if (starts_with(l, "right")) return found(Side::Right, 0, 5);
  for (const char* sep : {"_", ".", "-", " "}) {
    const std::string sl = std::string("l") + sep, sr = std::string("r") + sep;
    if (starts_with(l, sl)) return found(Side::Left, 0, 2);
    if (starts_with(l, sr)) return found(Side::Right, 0, 2);
    const std::string el = std::string(sep) + "l", er = std::string(sep) + "r";
    if (ends_with(l, el)) return found(Side::Left, l.size() - 2, 2);
    if (ends_with(l, er)) return found(Side::Right, l.size() - 2, 2);
  }
  const auto left = l.find("left");
  if (left != std::string::npos) return found(Side::Left, left, 4);
  const auto right = l.find("right");
  if (right != std::string::npos) return found(Side::Right, right, 5);
  if (s.size() > 1 && (s[0] == 'L' || s[0] == 'R' || s[0] == 'l' || s[0] == 'r')) {
    const bool capital_next = std::isupper(static_cast<unsigned char>(s[1])) != 0;
    if ((std::isupper(static_cast<unsigned char>(s[0])) && capital_next) ||
        starts_with_part(l.substr(1))) {
      return found(l[0] == 'l' ? Side::Left : Side::Right, 0, 1);
    }
  }
  return {Side::None, s};
}

double vertical_range(const Motion& m, int j) {
  const auto z = m.positions.col(3 * j + 2);
  return z.maxCoeff() - z.minCoeff();
}

bool is_arm_part(const std::string& part) {
  for (const char* p : {"shoulder", "collar", "clavicle", "arm", "uparm", "upperarm", "forearm",
                        "lowerarm", "elbow", "hand", "wrist"}) {
    if (part == p) return true;
  }
  return false;
}

}  // namespace

Side joint_side(const std::string& name) {
  return split_side(name).first;
}

std::string body_part(const std::string& name) {
  std::string out;
  for (char c : lower(split_side(name).second)) {
    if (std::isalnum(static_cast<unsigned char>(c))) out += c;
  }
  return out;
}

ArmChains find_arms(const Motion& motion) {
  ArmChains arms;
  for (int j = 0; j < static_cast<int>(motion.joint_names.size()); ++j) {
    const std::string& name = motion.joint_names[j];
    if (!is_arm_part(body_part(name))) continue;
    const Side side = joint_side(name);
    if (side == Side::Left) arms.left.push_back(j);
    if (side == Side::Right) arms.right.push_back(j);
  }
  auto mean_range = [&](const std::vector<int>& joints) {
    double total = 0.0;
    for (int j : joints) total += vertical_range(motion, j);
    return joints.empty() ? -1.0 : total / joints.size();
  };
  const double l = mean_range(arms.left), r = mean_range(arms.right);
  if (l >= 0 || r >= 0) arms.most_vertical = r >= l ? Side::Right : Side::Left;
  return arms;
}

std::vector<std::string> default_keyframe_joints(const Motion& motion) {
  const ArmChains arms = find_arms(motion);
  std::vector<int> chosen;
  if (arms.most_vertical != Side::None) {
    chosen = arms.most_vertical == Side::Right ? arms.right : arms.left;
  } else {
    std::vector<int> order(motion.joints());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return vertical_range(motion, a) > vertical_range(motion, b);
    });
    order.resize(std::min<std::size_t>(3, order.size()));
    std::sort(order.begin(), order.end());
    chosen = order;
  }
  std::vector<std::string> names;
  for (int j : chosen) {
    names.push_back(motion.joint_names.empty() ? "#" + std::to_string(j) : motion.joint_names[j]);
  }
  return names;
}

std::vector<std::string> default_gram_joints(const Motion& motion) {
  const int n = static_cast<int>(motion.joint_names.size());
  std::vector<int> set;
  auto add_first = [&](Side side, std::initializer_list<const char*> parts) {
    for (const char* p : parts) {
      for (int j = 0; j < n; ++j) {
        if (joint_side(motion.joint_names[j]) == side && body_part(motion.joint_names[j]) == p) {
          set.push_back(j);
          return;
        }
      }
    }
  };
  for (Side side : {Side::Left, Side::Right}) {
    add_first(side, {"ankle", "foot"});
    add_first(side, {"knee", "leg", "shin", "lowerleg", "calf"});
    add_first(side, {"upleg", "thigh", "upperleg", "hip"});
  }
  std::vector<int> spine;
  for (int j = 0; j < n; ++j) {
    const std::string part = body_part(motion.joint_names[j]);
    if (joint_side(motion.joint_names[j]) == Side::None &&
        (starts_with(part, "spine") || starts_with(part, "chest") || part == "lowerback")) {
      spine.push_back(j);
    }
  }
  if (!spine.empty()) {
    set.push_back(spine.front());
    if (spine.size() > 1) set.push_back(spine.back());
  }
  const ArmChains arms = find_arms(motion);
  if (arms.most_vertical != Side::None) {
    const auto& arm = arms.most_vertical == Side::Right ? arms.right : arms.left;
    int hand = -1;
    for (int j : arm) {
      const std::string part = body_part(motion.joint_names[j]);
      if (part == "hand" || (hand < 0 && part == "wrist")) hand = j;
    }
    if (hand >= 0) {
      set.push_back(hand);
      for (int j = hand + 1; j < n; ++j) {  // the hand's tip: the next joint on its side
        const std::string part = body_part(motion.joint_names[j]);
        if (joint_side(motion.joint_names[j]) == arms.most_vertical ||
            part == body_part(motion.joint_names[hand]) + "end") {
          if (part.find("finger") != std::string::npos || part.find("index") != std::string::npos ||
              part.find("end") != std::string::npos) {
            set.push_back(j);
          }
          break;
        }
      }
    }
  }
  std::sort(set.begin(), set.end());
  set.erase(std::unique(set.begin(), set.end()), set.end());
  std::vector<std::string> names;
  if (set.size() < 6) {
    for (int j = 0; j < motion.joints(); ++j) set.push_back(j);
    set.erase(set.begin(), set.end() - motion.joints());
  }
  for (int j : set) {
    names.push_back(motion.joint_names.empty() ? "#" + std::to_string(j) : motion.joint_names[j]);
  }
  return names;
}

}  // namespace motion_align
