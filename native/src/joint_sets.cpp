#include "internal/joint_sets.hpp"

#include <algorithm>
#include <numeric>

#include "internal/names.hpp"

namespace motion_align::internal {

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

}  // namespace motion_align::internal
