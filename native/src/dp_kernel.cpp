// The DP kernel and its stencils: per row, every slope in one pass over the window (sweep_row).
#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "internal/kernel.hpp"
#include "internal/sweep.hpp"

namespace motion_align::internal {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::uint8_t kNoPredecessor = 255;
constexpr std::uint8_t kStart = 254;  // a free start: the path begins at this cell
/// Grids from this many cells run on two threads where the options allow (DpOptions::threads).
constexpr std::int64_t kSplitCells = 250'000;
/// How many rows the left part may run ahead of the right (the buffer's extra rows).
constexpr int kSlackRows = 56;

bool is_full_window(const Window& w, int m) {
  for (std::size_t i = 0; i < w.lo.size(); ++i) {
    if (w.lo[i] != 0 || w.hi[i] != m - 1) return false;
  }
  return true;
}

/// Where a part of the grid waits for the other before a row, and says it has done one. Alone
/// (no counters) it never waits.
struct RowGate {
  std::atomic<int>* mine = nullptr;         ///< the last row this part has done
  const std::atomic<int>* other = nullptr;  ///< the last row the other part has done
  int lag = 0;                              ///< row i waits for the other to have done row i + lag

  void wait(int i) const {
    if (!other) return;
    for (int spin = 0; other->load(std::memory_order_acquire) < i + lag; ++spin) {
      if (spin >= 64) std::this_thread::yield();  // a busy machine: give the core away
    }
  }
  void done(int i) const {
    if (mine) mine->store(i, std::memory_order_release);
  }
};

}  // namespace

int score_rows(int n, bool on_frames) {
  return on_frames ? n : n - 1;
}

GridView full_view(const double* data, Eigen::Index stride, int n, int m, int i0, int j0,
                   bool on_frames) {
  const int rows = score_rows(n, on_frames);
  GridView v{std::vector<const double*>(rows), std::vector<int>(rows, 0), n, m};
  for (int r = 0; r < rows; ++r) v.rows[r] = data + (i0 + r) * stride + j0;
  return v;
}

GridView band_view(const BandedMatrix& band, bool on_frames, int i0, int j0, int n, int m) {
  const int shift = on_frames ? 0 : 1;
  if (n < 0) n = band.rows + shift;
  if (m < 0) m = band.cols + shift;
  const int rows = score_rows(n, on_frames);
  GridView v{std::vector<const double*>(rows), std::vector<int>(rows), n, m};
  for (int r = 0; r < rows; ++r) {
    v.rows[r] = band.data.data() + band.offset[i0 + r];
    v.col0[r] = band.col_begin[i0 + r] - j0;
  }
  return v;
}

GridView full_gram_view(const RowMatrix& g, int i0, int j0, int sn, int sm) {
  return full_view(g.data(), g.cols(), sn, sm, i0, j0);
}

