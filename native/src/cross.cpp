// cross_products (internal/cross.hpp): one body over GCC's vector types, compiled for AVX-512,
// AVX2 and the baseline (as dp_sweep.cpp's kernel, and with the same instruction set), built with
// -ffp-contract=off (CMakeLists.txt): every variant adds the same products in the same order.
#include "internal/cross.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include "internal/parallel.hpp"
#include "internal/sweep.hpp"

namespace motion_align::internal {
namespace {

#define MOTION_ALIGN_INLINE inline __attribute__((always_inline))

/// Rows [i0, i0 + rows) of a against columns [c0, c0 + width) of bt (d rows), into out (row
/// stride ldo, column c0 at out[0]): per row block of up to 4 rows of a and column block of
/// 2 W, the sums in registers over k; the last columns W, then 1, at a time.
template <int W>
struct Cross {
  typedef double Lanes __attribute__((vector_size(W * sizeof(double))));

  static MOTION_ALIGN_INLINE Lanes load(const double* p) {
    Lanes v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  static MOTION_ALIGN_INLINE void store(double* p, Lanes v) { std::memcpy(p, &v, sizeof v); }

  template <int R, int V>
  static MOTION_ALIGN_INLINE void tile(const double* const* a, const double* bt, Eigen::Index ldb,
                                       int d, double* const* out, int j) {
    Lanes acc[R][V];
    for (int r = 0; r < R; ++r) {
      for (int v = 0; v < V; ++v) acc[r][v] = Lanes{};
    }
    for (int k = 0; k < d; ++k) {
      Lanes b[V];
      for (int v = 0; v < V; ++v) b[v] = load(bt + k * ldb + j + v * W);
      for (int r = 0; r < R; ++r) {
        const double x = a[r][k];
        for (int v = 0; v < V; ++v) acc[r][v] += x * b[v];
      }
    }
    for (int r = 0; r < R; ++r) {
      for (int v = 0; v < V; ++v) store(out[r] + j + v * W, acc[r][v]);
    }
  }

  template <int R>
  static MOTION_ALIGN_INLINE void rows(const double* const* a, const double* bt, Eigen::Index ldb,
                                       int d, int c0, int width, double* const* out) {
    double* shifted[R];
    for (int r = 0; r < R; ++r) shifted[r] = out[r] - c0;
    int j = c0;
    const int end = c0 + width;
    for (; j + 2 * W <= end; j += 2 * W) tile<R, 2>(a, bt, ldb, d, shifted, j);
    for (; j + W <= end; j += W) tile<R, 1>(a, bt, ldb, d, shifted, j);
    for (; j < end; ++j) {
      for (int r = 0; r < R; ++r) {
        double acc = 0.0;
        for (int k = 0; k < d; ++k) acc += a[r][k] * bt[k * ldb + j];
        shifted[r][j] = acc;
      }
    }
  }

  /// In panels of kPanel columns (the panel of bt stays in cache across the rows of a).
  static MOTION_ALIGN_INLINE void run(const RowMatrix& a, int i0, int count, const RowMatrix& bt,
                                      int c0, int width, double* out, Eigen::Index ldo) {
    constexpr int kPanel = 128;
    const int d = static_cast<int>(a.cols());
    for (int p0 = c0; p0 < c0 + width; p0 += kPanel) {
      const int pw = std::min(kPanel, c0 + width - p0);
      double* const panel_out = out + (p0 - c0);
      int i = i0;
      for (; i + 4 <= i0 + count; i += 4) {
        const double* rows_a[4] = {a.row(i).data(), a.row(i + 1).data(), a.row(i + 2).data(),
                                   a.row(i + 3).data()};
        double* rows_out[4];
        for (int r = 0; r < 4; ++r) rows_out[r] = panel_out + (i - i0 + r) * ldo;
        rows<4>(rows_a, bt.data(), bt.cols(), d, p0, pw, rows_out);
      }
      for (; i < i0 + count; ++i) {
        const double* rows_a[1] = {a.row(i).data()};
        double* rows_out[1] = {panel_out + (i - i0) * ldo};
        rows<1>(rows_a, bt.data(), bt.cols(), d, p0, pw, rows_out);
      }
    }
  }
};

using Kernel = void (*)(const RowMatrix&, int, int, const RowMatrix&, int, int, double*,
                        Eigen::Index);

void cross_default(const RowMatrix& a, int i0, int count, const RowMatrix& bt, int c0, int width,
                   double* out, Eigen::Index ldo) {
  Cross<2>::run(a, i0, count, bt, c0, width, out, ldo);
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define MOTION_ALIGN_X86_DISPATCH 1
__attribute__((target("avx2"))) void cross_avx2(const RowMatrix& a, int i0, int count,
                                                const RowMatrix& bt, int c0, int width, double* out,
                                                Eigen::Index ldo) {
  Cross<4>::run(a, i0, count, bt, c0, width, out, ldo);
}
__attribute__((target("avx512f"))) void cross_avx512(const RowMatrix& a, int i0, int count,
                                                     const RowMatrix& bt, int c0, int width,
                                                     double* out, Eigen::Index ldo) {
  Cross<8>::run(a, i0, count, bt, c0, width, out, ldo);
}
#endif

/// The variant of the DP kernel's instruction set (dp_instruction_set()).
Kernel kernel() {
#ifdef MOTION_ALIGN_X86_DISPATCH
  switch (current_instruction_set()) {
    case InstructionSet::Avx512:
      return cross_avx512;
    case InstructionSet::Avx2:
      return cross_avx2;
    case InstructionSet::Default:
      break;
  }
#endif
  return cross_default;
}

}  // namespace

RowMatrix cross_products(const RowMatrix& a, const RowMatrix& b, int threads) {
  if (a.cols() != b.cols()) {
    throw std::invalid_argument("cross_products: " + std::to_string(a.cols()) + " and " +
                                std::to_string(b.cols()) + " feature columns");
  }
  const RowMatrix bt = b.transpose();
  RowMatrix out(a.rows(), b.rows());
  if (out.size() == 0) return out;
  if (a.cols() == 0) {
    out.setZero();
    return out;
  }
  const Kernel run = kernel();
  const int n = static_cast<int>(a.rows()), m = static_cast<int>(b.rows());
  const double products = static_cast<double>(n) * m * a.cols();
  const int parts = threads == 1 || products < kSplitProducts ? 1 : std::min(n / 4, 8);
  if (parts <= 1) {
    run(a, 0, n, bt, 0, m, out.data(), out.cols());
    return out;
  }
  const int rows = (n / parts + 3) / 4 * 4;  // whole tiles of 4 rows
  parallel_for((n + rows - 1) / rows, threads, [&](int part) {
    const int i0 = part * rows;
    run(a, i0, std::min(rows, n - i0), bt, 0, m, out.data() + i0 * out.cols(), out.cols());
  });
  return out;
}

void cross_row(const RowMatrix& a, int r, const RowMatrix& bt, int c0, int width, double* out) {
  if (width <= 0) return;
  if (a.cols() == 0) {
    std::memset(out, 0, sizeof(double) * static_cast<std::size_t>(width));
    return;
  }
  kernel()(a, r, 1, bt, c0, width, out, width);
}

}  // namespace motion_align::internal
