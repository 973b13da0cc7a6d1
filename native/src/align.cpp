// align(): how the joints correspond, then keyframes, features, anchors, the DP and the
// combination over joints.
#include "motion_align/align.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <unordered_set>

#include "internal/anchors.hpp"
#include "internal/banded.hpp"
#include "internal/coarse_to_fine.hpp"
#include "internal/joint_pairs.hpp"
#include "internal/joint_sets.hpp"
#include "internal/median.hpp"
#include "internal/parallel.hpp"

namespace motion_align {

Match resolved_match(const Motion& reference, const Motion& target, const AlignOptions& options) {
  if (options.match != Match::Auto) return options.match;
  const bool named = !reference.joint_names.empty() && !target.joint_names.empty();
  if (!named) {
    const bool tree = !reference.parents.empty() && !target.parents.empty();
    return reference.joints() == target.joints() || !tree ? Match::Names : Match::Canonical;
  }
  const std::vector<std::string>& wanted =
      options.joints.empty() ? reference.joint_names : options.joints;
  std::unordered_set<std::string> ref(reference.joint_names.begin(), reference.joint_names.end());
  std::unordered_set<std::string> tgt(target.joint_names.begin(), target.joint_names.end());
  const bool shared = std::all_of(wanted.begin(), wanted.end(), [&](const std::string& n) {
    return ref.count(n) > 0 && tgt.count(n) > 0;
  });
  return shared ? Match::Names : Match::Canonical;
}

namespace {

using internal::joint_label;
using internal::JointPairs;

// A motion whose joints all stand still has no timing to align (its velocity features vanish).
void require_motion(const Motion& m, const char* what) {
  const auto& p = m.positions;
  const double extent = (p.colwise().maxCoeff() - p.colwise().minCoeff()).maxCoeff();
  const double scale = p.cwiseAbs().maxCoeff();
  if (!(extent > 1e-12 * (1.0 + scale))) {
    throw std::invalid_argument(std::string(what) +
                                ": no joint moves over its frames, so there is no timing to "
                                "align");
  }
}

void set_joints_used(AlignResult& result, const Motion& reference, const Motion& target,
                     const JointPairs& pairs) {
  result.joints_used = pairs.names;
  for (int j : pairs.reference) result.reference_joints.push_back(joint_label(reference, j));
  for (int j : pairs.target) result.target_joints.push_back(joint_label(target, j));
}

// What the DPs of one alignment read: the frame costs' joints (gram) or the features on frame
// intervals (the elastic methods).
struct Problem {
  JointPairs pairs;
  Motion gram_a, gram_b;
  RowMatrix q1, q2;
};

Problem method_problem(const Motion& reference, const Motion& target, const AlignOptions& options) {
  Problem p;
  if (options.method == Method::Gram) {
    const std::vector<std::string> active = options.joints.empty() && !reference.joint_names.empty()
                                                ? internal::default_gram_joints(reference)
                                                : options.joints;
    p.pairs = internal::resolve_joints(reference, target, active);
    p.gram_a = select_joints(reference, p.pairs.reference);
    p.gram_b = select_joints(target, p.pairs.target);
    return p;
  }
  p.pairs = internal::resolve_joints(reference, target, options.joints);
  auto features = [&](const Motion& m) {
    if (options.method == Method::SrvtR3) return srvt_r3(m, options.srvt);
    if (options.method == Method::MovingFrames) return moving_frames(m, options.moving);
    return srvt_s2(m, options.srvt);
  };
  p.q1 = features(select_joints(reference, p.pairs.reference));
  p.q2 = features(select_joints(target, p.pairs.target));
  return p;
}

// The anchor check's coarse DP of the problem: block-averaged features, or the Gram costs of
// the resampled motions.
internal::CoarseDp coarse_dp_of(const Problem& p, const AlignOptions& options, int n, int m) {
  DpOptions o;
  o.neighbourhood = options.dp.neighbourhood;
  o.keep_energy_field = true;
  const int nc = internal::anchor_check_frames(n), mc = internal::anchor_check_frames(m);
  if (options.method == Method::Gram) {
    const RowMatrix costs = gram_frame_costs(reparameterize(p.gram_a, Warp::linear(nc, n)),
                                             reparameterize(p.gram_b, Warp::linear(mc, m)));
    return [costs, o](bool reversed) {
      return frame_cost_dp(reversed ? RowMatrix(costs.reverse()) : costs, o);
    };
  }
  const RowMatrix c1 = internal::coarse_rows(p.q1, nc), c2 = internal::coarse_rows(p.q2, mc);
  return [c1, c2, o](bool reversed) {
    return reversed ? elastic_dp(c1.colwise().reverse(), c2.colwise().reverse(), o)
                    : elastic_dp(c1, c2, o);
  };
}

// The DPs of the method: one (gram, stacked) or one per joint.
std::vector<DpResult> solve(const Problem& p, const AlignOptions& options, const DpOptions& dp,
                            int n, int m) {
  std::vector<DpResult> out;
  const std::int64_t grid = static_cast<std::int64_t>(n) * m;
  if (options.method == Method::Gram) {
    if (!dp.window.lo.empty() && window_cells(dp.window) < grid / 2) {
      internal::BandedMatrix costs = internal::banded_layout(dp.window, dp.neighbourhood, n, m);
      internal::gram_frame_costs(p.gram_a, p.gram_b, costs);
      out.push_back(internal::frame_cost_dp(costs, dp));
    } else {
      out.push_back(frame_cost_dp(gram_frame_costs(p.gram_a, p.gram_b), dp));
    }
  } else if (options.combine == Combine::Stacked) {
    out.push_back(elastic_dp(p.q1, p.q2, dp));
  } else {
    const int joints = static_cast<int>(p.pairs.names.size());
    out.resize(joints);
    DpOptions joint_dp = dp;
    joint_dp.threads = 1;  // parallel over joints instead
    joint_dp.keep_energy_field = false;
    internal::parallel_for(joints, dp.threads, [&](int j) {
      out[j] = elastic_dp(p.q1.middleCols(3 * j, 3), p.q2.middleCols(3 * j, 3), joint_dp);
    });
  }
  return out;
}

// The result of the DPs: the single DP's, or the per-joint warps combined (joints that barely
// move carry no timing information and are left out).
void combine_results(std::vector<DpResult>& solved, const Problem& p, const AlignOptions& options,
                     int n, int m, AlignResult& result) {
  if (options.method == Method::Gram || options.combine == Combine::Stacked) {
    DpResult& r = solved.front();
    result.warp = r.warp;
    result.energy = r.energy;
    result.energy_scale = r.energy_scale;
    result.cells += r.cells;
    result.energy_field = std::move(r.energy_field);
    return;
  }
  const int joints = static_cast<int>(solved.size());
  std::vector<double> weight(joints);
  for (int j = 0; j < joints; ++j) {
    const auto a = p.q1.middleCols(3 * j, 3), b = p.q2.middleCols(3 * j, 3);
    weight[j] = std::sqrt(a.squaredNorm() / a.rows() * b.squaredNorm() / b.rows());
  }
  const double max_weight = *std::max_element(weight.begin(), weight.end());
  std::vector<Warp> warps;
  std::vector<double> kept_weights;
  for (int j = 0; j < joints; ++j) {
    result.energy += solved[j].energy;
    result.energy_scale += solved[j].energy_scale;
    result.cells += solved[j].cells;
    result.joint_warps.push_back(solved[j].warp);
    if (weight[j] > 1e-6 * max_weight) {
      warps.push_back(solved[j].warp);
      kept_weights.push_back(weight[j]);
    }
  }
  result.warp =
      warps.empty() ? Warp::linear(n, m) : combine_warps(warps, options.combine, kept_weights);
}

AlignResult align_ctw(const Motion& reference, const Motion& target, const AlignOptions& options);
AlignResult align_free(const Motion& reference, const Motion& target, const AlignOptions& options);

bool frees_start(Ends e) {
  return e == Ends::FreeStart || e == Ends::Free;
}
bool frees_end(Ends e) {
  return e == Ends::FreeEnd || e == Ends::Free;
}

AlignResult align_matched(const Motion& reference, const Motion& target,
                          const AlignOptions& options) {
  if (options.ends != Ends::Pinned || options.reference_ends != Ends::Pinned) {
    return align_free(reference, target, options);
  }
  if (options.method == Method::Ctw) return align_ctw(reference, target, options);
  // Both motions were validated by align() (align_canonical builds valid ones from them).
  require_motion(reference, "reference");
  require_motion(target, "target");
  const int n = reference.frames();
  const int m = target.frames();
  if (!options.dp.window.lo.empty() || !options.dp.window.hi.empty()) {
    validate_window(options.dp.window, n, m);
  }
  AlignResult result;
  DpOptions dp = options.dp;

  // Keyframes: the keyframe method's knots, or the anchored DP's candidate anchors.
  std::vector<KeyframePair> matched;
  if ((options.method == Method::Keyframes || options.anchored) && dp.anchors.empty()) {
    matched = keyframe_correspondences(reference, target, options, &result.keyframe_joints);
    for (const KeyframePair& k : matched) {
      result.keyframes.emplace_back(k.reference, k.target);
      result.keyframe_confidence.push_back(k.confidence);
    }
  }
  if (options.method == Method::Keyframes) {
    result.warp = keyframe_warp(result.keyframes, n, m);
    result.joints_used = result.keyframe_joints;
    result.reference_joints = result.target_joints = result.keyframe_joints;
    return result;
  }

  // Anchors: explicit ones as given (nodes of the path); keyframes checked (bounding the
  // corridor only) or, without anchor_checks, every reachable one a node (the paper's).
  const Problem problem = method_problem(reference, target, options);
  set_joints_used(result, reference, target, problem.pairs);
  const bool keyframe_anchors = options.anchored && dp.anchors.empty();
  const bool check_anchors = keyframe_anchors && options.anchor_checks;
  if (!dp.anchors.empty()) {
    result.keyframes = dp.anchors;
    result.keyframe_confidence.assign(dp.anchors.size(), 1.0);
  } else if (check_anchors) {
    dp.anchors = internal::checked_anchors(n, m, options, matched,
                                           coarse_dp_of(problem, options, n, m), &result);
    dp.anchor_nodes = false;
    result.keyframes = dp.anchors;
  } else if (keyframe_anchors) {
    dp.anchors = internal::feasible_anchors(result.keyframes, n, m, dp.neighbourhood);
    result.keyframes = dp.anchors;
    result.keyframe_confidence.assign(dp.anchors.size(), 1.0);
  }

  // Long clips: solve at half resolution first, then exactly inside a band around that path.
  const std::int64_t grid = static_cast<std::int64_t>(n) * m;
  const bool user_window = !dp.window.lo.empty();
  const bool too_big =
      grid > options.coarse_to_fine_cells ||
      internal::dp_bytes(n, m, grid, options) > options.max_memory_mb * 1024 * 1024;
  const bool coarse = !user_window && n >= 8 && m >= 8 &&
                      (options.coarse_to_fine == CoarseToFine::On ||
                       (options.coarse_to_fine == CoarseToFine::Auto && too_big));
  if (coarse) {
    AlignOptions anchored_as_here = options;  // the half-resolution DP keeps these anchors
    anchored_as_here.anchored = false;
    anchored_as_here.dp.anchors = dp.anchors;
    anchored_as_here.dp.anchor_nodes = dp.anchor_nodes;
    dp.window = internal::coarse_window(reference, target, anchored_as_here, &result);
  } else {
    internal::check_memory(n, m, options, user_window ? window_cells(dp.window) : grid);
  }

  std::vector<DpResult> solved = solve(problem, options, dp, n, m);
  // Checked anchors only bound the corridor: where the best path inside it runs along its edge,
  // the corridor, not the motion, decided the path there; the anchor nearest goes and the DP
  // runs again.
  if (check_anchors && !coarse && !user_window) {
    while (!dp.anchors.empty()) {
      int row = -1;
      for (const DpResult& r : solved) {
        if (row < 0) row = internal::window_edge_row(r, m);
      }
      if (row < 0) break;
      std::size_t nearest = 0;
      for (std::size_t a = 1; a < dp.anchors.size(); ++a) {
        if (std::abs(dp.anchors[a].first - row) < std::abs(dp.anchors[nearest].first - row)) {
          nearest = a;
        }
      }
      result.dropped_anchors.push_back({dp.anchors[nearest].first, dp.anchors[nearest].second,
                                        result.keyframe_confidence[nearest], "corridor", 0.0});
      dp.anchors.erase(dp.anchors.begin() + static_cast<long>(nearest));
      result.keyframe_confidence.erase(result.keyframe_confidence.begin() +
                                       static_cast<long>(nearest));
      for (const DpResult& r : solved) result.cells += r.cells;  // the discarded DP's work
      solved = solve(problem, options, dp, n, m);
    }
    result.keyframes = dp.anchors;
  }
  combine_results(solved, problem, options, n, m, result);
  return result;
}

// The columns of `x` that vary (a height-only frame leaves x and y constant).
std::vector<Eigen::Index> varying_columns(const RowMatrix& x) {
  std::vector<Eigen::Index> out;
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    if (x.col(c).maxCoeff() - x.col(c).minCoeff() > 1e-12) out.push_back(c);
  }
  return out;
}

RowMatrix columns(const RowMatrix& x, const std::vector<Eigen::Index>& keep) {
  RowMatrix out(x.rows(), static_cast<Eigen::Index>(keep.size()));
  for (std::size_t i = 0; i < keep.size(); ++i)
    out.col(static_cast<Eigen::Index>(i)) = x.col(keep[i]);
  return out;
}

// Projected sequences (F x k) as k / 3 trajectories in R^3, for the SRVT.
Motion projected_motion(const RowMatrix& projected, double fps) {
  Motion m;
  m.positions = projected;
  m.fps = fps;
  for (Eigen::Index j = 0; j < projected.cols() / 3; ++j)
    m.joint_names.push_back("c" + std::to_string(j));
  return m;
}

// Canonical time warping: the srvt_r3 warp, then CCA and elastic DP in turn while the energy of
// the projected alignment falls.
AlignResult align_ctw(const Motion& reference, const Motion& target, const AlignOptions& options) {
  AlignOptions start = options;
  start.method = Method::SrvtR3;
  AlignResult best = align_matched(reference, target, start);
  const internal::JointPairs pairs = internal::resolve_joints(reference, target, options.joints);
  RowMatrix x = select_joints(reference, pairs.reference).positions;
  RowMatrix y = select_joints(target, pairs.target).positions;
  x = columns(x, varying_columns(x));
  y = columns(y, varying_columns(y));
  const int k =
      std::min<int>(options.ctw.dimensions, static_cast<int>(std::min(x.cols(), y.cols())) / 3 * 3);
  if (k < 3) return best;
  AlignOptions inner = options;
  inner.method = Method::SrvtR3;
  inner.joints.clear();
  inner.combine = Combine::Stacked;
  inner.anchored = false;  // keyframes of projected sequences mean nothing; explicit anchors stay
  inner.dp.keep_energy_field = false;
  double last = std::numeric_limits<double>::infinity();
  Warp warp = best.warp;
  for (int round = 0; round < options.ctw.iterations; ++round) {
    const CanonicalProjection p = canonical_correlation(x, y, warp, k, options.ctw.regularization);
    const RowMatrix px = (x.rowwise() - p.reference_mean) * p.reference_weights;
    const RowMatrix py = (y.rowwise() - p.target_mean) * p.target_weights;
    AlignResult r =
        align_matched(projected_motion(px, reference.fps), projected_motion(py, target.fps), inner);
    best.cells += r.cells;
    if (!(r.energy < last)) break;
    last = r.energy;
    warp = r.warp;
    best.warp = r.warp;
    best.energy = r.energy;
    best.energy_scale = r.energy_scale;
    best.coarse_levels = r.coarse_levels;
    best.ctw_rounds = round + 1;
    best.ctw_correlations = p.correlations;
  }
  if (best.ctw_rounds == 0) return best;
  best.joint_warps.clear();  // the warp is the projections' now: the start's extras go
  best.energy_field = RowMatrix();
  if (options.ctw.refine_band == 0 || !options.dp.window.lo.empty()) return best;
  // Refinement: srvt_r3 of the joints, inside a band around the CTW path.
  const int m = target.frames();
  Window band;
  for (Eigen::Index k = 0; k < best.warp.samples().size(); ++k) {
    const double t = best.warp.samples()[k];
    band.lo.push_back(std::max(0, static_cast<int>(std::floor(t)) - options.ctw.refine_band));
    band.hi.push_back(std::min(m - 1, static_cast<int>(std::ceil(t)) + options.ctw.refine_band));
  }
  AlignOptions refine = start;
  refine.dp.window = band;
  refine.coarse_to_fine = CoarseToFine::Off;  // the band is the coarse path
  const int rounds = best.ctw_rounds;
  const Eigen::VectorXd correlations = best.ctw_correlations;
  const std::int64_t cells = best.cells;
  best = align_matched(reference, target, refine);
  best.cells += cells;
  best.ctw_rounds = rounds;
  best.ctw_correlations = correlations;
  return best;
}

// Free ends: the elastic DP with free start / end cells and the matched features' norms at
// weight tau, tau raised by Dinkelbach's iteration to the best ratio cross / S (the smallest
// normalised energy E / S = 1 - 2 cross / S).
AlignResult align_free(const Motion& reference, const Motion& target, const AlignOptions& options) {
  if (options.method != Method::SrvtR3 && options.method != Method::SrvtS2 &&
      options.method != Method::MovingFrames) {
    throw std::invalid_argument(std::string("ends other than 'pinned' need an elastic method "
                                            "(srvt_r3, srvt_s2, moving_frames), not ") +
                                method_name(options.method));
  }
  if (options.combine != Combine::Stacked) {
    throw std::invalid_argument("ends other than 'pinned' need combine 'stacked'");
  }
  if (options.anchored || !options.dp.anchors.empty()) {
    throw std::invalid_argument("ends other than 'pinned' do not go with anchors");
  }
  if (options.coarse_to_fine == CoarseToFine::On) {
    throw std::invalid_argument(
        "ends other than 'pinned' run the full DP, not coarse-to-fine (find() searches long takes "
        "coarse first)");
  }
  require_motion(reference, "reference");
  require_motion(target, "target");
  const int n = reference.frames(), m = target.frames();
  if (!options.dp.window.lo.empty() || !options.dp.window.hi.empty()) {
    validate_window(options.dp.window, n, m);
  }
  const std::int64_t cells = options.dp.window.lo.empty() ? static_cast<std::int64_t>(n) * m
                                                          : window_cells(options.dp.window);
  internal::check_memory(n, m, options, cells);
  // Automatic smoothing is none here: smoothed across the join of a match and the unrelated
  // material around it, the features near the join change and the match's ends shrink by the
  // half-window (measured: 2.4 % of the clip at the end, 0.0 % without; README).
  AlignOptions features = options;
  if (features.srvt.smoothing < 0) features.srvt.smoothing = 0;
  if (features.moving.smoothing < 0) features.moving.smoothing = 0;
  const Problem p = method_problem(reference, target, features);
  DpOptions dp = options.dp;
  dp.keep_energy_field = false;
  dp.free_target_start = frees_start(options.ends);
  dp.free_target_end = frees_end(options.ends);
  dp.free_reference_start = frees_start(options.reference_ends);
  dp.free_reference_end = frees_end(options.reference_ends);
  AlignResult result;
  set_joints_used(result, reference, target, p.pairs);
  DpResult best;
  double tau = 0.0;
  constexpr int kRounds = 30;
  for (int round = 0; round < kRounds; ++round) {
    dp.free_end_weight = tau;
    DpResult r = elastic_dp(p.q1, p.q2, dp);
    result.cells += r.cells;
    const double cross = 0.5 * (r.energy_scale - r.energy);
    const double ratio = r.energy_scale > 0 ? std::min(0.5, cross / r.energy_scale) : 0.0;
    best = std::move(r);
    if (ratio <= tau * (1.0 + 1e-9) + 1e-15) break;  // F(tau) = 0: tau is the best ratio
    tau = ratio;
  }
  result.warp = best.warp;
  result.energy = best.energy;
  result.energy_scale = best.energy_scale;
  result.normalized_energy = best.energy_scale > 0 ? best.energy / best.energy_scale : 0.0;
  result.reference_range = best.reference_range;
  result.target_range = best.target_range;
  return result;
}

std::string mapped_list(const JointMap& map) {
  std::string out;
  for (std::size_t c = 0; c < map.joint.size(); ++c) {
    if (map.joint[c] >= 0) out += (out.empty() ? "" : ", ") + canonical_joints()[c];
  }
  return out.empty() ? "none" : out;
}

// Both skeletons mapped onto the canonical joints they share, the target normalised onto the
// reference, then aligned by (canonical) name.
AlignResult align_canonical(const Motion& reference, const Motion& target,
                            const AlignOptions& options) {
  const JointMap rm = map_joints(reference, options.reference_map);
  const JointMap tm = map_joints(target, options.target_map);
  JointMap rc = rm, tc = tm;
  for (std::size_t c = 0; c < rc.joint.size(); ++c) {
    if (rc.joint[c] < 0 || tc.joint[c] < 0) rc.joint[c] = tc.joint[c] = -1;
  }
  if (rc.mapped() < 3) {
    throw std::invalid_argument(
        "the reference and target joints differ and only " + std::to_string(rc.mapped()) +
        " body joints were found on both (reference: " + mapped_list(rm) + "; target: " +
        mapped_list(tm) + "); give the correspondence with reference_map / target_map (--map)");
  }
  const Motion a = canonical_motion(reference, rc);
  Motion b = canonical_motion(target, tc);
  // The canonical motions' own maps: joint i is the i-th kept canonical joint.
  JointMap own;
  own.joint.assign(rc.joint.size(), -1);
  own.source.assign(rc.joint.size(), MapSource::Name);
  for (std::size_t c = 0, i = 0; c < rc.joint.size(); ++c) {
    if (rc.joint[c] >= 0) own.joint[c] = static_cast<int>(i++);
  }
  const Normalization nz = normalization(a, own, b, own, options.normalize);
  b = apply_normalization(b, nz);
  AlignOptions inner = options;
  inner.match = Match::Names;
  AlignResult r = align_matched(a, b, inner);
  r.match = Match::Canonical;
  r.reference_joints.clear();
  r.target_joints.clear();
  const auto& canon = canonical_joints();
  for (const auto& name : r.joints_used) {
    const auto c = std::find(canon.begin(), canon.end(), name) - canon.begin();
    r.reference_joints.push_back(reference.joint_names.empty()
                                     ? "#" + std::to_string(rc.joint[c])
                                     : reference.joint_names[rc.joint[c]]);
    r.target_joints.push_back(target.joint_names.empty() ? "#" + std::to_string(tc.joint[c])
                                                         : target.joint_names[tc.joint[c]]);
  }
  r.reference_map = rm;
  r.target_map = tm;
  r.normalization = nz;
  return r;
}

}  // namespace

