#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <tuple>

#include "internal/banded.hpp"
#include "internal/cross.hpp"
#include "internal/stencil.hpp"
#include "motion_align/dp.hpp"

namespace ma = motion_align;

namespace {

constexpr double kEnergyTolerance = 1e-9;

ma::RowMatrix random_features(int rows, int dim, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ma::RowMatrix q(rows, dim);
  for (int i = 0; i < rows; ++i) {
    for (int c = 0; c < dim; ++c) q(i, c) = u(rng);
  }
  return q;
}

// Energy of a path computed independently of the DP's stencils: the integral of
// |q1(t) - sqrt(gamma') q2(gamma(t))|^2 over [0, 1], split at every breakpoint of q1, of q2 o
// gamma and of the path, where the integrand is constant.
double path_energy(const ma::RowMatrix& q1, const ma::RowMatrix& q2,
                   const std::vector<std::pair<int, int>>& path) {
  const double n1 = static_cast<double>(q1.rows());  // cells
  const double n2 = static_cast<double>(q2.rows());
  double energy = 0.0;
  for (std::size_t e = 1; e < path.size(); ++e) {
    const double t0 = path[e - 1].first / n1, t1 = path[e].first / n1;
    const double s0 = path[e - 1].second / n2, s1 = path[e].second / n2;
    const double slope = (s1 - s0) / (t1 - t0);
    std::vector<double> cuts{t0, t1};
    for (int k = path[e - 1].first; k <= path[e].first; ++k) cuts.push_back(k / n1);
    for (int l = path[e - 1].second; l <= path[e].second; ++l) {
      cuts.push_back(t0 + (l / n2 - s0) / slope);
    }
    std::sort(cuts.begin(), cuts.end());
    for (std::size_t c = 1; c < cuts.size(); ++c) {
      const double a = std::max(cuts[c - 1], t0), b = std::min(cuts[c], t1);
      if (b <= a + 1e-15) continue;
      const double mid = 0.5 * (a + b);
      const int k = std::min(static_cast<int>(mid * n1), static_cast<int>(n1) - 1);
      const double s = s0 + slope * (mid - t0);
      const int l = std::min(static_cast<int>(s * n2), static_cast<int>(n2) - 1);
      energy += (b - a) * (q1.row(k) - std::sqrt(slope) * q2.row(l)).squaredNorm();
    }
  }
  return energy;
}

// The same for features sampled at frames (rows of q1, q2) and linear in between: the integrand
// is quadratic between breakpoints, so Simpson's rule on each piece is exact.
double path_energy_on_frames(const ma::RowMatrix& q1, const ma::RowMatrix& q2,
                             const std::vector<std::pair<int, int>>& path) {
  const double n1 = static_cast<double>(q1.rows() - 1), n2 = static_cast<double>(q2.rows() - 1);
  auto at = [](const ma::RowMatrix& q, double x) {  // x in frames
    const int k = std::min(static_cast<int>(x), static_cast<int>(q.rows()) - 2);
    const double u = x - k;
    return Eigen::RowVectorXd((1 - u) * q.row(k) + u * q.row(k + 1));
  };
  double energy = 0.0;
  for (std::size_t e = 1; e < path.size(); ++e) {
    const double t0 = path[e - 1].first / n1, t1 = path[e].first / n1;
    const double s0 = path[e - 1].second / n2, s1 = path[e].second / n2;
    const double slope = (s1 - s0) / (t1 - t0);
    std::vector<double> cuts;
    for (int k = path[e - 1].first; k <= path[e].first; ++k) cuts.push_back(k / n1);
    for (int l = path[e - 1].second; l <= path[e].second; ++l) {
      cuts.push_back(t0 + (l / n2 - s0) / slope);
    }
    std::sort(cuts.begin(), cuts.end());
    auto f = [&](double t) {
      const double s = std::clamp(s0 + slope * (t - t0), 0.0, 1.0);
      return (at(q1, std::clamp(t, 0.0, 1.0) * n1) - std::sqrt(slope) * at(q2, s * n2))
          .squaredNorm();
    };
    for (std::size_t c = 1; c < cuts.size(); ++c) {
      const double a = std::max(cuts[c - 1], t0), b = std::min(cuts[c], t1);
      if (b <= a + 1e-15) continue;
      energy += (b - a) / 6.0 * (f(a) + 4.0 * f(0.5 * (a + b)) + f(b));
    }
  }
  return energy;
}

// Minimum energy over every path of the neighbourhood, by exhaustive enumeration.
template <typename Energy>
double brute_force(const ma::RowMatrix& q1, const ma::RowMatrix& q2, int size,
                   std::vector<std::pair<int, int>>* best_path, Energy&& path_energy, int n,
                   int m) {
  const auto slopes = ma::slope_neighbourhood(size);
  double best = std::numeric_limits<double>::infinity();
  std::vector<std::pair<int, int>> path{{0, 0}};
  std::function<void()> walk = [&]() {
    const auto [i, j] = path.back();
    if (i == n - 1 && j == m - 1) {
      const double e = path_energy(q1, q2, path);
      if (e < best) {
        best = e;
        *best_path = path;
      }
      return;
    }
    for (const auto& s : slopes) {
      if (i + s.a < n && j + s.b < m) {
        path.emplace_back(i + s.a, j + s.b);
        walk();
        path.pop_back();
      }
    }
  };
  walk();
  return best;
}

// The cells within `radius` target frames of the grid's diagonal.
ma::Window diagonal_band(int n, int m, int radius) {
  ma::Window w = ma::full_window(n, m);
  for (int i = 0; i < n; ++i) {
    const int centre = static_cast<int>(std::lround(i * (m - 1.0) / (n - 1)));
    w.lo[i] = std::max(0, centre - radius);
    w.hi[i] = std::min(m - 1, centre + radius);
  }
  return w;
}

}  // namespace

