#include <gtest/gtest.h>

#include <stdexcept>

#include "motion_align/time_curve.hpp"

namespace ma = motion_align;

TEST(TimeCurve, SimplifyStaysWithinTheToleranceWithFewKeys) {
  const ma::Warp w = ma::random_warp(400, 300, {0.5, 3, 7});
  ma::SimplifyOptions o;
  o.tolerance = 0.25;
  const ma::TimeCurve c = ma::simplify_warp(w, o);
  EXPECT_LE(c.max_error, o.tolerance);
  EXPECT_LT(c.frames.size(), 40);  // a smooth warp: few keys
  EXPECT_EQ(c.frames[0], 0.0);
  EXPECT_EQ(c.frames[c.frames.size() - 1], 399.0);
  const ma::Warp back = ma::warp_of_curve(c);
  EXPECT_NEAR((back.samples() - w.samples()).cwiseAbs().maxCoeff(), c.max_error, 1e-9);
  // Handles a third of the way: the Bezier is the Hermite spline fitted.
  EXPECT_NEAR(c.handle_right(0, 0), c.frames[1] / 3.0, 1e-12);
}

TEST(TimeCurve, BadOptionsAndBrokenCurvesThrow) {
  const ma::Warp w = ma::Warp::linear(50, 60);
  ma::SimplifyOptions o;
  o.tolerance = -1;
  EXPECT_THROW(ma::simplify_warp(w, o), std::invalid_argument);
  o.tolerance = 0.25;
  o.max_keys = 1;
  EXPECT_THROW(ma::simplify_warp(w, o), std::invalid_argument);
  o.max_keys = 0;
  ma::TimeCurve c = ma::simplify_warp(w, o);
  EXPECT_EQ(c.frames.size(), 2);  // a linear warp: its two ends
  c.values[1] = 30.0;             // the end moved
  EXPECT_THROW(ma::warp_of_curve(c), std::invalid_argument);
  Eigen::MatrixX2d keys(3, 2), left(3, 2), right(3, 2);
  keys << 0, 0, 20, 40, 49, 30;  // backwards after frame 20
  left = right = keys;
  EXPECT_THROW(ma::warp_of_curve(ma::time_curve_from_keys(keys, left, right, 31)),
               std::invalid_argument);
  keys(1, 0) = 0;  // frames not increasing
  EXPECT_THROW(ma::time_curve_from_keys(keys, left, right, 31), std::invalid_argument);
}
