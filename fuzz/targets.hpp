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
  o.method = methods[r.byte() % methods.size()];
  o.combine = static_cast<Combine>(r.byte() % 3);
  o.anchored = r.byte() & 1;
  o.dp.tolerance = (r.byte() & 1) ? r.number() : 0.1;
  o.dp.neighbourhood = static_cast<int>(r.byte() % 18);
  if (r.byte() & 1) o.dp.anchors = {{r.number(), r.number()}};
  o.coarse_to_fine = (r.byte() & 1) ? "on" : "auto";
  o.band = 1 + r.byte() % 20;
  o.threads = 1;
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

}  // namespace motion_align::fuzz
