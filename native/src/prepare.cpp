// prepare(): how the joints correspond, the frame (the floor's turn fitted with the warp), the
// mirror image, the features, the keyframes, canonical time warping's projections and the
// stiffness' mismatch; once per pair of motions.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "internal/cross.hpp"
#include "internal/grid_dp.hpp"
#include "internal/joint_pairs.hpp"
#include "internal/joint_sets.hpp"
#include "motion_align/problem.hpp"

namespace motion_align {
namespace {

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

std::string mapped_list(const JointMap& map) {
  std::string out;
  for (std::size_t c = 0; c < map.joint.size(); ++c) {
    if (map.joint[c] >= 0) out += (out.empty() ? "" : ", ") + canonical_joints()[c];
  }
  return out.empty() ? "none" : out;
}

// The features of the elastic methods.
void elastic_features(const Motion& a, const Motion& b, Method method, const AlignOptions& o,
                      RowMatrix* q1, RowMatrix* q2) {
  auto features = [&](const Motion& m) {
    if (method == Method::MovingFrames) return moving_frames(m, o.moving);
    if (method == Method::SrvtS2) return srvt_s2(m, o.srvt);
    return srvt_r3(m, o.srvt);  // srvt_r3, and ctw's start
  };
  *q1 = features(a);
  *q2 = features(b);
}

// `m` turned by `heading` about the vertical through `from` and moved so that `from` goes to
// `to`.
Motion turned(const Motion& m, double heading, const Eigen::Vector2d& from,
              const Eigen::Vector2d& to) {
  Motion out = m;
  const double c = std::cos(heading), s = std::sin(heading);
  for (int k = 0; k < m.frames(); ++k) {
    for (int j = 0; j < m.joints(); ++j) {
      const double x = m.positions(k, 3 * j) - from.x(), y = m.positions(k, 3 * j + 1) - from.y();
      out.positions(k, 3 * j) = c * x - s * y + to.x();
      out.positions(k, 3 * j + 1) = s * x + c * y + to.y();
    }
  }
  return out;
}

// The 2-D Procrustes fit of the target's horizontal positions onto the reference's over the
// frames the warp pairs (reference frames r0.., target frames from t0; linear in time between
// target frames): the turn (radians) and both centroids.
struct FloorFit {
  double heading = 0.0;
  Eigen::Vector2d reference_centre = Eigen::Vector2d::Zero();
  Eigen::Vector2d target_centre = Eigen::Vector2d::Zero();
};
FloorFit floor_fit(const Motion& a, const Motion& b, const Warp& warp, int r0, int t0) {
  const int count = warp.reference_frames();
  const int joints = a.joints();
  Eigen::MatrixX2d pa(static_cast<Eigen::Index>(count) * joints, 2), pb(pa.rows(), 2);
  for (int k = 0; k < count; ++k) {
    const double t = std::clamp(t0 + warp.samples()[k], 0.0, b.frames() - 1.0);
    const int lo = std::min(static_cast<int>(t), b.frames() - 1);
    const int hi = std::min(lo + 1, b.frames() - 1);
    const double f = t - lo;
    for (int j = 0; j < joints; ++j) {
      const Eigen::Index row = static_cast<Eigen::Index>(k) * joints + j;
      pa.row(row) = a.position(r0 + k, j).head<2>().transpose();
      pb.row(row) =
          ((1.0 - f) * b.position(lo, j).head<2>() + f * b.position(hi, j).head<2>()).transpose();
    }
  }
  FloorFit fit;
  fit.reference_centre = pa.colwise().mean().transpose();
  fit.target_centre = pb.colwise().mean().transpose();
  const Eigen::MatrixX2d ca = pa.rowwise() - fit.reference_centre.transpose();
  const Eigen::MatrixX2d cb = pb.rowwise() - fit.target_centre.transpose();
  const Eigen::Matrix2d h = cb.transpose() * ca;  // sum of b a^T
  fit.heading = std::atan2(h(0, 1) - h(1, 0), h(0, 0) + h(1, 1));
  return fit;
}

double angle_difference(double a, double b) {
  return std::remainder(a - b, 2.0 * M_PI);
}

// One variant of the pair (the target as recorded, or its mirror image) brought to the point
// where features are made: both motions on the joints used, in the frame, corresponded.
struct Variant {
  Problem problem;        // everything but the features and estimates
  Motion a, b;            // the joints used, in order
  Motion full_a, full_b;  // every joint (canonical: the canonical joints), for keyframes
};

Variant corresponded(const Motion& reference, const Motion& target, const AlignOptions& o,
                     FeatureFrame frame, bool mirrored) {
  Variant v;
  Problem& p = v.problem;
  p.frame = frame;
  p.mirrored = mirrored;
  const Motion tgt = mirrored ? mirrored_motion(target, o.target_map) : target;
  // Body and height transform the positions per frame; world and floor keep them (the floor's
  // turn is fitted later, with the warp).
  const bool per_frame = frame == FeatureFrame::Body || frame == FeatureFrame::Height;
  const FeatureFrame transform = per_frame ? frame : FeatureFrame::World;
  BodyTrack reference_body, target_body;
  if (frame == FeatureFrame::Body) {
    reference_body = body_track(reference, o.reference_map);
    target_body = body_track(tgt, o.target_map);
    p.reference_heading = reference_body.heading;
    p.target_heading = target_body.heading;
    p.reference_hips = reference_body.hips;
    p.target_hips = target_body.hips;
  }
  p.match = resolved_match(reference, tgt, o);
  // Each side's own joint per column of full_a / full_b (their names, or "#j").
  std::vector<std::string> own_a, own_b;
  if (p.match == Match::Canonical) {
    const JointMap rm = map_joints(reference, o.reference_map);
    const JointMap tm = map_joints(tgt, o.target_map);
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
    Motion ca = canonical_motion(reference, rc);
    Motion cb = canonical_motion(tgt, tc);
    // The canonical motions' own maps: joint i is the i-th kept canonical joint.
    JointMap own;
    own.joint.assign(rc.joint.size(), -1);
    own.source.assign(rc.joint.size(), MapSource::Name);
    for (std::size_t c = 0, i = 0; c < rc.joint.size(); ++c) {
      if (rc.joint[c] < 0) continue;
      own.joint[c] = static_cast<int>(i++);
      own_a.push_back(internal::joint_label(reference, rc.joint[c]));
      own_b.push_back(internal::joint_label(tgt, tc.joint[c]));
    }
    // The target on the reference's proportions and size; place and heading only as recorded
    // (world): the floor fits its turn, body and height are blind to them.
    NormalizeOptions normalize = o.normalize;
    if (frame != FeatureFrame::World) normalize.heading = normalize.translation = false;
    p.normalization = normalization(ca, own, cb, own, normalize);
    cb = apply_normalization(cb, p.normalization);
    v.full_a = motion_in_frame(ca, transform);
    v.full_b = motion_in_frame(cb, transform);
    p.reference_map = rm;
    p.target_map = tm;
  } else {
    // The motions themselves: their body tracks are known.
    const bool body = frame == FeatureFrame::Body;
    v.full_a =
        motion_in_frame(reference, transform, o.reference_map, body ? &reference_body : nullptr);
    v.full_b = motion_in_frame(tgt, transform, o.target_map, body ? &target_body : nullptr);
    for (int j = 0; j < v.full_a.joints(); ++j) own_a.push_back(internal::joint_label(v.full_a, j));
    for (int j = 0; j < v.full_b.joints(); ++j) own_b.push_back(internal::joint_label(v.full_b, j));
  }
  require_motion(v.full_a, "reference");
  require_motion(v.full_b, "target");
  // The joints the features read: given, gram's active set, or every one both have.
  std::vector<std::string> joints = o.joints;
  if (o.method == Method::Gram && joints.empty() && !v.full_a.joint_names.empty()) {
    joints = internal::default_gram_joints(v.full_a);
  }
  const JointPairs pairs = internal::resolve_joints(v.full_a, v.full_b, joints);
  v.a = select_joints(v.full_a, pairs.reference);
  v.b = select_joints(v.full_b, pairs.target);
  p.joints_used = pairs.names;
  for (int j : pairs.reference) p.reference_joints.push_back(own_a[j]);
  for (int j : pairs.target) p.target_joints.push_back(own_b[j]);
  return v;
}

// The grid of a variant's features (elastic: q1/q2 of the problem; gram: its motions).
internal::Grid grid_of(const Problem& p) {
  return p.options.method == Method::Gram
             ? internal::frame_cost_grid(p.gram_reference, p.gram_target, p.cross)
             : internal::elastic_grid(p.q1, p.q2, p.cross);
}

// prepare()'s estimate of a problem, on the estimate's cells (estimate_size).
internal::Estimate estimate_of(const Problem& p, const AlignOptions& o) {
  const internal::Grid grid = grid_of(p);
  return internal::estimate(grid, o, internal::estimate_size(grid, o));
}

// The features of a variant for its method (ctw: srvt_r3, its start).
void make_features(Variant& v, const AlignOptions& o) {
  Problem& p = v.problem;
  if (o.method == Method::Gram) {
    p.gram_reference = v.a;
    p.gram_target = v.b;
  } else if (o.method != Method::Keyframes) {
    elastic_features(v.a, v.b, o.method == Method::Ctw ? Method::SrvtR3 : o.method, o, &p.q1,
                     &p.q2);
  }
}

// Elastic features (F x 3J) of a motion turned by `heading` (radians) about the vertical, from
// its own: the turn applied to each joint's feature. Exact for the methods whose turn matters
// (MethodTraits::turn_matters): their features turn with the motion and ignore a shift.
RowMatrix turned_features(const RowMatrix& q, double heading) {
  const double c = std::cos(heading), s = std::sin(heading);
  RowMatrix out = q;
  for (Eigen::Index j = 0; j + 2 < q.cols(); j += 3) {
    out.col(j) = c * q.col(j) - s * q.col(j + 1);
    out.col(j + 1) = s * q.col(j) + c * q.col(j + 1);
  }
  return out;
}

// The floor frame: the turn and shift of the target fitted with the warp, a 2-D Procrustes fit
// of the paired frames and a coarse DP in turn, from the fit of the linear pairing, until the
// turn moves by less than 0.05 degrees (at most 8 rounds), then once more on the estimate's own
// cells and slopes, whose energy is the mismatch. The rounds before the last only bring the turn
// near (the last fit moves it by a fraction of a degree whatever they found): a quarter of the
// estimate's cells and slopes of 2 frames at most (if the grid allows). The features are computed
// once and turned each round. The last estimate is kept.
internal::Estimate fit_floor(Variant& v, const AlignOptions& o, std::int64_t* cells) {
  Problem& p = v.problem;
  const Motion original = v.b;
  FloorFit fit = floor_fit(v.a, original, Warp::linear(v.a.frames(), original.frames()), 0, 0);
  internal::Estimate est;
  constexpr int kRounds = 8;
  const double settled = 0.05 * M_PI / 180.0;
  const bool turning = traits_of(o.method).turn_matters;
  RowMatrix own;            // the original target's features
  AlignOptions coarse = o;  // the rounds before the last: slopes up to 2 frames, or as steep as
                            // the coarse grid's sides need
  std::int64_t coarse_cells = 0;
  if (turning) {
    make_features(v, o);
    const internal::Grid grid = grid_of(p);
    coarse_cells = internal::estimate_size(grid, o) / 4;
    const auto [nc, mc] = internal::coarse_size(grid, coarse_cells);
    const double steep =
        std::max((mc - 1.0) / std::max(1, nc - 1), (nc - 1.0) / std::max(1, mc - 1));
    coarse.dp.neighbourhood =
        std::min(o.dp.neighbourhood, std::max(2, static_cast<int>(std::ceil(steep))));
    own = std::move(p.q2);
  }
  int rounds = turning ? kRounds + 1 : 1;
  for (int round = 1; round <= rounds; ++round) {
    if (turning) {
      p.q2 = turned_features(own, fit.heading);
    } else {
      v.b = turned(original, fit.heading, fit.target_centre, fit.reference_centre);
      make_features(v, o);
    }
    const bool last = round == rounds;
    est = last ? estimate_of(p, o) : internal::estimate(grid_of(p), coarse, coarse_cells);
    *cells += est.cells;
    p.turn.rounds = round;
    const FloorFit next =
        floor_fit(v.a, original, est.warp, est.reference_range.first, est.target_range.first);
    const bool done = std::abs(angle_difference(next.heading, fit.heading)) < settled;
    fit = next;
    if (last) break;
    if (done) rounds = round + 1;  // settled: the last round on the estimate's cells
  }
  v.b = turned(original, fit.heading, fit.target_centre, fit.reference_centre);
  v.full_b = turned(v.full_b, fit.heading, fit.target_centre, fit.reference_centre);
  if (turning) {
    p.q2 = turned_features(own, fit.heading);
  } else {
    make_features(v, o);
  }
  p.turn.frame = FeatureFrame::Floor;
  p.turn.heading = fit.heading;
  p.turn.translation = fit.reference_centre - fit.target_centre;
  return est;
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

// The columns of `x` that vary (a height-only frame leaves x and y constant).
RowMatrix varying_columns(const RowMatrix& x) {
  std::vector<Eigen::Index> keep;
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    if (x.col(c).maxCoeff() - x.col(c).minCoeff() > 1e-12) keep.push_back(c);
  }
  RowMatrix out(x.rows(), static_cast<Eigen::Index>(keep.size()));
  for (std::size_t i = 0; i < keep.size(); ++i) {
    out.col(static_cast<Eigen::Index>(i)) = x.col(keep[i]);
  }
  return out;
}

// Canonical time warping: from the srvt_r3 warp, a regularised CCA of the positions the warp
// pairs and the elastic DP of the SRVT of the projected sequences in turn, while the energy
// falls. The problem's features become the last round's projections; the joints' own stay for
// the refinement.
void canonical_time_warping(Variant& v, const AlignOptions& o, std::int64_t* cells) {
  Problem& p = v.problem;
  p.joint_q1 = p.q1;
  p.joint_q2 = p.q2;
  const RowMatrix x = varying_columns(v.a.positions);
  const RowMatrix y = varying_columns(v.b.positions);
  const int k =
      std::min<int>(o.ctw.dimensions, static_cast<int>(std::min(x.cols(), y.cols())) / 3 * 3);
  if (k < 3 || o.ctw.iterations == 0) return;
  internal::DpPlan plan;
  plan.options = o.dp;
  plan.options.anchors.clear();
  plan.options.anchor_tolerances.clear();
  plan.options.window = {};
  plan.options.keep_energy_field = false;
  const auto solve_joints = [&](const internal::Grid& g) {
    internal::LevelResult r =
        internal::grid_dp(g, plan, Combine::Stacked, o.ends, o.reference_ends);
    *cells += r.cells;
    return r;
  };
  internal::LevelResult current = solve_joints(internal::elastic_grid(p.joint_q1, p.joint_q2));
  AlignOptions inner = o;
  inner.method = Method::SrvtR3;
  double last = std::numeric_limits<double>::infinity();
  for (int round = 0; round < o.ctw.iterations; ++round) {
    const auto [r0, r1] = current.reference_range;
    const auto [t0, t1] = current.target_range;
    const CanonicalProjection cp =
        canonical_correlation(x.middleRows(r0, r1 - r0 + 1), y.middleRows(t0, t1 - t0 + 1),
                              current.warp, k, o.ctw.regularization);
    const RowMatrix px = (x.rowwise() - cp.reference_mean) * cp.reference_weights;
    const RowMatrix py = (y.rowwise() - cp.target_mean) * cp.target_weights;
    RowMatrix q1, q2;
    elastic_features(projected_motion(px, v.a.fps), projected_motion(py, v.b.fps), Method::SrvtR3,
                     inner, &q1, &q2);
    internal::LevelResult r = solve_joints(internal::elastic_grid(q1, q2));
    if (!(r.energy < last)) break;
    last = r.energy;
    current = std::move(r);
    p.q1 = std::move(q1);
    p.q2 = std::move(q2);
    p.ctw_rounds = round + 1;
    p.ctw_correlations = cp.correlations;
  }
}

// The joints of `names` in `m`: by name, or "#j" for an unnamed motion.
std::vector<int> labelled_joints(const Motion& m, const std::vector<std::string>& names,
                                 const char* what) {
  if (!m.joint_names.empty()) return joint_indices(m, names, what);
  std::vector<int> out;
  for (const auto& n : names) out.push_back(std::stoi(n.substr(1)));
  return out;
}

// The keyframe correspondences and the elevations they are judged by.
void keyframes_of(Variant& v, const AlignOptions& o) {
  Problem& p = v.problem;
  p.keyframes = keyframe_correspondences(v.full_a, v.full_b, o, &p.keyframe_joints);
  if (o.method != Method::Keyframes) return;
  const std::vector<int> ra = labelled_joints(v.full_a, p.keyframe_joints, "reference");
  const std::vector<int> rb = labelled_joints(v.full_b, p.keyframe_joints, "target");
  p.keyframe_reference.resize(v.full_a.frames(), static_cast<Eigen::Index>(ra.size()));
  p.keyframe_target.resize(v.full_b.frames(), static_cast<Eigen::Index>(rb.size()));
  for (std::size_t j = 0; j < ra.size(); ++j) {
    p.keyframe_reference.col(static_cast<Eigen::Index>(j)) = v.full_a.positions.col(3 * ra[j] + 2);
    p.keyframe_target.col(static_cast<Eigen::Index>(j)) = v.full_b.positions.col(3 * rb[j] + 2);
  }
}

FeatureFrame resolved_frame(const Motion& reference, const Motion& target, const AlignOptions& o) {
  if (o.frame != FeatureFrame::Auto) return o.frame;
  if (o.method == Method::Keyframes) return FeatureFrame::World;
  const bool bodies = has_body(reference, o.reference_map) && has_body(target, o.target_map);
  return bodies ? FeatureFrame::Body : FeatureFrame::Floor;
}

}  // namespace

Problem prepare(const Motion& reference, const Motion& target, const AlignOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  validate_motion(reference, "reference");
  validate_motion(target, "target");
  require_motion(reference, "reference");
  require_motion(target, "target");
  AlignOptions o = options;
  // Automatic smoothing is none with free ends: smoothed across the join of a match and the
  // unrelated material around it, the features near the join change and the match's ends
  // shrink by the half-window (docs/methods.md, "Free ends").
  if (o.ends != Ends::Pinned || o.reference_ends != Ends::Pinned) {
    if (o.srvt.smoothing < 0) o.srvt.smoothing = 0;
    if (o.moving.smoothing < 0) o.moving.smoothing = 0;
  }
  const FeatureFrame frame = resolved_frame(reference, target, o);
  std::vector<bool> mirrors{o.mirror == Mirror::On};
  if (o.mirror == Mirror::Auto) mirrors = {false, true};
  std::int64_t cells = 0;
  Variant best;
  internal::Estimate best_estimate;
  bool estimated = false;
  double best_energy = std::numeric_limits<double>::infinity();
  for (bool mirrored : mirrors) {
    Variant v = corresponded(reference, target, o, frame, mirrored);
    v.problem.options = o;
    internal::Estimate est;
    bool has_estimate = false;
    if (frame == FeatureFrame::Floor && o.method != Method::Keyframes) {
      est = fit_floor(v, o, &cells);
      has_estimate = true;
    } else {
      make_features(v, o);
    }
    if (mirrors.size() > 1) {
      // Auto: both ways with the same features (ctw: its srvt_r3 start), the lower energy wins.
      if (!has_estimate) {
        est = o.method == Method::Keyframes ? internal::Estimate{} : estimate_of(v.problem, o);
        cells += est.cells;
        has_estimate = true;
      }
      if (est.normalized_energy < best_energy) {
        best_energy = est.normalized_energy;
        best = std::move(v);
        best_estimate = est;
        estimated = true;
      }
    } else {
      best = std::move(v);
      best_estimate = est;
      estimated = has_estimate;
    }
  }
  Problem& p = best.problem;
  p.reference_frames = reference.frames();
  p.target_frames = target.frames();
  p.reference_fps = reference.fps;
  p.target_fps = target.fps;
  if (o.method == Method::Keyframes || o.anchored) keyframes_of(best, o);
  if (o.method == Method::Ctw) {
    canonical_time_warping(best, o, &cells);
    estimated = false;  // the features are the projections now
  }
  if (o.method != Method::Keyframes) {
    const std::int64_t grid = static_cast<std::int64_t>(p.reference_frames) * p.target_frames;
    const bool stacked =
        o.method == Method::Gram || o.combine == Combine::Stacked || o.method == Method::Ctw;
    if (stacked && grid <= o.coarse_to_fine_cells) {
      p.cross = std::make_shared<const RowMatrix>(
          o.method == Method::Gram ? gram_frame_costs(p.gram_reference, p.gram_target)
                                   : internal::cross_products(p.q1, p.q2, o.dp.threads));
    }
    if (stiffness_of(o) > 0) {
      if (!estimated) {
        best_estimate = estimate_of(p, o);
        cells += best_estimate.cells;
      }
      p.mismatch = best_estimate.normalized_energy;
    }
  }
  p.cells = cells;
  return std::move(best.problem);
}

}  // namespace motion_align
