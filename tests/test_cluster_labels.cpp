// Cluster labelling (kernels/cluster_labels.hpp) against a host BFS on random
// graphs, long chains and isolated nodes; image shifts against a random walk
// that wraps the periodic box many times; the counts n_p and n_w
// (kernels/cluster_counts.hpp) against the BFS clusters.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>
#include <random>
#include <vector>

#include "core/contacts.hpp"
#include "kernels/cluster_counts.hpp"
#include "kernels/cluster_labels.hpp"

using namespace coagflow;

namespace {

// Host adjacency with the ContactStore's fixed degree cap.
struct HostGraph {
  int n;
  std::vector<int> partner;  // n * kMaxContacts, -1 empty
  explicit HostGraph(int n_) : n(n_), partner(size_t(n_) * kMaxContacts, -1) {}
  int degree(int i) const {
    int d = 0;
    while (d < kMaxContacts && partner[size_t(i) * kMaxContacts + d] >= 0) ++d;
    return d;
  }
  bool has(int i, int j) const {
    for (int s = 0; s < kMaxContacts; ++s)
      if (partner[size_t(i) * kMaxContacts + s] == j) return true;
    return false;
  }
  // Adds the bond in both tables; skipped if a table is full (degree cap).
  bool add(int i, int j) {
    if (i == j || has(i, j)) return false;
    const int di = degree(i), dj = degree(j);
    if (di == kMaxContacts || dj == kMaxContacts) return false;
    partner[size_t(i) * kMaxContacts + di] = j;
    partner[size_t(j) * kMaxContacts + dj] = i;
    return true;
  }
};

// Only the tables labelling reads (a full ContactStore of 1e6 particles
// would allocate ~1 GB of tangential springs).
ContactStore to_store(const HostGraph& g) {
  ContactStore C;
  C.n = g.n;
  C.partner = Int2View("partner", g.n, kMaxContacts);
  C.wall_contact = IntView("wall_contact", g.n);
  auto h = Kokkos::create_mirror_view(C.partner);
  for (int i = 0; i < g.n; ++i)
    for (int s = 0; s < kMaxContacts; ++s) h(i, s) = g.partner[size_t(i) * kMaxContacts + s];
  Kokkos::deep_copy(C.partner, h);
  return C;
}

// Reference: BFS from each unvisited node in increasing order, so every
// component is labelled by its smallest index.
std::vector<int> bfs_labels(const HostGraph& g) {
  std::vector<int> label(g.n, -1);
  std::queue<int> q;
  for (int start = 0; start < g.n; ++start) {
    if (label[start] >= 0) continue;
    label[start] = start;
    q.push(start);
    while (!q.empty()) {
      const int i = q.front();
      q.pop();
      for (int s = 0; s < kMaxContacts; ++s) {
        const int j = g.partner[size_t(i) * kMaxContacts + s];
        if (j >= 0 && label[j] < 0) {
          label[j] = start;
          q.push(j);
        }
      }
    }
  }
  return label;
}

std::vector<int> device_labels(const HostGraph& g) {
  ContactStore C = to_store(g);
  IntView labels("labels", g.n);
  label_clusters(C, g.n, labels);
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), labels);
  return std::vector<int>(h.data(), h.data() + g.n);
}

// n nodes, about mean_degree * n / 2 random bonds; plus chains through a
// random permutation of the nodes (deep trees for the union-find).
HostGraph random_graph(int n, double mean_degree, int n_chains, int chain_length, unsigned seed) {
  std::mt19937 rng(seed);
  HostGraph g(n);
  std::uniform_int_distribution<int> node(0, n - 1);
  const long n_bonds = long(mean_degree * n / 2);
  for (long b = 0; b < n_bonds; ++b) g.add(node(rng), node(rng));
  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  int at = 0;
  for (int c = 0; c < n_chains && at + chain_length <= n; ++c, at += chain_length)
    for (int k = 1; k < chain_length; ++k) g.add(perm[at + k - 1], perm[at + k]);
  return g;
}

int count_components(const std::vector<int>& label) {
  int c = 0;
  for (size_t i = 0; i < label.size(); ++i) c += label[i] == int(i);
  return c;
}

}  // namespace

TEST(ClusterLabels, IsolatedNodesAreTheirOwnClusters) {
  HostGraph g(10);
  const auto labels = device_labels(g);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(labels[i], i);
}

TEST(ClusterLabels, TinyRandomGraphsMatchBfs) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const HostGraph g = random_graph(10, 1.0, 0, 0, seed);
    EXPECT_EQ(device_labels(g), bfs_labels(g)) << "seed " << seed;
  }
}

TEST(ClusterLabels, RandomGraphsOfGrowingSizeMatchBfs) {
  // Mean degree around the giant-component threshold (1): a mix of a large
  // component, small clusters and isolated nodes; and a dense case.
  const int sizes[] = {100, 1000, 10000, 100000};
  for (int n : sizes) {
    for (double degree : {0.5, 1.0, 1.5, 6.0}) {
      const HostGraph g = random_graph(n, degree, 3, std::max(2, n / 20), unsigned(n + 10 * degree));
      const auto ref = bfs_labels(g);
      EXPECT_EQ(device_labels(g), ref) << "n " << n << " degree " << degree;
    }
  }
}

TEST(ClusterLabels, MillionNodesWithLongChainsMatchBfs) {
  const int n = 1000000;
  const HostGraph g = random_graph(n, 0.9, 4, 100000, 12345);
  const auto ref = bfs_labels(g);
  const auto got = device_labels(g);
  EXPECT_EQ(got, ref);
  EXPECT_GT(count_components(ref), 1000);  // the graph is not one blob
}

