#include "drivers/cluster_events.hpp"

#include <algorithm>
#include <functional>
#include <map>
#include <numeric>
#include <stdexcept>

namespace coagflow {

namespace {

// Nodes: old clusters (even keys 2 c) and new ones (odd keys 2 c + 1).
struct Pieces {
  std::map<long long, long long> parent;
  long long find(long long a) {
    auto it = parent.emplace(a, a).first;
    if (it->second == a) return a;
    return it->second = find(it->second);
  }
  void unite(long long a, long long b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

std::vector<int> descending(std::vector<int> v) {
  std::sort(v.begin(), v.end(), std::greater<int>());
  return v;
}

}  // namespace

std::vector<ClusterEvent> classify_cluster_changes(const std::vector<int>& before_name,
                                                   const std::vector<int>& after_name, ClusterTables before,
                                                   ClusterTables after) {
  if (before_name.size() != after_name.size())
    throw std::invalid_argument("classify_cluster_changes: one name before and one after per changed particle");
  auto old_key = [](int c) { return 2LL * c; };
  auto new_key = [](int c) { return 2LL * c + 1; };
  // Changed particles link their old and new cluster; the unchanged
  // particles of a touched name link old and new cluster of that name.
  Pieces pieces;
  std::map<int, int> left_old, arrived_new;  // per name: changed particles that left it / arrived in it
  for (size_t k = 0; k < before_name.size(); ++k) {
    pieces.unite(old_key(before_name[k]), new_key(after_name[k]));
    ++left_old[before_name[k]];
    ++arrived_new[after_name[k]];
  }
  auto stay = [&](int c) {  // particles in cluster c both before and after, unchanged
    const int left = left_old.count(c) ? left_old[c] : 0;
    return c < int(before.size.size()) ? before.size[c] - left : 0;
  };
  std::vector<int> touched;
  for (const auto& [c, k] : left_old) touched.push_back(c);
  for (const auto& [c, k] : arrived_new) touched.push_back(c);
  for (int c : touched)
    if (stay(c) > 0) pieces.unite(old_key(c), new_key(c));
  // Each piece: its old and new clusters.
  std::map<long long, std::pair<std::vector<int>, std::vector<int>>> piece;
  for (const auto& [key, p] : pieces.parent) {
    auto& members = piece[pieces.find(key)];
    (key % 2 == 0 ? members.first : members.second).push_back(int(key / 2));
  }
  std::vector<ClusterEvent> events;
  auto sizes = [](const std::vector<int>& names, const std::vector<int>& table) {
    std::vector<int> s;
    for (int c : names) s.push_back(table[c]);
    return descending(s);
  };
  auto split = [&](int total, const std::vector<int>& fragments) {
    const bool erosion = fragments.size() == 2 && fragments[1] == 1 && fragments[0] == total - 1;
    events.push_back({erosion ? "erosion" : "breakage", {total}, fragments});
  };
  for (const auto& [root, members] : piece) {
    const auto& [olds, news] = members;
    const std::vector<int> sb = sizes(olds, before.size), sa = sizes(news, after.size);
    const int total = std::accumulate(sb.begin(), sb.end(), 0);
    if (olds.size() >= 2 && news.size() == 1) events.push_back({"aggregation", sb, sa});
    if (olds.size() == 1 && news.size() >= 2) split(total, sa);
    if (olds.size() >= 2 && news.size() >= 2) {
      events.push_back({"aggregation", sb, {total}});
      split(total, sa);
    }
    // Wall contact. Only new clusters on the wall: they deposited; only old
    // ones: they detached; both: the free old clusters deposited and the free
    // new ones detached. Either way the sizes deposited less those detached
    // are the piece's change in particles on the wall.
    std::vector<int> deposited, detached;
    std::vector<int> old_on, old_off, new_on, new_off;
    for (int c : olds) (before.wall[c] ? old_on : old_off).push_back(before.size[c]);
    for (int c : news) (after.wall[c] ? new_on : new_off).push_back(after.size[c]);
    if (!new_on.empty() && old_on.empty()) deposited = new_on;
    if (!old_on.empty() && new_on.empty()) detached = old_on;
    if (!old_on.empty() && !new_on.empty()) {
      deposited = old_off;
      detached = new_off;
    }
    if (!deposited.empty()) events.push_back({"deposition", descending(deposited), {}});
    if (!detached.empty()) events.push_back({"detachment", descending(detached), {}});
  }
  return events;
}

}  // namespace coagflow
