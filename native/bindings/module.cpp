// motion_align._native: thin pybind11 layer (numpy <-> Eigen, shape checks, GIL released).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <stdexcept>
#include <string>

#include "motion_align/align.hpp"
#include "motion_align/bvh.hpp"
#include "motion_align/dp.hpp"
#include "motion_align/features.hpp"
#include "motion_align/keyframes.hpp"
#include "motion_align/motion.hpp"
#include "motion_align/normalize.hpp"
#include "motion_align/skeleton.hpp"
#include "motion_align/warp.hpp"

namespace py = pybind11;
namespace ma = motion_align;

namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// (K, N, 3) float array -> K x 3N positions.
ma::Positions to_positions(const py::object& obj, const char* what) {
  DoubleArray a;
  try {
    a = DoubleArray::ensure(obj);
  } catch (const py::error_already_set&) {
    a = DoubleArray();
  }
  if (!a) throw std::invalid_argument(std::string(what) + ": positions must be a float array");
  if (a.ndim() != 3 || a.shape(2) != 3) {
    throw std::invalid_argument(std::string(what) + ": positions must have shape (K, N, 3), got " +
                                shape_of(a));
  }
  ma::Positions p(a.shape(0), 3 * a.shape(1));
  if (p.size() > 0) std::copy(a.data(), a.data() + p.size(), p.data());
  return p;
}

py::array_t<double> from_positions(const ma::Positions& p) {
  py::array_t<double> out({static_cast<py::ssize_t>(p.rows()),
                           static_cast<py::ssize_t>(p.cols() / 3), static_cast<py::ssize_t>(3)});
  if (p.size() > 0) std::copy(p.data(), p.data() + p.size(), out.mutable_data());
  return out;
}

ma::Motion to_motion(const py::object& positions, const std::vector<std::string>& names, double fps,
                     const char* what, const std::vector<int>& parents = {}) {
  ma::Motion m;
  m.positions = to_positions(positions, what);
  m.joint_names = names;
  m.fps = fps;
  m.parents = parents;
  return m;
}

py::dict joint_map_dict(const ma::JointMap& map) {
  py::dict out;
  out["joint"] = map.joint;
  std::vector<std::string> sources;
  for (ma::MapSource s : map.source) sources.push_back(ma::map_source_name(s));
  out["source"] = sources;
  out["method"] = map.method;
  out["sides_guessed"] = map.sides_guessed;
  return out;
}

py::dict normalization_dict(const ma::Normalization& n) {
  py::dict out;
  out["scale"] = n.scale;
  out["bone_scale"] = n.bone_scale;
  out["heading"] = n.heading;
  out["heading_known"] = n.heading_known;
  out["pivot_from"] = std::vector<double>{n.pivot_from.x(), n.pivot_from.y(), n.pivot_from.z()};
  out["pivot_to"] = std::vector<double>{n.pivot_to.x(), n.pivot_to.y(), n.pivot_to.z()};
  return out;
}

Eigen::VectorXd to_vector(const py::object& obj, const char* what) {
  DoubleArray a = DoubleArray::ensure(obj);
  if (!a || a.ndim() != 1) {
    throw std::invalid_argument(std::string(what) + " must be a 1-D float array");
  }
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
}

py::array_t<double> to_numpy(const Eigen::VectorXd& v) {
  py::array_t<double> out(v.size());
  std::copy(v.data(), v.data() + v.size(), out.mutable_data());
  return out;
}

ma::RowMatrix to_matrix(const py::object& obj, const char* what) {
  DoubleArray a = DoubleArray::ensure(obj);
  if (!a || a.ndim() != 2) throw std::invalid_argument(std::string(what) + " must be a 2-D array");
  return Eigen::Map<const ma::RowMatrix>(a.data(), a.shape(0), a.shape(1));
}

