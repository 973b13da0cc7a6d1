// map_joints() by names: limbs by side and body part, the trunk from names and the hierarchy.
#include <algorithm>
#include <unordered_map>

#include "internal/rig_mapping.hpp"

namespace motion_align::internal {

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

}  // namespace motion_align::internal
