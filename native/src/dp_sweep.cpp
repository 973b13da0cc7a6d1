// The kernel's inner loop (internal/sweep.hpp): one body, compiled for AVX-512, AVX2 and the
// baseline, the widest this CPU runs picked once. Built with -ffp-contract=off (CMakeLists.txt):
// no variant fuses a multiply and an add, so all give the same bits.
#include <algorithm>
#include <atomic>
#include <cstring>
#include <stdexcept>
#include <string>

#include "internal/sweep.hpp"
#include "motion_align/dp.hpp"

// Lanes pass by value only between always-inline functions of this file, inside one target
// variant each: no call crosses the ABI the warning is about.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace motion_align::internal {
namespace {

#define MOTION_ALIGN_INLINE inline __attribute__((always_inline))

/// W doubles in one register of the instruction set a variant is built for (2: SSE2, 4: AVX2,
/// 8: AVX-512): wider than the register, GCC's vectors spill to the stack. Lanes: W doubles;
/// Mask: a comparison of two Lanes, all ones where true; Tags: W back-pointers.
template <int W>
struct Vectors;
#define MOTION_ALIGN_VECTORS(W)                                                       \
  template <>                                                                         \
  struct Vectors<W> {                                                                 \
    typedef double Lanes __attribute__((vector_size(W * sizeof(double))));            \
    typedef std::int64_t Mask __attribute__((vector_size(W * sizeof(std::int64_t)))); \
    typedef std::uint8_t Tags __attribute__((vector_size(W)));                        \
  };
MOTION_ALIGN_VECTORS(2)
MOTION_ALIGN_VECTORS(4)
MOTION_ALIGN_VECTORS(8)
#undef MOTION_ALIGN_VECTORS

template <int W>
struct Simd {
  using Lanes = typename Vectors<W>::Lanes;
  using Mask = typename Vectors<W>::Mask;
  using Tags = typename Vectors<W>::Tags;

  static MOTION_ALIGN_INLINE Lanes load(const double* p) {
    Lanes v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }

  /// One slope on columns [from, to] one by one, in memory: the edges of its range.
  static MOTION_ALIGN_INLINE void columns(const SlopeSweep& s, int from, int to, double* cur,
                                          std::uint8_t* back) {
    for (int j = from; j <= to; ++j) {
      double acc = s.prev[j - s.b] - s.fixed;
      for (int t = 0; t < s.terms; ++t) acc += s.weights[t] * s.rows[t][j + s.offsets[t]];
      if (s.p2) acc -= s.tau * (s.rows_norm + s.p2[j] - s.p2[j - s.b]);
      if (acc > cur[j]) {
        cur[j] = acc;
        back[j] = s.tag;
      }
    }
  }

  /// One slope on the W columns from j0 (inside its range), stored only where `keep` is set:
  /// each column's sum in the block's order, the best and back-pointer updated where it wins.
  static MOTION_ALIGN_INLINE void vector(const SlopeSweep& s, int j0, Mask keep, double* cur,
                                         std::uint8_t* back) {
    Lanes sum = load(s.prev - s.b + j0) - s.fixed;
    for (int t = 0; t < s.terms; ++t) sum += s.weights[t] * load(s.rows[t] + (j0 + s.offsets[t]));
    if (s.p2) sum -= s.tau * ((s.rows_norm + load(s.p2 + j0)) - load(s.p2 + j0 - s.b));
    const Lanes best = load(cur + j0);
    const Mask wins = (sum > best) & keep;
    const Lanes kept = wins ? sum : best;
    std::memcpy(cur + j0, &kept, sizeof kept);
    Tags t;
    std::memcpy(&t, back + j0, sizeof t);
    const Mask slope = Mask{} + static_cast<std::int64_t>(s.tag);
    const Mask tags = wins ? slope : __builtin_convertvector(t, Mask);
    t = __builtin_convertvector(tags, Tags);
    std::memcpy(back + j0, &t, sizeof t);
  }

  /// Every lane set: a whole vector kept.
  static MOTION_ALIGN_INLINE Mask all() { return Mask{} - 1; }

