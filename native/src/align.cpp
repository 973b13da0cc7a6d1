#include "motion_align/align.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <unordered_map>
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

namespace {

// moving_joints() of both motions at once (their frames one after the other), among the joints
// both have: the same joints whichever motion is the reference.
std::vector<std::string> shared_moving_joints(const Motion& reference, const Motion& target) {
  std::vector<int> ref_idx, tgt_idx;
  if (reference.joint_names.empty() || target.joint_names.empty()) {
    if (reference.joints() != target.joints()) throw unnamed_joint_counts(reference, target);
    for (int j = 0; j < reference.joints(); ++j) ref_idx.push_back(j);
    tgt_idx = ref_idx;
  } else {
    std::unordered_map<std::string, int> in_target;
    for (int j = 0; j < target.joints(); ++j) in_target.emplace(target.joint_names[j], j);
    for (int j = 0; j < reference.joints(); ++j) {
      const auto it = in_target.find(reference.joint_names[j]);
      if (it != in_target.end()) {
        ref_idx.push_back(j);
        tgt_idx.push_back(it->second);
      }
    }
    if (ref_idx.empty()) {
      throw std::invalid_argument("keyframes: the motions share no joint names");
    }
  }
  Motion both;
  both.positions.resize(reference.frames() + target.frames(), 3 * ref_idx.size());
  for (std::size_t j = 0; j < ref_idx.size(); ++j) {
    both.positions.block(0, 3 * j, reference.frames(), 3) =
        reference.positions.middleCols(3 * ref_idx[j], 3);
    both.positions.block(reference.frames(), 3 * j, target.frames(), 3) =
        target.positions.middleCols(3 * tgt_idx[j], 3);
  }
  std::vector<std::string> names;
  for (int j : moving_joints(both)) names.push_back(joint_label(reference, ref_idx[j]));
  return names;
}

}  // namespace

