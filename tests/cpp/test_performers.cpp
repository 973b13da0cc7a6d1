// Two performers: side names, the body's frame and heights, mirror images, the CCA of CTW.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "motion_align/align.hpp"
#include "motion_align/performers.hpp"

namespace ma = motion_align;

namespace {

constexpr double kExact = 1e-12;
constexpr double kExactWarpPercent = 0.01;  // a warp found exactly (measured 0.000)

// A stick figure walking along +X (facing +X, turning slowly), five joints: hips, two thighs,
// two feet that rise in turn.
ma::Motion walker(int frames) {
  ma::Motion m;
  m.joint_names = {"hip", "lThigh", "rThigh", "lFoot", "rFoot"};
  m.fps = 30;
  m.positions.resize(frames, 15);
  for (int k = 0; k < frames; ++k) {
    const double t = k / 10.0, turn = 0.3 * std::sin(0.2 * t);
    const Eigen::Vector2d forward(std::cos(turn), std::sin(turn));
    const Eigen::Vector2d left(-forward.y(), forward.x());
    const Eigen::Vector2d hips = 0.5 * t * forward;
    auto put = [&](int j, Eigen::Vector2d xy, double z) {
      m.positions(k, 3 * j) = xy.x();
      m.positions(k, 3 * j + 1) = xy.y();
      m.positions(k, 3 * j + 2) = z;
    };
    put(0, hips, 1.0);
    put(1, hips + 0.1 * left, 0.9);
    put(2, hips - 0.1 * left, 0.9);
    put(3, hips + 0.1 * left, 0.1 + 0.1 * std::max(0.0, std::sin(t)));
    put(4, hips - 0.1 * left, 0.1 + 0.1 * std::max(0.0, -std::sin(t)));
  }
  return m;
}

}  // namespace

TEST(Performers, MirroredNamesSwapTheSideToken) {
  EXPECT_EQ(ma::mirrored_name("lShldr"), "rShldr");
  EXPECT_EQ(ma::mirrored_name("RightForeArm"), "LeftForeArm");
  EXPECT_EQ(ma::mirrored_name("mixamorig:LeftHand"), "mixamorig:RightHand");
  EXPECT_EQ(ma::mirrored_name("leftEye"), "rightEye");
  EXPECT_EQ(ma::mirrored_name("hand.L"), "hand.R");
  EXPECT_EQ(ma::mirrored_name("L_knee"), "R_knee");
  EXPECT_EQ(ma::mirrored_name("foot_r"), "foot_l");
  EXPECT_EQ(ma::mirrored_name("Hips"), "Hips");
  EXPECT_EQ(ma::mirrored_name("Root"), "Root");  // "R" before a lower-case letter: no side
}

TEST(Performers, BodyFrameForgetsPlaceAndFacing) {
  const ma::Motion m = walker(60);
  ma::Motion turned = m;  // the same walk, turned by 1 rad about Z and moved
  const double c = std::cos(1.0), s = std::sin(1.0);
  for (int k = 0; k < m.frames(); ++k)
    for (int j = 0; j < m.joints(); ++j) {
      const double x = m.positions(k, 3 * j), y = m.positions(k, 3 * j + 1);
      turned.positions(k, 3 * j) = c * x - s * y + 5.0;
      turned.positions(k, 3 * j + 1) = s * x + c * y - 2.0;
    }
  for (auto frame : {ma::FeatureFrame::Body, ma::FeatureFrame::Height}) {
    const ma::Motion a = ma::motion_in_frame(m, frame), b = ma::motion_in_frame(turned, frame);
    EXPECT_LT((a.positions - b.positions).cwiseAbs().maxCoeff(), 1e-9);
  }
  // Body frame: the left thigh is at -X of the hips, the body faces +Y.
  const ma::Motion body = ma::motion_in_frame(m, ma::FeatureFrame::Body);
  EXPECT_LT(body.positions(10, 3), 0.0);
  EXPECT_NEAR(body.positions(10, 4), 0.0, 1e-9);
  EXPECT_NEAR(body.positions(10, 0), 0.0, kExact);
}

