// The kernel's inner loop (internal/sweep.hpp): one body, compiled for AVX-512, AVX2 and the
// baseline, the widest this CPU runs picked once. Built with -ffp-contract=off (CMakeLists.txt):
// no variant fuses a multiply and an add, so all give the same bits.
#include <algorithm>
#include <atomic>
#include <cstring>
#include <stdexcept>
#include <string>

#include "internal/sweep.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#endif
#include "motion_align/dp.hpp"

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

/// Columns [from, to] of a row through every slope, each lane only inside the slope's range
/// (Simd::row's `masked`).
using MaskedColumns = void (*)(const RowSweep& r, int from, int to);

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

  /// 0, 1, .., W - 1.
  static MOTION_ALIGN_INLINE Mask iota() {
    Mask m{};
    for (int l = 0; l < W; ++l) m[l] = l;
    return m;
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
    const Mask lane = iota() + static_cast<std::int64_t>(j0);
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
  /// With `masked` (an instruction set with masked loads and stores), the columns only some
  /// slopes cover, and a window narrower than W, run through it instead: every slope in order on
  /// blocks of W columns held in registers, each lane only where the slope's range holds it.
  template <int Chains, MaskedColumns masked = nullptr>
  static MOTION_ALIGN_INLINE void row(const RowSweep& r) {
    int inner_lo = r.lo, inner_hi = r.hi;
    for (int q = 0; q < r.count; ++q) {
      inner_lo = std::max(inner_lo, r.slopes[q].j_begin);
      inner_hi = std::min(inner_hi, r.slopes[q].j_end);
    }
    if (inner_hi - inner_lo + 1 < W) {
      if constexpr (masked != nullptr) {
        masked(r, r.lo, r.hi);
      } else {
        for (int q = 0; q < r.count; ++q) {
          const SlopeSweep& s = r.slopes[q];
          stretch(s, s.j_begin, s.j_end, r.cur, r.back);
        }
      }
      return;
    }
    if constexpr (masked != nullptr) {
      if (r.lo < inner_lo) masked(r, r.lo, inner_lo - 1);
    } else {
      for (int q = 0; q < r.count; ++q) {
        const SlopeSweep& s = r.slopes[q];
        if (s.j_begin < inner_lo) edge(s, s.j_begin, inner_lo - 1, r.cur, r.back);
      }
    }
    int j0 = inner_lo;
    blocks<Chains>(r, j0, inner_hi);
    if (j0 <= inner_hi) block<1>(r, inner_hi - W + 1);
    if constexpr (masked != nullptr) {
      if (inner_hi < r.hi) masked(r, inner_hi + 1, r.hi);
    } else {
      for (int q = 0; q < r.count; ++q) {
        const SlopeSweep& s = r.slopes[q];
        if (s.j_end > inner_hi) edge(s, inner_hi + 1, s.j_end, r.cur, r.back);
      }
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
/// MaskedColumns on AVX-512: blocks of 8 columns from `from`, the lanes past `to` and outside
/// each slope's range masked (masked loads read nothing there, masked stores write nothing),
/// each slope's sum in the order of Simd's (no fused multiply-add: the same bits).
__attribute__((target("avx512f"))) void masked_avx512(const RowSweep& r, int from, int to) {
  const __m512i iota = _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0);
  for (int j0 = from; j0 <= to; j0 += 8) {
    const int last = std::min(to, j0 + 7);
    const __mmask8 active = static_cast<__mmask8>((1u << (last - j0 + 1)) - 1);
    const __m512i lane = _mm512_add_epi64(_mm512_set1_epi64(j0), iota);
    __m512d best = _mm512_maskz_loadu_pd(active, r.cur + j0);
    __m512i tag = _mm512_setzero_si512();
    __mmask8 won = 0;
    for (int q = 0; q < r.count; ++q) {
      const SlopeSweep& s = r.slopes[q];
      if (s.j_end < j0 || s.j_begin > last) continue;
      const __mmask8 in = active & _mm512_cmpge_epi64_mask(lane, _mm512_set1_epi64(s.j_begin)) &
                          _mm512_cmple_epi64_mask(lane, _mm512_set1_epi64(s.j_end));
      __m512d sum =
          _mm512_sub_pd(_mm512_maskz_loadu_pd(in, s.prev - s.b + j0), _mm512_set1_pd(s.fixed));
      for (int t = 0; t < s.terms; ++t) {
        const __m512d x = _mm512_maskz_loadu_pd(in, s.rows[t] + (j0 + s.offsets[t]));
        sum = _mm512_add_pd(sum, _mm512_mul_pd(_mm512_set1_pd(s.weights[t]), x));
      }
      if (s.p2) {
        const __m512d ends = _mm512_sub_pd(
            _mm512_add_pd(_mm512_set1_pd(s.rows_norm), _mm512_maskz_loadu_pd(in, s.p2 + j0)),
            _mm512_maskz_loadu_pd(in, s.p2 + j0 - s.b));
        sum = _mm512_sub_pd(sum, _mm512_mul_pd(_mm512_set1_pd(s.tau), ends));
      }
      const __mmask8 wins = _mm512_mask_cmp_pd_mask(in, sum, best, _CMP_GT_OQ);
      best = _mm512_mask_mov_pd(best, wins, sum);
      tag = _mm512_mask_mov_epi64(tag, wins, _mm512_set1_epi64(s.tag));
      won = static_cast<__mmask8>(won | wins);
    }
    _mm512_mask_storeu_pd(r.cur + j0, won, best);
    _mm512_mask_cvtepi64_storeu_epi8(r.back + j0, won, tag);
  }
}

/// MaskedColumns on AVX2: the same on blocks of 4 (masks as lanes of all ones; the won
/// back-pointers stored one by one).
__attribute__((target("avx2"))) void masked_avx2(const RowSweep& r, int from, int to) {
  const __m256i iota = _mm256_set_epi64x(3, 2, 1, 0);
  for (int j0 = from; j0 <= to; j0 += 4) {
    const int last = std::min(to, j0 + 3);
    const __m256i lane = _mm256_add_epi64(_mm256_set1_epi64x(j0), iota);
    const __m256i active = _mm256_cmpgt_epi64(_mm256_set1_epi64x(last + 1), lane);
    __m256d best = _mm256_maskload_pd(r.cur + j0, active);
    __m256i tag = _mm256_setzero_si256();
    __m256i won = _mm256_setzero_si256();
    for (int q = 0; q < r.count; ++q) {
      const SlopeSweep& s = r.slopes[q];
      if (s.j_end < j0 || s.j_begin > last) continue;
      const __m256i in = _mm256_and_si256(
          active, _mm256_and_si256(_mm256_cmpgt_epi64(lane, _mm256_set1_epi64x(s.j_begin - 1)),
                                   _mm256_cmpgt_epi64(_mm256_set1_epi64x(s.j_end + 1), lane)));
      __m256d sum =
          _mm256_sub_pd(_mm256_maskload_pd(s.prev - s.b + j0, in), _mm256_set1_pd(s.fixed));
      for (int t = 0; t < s.terms; ++t) {
        const __m256d x = _mm256_maskload_pd(s.rows[t] + (j0 + s.offsets[t]), in);
        sum = _mm256_add_pd(sum, _mm256_mul_pd(_mm256_set1_pd(s.weights[t]), x));
      }
      if (s.p2) {
        const __m256d ends = _mm256_sub_pd(
            _mm256_add_pd(_mm256_set1_pd(s.rows_norm), _mm256_maskload_pd(s.p2 + j0, in)),
            _mm256_maskload_pd(s.p2 + j0 - s.b, in));
        sum = _mm256_sub_pd(sum, _mm256_mul_pd(_mm256_set1_pd(s.tau), ends));
      }
      const __m256i wins =
          _mm256_and_si256(in, _mm256_castpd_si256(_mm256_cmp_pd(sum, best, _CMP_GT_OQ)));
      best = _mm256_blendv_pd(best, sum, _mm256_castsi256_pd(wins));
      tag = _mm256_blendv_epi8(tag, _mm256_set1_epi64x(s.tag), wins);
      won = _mm256_or_si256(won, wins);
    }
    _mm256_maskstore_pd(r.cur + j0, won, best);
    const int bits = _mm256_movemask_pd(_mm256_castsi256_pd(won));
    alignas(32) std::int64_t tags[4];
    _mm256_store_si256(reinterpret_cast<__m256i*>(tags), tag);
    for (int l = 0; l < 4; ++l) {
      if (bits >> l & 1) r.back[j0 + l] = static_cast<std::uint8_t>(tags[l]);
    }
  }
}

__attribute__((target("avx2"))) void row_avx2(const RowSweep& r) {
  Simd<4>::row<4, masked_avx2>(r);
}
__attribute__((target("avx512f"))) void row_avx512(const RowSweep& r) {
  Simd<8>::row<8, masked_avx512>(r);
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

InstructionSet current_instruction_set() {
#ifdef MOTION_ALIGN_X86_DISPATCH
  const Sweep fn = chosen().load(std::memory_order_relaxed);
  if (fn == row_avx512) return InstructionSet::Avx512;
  if (fn == row_avx2) return InstructionSet::Avx2;
#endif
  return InstructionSet::Default;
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