TEST(Dp, NeighbourhoodIsCoprimeWithDiagonalFirst) {
  const auto s = ma::slope_neighbourhood(7);
  EXPECT_EQ(s.size(), 35u);
  EXPECT_EQ(s[0].a, 1);
  EXPECT_EQ(s[0].b, 1);
  EXPECT_EQ(ma::slope_neighbourhood(1).size(), 1u);
  EXPECT_THROW(ma::slope_neighbourhood(0), std::invalid_argument);
  EXPECT_THROW(ma::slope_neighbourhood(17), std::invalid_argument);
}

TEST(Dp, StencilWeightsSumToSegmentLengthTimesRootSlope) {
  const int n = 11, m = 21;
  for (const auto& s : ma::slope_neighbourhood(7)) {
    double total = 0.0;
    const double h1 = 1.0 / (n - 1), h2 = 1.0 / (m - 1);
    for (const auto& t : ma::internal::slope_stencil(s, h1, h2)) total += t.weight;
    EXPECT_NEAR(total, s.a * h1 * std::sqrt((s.b * h2) / (s.a * h1)), 1e-12);
  }
}

double brute_force(const ma::RowMatrix& q1, const ma::RowMatrix& q2, int size,
                   std::vector<std::pair<int, int>>* best_path) {
  return brute_force(q1, q2, size, best_path, path_energy, static_cast<int>(q1.rows()) + 1,
                     static_cast<int>(q2.rows()) + 1);
}

TEST(Dp, FeaturesOnFramesMatchBruteForce) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 10; ++trial) {
    const int n = 4 + trial % 4, m = 4 + (trial / 2) % 5, size = 2 + trial % 3;
    const ma::RowMatrix q1 = random_features(n, 3, rng);
    const ma::RowMatrix q2 = random_features(m, 3, rng);
    std::vector<std::pair<int, int>> best_path;
    const double best = brute_force(q1, q2, size, &best_path, path_energy_on_frames, n, m);
    ma::DpOptions options;
    options.neighbourhood = size;
    ma::DpTerms terms;
    terms.features_on_frames = true;
    const ma::DpResult dp = ma::elastic_dp(q1, q2, options, terms);
    EXPECT_NEAR(dp.energy, best, kEnergyTolerance) << "trial " << trial;
    EXPECT_NEAR(path_energy_on_frames(q1, q2, dp.path), dp.energy, kEnergyTolerance);
    EXPECT_EQ(dp.path, best_path) << "trial " << trial;
  }
}

