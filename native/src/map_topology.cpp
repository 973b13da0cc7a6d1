// map_joints() by topology: legs, spine and arms from the hierarchy and the mean pose.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "internal/rig_mapping.hpp"

namespace motion_align::internal {
namespace {

// For every joint, the summed segment length of its longest branch down to a leaf.
std::vector<double> reaches(const std::vector<std::vector<int>>& children,
                            const std::vector<int>& parents, const Pose& pose) {
  const int n = static_cast<int>(children.size());
  std::vector<int> order;  // parents before children
  for (int r = 0; r < n; ++r) {
    if (parents[r] >= 0) continue;
    for (std::vector<int> stack{r}; !stack.empty();) {
      const int j = stack.back();
      stack.pop_back();
      order.push_back(j);
      stack.insert(stack.end(), children[j].begin(), children[j].end());
    }
  }
  std::vector<double> reach(n, 0.0);
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    for (int c : children[*it]) reach[*it] = std::max(reach[*it], segment(pose, *it, c) + reach[c]);
  }
  return reach;
}

// The chain from `start` down its longest branch (by summed segment length) to a leaf.
std::vector<int> main_chain(const std::vector<std::vector<int>>& children,
                            const std::vector<double>& reach, const Pose& pose, int start) {
  std::vector<int> chain{start};
  for (int at = start; !children[at].empty();) {
    int next = children[at][0];
    for (int c : children[at]) {
      if (segment(pose, at, c) + reach[c] > segment(pose, at, next) + reach[next]) next = c;
    }
    chain.push_back(next);
    at = next;
  }
  return chain;
}

// A limb chain from `attach` (hips or a spine joint), coincident joints collapsed onto the first.
std::vector<int> collapsed_chain(int attach, const std::vector<int>& chain, const Pose& pose) {
  std::vector<int> out{attach};
  for (int j : chain) {
    if (segment(pose, out.back(), j) > 1e-3 * pose.height) out.push_back(j);
  }
  return out;
}

double pair_length(const std::vector<int>& c, std::size_t i, const Pose& pose) {
  return i + 2 < c.size() ? segment(pose, c[i], c[i + 1]) + segment(pose, c[i + 1], c[i + 2]) : -1;
}

// Joints of a pair of limbs (legs or arms), each given as its chain below `attach`: after the
// first segment (pelvis or clavicle), the two consecutive segments of largest summed length are
// thigh and shin (upper arm and forearm), at the same place in both limbs (the sum over both
// decides, so one odd bone does not); the joints around them follow. Returns per limb
// [before, a, b, c, after] (-1 where absent); `before` is the chain's first joint when not `a`.
std::array<std::array<int, 5>, 2> limb_pair(const std::array<int, 2>& attach,
                                            const std::array<std::vector<int>, 2>& chains,
                                            const Pose& pose) {
  std::array<std::vector<int>, 2> c;
  for (int s = 0; s < 2; ++s) c[s] = collapsed_chain(attach[s], chains[s], pose);
  auto best_index = [&](auto length) {
    std::size_t best = 0;
    double best_len = -1;
    for (std::size_t i = 1; i + 2 < std::max(c[0].size(), c[1].size()); ++i) {
      const double len = length(i);
      if (len > best_len) {
        best_len = len;
        best = i;
      }
    }
    return best_len > 0 ? best : 0;
  };
  const std::size_t shared = best_index([&](std::size_t i) {
    const double a = pair_length(c[0], i, pose), b = pair_length(c[1], i, pose);
    return a < 0 || b < 0 ? -1.0 : a + b;
  });
  std::array<std::array<int, 5>, 2> out;
  for (int s = 0; s < 2; ++s) {
    out[s] = {-1, -1, -1, -1, -1};
    const std::size_t i =
        shared > 0 ? shared : best_index([&](std::size_t k) { return pair_length(c[s], k, pose); });
    if (i == 0) continue;
    out[s][0] = chains[s].front() != c[s][i] ? chains[s].front() : -1;
    out[s][1] = c[s][i];
    out[s][2] = c[s][i + 1];
    out[s][3] = c[s][i + 2];
    out[s][4] = i + 3 < c[s].size() ? c[s][i + 3] : -1;
  }
  return out;
}

}  // namespace

