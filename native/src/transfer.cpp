// transfer(): a take of one skeleton performed by another (transfer.hpp; docs/methods.md,
// "Motion transfer"). Every rig joint takes a world rotation relative to its rest pose:
//   - a limb (a canonical joint and the next one down its chain, mapped on both skeletons):
//     D = dR H^-1 S, where dR is the take's rotation of that segment (the take joint's world
//     rotation, corrected by the smallest turn that points its chord where the take's chord
//     points), H the turn about +Z from the take's rest facing to the rig's, S the smallest
//     turn from the rig's rest chord to the take's (after H): T against A pose, a star pose.
//     Every joint of the rig's chain between the two takes it (spines and necks of other bone
//     counts), so the rig's chord points exactly where the take's does;
//   - head, hands, feet and toes (no limb below them): the same with the take joint's own
//     rotation and each joint's own bone direction;
//   - joints named alike on both (fingers): as the head; others follow their parent.
// The hips travel by the leg length ratio; feet in contact are planted by a two-bone IK.
#include "motion_align/transfer.hpp"

#include "internal/hierarchy.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace motion_align {
namespace {

using Quat = Eigen::Quaterniond;
using Vec3 = Eigen::Vector3d;

bool fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

int canonical_index(const std::string& name) {
  const auto& c = canonical_joints();
  return static_cast<int>(std::find(c.begin(), c.end(), name) - c.begin());
}

// The canonical joints a limb from canonical joint `c` may end at, nearest first (the first
// mapped on both skeletons is its far end); none for the ends. The back is one limb from the
// hips to the chest: where a skeleton's "spine" joint sits along it varies (a third of the way
// up on one, two thirds on another), so only the chord from the pelvis to the ribcage is
// matched, its joints turning together.
std::vector<int> limb_ends(int c) {
  static const std::vector<std::pair<std::string, std::vector<std::string>>> kLimbs = {
      {"hips", {"chest", "neck", "head", "spine"}},
      {"chest", {"neck", "head"}},
      {"neck", {"head"}},
      {"shoulder.L", {"upper_arm.L"}},
      {"upper_arm.L", {"forearm.L", "hand.L"}},
      {"forearm.L", {"hand.L"}},
      {"thigh.L", {"shin.L", "foot.L"}},
      {"shin.L", {"foot.L"}},
      {"foot.L", {"toe.L"}},
      {"shoulder.R", {"upper_arm.R"}},
      {"upper_arm.R", {"forearm.R", "hand.R"}},
      {"forearm.R", {"hand.R"}},
      {"thigh.R", {"shin.R", "foot.R"}},
      {"shin.R", {"foot.R"}},
      {"foot.R", {"toe.R"}}};
  const std::string& name = canonical_joints()[c];
  std::vector<int> out;
  for (const auto& [from, ends] : kLimbs)
    if (from == name)
      for (const std::string& e : ends) out.push_back(canonical_index(e));
  return out;
}

std::vector<int> parents_first(const std::vector<int>& parents, const std::string& what) {
  return internal::parents_first(parents, what, "joint");
}

void check_skeleton(const TransferSkeleton& s, const std::string& what) {
  const int n = s.joints();
  if (n < 1) throw std::invalid_argument(what + ": the skeleton has no joints");
  if (static_cast<int>(s.parents.size()) != n || s.rest.rows() != n || s.rest.cols() != 3)
    throw std::invalid_argument(what + ": names, parents and rest (N x 3) must agree in N");
  if (s.directions.size() && (s.directions.rows() != n || s.directions.cols() != 3))
    throw std::invalid_argument(what + ": directions must be N x 3 or empty");
  for (int j = 0; j < n; ++j)
    if (s.parents[j] < -1 || s.parents[j] >= n || s.parents[j] == j)
      throw std::invalid_argument(what + ": parent of joint '" + s.names[j] + "' out of range");
  if (!s.rest.allFinite() || (s.directions.size() && !s.directions.allFinite()))
    throw std::invalid_argument(what + ": the rest pose has values that are not finite");
  parents_first(s.parents, what);
}

Vec3 rest_of(const TransferSkeleton& s, int j) {
  return s.rest.row(j).transpose();
}

// A joint's own bone direction at rest: given, else towards its children's mean (zero for a
// joint without children).
Vec3 own_direction(const TransferSkeleton& s, const std::vector<std::vector<int>>& children,
                   int j) {
  if (s.directions.size()) return s.directions.row(j).transpose();
  Vec3 d = Vec3::Zero();
  for (int c : children[j]) d += rest_of(s, c) - rest_of(s, j);
  return children[j].empty() ? d : Vec3(d / static_cast<double>(children[j].size()));
}

// The smallest turn carrying direction a onto direction b (identity for a zero vector).
Quat swing(const Vec3& a, const Vec3& b) {
  if (a.squaredNorm() < 1e-24 || b.squaredNorm() < 1e-24) return Quat::Identity();
  return Quat::FromTwoVectors(a, b);
}

// The body's own frame in a rest pose, columns (left, forward, up): up along the spine (hips to
// chest, neck or head; +Z without one), left from the right hip to the left (else shoulder,
// upper arm) made square to it, forward = left x up. A rest pose that is not standing (a BVH
// whose offsets lie along its forward axis) has its frame turned with it. `found` says
// whether left and right could be told (else the frame is turned about +Z only, by the
// feet's pointing, or not at all).
Eigen::Matrix3d body_frame(const Eigen::Ref<const RowMatrix>& rest, const JointMap& map,
                           bool* found) {
  const auto at = [&](const char* name) -> Vec3 {
    const int j = map.joint[canonical_index(name)];
    return j < 0 ? Vec3(Vec3::Constant(std::nan(""))) : Vec3(rest.row(j).transpose());
  };
  Vec3 up = Vec3::UnitZ();
  for (const char* top : {"chest", "neck", "head", "spine"}) {
    const Vec3 u = at(top) - at("hips");
    if (u.allFinite() && u.norm() > 0) {
      up = u.normalized();
      break;
    }
  }
  *found = false;
  Vec3 left = Vec3::Zero();
  for (const auto& [l, r] :
       {std::pair{"thigh.L", "thigh.R"}, std::pair{"upper_arm.L", "upper_arm.R"},
        std::pair{"shoulder.L", "shoulder.R"}}) {
    Vec3 v = at(l) - at(r);
    if (!v.allFinite()) continue;
    v -= v.dot(up) * up;
    if (v.norm() > 1e-9) {
      left = v.normalized();
      *found = true;
      break;
    }
  }
  if (!*found) {  // the feet's pointing, on the floor
    for (const auto& [a, t] : {std::pair{"foot.L", "toe.L"}, std::pair{"foot.R", "toe.R"}}) {
      Vec3 f = at(t) - at(a);
      if (!f.allFinite()) continue;
      f -= f.dot(up) * up;
      if (f.norm() > 1e-9) {
        left = f.normalized().cross(up);
        *found = true;
        break;
      }
    }
  }
  if (!*found) left = up.unitOrthogonal();
  Eigen::Matrix3d frame;
  frame.col(0) = left;
  frame.col(1) = left.cross(up).normalized();
  frame.col(2) = up;
  return frame;
}

Motion rest_motion(const TransferSkeleton& s) {
  Motion m;
  m.positions = Positions(1, 3 * s.joints());
  for (int j = 0; j < s.joints(); ++j) m.positions.block<1, 3>(0, 3 * j) = s.rest.row(j);
  m.joint_names = s.names;
  m.parents = s.parents;
  return m;
}

// Percentile `p` in [0, 1] of values (nearest rank).
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

// A take stands on its own z = 0 when its feet in contact are within this many leg lengths of
// it; else its ground is where its feet in contact put it: a toe joint (the ball of the foot)
// and an ankle stand this high above the floor in contact, in leg lengths (an adult's 3 and
// 7 cm of an 85 cm leg; the bundled captures' 0.7-7.7 % and 4.6-12 % at their low level).
constexpr double kGroundWindow = 0.25;
constexpr double kToeHeight = 0.03;
constexpr double kAnkleHeight = 0.08;
// A planted foot is within reach when the leg reaches it this bent at least (hip to ankle over
// the leg's length): a knee short of straight does not snap.
constexpr double kBentLeg = 0.995;
// How far (leg lengths) a planted ankle may settle above or below the take's height, scaled,
// to keep its leg's direction (within the 2 % an animator would not see).
constexpr double kAnkleSlack = 0.015;

Quat quat_at(const RowMatrix& q, Eigen::Index f, int j) {
  return Quat(q(f, 4 * j), q(f, 4 * j + 1), q(f, 4 * j + 2), q(f, 4 * j + 3)).normalized();
}

// 3x^2 - 2x^3 on [0, 1]: a fade that starts and ends at rest.
double smoothstep(double x) {
  return x * x * (3.0 - 2.0 * x);
}

// The rig's joints on the tree path from `from` down to (not including) `to`; empty when `to`
// is not below `from`.
std::vector<int> chain_between(const std::vector<int>& parents, int from, int to) {
  std::vector<int> path;
  for (int j = parents[to]; j >= 0; j = parents[j]) {
    path.push_back(j);
    if (j == from) return path;
  }
  return {};
}

std::string bare_name(const std::string& name) {
  std::string n = name;
  const auto colon = n.rfind(':');
  if (colon != std::string::npos) n = n.substr(colon + 1);
  for (const char* prefix : {"DEF-", "ORG-", "def-"})
    if (n.rfind(prefix, 0) == 0) n = n.substr(std::string(prefix).size());
  std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return std::tolower(c); });
  return n;
}