namespace {

AlignResult align_either(const Motion& reference, const Motion& target,
                         const AlignOptions& options) {
  if (resolved_match(reference, target, options) == Match::Canonical) {
    return align_canonical(reference, target, options);
  }
  return align_matched(reference, target, options);
}

}  // namespace

namespace {

AlignResult align_in_frame(const Motion& reference, const Motion& target,
                           const AlignOptions& options);

}  // namespace

AlignResult align(const Motion& reference, const Motion& target, const AlignOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  validate_motion(reference, "reference");
  validate_motion(target, "target");
  AlignResult r = align_in_frame(reference, target, options);
  if (options.ends == Ends::Pinned && options.reference_ends == Ends::Pinned) {
    r.reference_range = {0, reference.frames() - 1};
    r.target_range = {0, target.frames() - 1};
  }
  return r;
}

namespace {

AlignResult align_in_frame(const Motion& reference, const Motion& target,
                           const AlignOptions& options) {
  if (options.frame == FeatureFrame::World && options.mirror == Mirror::Off) {
    return align_either(reference, target, options);
  }
  AlignOptions inner = options;
  inner.frame = FeatureFrame::World;
  inner.mirror = Mirror::Off;
  if (options.frame != FeatureFrame::World) inner.normalize = {false, false, false, false};
  const Motion a = motion_in_frame(reference, options.frame, options.reference_map);
  auto target_in_frame = [&](bool mirrored) {
    return motion_in_frame(mirrored ? mirrored_motion(target, options.target_map) : target,
                           options.frame, options.target_map);
  };
  if (options.mirror != Mirror::Auto) {
    AlignResult r = align_either(a, target_in_frame(options.mirror == Mirror::On), inner);
    r.mirrored = options.mirror == Mirror::On;
    return r;
  }
  // Auto: both ways with the same features (ctw: its srvt_r3 start), the lower energy wins.
  AlignOptions probe = inner;
  if (probe.method == Method::Ctw) probe.method = Method::SrvtR3;
  const Motion plain = target_in_frame(false), mirrored = target_in_frame(true);
  AlignResult r0 = align_either(a, plain, probe);
  AlignResult r1 = align_either(a, mirrored, probe);
  const bool use_mirror = r1.energy < r0.energy;
  AlignResult r = probe.method == inner.method
                      ? (use_mirror ? std::move(r1) : std::move(r0))
                      : align_either(a, use_mirror ? mirrored : plain, inner);
  r.mirrored = use_mirror;
  return r;
}

}  // namespace

