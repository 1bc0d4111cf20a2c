// Fuchs' stability ratio of the model's pair (kernels/stability_ratio.hpp,
// docs/physics.md §10): the quadrature against closed forms and limits, and
// Brownian dynamics of many independent pairs against the theory's
// probability of touching before drifting apart: a test of van der Waals,
// the double layer, lubrication, the Brownian forces and their drift
// together, over a decade of W.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "kernels/interaction_setup.hpp"
#include "kernels/stability_ratio.hpp"
#include "test_support.hpp"

using namespace coagflow;
using coagflow::testing::make_system;
using coagflow::testing::StepperSetup;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Scene pair_scene(double radius, double psi, double debye, bool lubrication, double hamaker = 1.3e-20) {
  Scene s = coagflow::testing::quiet_scene(lubrication);
  s.particles.radius = radius;
  s.particles.surface_energy = 0;  // no JKR: a touching pair is counted and replaced before it would stick
  s.particles.hamaker = hamaker;
  s.particles.surface_potential = psi;
  s.particles.debye_length = debye;
  s.brownian.enabled = true;
  return s;
}

BrownianPair theory(const Scene& s, PairHydrodynamics hydrodynamics, double L = 1e-5) {
  const InteractionParams ip = make_interaction_params(s, L, s.particles.radius);
  return brownian_pair(ip, s.particles.radius, kBoltzmann * s.brownian.temperature, hydrodynamics);
}

}  // namespace

TEST(StabilityRatio, HardSpheresWithoutInteractionsHaveWOneAndTheFreeSplittingProbability) {
  const Scene s = pair_scene(100e-9, 0, 10e-9, false, 0);
  const BrownianPair pair = theory(s, PairHydrodynamics::None);
  const double R = s.particles.radius;
  EXPECT_NEAR(stability_ratio(pair), 1.0, 1e-12);
  // p = (1/b - 1/q) / (1/(2R) - 1/q) for free diffusion.
  const double b = 2.7 * R, q = 4.1 * R;
  EXPECT_NEAR(contact_probability(pair, b, q), (1 / b - 1 / q) / (1 / (2 * R) - 1 / q), 1e-12);
  EXPECT_NEAR(stability_ratio_from_contact_probability(pair, b, q, contact_probability(pair, b, q)), 1.0, 1e-12);
  EXPECT_THROW(contact_probability(pair, 1.9 * R, q), std::invalid_argument);
}

TEST(StabilityRatio, ModelLubricationMatchesABruteForceIntegral) {
  // No DLVO: W = 1 + 2R ∫ (β - 1)/r² dr over the lubrication window, β - 1 =
  // 2 (X(max(h, eps_in R)/R) - X(eps_out)) with the equal-sphere X; here by a
  // midpoint rule on 4e6 cells, independent of the panels under test.
  const Scene s = pair_scene(100e-9, 0, 10e-9, true, 0);
  const BrownianPair pair = theory(s, PairHydrodynamics::Model);
  const double R = s.particles.radius, ein = s.lubrication.eps_in, eout = s.lubrication.eps_out;
  auto X = [](double e) { return 1 / (4 * e) + 9.0 / 40 * std::log(1 / e) + 3.0 / 112 * e * std::log(1 / e); };
  const int n = 4000000;
  double sum = 0;
  for (int k = 0; k < n; ++k) {
    const double h = (k + 0.5) * eout * R / n;
    sum += 2 * (X(std::max(h / R, ein)) - X(eout)) / ((2 * R + h) * (2 * R + h));
  }
  const double expected = 1 + 2 * R * sum * eout * R / n;
  EXPECT_NEAR(stability_ratio(pair), expected, 1e-6 * expected);
  EXPECT_GT(expected, 1.1);  // the window matters at all
}

TEST(StabilityRatio, AHighBarrierGivesLaplacesEstimate) {
  // For a barrier of many kT, W -> 2R sqrt(2 pi kT / |U''|) e^{U_max/kT} / r_max²
  // (no hydrodynamic interaction), with a relative error O(kT / U_max).
  const Scene s = pair_scene(100e-9, 0.03, 10e-9, false);
  const BrownianPair pair = theory(s, PairHydrodynamics::None);
  const double R = s.particles.radius, kT = pair.kT;
  double h_max = 0, U_max = -kInf;
  for (double h = 0.05e-9; h < 30e-9; h += 0.001e-9)
    if (pair.energy(h) > U_max) U_max = pair.energy(h), h_max = h;
  const double dh = 0.05e-9;
  const double curvature = (pair.energy(h_max + dh) - 2 * U_max + pair.energy(h_max - dh)) / (dh * dh);
  ASSERT_GT(U_max / kT, 30);
  const double r = 2 * R + h_max;
  const double laplace = 2 * R * std::sqrt(2 * kPi * kT / -curvature) * std::exp(U_max / kT) / (r * r);
  const double W = stability_ratio(pair);
  std::printf("barrier %.1f kT at h = %.2f nm: W = %.4g, Laplace %.4g\n", U_max / kT, h_max * 1e9, W, laplace);
  EXPECT_NEAR(W / laplace, 1.0, 3 * kT / U_max);
}

