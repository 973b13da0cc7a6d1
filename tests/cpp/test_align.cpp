#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "internal/grid_dp.hpp"
#include "motion_align/align.hpp"
#include "motion_align/bvh.hpp"
#include "motion_align/problem.hpp"

namespace ma = motion_align;

namespace {

constexpr double kReflexivityPercent = 0.01;  // align(R, R): the identity (measured 0.000)
// A known warp of 150 karate frames recovered within this L1 % (measured 0.087).
constexpr double kKnownWarpPercent = 0.13;
// prepare()'s mismatch on 1/16 of the CMU 131 pair's grid against the whole grid's, relative
// (measured 0.5161 against 0.5105: 1.1 %; 0.5131 on the 250,000 cells of before).
constexpr double kCoarseMismatchRelative = 0.02;

ma::Motion sample(const char* name) {
  return ma::bvh_to_motion(ma::read_bvh(std::string(MOTION_ALIGN_TEST_DATA "/") + name));
}

ma::Motion downsampled(const ma::Motion& m, int frames) {
  return ma::reparameterize(m, ma::Warp::linear(frames, m.frames()));
}

}  // namespace

TEST(Align, ReflexivityOnASample) {
  const ma::Motion m = downsampled(sample("karate_right_arm_1.bvh"), 120);
  for (ma::Combine c : {ma::Combine::Stacked, ma::Combine::Median, ma::Combine::Mean}) {
    ma::AlignOptions o;
    o.combine = c;
    const ma::AlignResult r = ma::align(m, m, o);
    EXPECT_LE(ma::l1_distance_percent(r.warp, ma::Warp::identity(120)), kReflexivityPercent);
  }
}

TEST(Align, RecoversAKnownWarp) {
  const ma::Motion m = downsampled(sample("karate_right_arm_1.bvh"), 150);
  const ma::Warp psi = ma::random_warp(140, 150, {0.5, 3, 11});
  const ma::Motion t = ma::reparameterize(m, psi);
  const ma::AlignResult r = ma::align(m, t);
  EXPECT_EQ(r.warp.reference_frames(), 150);
  EXPECT_EQ(r.warp.target_frames(), 140);
  EXPECT_LE(ma::l1_distance_percent(r.warp, ma::inverse(psi)), kKnownWarpPercent);
}

TEST(Align, CombineKeepsMonotonicity) {
  std::vector<ma::Warp> warps;
  for (std::uint64_t s = 0; s < 6; ++s) warps.push_back(ma::random_warp(40, 60, {1.0, 4, s}));
  for (ma::Combine c : {ma::Combine::Median, ma::Combine::Mean}) {
    const ma::Warp w = ma::combine_warps(warps, c);
    for (int k = 1; k < 40; ++k) EXPECT_GT(w.samples()[k], w.samples()[k - 1]);
  }
  EXPECT_THROW(ma::combine_warps({}, ma::Combine::Median), std::invalid_argument);
  EXPECT_THROW(ma::parse_combine("average"), std::invalid_argument);
}

TEST(Align, UnnamedMotionsOfDifferentJointCountsAreRefused) {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  auto walk = [&](int frames, int joints) {
    ma::Motion m;
    m.positions.resize(frames, 3 * joints);
    for (int c = 0; c < 3 * joints; ++c) {
      double x = 0;
      for (int f = 0; f < frames; ++f) m.positions(f, c) = x += normal(rng);
    }
    return m;
  };
  const ma::Motion five = walk(50, 5), six = walk(60, 6);
  for (ma::Method method : {ma::Method::SrvtR3, ma::Method::Gram, ma::Method::Keyframes}) {
    ma::AlignOptions o;
    o.method = method;
    try {
      ma::align(five, six, o);
      ADD_FAILURE() << ma::method_name(method) << " aligned unnamed motions of 5 and 6 joints";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("joint counts differ"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(ma::align(five, walk(60, 5)));
}

TEST(Align, OptionsAreValidatedInOnePlace) {
  ma::AlignOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.dp.tolerance = 2.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("tolerance must be in [0, 1]"), std::string::npos) << error;
  o = {};
  o.anchor_spacing = -1;
  EXPECT_FALSE(o.IsValid(nullptr));
  o = {};
  o.band = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("band"), std::string::npos);
  // align() says the same, as std::invalid_argument.
  const ma::Motion m = downsampled(sample("karate_right_arm_1.bvh"), 20);
  try {
    ma::align(m, m, o);
    ADD_FAILURE() << "band 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), error);
  }
  for (const std::string& name : ma::method_names()) {
    EXPECT_EQ(ma::method_name(ma::parse_method(name)), name);
  }
  try {
    ma::parse_match("bones");
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("valid: 'auto', 'names', 'canonical'"), std::string::npos);
  }
}

