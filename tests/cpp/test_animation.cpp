// Keyframed curves and forward kinematics.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "motion_align/animation.hpp"

namespace ma = motion_align;

namespace {

constexpr double kExact = 1e-12;
constexpr double kBezierSolve = 1e-9;  // parameter solved by bisection to 2^-60

/// One curve of the given keys, all with the same interpolation; handles a third of the way to
/// each neighbour at the key's value (flat, "auto clamped"-like).
ma::KeyframedCurves curve(const std::vector<std::pair<double, double>>& keys,
                          ma::Interpolation interpolation,
                          ma::Extrapolation extrapolation = ma::Extrapolation::Constant) {
  ma::KeyframedCurves c;
  const int n = static_cast<int>(keys.size());
  c.co.resize(n, 2);
  c.handle_left.resize(n, 2);
  c.handle_right.resize(n, 2);
  for (int k = 0; k < n; ++k) {
    c.co.row(k) << keys[k].first, keys[k].second;
    const double left = k > 0 ? (keys[k].first - keys[k - 1].first) / 3 : 1.0;
    const double right = k + 1 < n ? (keys[k + 1].first - keys[k].first) / 3 : 1.0;
    c.handle_left.row(k) << keys[k].first - left, keys[k].second;
    c.handle_right.row(k) << keys[k].first + right, keys[k].second;
  }
  c.interpolation.assign(n, interpolation);
  c.offsets = {0, n};
  c.extrapolation = {extrapolation};
  return c;
}

Eigen::VectorXd frames(std::initializer_list<double> f) {
  Eigen::VectorXd v(f.size());
  int i = 0;
  for (double x : f) v[i++] = x;
  return v;
}

}  // namespace

TEST(Curves, ConstantLinearAndKeysExactly) {
  const auto lin = curve({{1, 0}, {11, 10}, {21, 0}}, ma::Interpolation::Linear);
  const auto v = ma::evaluate_curves(lin, frames({1, 6, 11, 16, 21}));
  EXPECT_NEAR(v(0, 0), 0.0, kExact);
  EXPECT_NEAR(v(1, 0), 5.0, kExact);
  EXPECT_NEAR(v(2, 0), 10.0, kExact);
  EXPECT_NEAR(v(3, 0), 5.0, kExact);
  const auto con = curve({{1, 0}, {11, 10}}, ma::Interpolation::Constant);
  EXPECT_NEAR(ma::evaluate_curves(con, frames({10.9}))(0, 0), 0.0, kExact);
}

TEST(Curves, BezierWithHandlesOnTheChordIsTheChord) {
  // Handles at a third and two thirds of the chord: the cubic is the straight line, and the
  // frame maps linearly to its parameter.
  auto c = curve({{0, 0}, {9, 3}}, ma::Interpolation::Bezier);
  c.handle_right.row(0) << 3, 1;
  c.handle_left.row(1) << 6, 2;
  const auto v = ma::evaluate_curves(c, frames({1.5, 4.5, 7.25}));
  EXPECT_NEAR(v(0, 0), 0.5, kBezierSolve);
  EXPECT_NEAR(v(1, 0), 1.5, kBezierSolve);
  EXPECT_NEAR(v(2, 0), 7.25 / 3, kBezierSolve);
}

TEST(Curves, BezierFlatHandlesEaseInAndOutSymmetrically) {
  const auto c = curve({{0, 0}, {12, 1}}, ma::Interpolation::Bezier);
  const auto v = ma::evaluate_curves(c, frames({3, 6, 9}));
  EXPECT_NEAR(v(1, 0), 0.5, kBezierSolve);            // symmetric about the midpoint
  EXPECT_NEAR(v(0, 0) + v(2, 0), 1.0, kBezierSolve);  // point symmetric
  EXPECT_LT(v(0, 0), 0.25);                           // eased: slower than linear at the start
}

