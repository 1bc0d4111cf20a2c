// Cluster events (drivers/cluster_events.hpp) on constructed before/after
// pairs of labellings with known answers: merges, splits, erosion, a merge
// and a split in one interval, deposition and detachment; and the device
// naming of clusters by their members (kernels/cluster_identity.hpp)
// against a host BFS, through a reordering of the particles in memory.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <numeric>
#include <random>
#include <vector>

#include "drivers/cluster_events.hpp"
#include "kernels/cluster_identity.hpp"

using namespace coagflow;

namespace {

// A labelling given as the cluster of every particle id (any labels) and
// the ids on the wall; named here by the smallest id, as the program does.
struct Labelling {
  std::vector<int> name, size, wall;
  Labelling(const std::vector<int>& cluster, const std::vector<int>& on_wall = {}) {
    const int n = int(cluster.size());
    name.assign(n, 0);
    size.assign(n, 0);
    wall.assign(n, 0);
    for (int i = 0; i < n; ++i) {
      int smallest = i;
      for (int j = 0; j < n; ++j)
        if (cluster[j] == cluster[i]) smallest = std::min(smallest, j);
      name[i] = smallest;
    }
    for (int i = 0; i < n; ++i) ++size[name[i]];
    for (int i : on_wall) wall[name[i]] = 1;
  }
};

std::vector<ClusterEvent> events(const Labelling& a, const Labelling& b) {
  std::vector<int> before, after;
  for (size_t k = 0; k < a.name.size(); ++k)
    if (a.name[k] != b.name[k] || a.wall[a.name[k]] != b.wall[b.name[k]]) {
      before.push_back(a.name[k]);
      after.push_back(b.name[k]);
    }
  return classify_cluster_changes(before, after, {a.size, a.wall}, {b.size, b.wall});
}

bool has(const std::vector<ClusterEvent>& e, const std::string& kind, std::vector<int> before, std::vector<int> after) {
  for (const auto& x : e)
    if (x.kind == kind && x.before == before && x.after == after) return true;
  return false;
}

}  // namespace

TEST(ClusterEvents, NothingChangesNothingHappens) {
  const Labelling a({0, 0, 2, 3, 3, 3}, {2});
  EXPECT_TRUE(events(a, a).empty());
}

TEST(ClusterEvents, TwoSinglesAndAPairAndATripletMerge) {
  // 0 + 1 -> (0 1); (2 3) + (4 5 6) -> (2 3 4 5 6): the named cluster keeps its name in the second.
  const Labelling a({0, 1, 2, 2, 4, 4, 4, 7}), b({0, 0, 2, 2, 2, 2, 2, 7});
  const auto e = events(a, b);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_TRUE(has(e, "aggregation", {1, 1}, {2}));
  EXPECT_TRUE(has(e, "aggregation", {3, 2}, {5}));
}

TEST(ClusterEvents, ASingleParticleLeavingIsErosionAndASplitIsBreakage) {
  const Labelling a({0, 0, 0, 0, 0, 5, 5, 5, 5, 5}), b({0, 0, 0, 0, 4, 5, 5, 7, 7, 7});
  const auto e = events(a, b);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_TRUE(has(e, "erosion", {5}, {4, 1}));
  EXPECT_TRUE(has(e, "breakage", {5}, {3, 2}));
  // Three pieces, or two singles off a pair, are breakage too.
  EXPECT_TRUE(has(events(Labelling({0, 0, 0, 0}), Labelling({0, 0, 2, 3})), "breakage", {4}, {2, 1, 1}));
  EXPECT_TRUE(has(events(Labelling({0, 0}), Labelling({0, 1})), "erosion", {2}, {1, 1}));
}

