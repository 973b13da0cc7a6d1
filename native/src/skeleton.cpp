// The canonical body joints, and map_joints() choosing between its two mappers.
#include "motion_align/skeleton.hpp"

#include <algorithm>
#include <stdexcept>
#include <unordered_map>

#include "internal/rig_mapping.hpp"

namespace motion_align {

using namespace internal;  // the mappers' shared vocabulary (rig_mapping.hpp)

namespace {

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
    case MapSource::Markers:
      return "markers";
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
  if (limb_count(map) < 8) {
    JointMap markers = map_by_markers(motion);
    if (limb_count(markers) > limb_count(map)) map = markers;
  }
  if (limb_count(map) < 8 && !motion.parents.empty()) {
    JointMap topo = map_by_topology(motion, pose);
    if (limb_count(topo) > limb_count(map)) map = topo;
  }
  map.centre.resize(map.joint.size());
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
      map.centre[c].clear();
    } else if (joint.find('+') != std::string::npos) {
      std::vector<std::string> parts;
      for (std::size_t start = 0;;) {
        const std::size_t plus = joint.find('+', start);
        parts.push_back(joint.substr(start, plus - start));
        if (plus == std::string::npos) break;
        start = plus + 1;
      }
      const std::vector<int> members = joint_indices(motion, parts, "joint map for '" + name + "'");
      if (map.centre[c] != members) map.source[c] = MapSource::Override;
      map.centre[c] = members;
      map.joint[c] = members.front();
    } else {
      const int j = joint_indices(motion, {joint}, "joint map for '" + name + "'")[0];
      if (map.joint[c] != j || !map.centre[c].empty()) {
        map.source[c] = MapSource::Override;  // confirming keeps the source
      }
      map.joint[c] = j;
      map.centre[c].clear();
    }
  }
  for (std::size_t a = 0; a < map.joint.size(); ++a) {
    for (std::size_t b = a + 1; b < map.joint.size(); ++b) {
      if (map.joint[a] >= 0 && map.joint[a] == map.joint[b] && map.centre[a].empty() &&
          map.centre[b].empty() &&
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
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const int c = kept[i];
    if (map.centre.size() > static_cast<std::size_t>(c) && !map.centre[c].empty()) {
      for (int k = 0; k < motion.frames(); ++k) {
        out.positions.block<1, 3>(k, 3 * static_cast<Eigen::Index>(i)) =
            mapped_position(motion, map, c, k).transpose();
      }
    }
  }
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

Eigen::Vector3d mapped_position(const Motion& motion, const JointMap& map, int canonical,
                                int frame) {
  const auto c = static_cast<std::size_t>(canonical);
  if (map.centre.size() > c && !map.centre[c].empty()) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int j : map.centre[c]) sum += motion.position(frame, j);
    return sum / static_cast<double>(map.centre[c].size());
  }
  return motion.position(frame, map.joint[c]);
}

}  // namespace motion_align
