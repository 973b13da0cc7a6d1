// Motion: joint positions over time, the input of every alignment procedure.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace motion_align {

/// Row-major K x 3N array of joint positions: row k is frame k, columns 3j, 3j+1, 3j+2 are the
/// x, y, z world coordinates of joint j (Z up, right handed, the unit of the source file).
/// Its memory layout is exactly that of a C-contiguous numpy array of shape (K, N, 3).
using Positions = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A motion: N joints over K frames. Frame k sits at normalised time t = k / (K - 1).
struct Motion {
  Positions positions;                   ///< K x 3N, see Positions.
  std::vector<std::string> joint_names;  ///< N names (may be empty: joints are then unnamed).
  double fps = 30.0;                     ///< frames per second of the recording (> 0).
  /// N parent indices (-1 for a root) describing the skeleton's hierarchy, or empty when it is
  /// unknown. Used by map_joints() (skeleton.hpp) to read skeletons whose names say little.
  std::vector<int> parents;

  int frames() const { return static_cast<int>(positions.rows()); }
  int joints() const { return static_cast<int>(positions.cols() / 3); }
  /// Position of joint j at frame k.
  Eigen::Vector3d position(int k, int j) const {
    return positions.block<1, 3>(k, 3 * j).transpose();
  }
};

/// Throws std::invalid_argument naming the problem, with `what` ("reference", "target", ...) as
/// prefix, unless: at least `min_frames` frames (alignment needs 3), at least one joint, 3N
/// columns, all values finite, fps > 0 and finite, joint_names empty or of size N without
/// duplicates, parents empty or of size N with values in [-1, N) and no cycle.
void validate_motion(const Motion& motion, const std::string& what = "motion", int min_frames = 3);

/// Index of each name in `names` within motion.joint_names; throws std::invalid_argument listing
/// the unknown names.
std::vector<int> joint_indices(const Motion& motion, const std::vector<std::string>& names,
                               const std::string& what = "motion");

/// The motion restricted to the given joint indices (in that order). Parents are carried over:
/// each selected joint's parent becomes its nearest selected ancestor (or -1).
Motion select_joints(const Motion& motion, const std::vector<int>& indices);

}  // namespace motion_align
