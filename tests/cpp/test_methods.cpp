#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "internal/names.hpp"
#include "internal/smoothing.hpp"
#include "internal/windows.hpp"
#include "motion_align/align.hpp"
#include "motion_align/dp.hpp"
#include "motion_align/features.hpp"
#include "motion_align/keyframes.hpp"
#include "motion_align/skeleton.hpp"

namespace ma = motion_align;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kFilterTolerance = 1e-8;
constexpr double kFeatureTolerance = 2e-3;  // finite differences of a sampled helix

// A single joint tracing a helix of radius r and pitch c over K frames.
ma::Motion helix(int frames, double r, double c) {
  ma::Motion m;
  m.positions.resize(frames, 3);
  for (int k = 0; k < frames; ++k) {
    const double s = 4 * kPi * k / (frames - 1);
    m.positions.row(k) << r * std::cos(s), r * std::sin(s), c * s;
  }
  m.joint_names = {"tip"};
  return m;
}
}  // namespace

TEST(Features, SavitzkyGolayDifferentiatesPolynomialsExactly) {
  const int k = 40;
  ma::RowMatrix x(k, 1);
  for (int i = 0; i < k; ++i) {
    const double t = static_cast<double>(i) / (k - 1);
    x(i, 0) = 1 + 2 * t - 3 * t * t + 0.5 * t * t * t;
  }
  const ma::RowMatrix d1 = ma::internal::savitzky_golay(x, 3, 3, 1);
  const ma::RowMatrix d2 = ma::internal::savitzky_golay(x, 3, 3, 2);
  for (int i = 0; i < k; ++i) {
    const double t = static_cast<double>(i) / (k - 1);
    EXPECT_NEAR(d1(i, 0), 2 - 6 * t + 1.5 * t * t, kFilterTolerance);
    EXPECT_NEAR(d2(i, 0), -6 + 3 * t, kFilterTolerance);
  }
  EXPECT_THROW(ma::internal::savitzky_golay(x, 2, 2, 3), std::invalid_argument);
}

TEST(Features, MovingFramesOfAHelixAreConstant) {
  // A helix has constant curvature and torsion: w = |c'| (tau, 0, kappa) is constant.
  const ma::Motion m = helix(400, 2.0, 0.5);
  ma::MovingFrameOptions o;
  o.torsion_guard = 0.0;
  const ma::RowMatrix q = ma::moving_frames(m, o);
  const Eigen::RowVector3d mid = q.row(q.rows() / 2);
  EXPECT_NEAR(mid[1], 0.0, 1e-12);
  for (int k = 10; k < q.rows() - 10; k += 37) {
    EXPECT_LT((q.row(k) - mid).norm(), kFeatureTolerance * mid.norm()) << k;
  }
  // kappa / tau = r / c for a helix (the SRVT keeps the ratio of the components).
  EXPECT_NEAR(mid[2] / mid[0], 2.0 / 0.5, 0.05);  // 1 % (derivative filter and guards)
}

TEST(Features, GramCostIsRotationInvariantAndZeroOnTheDiagonal) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n(0.0, 1.0);
  ma::Motion a;
  a.positions.resize(12, 3 * 5);
  for (int i = 0; i < a.positions.size(); ++i) a.positions.data()[i] = n(rng);
  ma::Motion b = a;
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  for (int k = 0; k < b.frames(); ++k) {
    for (int j = 0; j < b.joints(); ++j) {
      b.positions.block<1, 3>(k, 3 * j) =
          (r * a.position(k, j) + Eigen::Vector3d(5, -1, 2)).transpose();
    }
  }
  const ma::RowMatrix same = ma::gram_frame_costs(a, a);
  const ma::RowMatrix moved = ma::gram_frame_costs(a, b);
  for (int k = 0; k < same.rows(); ++k) EXPECT_NEAR(same(k, k), 0.0, 1e-9);
  EXPECT_TRUE(same.isApprox(moved, 1e-9));
  EXPECT_GT(same.maxCoeff(), 1.0);
}