TEST(Dp, MatchesBruteForceOnSmallGrids) {
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 12; ++trial) {
    const int n = 4 + trial % 4;        // 4..7 frames
    const int m = 4 + (trial / 2) % 5;  // 4..8 frames
    const int size = 2 + trial % 3;     // neighbourhoods 2..4
    const ma::RowMatrix q1 = random_features(n - 1, 3, rng);
    const ma::RowMatrix q2 = random_features(m - 1, 3, rng);
    std::vector<std::pair<int, int>> best_path;
    const double best = brute_force(q1, q2, size, &best_path);
    ma::DpOptions options;
    options.neighbourhood = size;
    const ma::DpResult dp = ma::elastic_dp(q1, q2, options);
    EXPECT_NEAR(dp.energy, best, kEnergyTolerance) << "trial " << trial;
    EXPECT_NEAR(path_energy(q1, q2, dp.path), dp.energy, kEnergyTolerance);
    EXPECT_EQ(dp.path, best_path) << "trial " << trial;
  }
}

// The least energy into every cell of `window`, cell by cell over the grid, each step's energy
// from path_energy (not the DP's stencils): a reference for grids too wide to enumerate.
double reference_dp(const ma::RowMatrix& q1, const ma::RowMatrix& q2, int size,
                    const ma::Window& window) {
  const int n = static_cast<int>(q1.rows()) + 1, m = static_cast<int>(q2.rows()) + 1;
  const auto slopes = ma::slope_neighbourhood(size);
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> best(static_cast<std::size_t>(n) * m, inf);
  best[0] = 0.0;
  for (int i = 1; i < n; ++i) {
    for (int j = window.lo[i]; j <= window.hi[i]; ++j) {
      for (const auto& s : slopes) {
        const int k = i - s.a, l = j - s.b;
        if (k < 0 || l < window.lo[k] || l > window.hi[k]) continue;
        const double from = best[static_cast<std::size_t>(k) * m + l];
        if (from == inf) continue;
        const double e = from + path_energy(q1, q2, {{k, l}, {i, j}});
        best[static_cast<std::size_t>(i) * m + j] =
            std::min(best[static_cast<std::size_t>(i) * m + j], e);
      }
    }
  }
  return best.back();
}

// Grids wide enough for every part of a row's sweep (the blocks of each width, the columns only
// some slopes reach, the last block that ends on the row's last column), full and banded, on
// every instruction set this CPU runs: the least energy of a cell-by-cell reference.
TEST(Dp, MatchesACellByCellReferenceOnWideGrids) {
  std::mt19937_64 rng(8);
  const std::string baseline = ma::dp_instruction_set();
  for (const auto& [n, m, radius] :
       {std::tuple{10, 14, -1}, std::tuple{24, 41, -1}, std::tuple{41, 24, -1},
        std::tuple{71, 76, -1}, std::tuple{60, 90, 6}, std::tuple{90, 60, 13}}) {
    const ma::RowMatrix q1 = random_features(n - 1, 3, rng);
    const ma::RowMatrix q2 = random_features(m - 1, 3, rng);
    ma::DpOptions o;
    if (radius > 0) o.window = diagonal_band(n, m, radius);
    const ma::Window window = radius > 0 ? o.window : ma::full_window(n, m);
    const double want = reference_dp(q1, q2, o.neighbourhood, window);
    for (const char* isa : {"default", "avx2", "avx512"}) {
      try {
        ma::set_dp_instruction_set(isa);
      } catch (const std::invalid_argument&) {
        continue;  // this CPU does not run it
      }
      const ma::DpResult dp = ma::elastic_dp(q1, q2, o);
      EXPECT_NEAR(dp.energy, want, kEnergyTolerance) << n << " x " << m << " on " << isa;
      EXPECT_NEAR(path_energy(q1, q2, dp.path), dp.energy, kEnergyTolerance);
    }
  }
  ma::set_dp_instruction_set(baseline);
}

