// align(): features + dynamic programming + combination over joints.
#pragma once

#include <string>
#include <vector>

#include "motion_align/dp.hpp"
#include "motion_align/features.hpp"
#include "motion_align/motion.hpp"
#include "motion_align/warp.hpp"

namespace motion_align {

/// How per-joint warps become one warp (paper section 3.2).
enum class Combine {
  Median,   ///< pointwise median of the per-joint warps (robust to a joint that misleads).
  Mean,     ///< pointwise mean weighted by each joint's feature norm |q1| |q2|.
  Stacked,  ///< one DP over all joints' features stacked (G summed over joints).
};

/// Parses "median", "mean" or "stacked"; throws std::invalid_argument listing them otherwise.
Combine parse_combine(const std::string& name);
const char* combine_name(Combine combine);

/// The alignment procedures. Only "srvt_r3" is implemented so far.
std::vector<std::string> method_names();

/// Options of align(). Defaults are the measured best on the project's samples (README).
struct AlignOptions {
  std::string method = "srvt_r3";
  /// Joints to use, by name, looked up in both motions. Empty: every joint of the reference,
  /// matched by name in the target when all its names are there, else by position when both have
  /// as many joints (otherwise std::invalid_argument).
  std::vector<std::string> joints;
  Combine combine = Combine::Stacked;
  SrvtOptions srvt;
  DpOptions dp;
  /// Worker threads for per-joint DPs: 0 = hardware concurrency.
  int threads = 0;
};

/// What align() computed.
struct AlignResult {
  Warp warp = Warp::identity(2);  ///< reference frames -> fractional target frames.
  /// Elastic energy: of the stacked DP, or the sum of the per-joint energies.
  double energy = 0.0;
  std::int64_t cells = 0;                ///< DP cells computed, over all DPs.
  std::vector<std::string> joints_used;  ///< reference joint names (or "#j") in order.
  std::vector<Warp> joint_warps;         ///< per-joint warps (empty for Stacked).
};

/// Aligns `target` to `reference`: returns gamma with target o gamma ~ reference. Both motions
/// are validated (std::invalid_argument names the problem); the result is strictly increasing
/// with exact endpoints.
AlignResult align(const Motion& reference, const Motion& target, const AlignOptions& options = {});

/// Pointwise median or weighted mean of warps with the same frame counts (weights >= 0, not all
/// zero, for the mean). Both keep strict monotonicity.
Warp combine_warps(const std::vector<Warp>& warps, Combine combine,
                   const std::vector<double>& weights = {});

}  // namespace motion_align