// Maximises the sum over path edges of sum_t weight_t * score[k + u_t][l + v_t] from (0, 0) to
// (n-1, m-1) inside `window`, with a node on every row of `must_rows` (no step jumps over one).
// Writes each window cell's best score to `field` (row stride `field_stride`) when not null.
Solution run_kernel(const GridView& score, const std::vector<Slope>& slopes,
                    const std::vector<std::vector<StencilTerm>>& stencils, const Window& window,
                    double* field, Eigen::Index field_stride, const std::vector<int>& must_rows,
                    const FreeEnds& ends, const SlopePenalty& penalty, int threads) {
  const int n = score.n;
  const int m = score.m;
  // barrier[i]: the last row a step into row i may start from no earlier than.
  std::vector<int> barrier(n, 0);
  for (int r : must_rows) {
    for (int i = r + 1; i < n; ++i) barrier[i] = std::max(barrier[i], r);
  }
  int max_a = 1;
  for (const Slope& s : slopes) max_a = std::max(max_a, s.a);
  // Two threads on one grid: the left columns' part runs ahead of the right's, which reads the
  // left's last columns; only on a full window (on a band the parts' rows do not overlap).
  const bool split = threads != 1 && std::thread::hardware_concurrency() >= 2 &&
                     static_cast<std::int64_t>(n) * m >= kSplitCells && m >= 64 &&
                     is_full_window(window, m);
  // Rolling buffer of the last rows of scores (full width, -inf outside windows): max_a + 1, and
  // with two parts kSlackRows more, so that the left part may run that far ahead of the right.
  const int rows = max_a + 1 + (split ? kSlackRows : 0);
  std::vector<double> best(static_cast<std::size_t>(rows) * m, kNegInf);
  auto row_of = [&](int i) { return best.data() + static_cast<std::size_t>(i % rows) * m; };
  // One byte of back-pointer per window cell.
  std::vector<std::int64_t> offset(n + 1, 0);
  for (int i = 0; i < n; ++i) offset[i + 1] = offset[i] + (window.hi[i] - window.lo[i] + 1);
  std::vector<std::uint8_t> back(static_cast<std::size_t>(offset[n]), kNoPredecessor);
  // Each slope's stencil terms as (score row, column offset, weight), rebuilt per row; the
  // slopes' stretches of these arrays never move (sized once for every stencil).
  std::vector<std::size_t> first_term(stencils.size() + 1, 0);
  for (std::size_t s = 0; s < stencils.size(); ++s) {
    first_term[s + 1] = first_term[s] + stencils[s].size();
  }

  row_of(0)[0] = 0.0;
  if (ends.target_start) {
    for (int j = window.lo[0]; j <= window.hi[0]; ++j) row_of(0)[j] = 0.0;
  }
  if (field) {
    for (int j = window.lo[0]; j <= window.hi[0]; ++j) field[j] = row_of(0)[j];
  }
  // Free reference end: the best score on the last target frame, per row.
  std::vector<double> last_column(n, kNegInf);
  const bool costs = ends.tau != 0.0;
  // Rows 1 .. n-1 on the columns [c0, c1] (inclusive); each part its own slope tables.
  auto sweep_part = [&](int c0, int c1, const RowGate& gate) {
    std::vector<const double*> term_rows(first_term.back());
    std::vector<int> term_offsets(first_term.back());
    std::vector<double> term_weights(first_term.back());
    for (std::size_t s = 0; s < stencils.size(); ++s) {
      for (std::size_t t = 0; t < stencils[s].size(); ++t) {
        term_weights[first_term[s] + t] = stencils[s][t].weight;
      }
    }
    std::vector<SlopeSweep> sweeps(slopes.size());
    std::vector<const double*> prev_rows(max_a + 1);  // row i - a's scores, per a
    for (int i = 1; i < n; ++i) {
      gate.wait(i);
      double* cur = row_of(i);
      for (int a = 1; a <= max_a && a <= i; ++a) prev_rows[a] = row_of(i - a);
      const int lo = std::max(window.lo[i], c0);
      const int hi = std::min(window.hi[i], c1);
      // Only the window's cells: a slope reads row k only inside row k's window.
      if (lo <= hi) std::fill(cur + lo, cur + hi + 1, kNegInf);
      std::uint8_t* bp = back.data() + offset[i] - window.lo[i];
      if (ends.reference_start && window.lo[i] == 0 && c0 == 0) {
        cur[0] = 0.0;
        bp[0] = kStart;
      }
      int count = 0;
      for (std::size_t s = 0; s < slopes.size(); ++s) {
        const int a = slopes[s].a;
        const int b = slopes[s].b;
        if (i - a < barrier[i]) continue;
        const int k = i - a;
        const int j_begin = std::max(lo, window.lo[k] + b);
        const int j_end = std::min(hi, window.hi[k] + b);  // inclusive
        if (j_begin > j_end) continue;
        const auto& stencil = stencils[s];
        const std::size_t t0 = first_term[s];
        for (std::size_t t = 0; t < stencil.size(); ++t) {
          term_rows[t0 + t] = score.rows[k + stencil[t].u];
          term_offsets[t0 + t] = stencil[t].v - b - score.col0[k + stencil[t].u];
        }
        SlopeSweep& sweep = sweeps[count++];
        sweep.prev = prev_rows[a];
        sweep.b = b;
        sweep.rows = term_rows.data() + t0;
        sweep.offsets = term_offsets.data() + t0;
        sweep.weights = term_weights.data() + t0;
        sweep.terms = static_cast<int>(stencil.size());
        sweep.fixed = penalty.weight == 0.0 ? 0.0 : penalty.step(s, k, i);
        sweep.tau = ends.tau;
        sweep.rows_norm = costs ? ends.p1[i] - ends.p1[k] : 0.0;
        sweep.p2 = costs ? ends.p2 : nullptr;
        sweep.j_begin = j_begin;
        sweep.j_end = j_end;
        sweep.tag = static_cast<std::uint8_t>(s);
      }
      // Every slope into the row in one pass over its columns (sweep_row: in blocks, the row's
      // best held in registers across the slopes, each slope's terms summed there too).
      if (lo <= hi) sweep_row({sweeps.data(), count, lo, hi, cur, bp});
      if (field) {
        double* f = field + i * field_stride;
        for (int j = lo; j <= hi; ++j) f[j] = cur[j] == kNegInf ? kNaN : cur[j];
      }
      // A path may not end where it starts: only cells reached by a step count as ends.
      if (hi == m - 1 && !(bp[m - 1] == kStart || bp[m - 1] == kNoPredecessor)) {
        last_column[i] = cur[m - 1];
      }
      gate.done(i);
    }
  };
  if (!split) {
    sweep_part(0, m - 1, RowGate{});
  } else {
    // The left part may write row i once the right has left behind the row whose place in the
    // buffer it takes (done >= i - rows + max_a); the right part reads row i - 1 of the left.
    const int mid = m / 2;
    std::atomic<int> left_done{0}, right_done{0};
    // A part that throws (out of memory) says it has done every row, so that the other never
    // waits for it, and its exception is rethrown once both have stopped.
    std::exception_ptr right_error;
    std::thread right;
    try {
      right = std::thread([&] {
        try {
          sweep_part(mid, m - 1, RowGate{&right_done, &left_done, -1});
        } catch (...) {
          right_error = std::current_exception();
          right_done.store(n, std::memory_order_release);
        }
      });
    } catch (const std::system_error&) {  // no thread to be had: the whole row on this one
      sweep_part(0, m - 1, RowGate{});
    }
    if (right.joinable()) {
      try {
        sweep_part(0, mid - 1, RowGate{&left_done, &right_done, max_a - rows});
      } catch (...) {
        left_done.store(n, std::memory_order_release);
        right.join();
        throw;
      }
      right.join();
    }
    if (right_error) std::rethrow_exception(right_error);
  }

  Solution out;
  out.cells = offset[n] - offset[1];
  // The end: (n-1, m-1), or the best cell of the last row and / or the last column.
  int i = n - 1;
  int j = m - 1;
  out.best = row_of(n - 1)[m - 1];
  if (ends.target_end) {
    const double* last = row_of(n - 1);
    for (int c = window.lo[n - 1]; c <= window.hi[n - 1]; ++c) {
      if (last[c] > out.best && back[offset[n - 1] + c - window.lo[n - 1]] != kStart) {
        out.best = last[c];
        j = c;
      }
    }
  }
  if (ends.reference_end) {
    for (int r = 1; r < n; ++r) {
      if (last_column[r] > out.best) {
        out.best = last_column[r];
        i = r;
        j = m - 1;
      }
    }
  }
  if (out.best == kNegInf) return out;
  out.path.emplace_back(i, j);
  while (i > 0) {
    const std::uint8_t s = back[offset[i] + j - window.lo[i]];
    if (s == kStart) break;
    if (s == kNoPredecessor) throw std::logic_error("dp: broken back-pointer chain");
    i -= slopes[s].a;
    j -= slopes[s].b;
    out.path.emplace_back(i, j);
  }
  std::reverse(out.path.begin(), out.path.end());
  return out;
}