// Bands from 1 to 20 frames either side, narrower and wider than a vector: the columns only some
// slopes reach (the whole row in the narrowest) run in masked blocks on AVX2 and AVX-512; every
// variant gives the baseline's energy and path bit for bit, with a slope penalty and free ends.
TEST(Dp, NarrowBandsGiveTheSameBitsOnEveryInstructionSet) {
  std::mt19937_64 rng(11);
  const ma::RowMatrix q1 = random_features(89, 3, rng);
  const ma::RowMatrix q2 = random_features(109, 3, rng);
  const std::string baseline = ma::dp_instruction_set();
  int compared = 0;
  for (int radius : {1, 2, 3, 4, 5, 7, 9, 12, 20}) {
    ma::DpOptions o;
    o.window = diagonal_band(90, 110, radius);
    std::vector<ma::DpTerms> terms(3);
    terms[1].slope_penalty = 0.3;
    terms[2].free_target_start = terms[2].free_target_end = true;
    terms[2].free_end_weight = 0.2;
    for (const ma::DpTerms& t : terms) {
      ma::set_dp_instruction_set("default");
      const ma::DpResult want = ma::elastic_dp(q1, q2, o, t);
      for (const char* isa : {"avx2", "avx512"}) {
        try {
          ma::set_dp_instruction_set(isa);
        } catch (const std::invalid_argument&) {
          continue;  // this CPU does not run it
        }
        const ma::DpResult got = ma::elastic_dp(q1, q2, o, t);
        EXPECT_EQ(got.energy, want.energy) << isa << " radius " << radius;  // bit for bit
        EXPECT_EQ(got.path, want.path) << isa << " radius " << radius;
        ++compared;
      }
    }
  }
  ma::set_dp_instruction_set(baseline);
  RecordProperty("variants_compared", compared);
}

// The DP's scores, q1 q2^T: Eigen's product within rounding, the same bits on every instruction
// set, and a band's rows (cross_row) the same bits as the whole matrix's, on sizes that are no
// multiple of the vectors, tiles or panels.
TEST(Dp, CrossProductsGiveTheSameBitsEverywhere) {
  constexpr double kRounding = 1e-12;
  std::mt19937_64 rng(12);
  const std::string baseline = ma::dp_instruction_set();
  for (const auto& [n, m, d] : {std::tuple{1, 1, 1}, std::tuple{5, 3, 2}, std::tuple{37, 301, 30},
                                std::tuple{130, 17, 93}, std::tuple{403, 350, 31}}) {
    const ma::RowMatrix a = random_features(n, d, rng);
    const ma::RowMatrix b = random_features(m, d, rng);
    ma::set_dp_instruction_set("default");
    const ma::RowMatrix want = ma::internal::cross_products(a, b);
    const ma::RowMatrix eigen = a * b.transpose();
    EXPECT_LE((want - eigen).cwiseAbs().maxCoeff(),
              kRounding * (1.0 + eigen.cwiseAbs().maxCoeff()));
    for (const char* isa : {"default", "avx2", "avx512"}) {
      try {
        ma::set_dp_instruction_set(isa);
      } catch (const std::invalid_argument&) {
        continue;  // this CPU does not run it
      }
      EXPECT_EQ(ma::internal::cross_products(a, b), want) << isa << " " << n << " x " << m;
      EXPECT_EQ(ma::internal::cross_products(a, b, 2), want) << isa << " on two threads";
      const ma::RowMatrix bt = b.transpose();
      for (int r = 0; r < n; ++r) {
        const int c0 = r % m, width = m - c0;
        std::vector<double> row(width);
        ma::internal::cross_row(a, r, bt, c0, width, row.data());
        for (int c = 0; c < width; ++c) ASSERT_EQ(row[c], want(r, c0 + c)) << isa << " row " << r;
      }
    }
  }
  ma::set_dp_instruction_set(baseline);
  EXPECT_THROW(ma::internal::cross_products(ma::RowMatrix(3, 2), ma::RowMatrix(3, 3)),
               std::invalid_argument);
}

TEST(Dp, IdentityIsOptimalForEqualFeatures) {
  std::mt19937_64 rng(7);
  const ma::RowMatrix q = random_features(30, 3, rng);
  const ma::DpResult dp = ma::elastic_dp(q, q);
  EXPECT_NEAR(dp.energy, 0.0, 1e-12);
  for (int k = 0; k <= 30; ++k) EXPECT_EQ(dp.warp.samples()[k], k);
}

