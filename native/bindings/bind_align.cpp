// align.hpp: the options' enums, AlignOptions, AlignResult and align().
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <string>

#include "convert.hpp"
#include "motion_align/align.hpp"
#include "motion_align/problem.hpp"

namespace motion_align::bindings {
namespace {

// An enum bound with its values spelled as the Python API spells them ("srvt_r3"), plus
// parse_<name>() and <name>_name() for the conversions.
template <typename Enum>
void bind_enum(py::module_& m, const char* type, const char* short_name,
               std::initializer_list<Enum> values, const char* (*name_of)(Enum),
               Enum (*parse)(const std::string&)) {
  py::enum_<Enum> e(m, type);
  for (Enum v : values) e.value(name_of(v), v);
  m.def((std::string("parse_") + short_name).c_str(), parse, py::arg("name"));
  m.def((std::string(short_name) + "_name").c_str(), name_of, py::arg("value"));
}

}  // namespace

void bind_align(py::module_& m) {
  bind_enum<Method>(m, "Method", "method",
                    {Method::Keyframes, Method::SrvtR3, Method::Gram, Method::MovingFrames,
                     Method::SrvtS2, Method::Ctw},
                    &method_name, &parse_method);
  bind_enum<Match>(m, "Match", "match", {Match::Auto, Match::Names, Match::Canonical}, &match_name,
                   &parse_match);
  bind_enum<Combine>(m, "Combine", "combine", {Combine::Stacked, Combine::Median, Combine::Mean},
                     &combine_name, &parse_combine);
  bind_enum<CoarseToFine>(m, "CoarseToFine", "coarse_to_fine",
                          {CoarseToFine::Auto, CoarseToFine::On, CoarseToFine::Off},
                          &coarse_to_fine_name, &parse_coarse_to_fine);
  bind_enum<KeyframeEvents>(m, "KeyframeEvents", "keyframe_events",
                            {KeyframeEvents::Extrema, KeyframeEvents::Three}, &keyframe_events_name,
                            &parse_keyframe_events);
  bind_enum<FeatureFrame>(m, "FeatureFrame", "feature_frame",
                          {FeatureFrame::Auto, FeatureFrame::World, FeatureFrame::Floor,
                           FeatureFrame::Body, FeatureFrame::Height},
                          &feature_frame_name, &parse_feature_frame);
  bind_enum<Ends>(m, "Ends", "ends", {Ends::Pinned, Ends::FreeStart, Ends::FreeEnd, Ends::Free},
                  &ends_name, &parse_ends);
  bind_enum<Mirror>(m, "Mirror", "mirror", {Mirror::Off, Mirror::On, Mirror::Auto}, &mirror_name,
                    &parse_mirror);
  m.def("method_names", &method_names);
  py::class_<MethodTraits>(m, "MethodTraits")
      .def_readonly("method", &MethodTraits::method)
      .def_property_readonly("name", [](const MethodTraits& t) { return std::string(t.name); })
      .def_property_readonly("label", [](const MethodTraits& t) { return std::string(t.label); })
      .def_property_readonly("summary",
                             [](const MethodTraits& t) { return std::string(t.summary); })
      .def_property_readonly("paper", [](const MethodTraits& t) { return std::string(t.paper); })
      .def_readonly("dp", &MethodTraits::dp)
      .def_readonly("elastic", &MethodTraits::elastic)
      .def_readonly("per_joint", &MethodTraits::per_joint)
      .def_readonly("turn_matters", &MethodTraits::turn_matters)
      .def_readonly("stiffness", &MethodTraits::stiffness);
  m.def("method_traits", &method_traits, py::return_value_policy::reference);

  py::class_<CtwOptions>(m, "CtwOptions")
      .def(py::init<>())
      .def_readwrite("dimensions", &CtwOptions::dimensions)
      .def_readwrite("regularization", &CtwOptions::regularization)
      .def_readwrite("iterations", &CtwOptions::iterations)
      .def_readwrite("refine_band", &CtwOptions::refine_band);
  py::class_<CanonicalProjection>(m, "CanonicalProjection")
      .def_readonly("reference_weights", &CanonicalProjection::reference_weights)
      .def_readonly("target_weights", &CanonicalProjection::target_weights)
      .def_readonly("reference_mean", &CanonicalProjection::reference_mean)
      .def_readonly("target_mean", &CanonicalProjection::target_mean)
      .def_readonly("correlations", &CanonicalProjection::correlations);
  m.def("canonical_correlation", &canonical_correlation, py::arg("reference"), py::arg("target"),
        py::arg("warp"), py::arg("dimensions"), py::arg("regularization"),
        py::call_guard<py::gil_scoped_release>());
  m.def("mirrored_name", &mirrored_name, py::arg("name"));
  m.def(
      "motion_in_frame",
      [](const Motion& motion, FeatureFrame frame, const JointMapOverrides& overrides) {
        return motion_in_frame(motion, frame, overrides);
      },
      py::arg("motion"), py::arg("frame"),
      py::arg_v("overrides", JointMapOverrides{}, "JointMapOverrides()"),
      py::call_guard<py::gil_scoped_release>());
  m.def("mirrored_motion", &mirrored_motion, py::arg("motion"),
        py::arg_v("overrides", JointMapOverrides{}, "JointMapOverrides()"),
        py::call_guard<py::gil_scoped_release>());

  py::class_<AlignOptions>(m, "AlignOptions")
      .def(py::init<>())
      .def_readwrite("method", &AlignOptions::method)
      .def_readwrite("match", &AlignOptions::match)
      .def_readwrite("reference_map", &AlignOptions::reference_map)
      .def_readwrite("target_map", &AlignOptions::target_map)
      .def_readwrite("normalize", &AlignOptions::normalize)
      .def_readwrite("joints", &AlignOptions::joints)
      .def_readwrite("combine", &AlignOptions::combine)
      .def_readwrite("frame", &AlignOptions::frame)
      .def_readwrite("mirror", &AlignOptions::mirror)
      .def_readwrite("ends", &AlignOptions::ends)
      .def_readwrite("reference_ends", &AlignOptions::reference_ends)
      .def_readwrite("ctw", &AlignOptions::ctw)
      .def_readwrite("srvt", &AlignOptions::srvt)
      .def_readwrite("moving", &AlignOptions::moving)
      .def_readwrite("dp", &AlignOptions::dp)
      .def_readwrite("anchored", &AlignOptions::anchored)
      .def_readwrite("anchor_checks", &AlignOptions::anchor_checks)
      .def_readwrite("anchor_confidence", &AlignOptions::anchor_confidence)
      .def_readwrite("anchor_spacing", &AlignOptions::anchor_spacing)
      .def_readwrite("anchor_energy_rise", &AlignOptions::anchor_energy_rise)
      .def_readwrite("keyframe_joints", &AlignOptions::keyframe_joints)
      .def_readwrite("keyframe_smoothing", &AlignOptions::keyframe_smoothing)
      .def_readwrite("keyframe_events", &AlignOptions::keyframe_events)
      .def_readwrite("keyframe_swing", &AlignOptions::keyframe_swing)
      .def_readwrite("coarse_to_fine", &AlignOptions::coarse_to_fine)
      .def_readwrite("coarse_to_fine_cells", &AlignOptions::coarse_to_fine_cells)
      .def_readwrite("band", &AlignOptions::band)
      .def_readwrite("max_memory_mb", &AlignOptions::max_memory_mb)
      .def_readwrite("stiffness", &AlignOptions::stiffness)
      .def_readwrite("stiffness_rise", &AlignOptions::stiffness_rise)
      .def_readwrite("estimate_cells", &AlignOptions::estimate_cells)
      .def("is_valid", [](const AlignOptions& o) {
        std::string error;
        const bool ok = o.IsValid(&error);
        return py::make_tuple(ok, error);
      });
  m.def("stiffness_of", &stiffness_of, py::arg("options"));

  py::class_<DroppedAnchor>(m, "DroppedAnchor")
      .def_readonly("reference", &DroppedAnchor::reference)
      .def_readonly("target", &DroppedAnchor::target)
      .def_readonly("confidence", &DroppedAnchor::confidence)
      .def_readonly("reason", &DroppedAnchor::reason)
      .def_readonly("energy_rise", &DroppedAnchor::energy_rise);
  py::class_<Turn>(m, "Turn")
      .def_readonly("frame", &Turn::frame)
      .def_readonly("heading", &Turn::heading)
      .def_readonly("translation", &Turn::translation)
      .def_readonly("rounds", &Turn::rounds);
  py::class_<AlignResult>(m, "AlignResult")
      .def_readonly("warp", &AlignResult::warp)
      .def_readonly("energy", &AlignResult::energy)
      .def_readonly("energy_scale", &AlignResult::energy_scale)
      .def_readonly("cells", &AlignResult::cells)
      .def_readonly("joints_used", &AlignResult::joints_used)
      .def_readonly("joint_warps", &AlignResult::joint_warps)
      .def_readonly("keyframes", &AlignResult::keyframes)
      .def_readonly("keyframe_confidence", &AlignResult::keyframe_confidence)
      .def_readonly("dropped_anchors", &AlignResult::dropped_anchors)
      .def_readonly("keyframe_joints", &AlignResult::keyframe_joints)
      .def_readonly("energy_field", &AlignResult::energy_field)
      .def_readonly("coarse_levels", &AlignResult::coarse_levels)
      .def_readonly("match", &AlignResult::match)
      .def_readonly("reference_joints", &AlignResult::reference_joints)
      .def_readonly("target_joints", &AlignResult::target_joints)
      .def_readonly("reference_map", &AlignResult::reference_map)
      .def_readonly("target_map", &AlignResult::target_map)
      .def_readonly("normalization", &AlignResult::normalization)
      .def_readonly("mirrored", &AlignResult::mirrored)
      .def_readonly("reference_range", &AlignResult::reference_range)
      .def_readonly("target_range", &AlignResult::target_range)
      .def_readonly("normalized_energy", &AlignResult::normalized_energy)
      .def_readonly("ctw_rounds", &AlignResult::ctw_rounds)
      .def_readonly("ctw_correlations", &AlignResult::ctw_correlations)
      .def_readonly("frame", &AlignResult::frame)
      .def_readonly("turn", &AlignResult::turn)
      .def_readonly("mismatch", &AlignResult::mismatch)
      .def_readonly("slope_penalty", &AlignResult::slope_penalty)
      .def_readonly("regularization", &AlignResult::regularization)
      .def_readonly("speed_range", &AlignResult::speed_range)
      .def_readonly("stiffness", &AlignResult::stiffness)
      .def_readonly("fallbacks", &AlignResult::fallbacks);

  py::class_<Problem>(m, "Problem", "A pair of motions prepared once for solve(); problem.hpp")
      .def_readonly("options", &Problem::options)
      .def_readonly("reference_frames", &Problem::reference_frames)
      .def_readonly("target_frames", &Problem::target_frames)
      .def_readonly("match", &Problem::match)
      .def_readonly("frame", &Problem::frame)
      .def_readonly("mirrored", &Problem::mirrored)
      .def_readonly("joints_used", &Problem::joints_used)
      .def_readonly("reference_joints", &Problem::reference_joints)
      .def_readonly("target_joints", &Problem::target_joints)
      .def_readonly("turn", &Problem::turn)
      .def_readonly("mismatch", &Problem::mismatch)
      .def_readonly("cells", &Problem::cells)
      .def_property_readonly("cached", [](const Problem& p) { return p.cross != nullptr; });
  py::class_<Constraints>(m, "Constraints")
      .def(py::init<>())
      .def_readwrite("anchors", &Constraints::anchors)
      .def_readwrite("anchor_tolerances", &Constraints::anchor_tolerances)
      .def_readwrite("window", &Constraints::window)
      .def_readwrite("ends", &Constraints::ends)
      .def_readwrite("reference_ends", &Constraints::reference_ends);
  m.def("prepare", &prepare, py::arg("reference"), py::arg("target"),
        py::arg_v("options", AlignOptions{}, "AlignOptions()"),
        py::call_guard<py::gil_scoped_release>());
  m.def("solve", &solve, py::arg("problem"),
        py::arg_v("constraints", Constraints{}, "Constraints()"),
        py::call_guard<py::gil_scoped_release>());

  m.def("align", &align, py::arg("reference"), py::arg("target"),
        py::arg_v("options", AlignOptions{}, "AlignOptions()"),
        py::call_guard<py::gil_scoped_release>());
  m.def("resolved_match", &resolved_match, py::arg("reference"), py::arg("target"),
        py::arg_v("options", AlignOptions{}, "AlignOptions()"));
}

}  // namespace motion_align::bindings
