#include "motion_align/dp.hpp"
#include "internal/banded.hpp"
#include "internal/parallel.hpp"
#include "internal/stencil.hpp"
#include "internal/windows.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace motion_align {
using internal::anchored_window;
using internal::banded_layout;
using internal::BandedMatrix;
using internal::DpCost;
using internal::parallel_for;
using internal::slope_stencil;
using internal::StencilTerm;

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::uint8_t kNoPredecessor = 255;

// The scores of an n x m node grid: score row r (the cells between frames r and r+1), column c
// is rows[r][c - col0[r]]. Full matrices, sub-blocks and bands are all views of this kind.
struct GridView {
  std::vector<const double*> rows;
  std::vector<int> col0;
  int n;
  int m;
};

// Score rows of an n-node grid: n - 1 over frame intervals, n over frames.
int score_rows(int n, bool on_frames) {
  return on_frames ? n : n - 1;
}

GridView full_view(const double* data, Eigen::Index stride, int n, int m, int i0 = 0, int j0 = 0,
                   bool on_frames = false) {
  const int rows = score_rows(n, on_frames);
  GridView v{std::vector<const double*>(rows), std::vector<int>(rows, 0), n, m};
  for (int r = 0; r < rows; ++r) v.rows[r] = data + (i0 + r) * stride + j0;
  return v;
}