TEST(ClusterLabels, ChainInIndexOrderAndReversed) {
  const int n = 200000;
  HostGraph forward(n), backward(n);
  for (int i = 1; i < n; ++i) {
    forward.add(i - 1, i);
    backward.add(n - i, n - i - 1);
  }
  for (const HostGraph* g : {&forward, &backward}) {
    const auto labels = device_labels(*g);
    EXPECT_TRUE(std::all_of(labels.begin(), labels.end(), [](int l) { return l == 0; }));
  }
}

TEST(ClusterLabels, DegreeCapIsHonouredAndFullTablesWork) {
  // A hub with a full table and a dense clique-like core.
  HostGraph g(200);
  for (int j = 1; j <= kMaxContacts; ++j) g.add(0, j);
  for (int i = 100; i < 117; ++i)
    for (int j = i + 1; j < 117; ++j) g.add(i, j);
  for (int i = 0; i < 200; ++i) EXPECT_LE(g.degree(i), kMaxContacts);
  EXPECT_EQ(device_labels(g), bfs_labels(g));
}

TEST(ClusterCounts, ParticlesInClustersAndOnTheWallMatchTheBfsClusters) {
  // Sparse to dense graphs, a few particles in wall contact each: n_p counts
  // the members of clusters of two or more, n_w the members of clusters
  // with a wall contact (a lone particle on the wall included).
  for (double degree : {0.0, 0.3, 1.0, 3.0}) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
      const int n = 3000;
      const HostGraph g = random_graph(n, degree, 2, 50, seed + unsigned(100 * degree));
      std::mt19937 rng(seed);
      std::vector<int> on_wall(n, 0);
      for (int k = 0; k < 20; ++k) on_wall[rng() % n] = 1;
      const std::vector<int> label = bfs_labels(g);
      std::vector<int> size(n, 0), wall(n, 0);
      for (int i = 0; i < n; ++i) {
        ++size[label[i]];
        wall[label[i]] |= on_wall[i];
      }
      int n_p = 0, n_w = 0;
      for (int i = 0; i < n; ++i) {
        n_p += size[label[i]] >= 2;
        n_w += wall[label[i]];
      }
      ContactStore C = to_store(g);
      auto w = Kokkos::create_mirror_view(C.wall_contact);
      for (int i = 0; i < n; ++i) w(i) = on_wall[i];
      Kokkos::deep_copy(C.wall_contact, w);
      IntView labels("labels", n), scratch("scratch", n);
      EXPECT_EQ(count_particles_in_clusters(C, n), n_p) << "degree " << degree << " seed " << seed;
      EXPECT_EQ(count_wall_attached(C, n, labels, scratch), n_w) << "degree " << degree << " seed " << seed;
      if (degree == 0.0) {
        EXPECT_EQ(n_p, 100);  // the two chains of 50 only
      }
      if (degree == 3.0) {
        EXPECT_GT(n_w, 100);  // the giant cluster touches the wall
      }
    }
  }
}

TEST(ClusterLabels, ImagesFollowAWalkThatWrapsTheBoxManyTimes) {
  // A random walk of touching spheres (step 2R) in a small periodic box, its
  // particles stored in shuffled order: the image shifts must rebuild the
  // walk's unwrapped path exactly, relative to the cluster's root.
  const int n = 20000;
  const double R = 1e-6, L = 20 * R;
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss(0, 1);
  std::vector<double> raw(3 * size_t(n));
  for (int k = 1; k < n; ++k) {
    double d[3] = {gauss(rng), gauss(rng), gauss(rng)};
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int c = 0; c < 3; ++c) raw[3 * k + c] = raw[3 * (k - 1) + c] + 2 * R * d[c] / len;
  }
  std::vector<int> slot(n);  // walk step k is particle slot[k]
  std::iota(slot.begin(), slot.end(), 0);
  std::shuffle(slot.begin(), slot.end(), rng);
  HostGraph g(n);
  for (int k = 1; k < n; ++k) g.add(slot[k - 1], slot[k]);
  ContactStore C = to_store(g);
  PosView x("x", n);
  auto hx = Kokkos::create_mirror_view(x);
  for (int k = 0; k < n; ++k) {
    hx(slot[k], 0) = raw[3 * k + 0] - L * std::floor(raw[3 * k + 0] / L);
    hx(slot[k], 1) = raw[3 * k + 1];  // y is not periodic
    hx(slot[k], 2) = raw[3 * k + 2] - L * std::floor(raw[3 * k + 2] / L);
  }
  Kokkos::deep_copy(x, hx);
  IntView labels("labels", n);
  ImageView images("images", n);
  label_clusters_with_images(C, n, x, Box{L}, labels, images);
  auto hl = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), labels);
  auto hi = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), images);
  int root_step = 0;
  for (int k = 0; k < n; ++k)
    if (slot[k] == 0) root_step = k;
  double worst = 0, span_x = 0;
  for (int k = 0; k < n; ++k) {
    const int i = slot[k];
    ASSERT_EQ(hl(i), 0);
    const double ux = hx(i, 0) + L * hi(i, 0), uz = hx(i, 2) + L * hi(i, 1);
    const double rx = hx(0, 0) + raw[3 * k + 0] - raw[3 * root_step + 0];
    const double rz = hx(0, 2) + raw[3 * k + 2] - raw[3 * root_step + 2];
    worst = std::max({worst, std::fabs(ux - rx), std::fabs(uz - rz)});
    span_x = std::max(span_x, std::fabs(raw[3 * k] - raw[3 * root_step]));
  }
  EXPECT_GT(span_x, 2 * L);  // the walk really wraps the box
  EXPECT_LT(worst, (sizeof(Real) == sizeof(float) ? 1e-4 : 1e-9) * L);  // round-off of Real positions
}