// body_track maps the joints once for both, and motion_in_frame takes it: the same bits as each
// on its own.
TEST(Performers, TheBodyTrackIsTheHeadingAndHipsOfOneMapping) {
  const ma::Motion m = walker(60);
  const ma::BodyTrack track = ma::body_track(m);
  EXPECT_EQ(track.heading, ma::body_heading(m));
  EXPECT_EQ(track.hips, ma::body_hips(m));
  EXPECT_EQ(ma::motion_in_frame(m, ma::FeatureFrame::Body, {}, &track).positions,
            ma::motion_in_frame(m, ma::FeatureFrame::Body).positions);
}

TEST(Performers, MirrorTwiceIsTheMotionAndSwapsTheFeet) {
  const ma::Motion m = walker(40);
  const ma::Motion once = ma::mirrored_motion(m), twice = ma::mirrored_motion(once);
  EXPECT_EQ(once.joint_names[3], "rFoot");
  EXPECT_EQ(twice.joint_names, m.joint_names);
  EXPECT_LT((twice.positions - m.positions).cwiseAbs().maxCoeff(), 1e-9);
  // The mirror image's "rFoot" moves as the original's left foot does (heights unchanged).
  EXPECT_TRUE(once.positions.col(3 * 3 + 2).isApprox(m.positions.col(3 * 3 + 2)));
  ma::Motion unnamed = m;
  unnamed.joint_names.clear();
  EXPECT_THROW(ma::mirrored_motion(unnamed), std::invalid_argument);
}

TEST(Performers, AutoMirrorFindsTheMirroredTake) {
  const ma::Motion m = walker(90);
  // A mirrored performer: steps with the right foot where the original steps with the left.
  const ma::Motion swapped = ma::mirrored_motion(m);
  ma::AlignOptions o;
  o.frame = ma::FeatureFrame::Height;
  o.mirror = ma::Mirror::Auto;
  const ma::AlignResult r = ma::align(m, swapped, o);
  EXPECT_TRUE(r.mirrored);
  EXPECT_LE(ma::l1_distance_percent(r.warp, ma::Warp::identity(90)), kExactWarpPercent);
}

TEST(Performers, CanonicalCorrelationFindsTheSharedSignal) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  const int n = 200;
  ma::RowMatrix x(n, 4), y(n, 3);
  for (int k = 0; k < n; ++k) {
    const double shared = std::sin(0.1 * k);
    x.row(k) << shared + 0.01 * noise(rng), noise(rng), noise(rng), noise(rng);
    y.row(k) << noise(rng), -2.0 * shared + 0.01 * noise(rng), noise(rng);
  }
  const ma::CanonicalProjection p = ma::canonical_correlation(x, y, ma::Warp::identity(n), 1, 0.0);
  EXPECT_GT(p.correlations[0], 0.99);
  EXPECT_GT(std::abs(p.reference_weights(0, 0)), 10 * std::abs(p.reference_weights(1, 0)));
  EXPECT_GT(std::abs(p.target_weights(1, 0)), 10 * std::abs(p.target_weights(0, 0)));
  EXPECT_THROW(ma::canonical_correlation(x, y, ma::Warp::identity(n), 4, 0.1),
               std::invalid_argument);
  EXPECT_THROW(ma::canonical_correlation(x, y, ma::Warp::identity(n - 1), 1, 0.1),
               std::invalid_argument);
}

TEST(Performers, CtwOptionsAreChecked) {
  ma::AlignOptions o;
  o.method = ma::Method::Ctw;
  o.ctw.dimensions = 4;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("multiple of 3"), std::string::npos);
  o.ctw.dimensions = 6;
  o.ctw.regularization = -1;
  EXPECT_FALSE(o.IsValid(&why));
}