TEST(Dp, WindowRestrictsThePathAndCountsCells) {
  std::mt19937_64 rng(3);
  const int n = 20, m = 25;
  const ma::RowMatrix q1 = random_features(n - 1, 3, rng);
  const ma::RowMatrix q2 = random_features(m - 1, 3, rng);
  ma::DpOptions options;
  options.window = diagonal_band(n, m, 2);
  const ma::DpResult banded = ma::elastic_dp(q1, q2, options);
  for (const auto& [i, j] : banded.path) {
    EXPECT_GE(j, options.window.lo[i]);
    EXPECT_LE(j, options.window.hi[i]);
  }
  const ma::DpResult full = ma::elastic_dp(q1, q2);
  EXPECT_LT(banded.cells, full.cells);
  EXPECT_GE(banded.energy, full.energy - 1e-12);
  ma::DpOptions bad;
  bad.window = ma::full_window(n, m);
  bad.window.lo[0] = 1;
  EXPECT_THROW(ma::elastic_dp(q1, q2, bad), std::invalid_argument);
}

TEST(Dp, RejectsBadInput) {
  ma::RowMatrix a = ma::RowMatrix::Ones(5, 3), b = ma::RowMatrix::Ones(5, 2);
  EXPECT_THROW(ma::elastic_dp(a, b), std::invalid_argument);
  b = ma::RowMatrix::Ones(5, 3);
  b(2, 1) = NAN;
  EXPECT_THROW(ma::elastic_dp(a, b), std::invalid_argument);
  // Frame counts whose ratio exceeds the neighbourhood have no path.
  ma::DpOptions o;
  o.neighbourhood = 2;
  EXPECT_THROW(ma::elastic_dp(ma::RowMatrix::Ones(2, 3), ma::RowMatrix::Ones(20, 3), o),
               std::invalid_argument);
}

TEST(Dp, BandedScoresGiveTheSameResultAsTheFullMatrix) {
  std::mt19937_64 rng(11);
  const int n = 60, m = 70;
  const ma::RowMatrix q1 = random_features(n - 1, 3, rng);
  const ma::RowMatrix q2 = random_features(m - 1, 3, rng);
  ma::DpOptions options;
  options.window = diagonal_band(n, m, 6);
  const ma::DpResult banded = ma::elastic_dp(q1, q2, options);  // narrow: banded G
  const ma::RowMatrix gram = q1 * q2.transpose();
  const ma::DpResult full =
      ma::elastic_dp_gram(gram, q1.rowwise().squaredNorm(), q2.rowwise().squaredNorm(), options);
  EXPECT_EQ(banded.path, full.path);
  EXPECT_NEAR(banded.energy, full.energy, 1e-12);
  const ma::internal::BandedMatrix layout = ma::internal::banded_layout(options.window, 7, n, m);
  EXPECT_LT(layout.size(), static_cast<std::size_t>((n - 1) * (m - 1)) / 2);
}

TEST(Dp, FreeTargetEndsFindTheSegment) {
  // The reference's features are target intervals 30..89: with free target ends and the
  // weight of the best ratio, the path matches exactly those frames.
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  ma::RowMatrix q2(150, 3);
  for (Eigen::Index k = 0; k < q2.rows(); ++k) q2.row(k) << noise(rng), noise(rng), noise(rng);
  // As SRVTs of the segment would be: on the reference's own time, scaled by sqrt(gamma').
  const ma::RowMatrix q1 = std::sqrt(60.0 / 149.0) * q2.middleRows(30, 60);
  ma::DpOptions o;
  ma::DpTerms t;
  t.free_target_start = t.free_target_end = true;
  ma::DpResult r;
  double tau = 0.0;
  for (int round = 0; round < 20; ++round) {
    t.free_end_weight = tau;
    r = ma::elastic_dp(q1, q2, o, t);
    const double next = 0.5 * (r.energy_scale - r.energy) / r.energy_scale;
    if (next <= tau + 1e-12) break;
    tau = next;
  }
  EXPECT_EQ(r.target_range, std::make_pair(30, 90));
  EXPECT_EQ(r.reference_range, std::make_pair(0, 60));
  EXPECT_LT(r.energy, 1e-4 * r.energy_scale);  // identical features: no energy left
  EXPECT_EQ(r.warp.target_frames(), 61);
  o.anchors = {{10.0, 40.0}};
  EXPECT_THROW(ma::elastic_dp(q1, q2, o, t), std::invalid_argument);
  o.anchors.clear();
  // A frame cost with free target ends: zero on the segment's diagonal, a small reward for the
  // matched length: the path runs along the segment.
  ma::RowMatrix cost(60, 149);
  for (Eigen::Index k = 0; k < cost.rows(); ++k) {
    for (Eigen::Index l = 0; l < cost.cols(); ++l) {
      cost(k, l) = (q2.row(30 + k) - q2.row(l)).squaredNorm();
    }
  }
  t.free_end_weight = 0.01 * cost.mean();
  const ma::DpResult f = ma::frame_cost_dp(cost, o, t);
  EXPECT_EQ(f.target_range, std::make_pair(30, 90));
  EXPECT_EQ(f.reference_range, std::make_pair(0, 60));
  EXPECT_LT(f.energy, 1e-12);
}