  /// One slope on columns [from, to] in memory, W columns at a time, then one by one: the part
  /// of a block a slope covers only in part (near the ends of its range).
  static MOTION_ALIGN_INLINE void stretch(const SlopeSweep& s, int from, int to, double* cur,
                                          std::uint8_t* back) {
    int j = from;
    for (; j + W - 1 <= to; j += W) vector(s, j, all(), cur, back);
    columns(s, j, to, cur, back);
  }

  /// One slope on columns [from, to] of a range at least W wide: W at a time, the rest in one
  /// more vector inside the range that keeps only those columns.
  static MOTION_ALIGN_INLINE void edge(const SlopeSweep& s, int from, int to, double* cur,
                                       std::uint8_t* back) {
    int j = from;
    for (; j + W - 1 <= to; j += W) vector(s, j, all(), cur, back);
    if (j > to) return;
    const int j0 = std::min(j, s.j_end - W + 1);
    Mask lane;
    for (int l = 0; l < W; ++l) lane[l] = j0 + l;
    vector(s, j0, (lane >= j) & (lane <= to), cur, back);
  }

  /// Chains * W columns from j0 through every slope, the row's best and back-pointers held in
  /// registers from the first slope to the last (stored once). Each block of W columns has its
  /// own sum, a dependency chain of its own, so that the adder's latency is hidden behind the
  /// other chains; where a slope wins is a mask, not a branch (a branch per column mispredicts as
  /// often as the winning slope changes). Every column's terms are summed in the same order
  /// whatever W and Chains: the bits do not depend on them. A slope whose range covers only part
  /// of the block runs on the stored row (stretch()).
  template <int Chains>
  static MOTION_ALIGN_INLINE void block(const RowSweep& r, int j0) {
    constexpr int kWidth = Chains * W;
    const int j1 = j0 + kWidth - 1;
    Lanes best[Chains];
    Mask tag[Chains];
    auto fetch = [&] {
      for (int c = 0; c < Chains; ++c) {
        best[c] = load(r.cur + j0 + c * W);
        Tags t;
        std::memcpy(&t, r.back + j0 + c * W, sizeof t);
        tag[c] = __builtin_convertvector(t, Mask);
      }
    };
    auto store = [&] {
      for (int c = 0; c < Chains; ++c) {
        std::memcpy(r.cur + j0 + c * W, &best[c], sizeof best[c]);
        const Tags t = __builtin_convertvector(tag[c], Tags);
        std::memcpy(r.back + j0 + c * W, &t, sizeof t);
      }
    };
    fetch();
    for (int q = 0; q < r.count; ++q) {
      const SlopeSweep& s = r.slopes[q];
      if (s.j_end < j0 || s.j_begin > j1) continue;
      if (s.j_begin > j0 || s.j_end < j1) {  // part of the block: on the stored row
        store();
        stretch(s, std::max(j0, s.j_begin), std::min(j1, s.j_end), r.cur, r.back);
        fetch();
        continue;
      }
      const double* const prev = s.prev - s.b;
      Lanes sum[Chains];
      for (int c = 0; c < Chains; ++c) sum[c] = load(prev + j0 + c * W) - s.fixed;
      for (int t = 0; t < s.terms; ++t) {
        const double w = s.weights[t];
        const double* row = s.rows[t] + (j0 + s.offsets[t]);
        for (int c = 0; c < Chains; ++c) sum[c] += w * load(row + c * W);
      }
      const Mask slope = Mask{} + static_cast<std::int64_t>(s.tag);
      for (int c = 0; c < Chains; ++c) {
        const int j = j0 + c * W;
        if (s.p2) sum[c] -= s.tau * ((s.rows_norm + load(s.p2 + j)) - load(s.p2 + j - s.b));
        const Mask wins = sum[c] > best[c];  // all ones where it wins (false for NaN)
        best[c] = wins ? sum[c] : best[c];
        tag[c] = wins ? slope : tag[c];
      }
    }
    store();
  }

  /// Blocks of Chains * W columns from j0 while they fit before hi, then of half as many chains,
  /// down to one: j0 ends past the last column a block covered.
  template <int Chains>
  static MOTION_ALIGN_INLINE void blocks(const RowSweep& r, int& j0, int hi) {
    for (; j0 + Chains * W - 1 <= hi; j0 += Chains * W) block<Chains>(r, j0);
    if constexpr (Chains > 1) blocks<Chains / 2>(r, j0, hi);
  }