TEST(StabilityRatio, HonigsHydrodynamicsSlowTheRateMoreThanTheModelsLubrication) {
  // Honig's resistance has the far field (1 + 3R/2h) that the model's
  // lubrication window leaves out: W(Honig) > W(model) > W(none) with van
  // der Waals alone, and Honig with the model's regularised energy diverges.
  const Scene s = pair_scene(125e-9, 0, 10e-9, true);
  const InteractionParams ip = make_interaction_params(s, 1e-5, s.particles.radius);
  const double kT = kBoltzmann * s.brownian.temperature;
  const double none = stability_ratio(brownian_pair(ip, 125e-9, kT, PairHydrodynamics::None));
  const double model = stability_ratio(brownian_pair(ip, 125e-9, kT, PairHydrodynamics::Model));
  const double honig =
      stability_ratio(brownian_pair(ip, 125e-9, kT, PairHydrodynamics::Honig, PairEnergy::Hamaker));
  std::printf("van der Waals only: W = %.4f (no hydrodynamics), %.4f (model), %.4f (Honig)\n", none, model, honig);
  EXPECT_LT(none, 1.0);  // attraction speeds up the rate
  EXPECT_LT(none, model);
  EXPECT_LT(model, honig);
  EXPECT_THROW(brownian_pair(ip, 125e-9, kT, PairHydrodynamics::Honig), std::invalid_argument);
}

// lubrication.pair_normal = "honig" gives the model Honig's resistance, near
// and far, tapered to zero from honig_reach/2 to honig_reach: its W is
// Honig's to the energy's regularisation and the tail beyond the reach
// (with van der Waals alone 1.1 % low at the default reach 8, 0.1 % high
// at 16; the Jeffrey-Onishi squeeze is 38 % low), and with a barrier
// (psi = 12 mV, kappa^-1 = 10 nm: W = 30; +1 %, the squeeze 14 % low).
TEST(StabilityRatio, TheHonigPairResistanceGivesHonigsRate) {
  for (double psi : {0.0, 0.012}) {
    Scene s = pair_scene(125e-9, psi, 10e-9, true);
    const double kT = kBoltzmann * s.brownian.temperature;
    const double honig = stability_ratio(
        brownian_pair(make_interaction_params(s, 1e-5, 125e-9), 125e-9, kT, PairHydrodynamics::Honig, PairEnergy::Hamaker));
    auto W = [&](const char* law, double reach) {
      s.lubrication.pair_normal = law;
      s.lubrication.honig_reach = reach;
      return stability_ratio(brownian_pair(make_interaction_params(s, 1e-5, 125e-9), 125e-9, kT, PairHydrodynamics::Model));
    };
    const double squeeze = W("jeffrey-onishi", 8), reach8 = W("honig", 8), reach16 = W("honig", 16);
    std::printf("psi = %.0f mV: W = %.4g (Honig), %.4g (model, Honig to 8 R), %.4g (to 16 R), %.4g (squeeze)\n",
                psi * 1e3, honig, reach8, reach16, squeeze);
    EXPECT_NEAR(reach8 / honig, 1.0, 0.02) << psi;
    EXPECT_NEAR(reach16 / honig, 1.0, 0.02) << psi;
    if (psi == 0) {
      EXPECT_LT(reach8, reach16);  // the tail left out beyond the reach
    }
    EXPECT_LT(squeeze, (psi == 0 ? 0.7 : 0.9) * honig) << psi;  // the barrier narrows the gap
  }
}

TEST(StabilityRatio, BrownianScenesKeepTheDoubleLayerOutOfTheStiffSolve) {
  Scene s = pair_scene(50e-9, 0.02, 3e-9, true);
  EXPECT_FALSE(make_interaction_params(s, 1e-5, s.particles.radius).pair.double_layer_in_solve);
  s.brownian.enabled = false;
  EXPECT_TRUE(make_interaction_params(s, 1e-5, s.particles.radius).pair.double_layer_in_solve);
}

