// Matrix types shared by the features and the dynamic program.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace motion_align {

/// Row-major matrix, one row per frame or per frame interval ("cell").
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A (rows x cols) matrix stored only over a band of columns per row (linear memory for the
/// windows of banded and coarse-to-fine DP). Row r holds columns col_begin[r] .. col_end[r]
/// (inclusive) at data[offset[r] ...]. Made by banded_layout (dp.hpp); filled by the caller.
struct BandedMatrix {
  int rows = 0;
  int cols = 0;
  std::vector<int> col_begin;
  std::vector<int> col_end;
  std::vector<std::int64_t> offset;  ///< rows + 1 entries
  std::vector<double> data;          ///< size() values
  std::size_t size() const { return offset.empty() ? 0 : static_cast<std::size_t>(offset.back()); }
};

}  // namespace motion_align
