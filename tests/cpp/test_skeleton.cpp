#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "motion_align/align.hpp"
#include "motion_align/bvh.hpp"
#include "motion_align/normalize.hpp"
#include "motion_align/skeleton.hpp"

namespace ma = motion_align;

namespace {

// L1 % after rename, bone scaling, turn and warp (measured 0.173 srvt_r3, 0.132 gram).
constexpr double kCrossRigPercent = 0.26;
constexpr double kHeadingRadians = 0.02;

ma::Motion sample(const char* name) {
  return ma::bvh_to_motion(ma::read_bvh(std::string(MOTION_ALIGN_TEST_DATA "/") + name));
}

int canon(const char* name) {
  const auto& c = ma::canonical_joints();
  return static_cast<int>(std::find(c.begin(), c.end(), name) - c.begin());
}

std::string mapped(const ma::Motion& m, const ma::JointMap& map, const char* name) {
  const int j = map.joint[canon(name)];
  return j < 0 ? "" : m.joint_names[j];
}

// The motion turned about Z by `radians` and moved; every bone scaled by 1 + 0.15 sin(j).
ma::Motion other_rig(const ma::Motion& m, double radians) {
  ma::Motion out = m;
  for (int j = 0; j < m.joints(); ++j) {
    out.joint_names[j] = "bone" + std::to_string(j);
  }
  const Eigen::Matrix3d r = Eigen::AngleAxisd(radians, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int f = 0; f < m.frames(); ++f) {
    for (int j = 0; j < m.joints(); ++j) {  // BVH order: parents first
      const int p = m.parents[j];
      Eigen::Vector3d x = m.position(f, j);
      if (p >= 0) {
        x = out.position(f, p) + (1.0 + 0.15 * std::sin(j)) * (m.position(f, j) - m.position(f, p));
      }
      out.positions.block<1, 3>(f, 3 * j) = x.transpose();
    }
  }
  for (int f = 0; f < m.frames(); ++f) {
    for (int j = 0; j < m.joints(); ++j) {
      const Eigen::Vector3d x = r * out.position(f, j) + Eigen::Vector3d(40, -25, 0);
      out.positions.block<1, 3>(f, 3 * j) = x.transpose();
    }
  }
  return out;
}

}  // namespace

TEST(Skeleton, CanonicalJointsAndTheirHierarchy) {
  const auto& names = ma::canonical_joints();
  const auto& parents = ma::canonical_parents();
  ASSERT_EQ(names.size(), 21u);
  ASSERT_EQ(parents.size(), 21u);
  EXPECT_EQ(parents[canon("hips")], -1);
  EXPECT_EQ(parents[canon("hand.R")], canon("forearm.R"));
  EXPECT_EQ(parents[canon("thigh.L")], canon("hips"));
  for (std::size_t c = 0; c < parents.size(); ++c) EXPECT_LT(parents[c], static_cast<int>(c));
}

TEST(Skeleton, NamesOfBothCmuConventions) {
  const ma::Motion a = sample("cmu_07_01_walk.bvh");
  const ma::JointMap ma_ = ma::map_joints(a);
  EXPECT_EQ(ma_.method, "names");
  EXPECT_EQ(mapped(a, ma_, "shoulder.L"), "LeftShoulder");
  EXPECT_EQ(mapped(a, ma_, "upper_arm.L"), "LeftArm");
  EXPECT_EQ(mapped(a, ma_, "chest"), "Spine1");
  const ma::Motion b = sample("cmu_131_01_start_walk_stop.bvh");
  const ma::JointMap mb = ma::map_joints(b);
  EXPECT_EQ(mapped(b, mb, "shoulder.L"), "LeftCollar");
  EXPECT_EQ(mapped(b, mb, "upper_arm.L"), "LeftShoulder");
  EXPECT_EQ(mapped(b, mb, "hand.R"), "RightWrist");
  EXPECT_EQ(mapped(b, mb, "thigh.R"), "RightHip");
  EXPECT_EQ(mb.source[canon("chest")], ma::MapSource::Hierarchy);
}