// Honig's resistance reaches honig_reach R: the pair laws' reach, so the
// neighbour list, widen to it, and a box too small for that list is refused
// naming the key.
TEST(StabilityRatio, TheHonigResistanceSetsThePairReach) {
  Scene s = pair_scene(50e-9, 0, 3e-9, true);
  const double R = s.particles.radius;
  const double squeeze_reach = make_interaction_params(s, 1e-5, R).pair_reach_gap;
  s.lubrication.pair_normal = "honig";
  const InteractionParams ip = make_interaction_params(s, 1e-5, R);
  EXPECT_LT(squeeze_reach, 3 * R);
  EXPECT_DOUBLE_EQ(ip.pair_reach_gap, 8 * R);
  EXPECT_NO_THROW(check_neighbour_reach(s, ip));
  const InteractionParams small = make_interaction_params(s, 16 * R, R);
  try {
    check_neighbour_reach(s, small);
    ADD_FAILURE() << "a 16 R box holds no neighbour list of 2R + 8R + skin";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lubrication.honig_reach"), std::string::npos) << e.what();
  }
}

namespace {

struct PairCounts {
  long long touched = 0, escaped = 0;
  double p() const { return double(touched) / double(touched + escaped); }
  double standard_error() const { return std::sqrt(p() * (1 - p()) / double(touched + escaped)); }
};

// Brownian dynamics of `pairs` independent pairs, each released at centre
// distance b in a random direction about its own lattice site: when its
// spheres touch (r <= 2R) or drift apart to q, the outcome is counted and the
// pair is released again. After `steps` no trial starts that is counted, but
// those under way run to their end: a trial cut off when the run ends is
// more often a long one (an escape, here), and leaving those out made p
// 3 % high with Honig's resistance at 4 trials a pair. The sites are far
// enough apart (and from the walls) that no two pairs interact (Honig's
// resistance reaches further).
PairCounts run_pairs(const Scene& s, double b, double q, int pairs, long long steps, double dt) {
  const double R = s.particles.radius;
  const double spacing = q + 4 * R + (s.lubrication.pair_normal == "honig" ? s.lubrication.honig_reach * R : 0.0);
  const int side = int(std::ceil(std::cbrt(double(pairs))));
  const double L = (side + 1) * spacing;
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> normal;
  std::vector<double> site(3 * pairs), x(6 * pairs);
  auto place = [&](int k, double* xk) {
    double n[3] = {normal(rng), normal(rng), normal(rng)};
    const double norm = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int d = 0; d < 3; ++d) {
      xk[d] = site[3 * k + d] - 0.5 * b * n[d] / norm;
      xk[3 + d] = site[3 * k + d] + 0.5 * b * n[d] / norm;
    }
  };
  for (int k = 0; k < pairs; ++k) {
    site[3 * k] = (k % side + 1) * spacing;
    site[3 * k + 1] = ((k / side) % side + 1) * spacing;
    site[3 * k + 2] = (k / (side * side) + 1) * spacing;
    place(k, &x[6 * k]);
  }
  StepperOptions o;
  o.dt = dt;
  // implicit-stiff, which with Brownian motion keeps the double layer out
  // of the solve (PairLawParams::double_layer_in_solve): in it, p was 13 %
  // low at psi = 22.5 mV, dt = 5e-8 s (docs/physics.md §10).
  o.integrator = Integrator::ImplicitStiff;
  o.implicit_tolerance = 1e-6;
  auto sys = make_system(s, x, {}, {}, {}, L, StepperSetup(o));
  auto hx = Kokkos::create_mirror_view(sys->P.x);
  auto hv = Kokkos::create_mirror_view(sys->P.v);
  PairCounts counts;
  std::vector<char> counted(pairs, 1);  // the pair's trial under way is counted
  int under_way = pairs;
  const long long last_step = 20 * steps;
  for (long long step = 0; under_way > 0 && step < last_step; ++step) {
    sys->step();
    Kokkos::deep_copy(hx, sys->P.x);
    bool released = false;
    for (int k = 0; k < pairs; ++k) {
      const int i = 2 * k, j = 2 * k + 1;
      double r2 = 0;
      for (int d = 0; d < 3; ++d) r2 += (hx(j, d) - hx(i, d)) * (hx(j, d) - hx(i, d));
      const bool touched = r2 <= 4 * R * R, escaped = r2 >= q * q;
      if (!touched && !escaped) continue;
      if (counted[k]) (touched ? counts.touched : counts.escaped)++;
      if (counted[k] && step >= steps) {  // its next trials are not counted
        counted[k] = 0;
        --under_way;
      }
      double xk[6];
      place(k, xk);
      if (!released) Kokkos::deep_copy(hv, sys->P.v);
      for (int d = 0; d < 3; ++d) {
        hx(i, d) = xk[d], hx(j, d) = xk[3 + d];
        hv(i, d) = 0, hv(j, d) = 0;
      }
      released = true;
    }
    if (released) {
      Kokkos::deep_copy(sys->P.x, hx);
      Kokkos::deep_copy(sys->P.v, hv);
      sys->stepper->rebuild_neighbors();
    }
  }
  EXPECT_EQ(under_way, 0) << "trials still under way after " << last_step << " steps";
  for (int i = 0; i < 2 * pairs; ++i) EXPECT_EQ(sys->contacts_of(i), 0) << "particle " << i << " formed a contact";
  return counts;
}

