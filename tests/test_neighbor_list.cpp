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

// The largest |d_i| that the stepper's kernels would measure (a free
// function: CUDA lambdas may not live in a TEST body, a private member).
double largest_nonaffine(const NeighborList::DisplacementCheck& check, const Particles& P) {
  auto x = P.x;
  Real d2 = 0;
  Kokkos::parallel_reduce(
      "test::nonaffine", Kokkos::RangePolicy<ExecSpace>(0, P.n),
      KOKKOS_LAMBDA(int i, Real& m) {
        const Real v = check.nonaffine2(i, x(i, 0), x(i, 1), x(i, 2));
        if (v > m) m = v;
      },
      Kokkos::Max<Real>(d2));
  return std::sqrt(double(d2));
}

// The stepper's rebuild test without shear (G = 0): some particle has moved
// more than skin/2 since the build.
bool needs_rebuild(const NeighborList& nl, const Particles& P) {
  return !nl.list_valid(Real(largest_nonaffine(nl.displacement_check(0, 0), P)), 0, 0);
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
  // The mirror entry of (i, j) is (j, i), and mirroring twice is the identity.
  auto off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.offsets);
  auto nb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.neighbors);
  auto mi = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.mirror);
  int wrong = 0;
  for (int i = 0; i < n; ++i)
    for (int k = off(i); k < off(i + 1); ++k) {
      const int j = nb(k), m = mi(k);
      if (m < off(j) || m >= off(j + 1) || nb(m) != i || mi(m) != k) ++wrong;
    }
  EXPECT_EQ(wrong, 0) << "mirror entries of " << nl.total_pairs();
  // The evaluators are exactly the particles with a partner above them, in
  // ascending order (pass 1 of the pair loop runs over them only).
  std::vector<int> want_evaluators;
  for (int i = 0; i < n; ++i)
    for (int k = off(i); k < off(i + 1); ++k)
      if (nb(k) > i) {
        want_evaluators.push_back(i);
        break;
      }
  auto ev = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.evaluators);
  ASSERT_EQ(nl.evaluator_count(), static_cast<int>(want_evaluators.size()));
  for (int e = 0; e < nl.evaluator_count(); ++e) EXPECT_EQ(ev(e), want_evaluators[e]) << "evaluator " << e;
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
  EXPECT_FALSE(needs_rebuild(nl, P));
  // Move every particle by up to a skin, some across the periodic faces.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (size_t i = 0; i < x.size(); i += 3) {
    x[i] = std::fmod(x[i] + 0.3 * u(rng) + L, L);
    x[i + 1] = std::clamp(x[i + 1] + 0.3 * u(rng), R, L - R);
    x[i + 2] = std::fmod(x[i + 2] + 0.3 * u(rng) + L, L);
  }
  Particles P2 = make_particles(x, R);
  EXPECT_TRUE(needs_rebuild(nl, P2)) << "displacements beyond skin/2 must trigger a rebuild";
  nl.build(P2);
  bool sorted = false;
  EXPECT_EQ(listed(nl, &sorted), brute_force(x, L, cutoff + skin));
  EXPECT_FALSE(needs_rebuild(nl, P2));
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
  EXPECT_FALSE(needs_rebuild(nl, P2));
  x[0] = std::fmod(x[0] + 0.02, L);  // particle 0 now moved 0.21 > skin/2
  Particles P3 = make_particles(x, R);
  EXPECT_TRUE(needs_rebuild(nl, P3));
}

// The stepper's shear-aware test (NeighborList::list_valid): under an affine
// shear x += G t y the plain test fires as soon as G t L > skin/2, but the
// list stays complete until G (cutoff + 2d) t + 2d > skin; checked against a
// brute-force search at the cut-off, with and without non-affine jitter d.
TEST(NeighborList, ShearAwareTestKeepsTheListCompleteUnderAffineShear) {
  const double R = 1.0, L = 12.0, cutoff = 2.6, skin = 0.2;
  const int n = 1200;
  const auto x0 = random_positions(n, L, R, cutoff + skin, 0.5, 21);
  Particles P = make_particles(x0, R);
  NeighborList nl(n, cutoff, skin, Box{L});
  nl.build(P);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1, 1);
  for (double jitter : {0.0, 0.015}) {
    // The largest shift per unit height that list_valid accepts, for this jitter.
    const double d = jitter * std::sqrt(3.0);
    const double Gt = (skin - 2 * d) / (cutoff + 2 * d) * (1 - 1e-9);
    ASSERT_TRUE(nl.list_valid(d, 1.0, Gt));
    EXPECT_FALSE(nl.list_valid(d, 1.0, 1.01 * Gt + 1e-6)) << "just beyond the bound the list is not trusted";
    std::vector<double> x = x0;
    double dmax = 0;
    for (int i = 0; i < n; ++i) {
      const double e[3] = {jitter * u(rng), jitter * u(rng), jitter * u(rng)};
      dmax = std::max(dmax, std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]));
      x[3 * i] = std::fmod(x0[3 * i] + Gt * x0[3 * i + 1] + e[0] + 2 * L, L);
      x[3 * i + 1] = x0[3 * i + 1] + e[1];
      x[3 * i + 2] = std::fmod(x0[3 * i + 2] + e[2] + L, L);
    }
    ASSERT_LE(dmax, d);
    Particles P2 = make_particles(x, R);
    EXPECT_TRUE(needs_rebuild(nl, P2)) << "the plain skin/2 test fires: G t L = " << Gt * L;
    // The device-side measure of d agrees with the host's.
    EXPECT_NEAR(largest_nonaffine(nl.displacement_check(1.0, Gt), P2), dmax, 1e-12);
    // Every pair within the cut-off now is in the list built before the shear.
    bool sorted = false;
    const auto have = listed(nl, &sorted);
    int missing = 0;
    for (const auto& pr : brute_force(x, L, cutoff)) missing += have.count(pr) == 0;
    EXPECT_EQ(missing, 0) << "jitter " << jitter;
  }
}
