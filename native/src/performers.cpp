// Features for two different performers (body frame, heights, mirror images) and the
// canonical correlation of CTW.
#include "motion_align/performers.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>
#include <unordered_set>
#include <utility>
#include <vector>

namespace motion_align {
namespace {

const std::vector<std::pair<FeatureFrame, const char*>>& frames() {
  static const std::vector<std::pair<FeatureFrame, const char*>> table{
      {FeatureFrame::Auto, "auto"},
      {FeatureFrame::World, "world"},
      {FeatureFrame::Floor, "floor"},
      {FeatureFrame::Body, "body"},
      {FeatureFrame::Height, "height"}};
  return table;
}
const std::vector<std::pair<Mirror, const char*>>& mirrors() {
  static const std::vector<std::pair<Mirror, const char*>> table{
      {Mirror::Off, "off"}, {Mirror::On, "on"}, {Mirror::Auto, "auto"}};
  return table;
}

template <typename Table, typename Enum>
const char* name_in(const Table& table, Enum value) {
  for (const auto& [v, name] : table)
    if (v == value) return name;
  return "?";
}

template <typename Table>
auto parse_in(const Table& table, const std::string& name, const char* what) {
  std::string valid;
  for (const auto& [v, n] : table) {
    if (name == n) return v;
    valid += (valid.empty() ? "'" : ", '") + std::string(n) + "'";
  }
  throw std::invalid_argument("unknown " + std::string(what) + " '" + name + "'; valid: " + valid);
}

std::string swap_case_like(const std::string& replacement, const std::string& original) {
  // "left" -> "right" keeping the original's case pattern (all upper, capitalised, lower).
  std::string out = replacement;
  const bool all_upper = std::all_of(original.begin(), original.end(),
                                     [](unsigned char c) { return std::isupper(c) != 0; });
  const bool capital = !original.empty() && std::isupper(static_cast<unsigned char>(original[0]));
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (all_upper || (capital && i == 0))
      out[i] = static_cast<char>(std::toupper(static_cast<unsigned char>(out[i])));
  }
  return out;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// Index of the canonical joint `name` in canonical_joints().
int canonical_index(const char* name) {
  const auto& canon = canonical_joints();
  return static_cast<int>(std::find(canon.begin(), canon.end(), name) - canon.begin());
}

/// Whether the canonical joint `name` is mapped in `map`.
bool mapped(const JointMap& map, const char* name) {
  return map.joint[static_cast<std::size_t>(canonical_index(name))] >= 0;
}

/// The body's hips and left / right pairs, as canonical joints of its map (marker clusters
/// stand for their centres).
struct BodyJoints {
  JointMap map;
  int hips = -1;                           // canonical index
  std::vector<std::pair<int, int>> sides;  // (left, right) canonical indices
  Eigen::Vector3d position(const Motion& m, int canonical, int k) const {
    return mapped_position(m, map, canonical, k);
  }
};

BodyJoints body_joints(const Motion& m, const JointMapOverrides& overrides) {
  BodyJoints b;
  b.map = map_joints(m, overrides);
  if (mapped(b.map, "hips")) b.hips = canonical_index("hips");
  for (const auto& [l, r] :
       {std::pair{"thigh.L", "thigh.R"}, std::pair{"upper_arm.L", "upper_arm.R"},
        std::pair{"shoulder.L", "shoulder.R"}}) {
    if (mapped(b.map, l) && mapped(b.map, r))
      b.sides.emplace_back(canonical_index(l), canonical_index(r));
  }
  if (b.hips < 0 || b.sides.empty())
    throw std::invalid_argument(
        "the body's facing needs the hips and a left and right thigh or shoulder; map_joints "
        "found " +
        std::string(b.hips < 0 ? "no hips" : "no left/right pair") +
        " (give them with reference_map / target_map)");
  return b;
}

/// Unit horizontal left-minus-right vectors (F x 2); throws where they vanish.
Eigen::MatrixX2d lateral(const Motion& m, const BodyJoints& b) {
  Eigen::MatrixX2d out(m.frames(), 2);
  for (int k = 0; k < m.frames(); ++k) {
    Eigen::Vector2d v = Eigen::Vector2d::Zero();
    for (const auto& [l, r] : b.sides) v += (b.position(m, l, k) - b.position(m, r, k)).head<2>();
    const double n = v.norm();
    if (!(n > 1e-12))
      throw std::invalid_argument("the body's left and right joints coincide at frame " +
                                  std::to_string(k) + ": its facing is undefined");
    out.row(k) = (v / n).transpose();
  }
  return out;
}

/// Unwrapped heading per frame from the unit left-minus-right vectors (see body_heading).
Eigen::VectorXd heading_of(const Eigen::MatrixX2d& side) {
  Eigen::VectorXd heading(side.rows());
  // Facing +Y, the left side points to -X: heading = angle of the left vector minus pi.
  for (int k = 0; k < static_cast<int>(side.rows()); ++k) {
    double a = std::atan2(side(k, 1), side(k, 0)) - M_PI;
    if (k > 0) a += 2 * M_PI * std::round((heading[k - 1] - a) / (2 * M_PI));
    heading[k] = a;
  }
  return heading;
}

double mean_height(const Motion& m) {
  double sum = 0.0;
  for (int k = 0; k < m.frames(); ++k) {
    double lo = INFINITY, hi = -INFINITY;
    for (int j = 0; j < m.joints(); ++j) {
      lo = std::min(lo, m.positions(k, 3 * j + 2));
      hi = std::max(hi, m.positions(k, 3 * j + 2));
    }
    sum += hi - lo;
  }
  const double h = sum / m.frames();
  if (!(h > 1e-12))
    throw std::invalid_argument(
        "the body has no height: frames 'body' and "
        "'height' need joints at different heights");
  return h;
}

RowMatrix inverse_sqrt(const RowMatrix& c) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(c);
  const Eigen::VectorXd v = eig.eigenvalues().cwiseMax(1e-12).cwiseSqrt().cwiseInverse();
  return eig.eigenvectors() * v.asDiagonal() * eig.eigenvectors().transpose();
}

RowMatrix regularised(const RowMatrix& c, double regularization) {
  const double mean_eigen = c.trace() / static_cast<double>(c.rows());
  RowMatrix out = c;
  out.diagonal().array() += regularization * mean_eigen + 1e-12;
  return out;
}

// The hips' horizontal position per frame (F x 2).
Eigen::MatrixX2d hips_of(const Motion& motion, const BodyJoints& b) {
  Eigen::MatrixX2d out(motion.frames(), 2);
  for (int k = 0; k < motion.frames(); ++k) out.row(k) = b.position(motion, b.hips, k).head<2>();
  return out;
}

}  // namespace