std::vector<KeyframePair> keyframe_correspondences(const Motion& reference, const Motion& target,
                                                   const AlignOptions& options,
                                                   std::vector<std::string>* used) {
  const bool extrema = options.keyframe_events == "extrema";
  if (!extrema && options.keyframe_events != "three") {
    throw std::invalid_argument("unknown keyframe_events '" + options.keyframe_events +
                                "'; valid: 'extrema', 'three'");
  }
  if (!(std::isfinite(options.keyframe_swing) && options.keyframe_swing > 0 &&
        options.keyframe_swing <= 1)) {
    throw std::invalid_argument("keyframe_swing must be in (0, 1]");
  }
  const int smoothing = options.keyframe_smoothing;
  // The keyframe joints: given, else the most moving ones ("extrema") or the most vertical arm
  // ("three", the paper's), chosen on the reference and found by name in the target (by index
  // for unnamed motions).
  std::vector<int> ref_idx, tgt_idx;
  std::vector<std::string> names = options.keyframe_joints;
  if (names.empty()) {
    if (extrema) {
      names = shared_moving_joints(reference, target);
    } else {
      names = default_keyframe_joints(reference);
    }
  }
  if (!reference.joint_names.empty()) {
    ref_idx = joint_indices(reference, names, "keyframe_joints: reference");
    tgt_idx = joint_indices(target, names, "keyframe_joints: target");
  } else {
    if (reference.joints() != target.joints()) throw unnamed_joint_counts(reference, target);
    for (const auto& n : names) ref_idx.push_back(std::stoi(n.substr(1)));
    tgt_idx = ref_idx;
  }
  if (used) *used = names;
  if (extrema) {
    Eigen::MatrixXd zr(reference.frames(), ref_idx.size()), zt(target.frames(), ref_idx.size());
    for (std::size_t j = 0; j < ref_idx.size(); ++j) {
      zr.col(j) = reference.positions.col(3 * ref_idx[j] + 2);
      zt.col(j) = target.positions.col(3 * tgt_idx[j] + 2);
    }
    auto matched = match_elevations(zr, zt, options.keyframe_swing, smoothing);
    if (!matched.empty()) return matched;
  }
  std::vector<std::array<double, 3>> re, te;
  for (std::size_t j = 0; j < ref_idx.size(); ++j) {
    re.push_back(elevation_events(reference.positions.col(3 * ref_idx[j] + 2), smoothing));
    te.push_back(elevation_events(target.positions.col(3 * tgt_idx[j] + 2), smoothing));
  }
  std::vector<KeyframePair> out;
  for (const auto& [r, t] : match_keyframes(re, te, reference.frames(), target.frames())) {
    out.push_back({r, t, 1.0});
  }
  return out;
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

// The mean of the rows of `q` (features on the N - 1 frame intervals) over groups of intervals:
// the same features on `coarse_frames` frames (their L2 projection on the coarser intervals).
RowMatrix coarse_rows(const RowMatrix& q, int coarse_frames) {
  const Eigen::Index cells = q.rows(), coarse = coarse_frames - 1;
  if (coarse >= cells) return q;
  RowMatrix out(coarse, q.cols());
  for (Eigen::Index c = 0; c < coarse; ++c) {
    const Eigen::Index b0 = c * cells / coarse, b1 = (c + 1) * cells / coarse;
    out.row(c) = q.middleRows(b0, b1 - b0).colwise().mean();
  }
  return out;
}

// The frame counts of the anchor check's coarse grid: a sixth of the frames, at least 16 (two
// such DPs cost about 1/18 of the full one).
int anchor_check_frames(int frames) {
  return std::min(frames, std::max(16, (frames + 5) / 6));
}

// The DP of the problem being aligned on the anchor check's coarse grid, forward or with both
// motions reversed in time, keeping its energy field.
using CoarseDp = std::function<DpResult(bool reversed)>;

// The anchors of an anchored DP from the keyframe correspondences, each checked: confident,
// `anchor_spacing` apart (the most confident first, and from the ends), reachable through the
// slope neighbourhood, and not raising the energy of the coarse problem's best path through its
// pinch above the optimum by more than anchor_energy_rise.
std::vector<std::pair<double, double>> checked_anchors(int n, int m, const AlignOptions& options,
                                                       const std::vector<KeyframePair>& matched,
                                                       const CoarseDp& coarse_dp,
                                                       AlignResult* result) {
  auto drop = [&](const KeyframePair& k, const char* reason, double rise = 0.0) {
    result->dropped_anchors.push_back({k.reference, k.target, k.confidence, reason, rise});
  };
  // Confident, most confident first, a spacing apart.
  std::vector<std::size_t> order(matched.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return matched[a].confidence > matched[b].confidence;
  });
  // Apart in the normalised time of either motion, also from the ends (which the path joins
  // anyway: an anchor beside one only forces the path's first or last steps).
  auto close = [&](const KeyframePair& a, const KeyframePair& b) {
    return std::abs(a.reference - b.reference) < options.anchor_spacing * (n - 1) ||
           std::abs(a.target - b.target) < options.anchor_spacing * (m - 1);
  };
  const KeyframePair start{0.0, 0.0, 1.0}, end{n - 1.0, m - 1.0, 1.0};
  std::vector<KeyframePair> kept;
  for (std::size_t i : order) {
    const KeyframePair& k = matched[i];
    if (k.confidence < options.anchor_confidence) {
      drop(k, "weak");
    } else if (close(k, start) || close(k, end) ||
               std::any_of(kept.begin(), kept.end(),
                           [&](const KeyframePair& o) { return close(k, o); })) {
      drop(k, "crowded");
    } else {
      kept.push_back(k);
    }
  }
  std::sort(kept.begin(), kept.end(),
            [](const KeyframePair& a, const KeyframePair& b) { return a.reference < b.reference; });
  // Reachable.
  std::vector<std::pair<double, double>> pairs;
  for (const KeyframePair& k : kept) pairs.emplace_back(k.reference, k.target);
  const auto reachable = feasible_anchors(pairs, n, m, options.dp.neighbourhood);
  std::vector<KeyframePair> checked;
  for (const KeyframePair& k : kept) {
    const bool in = std::any_of(reachable.begin(), reachable.end(), [&](const auto& p) {
      return p.first == k.reference && p.second == k.target;
    });
    if (in) {
      checked.push_back(k);
    } else {
      drop(k, "unreachable");
    }
  }
  // The energy of the best coarse path through each anchor's pinch, against the optimum:
  // forward field + backward field (both motions reversed) is the energy of the best path
  // through a cell. The backward DP runs only when the optimum misses some anchor's pinch.
  const int nc = anchor_check_frames(n), mc = anchor_check_frames(m);
  if (!checked.empty() && nc >= 8 && mc >= 8 && std::isfinite(options.anchor_energy_rise)) {
    const DpResult forward = coarse_dp(false);
    result->cells += forward.cells;
    // The anchored DP's pinch at an anchor (anchored_window), in target frames, and the same
    // rows and columns on the coarse grid.
    const double half = std::max(1.0, options.dp.tolerance * (m - 1)) + 1.0;
    const double to_coarse_r = (nc - 1.0) / (n - 1), to_coarse_t = (mc - 1.0) / (m - 1);
    auto on_path = [&](const KeyframePair& k) {
      const double g = forward.warp(k.reference * to_coarse_r) / to_coarse_t;
      return std::abs(g - k.target) <= half;
    };
    DpResult backward;
    if (!std::all_of(checked.begin(), checked.end(), on_path)) {
      backward = coarse_dp(true);
      result->cells += backward.cells;
    }
    const double scale = std::max(forward.energy_scale, 1e-300);
    std::vector<KeyframePair> passed;
    for (const KeyframePair& k : checked) {
      double rise = 0.0;
      if (!on_path(k)) {
        const int i =
            std::clamp(static_cast<int>(std::lround(k.reference * to_coarse_r)), 0, nc - 1);
        const double tc = k.target * to_coarse_t, hc = half * to_coarse_t;
        const int lo = std::clamp(static_cast<int>(std::ceil(tc - hc)), 0, mc - 1);
        const int hi = std::clamp(static_cast<int>(std::floor(tc + hc)), lo, mc - 1);
        double through = std::numeric_limits<double>::infinity();
        for (int j = lo; j <= hi; ++j) {
          const double e =
              forward.energy_field(i, j) + backward.energy_field(nc - 1 - i, mc - 1 - j);
          if (std::isfinite(e)) through = std::min(through, e);
        }
        rise = (through - forward.energy) / scale;
      }
      if (rise <= options.anchor_energy_rise) {
        passed.push_back(k);
      } else {
        drop(k, "energy", std::isfinite(rise) ? rise : 1.0);
      }
    }
    checked = std::move(passed);
  }
  std::vector<std::pair<double, double>> anchors;
  result->keyframe_confidence.clear();
  for (const KeyframePair& k : checked) {
    anchors.emplace_back(k.reference, k.target);
    result->keyframe_confidence.push_back(k.confidence);
  }
  return anchors;
}

}  // namespace