GridView band_view(const BandedMatrix& band, bool on_frames, int i0 = 0, int j0 = 0, int n = -1,
                   int m = -1) {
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

struct KernelOut {
  double best = kNegInf;
  std::vector<std::pair<int, int>> path;
  std::int64_t cells = 0;
};

// Maximises the sum over path edges of sum_t weight_t * score[k + u_t][l + v_t] from (0, 0) to
// (n-1, m-1) inside `window`, with a node on every row of `must_rows` (no step jumps over one).
// Writes each window cell's best score to `field` (row stride `field_stride`) when not null.
KernelOut run_kernel(const GridView& score, const std::vector<Slope>& slopes,
                     const std::vector<std::vector<StencilTerm>>& stencils, const Window& window,
                     double* field, Eigen::Index field_stride,
                     const std::vector<int>& must_rows = {}) {
  const int n = score.n;
  const int m = score.m;
  // barrier[i]: the last row a step into row i may start from no earlier than.
  std::vector<int> barrier(n, 0);
  for (int r : must_rows) {
    for (int i = r + 1; i < n; ++i) barrier[i] = std::max(barrier[i], r);
  }
  int max_a = 1;
  for (const Slope& s : slopes) max_a = std::max(max_a, s.a);
  // Rolling buffer of the last max_a + 1 rows of scores (full width, -inf outside windows).
  const int rows = max_a + 1;
  std::vector<double> best(static_cast<std::size_t>(rows) * m, kNegInf);
  auto row_of = [&](int i) { return best.data() + static_cast<std::size_t>(i % rows) * m; };
  // One byte of back-pointer per window cell.
  std::vector<std::int64_t> offset(n + 1, 0);
  for (int i = 0; i < n; ++i) offset[i + 1] = offset[i] + (window.hi[i] - window.lo[i] + 1);
  std::vector<std::uint8_t> back(static_cast<std::size_t>(offset[n]), kNoPredecessor);
  std::size_t max_terms = 0;
  for (const auto& st : stencils) max_terms = std::max(max_terms, st.size());
  std::vector<const double*> term_rows(max_terms);
  std::vector<int> term_offsets(max_terms);
  std::vector<double> term_weights(max_terms);

  row_of(0)[0] = 0.0;
  if (field) {
    for (int j = window.lo[0]; j <= window.hi[0]; ++j) field[j] = j == 0 ? 0.0 : kNaN;
  }
  for (int i = 1; i < n; ++i) {
    double* cur = row_of(i);
    std::fill(cur, cur + m, kNegInf);
    const int lo = window.lo[i];
    const int hi = window.hi[i];
    std::uint8_t* bp = back.data() + offset[i] - lo;
    for (std::size_t s = 0; s < slopes.size(); ++s) {
      const int a = slopes[s].a;
      const int b = slopes[s].b;
      if (i - a < barrier[i]) continue;
      const int k = i - a;
      const int j_begin = std::max(lo, window.lo[k] + b);
      const int j_end = std::min(hi, window.hi[k] + b);  // inclusive
      if (j_begin > j_end) continue;
      const double* prev = row_of(k);
      // The slope's stencil terms as (score row, column offset, weight); then one pass over the
      // columns in blocks of kBlock with the terms inner, so that the sums stay in registers.
      const auto& stencil = stencils[s];
      const std::size_t nt = stencil.size();
      for (std::size_t t = 0; t < nt; ++t) {
        term_rows[t] = score.rows[k + stencil[t].u];
        term_offsets[t] = stencil[t].v - b - score.col0[k + stencil[t].u];
        term_weights[t] = stencil[t].weight;
      }
      const std::uint8_t tag = static_cast<std::uint8_t>(s);
      constexpr int kBlock = 8;
      using Block = Eigen::Array<double, kBlock, 1>;
      for (int j0 = j_begin; j0 <= j_end; j0 += kBlock) {
        const int width = std::min(kBlock, j_end - j0 + 1);
        double acc[kBlock];
        if (width == kBlock) {  // Eigen's packets: explicit SIMD with the sums in registers
          Block sum = Eigen::Map<const Block>(prev + j0 - b);
          for (std::size_t t = 0; t < nt; ++t) {
            sum += term_weights[t] * Eigen::Map<const Block>(term_rows[t] + (j0 + term_offsets[t]));
          }
          Eigen::Map<Block> out(acc);
          out = sum;
        } else {
          for (int q = 0; q < width; ++q) acc[q] = prev[j0 + q - b];
          for (std::size_t t = 0; t < nt; ++t) {
            const double* g = term_rows[t] + (j0 + term_offsets[t]);
            const double w = term_weights[t];
            for (int q = 0; q < width; ++q) acc[q] += w * g[q];
          }
        }
        for (int q = 0; q < width; ++q) {
          if (acc[q] > cur[j0 + q]) {
            cur[j0 + q] = acc[q];
            bp[j0 + q] = tag;
          }
        }
      }
    }
    if (field) {
      double* f = field + i * field_stride;
      for (int j = lo; j <= hi; ++j) f[j] = cur[j] == kNegInf ? kNaN : cur[j];
    }
  }

  KernelOut out;
  out.best = row_of(n - 1)[m - 1];
  out.cells = offset[n] - offset[1];
  if (out.best == kNegInf) return out;
  int i = n - 1;
  int j = m - 1;
  out.path.emplace_back(i, j);
  while (i > 0 || j > 0) {
    const std::uint8_t s = back[offset[i] + j - window.lo[i]];
    if (s == kNoPredecessor) throw std::logic_error("dp: broken back-pointer chain");
    i -= slopes[s].a;
    j -= slopes[s].b;
    out.path.emplace_back(i, j);
  }
  std::reverse(out.path.begin(), out.path.end());
  return out;
}

std::string no_path_message(int n, int m, int size, const char* where) {
  return "dp: no path from (0, 0) to (" + std::to_string(n - 1) + ", " + std::to_string(m - 1) +
         ")" + where + " with neighbourhood " + std::to_string(size) +
         ": the frame counts differ by more than the steepest slope allows, or the window or "
         "anchors are too narrow";
}

// Rounded, validated anchors.
std::vector<std::pair<int, int>> integer_anchors(const DpOptions& options, int n, int m) {
  std::vector<std::pair<int, int>> out;
  for (std::size_t r = 0; r < options.anchors.size(); ++r) {
    const auto [x, y] = options.anchors[r];
    const std::string which =
        "anchor " + std::to_string(r) + " (" + std::to_string(x) + ", " + std::to_string(y) + ")";
    if (!std::isfinite(x) || !std::isfinite(y)) {
      throw std::invalid_argument(which + " is not finite");
    }
    const int i = static_cast<int>(std::lround(x));
    const int j = static_cast<int>(std::lround(y));
    if (i <= 0 || i >= n - 1 || j <= 0 || j >= m - 1) {
      throw std::invalid_argument(which + " must lie strictly inside the grid (0, " +
                                  std::to_string(n - 1) + ") x (0, " + std::to_string(m - 1) + ")");
    }
    if (!out.empty() && (i <= out.back().first || j <= out.back().second)) {
      throw std::invalid_argument(which +
                                  " is out of order: anchors must increase strictly in "
                                  "both frames");
    }
    out.emplace_back(i, j);
  }
  return out;
}

struct Solved {
  double best = 0.0;
  std::vector<std::pair<int, int>> path;
  std::int64_t cells = 0;
  RowMatrix field;  // best score per cell (NaN outside), if kept
  Window window;
};

// `whole` views the (n-1) x (m-1) scores; `sub(i0, j0, sn, sm)` views a sub-grid of them.
template <typename SubView>
Solved solve(const GridView& whole, SubView&& sub, DpCost cost, const DpOptions& options) {
  const int n = whole.n;
  const int m = whole.m;
  const std::vector<Slope> slopes = slope_neighbourhood(options.neighbourhood);
  if (!options.window.lo.empty() || !options.window.hi.empty()) {
    validate_window(options.window, n, m);
  }
  if (!(std::isfinite(options.tolerance) && options.tolerance >= 0 && options.tolerance <= 1)) {
    throw std::invalid_argument("tolerance must be in [0, 1], got " +
                                std::to_string(options.tolerance));
  }
  if (!(std::isfinite(options.spread) && options.spread >= 0)) {
    throw std::invalid_argument("spread must be finite and >= 0");
  }
  if (options.threads < 0) throw std::invalid_argument("threads must be >= 0");
  const double h1 = 1.0 / (n - 1);
  const double h2 = 1.0 / (m - 1);
  std::vector<std::vector<StencilTerm>> stencils;
  for (const Slope& s : slopes) stencils.push_back(slope_stencil(s, h1, h2, cost));
  const auto anchors = integer_anchors(options, n, m);

  Solved out;
  if (options.keep_energy_field) out.field = RowMatrix::Constant(n, m, kNaN);
  double* field = options.keep_energy_field ? out.field.data() : nullptr;

  if (anchors.empty() || options.tolerance > 0) {
    Window window = options.window.lo.empty() ? full_window(n, m) : options.window;
    std::vector<int> must_rows;
    if (!anchors.empty()) {
      window = anchored_window(options.anchors, options.tolerance, options.spread, n, m, window);
      if (options.anchor_nodes) {
        for (const auto& a : anchors) must_rows.push_back(a.first);
      }
    }
    const KernelOut k = run_kernel(whole, slopes, stencils, window, field, m, must_rows);
    if (k.path.empty()) {
      throw std::invalid_argument(no_path_message(n, m, options.neighbourhood, ""));
    }
    out.best = k.best;
    out.path = k.path;
    out.cells = k.cells;
    out.window = std::move(window);
    return out;
  }

  // Tolerance 0: independent sub-grids between consecutive anchors.
  std::vector<std::pair<int, int>> nodes{{0, 0}};
  nodes.insert(nodes.end(), anchors.begin(), anchors.end());
  nodes.emplace_back(n - 1, m - 1);
  const int segments = static_cast<int>(nodes.size()) - 1;
  std::vector<KernelOut> parts(segments);
  parallel_for(segments, options.threads, [&](int s) {
    const auto [i0, j0] = nodes[s];
    const auto [i1, j1] = nodes[s + 1];
    const int sn = i1 - i0 + 1;
    const int sm = j1 - j0 + 1;
    Window w = full_window(sn, sm);
    if (!options.window.lo.empty()) {
      for (int i = 0; i < sn; ++i) {
        w.lo[i] = std::clamp(options.window.lo[i0 + i] - j0, 0, sm - 1);
        w.hi[i] = std::clamp(options.window.hi[i0 + i] - j0, 0, sm - 1);
      }
      if (w.lo[0] != 0 || w.hi[sn - 1] != sm - 1) {
        throw std::invalid_argument("anchor (" + std::to_string(i1) + ", " + std::to_string(j1) +
                                    ") lies outside the window");
      }
    }
    parts[s] = run_kernel(sub(i0, j0, sn, sm), slopes, stencils, w,
                          field ? field + i0 * m + j0 : nullptr, m);
    if (parts[s].path.empty()) {
      throw std::invalid_argument(
          no_path_message(sn, sm, options.neighbourhood,
                          (" between anchors (" + std::to_string(i0) + ", " + std::to_string(j0) +
                           ") and (" + std::to_string(i1) + ", " + std::to_string(j1) + ")")
                              .c_str()));
    }
  });
  out.path.emplace_back(0, 0);
  double offset = 0.0;
  for (int s = 0; s < segments; ++s) {
    const auto [i0, j0] = nodes[s];
    const auto [i1, j1] = nodes[s + 1];
    for (std::size_t p = 1; p < parts[s].path.size(); ++p) {
      out.path.emplace_back(parts[s].path[p].first + i0, parts[s].path[p].second + j0);
    }
    if (field && s > 0) out.field.block(i0, j0, i1 - i0 + 1, j1 - j0 + 1).array() += offset;
    offset += parts[s].best;
    out.cells += parts[s].cells;
  }
  out.best = offset;
  return out;
}

void require_finite(const RowMatrix& a, const char* what) {
  if (!a.allFinite()) throw std::invalid_argument(std::string(what) + ": non-finite values");
}

}  // namespace

