#include "internal/names.hpp"

namespace motion_align::internal {
namespace {

const char* const kParts[] = {
    "hip",   "thigh",   "upleg",  "leg",      "knee",     "shin",  "calf",  "foot",
    "ankle", "toe",     "collar", "clavicle", "shoulder", "arm",   "elbow", "forearm",
    "hand",  "wrist",   "finger", "thumb",    "upper",    "lower", "index", "femur",
    "tibia", "humerus", "radius", "shldr",    "buttock"};  // the last two: Poser / DAZ (rShldr is
                                                           // the upper arm, rButtock the hip)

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

}  // namespace

double vertical_range(const Motion& m, int j) {
  const auto z = m.positions.col(3 * j + 2);
  return z.maxCoeff() - z.minCoeff();
}

namespace {

bool is_arm_part(const std::string& part) {
  for (const char* p : {"shoulder", "shldr", "collar", "clavicle", "arm", "uparm", "upperarm",
                        "forearm", "lowerarm", "elbow", "hand", "wrist"}) {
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

}  // namespace motion_align::internal