TEST(ClusterEvents, AMergeAndASplitInOneIntervalAreBothRecorded) {
  // (0 1) and (2 3 4) become (0 1 2 3) and (4): through a cluster of 5.
  const auto e = events(Labelling({0, 0, 2, 2, 2}), Labelling({0, 0, 0, 0, 4}));
  ASSERT_EQ(e.size(), 2u);
  EXPECT_TRUE(has(e, "aggregation", {3, 2}, {5}));
  EXPECT_TRUE(has(e, "erosion", {5}, {4, 1}));
}

TEST(ClusterEvents, DepositionAndDetachmentCountTheParticlesThatMove) {
  // A free triplet touches the wall: it deposits, unchanged in membership.
  EXPECT_TRUE(has(events(Labelling({0, 0, 0, 3}), Labelling({0, 0, 0, 3}, {1})), "deposition", {3}, {}));
  // A free pair joins a cluster on the wall: aggregation and a deposition of 2.
  const auto j = events(Labelling({0, 0, 2, 2, 2}, {4}), Labelling({0, 0, 0, 0, 0}, {4}));
  EXPECT_TRUE(has(j, "aggregation", {3, 2}, {5}));
  EXPECT_TRUE(has(j, "deposition", {2}, {}));
  EXPECT_EQ(j.size(), 2u);
  // A particle eroded off a cluster on the wall detaches.
  const auto d = events(Labelling({0, 0, 0}, {0}), Labelling({0, 0, 2}, {0}));
  EXPECT_TRUE(has(d, "erosion", {3}, {2, 1}));
  EXPECT_TRUE(has(d, "detachment", {1}, {}));
  // A whole cluster leaves the wall.
  EXPECT_TRUE(has(events(Labelling({0, 0}, {0}), Labelling({0, 0})), "detachment", {2}, {}));
  // Two free clusters merge and split, one fragment on the wall: what deposits is that fragment.
  const auto m = events(Labelling({0, 0, 2, 2, 2}), Labelling({0, 0, 0, 0, 4}, {0}));
  EXPECT_TRUE(has(m, "deposition", {4}, {}));
}

TEST(ClusterEvents, EventsConserveParticlesOnRandomRelabellings) {
  // Random cluster reassignments: every event keeps its particle count, and
  // the events change the cluster count, n_p and n_w as the labellings do.
  std::mt19937 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 30;
    std::uniform_int_distribution<int> pick(0, 9);
    std::vector<int> ca;
    for (int i = 0; i < n; ++i) ca.push_back(pick(rng));
    std::vector<int> cb(ca.begin(), ca.end());
    for (int k = 0; k < 4; ++k) cb[rng() % n] = pick(rng);  // a few particles move
    std::vector<int> wa, wb;
    for (int i = 0; i < n; ++i) {
      if (rng() % 7 == 0) wa.push_back(i);
      if (rng() % 7 == 0) wb.push_back(i);
    }
    const Labelling a(ca, wa), b(cb, wb);
    auto counts = [&](const Labelling& l) {
      int clusters = 0, n_p = 0, n_w = 0;
      for (int c = 0; c < n; ++c)
        if (l.size[c] > 0) {
          ++clusters;
          if (l.size[c] >= 2) n_p += l.size[c];
          if (l.wall[c]) n_w += l.size[c];
        }
      return std::array<int, 3>{clusters, n_p, n_w};
    };
    std::array<int, 3> state = counts(a);
    for (const auto& e : events(a, b)) {
      const int before = std::accumulate(e.before.begin(), e.before.end(), 0);
      const int after = std::accumulate(e.after.begin(), e.after.end(), 0);
      if (e.kind == "deposition" || e.kind == "detachment") {
        state[2] += e.kind == "deposition" ? before : -before;
        continue;
      }
      EXPECT_EQ(before, after) << e.kind;
      state[0] += int(e.after.size()) - int(e.before.size());
      for (int s : e.after) state[1] += s >= 2 ? s : 0;
      for (int s : e.before) state[1] -= s >= 2 ? s : 0;
    }
    EXPECT_EQ(state, counts(b)) << "trial " << trial;
  }
}

