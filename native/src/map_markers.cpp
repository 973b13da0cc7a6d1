// map_joints() for optical marker sets: canonical joints from marker labels (Vicon Plug-in
// Gait, Helen Hayes, CAST / ISB clusters, Motion Analysis), a joint between markers their centre.
#include <cctype>
#include <string>
#include <unordered_map>
#include <vector>

#include "internal/rig_mapping.hpp"

namespace motion_align::internal {
namespace {

// A label as the vocabulary reads it: after any "Subject:" prefix, upper case, without '.', '_',
// '-' and spaces ("Matt:L.ASIS" -> "LASIS").
std::string marker_key(const std::string& label) {
  const auto colon = label.rfind(':');
  const std::string tail = colon == std::string::npos ? label : label.substr(colon + 1);
  std::string out;
  for (char ch : tail) {
    if (ch == '.' || ch == '_' || ch == '-' || ch == ' ') continue;
    out.push_back(static_cast<char>(std::toupper(static_cast<unsigned char>(ch))));
  }
  return out;
}

using Codes = std::vector<const char*>;

// Each canonical limb joint's marker codes (without the side), alternatives in order of
// preference; an alternative of several codes is their centre.
struct LimbMarkers {
  LimbPart part;
  std::vector<Codes> alternatives;
};

const std::vector<LimbMarkers>& limb_markers() {
  static const std::vector<LimbMarkers> table{
      {kShoulder, {{"CLA"}, {"CLAV"}, {"SC"}}},
      {kUpperArm, {{"SHO"}, {"SHOULDER"}, {"SAE"}, {"ACR"}, {"AC"}}},
      {kForearm, {{"ELB"}, {"ELBOW"}, {"HLE", "HME"}, {"HLE"}, {"EL"}}},
      {kHand,
       {{"WRA", "WRB"}, {"WRI"}, {"WRIST"}, {"USP", "RSP"}, {"US", "RS"}, {"WRR", "WRU"}, {"WRA"}}},
      {kThigh, {{"ASI"}, {"ASIS"}, {"IAS"}, {"GT"}, {"FTC"}}},
      {kShin, {{"KNE", "KNM"}, {"KNE"}, {"KNEE"}, {"FLE", "FME"}, {"FLE"}, {"LE", "ME"}}},
      {kFoot,
       {{"ANK", "MED"},
        {"ANK", "MMA"},
        {"ANK"},
        {"ANKLE"},
        {"FAL", "TAM"},
        {"FAL"},
        {"LMAL"},
        {"MAL"}}},
      {kToe, {{"TOE"}, {"TO"}, {"FM2"}, {"FM1", "FM5"}, {"MT2"}, {"MT1", "MT5"}, {"FMH", "VMH"}}},
  };
  return table;
}

// The trunk's codes (no side, or both sides given in full), alternatives in order of preference.
struct TrunkMarkers {
  Canon canon;
  std::vector<Codes> alternatives;
};

const std::vector<TrunkMarkers>& trunk_markers() {
  static const std::vector<TrunkMarkers> table{
      // The pelvis: between its four iliac spines, else the front pair and the sacrum (which
      // counts for both back ones), else the sacrum.
      {kHips,
       {{"LASI", "RASI", "LPSI", "RPSI"},
        {"LASIS", "RASIS", "LPSIS", "RPSIS"},
        {"LIAS", "RIAS", "LIPS", "RIPS"},
        {"LASI", "RASI", "SACR", "SACR"},
        {"LASI", "RASI", "VSAC", "VSAC"},
        {"LASIS", "RASIS", "VSACRAL", "VSACRAL"},
        {"LASIS", "RASIS", "SACRUM", "SACRUM"},
        {"LASI", "RASI"},
        {"LASIS", "RASIS"},
        {"SACR"},
        {"VSAC"},
        {"VSACRAL"},
        {"SACRUM"}}},
      {kSpine, {{"T10"}, {"T8"}, {"STRN", "T10"}, {"STRN"}}},
      {kChest, {{"CLAV", "C7"}, {"IJ", "C7"}, {"CLAV"}, {"IJ"}}},
      {kNeck, {{"C7"}, {"CV7"}}},
      {kHead,
       {{"LFHD", "RFHD", "LBHD", "RBHD"},
        {"THEA", "FHEA", "RHEA"},
        {"TOPHEAD", "FRONTHEAD", "REARHEAD"},
        {"LFHD", "RFHD"},
        {"HEAD"},
        {"TOPHEAD"}}},
  };
  return table;
}

}  // namespace

JointMap map_by_markers(const Motion& m) {
  JointMap map;
  map.joint.assign(kCanonCount, -1);
  map.source.assign(kCanonCount, MapSource::None);
  map.centre.assign(kCanonCount, {});
  std::unordered_map<std::string, int> index;  // first joint of each key
  for (int j = 0; j < static_cast<int>(m.joint_names.size()); ++j) {
    index.emplace(marker_key(m.joint_names[j]), j);
  }
  if (index.empty()) return map;
  // Side forms of a code: L + code, LEFT + code, code + L.
  auto sided = [&](const char* code, int side) {
    const std::string c = code;
    for (const std::string& key :
         {std::string(side == 0 ? "L" : "R") + c, std::string(side == 0 ? "LEFT" : "RIGHT") + c,
          c + (side == 0 ? "L" : "R")}) {
      const auto it = index.find(key);
      if (it != index.end()) return it->second;
    }
    return -1;
  };
  auto plain = [&](const char* code) {
    const auto it = index.find(code);
    return it == index.end() ? -1 : it->second;
  };
  auto set = [&](int canon, const std::vector<int>& members) {
    map.joint[canon] = members.front();
    map.source[canon] = MapSource::Markers;
    if (members.size() > 1) map.centre[canon] = members;
  };
  for (int s = 0; s < 2; ++s) {
    for (const LimbMarkers& limb_entry : limb_markers()) {
      for (const Codes& codes : limb_entry.alternatives) {
        std::vector<int> members;
        for (const char* code : codes) {
          const int j = sided(code, s);
          if (j < 0) {
            members.clear();
            break;
          }
          members.push_back(j);
        }
        if (!members.empty()) {
          set(limb(s, limb_entry.part), members);
          break;
        }
      }
    }
  }
  for (const TrunkMarkers& trunk : trunk_markers()) {
    for (const Codes& codes : trunk.alternatives) {
      std::vector<int> members;
      for (const char* code : codes) {
        const int j = plain(code);
        if (j < 0) {
          members.clear();
          break;
        }
        members.push_back(j);
      }
      if (!members.empty()) {
        set(trunk.canon, members);
        break;
      }
    }
  }
  map.method = map.mapped() > 0 ? "markers" : "none";
  return map;
}

}  // namespace motion_align::internal
