// The elastic DP's scores: inner products of two motions' features, q1 q2^T, on every cell of a
// grid or on a band's cells, built for several instruction sets and picked at run time.
#pragma once

#include "motion_align/dp.hpp"

namespace motion_align::internal {

/// a b^T: (rows of a) x (rows of b), each entry sum_k a(i, k) b(j, k) added in order of k from
/// 0 (no fused multiply-add): the same bits on every instruction set and for every part of the
/// matrix computed alone (cross_row). Throws std::invalid_argument unless a and b have as many
/// columns. `threads` other than 1 (0: as many as the CPU has) splits a product of at least
/// kSplitProducts multiplications into row blocks on that many threads (the same bits).
constexpr double kSplitProducts = 4e6;
RowMatrix cross_products(const RowMatrix& a, const RowMatrix& b, int threads = 1);

/// Entries [c0, c0 + width) of row r of a b^T into out[0 .. width), from bt = b^T (columns of b
/// as rows): the same bits as cross_products.
void cross_row(const RowMatrix& a, int r, const RowMatrix& bt, int c0, int width, double* out);

}  // namespace motion_align::internal
