// Euler angles: of BVH rotation channels, and back from rotations.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "motion_align/bvh.hpp"

namespace motion_align::internal {

/// Rotation of Euler angles (degrees) composed in the given order of rotation channels
/// (intrinsic: R = R_axis0(a0) R_axis1(a1) R_axis2(a2)).
Eigen::Matrix3d euler_to_matrix(const std::vector<Channel>& rotation_order,
                                const std::vector<double>& degrees);

/// Euler angles (radians) of `rotation` in intrinsic axis order `axes` (R = R_axes[0](e0)
/// R_axes[1](e1) R_axes[2](e2)), the solution nearest to `near` (radians): of the two
/// solutions, each angle wrapped by whole turns towards `near`, the closer (curves over frames
/// stay continuous).
Eigen::Vector3d euler_near(const Eigen::Matrix3d& rotation, const int axes[3],
                           const Eigen::Vector3d& near);

}  // namespace motion_align::internal