TEST(ClusterIdentity, NamesSizesAndWallFlagsFollowTheIdsNotTheMemoryOrder) {
  // Particles stored in a shuffled order (as after a spatial sort): chains of
  // random lengths through random ids, some on the wall.
  const int n = 2000;
  std::mt19937 rng(11);
  std::vector<int> id(n);
  std::iota(id.begin(), id.end(), 0);
  std::shuffle(id.begin(), id.end(), rng);  // id of the particle stored at index i
  std::vector<int> index_of(n);
  for (int i = 0; i < n; ++i) index_of[id[i]] = i;
  std::vector<int> cluster_of_id(n);
  for (int k = 0, c = 0; k < n; ++c) {
    const int len = 1 + int(rng() % 6);
    for (int j = 0; j < len && k < n; ++j) cluster_of_id[k++] = c;
  }
  Particles P(n);
  ContactStore C(n);
  auto hid = Kokkos::create_mirror_view(P.id);
  auto hp = Kokkos::create_mirror_view(C.partner);
  auto hw = Kokkos::create_mirror_view(C.wall_contact);
  for (int i = 0; i < n; ++i) {
    hid(i) = id[i];
    hw(i) = rng() % 50 == 0;
    for (int s = 0; s < kMaxContacts; ++s) hp(i, s) = -1;
  }
  for (int k = 1; k < n; ++k)
    if (cluster_of_id[k] == cluster_of_id[k - 1]) {  // bond ids k-1 and k
      const int a = index_of[k - 1], b = index_of[k];
      int sa = 0, sb = 0;
      while (hp(a, sa) >= 0) ++sa;
      while (hp(b, sb) >= 0) ++sb;
      hp(a, sa) = b;
      hp(b, sb) = a;
    }
  Kokkos::deep_copy(P.id, hid);
  Kokkos::deep_copy(C.partner, hp);
  Kokkos::deep_copy(C.wall_contact, hw);
  ClusterIdentity ident(n);
  IntView scratch("scratch", n);
  identify_clusters(P, C, scratch, ident);
  auto name = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ident.name);
  auto size = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ident.size);
  auto wall = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ident.wall);
  std::vector<int> first(n, -1), count(n, 0), on_wall(n, 0);
  for (int k = 0; k < n; ++k) {
    const int c = cluster_of_id[k];
    if (first[c] < 0) first[c] = k;
    ++count[c];
    on_wall[c] |= hw(index_of[k]);
  }
  for (int k = 0; k < n; ++k) {
    const int c = cluster_of_id[k];
    ASSERT_EQ(name(k), first[c]) << "id " << k;
    EXPECT_EQ(size(first[c]), count[c]);
    EXPECT_EQ(wall(first[c]), on_wall[c]);
  }
  // One bond cut in a chain off the wall: exactly the ids above the cut change name.
  ClusterIdentity after(n);
  int cut = -1;
  for (int k = 1; k + 1 < n && cut < 0; ++k)
    if (cluster_of_id[k] == cluster_of_id[k - 1] && cluster_of_id[k + 1] == cluster_of_id[k] &&
        !on_wall[cluster_of_id[k]])
      cut = k;
  ASSERT_GE(cut, 0);
  const int a = index_of[cut - 1], b = index_of[cut];
  for (int s = 0; s < kMaxContacts; ++s) {
    if (hp(a, s) == b) hp(a, s) = -1;
    if (hp(b, s) == a) hp(b, s) = -1;
  }
  Kokkos::deep_copy(C.partner, hp);
  identify_clusters(P, C, scratch, after);
  const ClusterChanges ch = changed_particles(ident, after);
  std::vector<int> expected;
  for (int k = cut; k < n && cluster_of_id[k] == cluster_of_id[cut]; ++k) expected.push_back(k);
  EXPECT_EQ(ch.id, expected);
  for (size_t r = 0; r < ch.id.size(); ++r) {
    EXPECT_EQ(ch.before[r], first[cluster_of_id[cut]]);
    EXPECT_EQ(ch.after[r], cut);
  }
}
