#include "motion_align/skeleton.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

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

double vertical_range(const Motion& m, int j) {
  const auto z = m.positions.col(3 * j + 2);
  return z.maxCoeff() - z.minCoeff();
}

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

// ---- Joint correspondence across rigs ------------------------------------------------------

namespace motion_align {
namespace {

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

int limb(int side, int part) {
  return kLimbs + 8 * side + part;
}

// Rank of a name's prefix: Rigify deform bones first, then plain names, then ORG-; -1 for
// mechanism bones, which are never body joints.
int prefix_rank(const std::string& name) {
  const auto colon = name.rfind(':');
  const std::string s = lower(colon == std::string::npos ? name : name.substr(colon + 1));
  if (starts_with(s, "def-")) return 0;
  if (starts_with(s, "org-")) return 2;
  if (starts_with(s, "mch-")) return -1;
  return 1;
}

bool one_of(const std::string& part, std::initializer_list<const char*> parts) {
  for (const char* p : parts) {
    if (part == p) return true;
  }
  return false;
}

// The best-ranked joint (prefix rank, then hierarchy order) among those `accept` takes.
template <typename Accept>
int best_joint(const std::vector<std::string>& names, const std::vector<int>& rank, Accept accept) {
  int best = -1;
  for (int j = 0; j < static_cast<int>(names.size()); ++j) {
    if (rank[j] < 0 || !accept(j)) continue;
    if (best < 0 || rank[j] < rank[best]) best = j;
  }
  return best;
}

std::vector<int> ancestors_and_self(const std::vector<int>& parents, int j) {
  std::vector<int> chain;
  for (int a = j; a >= 0; a = parents[a]) chain.push_back(a);
  return chain;
}

int common_ancestor(const std::vector<int>& parents, int a, int b) {
  if (a < 0 || b < 0) return -1;
  const std::vector<int> up = ancestors_and_self(parents, a);
  for (int x = b; x >= 0; x = parents[x]) {
    if (std::find(up.begin(), up.end(), x) != up.end()) return x;
  }
  return -1;
}

bool is_ancestor(const std::vector<int>& parents, int a, int j) {
  for (int x = j; x >= 0; x = parents[x]) {
    if (x == a) return true;
  }
  return false;
}

// Path from `from` (exclusive) down to `to` (inclusive); empty unless `from` is an ancestor.
std::vector<int> path_down(const std::vector<int>& parents, int from, int to) {
  std::vector<int> path;
  for (int x = to; x >= 0 && x != from; x = parents[x]) path.push_back(x);
  if (from >= 0 && !is_ancestor(parents, from, to)) return {};
  std::reverse(path.begin(), path.end());
  return path;
}

bool is_end(const std::string& name) {
  return ends_with(lower(name), "_end") || ends_with(lower(name), "end site");
}

struct Pose {
  Eigen::MatrixXd mean;  // N x 3 mean positions over frames
  double height = 1.0;   // vertical extent of the mean pose (> 0)
};

Pose mean_pose(const Motion& m) {
  Pose pose;
  pose.mean.resize(m.joints(), 3);
  const Eigen::RowVectorXd mean = m.positions.colwise().mean();
  for (int j = 0; j < m.joints(); ++j) pose.mean.row(j) = mean.segment<3>(3 * j);
  const double h = pose.mean.col(2).maxCoeff() - pose.mean.col(2).minCoeff();
  const double w = (pose.mean.colwise().maxCoeff() - pose.mean.colwise().minCoeff()).norm();
  pose.height = h > 0 ? h : (w > 0 ? w : 1.0);
  return pose;
}

double segment(const Pose& pose, int a, int b) {
  return (pose.mean.row(a) - pose.mean.row(b)).norm();
}

// The spine: among `candidates`, the joint nearest the midpoint of `a` and `b` (-1 if none).
int nearest_midpoint(const Pose& pose, const std::vector<int>& candidates, int a, int b) {
  const Eigen::RowVector3d mid = 0.5 * (pose.mean.row(a) + pose.mean.row(b));
  int best = -1;
  for (int j : candidates) {
    if (best < 0 || (pose.mean.row(j) - mid).norm() < (pose.mean.row(best) - mid).norm()) {
      best = j;
    }
  }
  return best;
}

// Names: limbs by side and body part, then the trunk from names and hierarchy.
JointMap map_by_names(const Motion& m, const Pose& pose) {
  JointMap map;
  map.joint.assign(kCanonCount, -1);
  map.source.assign(kCanonCount, MapSource::None);
  const auto& names = m.joint_names;
  const int n = static_cast<int>(names.size());
  if (n == 0) return map;
  std::vector<int> rank(n);
  std::vector<Side> side(n);
  std::vector<std::string> part(n);
  for (int j = 0; j < n; ++j) {
    rank[j] = prefix_rank(names[j]);
    side[j] = joint_side(names[j]);
    part[j] = body_part(names[j]);
  }
  // A generated Rigify rig: its deform (DEF-) bones are the body; its controls ("hips", "chest",
  // "torso", ...) sit elsewhere, so only deform bones are read.
  if (std::count(rank.begin(), rank.end(), 0) >= 10) {
    for (int& r : rank) r = r == 0 ? 0 : -1;
  }
  // The deform twin of an ORG- bone (Rigify: same place), else the bone itself.
  std::unordered_map<std::string, int> index;
  for (int j = 0; j < n; ++j) index.emplace(names[j], j);
  auto deform_twin = [&](int j) {
    if (j < 0 || lower(names[j]).rfind("org-", 0) != 0) return j;
    const auto twin = index.find("DEF-" + names[j].substr(4));
    return twin == index.end() ? j : twin->second;
  };
  // Rigify numbers its spine from the hips: "spine" (the pelvis, head at the hips), "spine.001"...
  const bool numbered_spine =
      std::any_of(part.begin(), part.end(), [](const std::string& p) { return p == "spine001"; });
  auto set = [&](int canon, int j, MapSource source) {
    if (j >= 0 && map.joint[canon] < 0) {
      map.joint[canon] = j;
      map.source[canon] = source;
    }
  };
  for (int s = 0; s < 2; ++s) {
    const Side want = s == 0 ? Side::Left : Side::Right;
    auto find = [&](std::initializer_list<const char*> parts) {
      return best_joint(names, rank,
                        [&](int j) { return side[j] == want && one_of(part[j], parts); });
    };
    const int clavicle = find({"clavicle", "collar", "collarbone"});
    const int shoulder = find({"shoulder", "shldr"});
    const int upper = find({"upperarm", "uparm", "arm", "humerus"});
    const int fore = find({"forearm", "lowerarm", "elbow", "radius"});
    const int wrist = find({"wrist"});
    const int hand = find({"hand"});
    const int thigh = find({"thigh", "upleg", "upperleg", "femur", "hip"});
    const int shin = find({"shin", "calf", "lowerleg", "knee", "leg", "tibia"});
    const int ankle = find({"ankle"});
    const int foot = find({"foot"});
    const int toe = find({"toe", "toes", "toebase", "ball"});
    if (clavicle >= 0) {
      set(limb(s, kShoulder), clavicle, MapSource::Name);
      set(limb(s, kUpperArm), upper >= 0 ? upper : shoulder, MapSource::Name);
    } else if (upper >= 0) {
      set(limb(s, kShoulder), shoulder, MapSource::Name);
      set(limb(s, kUpperArm), upper, MapSource::Name);
    } else {  // joint names without a clavicle (Kinect): the shoulder joint is the upper arm
      set(limb(s, kUpperArm), shoulder, MapSource::Name);
    }
    set(limb(s, kForearm), fore, MapSource::Name);
    set(limb(s, kHand), wrist >= 0 ? wrist : hand, MapSource::Name);
    set(limb(s, kThigh), thigh, MapSource::Name);
    set(limb(s, kShin), shin, MapSource::Name);
    set(limb(s, kFoot), ankle >= 0 ? ankle : foot, MapSource::Name);
    set(limb(s, kToe), toe >= 0 ? toe : (ankle >= 0 ? foot : -1), MapSource::Name);
  }

  const bool tree = !m.parents.empty();
  auto trunk = [&](int j) { return side[j] == Side::None; };
  // Hips: by name, else where the thighs meet, else the root.
  set(kHips,
      best_joint(names, rank,
                 [&](int j) {
                   return trunk(j) &&
                          (one_of(part[j], {"hips", "hip", "pelvis", "spinebase", "hipcenter"}) ||
                           (numbered_spine && part[j] == "spine"));
                 }),
      MapSource::Name);
  if (tree) {
    set(kHips,
        deform_twin(
            common_ancestor(m.parents, map.joint[limb(0, kThigh)], map.joint[limb(1, kThigh)])),
        MapSource::Hierarchy);
  }
  // Chest: where the arms hang from; without a hierarchy, the last chest- or spine-like name.
  if (tree) {
    auto arm_root = [&](int s) {
      const int c = map.joint[limb(s, kShoulder)];
      return c >= 0 ? c : map.joint[limb(s, kUpperArm)];
    };
    const int a = arm_root(0), b = arm_root(1);
    int c = common_ancestor(m.parents, a, b);
    if (c == a || c == b) c = c >= 0 ? m.parents[c] : -1;
    set(kChest, deform_twin(c), MapSource::Hierarchy);
  }
  int last_spine = -1;
  for (int j = 0; j < n; ++j) {
    if (rank[j] >= 0 && trunk(j) && j != map.joint[kHips] &&
        (starts_with(part[j], "chest") || starts_with(part[j], "spine") ||
         one_of(part[j], {"upperchest", "thorax", "spineshoulder"}))) {
      if (last_spine < 0 || rank[j] <= rank[last_spine]) last_spine = j;
    }
  }
  set(kChest, last_spine, MapSource::Name);
  // Neck and head: by name, else up the chain above the chest that carries no arm.
  set(kNeck,
      best_joint(names, rank,
                 [&](int j) {
                   return trunk(j) && part[j].find("neck") != std::string::npos &&
                          (map.joint[kChest] < 0 || j != map.joint[kChest]);
                 }),
      MapSource::Name);
  set(kHead, best_joint(names, rank, [&](int j) { return trunk(j) && part[j] == "head"; }),
      MapSource::Name);
  if (tree && map.joint[kChest] >= 0 && (map.joint[kNeck] < 0 || map.joint[kHead] < 0)) {
    std::vector<int> chain;
    int at = map.joint[kChest];
    for (;;) {
      // The highest child that carries no arm, read bones first (ignored ones only lead on).
      int next = -1;
      for (int j = 0; j < n; ++j) {
        if (m.parents[j] != at) continue;
        bool carries_arm = false;
        for (int s = 0; s < 2; ++s) {
          for (int p : {kShoulder, kUpperArm}) {
            const int a = map.joint[limb(s, p)];
            carries_arm = carries_arm || (a >= 0 && is_ancestor(m.parents, j, a));
          }
        }
        const bool better =
            next < 0 || (rank[j] >= 0) > (rank[next] >= 0) ||
            ((rank[j] >= 0) == (rank[next] >= 0) && pose.mean(j, 2) > pose.mean(next, 2));
        if (!carries_arm && better) next = j;
      }
      if (next < 0) break;
      if (rank[next] >= 0) chain.push_back(next);
      at = next;
    }
    // The chain ends in a leaf: an End Site or a bone's tail, above the head.
    if (!chain.empty() && chain.back() == at && (chain.size() > 1 || is_end(names[at]))) {
      chain.pop_back();
    }
    // Rigify numbers its spine up to the head (spine.006): the last numbered one is the head.
    while (chain.size() > 1 && starts_with(part[chain.front()], "spine") &&
           !starts_with(part[chain.back()], "spine")) {
      chain.pop_back();
    }
    if (!chain.empty()) {
      set(kHead, chain.back(), MapSource::Hierarchy);
      if (chain.size() > 1) set(kNeck, chain.front(), MapSource::Hierarchy);
    }
  }
  // Spine: between hips and chest, the joint nearest their midpoint.
  if (map.joint[kHips] >= 0 && map.joint[kChest] >= 0) {
    const int hips = map.joint[kHips], chest = map.joint[kChest];
    std::vector<int> candidates;
    if (tree) {
      candidates = path_down(m.parents, hips, chest);
      if (!candidates.empty()) candidates.pop_back();  // the chest itself
    } else {
      for (int j = 0; j < n; ++j) {
        if (rank[j] >= 0 && trunk(j) && j != hips && j != chest &&
            (starts_with(part[j], "spine") || one_of(part[j], {"lowerback", "abdomen"}))) {
          candidates.push_back(j);
        }
      }
    }
    set(kSpine, nearest_midpoint(pose, candidates, hips, chest),
        tree ? MapSource::Hierarchy : MapSource::Name);
  }
  map.method = "names";
  return map;
}

// For every joint, the summed segment length of its longest branch down to a leaf.
std::vector<double> reaches(const std::vector<std::vector<int>>& children,
                            const std::vector<int>& parents, const Pose& pose) {
  const int n = static_cast<int>(children.size());
  std::vector<int> order;  // parents before children
  for (int r = 0; r < n; ++r) {
    if (parents[r] >= 0) continue;
    for (std::vector<int> stack{r}; !stack.empty();) {
      const int j = stack.back();
      stack.pop_back();
      order.push_back(j);
      stack.insert(stack.end(), children[j].begin(), children[j].end());
    }
  }
  std::vector<double> reach(n, 0.0);
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    for (int c : children[*it]) reach[*it] = std::max(reach[*it], segment(pose, *it, c) + reach[c]);
  }
  return reach;
}

// The chain from `start` down its longest branch (by summed segment length) to a leaf.
std::vector<int> main_chain(const std::vector<std::vector<int>>& children,
                            const std::vector<double>& reach, const Pose& pose, int start) {
  std::vector<int> chain{start};
  for (int at = start; !children[at].empty();) {
    int next = children[at][0];
    for (int c : children[at]) {
      if (segment(pose, at, c) + reach[c] > segment(pose, at, next) + reach[next]) next = c;
    }
    chain.push_back(next);
    at = next;
  }
  return chain;
}

// A limb chain from `attach` (hips or a spine joint), coincident joints collapsed onto the first.
std::vector<int> collapsed_chain(int attach, const std::vector<int>& chain, const Pose& pose) {
  std::vector<int> out{attach};
  for (int j : chain) {
    if (segment(pose, out.back(), j) > 1e-3 * pose.height) out.push_back(j);
  }
  return out;
}

double pair_length(const std::vector<int>& c, std::size_t i, const Pose& pose) {
  return i + 2 < c.size() ? segment(pose, c[i], c[i + 1]) + segment(pose, c[i + 1], c[i + 2]) : -1;
}

// Joints of a pair of limbs (legs or arms), each given as its chain below `attach`: after the
// first segment (pelvis or clavicle), the two consecutive segments of largest summed length are
// thigh and shin (upper arm and forearm), at the same place in both limbs (the sum over both
// decides, so one odd bone does not); the joints around them follow. Returns per limb
// [before, a, b, c, after] (-1 where absent); `before` is the chain's first joint when not `a`.
std::array<std::array<int, 5>, 2> limb_pair(const std::array<int, 2>& attach,
                                            const std::array<std::vector<int>, 2>& chains,
                                            const Pose& pose) {
  std::array<std::vector<int>, 2> c;
  for (int s = 0; s < 2; ++s) c[s] = collapsed_chain(attach[s], chains[s], pose);
  auto best_index = [&](auto length) {
    std::size_t best = 0;
    double best_len = -1;
    for (std::size_t i = 1; i + 2 < std::max(c[0].size(), c[1].size()); ++i) {
      const double len = length(i);
      if (len > best_len) {
        best_len = len;
        best = i;
      }
    }
    return best_len > 0 ? best : 0;
  };
  const std::size_t shared = best_index([&](std::size_t i) {
    const double a = pair_length(c[0], i, pose), b = pair_length(c[1], i, pose);
    return a < 0 || b < 0 ? -1.0 : a + b;
  });
  std::array<std::array<int, 5>, 2> out;
  for (int s = 0; s < 2; ++s) {
    out[s] = {-1, -1, -1, -1, -1};
    const std::size_t i =
        shared > 0 ? shared : best_index([&](std::size_t k) { return pair_length(c[s], k, pose); });
    if (i == 0) continue;
    out[s][0] = chains[s].front() != c[s][i] ? chains[s].front() : -1;
    out[s][1] = c[s][i];
    out[s][2] = c[s][i + 1];
    out[s][3] = c[s][i + 2];
    out[s][4] = i + 3 < c[s].size() ? c[s][i + 3] : -1;
  }
  return out;
}

// Topology: the hierarchy and the mean pose, without names.
JointMap map_by_topology(const Motion& m, const Pose& pose) {
  JointMap map;
  map.joint.assign(kCanonCount, -1);
  map.source.assign(kCanonCount, MapSource::None);
  map.method = "none";
  const int n = m.joints();
  const auto& parents = m.parents;
  std::vector<std::vector<int>> children(n);
  for (int j = 0; j < n; ++j) {
    if (parents[j] >= 0) children[parents[j]].push_back(j);
  }
  const std::vector<double> reach = reaches(children, parents, pose);
  auto subtree_leaves = [&](int root) {
    std::vector<int> leaves, stack{root};
    while (!stack.empty()) {
      const int j = stack.back();
      stack.pop_back();
      if (children[j].empty()) leaves.push_back(j);
      for (int c : children[j]) stack.push_back(c);
    }
    return leaves;
  };
  auto lowest = [&](const std::vector<int>& joints) {
    int best = -1;
    for (int j : joints) {
      if (best < 0 || pose.mean(j, 2) < pose.mean(best, 2)) best = j;
    }
    return best;
  };
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  std::vector<int> leaves;
  for (int j = 0; j < n; ++j) {
    if (children[j].empty()) leaves.push_back(j);
  }
  // Hips: walking up from the lowest leaf, the first joint with another branch reaching as low.
  const int foot_a = lowest(leaves);
  int hips = -1, foot_b = -1;
  for (int at = foot_a; parents[at] >= 0 && hips < 0; at = parents[at]) {
    const int up = parents[at];
    for (int c : children[up]) {
      if (c == at) continue;
      const int low = lowest(subtree_leaves(c));
      if (pose.mean(low, 2) < pose.mean(foot_a, 2) + 0.25 * pose.height &&
          pose.mean(low, 2) < pose.mean(up, 2) - 0.25 * pose.height) {
        hips = up;
        foot_b = low;
        break;
      }
    }
  }
  if (hips < 0) return map;
  auto branch_of = [&](int leaf) {  // hips' child on the way to the leaf
    int x = leaf;
    while (parents[x] != hips) x = parents[x];
    return x;
  };
  const int leg_roots[2] = {branch_of(foot_a), branch_of(foot_b)};
  // Spine: the path to the highest leaf outside the legs.
  int top = -1;
  for (int j : leaves) {
    if (!is_ancestor(parents, hips, j) || is_ancestor(parents, leg_roots[0], j) ||
        is_ancestor(parents, leg_roots[1], j)) {
      continue;
    }
    if (top < 0 || pose.mean(j, 2) > pose.mean(top, 2)) top = j;
  }
  if (top < 0) return map;
  const std::vector<int> spine_path = path_down(parents, hips, top);
  // Arms: the two longest branches hanging off the spine path (not the legs).
  std::vector<std::pair<double, int>> branches;
  for (int s : spine_path) {
    for (int c : children[s]) {
      if (std::find(spine_path.begin(), spine_path.end(), c) != spine_path.end()) continue;
      const std::vector<int> chain = main_chain(children, reach, pose, c);
      double len = segment(pose, s, c);
      for (std::size_t i = 1; i < chain.size(); ++i) len += segment(pose, chain[i - 1], chain[i]);
      branches.emplace_back(len, c);
    }
  }
  std::sort(branches.rbegin(), branches.rend());
  map.method = "topology";
  auto put = [&](int canon, int j) {
    if (j >= 0) {
      map.joint[canon] = j;
      map.source[canon] = MapSource::Topology;
    }
  };
  put(kHips, hips);
  auto legs = limb_pair({hips, hips},
                        {main_chain(children, reach, pose, leg_roots[0]),
                         main_chain(children, reach, pose, leg_roots[1])},
                        pose);
  const bool has_arms = branches.size() >= 2;
  std::array<std::array<int, 5>, 2> arms{};
  if (has_arms) {
    const int a = branches[0].second, b = branches[1].second;
    arms = limb_pair({parents[a], parents[b]},
                     {main_chain(children, reach, pose, a), main_chain(children, reach, pose, b)},
                     pose);
  }
  // Left and right: left = up x forward, forward from the toes, else the knees, else the travel.
  Eigen::Vector3d forward = Eigen::Vector3d::Zero();
  for (int s = 0; s < 2; ++s) {
    if (legs[s][4] >= 0)
      forward += (pose.mean.row(legs[s][4]) - pose.mean.row(legs[s][3])).transpose();
  }
  forward.z() = 0;
  if (forward.norm() < 0.02 * pose.height) {  // no toes: knees bend forward
    for (int s = 0; s < 2; ++s) {
      if (legs[s][3] < 0) continue;
      forward += (pose.mean.row(legs[s][2]) -
                  0.5 * (pose.mean.row(legs[s][1]) + pose.mean.row(legs[s][3])))
                     .transpose();
    }
    forward.z() = 0;
  }
  if (forward.norm() < 0.02 * pose.height) {
    const auto h = m.positions.middleCols(3 * hips, 3);
    forward = (h.row(h.rows() - 1) - h.row(0)).transpose();
    forward.z() = 0;
    map.sides_guessed = forward.norm() < 0.1 * pose.height;
  }
  const Eigen::Vector3d left = Eigen::Vector3d::UnitZ().cross(forward);
  auto leftness = [&](const std::array<int, 5>& limb) {  // of its three main joints
    double sum = 0;
    for (int i = 1; i <= 3; ++i) sum += limb[i] < 0 ? 0.0 : pose.mean.row(limb[i]).dot(left);
    return sum;
  };
  if (leftness(legs[0]) < leftness(legs[1])) std::swap(legs[0], legs[1]);
  if (has_arms && leftness(arms[0]) < leftness(arms[1])) std::swap(arms[0], arms[1]);
  for (int s = 0; s < 2; ++s) {
    put(limb(s, kThigh), legs[s][1]);
    put(limb(s, kShin), legs[s][2]);
    put(limb(s, kFoot), legs[s][3]);
    put(limb(s, kToe), legs[s][4]);
    if (!has_arms) continue;
    put(limb(s, kShoulder), arms[s][0]);
    put(limb(s, kUpperArm), arms[s][1]);
    put(limb(s, kForearm), arms[s][2]);
    put(limb(s, kHand), arms[s][3]);
  }
  // Chest: where the arms hang from the spine path; neck and head above it.
  if (has_arms) {
    const int chest = common_ancestor(parents, branches[0].second, branches[1].second);
    const auto at = std::find(spine_path.begin(), spine_path.end(), chest);
    if (at != spine_path.end()) {
      put(kChest, chest);
      std::vector<int> above(at + 1, spine_path.end());
      // The head is where the face's bones (eyes, jaw, ...) branch off, moved down onto the
      // first of the joints at its place; without a face, the path's last joint but its leaf
      // (an End Site or a bone's tail).
      auto face = std::find_if(above.begin() + std::min<std::size_t>(1, above.size()), above.end(),
                               [&](int j) { return children[j].size() >= 3; });
      if (face != above.end()) {
        while (face - above.begin() > 1 && segment(pose, *face, *(face - 1)) < 1e-3 * pose.height) {
          --face;
        }
        above.erase(face + 1, above.end());
      } else if (above.size() > 1) {
        above.pop_back();
      }
      if (!above.empty()) put(kHead, above.back());
      if (above.size() > 1) put(kNeck, above.front());
      put(kSpine, nearest_midpoint(pose, std::vector<int>(spine_path.begin(), at), hips, chest));
    }
  }
  return map;
}

int limb_count(const JointMap& map) {
  int count = 0;
  for (int c = kLimbs; c < kCanonCount; ++c) count += map.joint[c] >= 0;
  return count;
}

}  // namespace

