#include "motion_align/bvh.hpp"
#include "internal/euler.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <unordered_set>

namespace motion_align {
using internal::euler_near;
using internal::euler_to_matrix;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;

struct Token {
  std::string text;
  int line;
};

// Line-oriented reader: tokens of the current line, with line numbers for errors.
class BvhLexer {
 public:
  BvhLexer(const std::string& text, std::string source) : source_(std::move(source)) {
    std::size_t pos = 0;
    int line = 1;
    const std::size_t n = text.size();
    while (pos <= n) {
      std::size_t end = text.find('\n', pos);
      if (end == std::string::npos) end = n;
      std::vector<Token> tokens;
      std::size_t i = pos;
      while (i < end) {
        while (i < end && is_space(text[i])) ++i;
        std::size_t j = i;
        while (j < end && !is_space(text[j])) ++j;
        if (j > i) tokens.push_back({text.substr(i, j - i), line});
        i = j;
      }
      if (!tokens.empty()) {
        lines_.push_back(std::move(tokens));
        last_line_ = line;
      }
      pos = end + 1;
      ++line;
    }
  }

  bool done() const { return next_ >= lines_.size(); }
  // The next non-empty line, consumed.
  const std::vector<Token>& take_line(const char* expecting) {
    if (done()) fail(last_line_, std::string("unexpected end of file, expected ") + expecting);
    return lines_[next_++];
  }
  const std::vector<Token>& peek_line() const { return lines_[next_]; }
  [[noreturn]] void fail(int line, const std::string& what) const {
    throw std::invalid_argument(source_ + ":" + std::to_string(line) + ": " + what);
  }
  double number(const Token& t) const {
    double value = 0.0;
    const char* begin = t.text.data();
    const char* end = begin + t.text.size();
    if (*begin == '+') ++begin;
    auto [ptr, ec] = std::from_chars(begin, end, value);
    if (ec != std::errc() || ptr != end) fail(t.line, "expected a number, got '" + t.text + "'");
    if (!std::isfinite(value)) fail(t.line, "non-finite number '" + t.text + "'");
    return value;
  }
  int last_line() const { return last_line_; }

 private:
  static bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
  }
  std::string source_;
  std::vector<std::vector<Token>> lines_;
  std::size_t next_ = 0;
  int last_line_ = 1;  // last line with content (for end-of-file errors)
};

bool parse_channel(const std::string& s, Channel* out) {
  static const std::pair<const char*, Channel> kNames[] = {
      {"Xposition", Channel::Xposition}, {"Yposition", Channel::Yposition},
      {"Zposition", Channel::Zposition}, {"Xrotation", Channel::Xrotation},
      {"Yrotation", Channel::Yrotation}, {"Zrotation", Channel::Zrotation}};
  for (const auto& [name, ch] : kNames) {
    if (s == name) {
      *out = ch;
      return true;
    }
  }
  return false;
}

const char* channel_name(Channel c) {
  switch (c) {
    case Channel::Xposition:
      return "Xposition";
    case Channel::Yposition:
      return "Yposition";
    case Channel::Zposition:
      return "Zposition";
    case Channel::Xrotation:
      return "Xrotation";
    case Channel::Yrotation:
      return "Yrotation";
    case Channel::Zrotation:
      return "Zrotation";
  }
  return "?";
}

bool is_rotation(Channel c) {
  return c == Channel::Xrotation || c == Channel::Yrotation || c == Channel::Zrotation;
}
int axis_of(Channel c) {
  return static_cast<int>(c) % 3;
}

class BvhParser {
 public:
  BvhParser(const std::string& text, const std::string& source) : lex_(text, source) {}

  BvhData parse() {
    const auto& first = lex_.take_line("HIERARCHY");
    if (first[0].text != "HIERARCHY") lex_.fail(first[0].line, "expected HIERARCHY");
    if (first.size() > 1) lex_.fail(first[1].line, "unexpected '" + first[1].text + "'");
    for (;;) {
      const auto& line = lex_.take_line("ROOT or MOTION");
      if (line[0].text == "ROOT") {
        parse_joint(line, -1, 0);
      } else if (line[0].text == "MOTION") {
        if (data_.joints.empty()) lex_.fail(line[0].line, "MOTION before any ROOT");
        break;
      } else {
        lex_.fail(line[0].line, "expected ROOT or MOTION, got '" + line[0].text + "'");
      }
    }
    parse_motion();
    return std::move(data_);
  }

