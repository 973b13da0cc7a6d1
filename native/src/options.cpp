// The options' enums by name, and their validation in one place.
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "motion_align/align.hpp"

namespace motion_align {
namespace {

template <typename Enum>
using NameTable = std::vector<std::pair<Enum, const char*>>;

const NameTable<Method>& methods() {
  static const NameTable<Method> table{
      {Method::Keyframes, "keyframes"},        {Method::SrvtR3, "srvt_r3"}, {Method::Gram, "gram"},
      {Method::MovingFrames, "moving_frames"}, {Method::SrvtS2, "srvt_s2"}, {Method::Ctw, "ctw"}};
  return table;
}
const NameTable<Match>& matches() {
  static const NameTable<Match> table{
      {Match::Auto, "auto"}, {Match::Names, "names"}, {Match::Canonical, "canonical"}};
  return table;
}
const NameTable<Combine>& combines() {
  static const NameTable<Combine> table{
      {Combine::Stacked, "stacked"}, {Combine::Median, "median"}, {Combine::Mean, "mean"}};
  return table;
}
const NameTable<CoarseToFine>& coarse_modes() {
  static const NameTable<CoarseToFine> table{
      {CoarseToFine::Auto, "auto"}, {CoarseToFine::On, "on"}, {CoarseToFine::Off, "off"}};
  return table;
}
const NameTable<KeyframeEvents>& event_kinds() {
  static const NameTable<KeyframeEvents> table{{KeyframeEvents::Extrema, "extrema"},
                                               {KeyframeEvents::Three, "three"}};
  return table;
}

const NameTable<Ends>& end_kinds() {
  static const NameTable<Ends> table{{Ends::Pinned, "pinned"},
                                     {Ends::FreeStart, "free_start"},
                                     {Ends::FreeEnd, "free_end"},
                                     {Ends::Free, "free"}};
  return table;
}

template <typename Enum>
const char* name_of(const NameTable<Enum>& table, Enum value) {
  for (const auto& [v, name] : table) {
    if (v == value) return name;
  }
  return "?";
}

template <typename Enum>
Enum parse(const NameTable<Enum>& table, const std::string& name, const char* what) {
  std::string valid;
  for (const auto& [v, n] : table) {
    if (name == n) return v;
    valid += (valid.empty() ? "'" : ", '") + std::string(n) + "'";
  }
  throw std::invalid_argument("unknown " + std::string(what) + " '" + name + "'; valid: " + valid);
}

bool fail(std::string* error, const std::string& why) {
  if (error) *error = why;
  return false;
}

bool in_unit(double v) {
  return std::isfinite(v) && v >= 0 && v <= 1;
}

}  // namespace

const char* method_name(Method method) {
  return name_of(methods(), method);
}
Method parse_method(const std::string& name) {
  return parse(methods(), name, "method");
}
const char* match_name(Match match) {
  return name_of(matches(), match);
}
Match parse_match(const std::string& name) {
  return parse(matches(), name, "match");
}
const char* ends_name(Ends ends) {
  return name_of(end_kinds(), ends);
}
Ends parse_ends(const std::string& name) {
  return parse(end_kinds(), name, "ends");
}
const char* combine_name(Combine combine) {
  return name_of(combines(), combine);
}
Combine parse_combine(const std::string& name) {
  return parse(combines(), name, "combine");
}
const char* coarse_to_fine_name(CoarseToFine mode) {
  return name_of(coarse_modes(), mode);
}
CoarseToFine parse_coarse_to_fine(const std::string& name) {
  return parse(coarse_modes(), name, "coarse_to_fine");
}
const char* keyframe_events_name(KeyframeEvents events) {
  return name_of(event_kinds(), events);
}
KeyframeEvents parse_keyframe_events(const std::string& name) {
  return parse(event_kinds(), name, "keyframe_events");
}

std::vector<std::string> method_names() {
  std::vector<std::string> out;
  for (const auto& entry : methods()) out.emplace_back(entry.second);
  return out;
}

const std::vector<MethodTraits>& method_traits() {
  // Stiffness defaults measured (docs/methods.md, "Stiffness"): 8 keeps the consistency figures
  // of srvt_r3, srvt_s2, gram and ctw and makes the real pairs' warps smooth; moving frames'
  // energy is flat around its optimum even for a retimed copy (mismatch ~0.2), so any stiffness
  // bends its warps (Table 1: 1.8 % -> 3.0 %): none.
  static const std::vector<MethodTraits> table{
      {Method::Keyframes, "keyframes", "Key Poses",
       "Matches the highs and lows of the most moving joints: quick, for one clear swing",
       "elevation keyframes", false, false, false, false, 0.0},
      {Method::SrvtR3, "srvt_r3", "Joint Paths",
       "The default: follows every joint's path, the best choice for two takes of one performer",
       "SRVT in R^3", true, true, true, true, 8.0},
      {Method::Gram, "gram", "Body Shape",
       "Compares whole-body poses frame by frame, blind to facing: robust when joints are noisy",
       "Gram matrices", true, false, false, false, 8.0},
      {Method::MovingFrames, "moving_frames", "Path Bends",
       "Follows how each joint's path bends and twists: blind to place and facing",
       "moving frames in SO(3)", true, true, true, false, 0.0},
      {Method::SrvtS2, "srvt_s2", "Joint Directions",
       "Follows each joint's direction from the body's centre: blind to size and place",
       "SRVT on S^2", true, true, true, true, 8.0},
      {Method::Ctw, "ctw", "Two Performers",
       "Finds what two different people's motions share, then aligns that (canonical time "
       "warping)",
       "canonical time warping (not in the paper)", true, true, false, true, 8.0},
  };
  return table;
}

const MethodTraits& traits_of(Method method) {
  for (const MethodTraits& t : method_traits()) {
    if (t.method == method) return t;
  }
  throw std::invalid_argument("unknown method");
}

bool DpOptions::IsValid(std::string* error) const {
  if (neighbourhood < 1 || neighbourhood > 16) {
    return fail(error, "neighbourhood must be in [1, 16], got " + std::to_string(neighbourhood));
  }
  if (!in_unit(tolerance)) {
    return fail(error, "tolerance must be in [0, 1], got " + std::to_string(tolerance));
  }
  if (!(std::isfinite(spread) && spread >= 0)) return fail(error, "spread must be finite and >= 0");
  if (threads < 0) return fail(error, "threads must be >= 0");
  return true;
}

bool DpTerms::IsValid(std::string* error) const {
  if (!(std::isfinite(free_end_weight) && free_end_weight >= 0)) {
    return fail(error, "free_end_weight must be finite and >= 0");
  }
  if (!(std::isfinite(prior_rate) && prior_rate >= 0)) {
    return fail(error, "prior_rate must be finite and >= 0");
  }
  if (!(std::isfinite(slope_penalty) && slope_penalty >= 0)) {
    return fail(error, "slope_penalty must be finite and >= 0");
  }
  return true;
}

bool AlignOptions::IsValid(std::string* error) const {
  if (!dp.IsValid(error)) return false;
  if (ctw.dimensions < 3 || ctw.dimensions % 3 != 0) {
    return fail(error, "ctw_dimensions must be a positive multiple of 3");
  }
  if (!(std::isfinite(ctw.regularization) && ctw.regularization >= 0)) {
    return fail(error, "ctw_regularization must be finite and >= 0");
  }
  if (ctw.iterations < 0) return fail(error, "ctw_iterations must be >= 0");
  if (ctw.refine_band < 0) return fail(error, "ctw_refine_band must be >= 0");
  if (srvt.smoothing < -1 || moving.smoothing < -1 || keyframe_smoothing < -1) {
    return fail(error, "smoothing must be >= 0, or -1 for automatic");
  }
  if (!(std::isfinite(srvt.speed_guard) && srvt.speed_guard >= 0) ||
      !(std::isfinite(moving.speed_guard) && moving.speed_guard >= 0)) {
    return fail(error, "speed_guard must be finite and >= 0");
  }
  if (!(std::isfinite(moving.torsion_guard) && moving.torsion_guard >= 0)) {
    return fail(error, "torsion_guard must be finite and >= 0");
  }
  if (!in_unit(anchor_confidence)) return fail(error, "anchor_confidence must be in [0, 1]");
  if (!in_unit(anchor_spacing)) return fail(error, "anchor_spacing must be in [0, 1]");
  if (!(anchor_energy_rise >= 0)) {
    return fail(error, "anchor_energy_rise must be >= 0 (inf: no energy check)");
  }
  if (!(std::isfinite(keyframe_swing) && keyframe_swing > 0 && keyframe_swing <= 1)) {
    return fail(error, "keyframe_swing must be in (0, 1]");
  }
  if (band < 1) return fail(error, "band must be >= 1");
  if (coarse_to_fine_cells < 1) return fail(error, "coarse_to_fine_cells must be >= 1");
  if (!(max_memory_mb > 0)) return fail(error, "max_memory_mb must be > 0");
  if (!(std::isfinite(stiffness) && (stiffness >= 0 || stiffness == -1.0))) {
    return fail(error, "stiffness must be >= 0, or -1 for the method's default");
  }
  if (!(stiffness_rise >= 0)) {
    return fail(error, "stiffness_rise must be >= 0 (inf: the default stiffness is never halved)");
  }
  if (estimate_cells < 1000) return fail(error, "estimate_cells must be >= 1000");
  return true;
}

double stiffness_of(const AlignOptions& options) {
  return options.stiffness >= 0 ? options.stiffness : traits_of(options.method).stiffness;
}

}  // namespace motion_align