const std::vector<std::string>& canonical_joints() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out{"hips", "spine", "chest", "neck", "head"};
    for (const char* side : {".L", ".R"}) {
      for (const char* part :
           {"shoulder", "upper_arm", "forearm", "hand", "thigh", "shin", "foot", "toe"}) {
        out.push_back(std::string(part) + side);
      }
    }
    return out;
  }();
  return names;
}

const std::vector<int>& canonical_parents() {
  static const std::vector<int> parents = [] {
    std::vector<int> out{-1, kHips, kSpine, kChest, kNeck};
    for (int s = 0; s < 2; ++s) {
      out.insert(out.end(), {kChest, limb(s, kShoulder), limb(s, kUpperArm), limb(s, kForearm),
                             kHips, limb(s, kThigh), limb(s, kShin), limb(s, kFoot)});
    }
    return out;
  }();
  return parents;
}

const char* map_source_name(MapSource source) {
  switch (source) {
    case MapSource::None:
      return "none";
    case MapSource::Name:
      return "name";
    case MapSource::Hierarchy:
      return "hierarchy";
    case MapSource::Topology:
      return "topology";
    case MapSource::Override:
      return "override";
  }
  return "?";
}

int JointMap::mapped() const {
  return static_cast<int>(std::count_if(joint.begin(), joint.end(), [](int j) { return j >= 0; }));
}