  /// The row. The columns every slope covers (all but the first few: a slope of b target frames
  /// starts b columns in) run in blocks of Chains * W, then of fewer chains; the last few, fewer
  /// than W, in one more block of W that ends on the last (a column run twice keeps its score
  /// and back-pointer: no slope beats it strictly a second time). The columns only some slopes
  /// cover run slope by slope, in order, before and after, in vectors of W that stay inside each
  /// slope's range and keep only those columns (edge()). A window narrower than W: each slope
  /// over its range, in order.
  template <int Chains>
  static MOTION_ALIGN_INLINE void row(const RowSweep& r) {
    int inner_lo = r.lo, inner_hi = r.hi;
    for (int q = 0; q < r.count; ++q) {
      inner_lo = std::max(inner_lo, r.slopes[q].j_begin);
      inner_hi = std::min(inner_hi, r.slopes[q].j_end);
    }
    if (inner_hi - inner_lo + 1 < W) {
      for (int q = 0; q < r.count; ++q) {
        const SlopeSweep& s = r.slopes[q];
        stretch(s, s.j_begin, s.j_end, r.cur, r.back);
      }
      return;
    }
    for (int q = 0; q < r.count; ++q) {
      const SlopeSweep& s = r.slopes[q];
      if (s.j_begin < inner_lo) edge(s, s.j_begin, inner_lo - 1, r.cur, r.back);
    }
    int j0 = inner_lo;
    blocks<Chains>(r, j0, inner_hi);
    if (j0 <= inner_hi) block<1>(r, inner_hi - W + 1);
    for (int q = 0; q < r.count; ++q) {
      const SlopeSweep& s = r.slopes[q];
      if (s.j_end > inner_hi) edge(s, inner_hi + 1, s.j_end, r.cur, r.back);
    }
  }
};

/// x86-64's baseline (SSE2): 4 chains of 2 columns (3 x 4 of its 16 registers); elsewhere the
/// compiler's default.
void row_default(const RowSweep& r) {
  Simd<2>::row<4>(r);
}

using Sweep = void (*)(const RowSweep&);

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define MOTION_ALIGN_X86_DISPATCH 1
/// 4 chains of 4 columns in AVX2's 16 registers, 8 chains of 8 in AVX-512's 32 (sums, best
/// scores and back-pointers: 3 registers a chain).
__attribute__((target("avx2"))) void row_avx2(const RowSweep& r) {
  Simd<4>::row<4>(r);
}
__attribute__((target("avx512f"))) void row_avx512(const RowSweep& r) {
  Simd<8>::row<8>(r);
}
#endif

/// The variant of a name, or null where this CPU cannot run it.
Sweep variant(const std::string& name) {
  if (name == "default") return row_default;
#ifdef MOTION_ALIGN_X86_DISPATCH
  __builtin_cpu_init();
  if (name == "avx2" && __builtin_cpu_supports("avx2")) return row_avx2;
  if (name == "avx512" && __builtin_cpu_supports("avx512f")) return row_avx512;
#endif
  return nullptr;
}

Sweep best() {
  for (const char* name : {"avx512", "avx2"}) {
    if (Sweep v = variant(name)) return v;
  }
  return row_default;
}

std::atomic<Sweep>& chosen() {
  static std::atomic<Sweep> fn{best()};
  return fn;
}

}  // namespace

void sweep_row(const RowSweep& r) {
  chosen().load(std::memory_order_relaxed)(r);
}

}  // namespace motion_align::internal

namespace motion_align {

std::string dp_instruction_set() {
  const internal::Sweep fn = internal::chosen().load();
#ifdef MOTION_ALIGN_X86_DISPATCH
  if (fn == internal::row_avx512) return "avx512";
  if (fn == internal::row_avx2) return "avx2";
#endif
  (void)fn;
  return "default";
}

void set_dp_instruction_set(const std::string& name) {
  const internal::Sweep fn = name.empty() ? internal::best() : internal::variant(name);
  if (!fn) {
    throw std::invalid_argument("set_dp_instruction_set: '" + name +
                                "' is not an instruction set this CPU runs (avx512, avx2, "
                                "default)");
  }
  internal::chosen().store(fn);
}

}  // namespace motion_align