TEST(Dp, FreeEndsSlopePenaltyKeepsTheOwnRate) {
  // The segment plays at the reference's rate (one target frame per reference frame). With a
  // slope penalty against the linear warp over the whole grid (150 / 61: 2.5 target frames per
  // reference frame) the path is pulled to a longer match; against the rate 1 it is not.
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  ma::RowMatrix q2(150, 3);
  for (Eigen::Index k = 0; k < q2.rows(); ++k) q2.row(k) << noise(rng), noise(rng), noise(rng);
  const ma::RowMatrix q1 = std::sqrt(60.0 / 149.0) * q2.middleRows(30, 60);
  ma::DpTerms t;
  t.free_target_start = t.free_target_end = true;
  t.free_end_weight = 0.2;
  t.slope_penalty = 5.0;
  const ma::DpResult pulled = ma::elastic_dp(q1, q2, {}, t);
  t.prior_rate = 1.0;
  const ma::DpResult own = ma::elastic_dp(q1, q2, {}, t);
  EXPECT_EQ(own.target_range, std::make_pair(30, 90));
  EXPECT_GT(pulled.target_range.second - pulled.target_range.first, 60);
  EXPECT_LT(own.regularization, pulled.regularization);
  t.prior_rate = -1.0;
  EXPECT_THROW(ma::elastic_dp(q1, q2, {}, t), std::invalid_argument);
}

// Sync points (DpOptions::anchor_tolerances): on random grids and random point sets, the path
// has a node on each point's reference frame within its tolerance (hard points: within 0.5
// target frames), with and without a slope penalty, on frame costs as on elastic features.
TEST(Dp, SyncPointsAreKeptWithinTheirTolerance) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 30 + static_cast<int>(unit(rng) * 60), m = 30 + static_cast<int>(unit(rng) * 60);
    const ma::RowMatrix q1 = random_features(n - 1, 3, rng), q2 = random_features(m - 1, 3, rng);
    ma::DpOptions o;
    ma::DpTerms terms;
    terms.slope_penalty = trial % 2 ? 0.0 : 0.05;
    // Points on a random increasing warp with slopes well inside [1/7, 7].
    const int count = 1 + trial % 4;
    double t = 0.0;
    std::vector<double> rows, targets;
    for (int k = 0; k < count; ++k) {
      const double ref = (k + 1.0) * (n - 1) / (count + 1) + (unit(rng) - 0.5) * 2.0;
      rows.push_back(std::round(ref));
      t = (m - 1.0) * rows.back() / (n - 1) + (unit(rng) - 0.5) * 0.1 * (m - 1);
      targets.push_back(std::clamp(t, 2.0, m - 3.0));
    }
    for (int k = 0; k < count; ++k) {
      o.anchors.emplace_back(rows[k], targets[k]);
      o.anchor_tolerances.push_back(unit(rng) < 0.5 ? 0.0 : std::floor(unit(rng) * 4.0));
    }
    ma::DpResult r;
    try {
      r = trial % 3 ? ma::elastic_dp(q1, q2, o, terms)
                    : ma::frame_cost_dp((q1 * q2.transpose()).array().abs().matrix(), o, terms);
    } catch (const std::invalid_argument&) {
      continue;  // points drawn out of order or out of reach: refused (checked below)
    }
    for (int k = 0; k < count; ++k) {
      const double at = r.warp(rows[k]);
      const double allowed = o.anchor_tolerances[k] == 0 ? 0.5 : o.anchor_tolerances[k];
      EXPECT_LE(std::abs(at - targets[k]), allowed + 1e-9)
          << "trial " << trial << " point " << k << " (" << rows[k] << ", " << targets[k] << " +-"
          << o.anchor_tolerances[k] << ")";
      const bool node = std::any_of(r.path.begin(), r.path.end(),
                                    [&](const auto& p) { return p.first == rows[k]; });
      EXPECT_TRUE(node) << "trial " << trial << ": no node on reference frame " << rows[k];
    }
    ++checked;
  }
  EXPECT_GE(checked, 40);
}