namespace {

AlignResult align_matched(const Motion& reference, const Motion& target,
                          const AlignOptions& options) {
  const auto methods = method_names();
  if (std::find(methods.begin(), methods.end(), options.method) == methods.end()) {
    std::string valid;
    for (const auto& m : methods) valid += (valid.empty() ? "'" : ", '") + m + "'";
    throw std::invalid_argument("unknown method '" + options.method + "'; valid: " + valid);
  }
  // Both motions were validated by align() (align_canonical builds valid ones from them).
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
  auto in_unit = [](double v) { return std::isfinite(v) && v >= 0 && v <= 1; };
  if (!in_unit(options.anchor_confidence)) {
    throw std::invalid_argument("anchor_confidence must be in [0, 1]");
  }
  if (!in_unit(options.anchor_spacing))
    throw std::invalid_argument("anchor_spacing must be in [0, 1]");
  if (!(options.anchor_energy_rise >= 0)) {
    throw std::invalid_argument("anchor_energy_rise must be >= 0 (inf: no energy check)");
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
  std::vector<KeyframePair> matched;
  if (wants_keyframes && dp.anchors.empty()) {
    matched = keyframe_correspondences(reference, target, options, &result.keyframe_joints);
    for (const KeyframePair& k : matched) {
      result.keyframes.emplace_back(k.reference, k.target);
      result.keyframe_confidence.push_back(k.confidence);
    }
  }
  if (options.method == "keyframes") {
    result.warp = keyframe_warp(result.keyframes, n, m);
    result.joints_used = result.keyframe_joints;
    result.reference_joints = result.target_joints = result.keyframe_joints;
    return result;
  }
  if (!dp.anchors.empty()) {
    result.keyframes = dp.anchors;  // explicit anchors, validated by the DP
    result.keyframe_confidence.assign(dp.anchors.size(), 1.0);
  }
  // Keyframe anchors, checked (the default) or, without anchor_checks, every reachable one a node
  // of the path (the paper's anchored DP).
  const bool keyframe_anchors = options.anchored && dp.anchors.empty();
  const bool check_anchors = keyframe_anchors && options.anchor_checks;
  if (keyframe_anchors && !options.anchor_checks) {
    dp.anchors = feasible_anchors(result.keyframes, n, m, dp.neighbourhood);
    result.keyframes = dp.anchors;
    result.keyframe_confidence.assign(dp.anchors.size(), 1.0);
  }
  const int nc = anchor_check_frames(n), mc = anchor_check_frames(m);
  DpOptions coarse_dp_options;
  coarse_dp_options.neighbourhood = dp.neighbourhood;
  coarse_dp_options.keep_energy_field = true;

  // The features (or, for gram, the selected joints) first: the anchor check reads them.
  std::optional<JointPairs> pairs;
  Motion gram_a, gram_b;
  RowMatrix q1, q2;
  if (options.method == "gram") {
    const std::vector<std::string> active = options.joints.empty() && !reference.joint_names.empty()
                                                ? default_gram_joints(reference)
                                                : options.joints;
    pairs = resolve_joints(reference, target, active);
    gram_a = select_joints(reference, pairs->reference);
    gram_b = select_joints(target, pairs->target);
    if (check_anchors) {
      const RowMatrix costs = gram_frame_costs(reparameterize(gram_a, Warp::linear(nc, n)),
                                               reparameterize(gram_b, Warp::linear(mc, m)));
      dp.anchors = checked_anchors(
          n, m, options, matched,
          [&](bool reversed) {
            return frame_cost_dp(reversed ? RowMatrix(costs.reverse()) : costs, coarse_dp_options);
          },
          &result);
    }
  } else {
    pairs = resolve_joints(reference, target, options.joints);
    q1 = method_features(options.method, select_joints(reference, pairs->reference), options);
    q2 = method_features(options.method, select_joints(target, pairs->target), options);
    if (check_anchors) {
      const RowMatrix c1 = coarse_rows(q1, nc), c2 = coarse_rows(q2, mc);
      dp.anchors = checked_anchors(
          n, m, options, matched,
          [&](bool reversed) {
            return reversed ? elastic_dp(c1.colwise().reverse(), c2.colwise().reverse(),
                                         coarse_dp_options)
                            : elastic_dp(c1, c2, coarse_dp_options);
          },
          &result);
    }
  }
  if (check_anchors) {
    result.keyframes = dp.anchors;
    dp.anchor_nodes = false;  // keyframes bound the corridor; only explicit anchors are nodes
  }
  set_joints_used(result, reference, target, *pairs);

  // Long clips: solve at half resolution first, then exactly inside a band around that path.
  const std::int64_t grid = static_cast<std::int64_t>(n) * m;
  const bool user_window = !dp.window.lo.empty();
  const bool too_big = grid > options.coarse_to_fine_cells ||
                       dp_bytes(n, m, grid, options) > options.max_memory_mb * 1024 * 1024;
  const bool coarse =
      !user_window && n >= 8 && m >= 8 &&
      (options.coarse_to_fine == "on" || (options.coarse_to_fine == "auto" && too_big));
  if (coarse) {
    AlignOptions anchored_as_here = options;  // the half-resolution DP keeps these anchors
    anchored_as_here.anchored = false;
    anchored_as_here.dp.anchors = dp.anchors;
    anchored_as_here.dp.anchor_nodes = dp.anchor_nodes;
    dp.window = coarse_window(reference, target, anchored_as_here, &result);
  } else {
    check_memory(n, m, options, user_window ? window_cells(dp.window) : grid);
  }

  // The DPs of the method: one (gram, stacked) or one per joint.
  const int joints = static_cast<int>(pairs->names.size());
  auto solve = [&](const DpOptions& o) {
    std::vector<DpResult> out;
    if (options.method == "gram") {
      if (!o.window.lo.empty() && window_cells(o.window) < grid / 2) {
        BandedMatrix costs = banded_layout(o.window, o.neighbourhood, n, m);
        gram_frame_costs(gram_a, gram_b, costs);
        out.push_back(frame_cost_dp(costs, o));
      } else {
        out.push_back(frame_cost_dp(gram_frame_costs(gram_a, gram_b), o));
      }
    } else if (options.combine == Combine::Stacked) {
      out.push_back(elastic_dp(q1, q2, o));
    } else {
      out.resize(joints);
      DpOptions joint_dp = o;
      joint_dp.threads = 1;  // parallel over joints instead
      joint_dp.keep_energy_field = false;
      parallel_for(joints, options.threads, [&](int j) {
        out[j] = elastic_dp(q1.middleCols(3 * j, 3), q2.middleCols(3 * j, 3), joint_dp);
      });
    }
    return out;
  };
  std::vector<DpResult> solved = solve(dp);

  // Checked anchors only bound the corridor: where the best path inside it runs along its edge,
  // the corridor, not the motion, decided the path there; the anchor nearest goes and the DP
  // runs again.
  if (check_anchors && !coarse && !user_window) {
    while (!dp.anchors.empty()) {
      int row = -1;
      for (const DpResult& r : solved) {
        if (r.window.lo.empty()) continue;
        for (std::size_t p = 1; p + 1 < r.path.size() && row < 0; ++p) {
          const auto [i, j] = r.path[p];
          const bool low = j <= r.window.lo[i] && r.window.lo[i] > 0;
          const bool high = j >= r.window.hi[i] && r.window.hi[i] < m - 1;
          if (low || high) row = i;
        }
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
      solved = solve(dp);
    }
    result.keyframes = dp.anchors;
  }

  if (solved.size() == 1 && (options.method == "gram" || options.combine == Combine::Stacked)) {
    DpResult& r = solved.front();
    result.warp = r.warp;
    result.energy = r.energy;
    result.energy_scale = r.energy_scale;
    result.cells += r.cells;
    result.energy_field = std::move(r.energy_field);
    return result;
  }

  // Per joint: joints that barely move carry no timing information; leave them out.
  std::vector<double> weight(joints);
  for (int j = 0; j < joints; ++j) {
    const auto a = q1.middleCols(3 * j, 3), b = q2.middleCols(3 * j, 3);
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
  return result;
}

}  // namespace

}  // namespace motion_align