TEST(Align, RejectsBadInput) {
  ma::Motion m = downsampled(sample("karate_right_arm_1.bvh"), 20);
  ma::Motion nan = m;
  nan.positions(3, 4) = NAN;
  EXPECT_THROW(ma::align(m, nan), std::invalid_argument);
  ma::Motion two = downsampled(m, 2);
  EXPECT_THROW(ma::align(m, two), std::invalid_argument);
  ma::Motion none;
  none.positions.resize(20, 0);
  EXPECT_THROW(ma::align(m, none), std::invalid_argument);
  ma::Motion fewer = ma::select_joints(m, {0, 1, 2});
  fewer.joint_names = {"a", "b", "c"};
  EXPECT_THROW(ma::align(m, fewer), std::invalid_argument);
  ma::AlignOptions o;
  o.joints = {"NoSuchJoint"};
  EXPECT_THROW(ma::align(m, m, o), std::invalid_argument);
  EXPECT_THROW(ma::parse_method("nope"), std::invalid_argument);
  o = {};
  o.dp.neighbourhood = 0;
  EXPECT_THROW(ma::align(m, m, o), std::invalid_argument);
}

// prepare() estimates the stiffness' mismatch on 1/16 of a large grid: within 2 % of the whole
// grid's on the CMU 131 pair; a grid under 62,500 cells is estimated whole (the same value).
TEST(Align, MismatchOnPartOfTheGridIsTheWholeGrids) {
  const ma::Motion a = sample("cmu_131_01_start_walk_stop.bvh");
  const ma::Motion b = sample("cmu_131_02_start_walk_stop.bvh");
  const auto whole = [](const ma::Problem& p) {
    const ma::internal::Grid grid = ma::internal::elastic_grid(p.q1, p.q2);
    return ma::internal::estimate(grid, p.options, grid.cells()).normalized_energy;
  };
  const ma::Problem large = ma::prepare(a, b);
  ASSERT_GT(static_cast<std::int64_t>(large.reference_frames) * large.target_frames, 16 * 62'500);
  const double full = whole(large);
  EXPECT_GT(large.mismatch, 0.3);  // two takes
  EXPECT_NEAR(large.mismatch, full, kCoarseMismatchRelative * full);
  const ma::Problem small = ma::prepare(downsampled(a, 150), downsampled(b, 180));
  EXPECT_EQ(small.mismatch, whole(small));
}

// The CMU 131 pair: the default stiffness (8) raises the energy 29 % above the unconstrained
// alignment's, past stiffness_rise (20 %): halved once (the rise then 9 %), and said.
TEST(Align, TheDefaultStiffnessIsHalvedWhereItChoosesTheRoute) {
  const ma::Motion a = sample("cmu_131_01_start_walk_stop.bvh");
  const ma::Motion b = sample("cmu_131_02_start_walk_stop.bvh");
  const ma::Problem p = ma::prepare(a, b);
  const ma::AlignResult relaxed = ma::solve(p);
  EXPECT_EQ(relaxed.stiffness, 4.0);
  ASSERT_EQ(relaxed.fallbacks.size(), 1u);
  EXPECT_EQ(relaxed.fallbacks[0].rfind("stiffness 8 -> 4:", 0), 0u) << relaxed.fallbacks[0];
  EXPECT_LT(relaxed.energy / relaxed.energy_scale, (1 + p.options.stiffness_rise) * p.mismatch);
  ma::AlignOptions never;
  never.stiffness_rise = std::numeric_limits<double>::infinity();
  const ma::AlignResult stiff = ma::align(a, b, never);
  EXPECT_EQ(stiff.stiffness, 8.0);
  EXPECT_TRUE(stiff.fallbacks.empty());
  EXPECT_GT(stiff.energy / stiff.energy_scale, (1 + p.options.stiffness_rise) * p.mismatch);
  ma::AlignOptions given;
  given.stiffness = 8.0;  // an explicit stiffness is kept
  const ma::AlignResult kept = ma::align(a, b, given);
  EXPECT_EQ(kept.stiffness, 8.0);
  EXPECT_EQ(kept.warp.samples(), stiff.warp.samples());
  // 994 x 1247 frames: the halving is judged on the estimate's grid (a 16th of the cells a
  // trial) and the solve runs once, at 4: the warp of stiffness 4 given, for a few more cells.
  ma::AlignOptions half;
  half.stiffness = 4.0;
  const ma::AlignResult four = ma::align(a, b, half);
  EXPECT_EQ(relaxed.warp.samples(), four.warp.samples());
  EXPECT_LT(static_cast<double>(relaxed.cells), 1.25 * static_cast<double>(four.cells));
}

// A retimed copy leaves the penalty nothing to choose: the default runs as it is.
TEST(Align, ARetimedCopyKeepsTheDefaultStiffness) {
  const ma::Motion a = downsampled(sample("karate_right_arm_1.bvh"), 150);
  const ma::Motion b = ma::reparameterize(a, ma::random_warp(140, 150, {0.5, 3, 3}));
  for (bool anchored : {false, true}) {
    ma::AlignOptions o;
    o.anchored = anchored;
    const ma::AlignResult r = ma::align(a, b, o);
    EXPECT_EQ(r.stiffness, 8.0);
    EXPECT_TRUE(r.fallbacks.empty());
  }
}

// Keyframes that match nothing (a take against itself played backwards: every pair fits the
// elevations worse than the linear warp), and an anchored DP whose every keyframe is dropped,
// say what they ran instead.
TEST(Align, FallbacksSayWhatRanInstead) {
  const ma::Motion a = downsampled(sample("karate_right_arm_1.bvh"), 150);
  ma::Motion backwards = a;
  backwards.positions = a.positions.colwise().reverse();
  ma::AlignOptions keyframes;
  keyframes.method = ma::Method::Keyframes;
  const ma::AlignResult linear = ma::align(a, backwards, keyframes);
  EXPECT_TRUE(linear.keyframes.empty());
  EXPECT_FALSE(linear.dropped_anchors.empty());
  ASSERT_EQ(linear.fallbacks.size(), 1u);
  EXPECT_EQ(linear.fallbacks[0].rfind("linear: no keyframe matched", 0), 0u) << linear.fallbacks[0];
  EXPECT_EQ(linear.warp.samples(), ma::Warp::linear(150, 150).samples());

  const ma::Motion b = ma::reparameterize(a, ma::random_warp(140, 150, {0.5, 3, 3}));
  ma::AlignOptions anchored;
  anchored.anchored = true;
  anchored.anchor_spacing = 1.0;  // every keyframe too close to an end
  const ma::AlignResult r = ma::align(a, b, anchored);
  EXPECT_TRUE(r.keyframes.empty());
  ASSERT_FALSE(r.dropped_anchors.empty());
  ASSERT_EQ(r.fallbacks.size(), 1u);
  EXPECT_EQ(r.fallbacks[0].rfind("dp: ", 0), 0u) << r.fallbacks[0];
  EXPECT_EQ(r.warp.samples(), ma::align(a, b).warp.samples());
}