std::vector<StencilTerm> slope_stencil(const Slope& slope, double h1, double h2, DpCost cost) {
  const double m = (slope.b * h2) / (slope.a * h1);
  const double factor = cost == DpCost::Frame ? 0.5 * (1.0 + m) : std::sqrt(m);
  std::vector<StencilTerm> terms;
  if (cost == DpCost::ElasticFrames) {
    // Hat functions of reference frame p (in reference-cell units x in [0, a]) and of target
    // frame r (at y = x b / a); their product is quadratic between breakpoints: Simpson is exact.
    std::vector<double> cuts;
    for (int p = 0; p <= slope.a; ++p) cuts.push_back(p);
    for (int r = 0; r <= slope.b; ++r) cuts.push_back(static_cast<double>(r) * slope.a / slope.b);
    std::sort(cuts.begin(), cuts.end());
    cuts.erase(std::unique(cuts.begin(), cuts.end(),
                           [](double x, double y) { return std::abs(x - y) < 1e-12; }),
               cuts.end());
    auto hat = [](double x, double centre) { return std::max(0.0, 1.0 - std::abs(x - centre)); };
    for (int p = 0; p <= slope.a; ++p) {
      for (int r = 0; r <= slope.b; ++r) {
        auto f = [&](double x) {
          return hat(x, p) * hat(x * slope.b / static_cast<double>(slope.a), r);
        };
        double integral = 0.0;
        for (std::size_t c = 1; c < cuts.size(); ++c) {
          const double x0 = cuts[c - 1], x1 = cuts[c];
          integral += (x1 - x0) / 6.0 * (f(x0) + 4.0 * f(0.5 * (x0 + x1)) + f(x1));
        }
        if (integral > 1e-15) terms.push_back({p, r, h1 * factor * integral});
      }
    }
    return terms;
  }
  // In units of 1/b of a reference cell: reference cell u covers [u b, (u+1) b], target cell v
  // (pulled back along the segment) covers [v a, (v+1) a].
  for (int u = 0; u < slope.a; ++u) {
    for (int v = 0; v < slope.b; ++v) {
      const int overlap =
          std::min((u + 1) * slope.b, (v + 1) * slope.a) - std::max(u * slope.b, v * slope.a);
      if (overlap > 0) {
        terms.push_back({u, v, h1 * factor * overlap / static_cast<double>(slope.b)});
      }
    }
  }
  return terms;
}

}  // namespace motion_align::internal
