#include "internal/anchors.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "internal/joint_pairs.hpp"
#include "internal/joint_sets.hpp"
#include "motion_align/keyframes.hpp"

namespace motion_align {
namespace internal {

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

int anchor_check_frames(int frames) {
  return std::min(frames, std::max(16, (frames + 5) / 6));
}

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

int window_edge_row(const DpResult& result, int target_frames) {
  const Window& w = result.window;
  if (w.lo.empty()) return -1;
  for (std::size_t p = 1; p + 1 < result.path.size(); ++p) {
    const auto [i, j] = result.path[p];
    const bool low = j <= w.lo[i] && w.lo[i] > 0;
    const bool high = j >= w.hi[i] && w.hi[i] < target_frames - 1;
    if (low || high) return i;
  }
  return -1;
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
}  // namespace internal

std::vector<KeyframePair> keyframe_correspondences(const Motion& reference, const Motion& target,
                                                   const AlignOptions& options,
                                                   std::vector<std::string>* used) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  const bool extrema = options.keyframe_events == KeyframeEvents::Extrema;
  const int smoothing = options.keyframe_smoothing;
  // The keyframe joints: given, else the most moving ones ("extrema") or the most vertical arm
  // ("three", the paper's), chosen on the reference and found by name in the target (by index
  // for unnamed motions).
  std::vector<int> ref_idx, tgt_idx;
  std::vector<std::string> names = options.keyframe_joints;
  if (names.empty()) {
    if (extrema) {
      names = internal::shared_moving_joints(reference, target);
    } else {
      names = internal::default_keyframe_joints(reference);
    }
  }
  if (!reference.joint_names.empty()) {
    ref_idx = joint_indices(reference, names, "keyframe_joints: reference");
    tgt_idx = joint_indices(target, names, "keyframe_joints: target");
  } else {
    if (reference.joints() != target.joints())
      throw internal::unnamed_joint_counts(reference, target);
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

}  // namespace motion_align
