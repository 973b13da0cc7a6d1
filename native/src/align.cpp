// align(): prepare() then solve() (problem.hpp); how the joints correspond (the rule every
// surface asks), and the combination of per-joint warps.
#include "motion_align/align.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_set>

#include "internal/median.hpp"
#include "motion_align/problem.hpp"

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

AlignResult align(const Motion& reference, const Motion& target, const AlignOptions& options) {
  return solve(prepare(reference, target, options));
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