JointMap map_by_topology(const Motion& m, const Pose& pose) {
  JointMap map;
  map.joint.assign(kCanonCount, -1);
  map.source.assign(kCanonCount, MapSource::None);
  map.method = "none";
  const int n = m.joints();
  const auto& parents = m.parents;
  std::vector<std::vector<int>> children(n);
  for (int j = 0; j < n; ++j) {
    if (parents[j] >= 0) children[parents[j]].push_back(j);
  }
  const std::vector<double> reach = reaches(children, parents, pose);
  auto subtree_leaves = [&](int root) {
    std::vector<int> leaves, stack{root};
    while (!stack.empty()) {
      const int j = stack.back();
      stack.pop_back();
      if (children[j].empty()) leaves.push_back(j);
      for (int c : children[j]) stack.push_back(c);
    }
    return leaves;
  };
  auto lowest = [&](const std::vector<int>& joints) {
    int best = -1;
    for (int j : joints) {
      if (best < 0 || pose.mean(j, 2) < pose.mean(best, 2)) best = j;
    }
    return best;
  };
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  std::vector<int> leaves;
  for (int j = 0; j < n; ++j) {
    if (children[j].empty()) leaves.push_back(j);
  }
  // Hips: walking up from the lowest leaf, the first joint with another branch reaching as low.
  const int foot_a = lowest(leaves);
  int hips = -1, foot_b = -1;
  for (int at = foot_a; parents[at] >= 0 && hips < 0; at = parents[at]) {
    const int up = parents[at];
    for (int c : children[up]) {
      if (c == at) continue;
      const int low = lowest(subtree_leaves(c));
      if (pose.mean(low, 2) < pose.mean(foot_a, 2) + 0.25 * pose.height &&
          pose.mean(low, 2) < pose.mean(up, 2) - 0.25 * pose.height) {
        hips = up;
        foot_b = low;
        break;
      }
    }
  }
  if (hips < 0) return map;
  auto branch_of = [&](int leaf) {  // hips' child on the way to the leaf
    int x = leaf;
    while (parents[x] != hips) x = parents[x];
    return x;
  };
  const int leg_roots[2] = {branch_of(foot_a), branch_of(foot_b)};
  // Spine: the path to the highest leaf outside the legs.
  int top = -1;
  for (int j : leaves) {
    if (!is_ancestor(parents, hips, j) || is_ancestor(parents, leg_roots[0], j) ||
        is_ancestor(parents, leg_roots[1], j)) {
      continue;
    }
    if (top < 0 || pose.mean(j, 2) > pose.mean(top, 2)) top = j;
  }
  if (top < 0) return map;
  const std::vector<int> spine_path = path_down(parents, hips, top);
  // Arms: the two longest branches hanging off the spine path (not the legs).
  std::vector<std::pair<double, int>> branches;
  for (int s : spine_path) {
    for (int c : children[s]) {
      if (std::find(spine_path.begin(), spine_path.end(), c) != spine_path.end()) continue;
      const std::vector<int> chain = main_chain(children, reach, pose, c);
      double len = segment(pose, s, c);
      for (std::size_t i = 1; i < chain.size(); ++i) len += segment(pose, chain[i - 1], chain[i]);
      branches.emplace_back(len, c);
    }
  }
  std::sort(branches.rbegin(), branches.rend());
  map.method = "topology";
  auto put = [&](int canon, int j) {
    if (j >= 0) {
      map.joint[canon] = j;
      map.source[canon] = MapSource::Topology;
    }
  };
  put(kHips, hips);
  auto legs = limb_pair({hips, hips},
                        {main_chain(children, reach, pose, leg_roots[0]),
                         main_chain(children, reach, pose, leg_roots[1])},
                        pose);
  const bool has_arms = branches.size() >= 2;
  std::array<std::array<int, 5>, 2> arms{};
  if (has_arms) {
    const int a = branches[0].second, b = branches[1].second;
    arms = limb_pair({parents[a], parents[b]},
                     {main_chain(children, reach, pose, a), main_chain(children, reach, pose, b)},
                     pose);
  }
  // Left and right: left = up x forward, forward from the toes, else the knees, else the travel.
  Eigen::Vector3d forward = Eigen::Vector3d::Zero();
  for (int s = 0; s < 2; ++s) {
    if (legs[s][4] >= 0)
      forward += (pose.mean.row(legs[s][4]) - pose.mean.row(legs[s][3])).transpose();
  }
  forward.z() = 0;
  if (forward.norm() < 0.02 * pose.height) {  // no toes: knees bend forward
    for (int s = 0; s < 2; ++s) {
      if (legs[s][3] < 0) continue;
      forward += (pose.mean.row(legs[s][2]) -
                  0.5 * (pose.mean.row(legs[s][1]) + pose.mean.row(legs[s][3])))
                     .transpose();
    }
    forward.z() = 0;
  }
  if (forward.norm() < 0.02 * pose.height) {
    const auto h = m.positions.middleCols(3 * hips, 3);
    forward = (h.row(h.rows() - 1) - h.row(0)).transpose();
    forward.z() = 0;
    map.sides_guessed = forward.norm() < 0.1 * pose.height;
  }
  const Eigen::Vector3d left = Eigen::Vector3d::UnitZ().cross(forward);
  auto leftness = [&](const std::array<int, 5>& limb) {  // of its three main joints
    double sum = 0;
    for (int i = 1; i <= 3; ++i) sum += limb[i] < 0 ? 0.0 : pose.mean.row(limb[i]).dot(left);
    return sum;
  };
  if (leftness(legs[0]) < leftness(legs[1])) std::swap(legs[0], legs[1]);
  if (has_arms && leftness(arms[0]) < leftness(arms[1])) std::swap(arms[0], arms[1]);
  for (int s = 0; s < 2; ++s) {
    put(limb(s, kThigh), legs[s][1]);
    put(limb(s, kShin), legs[s][2]);
    put(limb(s, kFoot), legs[s][3]);
    put(limb(s, kToe), legs[s][4]);
    if (!has_arms) continue;
    put(limb(s, kShoulder), arms[s][0]);
    put(limb(s, kUpperArm), arms[s][1]);
    put(limb(s, kForearm), arms[s][2]);
    put(limb(s, kHand), arms[s][3]);
  }
  // Chest: where the arms hang from the spine path; neck and head above it.
  if (has_arms) {
    const int chest = common_ancestor(parents, branches[0].second, branches[1].second);
    const auto at = std::find(spine_path.begin(), spine_path.end(), chest);
    if (at != spine_path.end()) {
      put(kChest, chest);
      std::vector<int> above(at + 1, spine_path.end());
      // The head is where the face's bones (eyes, jaw, ...) branch off, moved down onto the
      // first of the joints at its place; without a face, the path's last joint but its leaf
      // (an End Site or a bone's tail).
      auto face = std::find_if(above.begin() + std::min<std::size_t>(1, above.size()), above.end(),
                               [&](int j) { return children[j].size() >= 3; });
      if (face != above.end()) {
        while (face - above.begin() > 1 && segment(pose, *face, *(face - 1)) < 1e-3 * pose.height) {
          --face;
        }
        above.erase(face + 1, above.end());
      } else if (above.size() > 1) {
        above.pop_back();
      }
      if (!above.empty()) put(kHead, above.back());
      if (above.size() > 1) put(kNeck, above.front());
      put(kSpine, nearest_midpoint(pose, std::vector<int>(spine_path.begin(), at), hips, chest));
    }
  }
  return map;
}

}  // namespace motion_align::internal