void expect_theory(const char* what, const Scene& s, double b, double q, int pairs, long long steps, double dt) {
  const BrownianPair model = theory(s, PairHydrodynamics::Model);
  const BrownianPair drained = theory(s, PairHydrodynamics::None);
  const PairCounts c = run_pairs(s, b, q, pairs, steps, dt);
  const double p = c.p(), se = c.standard_error(), expected = contact_probability(model, b, q);
  const double W = stability_ratio(model);
  const double W_measured = stability_ratio_from_contact_probability(model, b, q, p);
  std::printf("%s: %lld touched, %lld escaped: p = %.4f +- %.4f, theory %.4f (without lubrication %.4f); "
              "W = %.3f measured, %.3f theory\n",
              what, c.touched, c.escaped, p, se, expected, contact_probability(drained, b, q), W_measured, W);
  EXPECT_GT(c.touched, 100);
  // 3.5 standard errors and 2 % for the step's O(dt) bias. Without the
  // pair's turning drift p is about 10 % low, without lubrication 25 % high.
  EXPECT_NEAR(p, expected, 3.5 * se + 0.02 * expected) << what;
}

}  // namespace

// R = 50 nm, van der Waals (A = 1.3e-20 J, capped at h_min = 0.4 nm) and
// the model's lubrication, no double layer: W = 1.02, where the attraction
// nearly cancels the lubrication's slowing (without hydrodynamics W = 0.90).
// Released at h = 0.2 R, lost at h = 0.6 R; dt = 2.5e-8 s (the free step
// length 0.7 nm).
TEST(StabilityRatio, BrownianPairsTouchAsTheTheoryOfVanDerWaalsAndLubricationSays) {
  const Scene s = pair_scene(50e-9, 0, 3e-9, true);
  const double R = s.particles.radius;
  expect_theory("van der Waals + lubrication", s, 2.2 * R, 2.6 * R, 500, 10000, 2.5e-8);
}

// The same pairs with a double layer, kappa^-1 = 3 nm: psi = 17.5, 20, 22.5 mV
// give W = 3.4, 14.7, 127 (a barrier of about 3, 5 and 7 kT at h ~ 1.5 nm).
// Released at h = 0.1 R (3.3 Debye lengths out), lost at 0.6 R.
TEST(StabilityRatio, BrownianPairsCrossADoubleLayerBarrierAsFuchsSaysOverADecadeOfW) {
  const double psi[3] = {0.0175, 0.02, 0.0225};
  const long long steps[3] = {4000, 10000, 40000};
  for (int k = 0; k < 3; ++k) {
    const Scene s = pair_scene(50e-9, psi[k], 3e-9, true);
    const double R = s.particles.radius;
    char what[64];
    std::snprintf(what, sizeof what, "psi = %.1f mV", psi[k] * 1e3);
    expect_theory(what, s, 2.1 * R, 2.6 * R, 500, steps[k], 5e-8);
  }
}

// Honig's pair resistance (lubrication.pair_normal = "honig") in the same
// pairs: it slows the approach more than the squeeze does (beta = 4.65
// against 2.91 at h = 0.2 R), and its drift through the whole resistance
// must still give Fuchs' splitting probability; without a barrier and with
// psi = 20 mV.
TEST(StabilityRatio, BrownianPairsWithHonigsResistanceTouchAsFuchsSays) {
  // The release distances and steps of the two tests above.
  const double psi[2] = {0.0, 0.02}, release[2] = {2.2, 2.1}, dt[2] = {2.5e-8, 5e-8};
  for (int k = 0; k < 2; ++k) {
    Scene s = pair_scene(50e-9, psi[k], 3e-9, true);
    s.lubrication.pair_normal = "honig";
    const double R = s.particles.radius;
    char what[64];
    std::snprintf(what, sizeof what, "Honig, psi = %.1f mV", psi[k] * 1e3);
    expect_theory(what, s, release[k] * R, 2.6 * R, 500, 10000, dt[k]);
  }
}