// How a rig joint is posed: at rest, with its parent, or by a take joint's rotation (its
// counterpart: the same body joint, else the same name), the turn between their rest
// directions after the facings are matched (`fixed` = H^-1 S) carried along.
enum class Rule { Rest, Parent, Take };

struct JointRule {
  Rule rule = Rule::Parent;
  int take_joint = -1;            // Take: the counterpart
  Quat fixed = Quat::Identity();  // H^-1 S
  std::string how = "parent";
};

// A limb's chain on the rig (its joints from the canonical joint down to the next one's parent)
// and on the take: after its joints are posed, its chord is turned to point where the take's
// does, by the joints of the chain that have no other children (the hips or the chest keep the
// placement of their legs, arms and neck), or by all when every one branches.
struct Chain {
  std::vector<int> joints;   // rig, from the limb's start down
  std::vector<int> turners;  // the joints the chord's correction turns
  int rig_to = -1;           // rig joint at the chord's far end
  int take_from = -1, take_to = -1;
};

// Two-bone IK: the hip stays, the ankle reaches `target` (or as close as the leg's lengths
// allow), the knee bends in the plane of the current knee. Returns the turns of the thigh and
// the shin (in the world) and whether the target was out of reach.
bool leg_ik(const Vec3& hip, const Vec3& knee, const Vec3& ankle, const Vec3& target, double upper,
            double lower, const Vec3& forward, Quat* thigh_turn, Quat* shin_turn) {
  Vec3 to = target - hip;
  double d = to.norm();
  bool reached = true;
  const double longest = (upper + lower) * (1.0 - 1e-6);
  const double shortest = std::abs(upper - lower) + 1e-6 * (upper + lower);
  if (d > longest) {
    d = longest;
    reached = false;
  }
  d = std::max(d, shortest);
  const Vec3 dir = to.norm() > 0 ? Vec3(to.normalized()) : Vec3(-Vec3::UnitZ());
  Vec3 pole = (knee - hip) - (knee - hip).dot(dir) * dir;
  if (pole.norm() < 1e-6 * (upper + lower)) pole = forward - forward.dot(dir) * dir;
  if (pole.norm() < 1e-12) pole = dir.unitOrthogonal();
  pole.normalize();
  const double a = (upper * upper - lower * lower + d * d) / (2.0 * d);
  const double h = std::sqrt(std::max(upper * upper - a * a, 0.0));
  const Vec3 new_knee = hip + a * dir + h * pole;
  const Vec3 new_ankle = hip + d * dir;
  *thigh_turn = swing(knee - hip, new_knee - hip);
  const Vec3 turned_shin = *thigh_turn * (ankle - knee);
  *shin_turn = swing(turned_shin, new_ankle - new_knee);
  return reached;
}

}  // namespace

double unit_in_metres(double leg) {
  if (!(leg > 0 && std::isfinite(leg)))
    throw std::invalid_argument("unit_in_metres: the leg length must be > 0 and finite");
  constexpr double kAdultLeg = 0.85;  // metres, hip joint to ankle
  const double units[] = {1.0, 0.01, 0.001, 0.0254, 0.0254 / 0.45};
  double best = 1.0, closest = std::numeric_limits<double>::infinity();
  for (double u : units) {
    const double off = std::abs(std::log(leg * u / kAdultLeg));
    if (off < closest) {
      closest = off;
      best = u;
    }
  }
  return best;
}

const char* feet_mode_name(FeetMode mode) {
  return mode == FeetMode::Planted ? "planted" : "free";
}

FeetMode parse_feet_mode(const std::string& name) {
  if (name == "planted") return FeetMode::Planted;
  if (name == "free") return FeetMode::Free;
  throw std::invalid_argument("unknown feet '" + name + "'; valid: planted, free");
}

const char* root_mode_name(RootMode mode) {
  switch (mode) {
    case RootMode::Scaled:
      return "scaled";
    case RootMode::Source:
      return "source";
    case RootMode::InPlace:
      return "in_place";
  }
  return "scaled";
}

RootMode parse_root_mode(const std::string& name) {
  if (name == "scaled") return RootMode::Scaled;
  if (name == "source") return RootMode::Source;
  if (name == "in_place") return RootMode::InPlace;
  throw std::invalid_argument("unknown root '" + name + "'; valid: scaled, source, in_place");
}

bool ContactOptions::IsValid(std::string* error) const {
  if (!(std::isfinite(height) && height > 0)) return fail(error, "contact height must be > 0");
  if (!(std::isfinite(speed) && speed > 0)) return fail(error, "contact speed must be > 0");
  if (frames < 1) return fail(error, "contact frames must be >= 1");
  if (!(std::isfinite(gap) && gap >= 0)) return fail(error, "contact gap must be >= 0 seconds");
  if (!(std::isfinite(release) && release >= 1)) return fail(error, "contact release must be >= 1");
  return true;
}

bool TransferOptions::IsValid(std::string* error) const {
  if (!contacts.IsValid(error)) return false;
  if (!(std::isfinite(blend) && blend >= 0)) return fail(error, "blend must be >= 0 seconds");
  return true;
}

