// Keyframed curves (Blender's F-curve evaluation: key threshold, handle correction, the cubic's
// parameter solved for the frame) and forward kinematics of a posed skeleton.
#include "motion_align/animation.hpp"

#include "internal/euler.hpp"
#include "internal/hierarchy.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace motion_align {
namespace {

/// A frame this close to a key takes the key's value (Blender's binary-search threshold).
constexpr double kKeyThreshold = 1e-4;
/// Bisection steps on the Bezier parameter: 2^-60 of [0, 1], far below float precision.
constexpr int kBisectionSteps = 60;

void check_finite(const RowMatrix& m, const char* what) {
  if (!m.allFinite()) throw std::invalid_argument(std::string(what) + " must be finite");
}

void validate_curves(const KeyframedCurves& c) {
  const Eigen::Index n = c.co.rows();
  if (c.co.cols() != 2 || c.handle_left.cols() != 2 || c.handle_right.cols() != 2)
    throw std::invalid_argument("keyframed curves: co and handles must be n x 2");
  if (c.handle_left.rows() != n || c.handle_right.rows() != n ||
      static_cast<Eigen::Index>(c.interpolation.size()) != n)
    throw std::invalid_argument("keyframed curves: co (" + std::to_string(n) +
                                " keys), handles and interpolation must have one row per key");
  if (c.offsets.empty() || c.offsets.front() != 0 || c.offsets.back() != n)
    throw std::invalid_argument("keyframed curves: offsets must run from 0 to the key count " +
                                std::to_string(n));
  if (c.extrapolation.size() + 1 != c.offsets.size())
    throw std::invalid_argument("keyframed curves: one extrapolation per curve is needed");
  check_finite(c.co, "keyframed curves: key frames and values");
  check_finite(c.handle_left, "keyframed curves: left handles");
  check_finite(c.handle_right, "keyframed curves: right handles");
  for (int curve = 0; curve < c.curves(); ++curve) {
    const int a = c.offsets[curve], b = c.offsets[curve + 1];
    if (b < a) throw std::invalid_argument("keyframed curves: offsets must not decrease");
    for (int k = a + 1; k < b; ++k)
      if (c.co(k, 0) < c.co(k - 1, 0))
        throw std::invalid_argument("keyframed curves: curve " + std::to_string(curve) +
                                    " has key frames out of order at key " + std::to_string(k - a));
  }
}

double cubic(double p0, double p1, double p2, double p3, double t) {
  const double s = 1.0 - t;
  return s * s * s * p0 + 3.0 * s * s * t * p1 + 3.0 * s * t * t * p2 + t * t * t * p3;
}

/// The Bezier segment from key a to key b at `frame` (a.x < frame < b.x).
double bezier_segment(const KeyframedCurves& c, int a, int b, double frame) {
  const Eigen::Vector2d v1 = c.co.row(a).transpose(), v4 = c.co.row(b).transpose();
  Eigen::Vector2d v2 = c.handle_right.row(a).transpose(), v3 = c.handle_left.row(b).transpose();
  const double flat = 1.1920929e-7;  // float epsilon: a flat segment is its value
  if (std::abs(v1.y() - v4.y()) < flat && std::abs(v2.y() - v3.y()) < flat &&
      std::abs(v3.y() - v4.y()) < flat)
    return v1.y();
  // Handles no longer (in frames) than the segment, so that the segment is a function of time.
  const double span = v4.x() - v1.x();
  const Eigen::Vector2d h1 = v1 - v2, h2 = v4 - v3;
  if (std::abs(h1.x()) > span) v2 = v1 - (span / std::abs(h1.x())) * h1;
  if (std::abs(h2.x()) > span) v3 = v4 - (span / std::abs(h2.x())) * h2;
  // x(t) is non-decreasing on [0, 1] now: bisect for x(t) = frame.
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < kBisectionSteps; ++i) {
    const double mid = 0.5 * (lo + hi);
    (cubic(v1.x(), v2.x(), v3.x(), v4.x(), mid) < frame ? lo : hi) = mid;
  }
  return cubic(v1.y(), v2.y(), v3.y(), v4.y(), 0.5 * (lo + hi));
}

