// The matrix type of features and scores.
#pragma once

#include <Eigen/Core>

namespace motion_align {

/// Row-major matrix, one row per frame or per frame interval ("cell").
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

}  // namespace motion_align
