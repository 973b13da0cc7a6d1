#include "motion_align/align.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_set>

#include "median.hpp"
#include "motion_align/keyframes.hpp"
#include "motion_align/skeleton.hpp"
#include "parallel.hpp"

namespace motion_align {
namespace {

// The joint index pairs (reference, target) that align() uses.
struct JointPairs {
  std::vector<int> reference;
  std::vector<int> target;
  std::vector<std::string> names;
};

std::string joint_label(const Motion& m, int j) {
  return m.joint_names.empty() ? "#" + std::to_string(j) : m.joint_names[j];
}

// Unnamed motions correspond joint by joint, so only with as many joints.
std::invalid_argument unnamed_joint_counts(const Motion& reference, const Motion& target) {
  return std::invalid_argument(
      "reference has " + std::to_string(reference.joints()) + " joints and target " +
      std::to_string(target.joints()) +
      ": the joint counts differ and the motions do not name their joints, so nothing says which "
      "joints correspond; give both motions joint names (or parents, to map their skeletons by "
      "topology)");
}

JointPairs pairs_by_name(const Motion& reference, const Motion& target,
                         const std::vector<std::string>& joints) {
  std::unordered_set<std::string> seen;
  for (const auto& name : joints) {
    if (!seen.insert(name).second) {
      throw std::invalid_argument("joints: '" + name + "' is listed twice");
    }
  }
  return {joint_indices(reference, joints, "reference"), joint_indices(target, joints, "target"),
          joints};
}

JointPairs resolve_joints(const Motion& reference, const Motion& target,
                          const std::vector<std::string>& joints) {
  if (!joints.empty()) return pairs_by_name(reference, target, joints);
  JointPairs pairs;
  const bool named = !reference.joint_names.empty() && !target.joint_names.empty();
  if (named) {
    std::unordered_set<std::string> target_names(target.joint_names.begin(),
                                                 target.joint_names.end());
    const bool all_there =
        std::all_of(reference.joint_names.begin(), reference.joint_names.end(),
                    [&](const std::string& n) { return target_names.count(n) > 0; });
    if (all_there) return pairs_by_name(reference, target, reference.joint_names);
  }
  if (reference.joints() != target.joints()) {
    if (!named) throw unnamed_joint_counts(reference, target);
    throw std::invalid_argument("reference has " + std::to_string(reference.joints()) +
                                " joints and target " + std::to_string(target.joints()) +
                                " with different names; pass joints=[...] to choose shared "
                                "joints");
  }
  for (int j = 0; j < reference.joints(); ++j) {
    pairs.reference.push_back(j);
    pairs.target.push_back(j);
    pairs.names.push_back(joint_label(reference, j));
  }
  return pairs;
}

void set_joints_used(AlignResult& result, const Motion& reference, const Motion& target,
                     const JointPairs& pairs) {
  result.joints_used = pairs.names;
  for (int j : pairs.reference) result.reference_joints.push_back(joint_label(reference, j));
  for (int j : pairs.target) result.target_joints.push_back(joint_label(target, j));
}

RowMatrix method_features(const std::string& method, const Motion& m, const AlignOptions& options) {
  if (method == "srvt_r3") return srvt_r3(m, options.srvt);
  if (method == "moving_frames") return moving_frames(m, options.moving);
  return srvt_s2(m, options.srvt);
}

// Drops anchors that no path through the neighbourhood can join to its neighbours.
std::vector<std::pair<double, double>> feasible_anchors(
    const std::vector<std::pair<double, double>>& anchors, int n, int m, int size) {
  std::vector<std::pair<double, double>> kept;
  std::pair<long, long> last{0, 0};
  for (std::size_t r = 0; r <= anchors.size(); ++r) {
    const bool end = r == anchors.size();
    const std::pair<long, long> node =
        end ? std::pair<long, long>{n - 1, m - 1}
            : std::pair<long, long>{std::lround(anchors[r].first), std::lround(anchors[r].second)};
    const long di = node.first - last.first, dj = node.second - last.second;
    const bool ok = di >= 1 && dj >= 1 && dj <= size * di && di <= size * dj;
    if (end) {
      if (!ok && !kept.empty()) {  // the last anchor cannot reach the end: drop it and retry
        kept.pop_back();
        return feasible_anchors(kept, n, m, size);
      }
    } else if (ok && node.first < n - 1 && node.second < m - 1) {
      kept.push_back(anchors[r]);
      last = node;
    }
  }
  return kept;
}

// Bytes a DP over `cells` cells of an n x m grid allocates (scores, back-pointers, rows).
double dp_bytes(int n, int m, std::int64_t cells, const AlignOptions& options) {
  double bytes = 8.0 * static_cast<double>(cells) + static_cast<double>(cells) +
                 8.0 * (options.dp.neighbourhood + 2) * m;
  if (options.dp.keep_energy_field) bytes += 8.0 * n * m;
  return bytes;
}

void check_memory(int n, int m, const AlignOptions& options, std::int64_t cells) {
  const double mb = dp_bytes(n, m, cells, options) / (1024.0 * 1024.0);
  if (mb > options.max_memory_mb) {
    throw std::invalid_argument(
        "the dynamic program over " + std::to_string(n) + " x " + std::to_string(m) +
        " frames needs about " + std::to_string(static_cast<long>(mb)) +
        " MB, above max_memory_mb = " + std::to_string(static_cast<long>(options.max_memory_mb)) +
        "; use coarse_to_fine='auto' (or 'on'), a narrower window, or raise max_memory_mb");
  }
}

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

}  // namespace

Window coarse_window(const Motion& reference, const Motion& target, const AlignOptions& options,
                     AlignResult* result) {
  const int n = reference.frames();
  const int m = target.frames();
  const int nc = (n + 1) / 2;
  const int mc = (m + 1) / 2;
  AlignOptions half = options;
  half.coarse_to_fine = "auto";  // recurse while the half grid is still large
  half.dp.keep_energy_field = false;
  half.dp.window = {};
  for (auto& [a, b] : half.dp.anchors) {
    a *= (nc - 1.0) / (n - 1);
    b *= (mc - 1.0) / (m - 1);
  }
  const AlignResult c = align(reparameterize(reference, Warp::linear(nc, n)),
                              reparameterize(target, Warp::linear(mc, m)), half);
  Window w = full_window(n, m);
  const double radius = std::max(2, options.band);
  for (int i = 0; i < n; ++i) {
    const double g = c.warp(i * (nc - 1.0) / (n - 1)) * (m - 1.0) / (mc - 1);
    w.lo[i] = std::clamp(static_cast<int>(std::floor(g - radius)), 0, m - 1);
    w.hi[i] = std::clamp(static_cast<int>(std::ceil(g + radius)), 0, m - 1);
  }
  for (int i = 1; i < n; ++i) w.lo[i] = std::max(w.lo[i], w.lo[i - 1]);
  for (int i = n - 2; i >= 0; --i) w.hi[i] = std::min(w.hi[i], w.hi[i + 1]);
  w.lo[0] = 0;
  w.hi[n - 1] = m - 1;
  result->coarse_levels = c.coarse_levels + 1;
  result->cells += c.cells;
  return w;
}

Combine parse_combine(const std::string& name) {
  if (name == "stacked") return Combine::Stacked;
  if (name == "median") return Combine::Median;
  if (name == "mean") return Combine::Mean;
  throw std::invalid_argument("unknown combine '" + name + "'; valid: 'stacked', 'median', 'mean'");
}

const char* combine_name(Combine combine) {
  switch (combine) {
    case Combine::Stacked:
      return "stacked";
    case Combine::Median:
      return "median";
    case Combine::Mean:
      return "mean";
  }
  return "?";
}

std::vector<std::string> method_names() {
  return {"keyframes", "srvt_r3", "gram", "moving_frames", "srvt_s2"};
}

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
      out[k] = median_in_place(values);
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

std::vector<std::pair<double, double>> keyframe_correspondences(const Motion& reference,
                                                                const Motion& target,
                                                                const AlignOptions& options,
                                                                std::vector<std::string>* used) {
  if (options.keyframe_events != "extrema" && options.keyframe_events != "three") {
    throw std::invalid_argument("unknown keyframe_events '" + options.keyframe_events +
                                "'; valid: 'extrema', 'three'");
  }
  if (!(std::isfinite(options.keyframe_swing) && options.keyframe_swing > 0 &&
        options.keyframe_swing <= 1)) {
    throw std::invalid_argument("keyframe_swing must be in (0, 1]");
  }
  const int smoothing = options.keyframe_smoothing;
  std::vector<int> ref_idx, tgt_idx;
  std::vector<std::string> names = options.keyframe_joints;
  if (names.empty() && !reference.joint_names.empty()) {
    names = default_keyframe_joints(reference);
  }
  if (!names.empty() && !reference.joint_names.empty()) {
    ref_idx = joint_indices(reference, names, "keyframe_joints: reference");
    tgt_idx = joint_indices(target, names, "keyframe_joints: target");
  } else {  // unnamed motions: the joints the defaults pick on the reference, by position
    if (reference.joints() != target.joints()) throw unnamed_joint_counts(reference, target);
    names = default_keyframe_joints(reference);
    for (const auto& n : names) ref_idx.push_back(std::stoi(n.substr(1)));
    tgt_idx = ref_idx;
  }
  if (used) *used = names;
  if (options.keyframe_events == "extrema") {
    // One elevation signal: the pointwise median over joints of each joint's elevation, scaled to
    // [0, 1] by its range (over both motions), so every joint weighs alike.
    Eigen::MatrixXd sr(reference.frames(), ref_idx.size()), st(target.frames(), ref_idx.size());
    for (std::size_t j = 0; j < ref_idx.size(); ++j) {
      const Eigen::VectorXd zr = reference.positions.col(3 * ref_idx[j] + 2);
      const Eigen::VectorXd zt = target.positions.col(3 * tgt_idx[j] + 2);
      const double lo = std::min(zr.minCoeff(), zt.minCoeff());
      const double range = std::max(zr.maxCoeff(), zt.maxCoeff()) - lo;
      const double scale = range > 0 ? 1.0 / range : 0.0;
      sr.col(j) = (zr.array() - lo) * scale;
      st.col(j) = (zt.array() - lo) * scale;
    }
    auto rowwise_median = [](const Eigen::MatrixXd& x) {
      Eigen::VectorXd out(x.rows());
      std::vector<double> v(x.cols());
      for (Eigen::Index k = 0; k < x.rows(); ++k) {
        for (Eigen::Index c = 0; c < x.cols(); ++c) v[c] = x(k, c);
        out[k] = median_in_place(v);
      }
      return out;
    };
    const Eigen::VectorXd zr = rowwise_median(sr), zt = rowwise_median(st);
    const double range =
        std::max(zr.maxCoeff(), zt.maxCoeff()) - std::min(zr.minCoeff(), zt.minCoeff());
    if (range > 0) {
      const double swing = options.keyframe_swing * range;
      auto matched = match_extrema(elevation_extrema(zr, swing, smoothing),
                                   elevation_extrema(zt, swing, smoothing), reference.frames(),
                                   target.frames(), range);
      if (!matched.empty()) return matched;
    }
  }
  std::vector<std::array<double, 3>> re, te;
  for (std::size_t j = 0; j < ref_idx.size(); ++j) {
    re.push_back(elevation_events(reference.positions.col(3 * ref_idx[j] + 2), smoothing));
    te.push_back(elevation_events(target.positions.col(3 * tgt_idx[j] + 2), smoothing));
  }
  return match_keyframes(re, te, reference.frames(), target.frames());
}

namespace {

// The "names" and "canonical" values of AlignOptions::match, "auto" resolved.
std::string resolve_match(const Motion& reference, const Motion& target,
                          const AlignOptions& options) {
  if (options.match == "names" || options.match == "canonical") return options.match;
  if (options.match != "auto") {
    throw std::invalid_argument("unknown match '" + options.match +
                                "'; valid: 'auto', 'names', 'canonical'");
  }
  const bool named = !reference.joint_names.empty() && !target.joint_names.empty();
  if (!named) {
    const bool tree = !reference.parents.empty() && !target.parents.empty();
    return reference.joints() == target.joints() || !tree ? "names" : "canonical";
  }
  const std::vector<std::string>& wanted =
      options.joints.empty() ? reference.joint_names : options.joints;
  std::unordered_set<std::string> ref(reference.joint_names.begin(), reference.joint_names.end());
  std::unordered_set<std::string> tgt(target.joint_names.begin(), target.joint_names.end());
  const bool shared = std::all_of(wanted.begin(), wanted.end(), [&](const std::string& n) {
    return ref.count(n) > 0 && tgt.count(n) > 0;
  });
  return shared ? "names" : "canonical";
}

std::string mapped_list(const JointMap& map) {
  std::string out;
  for (std::size_t c = 0; c < map.joint.size(); ++c) {
    if (map.joint[c] >= 0) out += (out.empty() ? "" : ", ") + canonical_joints()[c];
  }
  return out.empty() ? "none" : out;
}

AlignResult align_matched(const Motion& reference, const Motion& target,
                          const AlignOptions& options);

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
  inner.match = "names";
  AlignResult r = align_matched(a, b, inner);
  r.match = "canonical";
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

AlignResult align(const Motion& reference, const Motion& target, const AlignOptions& options) {
  validate_motion(reference, "reference");
  validate_motion(target, "target");
  if (resolve_match(reference, target, options) == "canonical") {
    return align_canonical(reference, target, options);
  }
  return align_matched(reference, target, options);
}

namespace {

AlignResult align_matched(const Motion& reference, const Motion& target,
                          const AlignOptions& options) {
  const auto methods = method_names();
  if (std::find(methods.begin(), methods.end(), options.method) == methods.end()) {
    std::string valid;
    for (const auto& m : methods) valid += (valid.empty() ? "'" : ", '") + m + "'";
    throw std::invalid_argument("unknown method '" + options.method + "'; valid: " + valid);
  }
  validate_motion(reference, "reference");
  validate_motion(target, "target");
  require_motion(reference, "reference");
  require_motion(target, "target");
  if (options.threads < 0) throw std::invalid_argument("threads must be >= 0");
  const int n = reference.frames();
  const int m = target.frames();
  slope_neighbourhood(options.dp.neighbourhood);  // validates
  if (!options.dp.window.lo.empty() || !options.dp.window.hi.empty()) {
    validate_window(options.dp.window, n, m);
  }
  if (!(std::isfinite(options.dp.tolerance) && options.dp.tolerance >= 0 &&
        options.dp.tolerance <= 1)) {
    throw std::invalid_argument("tolerance must be in [0, 1]");
  }
  if (options.coarse_to_fine != "auto" && options.coarse_to_fine != "on" &&
      options.coarse_to_fine != "off") {
    throw std::invalid_argument("unknown coarse_to_fine '" + options.coarse_to_fine +
                                "'; valid: 'auto', 'on', 'off'");
  }
  if (options.band < 1) throw std::invalid_argument("band must be >= 1");
  if (options.coarse_to_fine_cells < 1) {
    throw std::invalid_argument("coarse_to_fine_cells must be >= 1");
  }
  if (!(options.max_memory_mb > 0)) throw std::invalid_argument("max_memory_mb must be > 0");

  AlignResult result;
  DpOptions dp = options.dp;
  dp.threads = options.threads;
  const bool wants_keyframes = options.method == "keyframes" || options.anchored;
  if (wants_keyframes && dp.anchors.empty()) {
    result.keyframes =
        keyframe_correspondences(reference, target, options, &result.keyframe_joints);
  }
  if (options.method == "keyframes") {
    result.warp = keyframe_warp(result.keyframes, n, m);
    result.joints_used = result.keyframe_joints;
    result.reference_joints = result.target_joints = result.keyframe_joints;
    return result;
  }
  if (!dp.anchors.empty()) {
    result.keyframes = dp.anchors;  // explicit anchors, validated by the DP
  } else if (options.anchored) {
    dp.anchors = feasible_anchors(result.keyframes, n, m, dp.neighbourhood);
    result.keyframes = dp.anchors;
  }

  // Long clips: solve at half resolution first, then exactly inside a band around that path.
  const std::int64_t grid = static_cast<std::int64_t>(n) * m;
  const bool user_window = !dp.window.lo.empty();
  const bool too_big = grid > options.coarse_to_fine_cells ||
                       dp_bytes(n, m, grid, options) > options.max_memory_mb * 1024 * 1024;
  const bool coarse =
      !user_window && n >= 8 && m >= 8 &&
      (options.coarse_to_fine == "on" || (options.coarse_to_fine == "auto" && too_big));
  if (coarse) {
    dp.window = coarse_window(reference, target, options, &result);
  } else {
    check_memory(n, m, options, user_window ? window_cells(dp.window) : grid);
  }

  if (options.method == "gram") {
    const std::vector<std::string> active = options.joints.empty() && !reference.joint_names.empty()
                                                ? default_gram_joints(reference)
                                                : options.joints;
    const JointPairs pairs = resolve_joints(reference, target, active);
    const Motion a = select_joints(reference, pairs.reference);
    const Motion b = select_joints(target, pairs.target);
    DpResult r;
    if (!dp.window.lo.empty() && window_cells(dp.window) < grid / 2) {
      BandedMatrix costs = banded_layout(dp.window, dp.neighbourhood, n, m);
      gram_frame_costs(a, b, costs);
      r = frame_cost_dp(costs, dp);
    } else {
      r = frame_cost_dp(gram_frame_costs(a, b), dp);
    }
    result.warp = r.warp;
    result.energy = r.energy;
    result.cells += r.cells;
    set_joints_used(result, reference, target, pairs);
    result.energy_field = std::move(r.energy_field);
    return result;
  }

  const JointPairs pairs = resolve_joints(reference, target, options.joints);
  set_joints_used(result, reference, target, pairs);
  const RowMatrix q1 =
      method_features(options.method, select_joints(reference, pairs.reference), options);
  const RowMatrix q2 =
      method_features(options.method, select_joints(target, pairs.target), options);

  if (options.combine == Combine::Stacked) {
    DpResult r = elastic_dp(q1, q2, dp);
    result.warp = r.warp;
    result.energy = r.energy;
    result.cells += r.cells;
    result.energy_field = std::move(r.energy_field);
    return result;
  }

  const int joints = static_cast<int>(pairs.names.size());
  std::vector<DpResult> per_joint(joints);
  std::vector<double> weight(joints);
  DpOptions joint_dp = dp;
  joint_dp.threads = 1;  // parallel over joints instead
  joint_dp.keep_energy_field = false;
  parallel_for(joints, options.threads, [&](int j) {
    const RowMatrix a = q1.middleCols(3 * j, 3);
    const RowMatrix b = q2.middleCols(3 * j, 3);
    per_joint[j] = elastic_dp(a, b, joint_dp);
    weight[j] = std::sqrt(a.squaredNorm() / a.rows() * b.squaredNorm() / b.rows());
  });
  // Joints that barely move carry no timing information: leave them out of the combination.
  const double max_weight = *std::max_element(weight.begin(), weight.end());
  std::vector<Warp> warps;
  std::vector<double> kept_weights;
  for (int j = 0; j < joints; ++j) {
    result.energy += per_joint[j].energy;
    result.cells += per_joint[j].cells;
    result.joint_warps.push_back(per_joint[j].warp);
    if (weight[j] > 1e-6 * max_weight) {
      warps.push_back(per_joint[j].warp);
      kept_weights.push_back(weight[j]);
    }
  }
  result.warp =
      warps.empty() ? Warp::linear(n, m) : combine_warps(warps, options.combine, kept_weights);
  return result;
}

}  // namespace

}  // namespace motion_align