double foot_low_level(const RowMatrix& track) {
  if (track.cols() != 3 || track.rows() < 1)
    throw std::invalid_argument("foot_low_level: the track must be F x 3, F >= 1");
  std::vector<double> heights(static_cast<std::size_t>(track.rows()));
  for (Eigen::Index k = 0; k < track.rows(); ++k)
    heights[static_cast<std::size_t>(k)] = track(k, 2);
  return percentile(heights, 0.02);
}

std::vector<Contact> foot_contacts(const RowMatrix& track, double leg, double fps, int foot,
                                   const ContactOptions& options, double low) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (track.cols() != 3) throw std::invalid_argument("foot_contacts: the track must be F x 3");
  if (!track.allFinite()) throw std::invalid_argument("foot_contacts: the track is not finite");
  if (!(leg > 0 && std::isfinite(leg))) throw std::invalid_argument("foot_contacts: leg > 0");
  if (!(fps > 0 && std::isfinite(fps))) throw std::invalid_argument("foot_contacts: fps > 0");
  const Eigen::Index frames = track.rows();
  std::vector<Contact> out;
  if (frames < 2) return out;
  if (std::isnan(low)) low = foot_low_level(track);
  if (!std::isfinite(low))
    throw std::invalid_argument("foot_contacts: the low level is not finite");
  const double top = low + options.height * leg;
  const double fastest = options.speed * leg;  // per second
  const double top_out = low + options.release * options.height * leg;
  const double fastest_out = options.release * fastest;
  int start = -1;
  std::vector<Contact> runs;
  for (Eigen::Index k = 0; k <= frames; ++k) {
    bool in = false;
    if (k < frames) {
      const Eigen::Index a = std::max<Eigen::Index>(k - 1, 0);
      const Eigen::Index b = std::min<Eigen::Index>(k + 1, frames - 1);
      const double speed = (track.row(b) - track.row(a)).norm() * fps / static_cast<double>(b - a);
      in = start < 0 ? track(k, 2) <= top && speed <= fastest
                     : track(k, 2) <= top_out && speed <= fastest_out;
    }
    if (in && start < 0) start = static_cast<int>(k);
    if (!in && start >= 0) {
      runs.push_back({foot, start, static_cast<int>(k) - 1});
      start = -1;
    }
  }
  // Runs a short gap apart, the foot low all along, are one contact; then the short ones go.
  const int gap = static_cast<int>(std::lround(options.gap * fps));
  std::vector<Contact> merged;
  for (const Contact& r : runs) {
    if (!merged.empty() && r.first - merged.back().last - 1 <= gap) {
      bool low = true;
      for (int k = merged.back().last + 1; k < r.first; ++k) low = low && track(k, 2) <= top;
      if (low) {
        merged.back().last = r.last;
        continue;
      }
    }
    merged.push_back(r);
  }
  for (const Contact& c : merged)
    if (c.last - c.first + 1 >= options.frames) out.push_back(c);
  return out;
}

double leg_length(const Positions& positions, int joints, const JointMap& map) {
  if (positions.cols() != 3 * joints || positions.rows() < 1)
    throw std::invalid_argument("leg_length: positions must be F x 3N");
  double total = 0.0;
  int sides = 0;
  for (const char* side : {".L", ".R"}) {
    const int t = map.joint[canonical_index(std::string("thigh") + side)];
    const int s = map.joint[canonical_index(std::string("shin") + side)];
    const int f = map.joint[canonical_index(std::string("foot") + side)];
    if (t < 0 || s < 0 || f < 0) continue;
    double sum = 0.0;
    for (Eigen::Index k = 0; k < positions.rows(); ++k) {
      sum += (positions.block<1, 3>(k, 3 * s) - positions.block<1, 3>(k, 3 * t)).norm() +
             (positions.block<1, 3>(k, 3 * f) - positions.block<1, 3>(k, 3 * s)).norm();
    }
    total += sum / static_cast<double>(positions.rows());
    ++sides;
  }
  if (!sides) throw std::invalid_argument("leg_length: no leg (thigh, shin, foot) is mapped");
  return total / sides;
}