Warp combine_warps(const std::vector<Warp>& warps, Combine combine,
                   const std::vector<double>& weights) {
  if (warps.empty()) throw std::invalid_argument("combine_warps: no warps");
  const int n = warps[0].reference_frames();
  const int m = warps[0].target_frames();
  for (const Warp& w : warps) {
    if (w.reference_frames() != n || w.target_frames() != m) {
      throw std::invalid_argument("combine_warps: warps have different frame counts");
    }
  }
  if (warps.size() == 1) return warps[0];
  Eigen::VectorXd out(n);
  if (combine == Combine::Median) {
    std::vector<double> values(warps.size());
    for (int k = 0; k < n; ++k) {
      for (std::size_t w = 0; w < warps.size(); ++w) values[w] = warps[w].samples()[k];
      out[k] = internal::median_in_place(values);
    }
  } else {
    std::vector<double> wts = weights.empty() ? std::vector<double>(warps.size(), 1.0) : weights;
    if (wts.size() != warps.size()) {
      throw std::invalid_argument("combine_warps: one weight per warp needed");
    }
    double total = 0.0;
    for (double w : wts) {
      if (!(std::isfinite(w) && w >= 0)) {
        throw std::invalid_argument("combine_warps: weights must be finite and >= 0");
      }
      total += w;
    }
    if (!(total > 0)) throw std::invalid_argument("combine_warps: weights are all zero");
    out.setZero();
    for (std::size_t w = 0; w < warps.size(); ++w) out += (wts[w] / total) * warps[w].samples();
  }
  out[0] = 0.0;
  out[n - 1] = m - 1;
  return Warp(std::move(out), m);
}

}  // namespace motion_align