 private:
  static constexpr int kMaxDepth = 1000;

  void expect_open_brace(const std::vector<Token>& header, bool brace_on_header) {
    if (brace_on_header) return;
    const auto& line = lex_.take_line("'{'");
    if (line.size() != 1 || line[0].text != "{") {
      lex_.fail(line[0].line, "expected '{' after '" + header[0].text + "'");
    }
  }

  std::string unique_name(const std::string& wanted) {
    std::string name = wanted;
    for (int n = 1; names_.count(name); ++n) name = wanted + std::to_string(n);
    names_.insert(name);
    return name;
  }

  Eigen::Vector3d parse_offset() {
    const auto& line = lex_.take_line("OFFSET");
    if (line[0].text != "OFFSET")
      lex_.fail(line[0].line, "expected OFFSET, got '" + line[0].text + "'");
    if (line.size() != 4)
      lex_.fail(line[0].line, "OFFSET needs 3 numbers, got " + std::to_string(line.size() - 1));
    return {lex_.number(line[1]), lex_.number(line[2]), lex_.number(line[3])};
  }

  void parse_joint(const std::vector<Token>& header, int parent, int depth) {
    const int line_no = header[0].line;
    if (depth > kMaxDepth) lex_.fail(line_no, "hierarchy deeper than " + std::to_string(kMaxDepth));
    bool brace = header.back().text == "{";
    const std::size_t name_end = header.size() - (brace ? 1 : 0);
    if (name_end < 2) lex_.fail(line_no, header[0].text + " without a name");
    std::string name = header[1].text;
    for (std::size_t t = 2; t < name_end; ++t) name += " " + header[t].text;
    if (names_.count(name)) lex_.fail(line_no, "duplicate joint name '" + name + "'");
    names_.insert(name);
    expect_open_brace(header, brace);

    BvhJoint joint;
    joint.name = name;
    joint.parent = parent;
    joint.offset = parse_offset();
    const auto& ch = lex_.take_line("CHANNELS");
    if (ch[0].text != "CHANNELS")
      lex_.fail(ch[0].line, "expected CHANNELS, got '" + ch[0].text + "'");
    if (ch.size() < 2) lex_.fail(ch[0].line, "CHANNELS without a count");
    const double count = lex_.number(ch[1]);
    if (count != std::floor(count) || count < 0 || count > 6) {
      lex_.fail(ch[1].line, "channel count must be 0 to 6, got '" + ch[1].text + "'");
    }
    if (ch.size() != 2 + static_cast<std::size_t>(count)) {
      lex_.fail(ch[0].line, "CHANNELS declares " + ch[1].text + " channels but lists " +
                                std::to_string(ch.size() - 2));
    }
    for (std::size_t t = 2; t < ch.size(); ++t) {
      Channel c;
      if (!parse_channel(ch[t].text, &c))
        lex_.fail(ch[t].line, "unknown channel '" + ch[t].text + "'");
      joint.channels.push_back(c);
    }
    joint.first_channel = channel_count_;
    channel_count_ += static_cast<int>(joint.channels.size());
    const int index = static_cast<int>(data_.joints.size());
    data_.joints.push_back(joint);

    for (;;) {
      const auto& line = lex_.take_line("JOINT, End Site or '}'");
      const std::string& key = line[0].text;
      if (key == "}") {
        if (line.size() > 1) lex_.fail(line[1].line, "unexpected '" + line[1].text + "'");
        return;
      } else if (key == "JOINT") {
        parse_joint(line, index, depth + 1);
      } else if (key == "End") {
        if (line.size() < 2 || line[1].text != "Site")
          lex_.fail(line[0].line, "expected 'End Site'");
        expect_open_brace(line, line.back().text == "{");
        BvhJoint end;
        end.parent = index;
        end.end_site = true;
        end.name = unique_name(name + "_end");
        end.offset = parse_offset();
        end.first_channel = channel_count_;
        const auto& close = lex_.take_line("'}'");
        if (close[0].text != "}") lex_.fail(close[0].line, "expected '}' closing End Site");
        data_.joints.push_back(end);
      } else {
        lex_.fail(line[0].line, "expected JOINT, End Site or '}', got '" + key + "'");
      }
    }
  }