TEST(Dp, SyncPointsRefusedAreNamed) {
  std::mt19937_64 rng(3);
  const ma::RowMatrix q1 = random_features(59, 3, rng), q2 = random_features(49, 3, rng);
  auto message = [&](std::vector<std::pair<double, double>> anchors,
                     std::vector<double> tolerances) -> std::string {
    ma::DpOptions o;
    o.anchors = std::move(anchors);
    o.anchor_tolerances = std::move(tolerances);
    try {
      ma::elastic_dp(q1, q2, o);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message({{30, 25}, {20, 30}}, {0, 0})
                .find("sync point 1 (reference frame 20, target "
                      "frame 30) is out of order"),
            std::string::npos);
  EXPECT_NE(message({{30, 25}, {31, 40}}, {0, 2})
                .find("sync point 1 (reference frame 31, target "
                      "frame 40 +-2) cannot be reached from sync "
                      "point 0"),
            std::string::npos);
  EXPECT_NE(message({{58.6, 25}}, {0})
                .find("sync point 0 (reference frame 58.6, target frame 25) "
                      "must lie strictly inside"),
            std::string::npos);
  EXPECT_NE(message({{30, 25}}, {-1}).find("sync point 0"), std::string::npos);
  EXPECT_NE(message({{30, 25}}, {0, 1}).find("one tolerance per anchor"), std::string::npos);
  EXPECT_EQ(message({{30, 25}, {40, 30}}, {0, 3}), "");
}

// The kernel's inner loop is built for AVX-512, AVX2 and the baseline (internal/sweep.hpp): each
// variant this CPU runs gives the baseline's scores bit for bit, on elastic and frame-cost DPs,
// with free ends, a slope penalty, a window, sync points and widths that are not a multiple of
// the vector width.
TEST(Dp, EveryInstructionSetGivesTheSameBits) {
  struct Case {
    ma::DpResult elastic, free, penalised, corridor, anchored, frame;
  };
  auto solve = [&](std::uint64_t seed) {
    std::mt19937_64 local(seed);
    const ma::RowMatrix q1 = random_features(61, 3, local);
    const ma::RowMatrix q2 = random_features(77, 3, local);
    ma::DpOptions o;
    ma::DpTerms t;
    Case c;
    c.elastic = ma::elastic_dp(q1, q2, o, t);
    t.free_target_start = t.free_target_end = true;
    t.free_end_weight = 0.2;
    c.free = ma::elastic_dp(q1, q2, o, t);
    t = {};
    t.slope_penalty = 0.5;
    c.penalised = ma::elastic_dp(q1, q2, o, t);
    o.anchors = {{20.0, 30.0}};
    c.corridor = ma::elastic_dp(q1, q2, o, {});  // keyframe anchors: a corridor window
    o.anchor_tolerances = {2.0};
    c.anchored = ma::elastic_dp(q1, q2, o, {});
    ma::RowMatrix cost = (q1 * q2.transpose()).array().abs();
    c.frame = ma::frame_cost_dp(cost, {}, {});
    return c;
  };
  const std::string baseline = ma::dp_instruction_set();
  ma::set_dp_instruction_set("default");
  std::vector<Case> expected;
  for (std::uint64_t seed = 0; seed < 4; ++seed) expected.push_back(solve(seed));
  int compared = 0;
  for (const char* isa : {"avx2", "avx512"}) {
    try {
      ma::set_dp_instruction_set(isa);
    } catch (const std::invalid_argument&) {
      continue;  // this CPU does not run it
    }
    EXPECT_EQ(ma::dp_instruction_set(), isa);
    for (std::uint64_t seed = 0; seed < 4; ++seed) {
      const Case got = solve(seed);
      const Case& want = expected[seed];
      for (auto [g, w] : {std::pair{&got.elastic, &want.elastic},
                          {&got.free, &want.free},
                          {&got.penalised, &want.penalised},
                          {&got.corridor, &want.corridor},
                          {&got.anchored, &want.anchored},
                          {&got.frame, &want.frame}}) {
        EXPECT_EQ(g->energy, w->energy) << isa << " seed " << seed;  // bit for bit
        EXPECT_EQ(g->regularization, w->regularization) << isa << " seed " << seed;
        EXPECT_EQ(g->path, w->path) << isa << " seed " << seed;
      }
      ++compared;
    }
  }
  ma::set_dp_instruction_set("");
  EXPECT_EQ(ma::dp_instruction_set(), baseline);
  EXPECT_THROW(ma::set_dp_instruction_set("sse9"), std::invalid_argument);
  RecordProperty("instruction_sets_compared", compared);
}

// Features or a cross-Gram matrix with a non-finite value anywhere (the last row, the middle,
// a corner) are refused with the problem named, never run.
TEST(Dp, NonFiniteInputsAreRefused) {
  std::mt19937_64 local(11);
  const ma::RowMatrix q1 = random_features(40, 3, local);
  const ma::RowMatrix q2 = random_features(50, 3, local);
  for (auto [r, c] : {std::pair{39, 2}, {20, 1}, {0, 0}}) {
    ma::RowMatrix bad = q1;
    bad(r, c) = std::numeric_limits<double>::quiet_NaN();
    try {
      ma::elastic_dp(bad, q2);
      ADD_FAILURE() << "NaN at " << r << ", " << c << " ran";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
    }
  }
  ma::RowMatrix gram = q1 * q2.transpose();
  gram(39, 0) = std::numeric_limits<double>::infinity();
  const Eigen::VectorXd n1 = q1.rowwise().squaredNorm(), n2 = q2.rowwise().squaredNorm();
  EXPECT_THROW(ma::elastic_dp_gram(gram, n1, n2), std::invalid_argument);
  gram(39, 0) = 0.0;
  EXPECT_NO_THROW(ma::elastic_dp_gram(gram, n1, n2));
}

// A full window of at least 250,000 cells runs on two threads (the left columns ahead of the
// right): the same energy, path and energy field bit for bit as on one, with free ends and a
// slope penalty too; an odd width puts the split off the middle of a vector block.
TEST(Dp, TwoThreadsOnOneGridGiveTheSameBits) {
  std::mt19937_64 local(5);
  const ma::RowMatrix q1 = random_features(601, 3, local);
  const ma::RowMatrix q2 = random_features(517, 3, local);
  for (int variant = 0; variant < 3; ++variant) {
    ma::DpOptions o;
    o.keep_energy_field = variant != 1;  // free ends keep no field
    ma::DpTerms t;
    if (variant == 1) {
      t.free_target_start = t.free_target_end = t.free_reference_end = true;
      t.free_end_weight = 0.2;
    }
    if (variant == 2) t.slope_penalty = 0.5;
    o.threads = 1;
    const ma::DpResult one = ma::elastic_dp(q1, q2, o, t);
    o.threads = 2;
    const ma::DpResult two = ma::elastic_dp(q1, q2, o, t);
    EXPECT_EQ(one.energy, two.energy) << "variant " << variant;
    EXPECT_EQ(one.path, two.path) << "variant " << variant;
    EXPECT_EQ(one.cells, two.cells);
    ASSERT_EQ(one.energy_field.size(), two.energy_field.size());
    if (one.energy_field.size() > 0) {  // an empty field's data() is null: nothing to compare
      EXPECT_EQ(std::memcmp(one.energy_field.data(), two.energy_field.data(),
                            sizeof(double) * one.energy_field.size()),
                0)
          << "variant " << variant;  // bit for bit, NaN outside the reachable cells included
    }
  }
}