TEST(Skeleton, TopologyWhenNamesSayNothing) {
  const ma::Motion m = sample("cmu_131_01_start_walk_stop.bvh");
  const ma::JointMap by_name = ma::map_joints(m);
  ma::Motion anonymous = m;
  for (int j = 0; j < m.joints(); ++j) anonymous.joint_names[j] = "j" + std::to_string(j);
  const ma::JointMap topo = ma::map_joints(anonymous);
  EXPECT_EQ(topo.method, "topology");
  for (const char* c : {"hips", "chest", "upper_arm.L", "forearm.L", "hand.L", "thigh.R", "shin.R",
                        "foot.R", "toe.R"}) {
    EXPECT_EQ(topo.joint[canon(c)], by_name.joint[canon(c)]) << c;
  }
  anonymous.parents.clear();  // neither names nor hierarchy: nothing to go on
  EXPECT_EQ(ma::map_joints(anonymous).mapped(), 0);
}

TEST(Skeleton, OverridesAndTheirErrors) {
  const ma::Motion m = sample("karate_right_arm_1.bvh");
  const ma::JointMap map =
      ma::map_joints(m, {{"spine", "SpineLow"}, {"head", ""}, {"hips", "Hips"}});
  EXPECT_EQ(mapped(m, map, "spine"), "SpineLow");
  EXPECT_EQ(map.source[canon("spine")], ma::MapSource::Override);
  EXPECT_EQ(map.source[canon("hips")], ma::MapSource::Name);  // confirmed, not changed
  EXPECT_EQ(map.joint[canon("head")], -1);
  EXPECT_THROW(ma::map_joints(m, {{"elbow.L", "LeftForearm"}}), std::invalid_argument);
  EXPECT_THROW(ma::map_joints(m, {{"hand.L", "Paw"}}), std::invalid_argument);
  EXPECT_THROW(ma::map_joints(m, {{"hand.L", "LeftForearm"}}), std::invalid_argument);
}

TEST(Skeleton, ParentsAreValidatedAndKeptBySelection) {
  ma::Motion m = sample("karate_right_arm_1.bvh");
  const ma::Motion s = ma::select_joints(m, {0, 2, 3});  // hips, left shin, left foot
  EXPECT_EQ(s.parents, (std::vector<int>{-1, 0, 1}));
  m.parents[0] = 3;  // a cycle through the hips
  EXPECT_THROW(ma::validate_motion(m), std::invalid_argument);
  m.parents.resize(2);
  EXPECT_THROW(ma::validate_motion(m), std::invalid_argument);
}

TEST(Normalize, UndoesATurnAMoveAndOtherProportions) {
  const ma::Motion m = sample("karate_right_arm_1.bvh");
  const ma::Motion other = other_rig(m, 1.2);
  const ma::JointMap rm = ma::map_joints(m), tm = ma::map_joints(other);
  EXPECT_EQ(tm.method, "topology");
  const ma::Motion a = ma::canonical_motion(m, rm), b = ma::canonical_motion(other, tm);
  ASSERT_EQ(a.joint_names, b.joint_names);
  const ma::JointMap own = ma::map_joints(a);
  const ma::Normalization n = ma::normalization(a, own, b, own);
  ASSERT_TRUE(n.heading_known);
  EXPECT_NEAR(n.heading, -1.2, kHeadingRadians);
  const ma::Motion back = ma::apply_normalization(b, n);
  EXPECT_NEAR(ma::skeleton_size(back), ma::skeleton_size(a), 1e-9 * ma::skeleton_size(a));
}

TEST(Align, AcrossRigsRecoversAKnownWarp) {
  const ma::Motion m =
      ma::reparameterize(sample("cmu_131_02_start_walk_stop.bvh"), ma::Warp::linear(150, 1247));
  const ma::Warp psi = ma::random_warp(150, 150, {0.5, 3, 5});
  const ma::Motion t = other_rig(ma::reparameterize(m, psi), -2.0);
  for (ma::Method method : {ma::Method::SrvtR3, ma::Method::Gram}) {
    ma::AlignOptions o;
    o.method = method;
    const ma::AlignResult r = ma::align(m, t, o);
    EXPECT_EQ(r.match, ma::Match::Canonical);
    EXPECT_EQ(r.target_map.method, "topology");
    EXPECT_EQ(r.reference_joints.size(), r.joints_used.size());
    EXPECT_LE(ma::l1_distance_percent(r.warp, ma::inverse(psi)), kCrossRigPercent)
        << ma::method_name(method);
  }
}
