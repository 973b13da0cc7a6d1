// A skeleton's hierarchy: its joints (or bones) ordered parents first.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace motion_align::internal {

/// The indices 0 .. N-1 of `parents` (N entries, -1 for a root) ordered so that every parent
/// precedes its children. std::invalid_argument, its message starting with `what` and naming
/// the `item` ("bone", "joint"), for a parent outside [-1, N) or a cycle.
inline std::vector<int> parents_first(const std::vector<int>& parents, const std::string& what,
                                      const std::string& item) {
  const int n = static_cast<int>(parents.size());
  std::vector<int> order, state(n, 0);  // 0 unvisited, 1 on the path, 2 placed
  order.reserve(n);
  for (int start = 0; start < n; ++start) {
    std::vector<int> path;
    int b = start;
    while (b >= 0 && state[b] == 0) {
      state[b] = 1;
      path.push_back(b);
      const int p = parents[b];
      if (p < -1 || p >= n)
        throw std::invalid_argument(what + ": " + item + " " + std::to_string(b) + " has parent " +
                                    std::to_string(p) + ", outside [-1, " + std::to_string(n) +
                                    ")");
      b = p;
    }
    if (b >= 0 && state[b] == 1)
      throw std::invalid_argument(what + ": the " + item + " parents form a cycle through " + item +
                                  " " + std::to_string(b));
    for (auto it = path.rbegin(); it != path.rend(); ++it) {
      state[*it] = 2;
      order.push_back(*it);
    }
  }
  return order;
}

}  // namespace motion_align::internal
