#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "motion_align/warp.hpp"

namespace ma = motion_align;

namespace {
constexpr double kExact = 1e-12;
constexpr double kTight = 1e-9;
constexpr double kInterpolationPercent = 5e-3;  // resampling a smooth warp on its frames

void expect_strictly_increasing(const ma::Warp& w) {
  EXPECT_EQ(w.samples()[0], 0.0);
  EXPECT_EQ(w.samples()[w.reference_frames() - 1], w.target_frames() - 1.0);
  for (int k = 1; k < w.reference_frames(); ++k) {
    EXPECT_GT(w.samples()[k], w.samples()[k - 1]) << "at " << k;
  }
}
}  // namespace

TEST(Warp, RejectsBadSamples) {
  EXPECT_THROW(ma::Warp(Eigen::VectorXd::Zero(1), 3), std::invalid_argument);
  Eigen::VectorXd s(3);
  s << 0.0, 1.0, 1.0;
  EXPECT_THROW(ma::Warp(s, 2), std::invalid_argument);  // not strictly increasing
  s << 0.5, 1.0, 2.0;
  EXPECT_THROW(ma::Warp(s, 3), std::invalid_argument);  // first not 0
  s << 0.0, 1.0, 3.0;
  EXPECT_THROW(ma::Warp(s, 3), std::invalid_argument);  // last not M-1
  s << 0.0, NAN, 2.0;
  EXPECT_THROW(ma::Warp(s, 3), std::invalid_argument);
  EXPECT_THROW(ma::Warp::identity(1), std::invalid_argument);
}

TEST(Warp, EvaluatesPiecewiseLinearly) {
  Eigen::VectorXd s(3);
  s << 0.0, 3.0, 4.0;
  const ma::Warp w(s, 5);
  EXPECT_NEAR(w(0.5), 1.5, kExact);
  EXPECT_NEAR(w(1.5), 3.5, kExact);
  EXPECT_NEAR(w(2.0), 4.0, kExact);
  EXPECT_NEAR(w.gamma(0.25), 1.5 / 4.0, kExact);
  EXPECT_THROW(w(2.5), std::invalid_argument);
  EXPECT_THROW(w(-0.1), std::invalid_argument);
}

TEST(Warp, InverseIsExact) {
  Eigen::VectorXd s(4);
  s << 0.0, 0.5, 4.0, 6.0;
  const ma::Warp w(s, 7);
  const ma::Warp inv = ma::inverse(w);
  EXPECT_EQ(inv.reference_frames(), 7);
  EXPECT_EQ(inv.target_frames(), 4);
  expect_strictly_increasing(inv);
  // The inverse is exact at its own samples: w(inverse(j)) = j for every target frame j.
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(w(inv.samples()[j]), j, kTight);
  // On a fine warp, inverse o w and w o inverse are the identity up to interpolation.
  const ma::Warp fine = ma::random_warp(400, 300, {0.5, 3, 1});
  const ma::Warp id1 = ma::compose(ma::inverse(fine), fine);
  const ma::Warp id2 = ma::compose(fine, ma::inverse(fine));
  EXPECT_LT(ma::l1_distance_percent(id1, ma::Warp::identity(400)), kInterpolationPercent);
  EXPECT_LT(ma::l1_distance_percent(id2, ma::Warp::identity(300)), kInterpolationPercent);
}

TEST(Warp, ComposeChecksFrameCounts) {
  EXPECT_THROW(ma::compose(ma::Warp::identity(5), ma::Warp::identity(4)), std::invalid_argument);
  const ma::Warp a = ma::Warp::linear(5, 9);
  const ma::Warp b = ma::Warp::linear(9, 3);
  const ma::Warp c = ma::compose(b, a);
  EXPECT_EQ(c.reference_frames(), 5);
  EXPECT_EQ(c.target_frames(), 3);
  EXPECT_NEAR(c(2.0), 1.0, kTight);
}

TEST(Warp, ResampleKeepsGamma) {
  const ma::Warp w = ma::random_warp(40, 60, {0.8, 3, 7});
  const ma::Warp r = ma::resample(w, 400, 90);
  for (double t : {0.0, 0.1, 0.37, 0.5, 0.9, 1.0}) {
    EXPECT_NEAR(r.gamma(t), w.gamma(t), 2e-3) << t;
  }
  expect_strictly_increasing(r);
}

TEST(Warp, L1DistanceIsExact) {
  // gamma = id, eta: 0 -> 0, 0.5 -> 0.75, 1 -> 1; |difference| is a triangle of height 0.25.
  Eigen::VectorXd s(3);
  s << 0.0, 1.5, 2.0;
  const ma::Warp eta(s, 3);
  EXPECT_NEAR(ma::l1_distance_percent(ma::Warp::identity(3), eta), 12.5, kTight);
  EXPECT_NEAR(ma::l1_distance_percent(eta, eta), 0.0, kExact);
  // Crossing differences: gamma above then below eta. Exact integral with the root split.
  Eigen::VectorXd a(3), b(3);
  a << 0.0, 1.5, 2.0;
  b << 0.0, 0.5, 2.0;
  const double d = ma::l1_distance_percent(ma::Warp(a, 3), ma::Warp(b, 3));
  EXPECT_NEAR(d, 25.0, kTight);  // two triangles of height 0.5, base 0.5 each
  // Different frame counts, same gamma: zero.
  EXPECT_NEAR(ma::l1_distance_percent(ma::Warp::linear(5, 9), ma::Warp::linear(17, 3)), 0.0,
              kExact);
}

TEST(Warp, RandomWarpIsSeededSmoothAndIncreasing) {
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const ma::Warp w = ma::random_warp(120, 80, {0.7, 3, seed});
    expect_strictly_increasing(w);
    const ma::Warp again = ma::random_warp(120, 80, {0.7, 3, seed});
    EXPECT_EQ(w.samples(), again.samples());
  }
  const ma::Warp a = ma::random_warp(50, 50, {0.5, 3, 1});
  const ma::Warp b = ma::random_warp(50, 50, {0.5, 3, 2});
  EXPECT_GT(ma::l1_distance_percent(a, b), 0.1);
  const ma::Warp flat = ma::random_warp(50, 70, {0.0, 3, 1});
  EXPECT_NEAR(ma::l1_distance_percent(flat, ma::Warp::linear(50, 70)), 0.0, 1e-9);
  EXPECT_THROW(ma::random_warp(50, 50, {-1.0, 3, 0}), std::invalid_argument);
  EXPECT_THROW(ma::random_warp(50, 50, {0.5, 0, 0}), std::invalid_argument);
}

TEST(Warp, ReparameterizeInterpolatesPositions) {
  ma::Motion m;
  m.positions.resize(3, 3);
  m.positions << 0, 0, 0, 1, 2, 3, 3, 2, 1;
  Eigen::VectorXd s(2);
  s << 0.0, 2.0;
  ma::Motion two = ma::reparameterize(m, ma::Warp(s, 3));
  EXPECT_EQ(two.frames(), 2);
  EXPECT_EQ(two.position(1, 0), Eigen::Vector3d(3, 2, 1));
  Eigen::VectorXd s3(3);
  s3 << 0.0, 1.5, 2.0;
  ma::Motion three = ma::reparameterize(m, ma::Warp(s3, 3));
  EXPECT_TRUE(three.position(1, 0).isApprox(Eigen::Vector3d(2, 2, 2)));
  EXPECT_THROW(ma::reparameterize(m, ma::Warp::identity(4)), std::invalid_argument);
}
