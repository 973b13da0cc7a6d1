#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>
#include <stdexcept>

#include "internal/euler.hpp"
#include "motion_align/bvh.hpp"

namespace ma = motion_align;

namespace {

constexpr double kPositionTolerance = 1e-9;

const char* kTwoJoints = R"(HIERARCHY
ROOT Hips
{
	OFFSET 0 0 0
	CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
	JOINT Chest
	{
		OFFSET 0 2 0
		CHANNELS 3 Xrotation Yrotation Zrotation
		End Site
		{
			OFFSET 0 0 1
		}
	}
}
MOTION
Frames: 2
Frame Time: 0.04
0 0 0 0 0 0 0 0 0
1 2 3 90 0 0 90 0 0
)";

std::string error_of(const std::string& text) {
  try {
    ma::parse_bvh(text, "t.bvh");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

}  // namespace

TEST(Bvh, ParsesHierarchyAndEndSites) {
  const ma::BvhData b = ma::parse_bvh(kTwoJoints);
  ASSERT_EQ(b.joints.size(), 3u);
  EXPECT_EQ(b.joints[0].name, "Hips");
  EXPECT_EQ(b.joints[1].parent, 0);
  EXPECT_EQ(b.joints[2].name, "Chest_end");
  EXPECT_TRUE(b.joints[2].end_site);
  EXPECT_EQ(b.frames(), 2);
  EXPECT_EQ(b.channels.cols(), 9);
  EXPECT_DOUBLE_EQ(b.frame_time, 0.04);
}

TEST(Bvh, ForwardKinematicsMatchesHandComputedPositions) {
  const ma::Motion m = ma::bvh_to_motion(ma::parse_bvh(kTwoJoints));
  EXPECT_DOUBLE_EQ(m.fps, 25.0);
  // Frame 0: rest pose, Y up (0,2,0) becomes Z up (0,0,2); (0,2,1) becomes (0,-1,2).
  EXPECT_TRUE(m.position(0, 0).isZero());
  EXPECT_TRUE(m.position(0, 1).isApprox(Eigen::Vector3d(0, 0, 2)));
  EXPECT_TRUE(m.position(0, 2).isApprox(Eigen::Vector3d(0, -1, 2)));
  // Frame 1 (by hand, BVH axes): root at (1,2,3) turned 90 deg about Z, so the chest offset
  // (0,2,0) points to -X: chest at (-1,2,3). The chest turns 90 deg about X: its end offset
  // (0,0,1) becomes (0,-1,0), then (1,0,0) under the root's turn: end at (0,2,3).
  // Z up: (x, y, z) -> (x, -z, y).
  EXPECT_LT((m.position(1, 0) - Eigen::Vector3d(1, -3, 2)).norm(), kPositionTolerance);
  EXPECT_LT((m.position(1, 1) - Eigen::Vector3d(-1, -3, 2)).norm(), kPositionTolerance);
  EXPECT_LT((m.position(1, 2) - Eigen::Vector3d(0, -3, 2)).norm(), kPositionTolerance);
}

TEST(Bvh, PositionChannelsReplaceTheOffset) {
  // The root's OFFSET (5, 0, 0) is replaced by its position channels; the chest, with position
  // channels of its own (MotionBuilder style), sits at them instead of at its OFFSET (0, 2, 0);
  // its End Site, without channels, at its OFFSET. An axis without a channel is 0.
  std::string text = replace(kTwoJoints, "OFFSET 0 0 0", "OFFSET 5 0 0");
  text = replace(text, "CHANNELS 3 Xrotation Yrotation Zrotation",
                 "CHANNELS 5 Xposition Yposition Xrotation Yrotation Zrotation");
  text = replace(text, "0 0 0 0 0 0 0 0 0\n", "0 0 0 0 0 0 0 2 0 0 0\n");
  text = replace(text, "1 2 3 90 0 0 90 0 0", "1 2 3 0 0 0 0 4 0 0 0");
  const ma::Motion m = ma::bvh_to_motion(ma::parse_bvh(text));
  // Frame 0: root at (0,0,0), chest at (0,2,0), end at (0,2,1), BVH axes; Z up below.
  EXPECT_LT((m.position(0, 0) - Eigen::Vector3d(0, 0, 0)).norm(), kPositionTolerance);
  EXPECT_LT((m.position(0, 1) - Eigen::Vector3d(0, 0, 2)).norm(), kPositionTolerance);
  EXPECT_LT((m.position(0, 2) - Eigen::Vector3d(0, -1, 2)).norm(), kPositionTolerance);
  // Frame 1: root at (1,2,3); chest 4 up from it (its channels, Z absent: 0), end 1 ahead.
  EXPECT_LT((m.position(1, 0) - Eigen::Vector3d(1, -3, 2)).norm(), kPositionTolerance);
  EXPECT_LT((m.position(1, 1) - Eigen::Vector3d(1, -3, 6)).norm(), kPositionTolerance);
  EXPECT_LT((m.position(1, 2) - Eigen::Vector3d(1, -4, 6)).norm(), kPositionTolerance);
  // The local transforms say the same: translations are the channels, or the offset.
  const ma::BvhLocalTransforms t = ma::bvh_local_transforms(ma::parse_bvh(text));
  EXPECT_LT((t.translations.block<1, 3>(1, 3).transpose() - Eigen::Vector3d(0, 0, 4)).norm(),
            kPositionTolerance);
  EXPECT_LT((t.translations.block<1, 3>(1, 6).transpose() - Eigen::Vector3d(0, -1, 0)).norm(),
            kPositionTolerance);
}

TEST(Bvh, AcceptsCrlfAndTabs) {
  std::string crlf;
  for (char c : std::string(kTwoJoints)) {
    if (c == '\n')
      crlf += "\r\n";
    else
      crlf += c;
  }
  EXPECT_EQ(ma::parse_bvh(crlf).frames(), 2);
}

TEST(Bvh, ErrorsNameTheLine) {
  EXPECT_NE(error_of("").find("t.bvh:1: unexpected end of file"), std::string::npos);
  EXPECT_NE(error_of("HIERARCHY\n").find("unexpected end of file"), std::string::npos);
  const std::string bad_number = replace(kTwoJoints, "OFFSET 0 2 0", "OFFSET 0 x 0");
  EXPECT_NE(error_of(bad_number).find("t.bvh:8: expected a number, got 'x'"), std::string::npos)
      << error_of(bad_number);
  const std::string short_frame = replace(kTwoJoints, "1 2 3 90 0 0 90 0 0", "1 2 3 90 0 0 90 0");
  EXPECT_NE(error_of(short_frame).find("t.bvh:20: frame 1 has 8 values, expected 9"),
            std::string::npos)
      << error_of(short_frame);
  const std::string truncated = replace(kTwoJoints, "1 2 3 90 0 0 90 0 0\n", "");
  EXPECT_NE(error_of(truncated).find("truncated: 2 frames declared, 1 found"), std::string::npos)
      << error_of(truncated);
  const std::string channels = replace(kTwoJoints, "CHANNELS 3 X", "CHANNELS 4 X");
  EXPECT_NE(error_of(channels).find("t.bvh:9: CHANNELS declares 4"), std::string::npos)
      << error_of(channels);
  const std::string zero_time = replace(kTwoJoints, "Frame Time: 0.04", "Frame Time: 0");
  EXPECT_NE(error_of(zero_time).find("frame time must be positive"), std::string::npos);
  const std::string unknown = replace(kTwoJoints, "Zrotation Xrotation", "Wrotation Xrotation");
  EXPECT_NE(error_of(unknown).find("unknown channel 'Wrotation'"), std::string::npos);
  const std::string dup = replace(kTwoJoints, "JOINT Chest", "JOINT Hips");
  EXPECT_NE(error_of(dup).find("duplicate joint name 'Hips'"), std::string::npos);
  EXPECT_THROW(ma::read_bvh("/nonexistent/file.bvh"), std::invalid_argument);
}

TEST(Bvh, EulerRoundTripInEveryOrder) {
  using C = ma::Channel;
  const std::vector<std::vector<C>> orders = {
      {C::Xrotation, C::Yrotation, C::Zrotation}, {C::Xrotation, C::Zrotation, C::Yrotation},
      {C::Yrotation, C::Xrotation, C::Zrotation}, {C::Yrotation, C::Zrotation, C::Xrotation},
      {C::Zrotation, C::Xrotation, C::Yrotation}, {C::Zrotation, C::Yrotation, C::Xrotation}};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> angle(-170.0, 170.0);
  for (const auto& order : orders) {
    std::string text = "HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nCHANNELS 3";
    for (C c : order) {
      text += c == C::Xrotation ? " Xrotation" : c == C::Yrotation ? " Yrotation" : " Zrotation";
    }
    text += "\nEnd Site\n{\nOFFSET 1 2 3\n}\n}\nMOTION\nFrames: 3\nFrame Time: 0.1\n";
    for (int f = 0; f < 3; ++f) {
      text += std::to_string(angle(rng)) + " " + std::to_string(angle(rng) / 2.1) + " " +
              std::to_string(angle(rng)) + "\n";
    }
    const ma::BvhData b = ma::parse_bvh(text);
    // Identity retiming reproduces the rotations (possibly as another Euler triple of the same
    // rotation: compare matrices).
    const ma::BvhData r = ma::retime_bvh(b, ma::Warp::identity(3));
    for (int f = 0; f < 3; ++f) {
      const std::vector<double> a0{b.channels(f, 0), b.channels(f, 1), b.channels(f, 2)};
      const std::vector<double> a1{r.channels(f, 0), r.channels(f, 1), r.channels(f, 2)};
      EXPECT_TRUE(ma::internal::euler_to_matrix(order, a0).isApprox(
          ma::internal::euler_to_matrix(order, a1), 1e-9));
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(a0[i], a1[i], 1e-6);  // nearest solution
    }
    // Half-way retiming gives the slerp midpoint.
    Eigen::VectorXd s(2);
    s << 0.0, 1.0;
    Eigen::VectorXd half(3);
    half << 0.0, 0.5, 2.0;
    const ma::BvhData mid = ma::retime_bvh(b, ma::Warp(half, 3), 0.05);
    EXPECT_DOUBLE_EQ(mid.frame_time, 0.05);
    const Eigen::Quaterniond q0(ma::internal::euler_to_matrix(
        order, {b.channels(0, 0), b.channels(0, 1), b.channels(0, 2)}));
    const Eigen::Quaterniond q1(ma::internal::euler_to_matrix(
        order, {b.channels(1, 0), b.channels(1, 1), b.channels(1, 2)}));
    const Eigen::Matrix3d expected = q0.slerp(0.5, q1).toRotationMatrix();
    const Eigen::Matrix3d got = ma::internal::euler_to_matrix(
        order, {mid.channels(1, 0), mid.channels(1, 1), mid.channels(1, 2)});
    EXPECT_TRUE(got.isApprox(expected, 1e-9));
  }
}

TEST(Bvh, WriteThenReadRoundTrips) {
  const ma::BvhData b = ma::parse_bvh(kTwoJoints);
  const ma::BvhData again = ma::parse_bvh(ma::format_bvh(b));
  ASSERT_EQ(again.joints.size(), b.joints.size());
  for (std::size_t j = 0; j < b.joints.size(); ++j) {
    EXPECT_EQ(again.joints[j].name, b.joints[j].name);
    EXPECT_EQ(again.joints[j].parent, b.joints[j].parent);
    EXPECT_EQ(again.joints[j].channels, b.joints[j].channels);
  }
  EXPECT_TRUE(again.channels.isApprox(b.channels, 1e-9));
}

TEST(Bvh, ReadsTheProjectSamples) {
  const ma::BvhData b = ma::read_bvh(MOTION_ALIGN_TEST_DATA "/karate_right_arm_1.bvh");
  EXPECT_EQ(b.frames(), 202);
  const ma::Motion m = ma::bvh_to_motion(b);
  EXPECT_NEAR(m.fps, 100.0, 1e-6);
  EXPECT_TRUE(m.positions.allFinite());
}