TEST(Curves, OverlongHandlesAreShortenedToTheSegment) {
  // A right handle 30 frames long on a 10-frame segment: shortened to 10 frames, the curve is a
  // function of time again (monotonic x), so every frame has one value, between the keys'.
  auto c = curve({{0, 0}, {10, 1}}, ma::Interpolation::Bezier);
  c.handle_right.row(0) << 30, 0;
  c.handle_left.row(1) << 10, 1;
  Eigen::VectorXd f = Eigen::VectorXd::LinSpaced(41, 0.125, 9.875);
  const auto v = ma::evaluate_curves(c, f);
  for (Eigen::Index i = 0; i < v.rows(); ++i) {
    EXPECT_GE(v(i, 0), -kBezierSolve);
    EXPECT_LE(v(i, 0), 1.0 + kBezierSolve);
    if (i) {
      EXPECT_GE(v(i, 0), v(i - 1, 0) - kBezierSolve);
    }
  }
}

TEST(Curves, Extrapolation) {
  const auto held = curve({{1, 2}, {5, 6}}, ma::Interpolation::Linear);
  EXPECT_NEAR(ma::evaluate_curves(held, frames({-3}))(0, 0), 2.0, kExact);
  EXPECT_NEAR(ma::evaluate_curves(held, frames({9}))(0, 0), 6.0, kExact);
  const auto lin = curve({{1, 2}, {5, 6}}, ma::Interpolation::Linear, ma::Extrapolation::Linear);
  EXPECT_NEAR(ma::evaluate_curves(lin, frames({-3}))(0, 0), -2.0, kExact);
  EXPECT_NEAR(ma::evaluate_curves(lin, frames({9}))(0, 0), 10.0, kExact);
  // Bezier ends extrapolate along their outer handle (flat here: constant).
  const auto bez = curve({{1, 2}, {5, 6}}, ma::Interpolation::Bezier, ma::Extrapolation::Linear);
  EXPECT_NEAR(ma::evaluate_curves(bez, frames({-3}))(0, 0), 2.0, kExact);
}

TEST(Curves, ManyCurvesAtOnceAndEmptyCurves) {
  auto a = curve({{0, 0}, {10, 10}}, ma::Interpolation::Linear);
  ma::KeyframedCurves both = a;
  both.co.conservativeResize(4, 2);
  both.handle_left.conservativeResize(4, 2);
  both.handle_right.conservativeResize(4, 2);
  both.co.bottomRows(2) = a.co * 2;
  both.handle_left.bottomRows(2) = a.handle_left * 2;
  both.handle_right.bottomRows(2) = a.handle_right * 2;
  both.interpolation.assign(4, ma::Interpolation::Linear);
  both.offsets = {0, 2, 2, 4};  // the middle curve has no keys
  both.extrapolation.assign(3, ma::Extrapolation::Constant);
  const auto v = ma::evaluate_curves(both, frames({5}));
  ASSERT_EQ(v.cols(), 3);
  EXPECT_NEAR(v(0, 0), 5.0, kExact);
  EXPECT_NEAR(v(0, 1), 0.0, kExact);
  EXPECT_NEAR(v(0, 2), 5.0, kExact);  // (0,0)-(20,20) at frame 5
}

TEST(Curves, BadInputIsRefused) {
  auto c = curve({{0, 0}, {10, 1}}, ma::Interpolation::Linear);
  auto unordered = c;
  unordered.co(1, 0) = -1;
  EXPECT_THROW(ma::evaluate_curves(unordered, frames({1})), std::invalid_argument);
  auto offsets = c;
  offsets.offsets = {0, 3};
  EXPECT_THROW(ma::evaluate_curves(offsets, frames({1})), std::invalid_argument);
  auto nan = c;
  nan.handle_left(0, 1) = std::nan("");
  EXPECT_THROW(ma::evaluate_curves(nan, frames({1})), std::invalid_argument);
  EXPECT_THROW(ma::evaluate_curves(c, frames({std::nan("")})), std::invalid_argument);
}