  void parse_motion() {
    const auto& frames_line = lex_.take_line("Frames:");
    if (frames_line[0].text != "Frames:" || frames_line.size() != 2) {
      lex_.fail(frames_line[0].line, "expected 'Frames: <count>'");
    }
    const double declared = lex_.number(frames_line[1]);
    if (declared != std::floor(declared) || declared < 1) {
      lex_.fail(frames_line[0].line,
                "frame count must be a positive integer, got '" + frames_line[1].text + "'");
    }
    const auto& time_line = lex_.take_line("Frame Time:");
    if (time_line.size() != 3 || time_line[0].text != "Frame" || time_line[1].text != "Time:") {
      lex_.fail(time_line[0].line, "expected 'Frame Time: <seconds>'");
    }
    data_.frame_time = lex_.number(time_line[2]);
    if (!(data_.frame_time > 0)) {
      lex_.fail(time_line[0].line, "frame time must be positive, got '" + time_line[2].text + "'");
    }
    // Values are stored as they arrive: nothing is allocated from the declared count. Every
    // frame line is read, also past the declared count, as Blender's importer reads them (real
    // files declare one frame too few); fewer than declared means a truncated file.
    std::vector<double> values;
    std::int64_t frames = 0;
    const std::size_t width = static_cast<std::size_t>(channel_count_);
    while (!lex_.done()) {
      const auto& line = lex_.take_line("frame values");
      if (line.size() != width) {
        lex_.fail(line[0].line, "frame " + std::to_string(frames) + " has " +
                                    std::to_string(line.size()) + " values, expected " +
                                    std::to_string(width) + " (one per channel)");
      }
      for (const Token& t : line) values.push_back(lex_.number(t));
      ++frames;
    }
    if (static_cast<double>(frames) < declared) {
      lex_.fail(lex_.last_line(), "truncated: " + frames_line[1].text + " frames declared, " +
                                      std::to_string(frames) + " found");
    }
    data_.channels.resize(frames, channel_count_);
    if (channel_count_ > 0) {
      data_.channels =
          Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
              values.data(), frames, channel_count_);
    }
  }

  BvhLexer lex_;
  BvhData data_;
  std::unordered_set<std::string> names_;
  int channel_count_ = 0;
};

Eigen::Matrix3d axis_rotation(int axis, double radians) {
  return Eigen::AngleAxisd(radians, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

// Rotation and translation of joint j at frame f (local to its parent). Position channels, where
// the joint has any, are its translation in place of the OFFSET (an axis without a channel is 0),
// as Blender's importer and MotionBuilder read them.
Eigen::Isometry3d local_transform(const BvhData& bvh, int j, int f) {
  const BvhJoint& joint = bvh.joints[j];
  const bool positioned = std::any_of(joint.channels.begin(), joint.channels.end(),
                                      [](Channel c) { return !is_rotation(c); });
  Eigen::Vector3d translation = positioned ? Eigen::Vector3d::Zero() : joint.offset;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  for (std::size_t c = 0; c < joint.channels.size(); ++c) {
    const double v = bvh.channels(f, joint.first_channel + c);
    const Channel ch = joint.channels[c];
    if (is_rotation(ch)) {
      rotation = rotation * axis_rotation(axis_of(ch), v * kDegree);
    } else {
      translation[axis_of(ch)] = v;
    }
  }
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = rotation;
  t.translation() = translation;
  return t;
}

double wrap_near(double angle, double reference) {
  return angle + 2 * kPi * std::round((reference - angle) / (2 * kPi));
}

}  // namespace

BvhData parse_bvh(const std::string& text, const std::string& source) {
  return BvhParser(text, source).parse();
}

BvhData read_bvh(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot open file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw std::invalid_argument(path + ": read error");
  const std::string text = buffer.str();
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw std::invalid_argument(path + ": empty file");
  }
  return parse_bvh(text, path);
}