const char* feature_frame_name(FeatureFrame frame) {
  return name_in(frames(), frame);
}
FeatureFrame parse_feature_frame(const std::string& name) {
  return parse_in(frames(), name, "frame");
}
const char* mirror_name(Mirror mirror) {
  return name_in(mirrors(), mirror);
}
Mirror parse_mirror(const std::string& name) {
  return parse_in(mirrors(), name, "mirror");
}

std::string mirrored_name(const std::string& name) {
  const std::string low = lower(name);
  // Whole words "left" / "right" anywhere ("LeftArm", "leftEye", "mixamorig:RightHand").
  for (const auto& [from, to] : {std::pair{"left", "right"}, std::pair{"right", "left"}}) {
    const auto at = low.find(from);
    if (at != std::string::npos) {
      const std::string original = name.substr(at, std::string(from).size());
      return name.substr(0, at) + swap_case_like(to, original) +
             name.substr(at + std::string(from).size());
    }
  }
  auto other = [](char c) {
    switch (c) {
      case 'l':
        return 'r';
      case 'r':
        return 'l';
      case 'L':
        return 'R';
      case 'R':
        return 'L';
      default:
        return c;
    }
  };
  auto side = [](char c) { return c == 'l' || c == 'r' || c == 'L' || c == 'R'; };
  const std::size_t n = name.size();
  // Suffixes ".L", "_R", "-l" ...
  if (n >= 3 && side(name[n - 1]) &&
      (name[n - 2] == '.' || name[n - 2] == '_' || name[n - 2] == '-'))
    return name.substr(0, n - 1) + other(name[n - 1]);
  // Prefixes "L_", "r.", "R-" ...
  if (n >= 3 && side(name[0]) && (name[1] == '.' || name[1] == '_' || name[1] == '-'))
    return other(name[0]) + name.substr(1);
  // "lShldr", "RHand": a side letter before a capital.
  if (n >= 3 && side(name[0]) && std::isupper(static_cast<unsigned char>(name[1])) &&
      std::islower(static_cast<unsigned char>(name[2])))
    return other(name[0]) + name.substr(1);
  return name;
}

Eigen::VectorXd body_heading(const Motion& motion, const JointMapOverrides& overrides) {
  return heading_of(lateral(motion, body_joints(motion, overrides)));
}
bool has_body(const Motion& motion, const JointMapOverrides& overrides) {
  const JointMap map = map_joints(motion, overrides);
  if (!mapped(map, "hips")) return false;
  for (const auto& [l, r] :
       {std::pair{"thigh.L", "thigh.R"}, std::pair{"upper_arm.L", "upper_arm.R"},
        std::pair{"shoulder.L", "shoulder.R"}}) {
    if (mapped(map, l) && mapped(map, r)) return true;
  }
  return false;
}

Eigen::MatrixX2d body_hips(const Motion& motion, const JointMapOverrides& overrides) {
  return hips_of(motion, body_joints(motion, overrides));
}

BodyTrack body_track(const Motion& motion, const JointMapOverrides& overrides) {
  const BodyJoints b = body_joints(motion, overrides);
  return {heading_of(lateral(motion, b)), hips_of(motion, b)};
}