TEST(Rotations, EulerOrdersApplyTheFirstAxisFirst) {
  const Eigen::Vector4d v(0.3, -0.5, 0.7, 0.0);
  const Eigen::Matrix3d rx = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d ry = Eigen::AngleAxisd(-0.5, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d rz = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(ma::rotation_matrix(ma::RotationMode::EulerXYZ, v).isApprox(rz * ry * rx, kExact));
  EXPECT_TRUE(ma::rotation_matrix(ma::RotationMode::EulerZXY, v).isApprox(ry * rx * rz, kExact));
  EXPECT_TRUE(ma::rotation_matrix(ma::RotationMode::EulerYZX, v).isApprox(rx * rz * ry, kExact));
  const Eigen::Vector4d q(2.0, 0.0, 0.0, 2.0);  // unnormalised: 90 degrees about Z
  EXPECT_TRUE(
      ma::rotation_matrix(ma::RotationMode::Quaternion, q)
          .isApprox(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                    kExact));
  const Eigen::Vector4d aa(M_PI / 2, 0.0, 0.0, 5.0);  // unnormalised axis
  EXPECT_TRUE(ma::rotation_matrix(ma::RotationMode::AxisAngle, aa)
                  .isApprox(ma::rotation_matrix(ma::RotationMode::Quaternion, q), kExact));
  EXPECT_TRUE(
      ma::rotation_matrix(ma::RotationMode::AxisAngle, Eigen::Vector4d(1, 0, 0, 0)).isIdentity());
  EXPECT_THROW(ma::parse_rotation_mode("XXY"), std::invalid_argument);
  EXPECT_EQ(ma::parse_rotation_mode("ZYX"), ma::RotationMode::EulerZYX);
}

TEST(Kinematics, TwoBoneChainBendsAtTheJoint) {
  // Bone 0 from the origin up Z (its Y axis along world Z), 1 long; bone 1 continues it, 1 long.
  ma::RestSkeleton s;
  Eigen::Matrix4d up = Eigen::Matrix4d::Identity();
  up.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();  // Y -> Z
  Eigen::Matrix4d up1 = up;
  up1(2, 3) = 1.0;
  s.rest = {up, up1};
  s.lengths = {1.0, 1.0};
  s.parents = {-1, 0};
  s.rotation_modes = {ma::RotationMode::Quaternion, ma::RotationMode::EulerXYZ};
  s.object(0, 3) = 10.0;  // the armature object moved along X
  ma::PoseChannels c;
  c.location = ma::RowMatrix::Zero(2, 6);
  c.rotation = ma::RowMatrix::Zero(2, 8);
  c.scale = ma::RowMatrix::Ones(2, 6);
  c.rotation(0, 0) = c.rotation(1, 0) = 1.0;  // identity quaternion on bone 0
  c.rotation(1, 4 + 2) = M_PI / 2;            // frame 1: bone 1 turned 90 degrees about its Z
  c.scale(1, 3 * 1 + 1) = 2.0;                // and stretched twice along itself
  const ma::Positions p = ma::pose_positions(s, c, {1});
  // Frame 0: heads at (10,0,0), (10,0,1), tail of bone 1 at (10,0,2).
  EXPECT_TRUE(p.row(0).isApprox((Eigen::RowVectorXd(9) << 10, 0, 0, 10, 0, 1, 10, 0, 2).finished(),
                                kExact));
  // Frame 1: bone 1's Y axis (world Z) turned about its Z axis (world -Y) points along -X.
  EXPECT_NEAR(p(1, 6), 10.0 - 2.0, kExact);
  EXPECT_NEAR(p(1, 7), 0.0, kExact);
  EXPECT_NEAR(p(1, 8), 1.0, kExact);
}

TEST(Kinematics, BadSkeletonsAreRefused) {
  ma::RestSkeleton s;
  s.rest = {Eigen::Matrix4d::Identity(), Eigen::Matrix4d::Identity()};
  s.lengths = {1.0, 1.0};
  s.parents = {1, 0};  // a cycle
  s.rotation_modes = {ma::RotationMode::Quaternion, ma::RotationMode::Quaternion};
  ma::PoseChannels c;
  c.location = ma::RowMatrix::Zero(1, 6);
  c.rotation = ma::RowMatrix::Zero(1, 8);
  c.scale = ma::RowMatrix::Ones(1, 6);
  EXPECT_THROW(ma::pose_positions(s, c, {}), std::invalid_argument);
  s.parents = {-1, 2};
  EXPECT_THROW(ma::pose_positions(s, c, {}), std::invalid_argument);
  s.parents = {-1, 0};
  EXPECT_THROW(ma::pose_positions(s, c, {2}), std::invalid_argument);
  c.rotation.resize(1, 4);
  EXPECT_THROW(ma::pose_positions(s, c, {}), std::invalid_argument);
}

namespace {

// A hip with two legs and a spine: bone 0 the hips (root, three children), 1-2 a leg, 3-4 the
// other, 5 the spine; each bone along its own Y, rest frames turned so that no axis is shared.
ma::RestSkeleton branching_skeleton(std::vector<ma::RotationMode> modes) {
  ma::RestSkeleton s;
  const Eigen::Vector3d heads[6] = {{0, 0, 1},    {0.2, 0, 1},    {0.2, 0, 0.5},
                                    {-0.2, 0, 1}, {-0.2, 0, 0.5}, {0, 0, 1.1}};
  const Eigen::Vector3d tails[6] = {{0, 0, 1.1},    {0.2, 0, 0.5},  {0.2, 0.1, 0},
                                    {-0.2, 0, 0.5}, {-0.2, 0.1, 0}, {0, 0, 1.6}};
  s.parents = {-1, 0, 1, 0, 3, 0};
  for (int b = 0; b < 6; ++b) {
    const Eigen::Vector3d y = (tails[b] - heads[b]).normalized();
    const Eigen::Vector3d x = y.unitOrthogonal();
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.block<3, 1>(0, 0) = x;
    m.block<3, 1>(0, 1) = y;
    m.block<3, 1>(0, 2) = x.cross(y);
    m.block<3, 1>(0, 3) = heads[b];
    s.rest.push_back(m);
    s.lengths.push_back((tails[b] - heads[b]).norm());
  }
  s.rotation_modes = std::move(modes);
  s.object(1, 3) = 3.0;
  return s;
}

}  // namespace

TEST(Kinematics, PoseFromPositionsInvertsPosePositions) {
  using M = ma::RotationMode;
  for (const auto& modes :
       {std::vector<M>(6, M::Quaternion), std::vector<M>{M::EulerXYZ, M::EulerZYX, M::EulerYXZ,
                                                         M::AxisAngle, M::EulerXZY, M::EulerZXY}}) {
    const ma::RestSkeleton s = branching_skeleton(modes);
    // A random pose over 5 frames: the root moved, every bone turned.
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> angle(-1.2, 1.2);
    ma::PoseChannels c;
    c.location = ma::RowMatrix::Zero(5, 18);
    c.rotation = ma::RowMatrix::Zero(5, 24);
    c.scale = ma::RowMatrix::Ones(5, 18);
    for (int f = 0; f < 5; ++f) {
      c.location.block<1, 3>(f, 0) << 0.1 * f, -0.05 * f, 0.02 * f;
      for (int b = 0; b < 6; ++b) {
        const Eigen::Quaterniond q = Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitX()) *
                                     Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitZ());
        c.rotation.block<1, 4>(f, 4 * b) << q.w(), q.x(), q.y(), q.z();
      }
    }
    // Poses written as quaternions, read back in each bone's mode.
    ma::RestSkeleton quaternions = s;
    quaternions.rotation_modes.assign(6, M::Quaternion);
    // Heads of all bones, then the tails of the leaves (2, 4, 5) and the hips (0).
    const ma::Positions p = ma::pose_positions(quaternions, c, {2, 4, 5});
    std::vector<ma::PoseGuide> guides;
    const auto head = [&](int b) { return Eigen::Vector3d(s.rest[b].block<3, 1>(0, 3)); };
    const auto tail = [&](int b) {
      return Eigen::Vector3d((s.rest[b] * Eigen::Vector4d(0, s.lengths[b], 0, 1)).head<3>());
    };
    for (int b = 1; b < 6; ++b) guides.push_back({s.parents[b], head(b), b});
    guides.push_back({2, tail(2), 6});
    guides.push_back({4, tail(4), 7});
    guides.push_back({5, tail(5), 8});
    const ma::PoseChannels back = ma::pose_from_positions(s, guides, {0, -1, -1, -1, -1, -1}, p);
    const ma::Positions again = ma::pose_positions(s, back, {2, 4, 5});
    EXPECT_LT((again - p).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_THROW(ma::pose_from_positions(s, guides, {0}, p), std::invalid_argument);
    guides.push_back({0, head(0), 99});
    EXPECT_THROW(ma::pose_from_positions(s, guides, {0, -1, -1, -1, -1, -1}, p),
                 std::invalid_argument);
  }
}
