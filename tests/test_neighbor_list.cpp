// The neighbour list finds exactly the pairs an O(N^2) minimum-image search
// finds, including configurations packed against the periodic boundaries
// and the walls, before and after rebuilds.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <vector>

#include "core/neighbor_list.hpp"
#include "core/particles.hpp"

using namespace coagflow;

namespace {

Particles make_particles(const std::vector<double>& x, double R) {
  const int n = static_cast<int>(x.size() / 3);
  Particles P(n);
  auto hx = Kokkos::create_mirror_view(P.x);
  auto hr = Kokkos::create_mirror_view(P.radius);
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) hx(i, d) = x[3 * i + d];
    hr(i) = R;
  }
  Kokkos::deep_copy(P.x, hx);
  Kokkos::deep_copy(P.radius, hr);
  return P;
}

std::set<std::pair<int, int>> brute_force(const std::vector<double>& x, double L, double reach) {
  std::set<std::pair<int, int>> pairs;
  const int n = static_cast<int>(x.size() / 3);
  auto mi = [L](double d) { return d - L * std::round(d / L); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      const double dx = mi(x[3 * j] - x[3 * i]), dy = x[3 * j + 1] - x[3 * i + 1], dz = mi(x[3 * j + 2] - x[3 * i + 2]);
      if (dx * dx + dy * dy + dz * dz < reach * reach) pairs.insert({i, j});
    }
  return pairs;
}

std::set<std::pair<int, int>> listed(const NeighborList& nl, bool* sorted) {
  auto off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.offsets);
  auto nb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.neighbors);
  std::set<std::pair<int, int>> pairs;
  *sorted = true;
  for (int i = 0; i < nl.n; ++i)
    for (int k = off(i); k < off(i + 1); ++k) {
      pairs.insert({i, nb(k)});
      if (k > off(i) && nb(k - 1) >= nb(k)) *sorted = false;
    }
  return pairs;
}

// Random positions; `edge_fraction` of them within one reach of a periodic face or a wall.
std::vector<double> random_positions(int n, double L, double R, double reach, double edge_fraction, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> x(3 * n);
  for (int i = 0; i < n; ++i) {
    x[3 * i] = u(rng) * L;
    x[3 * i + 1] = R + u(rng) * (L - 2 * R);
    x[3 * i + 2] = u(rng) * L;
    if (u(rng) < edge_fraction) {
      const int axis = static_cast<int>(u(rng) * 3);
      const double t = u(rng) * reach;
      if (axis == 1) x[3 * i + 1] = u(rng) < 0.5 ? R + t * 0.5 : L - R - t * 0.5;
      else x[3 * i + axis] = u(rng) < 0.5 ? t : L - t * (1 - 1e-12);
      x[3 * i + axis] = std::min(x[3 * i + axis], std::nextafter(L, 0.0));
    }
  }
  return x;
}

}  // namespace

class NeighborListAgainstBruteForce : public ::testing::TestWithParam<std::tuple<int, double>> {};

TEST_P(NeighborListAgainstBruteForce, SamePairsAsMinimumImageSearch) {
  const auto [n, edge_fraction] = GetParam();
  const double R = 1.0, L = 12.0, cutoff = 2.6, skin = 0.2;
  const auto x = random_positions(n, L, R, cutoff + skin, edge_fraction, 17u + n);
  Particles P = make_particles(x, R);
  NeighborList nl(n, cutoff, skin, Box{L});
  nl.build(P);
  bool sorted = false;
  const auto got = listed(nl, &sorted);
  const auto want = brute_force(x, L, cutoff + skin);
  EXPECT_EQ(got, want);
  EXPECT_TRUE(sorted) << "rows must be sorted by neighbour index";
  EXPECT_EQ(nl.total_pairs(), static_cast<int>(want.size()));
}

INSTANTIATE_TEST_SUITE_P(Configurations, NeighborListAgainstBruteForce,
                         ::testing::Combine(::testing::Values(2, 50, 400, 1500), ::testing::Values(0.0, 0.5, 1.0)));

TEST(NeighborList, SmallBoxWithFewCellsPerSide) {
  // Fewer than three cells a side: every cell must be visited exactly once.
  const double R = 1.0, L = 7.0, cutoff = 2.5, skin = 0.3;
  const auto x = random_positions(60, L, R, cutoff + skin, 0.5, 5);
  Particles P = make_particles(x, R);
  NeighborList nl(60, cutoff, skin, Box{L});
  nl.build(P);
  bool sorted = false;
  EXPECT_EQ(listed(nl, &sorted), brute_force(x, L, cutoff + skin));
}

TEST(NeighborList, RebuildAfterMotionMatchesFreshSearch) {
  const double R = 1.0, L = 14.0, cutoff = 2.4, skin = 0.4;
  auto x = random_positions(600, L, R, cutoff + skin, 0.3, 9);
  Particles P = make_particles(x, R);
  NeighborList nl(600, cutoff, skin, Box{L});
  nl.build(P);
  EXPECT_FALSE(nl.needs_rebuild(P));
  // Move every particle by up to a skin, some across the periodic faces.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (size_t i = 0; i < x.size(); i += 3) {
    x[i] = std::fmod(x[i] + 0.3 * u(rng) + L, L);
    x[i + 1] = std::clamp(x[i + 1] + 0.3 * u(rng), R, L - R);
    x[i + 2] = std::fmod(x[i + 2] + 0.3 * u(rng) + L, L);
  }
  Particles P2 = make_particles(x, R);
  EXPECT_TRUE(nl.needs_rebuild(P2)) << "displacements beyond skin/2 must trigger a rebuild";
  nl.build(P2);
  bool sorted = false;
  EXPECT_EQ(listed(nl, &sorted), brute_force(x, L, cutoff + skin));
  EXPECT_FALSE(nl.needs_rebuild(P2));
  EXPECT_EQ(nl.builds, 2);
}

TEST(NeighborList, SmallDisplacementDoesNotTriggerRebuild) {
  const double R = 1.0, L = 12.0;
  auto x = random_positions(100, L, R, 3, 0.0, 4);
  Particles P = make_particles(x, R);
  NeighborList nl(100, 2.4, 0.4, Box{L});
  nl.build(P);
  for (size_t i = 0; i < x.size(); i += 3) x[i] = std::fmod(x[i] + 0.19, L);  // < skin/2
  Particles P2 = make_particles(x, R);
  EXPECT_FALSE(nl.needs_rebuild(P2));
  x[0] = std::fmod(x[0] + 0.02, L);  // particle 0 now moved 0.21 > skin/2
  Particles P3 = make_particles(x, R);
  EXPECT_TRUE(nl.needs_rebuild(P3));
}