JointMap map_joints(const Motion& motion, const JointMapOverrides& overrides) {
  validate_motion(motion, "map_joints", 1);
  const Pose pose = mean_pose(motion);
  JointMap map = map_by_names(motion, pose);
  if (limb_count(map) < 8 && !motion.parents.empty()) {
    JointMap topo = map_by_topology(motion, pose);
    if (limb_count(topo) > limb_count(map)) map = topo;
  }
  const auto& canon = canonical_joints();
  for (const auto& [name, joint] : overrides) {
    const auto at = std::find(canon.begin(), canon.end(), name);
    if (at == canon.end()) {
      std::string valid;
      for (const auto& c : canon) valid += (valid.empty() ? "" : ", ") + c;
      throw std::invalid_argument("joint map: unknown canonical joint '" + name +
                                  "'; valid: " + valid);
    }
    const auto c = at - canon.begin();
    if (joint.empty()) {
      map.joint[c] = -1;
      map.source[c] = MapSource::None;
    } else {
      const int j = joint_indices(motion, {joint}, "joint map for '" + name + "'")[0];
      if (map.joint[c] != j) map.source[c] = MapSource::Override;  // confirming keeps the source
      map.joint[c] = j;
    }
  }
  for (std::size_t a = 0; a < map.joint.size(); ++a) {
    for (std::size_t b = a + 1; b < map.joint.size(); ++b) {
      if (map.joint[a] >= 0 && map.joint[a] == map.joint[b] &&
          (map.source[a] == MapSource::Override || map.source[b] == MapSource::Override)) {
        throw std::invalid_argument("joint map: '" + motion.joint_names[map.joint[a]] +
                                    "' is mapped to both '" + canon[a] + "' and '" + canon[b] +
                                    "'");
      }
    }
  }
  return map;
}

Motion canonical_motion(const Motion& motion, const JointMap& map) {
  const auto& canon = canonical_joints();
  if (map.joint.size() != canon.size()) {
    throw std::invalid_argument("canonical_motion: the joint map has " +
                                std::to_string(map.joint.size()) + " entries, not " +
                                std::to_string(canon.size()));
  }
  std::vector<int> indices, kept;
  for (std::size_t c = 0; c < canon.size(); ++c) {
    if (map.joint[c] >= 0) {
      indices.push_back(map.joint[c]);
      kept.push_back(static_cast<int>(c));
    }
  }
  Motion out = select_joints(motion, indices);
  out.joint_names.clear();
  out.parents.clear();
  const auto& parents = canonical_parents();
  for (int c : kept) {
    out.joint_names.push_back(canon[c]);
    int p = parents[c];
    while (p >= 0 && map.joint[p] < 0) p = parents[p];
    const auto at = std::find(kept.begin(), kept.end(), p);
    out.parents.push_back(p >= 0 ? static_cast<int>(at - kept.begin()) : -1);
  }
  return out;
}

}  // namespace motion_align
