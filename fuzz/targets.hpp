// The fuzz targets' bodies, shared by the libFuzzer executables (fuzz_*.cpp) and the regression
// test that replays the committed corpus (tests/cpp/test_fuzz_corpus.cpp). Each returns normally
// for every input (a result or std::invalid_argument inside) and traps on a broken invariant.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "motion_align/align.hpp"
#include "motion_align/bvh.hpp"
#include "motion_align/normalize.hpp"
#include "motion_align/skeleton.hpp"

namespace motion_align::fuzz {

/// The BVH parser, forward kinematics, retiming and the writer on arbitrary bytes.
inline void bvh_one(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const BvhData bvh = parse_bvh(text, "fuzz");
    if (bvh.frames() * static_cast<long>(bvh.joints.size()) > 2'000'000) return;
    const Motion m = bvh_to_motion(bvh);
    if (!m.positions.allFinite()) __builtin_trap();
    if (bvh.frames() >= 2) (void)format_bvh(retime_bvh(bvh, Warp::linear(3, bvh.frames())));
  } catch (const std::invalid_argument&) {
  }
}

struct Reader {  // decodes bytes into numbers (NaN and Inf included) and choices
  const std::uint8_t* data;
  std::size_t size;
  std::size_t pos = 0;
  std::uint8_t byte() { return pos < size ? data[pos++] : 0; }
  double number() {  // raw doubles (NaN and Inf included) or small integers
    if (byte() & 1) {
      double v = 0.0;
      if (pos + sizeof v <= size) std::memcpy(&v, data + pos, sizeof v);
      pos += sizeof v;
      return v;
    }
    return static_cast<double>(static_cast<std::int8_t>(byte()));
  }
};

inline Motion motion(Reader& r) {
  Motion m;
  const int frames = r.byte() % 40;
  const int joints = r.byte() % 5;
  m.positions.resize(frames, 3 * joints);
  for (int i = 0; i < m.positions.size(); ++i) m.positions.data()[i] = r.number();
  if (r.byte() & 1) {
    for (int j = 0; j < joints; ++j) m.joint_names.push_back("j" + std::to_string(r.byte() % 6));
  }
  m.fps = (r.byte() & 1) ? r.number() : 30.0;
  return m;
}

/// align() on small motions and options decoded from arbitrary bytes.
inline void align_one(const std::uint8_t* data, std::size_t size) {
  Reader r{data, size};
  const Motion a = motion(r);
  const Motion b = motion(r);
  AlignOptions o;
  const auto methods = method_names();
  o.method = parse_method(methods[r.byte() % methods.size()]);
  o.combine = static_cast<Combine>(r.byte() % 3);
  o.anchored = r.byte() & 1;
  o.dp.tolerance = (r.byte() & 1) ? r.number() : 0.1;
  o.dp.neighbourhood = static_cast<int>(r.byte() % 18);
  if (r.byte() & 1) o.dp.anchors = {{r.number(), r.number()}};
  o.coarse_to_fine = (r.byte() & 1) ? CoarseToFine::On : CoarseToFine::Auto;
  o.band = 1 + r.byte() % 20;
  o.dp.threads = 1;
  try {
    const AlignResult res = align(a, b, o);
    const auto& s = res.warp.samples();
    if (s[0] != 0.0 || s[s.size() - 1] != b.frames() - 1) __builtin_trap();
    for (Eigen::Index k = 1; k < s.size(); ++k) {
      if (!(s[k] > s[k - 1]) || !std::isfinite(s[k])) __builtin_trap();
    }
  } catch (const std::invalid_argument&) {
  }
}

/// A skeleton of up to 31 joints: names from the naming families (or none), parents decoded
/// (mostly a tree, sometimes invalid), finite positions (mostly) over up to 24 frames.
inline Motion skeleton(Reader& r) {
  static const char* const kNames[] = {
      "Hips",          "Spine",         "Spine1",       "Chest",       "Neck",
      "Head",          "Head_end",      "LeftShoulder", "LeftArm",     "LeftForeArm",
      "LeftHand",      "LeftUpLeg",     "LeftLeg",      "LeftFoot",    "LeftToeBase",
      "RightShoulder", "RightArm",      "RightForeArm", "RightHand",   "RightUpLeg",
      "RightLeg",      "RightFoot",     "RightToeBase", "LeftCollar",  "LeftHip",
      "LeftKnee",      "LeftAnkle",     "LeftWrist",    "lhand",       "DEF-spine",
      "DEF-spine.003", "DEF-forearm.L", "ORG-hand.R",   "MCH-thigh.L", "mixamorig:LeftHand",
      "Shoulder_L",    "UpperArm_R",    "ShoulderLeft", "ElbowRight",  "WristLeft",
      "SpineBase",     "l_thigh",       "r_shin",       "thigh.R",     "foot.L"};
  Motion m;
  const int frames = r.byte() % 25;
  const int joints = r.byte() % 32;
  m.positions.resize(frames, 3 * joints);
  const bool raw = r.byte() % 8 == 0;  // NaN, Inf and huge values now and then
  for (int i = 0; i < m.positions.size(); ++i) {
    m.positions.data()[i] = raw ? r.number() : static_cast<std::int8_t>(r.byte()) / 8.0;
  }
  const std::uint8_t naming = r.byte() % 3;
  for (int j = 0; j < joints && naming > 0; ++j) {
    const std::uint8_t c = r.byte();
    m.joint_names.push_back(naming == 1 && c < 200 ? kNames[c % std::size(kNames)]
                                                   : "b" + std::to_string(j));
  }
  if (r.byte() % 4 != 0) {
    for (int j = 0; j < joints; ++j) {
      const std::uint8_t c = r.byte();
      m.parents.push_back(c == 255 ? static_cast<int>(r.byte() % 40) - 2
                                   : (j == 0 ? -1 : static_cast<int>(c % j)));
    }
  }
  return m;
}

/// map_joints, canonical_motion, normalisation and align across rigs on decoded skeletons.
inline void rig_one(const std::uint8_t* data, std::size_t size) {
  Reader r{data, size};
  const Motion a = skeleton(r);
  const Motion b = skeleton(r);
  try {
    JointMapOverrides overrides;
    if (r.byte() % 4 == 0 && !a.joint_names.empty()) {
      const auto& canon = canonical_joints();
      overrides.emplace_back(canon[r.byte() % canon.size()],
                             r.byte() % 3 ? a.joint_names[r.byte() % a.joint_names.size()] : "");
    }
    const JointMap ma = map_joints(a, overrides);
    if (ma.joint.size() != canonical_joints().size()) __builtin_trap();
    for (int j : ma.joint) {
      if (j < -1 || j >= a.joints()) __builtin_trap();
    }
    if (ma.mapped() > 0) {
      const Motion ca = canonical_motion(a, ma);
      validate_motion(ca, "canonical", 0);  // its parents form a tree
      const Normalization n = normalization(ca, map_joints(ca), ca, map_joints(ca));
      const Motion back = apply_normalization(ca, n);
      if (a.positions.allFinite() && !back.positions.allFinite()) __builtin_trap();
    }
    AlignOptions o;
    o.match = Match::Canonical;
    o.dp.threads = 1;
    o.method = r.byte() & 1 ? Method::Gram : Method::SrvtR3;
    const AlignResult res = align(a, b, o);
    if (res.reference_joints.size() != res.joints_used.size()) __builtin_trap();
  } catch (const std::invalid_argument&) {
  }
}

}  // namespace motion_align::fuzz