TransferResult transfer(const TransferTake& take, const TransferSkeleton& rig,
                        const TransferOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("transfer: " + error);
  const TransferSkeleton& src = take.skeleton;
  check_skeleton(src, "transfer: the take");
  check_skeleton(rig, "transfer: the rig");
  const int n = src.joints(), b = rig.joints();
  const Eigen::Index frames = take.positions.rows();
  if (frames < 1 || take.positions.cols() != 3 * n || take.rotations.rows() != frames ||
      take.rotations.cols() != 4 * n)
    throw std::invalid_argument(
        "transfer: the take needs F x 3N positions and F x 4N rotations "
        "(F >= 1) for its " +
        std::to_string(n) + " joints");
  if (!take.positions.allFinite() || !take.rotations.allFinite())
    throw std::invalid_argument("transfer: the take has values that are not finite");
  if (!(take.fps > 0 && std::isfinite(take.fps)))
    throw std::invalid_argument("transfer: the take's fps must be > 0");

  // Both skeletons onto the body joints; the legs and the hips must be there on both.
  Motion take_motion;
  take_motion.positions = take.positions;
  take_motion.joint_names = src.names;
  take_motion.parents = src.parents;
  take_motion.fps = take.fps;
  TransferResult out;
  out.take_map = map_joints(take_motion, options.take_map);
  out.rig_map = map_joints(rest_motion(rig), options.rig_map);
  const auto& canon = canonical_joints();
  const int nc = static_cast<int>(canon.size());
  const auto tc = [&](int c) { return out.take_map.joint[c]; };
  const auto rc = [&](int c) { return out.rig_map.joint[c]; };
  const int hips = canonical_index("hips");
  for (const auto& [who, map] : {std::pair<const char*, const JointMap*>{"take", &out.take_map},
                                 std::pair<const char*, const JointMap*>{"rig", &out.rig_map}}) {
    if (map->joint[hips] < 0)
      throw std::invalid_argument(std::string("transfer: no hips found on the ") + who +
                                  ": name its pelvis joint (hips) or map it (overrides)");
  }
  bool legs = false;
  for (const char* side : {".L", ".R"}) {
    bool both = true;
    for (const char* part : {"thigh", "shin", "foot"}) {
      const int c = canonical_index(std::string(part) + side);
      both = both && tc(c) >= 0 && rc(c) >= 0;
    }
    legs = legs || both;
  }
  if (!legs) {
    std::string missing;
    for (const auto& [who, map] : {std::pair<const char*, const JointMap*>{"take", &out.take_map},
                                   std::pair<const char*, const JointMap*>{"rig", &out.rig_map}})
      for (const char* part : {"thigh.L", "shin.L", "foot.L", "thigh.R", "shin.R", "foot.R"})
        if (map->joint[canonical_index(part)] < 0)
          missing += std::string(missing.empty() ? "" : ", ") + who + " " + part;
    throw std::invalid_argument(
        "transfer: a leg (thigh, shin, foot) is needed on both the take "
        "and the rig; not found: " +
        missing);
  }

  // Sizes, facing, ground.
  out.take_leg = leg_length(take.positions, n, out.take_map);
  out.rig_leg = leg_length(rest_motion(rig).positions, b, out.rig_map);
  if (!(out.take_leg > 0) || !(out.rig_leg > 0))
    throw std::invalid_argument(
        "transfer: a skeleton's legs have no length (its thigh, shin "
        "and foot joints coincide)");
  const double s = out.scale = out.rig_leg / out.take_leg;
  // H: the turn from the take's rest body frame to the rig's (about +Z between two standing
  // rest poses; any turn for a rest pose lying along another axis).
  bool take_found = false, rig_found = false;
  const Eigen::Matrix3d take_frame = body_frame(src.rest, out.take_map, &take_found);
  const Eigen::Matrix3d rig_frame = body_frame(rig.rest, out.rig_map, &rig_found);
  const Quat H = take_found && rig_found ? Quat(Eigen::Matrix3d(rig_frame * take_frame.transpose()))
                                         : Quat::Identity();
  const Quat H_inverse = H.inverse();
  const Vec3 rig_facing = rig_frame.col(1);
  {  // the heading: where H turns the forward axis +Y, on the floor
    const Vec3 f = H * Vec3::UnitY();
    out.heading = std::hypot(f.x(), f.y()) > 0 ? std::atan2(-f.x(), f.y()) : 0.0;
  }

  std::vector<std::vector<int>> take_children(n), rig_children(b);
  for (int j = 0; j < n; ++j)
    if (src.parents[j] >= 0) take_children[src.parents[j]].push_back(j);
  for (int j = 0; j < b; ++j)
    if (rig.parents[j] >= 0) rig_children[rig.parents[j]].push_back(j);

  // Contacts on the take, and its ground.
  for (int side = 0; side < 2; ++side) {
    const std::string tag = side == 0 ? ".L" : ".R";
    const int toe = canonical_index("toe" + tag), ankle = canonical_index("foot" + tag);
    // The same joint on both: the toes where both have them, else the ankles.
    const bool toes = tc(toe) >= 0 && rc(toe) >= 0;
    out.take_foot[side] = toes ? tc(toe) : tc(ankle);
    out.rig_foot[side] = toes ? rc(toe) : rc(ankle);
    out.rig_ankle[side] = rc(ankle);
    if (out.take_foot[side] < 0) continue;
    const RowMatrix track = take.positions.middleCols(3 * out.take_foot[side], 3);
    const auto found = foot_contacts(track, out.take_leg, take.fps, side, options.contacts);
    out.contacts.insert(out.contacts.end(), found.begin(), found.end());
  }
  std::sort(out.contacts.begin(), out.contacts.end(),
            [](const Contact& a, const Contact& c) { return a.first < c.first; });
  {
    // The take's ground, from its lowest foot joints (its toes where it has them, else its
    // ankles): their height in contact.
    std::vector<double> in_contact, lowest;
    int ground_joint[2] = {-1, -1};
    bool toes_on_take = true;
    for (int side = 0; side < 2; ++side) {
      const std::string tag = side == 0 ? ".L" : ".R";
      const int toe = tc(canonical_index("toe" + tag));
      ground_joint[side] = toe >= 0 ? toe : tc(canonical_index("foot" + tag));
      toes_on_take = toes_on_take && toe >= 0;
    }
    for (const Contact& c : out.contacts)
      if (ground_joint[c.foot] >= 0)
        for (int k = c.first; k <= c.last; ++k)
          in_contact.push_back(take.positions(k, 3 * ground_joint[c.foot] + 2));
    for (int side = 0; side < 2; ++side)
      if (ground_joint[side] >= 0)
        for (Eigen::Index k = 0; k < frames; ++k)
          lowest.push_back(take.positions(k, 3 * ground_joint[side] + 2));
    const double level =
        in_contact.empty() ? percentile(lowest, 0.02) : percentile(in_contact, 0.5);
    if (std::abs(level) <= kGroundWindow * out.take_leg) {
      // It stands on its own z = 0, or a little under it where its feet dip below (a floor
      // calibrated a few millimetres high): no lower than its feet's low level.
      out.take_ground = std::min(0.0, percentile(lowest, 0.02));
    } else {
      // Its floor is elsewhere (the hips at the origin): the feet in contact stand as high
      // above it as a person's do.
      out.take_ground = level - (toes_on_take ? kToeHeight : kAnkleHeight) * out.take_leg;
    }
  }

  // Each rig joint's rule: its counterpart on the take where it has one, its parent's rotation
  // otherwise; the limbs' chains, whose chords are then pointed where the take's point.
  std::vector<JointRule> rules(b);
  out.source.assign(b, -1);
  const double eps = 1e-6;
  // A limb's correspondence: each side's rest direction reached from hanging straight down its
  // body (up, for a limb both hold upwards: a spine, a neck) by the smallest turn, so that its
  // roll is read the same way on both; a rest arm lowered from T to A in its vertical plane then
  // corresponds exactly as its T pose turned. Where a direction points against that axis, the
  // smallest turn between the two directions.
  const Vec3 rig_up = rig_frame.col(2);
  const auto fixed_of = [&](const Vec3& rig_direction, const Vec3& take_direction) {
    if (rig_direction.norm() < eps * out.rig_leg || take_direction.norm() < eps * out.take_leg)
      return H_inverse;  // a zero-length segment: its rotation without a direction
    const Vec3 a = rig_direction.normalized(), t = (H * take_direction).normalized();
    const Vec3 hang = a.dot(rig_up) > 0.5 && t.dot(rig_up) > 0.5 ? rig_up : Vec3(-rig_up);
    if (a.dot(hang) < -0.95 || t.dot(hang) < -0.95)
      return Quat(H_inverse * swing(rig_direction, H * take_direction));
    return Quat((H_inverse * swing(hang, t) * swing(hang, a).inverse()).normalized());
  };
  std::vector<int> counterpart(b, -1);
  std::vector<std::string> found_by(b);
  for (int c = 0; c < nc; ++c)
    if (rc(c) >= 0 && tc(c) >= 0) {
      counterpart[rc(c)] = tc(c);
      found_by[rc(c)] = "body joint";
    }
  {
    std::vector<std::string> bare(n);
    for (int t = 0; t < n; ++t) bare[t] = bare_name(src.names[t]);
    std::vector<bool> taken(n, false);
    for (int j = 0; j < b; ++j)
      if (counterpart[j] >= 0) taken[counterpart[j]] = true;
    for (int j = 0; j < b; ++j) {
      if (counterpart[j] >= 0) continue;
      const auto it = std::find(bare.begin(), bare.end(), bare_name(rig.names[j]));
      const int t = static_cast<int>(it - bare.begin());
      if (it != bare.end() && !taken[t]) {
        counterpart[j] = t;
        found_by[j] = "name";
        taken[t] = true;
      }
    }
  }
  // The limbs' chains, and each chain joint's direction towards the chain's end on both sides.
  std::vector<Chain> chains;
  std::vector<bool> in_chain(b, false);
  std::vector<Vec3> rig_direction(b), take_direction(b);
  std::vector<bool> directed(b, false);
  for (int c = 0; c < nc; ++c) {
    if (rc(c) < 0 || tc(c) < 0) continue;
    int child = -1;
    std::vector<int> path, take_path;
    for (int e : limb_ends(c)) {
      if (rc(e) < 0 || tc(e) < 0) continue;
      path = chain_between(rig.parents, rc(c), rc(e));
      take_path = chain_between(src.parents, tc(c), tc(e));
      if (!path.empty() && !take_path.empty()) {
        child = e;
        break;
      }
    }
    if (child < 0) continue;
    std::reverse(path.begin(), path.end());  // from the limb's start down
    Chain chain;
    chain.joints = path;
    chain.rig_to = rc(child);
    chain.take_from = tc(c);
    chain.take_to = tc(child);
    for (std::size_t i = 0; i < path.size(); ++i) {
      const int j = path[i];
      const int next = i + 1 < path.size() ? path[i + 1] : rc(child);
      rig_direction[j] = rest_of(rig, next) - rest_of(rig, j);
      directed[j] = true;
      if (rig_children[j].size() <= 1) chain.turners.push_back(j);
    }
    if (chain.turners.empty()) chain.turners = path;
    for (int j : path) in_chain[j] = true;
    // The take's direction at each counterpart on its own path.
    std::vector<int> take_down = take_path;
    std::reverse(take_down.begin(), take_down.end());
    for (int j : path) {
      const int t = counterpart[j];
      const auto at = std::find(take_down.begin(), take_down.end(), t);
      if (t < 0 || at == take_down.end()) continue;
      const int next = at + 1 != take_down.end() ? *(at + 1) : tc(child);
      take_direction[j] = rest_of(src, next) - rest_of(src, t);
    }
    chains.push_back(std::move(chain));
  }
  // Parents first: a joint without a limb (a head, hand, foot, finger) under a joint that has a
  // correspondence takes its parent's first, then the smallest turn left between their bones
  // (a rest arm lowered from T to A turns its hand with it, roll included, as a rigid turn).
  for (int j : parents_first(rig.parents, "transfer: the rig")) {
    JointRule& r = rules[j];
    const int t = counterpart[j];
    if (t < 0) continue;
    r.rule = Rule::Take;
    r.take_joint = t;
    const Vec3 rd = directed[j] ? rig_direction[j] : own_direction(rig, rig_children, j);
    const Vec3 td = directed[j] && take_direction[j].squaredNorm() > 0
                        ? take_direction[j]
                        : own_direction(src, take_children, t);
    const int parent = rig.parents[j];
    if (!directed[j] && parent >= 0 && rules[parent].rule == Rule::Take) {
      const Quat& up = rules[parent].fixed;
      r.fixed = rd.norm() < eps * out.rig_leg || td.norm() < eps * out.take_leg
                    ? up
                    : Quat((swing(up * rd, td) * up).normalized());
    } else {
      r.fixed = fixed_of(rd, td);
    }
    r.how = found_by[j];
    out.source[j] = t;
  }
  // The joints above the hips (a root or master bone) and outside its tree stay at rest.
  std::vector<bool> below_hips(b, false);
  const std::vector<int> order = parents_first(rig.parents, "transfer: the rig");
  for (int j : order)
    below_hips[j] = j == rc(hips) || (rig.parents[j] >= 0 && below_hips[rig.parents[j]]);
  for (int j = 0; j < b; ++j)
    if (!below_hips[j]) {
      rules[j].rule = Rule::Rest;
      rules[j].how = "rest";
      out.source[j] = -1;
    }
  out.how.resize(b);
  for (int j = 0; j < b; ++j) out.how[j] = rules[j].how;
  const auto take_pos = [&](Eigen::Index k, int j) -> Vec3 {
    return take.positions.block<1, 3>(k, 3 * j).transpose();
  };

  // The hips' track.
  const int take_hips = tc(hips), rig_hips = rc(hips);
  out.travel_scale = s;
  if (options.root == RootMode::Source)
    out.travel_scale = unit_in_metres(out.take_leg) / unit_in_metres(out.rig_leg);
  if (options.root == RootMode::InPlace) out.travel_scale = 0.0;
  const Vec3 start = take.positions.block<1, 3>(0, 3 * take_hips).transpose();

  // Rotations and positions, frame by frame.
  out.rotations = RowMatrix(frames, 4 * b);
  out.positions = Positions(frames, 3 * b);
  std::vector<Quat> d(b);
  std::vector<Vec3> p(b);
  // How far the hips are lowered at each frame so that the planted feet can be reached.
  std::vector<double> drop(static_cast<std::size_t>(frames), 0.0);
  const auto forward_kinematics = [&](Eigen::Index k) {
    for (int j : order) {
      const int parent = rig.parents[j];
      if (rules[j].rule == Rule::Rest && j != rig_hips) {
        p[j] = parent >= 0 && rules[parent].rule != Rule::Rest
                   ? Vec3(p[parent] + d[parent] * (rest_of(rig, j) - rest_of(rig, parent)))
                   : rest_of(rig, j);
        continue;
      }
      if (j == rig_hips) {
        const Vec3 h = take_pos(k, take_hips);
        p[j].z() = s * (h.z() - out.take_ground) - drop[static_cast<std::size_t>(k)];
        p[j].head<2>() = s * start.head<2>() + out.travel_scale * (h - start).head<2>();
        continue;
      }
      p[j] = p[parent] + d[parent] * (rest_of(rig, j) - rest_of(rig, parent));
    }
  };
  for (Eigen::Index k = 0; k < frames; ++k) {
    for (int j : order) {
      const JointRule& r = rules[j];
      switch (r.rule) {
        case Rule::Rest:
          d[j] = Quat::Identity();
          break;
        case Rule::Parent:
          d[j] = rig.parents[j] >= 0 ? d[rig.parents[j]] : Quat::Identity();
          break;
        case Rule::Take:
          d[j] = quat_at(take.rotations, k, r.take_joint) * r.fixed;
          break;
      }
    }
    // Each limb's chord where the take's points (limbs are corrected from the body outwards:
    // a chain's correction turns the chains below it through their parents' rotation). The
    // chain's turners turn together so that the chord (the fixed part a plus the turned part b)
    // points along the take's: a + turn(b) = lambda w.
    for (const Chain& chain : chains) {
      Vec3 fixed_part = Vec3::Zero(), turned_part = Vec3::Zero();
      for (std::size_t i = 0; i < chain.joints.size(); ++i) {
        const int j = chain.joints[i];
        const int next = i + 1 < chain.joints.size() ? chain.joints[i + 1] : chain.rig_to;
        const Vec3 segment = d[j] * (rest_of(rig, next) - rest_of(rig, j));
        const bool turner =
            std::find(chain.turners.begin(), chain.turners.end(), j) != chain.turners.end();
        (turner ? turned_part : fixed_part) += segment;
      }
      Vec3 wanted = take_pos(k, chain.take_to) - take_pos(k, chain.take_from);
      if (turned_part.norm() < eps * out.rig_leg || wanted.norm() < eps * out.take_leg) continue;
      wanted.normalize();
      const double along = fixed_part.dot(wanted);
      const double under = along * along - fixed_part.squaredNorm() + turned_part.squaredNorm();
      const double lambda = along + std::sqrt(std::max(under, 0.0));
      const Quat turn = swing(turned_part, lambda * wanted - fixed_part);
      for (int j : chain.turners) d[j] = (turn * d[j]).normalized();
      // Joints that follow a turned one (their rule: the parent; not a chain's own) follow.
      for (int j : order)
        if (rules[j].rule == Rule::Parent && !in_chain[j] && rig.parents[j] >= 0)
          d[j] = d[rig.parents[j]];
    }
    for (int j = 0; j < b; ++j)
      out.rotations.block<1, 4>(k, 4 * j) << d[j].w(), d[j].x(), d[j].y(), d[j].z();
    forward_kinematics(k);
    for (int j = 0; j < b; ++j) out.positions.block<1, 3>(k, 3 * j) = p[j].transpose();
  }

  // The hips' height: where the feet stand on the ground as the take's do (the ankles in
  // contact at the take's height, scaled), smoothly; between contacts carried over, without any
  // where the hip joints are as high as the take's, scaled (proportions that differ leave the
  // legs' directions alone: no knee bends to make up for them).
  {
    std::vector<double> offset(static_cast<std::size_t>(frames), std::nan(""));
    std::vector<double> sum(static_cast<std::size_t>(frames), 0.0);
    std::vector<int> count(static_cast<std::size_t>(frames), 0);
    for (const Contact& c : out.contacts) {
      const int take_ankle = tc(canonical_index(c.foot == 0 ? "foot.L" : "foot.R"));
      const int ankle = out.rig_ankle[c.foot];
      if (take_ankle < 0 || ankle < 0) continue;
      for (int k = c.first; k <= c.last; ++k) {
        sum[k] += s * (take.positions(k, 3 * take_ankle + 2) - out.take_ground) -
                  out.positions(k, 3 * ankle + 2);
        ++count[k];
      }
    }
    bool any = false;
    for (Eigen::Index k = 0; k < frames; ++k)
      if (count[k]) {
        offset[k] = sum[k] / count[k];
        any = true;
      }
    if (!any) {  // no contact: the hip joints at the take's height, scaled
      double total = 0.0;
      int counted = 0;
      for (const char* side : {"thigh.L", "thigh.R"}) {
        const int t = tc(canonical_index(side)), r = rc(canonical_index(side));
        if (t < 0 || r < 0) continue;
        for (Eigen::Index k = 0; k < frames; ++k) {
          total +=
              s * (take.positions(k, 3 * t + 2) - out.take_ground) - out.positions(k, 3 * r + 2);
          ++counted;
        }
      }
      std::fill(offset.begin(), offset.end(), counted ? total / counted : 0.0);
    }
    // Between contacts: the value carried linearly from one to the next.
    int previous = -1;
    for (Eigen::Index k = 0; k < frames; ++k) {
      if (std::isnan(offset[k])) continue;
      if (previous < 0) {
        for (Eigen::Index i = 0; i < k; ++i) offset[i] = offset[k];
      } else {
        for (Eigen::Index i = previous + 1; i < k; ++i)
          offset[i] = offset[previous] +
                      (offset[k] - offset[previous]) * (i - previous) / double(k - previous);
      }
      previous = static_cast<int>(k);
    }
    for (Eigen::Index i = previous + 1; i < frames && previous >= 0; ++i)
      offset[i] = offset[previous];
    const int spread = std::max(1, static_cast<int>(std::lround(0.1 * take.fps)));
    for (Eigen::Index k = 0; k < frames; ++k) {
      double total = 0.0;
      int n_in = 0;
      for (Eigen::Index i = std::max<Eigen::Index>(0, k - spread);
           i <= std::min<Eigen::Index>(frames - 1, k + spread); ++i) {
        total += offset[i];
        ++n_in;
      }
      drop[k] = -total / n_in;
      for (int j = 0; j < b; ++j)
        if (below_hips[j]) out.positions(k, 3 * j + 2) -= drop[k];
    }
  }

  // Feet: planted where the take's contacts are, by a two-bone IK blended in and out; the hips
  // lowered, smoothly, where a planted foot would be out of the leg's reach (Kovar et al.).
  if (options.feet == FeetMode::Planted) {
    struct Leg {
      int thigh = -1, shin = -1, ankle = -1;
      std::vector<int> upper_chain, lower_chain;
      double upper = 0.0, lower = 0.0;
      std::vector<Vec3> target;
      std::vector<bool> moved;
      std::vector<Quat> foot_fix;  // the foot's pitch in contact (identity elsewhere)
    };
    std::vector<Leg> legs;
    for (int side = 0; side < 2; ++side) {
      const std::string tag = side == 0 ? ".L" : ".R";
      Leg leg;
      leg.thigh = rc(canonical_index("thigh" + tag));
      leg.shin = rc(canonical_index("shin" + tag));
      leg.ankle = rc(canonical_index("foot" + tag));
      const int ankle = leg.ankle;
      const int take_ankle = tc(canonical_index("foot" + tag));
      if (leg.thigh < 0 || leg.shin < 0 || ankle < 0 || take_ankle < 0) continue;
      leg.upper_chain = chain_between(rig.parents, leg.thigh, leg.shin);
      leg.lower_chain = chain_between(rig.parents, leg.shin, ankle);
      if (leg.upper_chain.empty() || leg.lower_chain.empty()) continue;
      leg.upper = (rest_of(rig, leg.shin) - rest_of(rig, leg.thigh)).norm();
      leg.lower = (rest_of(rig, ankle) - rest_of(rig, leg.shin)).norm();
      if (!(leg.upper > 0 && leg.lower > 0)) continue;
      const int toe = rc(canonical_index("toe" + tag));
      const int take_toe = tc(canonical_index("toe" + tag));
      const int planted_joint = out.rig_foot[side];  // the toe where the rig has one
      const int take_planted = out.take_foot[side];
      if (planted_joint < 0 || take_planted < 0) continue;
      // Each frame's target for the contact joint (where the legs put it outside contacts);
      // the ankle's follows from the foot's own rotation (the take's).
      std::vector<Vec3>& target = leg.target;
      target.resize(frames);
      leg.moved.assign(frames, false);
      leg.foot_fix.assign(frames, Quat::Identity());
      std::vector<double> weight(frames, 0.0);
      const double ankle_floor =
          s * (take.positions.col(3 * take_ankle + 2).minCoeff() - out.take_ground);
      for (Eigen::Index k = 0; k < frames; ++k)
        target[k] = out.positions.block<1, 3>(k, 3 * planted_joint).transpose();
      // Planted, then moving as the take's foot moved on the floor (its slide, scaled; nothing
      // for a foot the performer kept still), so each contact starts, holds and ends as the
      // take's. With the hips' travel scaled otherwise than the
      // legs ("source", "in_place"), the floor moves under the feet by the difference.
      const int last_frame = static_cast<int>(frames) - 1;
      std::vector<const Contact*> own;
      for (const Contact& c : out.contacts)
        if (c.foot == side) own.push_back(&c);
      const auto floor_of = [&](int k) -> Eigen::Vector2d {
        return s * take.positions.block<1, 2>(k, 3 * take_planted).transpose() +
               (out.travel_scale - s) * take.positions.block<1, 2>(k, 3 * take_hips).transpose();
      };
      const auto legs_put = [&](int k) -> Eigen::Vector2d {
        return out.positions.block<1, 2>(k, 3 * planted_joint).transpose();
      };
      std::vector<Eigen::Vector2d> base(own.size());  // contact i's path: floor_of(k) + base[i]
      // A leg a little longer or shorter than the other, or than the take's scaled, keeps its
      // direction: its ankle settles up to kAnkleSlack legs from the take's height (the median
      // gap over the foot's contacts) rather than the knee bending to make it up.
      double settled = 0.0;
      {
        std::vector<double> gaps;
        for (const Contact* c : own)
          for (int k = c->first; k <= c->last; ++k)
            gaps.push_back(out.positions(k, 3 * ankle + 2) -
                           s * (take.positions(k, 3 * take_ankle + 2) - out.take_ground));
        settled = std::clamp(percentile(gaps, 0.5), -kAnkleSlack * out.rig_leg,
                             kAnkleSlack * out.rig_leg);
      }
      // About a contact the foot stays on its path while the take's is still near the ground
      // (as low as the detector releases a contact at: the contact starts and ends as the
      // take's), then fades to where the legs put it over `blend` (Kovar et al.), by the
      // distance the take's foot travels rather than by time: it leaves the path where it
      // moves fast, mid-swing.
      const int blend = static_cast<int>(std::lround(options.blend * take.fps));
      const double release_top = foot_low_level(take.positions.middleCols(3 * take_planted, 3)) +
                                 options.contacts.release * options.contacts.height * out.take_leg;
      const auto near_ground = [&](int k) {
        return take.positions(k, 3 * take_planted + 2) <= release_top;
      };
      std::vector<double> travelled(static_cast<std::size_t>(frames), 0.0);
      for (int k = 1; k <= last_frame; ++k)
        travelled[k] = travelled[k - 1] + (take.positions.block<1, 3>(k, 3 * take_planted) -
                                           take.positions.block<1, 3>(k - 1, 3 * take_planted))
                                              .norm();
      // How far from frame a towards frame b the take's foot has come at k: 0 at a, 1 one
      // frame beyond b; by time where it does not move.
      const auto progress = [&](int k, int a, int b) {
        const int step = b >= a ? 1 : -1;
        const int beyond = std::clamp(b + step, 0, last_frame);
        const double whole = std::abs(travelled[beyond] - travelled[a]);
        if (beyond == b || whole <= 1e-9 * out.take_leg)
          return smoothstep(static_cast<double>(std::abs(k - a)) / (std::abs(b - a) + 1));
        return smoothstep(std::min(1.0, std::abs(travelled[k] - travelled[a]) / whole));
      };
      const auto put = [&](int k, const Eigen::Vector2d& xy, double w) {
        target[k].head<2>() = xy;
        weight[k] = w;
      };
      // From contact i's path (held up to frame `edge`) to the legs' place over n frames
      // outwards (step +1 after the contact, -1 before it).
      const auto fade_out_of = [&](std::size_t i, int edge, int n, int step) {
        for (int j = 1; j <= n; ++j) {
          const int k = edge + step * j;
          const double w = 1.0 - progress(k, edge, edge + step * n);
          put(k, w * (floor_of(k) + base[i]) + (1.0 - w) * legs_put(k), w);
        }
      };
      // The frames after each contact up to the next of this foot (or the take's end): those
      // held near the ground after it and before the next, and those free between.
      struct Gap {
        int from = 0, to = 0, guard_out = 0, guard_in = 0, free = 0;
      };
      std::vector<Gap> gaps(own.size());
      for (std::size_t i = 0; i < own.size(); ++i) {
        Gap& g = gaps[i];
        const bool inner = i + 1 < own.size();
        g.from = own[i]->last + 1;
        g.to = inner ? own[i + 1]->first - 1 : last_frame;
        const int length = g.to - g.from + 1;
        const int half = inner ? length / 2 : length;
        while (g.guard_out < half && near_ground(g.from + g.guard_out)) ++g.guard_out;
        if (inner)
          while (g.guard_in < length - half && near_ground(g.to - g.guard_in)) ++g.guard_in;
        g.free = length - g.guard_out - g.guard_in;
      }
      // Contacts too close to leave the path between them are one path (the foot moving
      // between them as the take's moved). Each path goes through where the legs put the foot
      // on average over its contacts (the leg IK's least turn overall).
      const auto joined = [&](std::size_t i) { return i + 1 < own.size() && gaps[i].free < 4; };
      for (std::size_t i = 0; i < own.size();) {
        std::size_t j = i;
        while (joined(j)) ++j;
        Eigen::Vector2d sum = Eigen::Vector2d::Zero();
        int count = 0;
        for (int k = own[i]->first; k <= own[j]->last; ++k, ++count)
          sum += legs_put(k) - floor_of(k);
        for (std::size_t m = i; m <= j; ++m) base[m] = sum / count;
        i = j + 1;
      }
      for (std::size_t i = 0; i < own.size(); ++i) {
        const Contact& c = *own[i];
        for (int k = c.first; k <= c.last; ++k) put(k, floor_of(k) + base[i], 1.0);
        const Gap& g = gaps[i];
        const int gap_from = g.from, gap_to = g.to, guard_out = g.guard_out, guard_in = g.guard_in,
                  free = g.free;
        if (joined(i)) {
          for (int k = gap_from; k <= gap_to; ++k) put(k, floor_of(k) + base[i], 1.0);
          continue;
        }
        for (int k = gap_from; k < gap_from + guard_out; ++k) put(k, floor_of(k) + base[i], 1.0);
        const int n_out = std::min(blend, i + 1 < own.size() ? free / 2 : free);
        fade_out_of(i, gap_from + guard_out - 1, n_out, +1);
        if (i + 1 < own.size()) {
          for (int k = gap_to - guard_in + 1; k <= gap_to; ++k)
            put(k, floor_of(k) + base[i + 1], 1.0);
          fade_out_of(i + 1, gap_to - guard_in + 1, std::min(blend, free - n_out), -1);
        }
      }
      if (!own.empty()) {  // before the first contact
        const int first = own[0]->first;
        int guard_in = 0;
        while (guard_in < first && near_ground(first - 1 - guard_in)) ++guard_in;
        for (int k = first - guard_in; k < first; ++k) put(k, floor_of(k) + base[0], 1.0);
        fade_out_of(0, first - guard_in, std::min(blend, first - guard_in), -1);
      }
      for (Eigen::Index k = 0; k < frames; ++k) {
        Quat foot_turn = quat_at(out.rotations, k, ankle);
        const double own = s * (take.positions(k, 3 * take_ankle + 2) - out.take_ground);
        const double w = weight[k];
        // The turn that pitches the foot about the ankle so that the toe stands `rise` above
        // or below it (identity for a foot pointing straight up or down); `*missing`: how much
        // of the rise a foot too short could not make.
        const auto pitch_to = [&](double rise, double* missing) -> Quat {
          const Vec3 foot = foot_turn * (rest_of(rig, toe) - rest_of(rig, ankle));
          const double length = foot.norm();
          const Eigen::Vector2d across = foot.head<2>();
          if (missing) *missing = 0.0;
          if (!(length > 0.0) || across.norm() <= 1e-9 * length) return Quat::Identity();
          const double made = std::clamp(rise, -0.99 * length, 0.99 * length);
          if (missing) *missing = rise - made;
          Vec3 wanted;
          wanted << across.normalized() * std::sqrt(length * length - made * made), made;
          return swing(foot, wanted);
        };
        double toe_first = 0.0;  // how far the ankle moves for the toe to stand where it should
        if (toe >= 0 && take_toe >= 0 && w > 0.0) {
          // In contact the foot's two joints stand as high as the take's, scaled (Kovar et al.
          // plant heel and toe): the foot pitches about the ankle to reach both (a longer or
          // shorter foot than the take's, scaled, would push its toe into the floor or lift it);
          // a foot too short to reach puts the toe first, the ankle following it.
          double missing = 0.0;
          const double toe_height =
              std::max(0.0, s * (take.positions(k, 3 * take_toe + 2) - out.take_ground) + settled);
          const Quat pitch =
              Quat::Identity().slerp(w, pitch_to(toe_height - (own + settled), &missing));
          toe_first = w * missing;
          leg.foot_fix[k] = pitch;
          foot_turn = (pitch * foot_turn).normalized();
        }
        const Vec3 foot_vector =
            planted_joint == ankle
                ? Vec3(Vec3::Zero())
                : Vec3(foot_turn * (rest_of(rig, planted_joint) - rest_of(rig, ankle)));
        Vec3 ankle_target = target[k] - foot_vector;
        // In contact the ankle stands as high as the take's, scaled; never lower than the
        // take's lowest, scaled, nor under the ground; no toe under the ground.
        bool moved = w > 0.0;
        if (moved)
          ankle_target.z() = w * (own + settled) + (1.0 - w) * ankle_target.z() + toe_first;
        // (never under the ground, where a take's odd frame, as a calibration pose, dips)
        const double lowest =
            std::max(0.0, ankle_floor + std::min(0.0, settled) + std::min(0.0, toe_first));
        if (ankle_target.z() < lowest) {
          ankle_target.z() = lowest;
          moved = true;
        }
        if (toe >= 0) {
          // A toe the take's pose puts under the ground turns up about the ankle onto it (a foot
          // pressed on the floor flattens); the ankle rises only where that cannot reach.
          const double toe_z =
              ankle_target.z() + (foot_turn * (rest_of(rig, toe) - rest_of(rig, ankle))).z();
          if (toe_z < 0.0) {
            const Quat pitch = pitch_to(-ankle_target.z(), nullptr);
            leg.foot_fix[k] = (pitch * leg.foot_fix[k]).normalized();
            foot_turn = (pitch * foot_turn).normalized();
            const double after =
                ankle_target.z() + (foot_turn * (rest_of(rig, toe) - rest_of(rig, ankle))).z();
            if (after < 0.0) ankle_target.z() -= after;
            moved = true;
          }
        }
        target[k] = ankle_target;
        leg.moved[k] = moved;
      }
      legs.push_back(std::move(leg));
    }
    // The hips' drop: the least that brings every target within reach, spread over the frames
    // around it (a running maximum, then a moving average: the pelvis dips smoothly).
    std::vector<double> need(static_cast<std::size_t>(frames), 0.0);
    for (const Leg& leg : legs)
      for (Eigen::Index k = 0; k < frames; ++k) {
        if (!leg.moved[k]) continue;
        const Vec3 v = leg.target[k] - out.positions.block<1, 3>(k, 3 * leg.thigh).transpose();
        // Within reach: a knee bent at least as the leg bends where the legs put it (a leg
        // kept straight by the performer stays straight), never quite straight.
        const double full = leg.upper + leg.lower;
        const double bent = (out.positions.block<1, 3>(k, 3 * leg.ankle) -
                             out.positions.block<1, 3>(k, 3 * leg.thigh))
                                .norm();
        const double reach = std::max(kBentLeg * full, std::min(bent, (1.0 - 1e-4) * full));
        const double across = v.head<2>().squaredNorm();
        if (v.squaredNorm() <= reach * reach) continue;
        const double h =
            across < reach * reach ? -v.z() - std::sqrt(reach * reach - across) : -v.z();
        need[k] = std::max(need[k], std::max(0.0, h));
      }
    const int spread = std::max(1, static_cast<int>(std::lround(0.1 * take.fps)));
    std::vector<double> widest(need.size(), 0.0), reach_drop(need.size(), 0.0);
    for (Eigen::Index k = 0; k < frames; ++k)
      for (Eigen::Index i = std::max<Eigen::Index>(0, k - spread);
           i <= std::min<Eigen::Index>(frames - 1, k + spread); ++i)
        widest[k] = std::max(widest[k], need[i]);
    for (Eigen::Index k = 0; k < frames; ++k) {
      double sum = 0.0;
      int count = 0;
      for (Eigen::Index i = std::max<Eigen::Index>(0, k - spread);
           i <= std::min<Eigen::Index>(frames - 1, k + spread); ++i) {
        sum += widest[i];
        ++count;
      }
      reach_drop[k] = sum / count;
    }
    for (Leg& leg : legs)
      for (Eigen::Index k = 0; k < frames; ++k)
        if (reach_drop[k] > 0.0) leg.moved[k] = true;  // the hips moved: the legs follow
    for (Eigen::Index k = 0; k < frames; ++k) {
      if (reach_drop[k] <= 0.0) continue;
      drop[k] += reach_drop[k];
      for (int j = 0; j < b; ++j)
        if (below_hips[j]) out.positions(k, 3 * j + 2) -= reach_drop[k];
    }
    for (const Leg& leg : legs) {
      for (Eigen::Index k = 0; k < frames; ++k) {
        if (!leg.moved[k]) continue;
        const Vec3 hip = out.positions.block<1, 3>(k, 3 * leg.thigh).transpose();
        const Vec3 knee = out.positions.block<1, 3>(k, 3 * leg.shin).transpose();
        const Vec3 foot = out.positions.block<1, 3>(k, 3 * leg.ankle).transpose();
        const Quat pelvis = quat_at(out.rotations, k, rig_hips);
        const Vec3 ahead = rig_facing.norm() > 0 ? rig_facing : Vec3(Vec3::UnitY());
        // Without a contact or a lift, the foot goes where the hips take it.
        const Vec3 goal = leg.target[k];
        Quat thigh_turn, shin_turn;
        if (!leg_ik(hip, knee, foot, goal, leg.upper, leg.lower, pelvis * ahead, &thigh_turn,
                    &shin_turn))
          ++out.unreachable;
        for (int j : leg.upper_chain) {
          const Quat q = (thigh_turn * quat_at(out.rotations, k, j)).normalized();
          out.rotations.block<1, 4>(k, 4 * j) << q.w(), q.x(), q.y(), q.z();
        }
        for (int j : leg.lower_chain) {
          const Quat q = (shin_turn * thigh_turn * quat_at(out.rotations, k, j)).normalized();
          out.rotations.block<1, 4>(k, 4 * j) << q.w(), q.x(), q.y(), q.z();
        }
        const Quat pitched = (leg.foot_fix[k] * quat_at(out.rotations, k, leg.ankle)).normalized();
        out.rotations.block<1, 4>(k, 4 * leg.ankle) << pitched.w(), pitched.x(), pitched.y(),
            pitched.z();
      }
    }
    // The legs' new rotations placed (joints that follow their parent follow the new ones).
    for (Eigen::Index k = 0; k < frames; ++k) {
      for (int j : order) {
        d[j] = rules[j].rule == Rule::Parent && !in_chain[j] && rig.parents[j] >= 0
                   ? d[rig.parents[j]]
                   : quat_at(out.rotations, k, j);
        out.rotations.block<1, 4>(k, 4 * j) << d[j].w(), d[j].x(), d[j].y(), d[j].z();
      }
      forward_kinematics(k);
      for (int j = 0; j < b; ++j) out.positions.block<1, 3>(k, 3 * j) = p[j].transpose();
    }
  }
  return out;
}

}  // namespace motion_align