// The floor frame's turn rounds turn the target's features instead of recomputing them
// (prepare.cpp, turned_features): the features of every method whose turn matters turn with
// the motion about the vertical and ignore a shift.
TEST(Features, ElasticFeaturesTurnWithTheMotion) {
  std::mt19937_64 rng(6);
  std::normal_distribution<double> n(0.0, 1.0);
  ma::Motion a;
  a.positions.resize(60, 3 * 4);
  for (int k = 0; k < a.frames(); ++k) {  // smooth paths: sums of a few sines
    for (int c = 0; c < a.positions.cols(); ++c) {
      a.positions(k, c) = std::sin(0.11 * k * (1 + c % 5) + c) + 0.1 * n(rng);
    }
  }
  const double heading = 1.1, c = std::cos(heading), s = std::sin(heading);
  ma::Motion b = a;
  for (int k = 0; k < b.frames(); ++k) {
    for (int j = 0; j < b.joints(); ++j) {
      const double x = a.positions(k, 3 * j), y = a.positions(k, 3 * j + 1);
      b.positions(k, 3 * j) = c * x - s * y + 3.0;
      b.positions(k, 3 * j + 1) = s * x + c * y - 2.0;
    }
  }
  for (const ma::Method method : {ma::Method::SrvtR3, ma::Method::SrvtS2}) {
    ASSERT_TRUE(ma::traits_of(method).turn_matters);
    const ma::RowMatrix qa = method == ma::Method::SrvtR3 ? ma::srvt_r3(a) : ma::srvt_s2(a);
    const ma::RowMatrix qb = method == ma::Method::SrvtR3 ? ma::srvt_r3(b) : ma::srvt_s2(b);
    ma::RowMatrix turned = qa;
    for (Eigen::Index j = 0; j < qa.cols(); j += 3) {
      turned.col(j) = c * qa.col(j) - s * qa.col(j + 1);
      turned.col(j + 1) = s * qa.col(j) + c * qa.col(j + 1);
    }
    EXPECT_LT((qb - turned).cwiseAbs().maxCoeff(), 1e-9 * qa.cwiseAbs().maxCoeff())
        << ma::method_name(method);
  }
}

TEST(Dp, FrameCostDpIsReflexiveAndPassesAnchorsExactlyAtToleranceZero) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ma::RowMatrix cost(30, 30);
  for (int i = 0; i < cost.size(); ++i) cost.data()[i] = 1.0 + u(rng);
  cost.diagonal().setZero();
  const ma::DpResult r = ma::frame_cost_dp(cost);
  for (int k = 0; k <= 30; ++k) EXPECT_EQ(r.warp.samples()[k], k);
  ma::DpOptions o;
  o.anchors = {{10.0, 14.0}, {20.0, 22.0}};
  o.tolerance = 0.0;
  const ma::DpResult a = ma::frame_cost_dp(cost, o);
  EXPECT_EQ(a.warp.samples()[10], 14.0);
  EXPECT_EQ(a.warp.samples()[20], 22.0);
  EXPECT_LT(a.cells, r.cells);
}

TEST(Dp, AnchoredCorridorContainsTheAnchorsAndIsMonotone) {
  const std::vector<std::pair<double, double>> anchors{{10.0, 30.0}, {40.0, 45.0}};
  const ma::Window w = ma::internal::anchored_window(anchors, 0.05, 1.0, 60, 70);
  ma::validate_window(w, 60, 70);
  EXPECT_LE(w.lo[10], 30);
  EXPECT_GE(w.hi[10], 30);
  EXPECT_LE(w.hi[10] - w.lo[10], 2 * std::ceil(0.05 * 69) + 2);
  EXPECT_GT(w.hi[25] - w.lo[25], w.hi[10] - w.lo[10]);  // wider between anchors
  EXPECT_LT(ma::window_cells(w), 60 * 70 / 2);
}

TEST(Keyframes, ThreeElevationEventsOfASwing) {
  // Up to a peak at frame 20, down to a trough at 50, up to a second peak at 80.
  Eigen::VectorXd z(101);
  for (int k = 0; k <= 100; ++k) z[k] = std::cos(2 * kPi * (k - 20) / 60.0) + (k > 80 ? -1 : 0);
  const auto e = ma::elevation_events(z, 0);
  EXPECT_NEAR(e[0], 20.0, 0.5);
  EXPECT_NEAR(e[1], 50.0, 0.5);
  EXPECT_NEAR(e[2], 80.0, 0.5);
  // Extrema: the start (a minimum, later dropped as an end frame), the peak, the trough.
  const auto x = ma::elevation_extrema(z, 0.5, 0);
  ASSERT_GE(x.size(), 3u);
  EXPECT_FALSE(x[0].maximum);
  EXPECT_EQ(x[0].frame, 0.0);
  EXPECT_TRUE(x[1].maximum);
  EXPECT_NEAR(x[1].frame, 20.0, 0.5);
  EXPECT_FALSE(x[2].maximum);
  EXPECT_NEAR(x[2].frame, 50.0, 0.5);
}