Motion motion_in_frame(const Motion& motion, FeatureFrame frame, const JointMapOverrides& overrides,
                       const BodyTrack* track) {
  if (frame == FeatureFrame::World || frame == FeatureFrame::Floor) return motion;
  if (frame == FeatureFrame::Auto) {
    throw std::invalid_argument("motion_in_frame: frame 'auto' is resolved by align() per pair");
  }
  const double h = mean_height(motion);
  Motion out = motion;
  if (frame == FeatureFrame::Height) {
    for (int j = 0; j < motion.joints(); ++j) {
      out.positions.col(3 * j).setZero();
      out.positions.col(3 * j + 1).setZero();
    }
    out.positions /= h;
    return out;
  }
  const BodyTrack body = track ? *track : body_track(motion, overrides);
  for (int k = 0; k < motion.frames(); ++k) {
    const double c = std::cos(-body.heading[k]), s = std::sin(-body.heading[k]);
    const Eigen::Vector2d hips = body.hips.row(k).transpose();
    for (int j = 0; j < motion.joints(); ++j) {
      const Eigen::Vector2d p = motion.position(k, j).head<2>() - hips;
      out.positions(k, 3 * j) = (c * p.x() - s * p.y()) / h;
      out.positions(k, 3 * j + 1) = (s * p.x() + c * p.y()) / h;
      out.positions(k, 3 * j + 2) = motion.positions(k, 3 * j + 2) / h;
    }
  }
  return out;
}

Motion mirrored_motion(const Motion& motion, const JointMapOverrides& overrides) {
  if (motion.joint_names.empty())
    throw std::invalid_argument("mirror needs joint names: left and right are told by name");
  const BodyJoints b = body_joints(motion, overrides);
  const Eigen::MatrixX2d side = lateral(motion, b);
  Motion out = motion;
  std::unordered_set<std::string> names(motion.joint_names.begin(), motion.joint_names.end());
  for (auto& name : out.joint_names) {
    const std::string other = mirrored_name(name);
    if (names.count(other)) name = other;
  }
  for (int k = 0; k < motion.frames(); ++k) {
    const Eigen::Vector2d l = side.row(k).transpose();
    const Eigen::Vector2d hips = b.position(motion, b.hips, k).head<2>();
    for (int j = 0; j < motion.joints(); ++j) {
      const Eigen::Vector2d p = motion.position(k, j).head<2>();
      const Eigen::Vector2d q = p - 2.0 * (p - hips).dot(l) * l;
      out.positions(k, 3 * j) = q.x();
      out.positions(k, 3 * j + 1) = q.y();
    }
  }
  return out;
}

CanonicalProjection canonical_correlation(const RowMatrix& reference, const RowMatrix& target,
                                          const Warp& warp, int dimensions, double regularization) {
  const Eigen::Index n = reference.rows(), d1 = reference.cols(), d2 = target.cols();
  if (warp.reference_frames() != n || warp.target_frames() != target.rows())
    throw std::invalid_argument("canonical_correlation: the warp must run from the reference's " +
                                std::to_string(n) + " frames to the target's " +
                                std::to_string(target.rows()));
  if (dimensions < 1 || dimensions > std::min(d1, d2))
    throw std::invalid_argument("canonical_correlation: dimensions must be in [1, " +
                                std::to_string(std::min(d1, d2)) + "], got " +
                                std::to_string(dimensions));
  if (!(regularization >= 0) || !std::isfinite(regularization))
    throw std::invalid_argument("canonical_correlation: regularization must be >= 0");
  // The target at the warp's fractional frames.
  RowMatrix warped(n, d2);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double t = warp.samples()[k];
    const Eigen::Index a = std::min<Eigen::Index>(static_cast<Eigen::Index>(t), target.rows() - 1);
    const Eigen::Index b = std::min<Eigen::Index>(a + 1, target.rows() - 1);
    const double f = t - static_cast<double>(a);
    warped.row(k) = (1.0 - f) * target.row(a) + f * target.row(b);
  }
  CanonicalProjection out;
  out.reference_mean = reference.colwise().mean();
  out.target_mean = warped.colwise().mean();
  const RowMatrix x = reference.rowwise() - out.reference_mean;
  const RowMatrix y = warped.rowwise() - out.target_mean;
  const double scale = 1.0 / static_cast<double>(n);
  const RowMatrix a = inverse_sqrt(regularised(scale * x.transpose() * x, regularization));
  const RowMatrix b = inverse_sqrt(regularised(scale * y.transpose() * y, regularization));
  const RowMatrix cross = a * (scale * x.transpose() * y) * b;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(cross, Eigen::ComputeThinU | Eigen::ComputeThinV);
  out.reference_weights = a * svd.matrixU().leftCols(dimensions);
  out.target_weights = b * svd.matrixV().leftCols(dimensions);
  out.correlations = svd.singularValues().head(dimensions).cwiseMin(1.0);
  return out;
}

}  // namespace motion_align
