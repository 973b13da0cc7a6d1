#include "motion_align/align.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <unordered_set>

#include "parallel.hpp"

namespace motion_align {
namespace {

// The joint index pairs (reference, target) that align() uses.
struct JointPairs {
  std::vector<int> reference;
  std::vector<int> target;
  std::vector<std::string> names;
};

JointPairs resolve_joints(const Motion& reference, const Motion& target,
                          const std::vector<std::string>& joints) {
  JointPairs pairs;
  if (!joints.empty()) {
    std::unordered_set<std::string> seen;
    for (const auto& name : joints) {
      if (!seen.insert(name).second) {
        throw std::invalid_argument("joints: '" + name + "' is listed twice");
      }
    }
    pairs.reference = joint_indices(reference, joints, "reference");
    pairs.target = joint_indices(target, joints, "target");
    pairs.names = joints;
    return pairs;
  }
  const bool named = !reference.joint_names.empty() && !target.joint_names.empty();
  if (named) {
    std::unordered_set<std::string> target_names(target.joint_names.begin(),
                                                 target.joint_names.end());
    const bool all_there = std::all_of(reference.joint_names.begin(), reference.joint_names.end(),
                                       [&](const std::string& n) { return target_names.count(n); });
    if (all_there) {
      pairs.reference.resize(reference.joints());
      for (int j = 0; j < reference.joints(); ++j) pairs.reference[j] = j;
      pairs.target = joint_indices(target, reference.joint_names, "target");
      pairs.names = reference.joint_names;
      return pairs;
    }
  }
  if (reference.joints() != target.joints()) {
    throw std::invalid_argument("reference has " + std::to_string(reference.joints()) +
                                " joints and target " + std::to_string(target.joints()) +
                                (named ? " with different names" : "") +
                                "; pass joints=[...] to choose shared joints");
  }
  for (int j = 0; j < reference.joints(); ++j) {
    pairs.reference.push_back(j);
    pairs.target.push_back(j);
    pairs.names.push_back(reference.joint_names.empty() ? "#" + std::to_string(j)
                                                        : reference.joint_names[j]);
  }
  return pairs;
}

// Columns of the selected joints of a features matrix with 3 columns per joint.
RowMatrix joint_columns(const RowMatrix& features, const std::vector<int>& joints) {
  RowMatrix out(features.rows(), 3 * static_cast<Eigen::Index>(joints.size()));
  for (std::size_t n = 0; n < joints.size(); ++n) {
    out.middleCols(3 * n, 3) = features.middleCols(3 * joints[n], 3);
  }
  return out;
}

}  // namespace

Combine parse_combine(const std::string& name) {
  if (name == "median") return Combine::Median;
  if (name == "mean") return Combine::Mean;
  if (name == "stacked") return Combine::Stacked;
  throw std::invalid_argument("unknown combine '" + name + "'; valid: 'median', 'mean', 'stacked'");
}

const char* combine_name(Combine combine) {
  switch (combine) {
    case Combine::Median:
      return "median";
    case Combine::Mean:
      return "mean";
    case Combine::Stacked:
      return "stacked";
  }
  return "?";
}

std::vector<std::string> method_names() {
  return {"srvt_r3"};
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
    const std::size_t half = values.size() / 2;
    for (int k = 0; k < n; ++k) {
      for (std::size_t w = 0; w < warps.size(); ++w) values[w] = warps[w].samples()[k];
      std::nth_element(values.begin(), values.begin() + half, values.end());
      double med = values[half];
      if (values.size() % 2 == 0) {
        med = 0.5 * (med + *std::max_element(values.begin(), values.begin() + half));
      }
      out[k] = med;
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

AlignResult align(const Motion& reference, const Motion& target, const AlignOptions& options) {
  const auto methods = method_names();
  if (std::find(methods.begin(), methods.end(), options.method) == methods.end()) {
    std::string valid;
    for (const auto& m : methods) valid += (valid.empty() ? "'" : ", '") + m + "'";
    throw std::invalid_argument("unknown method '" + options.method + "'; valid: " + valid);
  }
  validate_motion(reference, "reference");
  validate_motion(target, "target");
  if (options.threads < 0) throw std::invalid_argument("threads must be >= 0");
  slope_neighbourhood(options.dp.neighbourhood);  // validates
  if (!options.dp.window.lo.empty()) {
    validate_window(options.dp.window, reference.frames(), target.frames());
  }
  const JointPairs pairs = resolve_joints(reference, target, options.joints);

  const RowMatrix q1_all = srvt_r3(reference, options.srvt);
  const RowMatrix q2_all = srvt_r3(target, options.srvt);
  const RowMatrix q1 = joint_columns(q1_all, pairs.reference);
  const RowMatrix q2 = joint_columns(q2_all, pairs.target);

  AlignResult result;
  result.joints_used = pairs.names;
  if (options.combine == Combine::Stacked) {
    DpResult dp = elastic_dp(q1, q2, options.dp);
    result.warp = dp.warp;
    result.energy = dp.energy;
    result.cells = dp.cells;
    return result;
  }

  const int joints = static_cast<int>(pairs.names.size());
  std::vector<DpResult> per_joint(joints);
  std::vector<double> weight(joints);
  parallel_for(joints, options.threads, [&](int j) {
    const RowMatrix a = q1.middleCols(3 * j, 3);
    const RowMatrix b = q2.middleCols(3 * j, 3);
    per_joint[j] = elastic_dp(a, b, options.dp);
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
  if (warps.empty()) {
    result.warp = Warp::linear(reference.frames(), target.frames());
  } else {
    result.warp = combine_warps(warps, options.combine, kept_weights);
  }
  return result;
}

}  // namespace motion_align