// Accessors of a field inside one of AlignOptions' parts (o.*part).*field, for def_property.
template <typename Part, typename T>
auto get(Part ma::AlignOptions::*part, T Part::*field) {
  return [=](const ma::AlignOptions& o) { return (o.*part).*field; };
}
template <typename Part, typename T>
auto set(Part ma::AlignOptions::*part, T Part::*field) {
  return [=](ma::AlignOptions& o, const T& v) { (o.*part).*field = v; };
}

}  // namespace

PYBIND11_MODULE(_native, m) {
  m.doc() = "Compiled core of motion_align (C++17, Eigen). Use the motion_align package API.";

  py::class_<ma::Warp>(m, "Warp")
      .def(py::init([](const py::object& samples, int target_frames) {
             return ma::Warp(to_vector(samples, "samples"), target_frames);
           }),
           py::arg("samples"), py::arg("target_frames"))
      .def_property_readonly("samples", [](const ma::Warp& w) { return to_numpy(w.samples()); })
      .def_property_readonly("reference_frames", &ma::Warp::reference_frames)
      .def_property_readonly("target_frames", &ma::Warp::target_frames)
      .def("__call__", &ma::Warp::operator(), py::arg("reference_frame"))
      .def("gamma", &ma::Warp::gamma, py::arg("t"))
      .def_static("identity", &ma::Warp::identity, py::arg("frames"))
      .def_static("linear", &ma::Warp::linear, py::arg("reference_frames"),
                  py::arg("target_frames"));

  m.def("inverse", &ma::inverse, py::arg("warp"));
  m.def("compose", &ma::compose, py::arg("outer"), py::arg("inner"));
  m.def("resample", &ma::resample, py::arg("warp"), py::arg("reference_frames"),
        py::arg("target_frames"));
  m.def("l1_distance_percent", &ma::l1_distance_percent, py::arg("gamma"), py::arg("eta"));
  m.def(
      "random_warp",
      [](int reference_frames, int target_frames, double strength, int modes, std::uint64_t seed) {
        ma::RandomWarpOptions o;
        o.strength = strength;
        o.modes = modes;
        o.seed = seed;
        return ma::random_warp(reference_frames, target_frames, o);
      },
      py::arg("reference_frames"), py::arg("target_frames"), py::arg("strength") = 0.5,
      py::arg("modes") = 3, py::arg("seed") = 0);
  m.def(
      "reparameterize",
      [](const py::object& positions, const ma::Warp& warp) {
        ma::Motion motion;
        motion.positions = to_positions(positions, "motion");
        if (motion.frames() < 2) throw std::invalid_argument("motion: needs at least 2 frames");
        ma::Motion out;
        {
          py::gil_scoped_release release;
          out = ma::reparameterize(motion, warp);
        }
        return from_positions(out.positions);
      },
      py::arg("positions"), py::arg("warp"));

  m.def("method_names", &ma::method_names);
  py::class_<ma::AlignOptions>(m, "AlignOptions")
      .def(py::init<>())
      .def_readwrite("method", &ma::AlignOptions::method)
      .def_readwrite("joints", &ma::AlignOptions::joints)
      .def_readwrite("match", &ma::AlignOptions::match)
      .def_readwrite("reference_map", &ma::AlignOptions::reference_map)
      .def_readwrite("target_map", &ma::AlignOptions::target_map)
      .def_property("normalize_scale",
                    get(&ma::AlignOptions::normalize, &ma::NormalizeOptions::scale),
                    set(&ma::AlignOptions::normalize, &ma::NormalizeOptions::scale))
      .def_property("normalize_proportions",
                    get(&ma::AlignOptions::normalize, &ma::NormalizeOptions::proportions),
                    set(&ma::AlignOptions::normalize, &ma::NormalizeOptions::proportions))
      .def_property("normalize_translation",
                    get(&ma::AlignOptions::normalize, &ma::NormalizeOptions::translation),
                    set(&ma::AlignOptions::normalize, &ma::NormalizeOptions::translation))
      .def_property("normalize_heading",
                    get(&ma::AlignOptions::normalize, &ma::NormalizeOptions::heading),
                    set(&ma::AlignOptions::normalize, &ma::NormalizeOptions::heading))
      .def_property(
          "combine",
          [](const ma::AlignOptions& o) { return std::string(ma::combine_name(o.combine)); },
          [](ma::AlignOptions& o, const std::string& c) { o.combine = ma::parse_combine(c); })
      .def_readwrite("anchored", &ma::AlignOptions::anchored)
      .def_readwrite("anchor_checks", &ma::AlignOptions::anchor_checks)
      .def_readwrite("anchor_confidence", &ma::AlignOptions::anchor_confidence)
      .def_readwrite("anchor_energy_rise", &ma::AlignOptions::anchor_energy_rise)
      .def_readwrite("anchor_spacing", &ma::AlignOptions::anchor_spacing)
      .def_readwrite("keyframe_joints", &ma::AlignOptions::keyframe_joints)
      .def_readwrite("keyframe_smoothing", &ma::AlignOptions::keyframe_smoothing)
      .def_readwrite("keyframe_events", &ma::AlignOptions::keyframe_events)
      .def_readwrite("keyframe_swing", &ma::AlignOptions::keyframe_swing)
      .def_readwrite("threads", &ma::AlignOptions::threads)
      .def_readwrite("coarse_to_fine", &ma::AlignOptions::coarse_to_fine)
      .def_readwrite("coarse_to_fine_cells", &ma::AlignOptions::coarse_to_fine_cells)
      .def_readwrite("band", &ma::AlignOptions::band)
      .def_readwrite("max_memory_mb", &ma::AlignOptions::max_memory_mb)
      .def_property("smoothing", get(&ma::AlignOptions::srvt, &ma::SrvtOptions::smoothing),
                    set(&ma::AlignOptions::srvt, &ma::SrvtOptions::smoothing))
      .def_property(
          "speed_guard", [](const ma::AlignOptions& o) { return o.srvt.speed_guard; },
          [](ma::AlignOptions& o, double v) {
            o.srvt.speed_guard = v;
            o.moving.speed_guard = v;
          })
      .def_property("frame_smoothing",
                    get(&ma::AlignOptions::moving, &ma::MovingFrameOptions::smoothing),
                    set(&ma::AlignOptions::moving, &ma::MovingFrameOptions::smoothing))
      .def_property("torsion_guard",
                    get(&ma::AlignOptions::moving, &ma::MovingFrameOptions::torsion_guard),
                    set(&ma::AlignOptions::moving, &ma::MovingFrameOptions::torsion_guard))
      .def_property("neighbourhood", get(&ma::AlignOptions::dp, &ma::DpOptions::neighbourhood),
                    set(&ma::AlignOptions::dp, &ma::DpOptions::neighbourhood))
      .def_property("tolerance", get(&ma::AlignOptions::dp, &ma::DpOptions::tolerance),
                    set(&ma::AlignOptions::dp, &ma::DpOptions::tolerance))
      .def_property("spread", get(&ma::AlignOptions::dp, &ma::DpOptions::spread),
                    set(&ma::AlignOptions::dp, &ma::DpOptions::spread))
      .def_property("anchors", get(&ma::AlignOptions::dp, &ma::DpOptions::anchors),
                    set(&ma::AlignOptions::dp, &ma::DpOptions::anchors))
      .def_property(
          "window",
          [](const ma::AlignOptions& o) { return std::make_pair(o.dp.window.lo, o.dp.window.hi); },
          [](ma::AlignOptions& o, const std::pair<std::vector<int>, std::vector<int>>& w) {
            o.dp.window = ma::Window{w.first, w.second};
          })
      .def_property("keep_energy_field",
                    get(&ma::AlignOptions::dp, &ma::DpOptions::keep_energy_field),
                    set(&ma::AlignOptions::dp, &ma::DpOptions::keep_energy_field));

  m.def(
      "align",
      [](const py::object& ref_positions, const std::vector<std::string>& ref_names, double ref_fps,
         const std::vector<int>& ref_parents, const py::object& tgt_positions,
         const std::vector<std::string>& tgt_names, double tgt_fps,
         const std::vector<int>& tgt_parents, const ma::AlignOptions& options) {
        const ma::Motion ref =
            to_motion(ref_positions, ref_names, ref_fps, "reference", ref_parents);
        const ma::Motion tgt = to_motion(tgt_positions, tgt_names, tgt_fps, "target", tgt_parents);
        ma::AlignResult r;
        {
          py::gil_scoped_release release;
          r = ma::align(ref, tgt, options);
        }
        py::dict out;
        out["warp"] = r.warp;
        out["energy"] = r.energy;
        out["energy_scale"] = r.energy_scale;
        out["cells"] = r.cells;
        out["joints_used"] = r.joints_used;
        out["joint_warps"] = r.joint_warps;
        out["keyframes"] = r.keyframes;
        out["keyframe_confidence"] = r.keyframe_confidence;
        py::list dropped;
        for (const ma::DroppedAnchor& d : r.dropped_anchors) {
          py::dict e;
          e["reference_frame"] = d.reference;
          e["target_frame"] = d.target;
          e["confidence"] = d.confidence;
          e["reason"] = d.reason;
          if (d.reason == "energy") e["energy_rise"] = d.energy_rise;
          dropped.append(e);
        }
        out["dropped_anchors"] = dropped;
        out["keyframe_joints"] = r.keyframe_joints;
        out["energy_field"] = r.energy_field;
        out["coarse_levels"] = r.coarse_levels;
        out["match"] = r.match;
        out["reference_joints"] = r.reference_joints;
        out["target_joints"] = r.target_joints;
        if (r.match == "canonical") {
          out["reference_map"] = joint_map_dict(r.reference_map);
          out["target_map"] = joint_map_dict(r.target_map);
          out["normalization"] = normalization_dict(r.normalization);
        }
        return out;
      },
      py::arg("ref_positions"), py::arg("ref_names"), py::arg("ref_fps"), py::arg("ref_parents"),
      py::arg("tgt_positions"), py::arg("tgt_names"), py::arg("tgt_fps"), py::arg("tgt_parents"),
      py::arg("options"));

  m.def(
      "select_joints",
      [](const py::object& positions, const std::vector<std::string>& names,
         const std::vector<int>& parents, const std::vector<int>& indices) {
        const ma::Motion mo = to_motion(positions, names, 30.0, "motion", parents);
        const ma::Motion out = ma::select_joints(mo, indices);
        return py::make_tuple(from_positions(out.positions), out.joint_names, out.parents);
      },
      py::arg("positions"), py::arg("joint_names"), py::arg("parents"), py::arg("indices"));
  m.def(
      "canonical_motion",
      [](const py::object& positions, const std::vector<std::string>& names,
         const std::vector<int>& parents, const std::vector<int>& joint) {
        const ma::Motion mo = to_motion(positions, names, 30.0, "motion", parents);
        ma::JointMap map;  // select_joints refuses an index out of range
        map.joint = joint;
        map.source.assign(joint.size(), ma::MapSource::Name);
        const ma::Motion out = ma::canonical_motion(mo, map);
        return py::make_tuple(from_positions(out.positions), out.joint_names, out.parents);
      },
      py::arg("positions"), py::arg("joint_names"), py::arg("parents"), py::arg("joint"));
  m.def("canonical_joints", &ma::canonical_joints);
  m.def("canonical_parents", &ma::canonical_parents);
  m.def(
      "map_joints",
      [](const py::object& positions, const std::vector<std::string>& names,
         const std::vector<int>& parents, const ma::JointMapOverrides& overrides) {
        const ma::Motion mo = to_motion(positions, names, 30.0, "motion", parents);
        py::gil_scoped_release release;
        const ma::JointMap map = ma::map_joints(mo, overrides);
        py::gil_scoped_acquire acquire;
        return joint_map_dict(map);
      },
      py::arg("positions"), py::arg("joint_names"), py::arg("parents"),
      py::arg("overrides") = ma::JointMapOverrides{});
  m.def(
      "normalize",
      [](const py::object& ref_positions, const std::vector<std::string>& ref_names,
         const std::vector<int>& ref_parents, const py::object& tgt_positions,
         const std::vector<std::string>& tgt_names, const std::vector<int>& tgt_parents, bool scale,
         bool proportions, bool translation, bool heading) {
        const ma::Motion ref = to_motion(ref_positions, ref_names, 30.0, "reference", ref_parents);
        const ma::Motion tgt = to_motion(tgt_positions, tgt_names, 30.0, "target", tgt_parents);
        ma::validate_motion(ref, "reference", 1);
        ma::validate_motion(tgt, "target", 1);
        ma::NormalizeOptions o;
        o.scale = scale;
        o.proportions = proportions;
        o.translation = translation;
        o.heading = heading;
        const ma::Normalization n =
            ma::normalization(ref, ma::map_joints(ref), tgt, ma::map_joints(tgt), o);
        return py::make_tuple(from_positions(ma::apply_normalization(tgt, n).positions),
                              normalization_dict(n));
      },
      py::arg("ref_positions"), py::arg("ref_names"), py::arg("ref_parents"),
      py::arg("tgt_positions"), py::arg("tgt_names"), py::arg("tgt_parents"), py::arg("scale"),
      py::arg("proportions"), py::arg("translation"), py::arg("heading"));
  m.def(
      "skeleton_size",
      [](const py::object& positions, const std::vector<int>& parents) {
        ma::Motion mo = to_motion(positions, {}, 30.0, "motion", parents);
        ma::validate_motion(mo, "motion", 1);
        return ma::skeleton_size(mo);
      },
      py::arg("positions"), py::arg("parents"));

  m.def(
      "elevation_events",
      [](const py::object& z, int smoothing) {
        return ma::elevation_events(to_vector(z, "z"), smoothing);
      },
      py::arg("z"), py::arg("smoothing") = -1);
  m.def(
      "default_keyframe_joints",
      [](const py::object& positions, const std::vector<std::string>& names) {
        return ma::default_keyframe_joints(to_motion(positions, names, 30.0, "motion"));
      },
      py::arg("positions"), py::arg("joint_names"));
  m.def(
      "default_gram_joints",
      [](const py::object& positions, const std::vector<std::string>& names) {
        return ma::default_gram_joints(to_motion(positions, names, 30.0, "motion"));
      },
      py::arg("positions"), py::arg("joint_names"));

  m.def(
      "validate_motion",
      [](const py::object& positions, const std::vector<std::string>& names, double fps,
         const std::string& what, int min_frames, const std::vector<int>& parents) {
        ma::validate_motion(to_motion(positions, names, fps, what.c_str(), parents), what,
                            min_frames);
      },
      py::arg("positions"), py::arg("joint_names"), py::arg("fps"), py::arg("what") = "motion",
      py::arg("min_frames") = 3, py::arg("parents") = std::vector<int>{});

  m.def(
      "srvt",
      [](const py::object& trajectory, int smoothing, double speed_guard) {
        const ma::RowMatrix x = to_matrix(trajectory, "trajectory");
        ma::SrvtOptions o;
        o.smoothing = smoothing;
        o.speed_guard = speed_guard;
        if (x.rows() < 2) throw std::invalid_argument("trajectory: needs at least 2 frames");
        py::gil_scoped_release release;
        return ma::srvt(x, o);
      },
      py::arg("trajectory"), py::arg("smoothing") = -1, py::arg("speed_guard") = 1e-3);
  m.def(
      "elastic_dp",
      [](const py::object& q1, const py::object& q2, int neighbourhood, bool on_frames) {
        const ma::RowMatrix a = to_matrix(q1, "q1");
        const ma::RowMatrix b = to_matrix(q2, "q2");
        ma::DpOptions o;
        o.neighbourhood = neighbourhood;
        o.features_on_frames = on_frames;
        ma::DpResult r;
        {
          py::gil_scoped_release release;
          r = ma::elastic_dp(a, b, o);
        }
        py::dict out;
        out["warp"] = r.warp;
        out["energy"] = r.energy;
        out["energy_scale"] = r.energy_scale;
        out["cells"] = r.cells;
        out["path"] = r.path;
        return out;
      },
      py::arg("q1"), py::arg("q2"), py::arg("neighbourhood") = 7,
      py::arg("features_on_frames") = false);

  py::class_<ma::BvhData>(m, "BvhData")
      .def_property_readonly("frames", &ma::BvhData::frames)
      .def_property_readonly("frame_time", [](const ma::BvhData& b) { return b.frame_time; })
      .def_property_readonly("joint_names",
                             [](const ma::BvhData& b) {
                               std::vector<std::string> names;
                               for (const auto& j : b.joints) names.push_back(j.name);
                               return names;
                             })
      .def_property_readonly("channels", [](const ma::BvhData& b) { return b.channels; })
      .def_property_readonly("joints", [](const ma::BvhData& b) {
        py::list out;
        for (const auto& j : b.joints) {
          py::dict d;
          d["name"] = j.name;
          d["parent"] = j.parent;
          d["offset"] = std::vector<double>{j.offset.x(), j.offset.y(), j.offset.z()};
          d["end_site"] = j.end_site;
          std::vector<std::string> channels;
          for (ma::Channel c : j.channels) {
            static const char* kNames[] = {"Xposition", "Yposition", "Zposition",
                                           "Xrotation", "Yrotation", "Zrotation"};
            channels.push_back(kNames[static_cast<int>(c)]);
          }
          d["channels"] = channels;
          d["position_channels"] =
              std::count_if(j.channels.begin(), j.channels.end(), [](ma::Channel c) {
                return c == ma::Channel::Xposition || c == ma::Channel::Yposition ||
                       c == ma::Channel::Zposition;
              });
          out.append(d);
        }
        return out;
      });
  m.def(
      "bvh_local_transforms",
      [](const ma::BvhData& bvh) {
        const ma::BvhLocalTransforms t = ma::bvh_local_transforms(bvh);
        const py::ssize_t f = bvh.frames(), j = static_cast<py::ssize_t>(bvh.joints.size());
        py::array_t<double> rot({f, j, static_cast<py::ssize_t>(4)});
        py::array_t<double> tra({f, j, static_cast<py::ssize_t>(3)});
        std::copy(t.rotations.data(), t.rotations.data() + t.rotations.size(), rot.mutable_data());
        std::copy(t.translations.data(), t.translations.data() + t.translations.size(),
                  tra.mutable_data());
        return py::make_tuple(rot, tra);
      },
      py::arg("bvh"));
  m.def("read_bvh", &ma::read_bvh, py::arg("path"), py::call_guard<py::gil_scoped_release>());
  m.def("parse_bvh", &ma::parse_bvh, py::arg("text"), py::arg("source") = "<string>",
        py::call_guard<py::gil_scoped_release>());
  m.def(
      "bvh_to_motion",
      [](const ma::BvhData& bvh) {
        ma::Motion mo;
        {
          py::gil_scoped_release release;
          mo = ma::bvh_to_motion(bvh);
        }
        return py::make_tuple(from_positions(mo.positions), mo.joint_names, mo.fps, mo.parents);
      },
      py::arg("bvh"));
  m.def("retime_bvh", &ma::retime_bvh, py::arg("bvh"), py::arg("warp"), py::arg("frame_time") = 0.0,
        py::call_guard<py::gil_scoped_release>());
  m.def("format_bvh", &ma::format_bvh, py::arg("bvh"));
  m.def("write_bvh", &ma::write_bvh, py::arg("path"), py::arg("bvh"),
        py::call_guard<py::gil_scoped_release>());
}