/// Beyond the end key `e` (first or last), `toward` its neighbour's side (+1 or -1).
double extrapolate(const KeyframedCurves& c, int curve, int e, int toward, double frame) {
  const double x = c.co(e, 0), y = c.co(e, 1);
  if (c.extrapolation[curve] == Extrapolation::Constant ||
      c.interpolation[e] == Interpolation::Constant)
    return y;
  double slope_run = 0.0, slope_rise = 0.0;
  if (c.interpolation[e] == Interpolation::Linear) {
    const int n = c.offsets[curve + 1] - c.offsets[curve];
    if (n == 1) return y;
    slope_run = c.co(e + toward, 0) - x;
    slope_rise = c.co(e + toward, 1) - y;
  } else {  // the outer handle's slope
    const auto& handle = toward > 0 ? c.handle_left : c.handle_right;
    slope_run = x - handle(e, 0);
    slope_rise = y - handle(e, 1);
  }
  if (slope_run == 0.0) return y;
  return y - (slope_rise / slope_run) * (x - frame);
}

/// The curve at `frame`. `hint` is the key the previous frame fell after (the search starts
/// there: frames in increasing order cost no search), updated.
double evaluate_one(const KeyframedCurves& c, int curve, double frame, int& hint) {
  const int first = c.offsets[curve], end = c.offsets[curve + 1];
  if (first == end) return 0.0;
  const int last = end - 1;
  if (frame <= c.co(first, 0)) return extrapolate(c, curve, first, +1, frame);
  if (frame >= c.co(last, 0)) return extrapolate(c, curve, last, -1, frame);
  // The keys around the frame: lo with co(lo) <= frame < co(hi), hi = lo + 1 after the search.
  int lo = first, hi = last;
  if (hint >= first && hint < last && c.co(hint, 0) <= frame) {
    lo = hint;
    if (c.co(hint + 1, 0) > frame) hi = hint + 1;
  }
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    (c.co(mid, 0) <= frame ? lo : hi) = mid;
  }
  hint = lo;
  for (int k : {lo, hi})
    if (std::abs(c.co(k, 0) - frame) < kKeyThreshold) return c.co(k, 1);
  const double duration = c.co(hi, 0) - c.co(lo, 0);
  switch (c.interpolation[lo]) {
    case Interpolation::Constant:
      return c.co(lo, 1);
    case Interpolation::Linear:
      if (duration == 0.0) return c.co(lo, 1);
      return c.co(lo, 1) + (c.co(hi, 1) - c.co(lo, 1)) * (frame - c.co(lo, 0)) / duration;
    case Interpolation::Bezier:
      if (duration == 0.0) return c.co(lo, 1);
      return bezier_segment(c, lo, hi, frame);
  }
  return c.co(lo, 1);
}

