// One row of the DP: the kernel's inner loop over every slope into the row, built for several
// instruction sets and picked at run time (the wheel runs on any x86-64).
#pragma once

#include <cstdint>

namespace motion_align::internal {

/// One slope's step into row i from row k = i - a, over target columns [j_begin, j_end]:
/// for each column j, score(j) = prev[j - b] - fixed + sum_t weights[t] * rows[t][j + offsets[t]]
/// (less tau * (rows_norm + p2[j] - p2[j - b]) where `p2` is not null). Every pointer is indexed
/// by target column.
struct SlopeSweep {
  const double* prev;         ///< row k's best scores
  int b;                      ///< the slope's target frames
  const double* const* rows;  ///< per stencil term: its score row, shifted by offsets[t]
  const int* offsets;         ///< per stencil term: its column offset
  const double* weights;      ///< per stencil term: its weight
  int terms;                  ///< stencil terms
  double fixed;               ///< the step's slope penalty (0: none)
  double tau;                 ///< free ends' cost of the matched parts
  double rows_norm;           ///< p1[i] - p1[k]
  const double* p2;           ///< the target's prefix sums (null: no cost)
  int j_begin, j_end;         ///< inclusive
  std::uint8_t tag;           ///< the slope's index: the back-pointer where it wins
};

/// Every slope into row i, in order: for each column of [lo, hi], each slope whose range holds
/// it and whose score beats cur[j] (strictly: the first of equal scores keeps the column) sets
/// cur[j] = score and back[j] = tag. cur and back hold the row's starting values (-inf, or a free
/// start) and are indexed by target column.
struct RowSweep {
  const SlopeSweep* slopes;  ///< in the order ties are decided
  int count;
  int lo, hi;  ///< the row's window, inclusive
  double* cur;
  std::uint8_t* back;
};

/// Runs one row with the widest instruction set this CPU has (AVX-512, AVX2 or x86-64's SSE2;
/// elsewhere the compiler's default), or the one set_dp_instruction_set() chose (dp.hpp). Every
/// variant does the same IEEE operations in the same order (no fused multiply-add): the scores
/// are bit for bit the same on every CPU.
void sweep_row(const RowSweep& row);

/// The instruction set sweep_row runs on (dp_instruction_set()): the other kernels built for
/// several (cross_products) follow it.
enum class InstructionSet { Default, Avx2, Avx512 };
InstructionSet current_instruction_set();

}  // namespace motion_align::internal