TEST(Keyframes, AnExtraExtremumIsSkippedNotShiftedOnto) {
  // Five alike peaks and troughs on both sides; the target has one extra small bump in the third
  // cycle. Matched in order every later pair would shift by one; matched elastically it is
  // skipped.
  auto cycles = [](int frames, bool bump) {
    Eigen::VectorXd z(frames);
    for (int k = 0; k < frames; ++k) {
      const double t = static_cast<double>(k) / (frames - 1);
      z[k] = std::sin(2 * kPi * 5 * t) * (1.0 + 0.1 * t);
      if (bump) z[k] += 0.6 * std::exp(-std::pow((t - 0.35) / 0.01, 2));  // in a trough
    }
    return z;
  };
  const auto a = ma::elevation_extrema(cycles(300, false), 0.2, 0);
  const auto b = ma::elevation_extrema(cycles(300, true), 0.2, 0);
  ASSERT_EQ(b.size(), a.size() + 2);  // the bump: a maximum and a minimum more
  const auto pairs = ma::match_extrema(a, b, 300, 300, 2.2);
  EXPECT_GE(pairs.size(), a.size() - 1);
  // Away from the bump (which splits the trough at frame 105 in two) every pair is exact.
  for (const auto& [r, t] : pairs) {
    if (std::abs(r - 104.7) > 10) {
      EXPECT_NEAR(r, t, 1.0) << r << " paired with " << t;
    }
  }
}

TEST(Keyframes, MatchedElevationsRecoverAWarpOfRepeatingCycles) {
  // Three joints' elevations over eight cycles of a walk-like motion, and the same played through
  // a warp: every matched pair lies on the warp.
  const int n = 240;
  const ma::Warp psi = ma::random_warp(n, n, {0.5, 3, 4});
  Eigen::MatrixXd ref(n, 3), tgt(n, 3);
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < 3; ++j) {
      auto z = [&](double t) { return std::sin(2 * kPi * 8 * t + j) * (1 + 0.3 * j * t); };
      ref(k, j) = z(static_cast<double>(k) / (n - 1));
      tgt(k, j) = z(psi(k) / (n - 1));
    }
  }
  // tgt = ref o psi, so target frame k shows reference frame psi(k): pairs (psi(t), t).
  const auto pairs = ma::match_elevations(ref, tgt, 0.1, 0);
  ASSERT_GE(pairs.size(), 20u);
  for (const ma::KeyframePair& p : pairs) {
    EXPECT_NEAR(psi(p.target), p.reference, 1.5) << p.target;
    EXPECT_GT(p.confidence, 0.0);
    EXPECT_LE(p.confidence, 1.0);
  }
}

TEST(Keyframes, MovingJointsSkipJointsThatMoveAlike) {
  ma::Motion m;
  m.positions = Eigen::MatrixXd::Zero(100, 12);  // 4 joints
  for (int k = 0; k < 100; ++k) {
    m.positions(k, 2) = std::sin(0.1 * k);           // joint 0 moves most
    m.positions(k, 5) = 0.99 * std::sin(0.1 * k);    // joint 1: the same, a little less
    m.positions(k, 8) = 0.5 * std::cos(0.23 * k);    // joint 2: its own motion
    m.positions(k, 11) = 0.001 * std::cos(0.5 * k);  // joint 3: barely moves
  }
  EXPECT_EQ(ma::moving_joints(m), (std::vector<int>{0, 2}));
}

TEST(Keyframes, WarpThroughCorrespondences) {
  const ma::Warp w = ma::keyframe_warp({{10.0, 20.0}, {30.0, 35.0}}, 41, 51);
  EXPECT_DOUBLE_EQ(w(10.0), 20.0);
  EXPECT_DOUBLE_EQ(w(30.0), 35.0);
  EXPECT_DOUBLE_EQ(w(5.0), 10.0);
  EXPECT_THROW(ma::keyframe_warp({{10.0, 20.0}, {5.0, 35.0}}, 41, 51), std::invalid_argument);
}

TEST(Skeleton, SidesAndBodyParts) {
  using S = ma::internal::Side;
  EXPECT_EQ(ma::internal::joint_side("LeftForeArm"), S::Left);
  EXPECT_EQ(ma::internal::joint_side("mixamorig:RightHand"), S::Right);
  EXPECT_EQ(ma::internal::joint_side("forearm.L"), S::Left);
  EXPECT_EQ(ma::internal::joint_side("DEF-upper_arm.R"), S::Right);
  EXPECT_EQ(ma::internal::joint_side("LowerArm_L"), S::Left);
  EXPECT_EQ(ma::internal::joint_side("l_elbow"), S::Left);
  EXPECT_EQ(ma::internal::joint_side("LHipJoint"), S::Left);
  EXPECT_EQ(ma::internal::joint_side("rhand"), S::Right);
  EXPECT_EQ(ma::internal::joint_side("lowerback"), S::None);
  EXPECT_EQ(ma::internal::joint_side("Hips"), S::None);
  EXPECT_EQ(ma::internal::body_part("mixamorig:LeftForeArm"), "forearm");
  EXPECT_EQ(ma::internal::body_part("DEF-upper_arm.L"), "upperarm");
  EXPECT_EQ(ma::internal::body_part("lhand"), "hand");
  EXPECT_EQ(ma::internal::body_part("RightHand_end"), "handend");
}
