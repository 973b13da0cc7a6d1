// Euler angles of BVH rotation channels.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "motion_align/bvh.hpp"

namespace motion_align::internal {

/// Rotation of Euler angles (degrees) composed in the given order of rotation channels
/// (intrinsic: R = R_axis0(a0) R_axis1(a1) R_axis2(a2)).
Eigen::Matrix3d euler_to_matrix(const std::vector<Channel>& rotation_order,
                                const std::vector<double>& degrees);

}  // namespace motion_align::internal