std::vector<Slope> slope_neighbourhood(int size) {
  if (size < 1 || size > 16) {
    throw std::invalid_argument("neighbourhood must be in [1, 16], got " + std::to_string(size));
  }
  std::vector<Slope> out{{1, 1}};
  for (int a = 1; a <= size; ++a) {
    for (int b = 1; b <= size; ++b) {
      if ((a != 1 || b != 1) && std::gcd(a, b) == 1) out.push_back({a, b});
    }
  }
  return out;
}

Window full_window(int reference_frames, int target_frames) {
  return Window{std::vector<int>(reference_frames, 0),
                std::vector<int>(reference_frames, target_frames - 1)};
}

void validate_window(const Window& window, int reference_frames, int target_frames) {
  const auto n = static_cast<std::size_t>(reference_frames);
  if (window.lo.size() != n || window.hi.size() != n) {
    throw std::invalid_argument("window: lo and hi must have one entry per reference frame (" +
                                std::to_string(n) + ")");
  }
  for (std::size_t i = 0; i < n; ++i) {
    const int lo = window.lo[i];
    const int hi = window.hi[i];
    if (lo < 0 || hi > target_frames - 1 || lo > hi) {
      throw std::invalid_argument("window: row " + std::to_string(i) + " has invalid interval [" +
                                  std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    if (i > 0 && (lo < window.lo[i - 1] || hi < window.hi[i - 1])) {
      throw std::invalid_argument("window: lo and hi must be non-decreasing (row " +
                                  std::to_string(i) + ")");
    }
  }
  if (window.lo[0] != 0 || window.hi[n - 1] != target_frames - 1) {
    throw std::invalid_argument("window: must contain (0, 0) and (N-1, M-1)");
  }
}

std::int64_t window_cells(const Window& window) {
  std::int64_t cells = 0;
  for (std::size_t i = 0; i < window.lo.size(); ++i) cells += window.hi[i] - window.lo[i] + 1;
  return cells;
}

Window internal::anchored_window(const std::vector<std::pair<double, double>>& anchors,
                                 double tolerance, double spread, int reference_frames,
                                 int target_frames, const Window& base) {
  const int n = reference_frames;
  const int m = target_frames;
  // Knots of the piecewise-linear warp through the anchors.
  std::vector<double> x{0.0}, y{0.0};
  for (const auto& [a, b] : anchors) {
    x.push_back(a);
    y.push_back(b);
  }
  x.push_back(n - 1);
  y.push_back(m - 1);
  Window w = base.lo.empty() ? full_window(n, m) : base;
  std::size_t seg = 0;
  for (int i = 0; i < n; ++i) {
    while (seg + 2 < x.size() && x[seg + 1] <= i) ++seg;
    const double g = y[seg] + (i - x[seg]) * (y[seg + 1] - y[seg]) / (x[seg + 1] - x[seg]);
    // Distance (normalised time) to the nearest knot: the corridor is pinched at the anchors
    // and widens between them.
    const double d = std::min(i - x[seg], x[seg + 1] - i) / (n - 1);
    const double radius = std::max(1.0, (tolerance + spread * d) * (m - 1));
    w.lo[i] = std::max(w.lo[i], static_cast<int>(std::floor(g - radius)));
    w.hi[i] = std::min(w.hi[i], static_cast<int>(std::ceil(g + radius)));
  }
  for (int i = 1; i < n; ++i) w.lo[i] = std::max(w.lo[i], w.lo[i - 1]);
  for (int i = n - 2; i >= 0; --i) w.hi[i] = std::min(w.hi[i], w.hi[i + 1]);
  w.lo[0] = 0;
  w.hi[n - 1] = m - 1;
  for (int i = 0; i < n; ++i) {
    w.lo[i] = std::clamp(w.lo[i], 0, m - 1);
    w.hi[i] = std::clamp(w.hi[i], 0, m - 1);
    if (w.lo[i] > w.hi[i]) {
      throw std::invalid_argument("anchors conflict with the window at reference frame " +
                                  std::to_string(i));
    }
  }
  validate_window(w, n, m);
  return w;
}

std::vector<StencilTerm> internal::slope_stencil(const Slope& slope, double h1, double h2,
                                                 DpCost cost) {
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

Warp warp_from_path(const std::vector<std::pair<int, int>>& path) {
  if (path.size() < 2 || path.front() != std::pair<int, int>(0, 0)) {
    throw std::invalid_argument("warp_from_path: path must start at (0, 0) and have 2+ nodes");
  }
  const int n = path.back().first + 1;
  Eigen::VectorXd g(n);
  for (std::size_t p = 1; p < path.size(); ++p) {
    const auto [i0, j0] = path[p - 1];
    const auto [i1, j1] = path[p];
    if (i1 <= i0 || j1 <= j0) {
      throw std::invalid_argument("warp_from_path: path must be strictly increasing");
    }
    for (int i = i0; i <= i1; ++i) {
      g[i] = j0 + static_cast<double>(i - i0) * (j1 - j0) / (i1 - i0);
    }
  }
  return Warp(std::move(g), path.back().second + 1);
}

namespace {

DpResult finish_elastic(Solved s, const Eigen::VectorXd& q1_norm2, const Eigen::VectorXd& q2_norm2,
                        int n, int m, bool keep_field) {
  const double h1 = 1.0 / (n - 1);
  const double h2 = 1.0 / (m - 1);
  DpResult r;
  r.energy_scale = h1 * q1_norm2.sum() + h2 * q2_norm2.sum();
  r.energy = std::max(0.0, r.energy_scale - 2.0 * s.best);
  r.path = std::move(s.path);
  r.warp = warp_from_path(r.path);
  r.cells = s.cells;
  r.window = std::move(s.window);
  if (keep_field) {
    // Energy of the best path to (i, j): |q1|^2 on [0, t_i] + |q2|^2 on [0, s_j] - 2 cross.
    Eigen::VectorXd p1 = Eigen::VectorXd::Zero(n), p2 = Eigen::VectorXd::Zero(m);
    for (int i = 1; i < n; ++i) p1[i] = p1[i - 1] + h1 * q1_norm2[i - 1];
    for (int j = 1; j < m; ++j) p2[j] = p2[j - 1] + h2 * q2_norm2[j - 1];
    r.energy_field = std::move(s.field);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < m; ++j) {
        double& e = r.energy_field(i, j);
        if (!std::isnan(e)) e = std::max(0.0, p1[i] + p2[j] - 2.0 * e);
      }
    }
  }
  return r;
}

DpResult finish_frame(Solved s, bool keep_field, double mean_cost) {
  DpResult r;
  r.energy_scale = mean_cost;
  r.energy = std::max(0.0, -s.best);
  r.path = std::move(s.path);
  r.warp = warp_from_path(r.path);
  r.cells = s.cells;
  r.window = std::move(s.window);
  if (keep_field) r.energy_field = -s.field;
  return r;
}

void check_features(const RowMatrix& q1, const RowMatrix& q2) {
  if (q1.cols() != q2.cols()) {
    throw std::invalid_argument("elastic_dp: features have " + std::to_string(q1.cols()) + " and " +
                                std::to_string(q2.cols()) + " columns");
  }
  if (q1.cols() == 0) throw std::invalid_argument("elastic_dp: features have zero columns");
  if (q1.rows() < 1 || q2.rows() < 1) {
    throw std::invalid_argument("elastic_dp: features need at least 2 frames on each side");
  }
  require_finite(q1, "elastic_dp: features");
  require_finite(q2, "elastic_dp: features");
}

GridView full_gram_view(const RowMatrix& g, int i0, int j0, int sn, int sm) {
  return full_view(g.data(), g.cols(), sn, sm, i0, j0);
}

}  // namespace

BandedMatrix internal::banded_layout(const Window& window, int neighbourhood, int reference_frames,
                                     int target_frames, bool on_frames) {
  validate_window(window, reference_frames, target_frames);
  const int n = reference_frames;
  const int rows = score_rows(n, on_frames);
  const int k = std::max(1, neighbourhood);
  BandedMatrix band;
  band.rows = rows;
  band.cols = on_frames ? target_frames : target_frames - 1;
  band.col_begin.resize(rows);
  band.col_end.resize(rows);
  band.offset.resize(rows + 1, 0);
  for (int r = 0; r < rows; ++r) {
    // Score row r is read by steps from rows k in (r - K, r] to rows i in (r, r + K]: columns from
    // lo(k) to hi(i) - 1, with lo and hi non-decreasing.
    band.col_begin[r] = std::min(window.lo[std::max(0, r - k + 1)], band.cols - 1);
    band.col_end[r] =
        std::max(band.col_begin[r], std::min(band.cols - 1, window.hi[std::min(n - 1, r + k)] - 1));
    band.offset[r + 1] = band.offset[r] + (band.col_end[r] - band.col_begin[r] + 1);
  }
  return band;
}

DpResult elastic_dp_gram(const RowMatrix& gram, const Eigen::VectorXd& q1_norm2,
                         const Eigen::VectorXd& q2_norm2, const DpOptions& options) {
  if (gram.rows() < 1 || gram.cols() < 1) {
    throw std::invalid_argument("elastic_dp: features need at least 2 frames on each side");
  }
  if (q1_norm2.size() != gram.rows() || q2_norm2.size() != gram.cols()) {
    throw std::invalid_argument("elastic_dp: one squared norm per frame interval needed");
  }
  require_finite(gram, "elastic_dp: features");
  if (!q1_norm2.allFinite() || !q2_norm2.allFinite()) {
    throw std::invalid_argument("elastic_dp: features: non-finite values");
  }
  const int n = static_cast<int>(gram.rows()) + 1;
  const int m = static_cast<int>(gram.cols()) + 1;
  Solved s = solve(
      full_view(gram.data(), gram.cols(), n, m),
      [&](int i0, int j0, int sn, int sm) { return full_gram_view(gram, i0, j0, sn, sm); },
      DpCost::Elastic, options);
  return finish_elastic(std::move(s), q1_norm2, q2_norm2, n, m, options.keep_energy_field);
}

namespace {

// Integral of |q|^2 over each frame interval, in units of the interval: |q_k|^2 for features
// constant on intervals, (|Q_k|^2 + Q_k.Q_k+1 + |Q_k+1|^2) / 3 for features linear between frames.
Eigen::VectorXd interval_norms(const RowMatrix& q, bool on_frames) {
  if (!on_frames) return q.rowwise().squaredNorm();
  const Eigen::Index cells = q.rows() - 1;
  Eigen::VectorXd out(cells);
  for (Eigen::Index k = 0; k < cells; ++k) {
    out[k] =
        (q.row(k).squaredNorm() + q.row(k).dot(q.row(k + 1)) + q.row(k + 1).squaredNorm()) / 3.0;
  }
  return out;
}

}  // namespace

DpResult elastic_dp(const RowMatrix& q1, const RowMatrix& q2, const DpOptions& options) {
  check_features(q1, q2);
  const bool on_frames = options.features_on_frames;
  if (on_frames && (q1.rows() < 2 || q2.rows() < 2)) {
    throw std::invalid_argument("elastic_dp: features on frames need at least 2 frames each");
  }
  const int n = static_cast<int>(q1.rows()) + (on_frames ? 0 : 1);
  const int m = static_cast<int>(q2.rows()) + (on_frames ? 0 : 1);
  const DpCost cost = on_frames ? DpCost::ElasticFrames : DpCost::Elastic;
  const Eigen::VectorXd norms1 = interval_norms(q1, on_frames);
  const Eigen::VectorXd norms2 = interval_norms(q2, on_frames);
  const bool narrow = !options.window.lo.empty() &&
                      window_cells(options.window) < static_cast<std::int64_t>(n) * m / 2;
  if (!narrow) {
    const RowMatrix gram = q1 * q2.transpose();
    Solved s = solve(
        full_view(gram.data(), gram.cols(), n, m, 0, 0, on_frames),
        [&](int i0, int j0, int sn, int sm) {
          return full_view(gram.data(), gram.cols(), sn, sm, i0, j0, on_frames);
        },
        cost, options);
    return finish_elastic(std::move(s), norms1, norms2, n, m, options.keep_energy_field);
  }
  // A narrow window: compute G = q1 q2^T only where the DP reads it (linear memory).
  BandedMatrix band = banded_layout(options.window, options.neighbourhood, n, m, on_frames);
  band.data.resize(band.size());
  for (int r = 0; r < band.rows; ++r) {
    const int c0 = band.col_begin[r], width = band.col_end[r] - c0 + 1;
    Eigen::Map<Eigen::VectorXd>(band.data.data() + band.offset[r], width) =
        q2.middleRows(c0, width) * q1.row(r).transpose();
  }
  Solved s = solve(
      band_view(band, on_frames),
      [&](int i0, int j0, int sn, int sm) { return band_view(band, on_frames, i0, j0, sn, sm); },
      cost, options);
  return finish_elastic(std::move(s), norms1, norms2, n, m, options.keep_energy_field);
}

DpResult frame_cost_dp(const RowMatrix& cost, const DpOptions& options) {
  if (cost.rows() < 1 || cost.cols() < 1) {
    throw std::invalid_argument("frame_cost_dp: needs at least 2 frames on each side");
  }
  require_finite(cost, "frame_cost_dp: cost");
  if ((cost.array() < 0).any()) throw std::invalid_argument("frame_cost_dp: negative cost");
  const RowMatrix score = -cost;
  const int n = static_cast<int>(cost.rows()) + 1;
  const int m = static_cast<int>(cost.cols()) + 1;
  Solved s = solve(
      full_view(score.data(), score.cols(), n, m),
      [&](int i0, int j0, int sn, int sm) { return full_gram_view(score, i0, j0, sn, sm); },
      DpCost::Frame, options);
  return finish_frame(std::move(s), options.keep_energy_field, cost.mean());
}

DpResult internal::frame_cost_dp(const BandedMatrix& cost, const DpOptions& options) {
  if (cost.rows < 1 || cost.cols < 1 || cost.data.size() != cost.size()) {
    throw std::invalid_argument("frame_cost_dp: banded cost of the wrong size");
  }
  BandedMatrix score = cost;
  double total = 0.0;
  for (double& v : score.data) {
    if (!std::isfinite(v) || v < 0) {
      throw std::invalid_argument("frame_cost_dp: costs must be finite and >= 0");
    }
    total += v;
    v = -v;
  }
  Solved s = solve(
      band_view(score, false),
      [&](int i0, int j0, int sn, int sm) { return band_view(score, false, i0, j0, sn, sm); },
      DpCost::Frame, options);
  const double mean = score.data.empty() ? 0.0 : total / static_cast<double>(score.data.size());
  return finish_frame(std::move(s), options.keep_energy_field, mean);
}

}  // namespace motion_align
