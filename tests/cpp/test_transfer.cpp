// Motion transfer (transfer.hpp): a standing take onto a rig of another size, foot contacts on a
// track, and bad input named.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "motion_align/transfer.hpp"

namespace ma = motion_align;

namespace {

constexpr double kExact = 1e-9;
// A straight leg in contact is kept a hair short of straight by the IK (1e-4 of its length): the
// hips drop by that much and the knee comes forward by sqrt(2e-4) of a leg (0.7 %, measured).
constexpr double kStraightLeg = 0.01;

/// A standing body in canonical names, Z up, feet on z = 0, legs of length 2 (x `size`).
ma::TransferSkeleton body(double size) {
  ma::TransferSkeleton s;
  const auto add = [&](const std::string& name, int parent, double x, double y, double z) {
    s.names.push_back(name);
    s.parents.push_back(parent);
    s.rest.conservativeResize(s.rest.rows() + 1, 3);
    s.rest.row(s.rest.rows() - 1) << size * x, size * y, size * z;
    return static_cast<int>(s.names.size()) - 1;
  };
  const int hips = add("hips", -1, 0, 0, 2.1);
  const int spine = add("spine", hips, 0, 0, 2.5);
  const int chest = add("chest", spine, 0, 0, 2.9);
  const int neck = add("neck", chest, 0, 0, 3.3);
  add("head", neck, 0, 0, 3.5);
  for (const double side : {1.0, -1.0}) {
    const std::string tag = side > 0 ? ".L" : ".R";
    const int thigh = add("thigh" + tag, hips, 0.2 * side, 0, 2.1);
    const int shin = add("shin" + tag, thigh, 0.2 * side, 0, 1.1);
    const int foot = add("foot" + tag, shin, 0.2 * side, 0, 0.1);
    add("toe" + tag, foot, 0.2 * side, 0.3, 0.0);
    const int arm = add("upper_arm" + tag, chest, 0.3 * side, 0, 3.1);
    const int forearm = add("forearm" + tag, arm, 0.9 * side, 0, 3.1);
    add("hand" + tag, forearm, 1.5 * side, 0, 3.1);
  }
  return s;
}

ma::TransferTake standing(const ma::TransferSkeleton& s, int frames) {
  ma::TransferTake take;
  take.skeleton = s;
  const int n = s.joints();
  take.positions = ma::Positions(frames, 3 * n);
  take.rotations = ma::RowMatrix::Zero(frames, 4 * n);
  for (int k = 0; k < frames; ++k)
    for (int j = 0; j < n; ++j) {
      take.positions.block<1, 3>(k, 3 * j) = s.rest.row(j);
      take.rotations(k, 4 * j) = 1.0;
    }
  take.fps = 30.0;
  return take;
}

}  // namespace

TEST(Transfer, StandingTakeOntoALargerRigStandsOnItsGround) {
  const ma::TransferTake take = standing(body(1.0), 20);
  const ma::TransferSkeleton rig = body(2.5);
  const ma::TransferResult out = ma::transfer(take, rig);
  EXPECT_NEAR(out.scale, 2.5, kExact);
  EXPECT_NEAR(out.travel_scale, 2.5, kExact);
  ASSERT_EQ(out.positions.rows(), 20);
  for (int k = 0; k < 20; ++k)
    for (int j = 0; j < rig.joints(); ++j)
      for (int a = 0; a < 3; ++a)
        EXPECT_NEAR(out.positions(k, 3 * j + a), rig.rest(j, a), kStraightLeg * out.rig_leg)
            << rig.names[j];
  // Both feet in contact over the whole take.
  ASSERT_EQ(out.contacts.size(), 2u);
  for (const ma::Contact& c : out.contacts) {
    EXPECT_EQ(c.first, 0);
    EXPECT_EQ(c.last, 19);
  }
  EXPECT_EQ(out.unreachable, 0);
}

TEST(Transfer, FootContactsOfAStep) {
  // A foot down for 10 frames, up and forward for 10, down again for 10.
  ma::RowMatrix track(30, 3);
  for (int k = 0; k < 30; ++k) {
    const bool up = k >= 10 && k < 20;
    const double u = up ? (k - 9) / 11.0 : 0.0;
    track.row(k) << 0.0, (k < 10 ? 0.0 : k < 20 ? u : 1.0), up ? 0.5 * std::sin(M_PI * u) : 0.0;
  }
  const auto contacts = ma::foot_contacts(track, 1.0, 30.0, 0);
  ASSERT_EQ(contacts.size(), 2u);
  EXPECT_EQ(contacts[0].first, 0);
  EXPECT_NEAR(contacts[0].last, 9, 1);
  EXPECT_NEAR(contacts[1].first, 20, 1);
  EXPECT_EQ(contacts[1].last, 29);
}

TEST(Transfer, BadInputIsNamed) {
  const ma::TransferTake take = standing(body(1.0), 5);
  ma::TransferSkeleton legless;
  for (int j = 0; j < take.skeleton.joints(); ++j) {
    const std::string& name = take.skeleton.names[j];
    if (name.rfind("hips", 0) == 0 || name.rfind("spine", 0) == 0) {
      legless.names.push_back(name);
      legless.parents.push_back(legless.names.size() == 1 ? -1 : 0);
    }
  }
  legless.rest = ma::RowMatrix::Zero(2, 3);
  legless.rest(1, 2) = 0.4;
  try {
    ma::transfer(take, legless);
    FAIL() << "no error for a rig without legs";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("leg"), std::string::npos) << e.what();
  }
  ma::TransferOptions options;
  options.blend = -1.0;
  EXPECT_THROW(ma::transfer(take, body(1.0), options), std::invalid_argument);
  EXPECT_THROW(ma::parse_feet_mode("glued"), std::invalid_argument);
  EXPECT_THROW(ma::parse_root_mode("halved"), std::invalid_argument);
  ma::RowMatrix bad(3, 2);
  bad.setZero();
  EXPECT_THROW(ma::foot_contacts(bad, 1.0, 30.0, 0), std::invalid_argument);
  EXPECT_THROW(ma::foot_contacts(ma::RowMatrix::Zero(3, 3), 0.0, 30.0, 0), std::invalid_argument);
}