Eigen::Matrix3d axis_rotation(int axis, double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

/// Euler angles (x, y, z) applied in the order of the axes `a`, `b`, `c`: R = Rc Rb Ra.
Eigen::Matrix3d euler(const Eigen::Vector4d& v, int a, int b, int c) {
  return axis_rotation(c, v[c]) * axis_rotation(b, v[b]) * axis_rotation(a, v[a]);
}

/// Bones ordered parents first; throws for out-of-range parents and cycles.
std::vector<int> parents_first(const std::vector<int>& parents) {
  return internal::parents_first(parents, "pose_positions", "bone");
}

// The skeleton's bone count, after checking its arrays agree and are finite.
int checked_bones(const RestSkeleton& skeleton, const std::string& what) {
  const int bones = static_cast<int>(skeleton.rest.size());
  if (bones == 0) throw std::invalid_argument(what + ": the skeleton has no bones");
  if (static_cast<int>(skeleton.lengths.size()) != bones ||
      static_cast<int>(skeleton.parents.size()) != bones ||
      static_cast<int>(skeleton.rotation_modes.size()) != bones)
    throw std::invalid_argument(what + ": rest matrices (" + std::to_string(bones) +
                                "), lengths, parents and rotation modes must have one entry per "
                                "bone");
  if (!skeleton.object.allFinite())
    throw std::invalid_argument(what + ": the object matrix must be finite");
  for (int b = 0; b < bones; ++b) {
    if (!skeleton.rest[b].allFinite())
      throw std::invalid_argument(what + ": rest matrix of bone " + std::to_string(b) +
                                  " must be finite");
    if (!(skeleton.lengths[b] >= 0.0) || !std::isfinite(skeleton.lengths[b]))
      throw std::invalid_argument(what + ": bone " + std::to_string(b) +
                                  " has a negative or non-finite length");
  }
  return bones;
}

// Each bone's rest offset from its parent (its rest matrix for a root).
std::vector<Eigen::Matrix4d> rest_offsets(const RestSkeleton& skeleton) {
  const std::size_t bones = skeleton.rest.size();
  std::vector<Eigen::Matrix4d> offset(bones);
  for (std::size_t b = 0; b < bones; ++b) {
    const int p = skeleton.parents[b];
    offset[b] = p < 0 ? skeleton.rest[b] : skeleton.rest[p].inverse() * skeleton.rest[b];
  }
  return offset;
}

// The axes of an Euler mode in euler_near's intrinsic order: Blender's "abc" is R = R_c R_b R_a.
bool euler_axes(RotationMode mode, int axes[3]) {
  int a = 0, b = 0, c = 0;
  switch (mode) {
    case RotationMode::EulerXYZ:
      a = 0, b = 1, c = 2;
      break;
    case RotationMode::EulerXZY:
      a = 0, b = 2, c = 1;
      break;
    case RotationMode::EulerYXZ:
      a = 1, b = 0, c = 2;
      break;
    case RotationMode::EulerYZX:
      a = 1, b = 2, c = 0;
      break;
    case RotationMode::EulerZXY:
      a = 2, b = 0, c = 1;
      break;
    case RotationMode::EulerZYX:
      a = 2, b = 1, c = 0;
      break;
    default:
      return false;
  }
  axes[0] = c, axes[1] = b, axes[2] = a;
  return true;
}

// A rotation as the 4 channel values of `mode`, continuous with `previous` (the last frame's).
Eigen::Vector4d channel_values(RotationMode mode, const Eigen::Matrix3d& r,
                               const Eigen::Vector4d& previous) {
  int axes[3];
  if (euler_axes(mode, axes)) {
    // Channel values are indexed by axis (x, y, z); euler_near's angles by its axis order.
    const Eigen::Vector3d near(previous[axes[0]], previous[axes[1]], previous[axes[2]]);
    const Eigen::Vector3d e = internal::euler_near(r, axes, near);
    Eigen::Vector4d v = Eigen::Vector4d::Zero();
    for (int i = 0; i < 3; ++i) v[axes[i]] = e[i];
    return v;
  }
  Eigen::Quaterniond q(r);
  q.normalize();
  if (mode == RotationMode::AxisAngle) {
    const Eigen::AngleAxisd aa(q);
    return Eigen::Vector4d(aa.angle(), aa.axis().x(), aa.axis().y(), aa.axis().z());
  }
  Eigen::Vector4d v(q.w(), q.x(), q.y(), q.z());
  if (v.dot(previous) < 0) v = -v;
  return v;
}

// The rotation about the origin carrying each `from` vector onto its `to` vector (least
// squares: Kabsch); the smallest one pointing them along their line when they span only one.
Eigen::Matrix3d carried_rotation(const std::vector<Eigen::Vector3d>& from,
                                 const std::vector<Eigen::Vector3d>& to) {
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  std::size_t longest = 0;
  for (std::size_t i = 0; i < from.size(); ++i) {
    h += from[i] * to[i].transpose();
    if (from[i].squaredNorm() > from[longest].squaredNorm()) longest = i;
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d sv = svd.singularValues();
  if (!(sv[0] > 0)) return Eigen::Matrix3d::Identity();
  if (sv[1] <= 1e-9 * sv[0]) {  // one direction: swing only
    return Eigen::Quaterniond::FromTwoVectors(from[longest], to[longest]).toRotationMatrix();
  }
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixV() * d * svd.matrixU().transpose();
}

}  // namespace

RowMatrix evaluate_curves(const KeyframedCurves& curves, const Eigen::VectorXd& frames) {
  validate_curves(curves);
  if (!frames.allFinite()) throw std::invalid_argument("evaluate_curves: frames must be finite");
  Eigen::MatrixXd by_curve(frames.size(), curves.curves());  // column-major: one curve a column
  for (int c = 0; c < curves.curves(); ++c) {
    int hint = curves.offsets[c];
    for (Eigen::Index f = 0; f < frames.size(); ++f)
      by_curve(f, c) = evaluate_one(curves, c, frames[f], hint);
  }
  return by_curve;
}

RotationMode parse_rotation_mode(const std::string& name) {
  static const std::pair<const char*, RotationMode> kModes[] = {
      {"QUATERNION", RotationMode::Quaternion}, {"AXIS_ANGLE", RotationMode::AxisAngle},
      {"XYZ", RotationMode::EulerXYZ},          {"XZY", RotationMode::EulerXZY},
      {"YXZ", RotationMode::EulerYXZ},          {"YZX", RotationMode::EulerYZX},
      {"ZXY", RotationMode::EulerZXY},          {"ZYX", RotationMode::EulerZYX}};
  for (const auto& [mode_name, mode] : kModes)
    if (name == mode_name) return mode;
  throw std::invalid_argument("unknown rotation mode '" + name +
                              "'; valid: QUATERNION, AXIS_ANGLE, XYZ, XZY, YXZ, YZX, ZXY, ZYX");
}

Eigen::Matrix3d rotation_matrix(RotationMode mode, const Eigen::Vector4d& v) {
  switch (mode) {
    case RotationMode::Quaternion: {
      const Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
      if (q.norm() == 0.0) return Eigen::Matrix3d::Identity();
      return q.normalized().toRotationMatrix();
    }
    case RotationMode::AxisAngle: {
      const Eigen::Vector3d axis = v.tail<3>();
      if (axis.norm() == 0.0) return Eigen::Matrix3d::Identity();
      return Eigen::AngleAxisd(v[0], axis.normalized()).toRotationMatrix();
    }
    case RotationMode::EulerXYZ:
      return euler(v, 0, 1, 2);
    case RotationMode::EulerXZY:
      return euler(v, 0, 2, 1);
    case RotationMode::EulerYXZ:
      return euler(v, 1, 0, 2);
    case RotationMode::EulerYZX:
      return euler(v, 1, 2, 0);
    case RotationMode::EulerZXY:
      return euler(v, 2, 0, 1);
    case RotationMode::EulerZYX:
      return euler(v, 2, 1, 0);
  }
  return Eigen::Matrix3d::Identity();
}

Positions pose_positions(const RestSkeleton& skeleton, const PoseChannels& channels,
                         const std::vector<int>& tail_bones) {
  const int bones = checked_bones(skeleton, "pose_positions");
  const Eigen::Index frames = channels.location.rows();
  if (channels.location.cols() != 3 * bones || channels.rotation.cols() != 4 * bones ||
      channels.scale.cols() != 3 * bones || channels.rotation.rows() != frames ||
      channels.scale.rows() != frames)
    throw std::invalid_argument(
        "pose_positions: channels must be F x 3B (location), F x 4B "
        "(rotation) and F x 3B (scale) for B = " +
        std::to_string(bones) + " bones");
  check_finite(channels.location, "pose_positions: locations");
  check_finite(channels.rotation, "pose_positions: rotations");
  check_finite(channels.scale, "pose_positions: scales");
  for (int t : tail_bones)
    if (t < 0 || t >= bones)
      throw std::invalid_argument("pose_positions: tail bone " + std::to_string(t) +
                                  " is outside [0, " + std::to_string(bones) + ")");
  const std::vector<int> order = parents_first(skeleton.parents);
  const std::vector<Eigen::Matrix4d> offset = rest_offsets(skeleton);
  const int tails = static_cast<int>(tail_bones.size());
  Positions out(frames, 3 * (bones + tails));
  std::vector<Eigen::Matrix4d> pose(bones);
  for (Eigen::Index f = 0; f < frames; ++f) {
    for (int b : order) {
      Eigen::Matrix4d basis = Eigen::Matrix4d::Identity();
      const Eigen::Vector4d rot = channels.rotation.block<1, 4>(f, 4 * b).transpose();
      const Eigen::Vector3d scale = channels.scale.block<1, 3>(f, 3 * b).transpose();
      basis.topLeftCorner<3, 3>() =
          rotation_matrix(skeleton.rotation_modes[b], rot) * scale.asDiagonal();
      basis.topRightCorner<3, 1>() = channels.location.block<1, 3>(f, 3 * b).transpose();
      const int p = skeleton.parents[b];
      pose[b] = (p < 0 ? offset[b] : pose[p] * offset[b]) * basis;
    }
    for (int b = 0; b < bones; ++b) {
      const Eigen::Vector4d head = skeleton.object * pose[b].col(3);
      out.block<1, 3>(f, 3 * b) = head.head<3>().transpose();
    }
    for (int i = 0; i < tails; ++i) {
      const int b = tail_bones[i];
      const Eigen::Vector4d tail =
          skeleton.object * pose[b] * Eigen::Vector4d(0.0, skeleton.lengths[b], 0.0, 1.0);
      out.block<1, 3>(f, 3 * (bones + i)) = tail.head<3>().transpose();
    }
  }
  return out;
}

PoseChannels pose_from_positions(const RestSkeleton& skeleton, const std::vector<PoseGuide>& guides,
                                 const std::vector<int>& head_tracks, const Positions& targets) {
  const std::string what = "pose_from_positions";
  const int bones = checked_bones(skeleton, what);
  if (targets.cols() % 3 != 0 || targets.rows() < 1)
    throw std::invalid_argument(what + ": targets must be F x 3T with F >= 1");
  check_finite(targets, "pose_from_positions: targets");
  const int tracks = static_cast<int>(targets.cols() / 3);
  if (static_cast<int>(head_tracks.size()) != bones)
    throw std::invalid_argument(what + ": head_tracks needs one entry per bone (-1: none)");
  for (int b = 0; b < bones; ++b)
    if (head_tracks[b] < -1 || head_tracks[b] >= tracks)
      throw std::invalid_argument(what + ": head track of bone " + std::to_string(b) +
                                  " is outside [-1, " + std::to_string(tracks) + ")");
  std::vector<std::vector<const PoseGuide*>> by_bone(bones);
  for (const PoseGuide& g : guides) {
    if (g.bone < 0 || g.bone >= bones || g.track < 0 || g.track >= tracks || !g.rest.allFinite())
      throw std::invalid_argument(what + ": a guide's bone (" + std::to_string(g.bone) +
                                  ") or track (" + std::to_string(g.track) +
                                  ") is out of range, or its rest point is not finite");
    by_bone[g.bone].push_back(&g);
  }
  const std::vector<int> order = parents_first(skeleton.parents);
  const std::vector<Eigen::Matrix4d> offset = rest_offsets(skeleton);
  const Eigen::Matrix4d to_armature = skeleton.object.inverse();
  const Eigen::Index frames = targets.rows();
  PoseChannels out;
  out.location = RowMatrix::Zero(frames, 3 * bones);
  out.rotation = RowMatrix::Zero(frames, 4 * bones);
  out.scale = RowMatrix::Ones(frames, 3 * bones);
  std::vector<Eigen::Matrix4d> pose(bones);
  std::vector<Eigen::Vector4d> previous(bones, Eigen::Vector4d(1, 0, 0, 0));
  for (int b = 0; b < bones; ++b)
    if (skeleton.rotation_modes[b] != RotationMode::Quaternion) previous[b].setZero();
  const auto target = [&](Eigen::Index f, int track) -> Eigen::Vector4d {
    const Eigen::Vector3d world = targets.block<1, 3>(f, 3 * track).transpose();
    return to_armature * world.homogeneous();
  };
  for (Eigen::Index f = 0; f < frames; ++f) {
    for (int b : order) {
      const int p = skeleton.parents[b];
      const Eigen::Matrix4d unposed = p < 0 ? offset[b] : Eigen::Matrix4d(pose[p] * offset[b]);
      const Eigen::Matrix4d inverse = unposed.inverse();
      Eigen::Vector3d t = Eigen::Vector3d::Zero();
      if (head_tracks[b] >= 0) t = (inverse * target(f, head_tracks[b])).head<3>();
      const Eigen::Matrix4d rest_inverse = skeleton.rest[b].inverse();
      std::vector<Eigen::Vector3d> from, to;
      for (const PoseGuide* g : by_bone[b]) {
        from.push_back((rest_inverse * g->rest.homogeneous()).head<3>());
        to.push_back((inverse * target(f, g->track)).head<3>() - t);
      }
      const Eigen::Matrix3d r =
          from.empty() ? Eigen::Matrix3d::Identity() : carried_rotation(from, to);
      Eigen::Matrix4d basis = Eigen::Matrix4d::Identity();
      basis.topLeftCorner<3, 3>() = r;
      basis.topRightCorner<3, 1>() = t;
      pose[b] = unposed * basis;
      out.location.block<1, 3>(f, 3 * b) = t.transpose();
      previous[b] = channel_values(skeleton.rotation_modes[b], r, previous[b]);
      out.rotation.block<1, 4>(f, 4 * b) = previous[b].transpose();
    }
  }
  return out;
}

PoseChannels pose_from_rotations(const RestSkeleton& skeleton, const RowMatrix& rotations,
                                 const std::vector<int>& head_tracks, const Positions& targets) {
  const std::string what = "pose_from_rotations";
  const int bones = checked_bones(skeleton, what);
  const Eigen::Index frames = rotations.rows();
  if (rotations.cols() != 4 * bones || frames < 1)
    throw std::invalid_argument(what + ": rotations must be F x 4B with F >= 1 for B = " +
                                std::to_string(bones) + " bones");
  check_finite(rotations, "pose_from_rotations: rotations");
  if (targets.cols() % 3 != 0 || (targets.cols() && targets.rows() != frames))
    throw std::invalid_argument(what + ": targets must be F x 3T, F as the rotations'");
  check_finite(targets, "pose_from_rotations: targets");
  const int tracks = static_cast<int>(targets.cols() / 3);
  if (static_cast<int>(head_tracks.size()) != bones)
    throw std::invalid_argument(what + ": head_tracks needs one entry per bone (-1: none)");
  for (int b = 0; b < bones; ++b)
    if (head_tracks[b] < -1 || head_tracks[b] >= tracks)
      throw std::invalid_argument(what + ": head track of bone " + std::to_string(b) +
                                  " is outside [-1, " + std::to_string(tracks) + ")");
  const std::vector<int> order = parents_first(skeleton.parents);
  const std::vector<Eigen::Matrix4d> offset = rest_offsets(skeleton);
  PoseChannels out;
  out.location = RowMatrix::Zero(frames, 3 * bones);
  out.rotation = RowMatrix::Zero(frames, 4 * bones);
  out.scale = RowMatrix::Ones(frames, 3 * bones);
  std::vector<Eigen::Matrix4d> pose(bones);
  std::vector<Eigen::Vector4d> previous(bones, Eigen::Vector4d(1, 0, 0, 0));
  for (int b = 0; b < bones; ++b)
    if (skeleton.rotation_modes[b] != RotationMode::Quaternion) previous[b].setZero();
  for (Eigen::Index f = 0; f < frames; ++f) {
    for (int b : order) {
      const int p = skeleton.parents[b];
      const Eigen::Matrix4d unposed = p < 0 ? offset[b] : Eigen::Matrix4d(pose[p] * offset[b]);
      Eigen::Quaterniond q(rotations(f, 4 * b), rotations(f, 4 * b + 1), rotations(f, 4 * b + 2),
                           rotations(f, 4 * b + 3));
      if (q.norm() == 0.0)
        throw std::invalid_argument(what + ": a rotation of bone " + std::to_string(b) +
                                    " is zero");
      q.normalize();
      const Eigen::Matrix3d wanted = q.toRotationMatrix() * skeleton.rest[b].topLeftCorner<3, 3>();
      const Eigen::Matrix3d r = unposed.topLeftCorner<3, 3>().transpose() * wanted;
      Eigen::Vector3d t = Eigen::Vector3d::Zero();
      if (head_tracks[b] >= 0) {
        const Eigen::Vector3d target = targets.block<1, 3>(f, 3 * head_tracks[b]).transpose();
        t = (unposed.inverse() * target.homogeneous()).head<3>();
      }
      Eigen::Matrix4d basis = Eigen::Matrix4d::Identity();
      basis.topLeftCorner<3, 3>() = r;
      basis.topRightCorner<3, 1>() = t;
      pose[b] = unposed * basis;
      out.location.block<1, 3>(f, 3 * b) = t.transpose();
      previous[b] = channel_values(skeleton.rotation_modes[b], r, previous[b]);
      out.rotation.block<1, 4>(f, 4 * b) = previous[b].transpose();
    }
  }
  return out;
}

}  // namespace motion_align