Eigen::Vector3d internal::euler_near(const Eigen::Matrix3d& rotation, const int axes[3],
                                     const Eigen::Vector3d& near) {
  const Eigen::Vector3d e = rotation.eulerAngles(axes[0], axes[1], axes[2]);
  const bool proper = axes[0] == axes[2];
  const Eigen::Vector3d alt(e[0] + kPi, proper ? -e[1] : kPi - e[1], e[2] + kPi);
  Eigen::Vector3d best;
  double best_d = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& cand : {e, alt}) {
    Eigen::Vector3d c;
    for (int i = 0; i < 3; ++i) c[i] = wrap_near(cand[i], near[i]);
    const double d = (c - near).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

Eigen::Matrix3d internal::euler_to_matrix(const std::vector<Channel>& rotation_order,
                                          const std::vector<double>& degrees) {
  if (rotation_order.size() != degrees.size()) {
    throw std::invalid_argument("euler_to_matrix: one angle per channel needed");
  }
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (std::size_t i = 0; i < degrees.size(); ++i) {
    if (!is_rotation(rotation_order[i])) {
      throw std::invalid_argument("euler_to_matrix: not a rotation channel");
    }
    r = r * axis_rotation(axis_of(rotation_order[i]), degrees[i] * kDegree);
  }
  return r;
}

Motion bvh_to_motion(const BvhData& bvh) {
  const int frames = bvh.frames();
  const int joints = static_cast<int>(bvh.joints.size());
  Motion motion;
  motion.fps = 1.0 / bvh.frame_time;
  motion.positions.resize(frames, 3 * joints);
  for (const BvhJoint& j : bvh.joints) {
    motion.joint_names.push_back(j.name);
    motion.parents.push_back(j.parent);
  }
  std::vector<Eigen::Isometry3d> world(joints);
  for (int f = 0; f < frames; ++f) {
    for (int j = 0; j < joints; ++j) {
      const Eigen::Isometry3d local = local_transform(bvh, j, f);
      const int p = bvh.joints[j].parent;
      world[j] = p < 0 ? local : world[p] * local;
      const Eigen::Vector3d x = world[j].translation();
      motion.positions(f, 3 * j + 0) = x.x();
      motion.positions(f, 3 * j + 1) = -x.z();
      motion.positions(f, 3 * j + 2) = x.y();
    }
  }
  return motion;
}

BvhLocalTransforms bvh_local_transforms(const BvhData& bvh) {
  const int frames = bvh.frames();
  const int joints = static_cast<int>(bvh.joints.size());
  Eigen::Matrix3d axes;  // (x, y, z)_bvh -> (x, -z, y)
  axes << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  BvhLocalTransforms out;
  out.rotations.resize(frames, 4 * joints);
  out.translations.resize(frames, 3 * joints);
  for (int f = 0; f < frames; ++f) {
    for (int j = 0; j < joints; ++j) {
      const Eigen::Isometry3d local = local_transform(bvh, j, f);
      Eigen::Quaterniond q(axes * local.linear() * axes.transpose());
      if (f > 0) {
        const Eigen::Vector4d prev = out.rotations.block<1, 4>(f - 1, 4 * j).transpose();
        if (prev.dot(Eigen::Vector4d(q.w(), q.x(), q.y(), q.z())) < 0) q.coeffs() *= -1;
      }
      out.rotations.block<1, 4>(f, 4 * j) << q.w(), q.x(), q.y(), q.z();
      out.translations.block<1, 3>(f, 3 * j) = (axes * local.translation()).transpose();
    }
  }
  return out;
}

BvhData crop_bvh(const BvhData& bvh, int first, int last) {
  if (first < 0 || last < first || last >= bvh.frames()) {
    throw std::invalid_argument("crop_bvh: frames " + std::to_string(first) + "-" +
                                std::to_string(last) + " are not inside the BVH's 0-" +
                                std::to_string(bvh.frames() - 1));
  }
  BvhData out = bvh;
  out.channels = bvh.channels.middleRows(first, last - first + 1);
  return out;
}

BvhData retime_bvh(const BvhData& bvh, const Warp& warp, double frame_time) {
  if (warp.target_frames() != bvh.frames()) {
    throw std::invalid_argument("retime_bvh: warp targets " + std::to_string(warp.target_frames()) +
                                " frames but the BVH has " + std::to_string(bvh.frames()));
  }
  if (!std::isfinite(frame_time)) throw std::invalid_argument("retime_bvh: frame_time not finite");
  BvhData out;
  out.joints = bvh.joints;
  out.frame_time = frame_time > 0 ? frame_time : bvh.frame_time;
  const int k_out = warp.reference_frames();
  out.channels.resize(k_out, bvh.channels.cols());
  const int last = bvh.frames() - 1;
  for (int k = 0; k < k_out; ++k) {
    const double x = warp.samples()[k];
    const int f = std::min(static_cast<int>(x), std::max(last - 1, 0));
    const int g = std::min(f + 1, last);
    const double u = x - f;
    // Linear interpolation everywhere first (exact for positions and single-axis rotations).
    out.channels.row(k) = (1.0 - u) * bvh.channels.row(f) + u * bvh.channels.row(g);
    for (const BvhJoint& joint : bvh.joints) {
      std::vector<int> rot_cols;
      std::vector<Channel> rot_order;
      for (std::size_t c = 0; c < joint.channels.size(); ++c) {
        if (is_rotation(joint.channels[c])) {
          rot_cols.push_back(joint.first_channel + static_cast<int>(c));
          rot_order.push_back(joint.channels[c]);
        }
      }
      if (rot_cols.size() != 3) continue;
      const int axes[3] = {axis_of(rot_order[0]), axis_of(rot_order[1]), axis_of(rot_order[2])};
      if (axes[0] == axes[1] || axes[1] == axes[2]) continue;
      std::vector<double> a0(3), a1(3);
      Eigen::Vector3d near;
      for (int i = 0; i < 3; ++i) {
        a0[i] = bvh.channels(f, rot_cols[i]);
        a1[i] = bvh.channels(g, rot_cols[i]);
        near[i] = out.channels(k, rot_cols[i]) * kDegree;
      }
      const Eigen::Quaterniond q0(euler_to_matrix(rot_order, a0));
      const Eigen::Quaterniond q1(euler_to_matrix(rot_order, a1));
      const Eigen::Matrix3d r = q0.slerp(u, q1).toRotationMatrix();
      const Eigen::Vector3d e = euler_near(r, axes, near);
      for (int i = 0; i < 3; ++i) out.channels(k, rot_cols[i]) = e[i] / kDegree;
    }
  }
  return out;
}

BvhData bvh_from_rotations(const BvhData& layout, const Eigen::Ref<const RowMatrix>& rotations,
                           const Eigen::Ref<const RowMatrix>& root_positions, double frame_time) {
  const int joints = static_cast<int>(layout.joints.size());
  const Eigen::Index frames = rotations.rows();
  if (rotations.cols() != 4 * joints || root_positions.rows() != frames ||
      root_positions.cols() != 3 || frames < 1)
    throw std::invalid_argument("bvh_from_rotations: rotations must be F x 4J (J = " +
                                std::to_string(joints) + ") and root positions F x 3, F >= 1");
  if (!rotations.allFinite() || !root_positions.allFinite())
    throw std::invalid_argument("bvh_from_rotations: values must be finite");
  if (!(frame_time > 0 && std::isfinite(frame_time)))
    throw std::invalid_argument("bvh_from_rotations: frame_time must be > 0");
  // C: BVH axes -> the library's (x, y, z) -> (x, -z, y).
  Eigen::Matrix3d c;
  c << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  BvhData out;
  out.joints = layout.joints;
  out.frame_time = frame_time;
  int columns = 0;
  for (const BvhJoint& j : layout.joints)
    columns = std::max(columns, j.first_channel + static_cast<int>(j.channels.size()));
  out.channels =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>::Zero(frames, columns);
  const auto world = [&](Eigen::Index f, int j) -> Eigen::Matrix3d {
    Eigen::Quaterniond q(rotations(f, 4 * j), rotations(f, 4 * j + 1), rotations(f, 4 * j + 2),
                         rotations(f, 4 * j + 3));
    if (q.norm() == 0.0) throw std::invalid_argument("bvh_from_rotations: a zero rotation");
    return q.normalized().toRotationMatrix();
  };
  for (Eigen::Index f = 0; f < frames; ++f) {
    for (int j = 0; j < joints; ++j) {
      const BvhJoint& joint = layout.joints[j];
      if (joint.channels.empty()) continue;
      const Eigen::Matrix3d parent =
          joint.parent >= 0 ? world(f, joint.parent) : Eigen::Matrix3d::Identity();
      const Eigen::Matrix3d local = c.transpose() * parent.transpose() * world(f, j) * c;
      const Eigen::Vector3d place =
          joint.parent < 0 ? Eigen::Vector3d(c.transpose() * root_positions.row(f).transpose())
                           : joint.offset;
      std::vector<int> rot_cols;
      std::vector<Channel> rot_order;
      for (std::size_t i = 0; i < joint.channels.size(); ++i) {
        const int col = joint.first_channel + static_cast<int>(i);
        const Channel ch = joint.channels[i];
        if (is_rotation(ch)) {
          rot_cols.push_back(col);
          rot_order.push_back(ch);
        } else {
          out.channels(f, col) = place[axis_of(ch)];
        }
      }
      if (rot_cols.empty()) continue;
      if (rot_cols.size() != 3)
        throw std::invalid_argument("bvh_from_rotations: joint '" + joint.name +
                                    "' does not have three rotation channels");
      const int axes[3] = {axis_of(rot_order[0]), axis_of(rot_order[1]), axis_of(rot_order[2])};
      Eigen::Vector3d near = Eigen::Vector3d::Zero();
      if (f > 0)
        for (int i = 0; i < 3; ++i) near[i] = out.channels(f - 1, rot_cols[i]) * kDegree;
      const Eigen::Vector3d e = euler_near(local, axes, near);
      for (int i = 0; i < 3; ++i) out.channels(f, rot_cols[i]) = e[i] / kDegree;
    }
  }
  return out;
}

std::string format_bvh(const BvhData& bvh) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(6);
  os << "HIERARCHY\n";
  const int n = static_cast<int>(bvh.joints.size());
  std::vector<std::vector<int>> children(n);
  for (int j = 0; j < n; ++j) {
    if (bvh.joints[j].parent >= 0) children[bvh.joints[j].parent].push_back(j);
  }
  // Iterative depth-first writer (deep hierarchies must not overflow the stack).
  struct Item {
    int joint;
    bool close;
    int depth;
  };
  std::vector<Item> stack;
  for (int j = n - 1; j >= 0; --j) {
    if (bvh.joints[j].parent < 0) stack.push_back({j, false, 0});
  }
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    const std::string pad(static_cast<std::size_t>(it.depth), '\t');
    if (it.close) {
      os << pad << "}\n";
      continue;
    }
    const BvhJoint& j = bvh.joints[it.joint];
    if (j.end_site) {
      os << pad << "End Site\n" << pad << "{\n";
    } else {
      os << pad << (j.parent < 0 ? "ROOT " : "JOINT ") << j.name << "\n" << pad << "{\n";
    }
    os << pad << "\tOFFSET " << j.offset.x() << " " << j.offset.y() << " " << j.offset.z() << "\n";
    if (!j.end_site) {
      os << pad << "\tCHANNELS " << j.channels.size();
      for (Channel c : j.channels) os << " " << channel_name(c);
      os << "\n";
    }
    stack.push_back({it.joint, true, it.depth});
    const auto& kids = children[it.joint];
    for (auto c = kids.rbegin(); c != kids.rend(); ++c) stack.push_back({*c, false, it.depth + 1});
  }
  os << "MOTION\nFrames: " << bvh.frames() << "\n";
  os << std::setprecision(8) << "Frame Time: " << bvh.frame_time << "\n" << std::setprecision(6);
  for (int f = 0; f < bvh.frames(); ++f) {
    for (Eigen::Index c = 0; c < bvh.channels.cols(); ++c) {
      if (c) os << ' ';
      os << bvh.channels(f, c);
    }
    os << "\n";
  }
  return os.str();
}

void write_bvh(const std::string& path, const BvhData& bvh) {
  const std::string text = format_bvh(bvh);
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::invalid_argument(path + ": cannot open for writing");
  out << text;
  if (!out) throw std::invalid_argument(path + ": write error");
}

}  // namespace motion_align
