// Brownian motion (kernels/brownian_forces.hpp, docs/physics.md §10): free
// spheres diffuse at Stokes-Einstein's D at the presets' step and share
// kT/2 per degree of freedom where the step resolves the momentum
// relaxation; a lubricated pair's noise is equal and opposite, along the
// line of centres, with the variance 2 kT c / dt; the counter-keyed numbers
// do not depend on the particles' order in memory.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "kernels/brownian_forces.hpp"
#include "kernels/laws/hydration.hpp"
#include "kernels/laws/lubrication.hpp"
#include "kernels/stability_ratio.hpp"
#include "test_support.hpp"

using namespace coagflow;
using coagflow::testing::make_system;
using coagflow::testing::StepperSetup;

namespace {

constexpr double kT293 = kBoltzmann * 293.15;

// n free spheres at rest in still fluid, well inside a box of 400 Rp: no
// pair forces, no lubrication, no walls within reach.
std::unique_ptr<coagflow::testing::TestSystem> free_spheres(int n, double dt, double* L_out) {
  Scene s = coagflow::testing::quiet_scene(false);
  s.particles.hamaker = 0;
  s.particles.surface_energy = 0;
  s.brownian.enabled = true;
  const double R = s.particles.radius, L = 400 * R;
  std::vector<double> x;
  // On a lattice of 20 Rp spacing: never within reach of each other.
  const int side = int(std::ceil(std::cbrt(double(n))));
  for (int k = 0; k < n; ++k) {
    const int a = k % side, b = (k / side) % side, c = k / (side * side);
    x.insert(x.end(), {L * 0.3 + 20 * R * a, L * 0.3 + 20 * R * b, L * 0.3 + 20 * R * c});
  }
  StepperOptions o;
  o.dt = dt;
  *L_out = L;
  return make_system(s, x, {}, {}, {}, L, StepperSetup(o));
}

double unwrapped(double d, double L) { return d - L * std::round(d / L); }

// The mean over particles and axes of the squared displacement in each of
// `windows` windows of `steps` steps (displacements far below L, so the
// nearest image on every axis).
double mean_square_displacement(coagflow::testing::TestSystem& sys, int windows, int steps, double L) {
  double sum = 0;
  long long samples = 0;
  std::vector<double> x0 = sys.x();
  for (int w = 0; w < windows; ++w) {
    sys.run(steps);
    const std::vector<double> x1 = sys.x();
    for (std::size_t k = 0; k < x1.size(); ++k) {
      const double d = unwrapped(x1[k] - x0[k], L);
      sum += d * d;
      ++samples;
    }
    x0 = x1;
  }
  return sum / double(samples);
}

}  // namespace

// Backward Euler makes the velocity an AR(1) sequence, v' = a v + noise with
// a = m / (m + c dt), whose sum over n steps has the variance
//   2 D n dt [1 - 2a (1 - a^n) / (n (1 - a^2))]:
// the exact Stokes-Einstein rate at long times, less the memory of the
// velocity at the window's start (3.9 % for the windows here).
TEST(BrownianMotion, FreeSpheresDiffuseAtStokesEinsteinsRate) {
  // dt = 1e-9 s (the fast presets' step, 0.29 of the momentum relaxation
  // time): 20 windows of 100 steps, 1000 spheres, 3 axes.
  double L = 0;
  const double dt = 1e-9;
  auto sys = free_spheres(1000, dt, &L);
  const double R = sys->scene.particles.radius, eta = sys->scene.flow.viscosity;
  const double D = kT293 / (6 * M_PI * eta * R);
  sys->run(50);  // from rest to the thermal velocities
  const double per_axis = mean_square_displacement(*sys, 20, 100, L);
  const double m = 4.0 / 3.0 * M_PI * R * R * R * sys->scene.particles.density;
  const double a = m / (m + 6 * M_PI * eta * R * dt), n = 100;
  const double memory = 2 * a * (1 - std::pow(a, n)) / (n * (1 - a * a));
  // 60000 squared displacements: 0.6 % standard error.
  EXPECT_NEAR(per_axis / (2 * D * n * dt * (1 - memory)), 1.0, 0.02)
      << "D measured " << per_axis / (2 * n * dt) << ", kT/(6 pi eta R) " << D;
}

TEST(BrownianMotion, FreeSpheresShareKTOverTwoPerDegreeOfFreedom) {
  // dt = 2e-11 s resolves the translational (3.5e-9 s) and rotational
  // (1.0e-9 s) relaxation; backward Euler then gives kT (1 + c dt / 2m)^-1.
  double L = 0;
  const double dt = 2e-11;
  auto sys = free_spheres(1000, dt, &L);
  const double R = sys->scene.particles.radius, eta = sys->scene.flow.viscosity;
  const double m = 4.0 / 3.0 * M_PI * R * R * R * sys->scene.particles.density, I = 0.4 * m * R * R;
  const double c_t = 6 * M_PI * eta * R, c_r = 8 * M_PI * eta * R * R * R;
  sys->run(1000);  // ~6 translational relaxation times from rest
  double trans = 0, rot = 0;
  long long samples = 0;
  for (int k = 0; k < 40; ++k) {
    sys->run(200);
    const std::vector<double> v = sys->v(), w = sys->omega();
    for (std::size_t q = 0; q < v.size(); ++q) {
      trans += m * v[q] * v[q];
      rot += I * w[q] * w[q];
      ++samples;
    }
  }
  EXPECT_NEAR(trans / samples / (kT293 / (1 + c_t * dt / (2 * m))), 1.0, 0.02);
  EXPECT_NEAR(rot / samples / (kT293 / (1 + c_r * dt / (2 * I))), 1.0, 0.02);
}

TEST(BrownianMotion, PairNoiseIsEqualOppositeAlongTheNormalWithTheFluctuationDissipationVariance) {
  // Two spheres 0.1 R apart, far from the walls, the drag left out
  // (viscosity 0): the pair's lubrication noise and drift alone. The noise
  // has the variance 2 kT c / dt, c the squeeze coefficient at the gap; the
  // mean is the drift -kT c'/c that opens the gap.
  Scene s = coagflow::testing::quiet_scene(true);
  s.particles.hamaker = 0;
  s.particles.surface_energy = 0;
  const double R = s.particles.radius, L = 40 * R;
  const double gap = 0.1 * R, dt = 1e-9;
  const double e[3] = {0.6, 0.0, 0.8};
  auto sys = make_system(s, {0.5 * L, 0.5 * L, 0.5 * L, 0.5 * L + (2 * R + gap) * e[0], 0.5 * L,
                             0.5 * L + (2 * R + gap) * e[2]}, {}, {}, {}, L);
  const double c = law::lub_normal_pair_coefficient(gap, R, R, sys->ip.lub);
  const double slope = law::lub_normal_pair_coefficient_slope(gap, R, R, sys->ip.lub);
  ASSERT_GT(c, 0.0);
  ASSERT_LT(slope, 0.0);
  double sum = 0, sum2 = 0;
  const int steps = 20000;
  for (int step = 0; step < steps; ++step) {
    Kokkos::deep_copy(sys->P.force, 0.0);
    Kokkos::deep_copy(sys->P.torque, 0.0);
    add_brownian_forces(sys->P, sys->stepper->neighbors(), sys->ip, 0.0, dt, step, kT293, 7);
    const std::vector<double> f = sys->force();
    const double along = f[0] * e[0] + f[1] * e[1] + f[2] * e[2];  // on sphere 0, towards sphere 1
    for (int d = 0; d < 3; ++d) {
      ASSERT_NEAR(f[d], -f[3 + d], 1e-12 * std::fabs(along)) << "step " << step;
      ASSERT_NEAR(f[d], e[d] * along, 1e-12 * std::fabs(along)) << "step " << step;
    }
    sum += along;
    sum2 += along * along;
  }
  const double mean = sum / steps, var = sum2 / steps - mean * mean;
  const double sigma2 = 2 * kT293 * c / dt;
  // 20000 samples of a chi-square with one degree of freedom: 1 % standard error.
  EXPECT_NEAR(var / sigma2, 1.0, 0.04);
  // The drift kT c'/c (towards the partner is +: it pushes sphere 0 away),
  // 1.4 % of the noise's standard deviation here, within 4 standard errors.
  EXPECT_NEAR(mean, 0.0, 4 * std::sqrt(sigma2 / steps));
  // The drift kT c'/c (towards the partner is +: it pushes sphere 0 away)
  // is far below the noise at dt = 1e-9 s; at dt = 1e6 s the noise is 2e-5
  // of it, and the force is the drift.
  Kokkos::deep_copy(sys->P.force, 0.0);
  add_brownian_forces(sys->P, sys->stepper->neighbors(), sys->ip, 0.0, 1e6, 0, kT293, 7);
  const std::vector<double> f = sys->force();
  EXPECT_NEAR((f[0] * e[0] + f[1] * e[1] + f[2] * e[2]) / (kT293 * slope / c), 1.0, 1e-3);
  // With the drags, mu = 2 / (6 pi eta R): the gap's drift -kT mu c'/(1 + c mu)
  // and the turning of the normal mobility, -2 kT c mu / r, which closes the
  // gap (the pair's relative mobility m n n + mu (1 - n n) has the divergence
  // (m' + 2 (m - mu)/r) n).
  const double mu = 2 / law::stokes_drag_coefficient(sys->ip.viscosity, R), r = 2 * R + gap;
  const double opening = -kT293 * mu * slope / (1 + c * mu) - 2 * kT293 * c * mu / r;
  Kokkos::deep_copy(sys->P.force, 0.0);
  add_brownian_forces(sys->P, sys->stepper->neighbors(), sys->ip, sys->ip.viscosity, 1e6, 0, kT293, 7);
  const std::vector<double> g = sys->force();
  EXPECT_NEAR(-(g[0] * e[0] + g[1] * e[1] + g[2] * e[2]) / opening, 1.0, 1e-3);
}

// A sphere pressed on the repulsive wall by a constant force F samples
// p(H) ~ exp(-(U_h(H) + F H)/kT), U_h the hydration energy (eq. 8), at every
// gap, though its friction there is the wall's lubrication c_w(H) ~ 1/H:
// without the drift of the position-dependent friction it would sample
// c_w(H) p(H). 600 spheres far apart, F = kT / 1 nm, dt = 1e-8 s
// (implicit-stiff: the hydration stiffness is in the solve), 12 gaps per
// sphere 8000 steps apart (longer than the gap's relaxation, ~7000 steps at
// H = 1 nm): Kolmogorov-Smirnov against the Boltzmann distribution at 1 %.
TEST(BrownianMotion, GapsAtTheRepulsiveWallFollowTheBoltzmannDistribution) {
  Scene s = coagflow::testing::quiet_scene(true);
  s.particles.hamaker = 0;
  s.particles.surface_energy = 0;
  s.brownian.enabled = true;
  const double R = s.particles.radius, L = 400 * R, ell = 1e-9, F = kT293 / ell;
  const int side = 24, n = side * side;
  std::vector<double> x;
  for (int a = 0; a < side; ++a)
    for (int b = 0; b < side; ++b) x.insert(x.end(), {(a + 0.5) * L / side, R + 3e-9, (b + 0.5) * L / side});
  StepperOptions o;
  o.dt = 1e-8;
  o.integrator = Integrator::ImplicitStiff;
  o.implicit_tolerance = 1e-8;
  auto sys = make_system(s, x, {}, {}, {}, L, StepperSetup(o));
  VecView push("push", n);
  auto hp = Kokkos::create_mirror_view(push);
  for (int i = 0; i < n; ++i) hp(i, 0) = 0, hp(i, 1) = -F, hp(i, 2) = 0;
  Kokkos::deep_copy(push, hp);
  sys->stepper->set_external_force(push);
  sys->run(20000);
  std::vector<double> gaps;
  for (int k = 0; k < 12; ++k) {
    sys->run(8000);
    const std::vector<double> now = sys->x();
    for (int i = 0; i < n; ++i) gaps.push_back(now[3 * i + 1] - R);
  }
  std::sort(gaps.begin(), gaps.end());
  // The Boltzmann distribution function on a fine grid (trapezoid rule).
  const law::HydrationParams hp_wall = sys->ip.wall.hydration;
  const double lo = -1e-9, hi = 40e-9;
  const int cells = 200000;
  std::vector<double> cdf(cells + 1, 0.0);
  auto density = [&](double H) { return std::exp(-(law::hydration_energy(H, R, hp_wall) + F * H) / kT293); };
  for (int k = 1; k <= cells; ++k) {
    const double a = lo + (hi - lo) * (k - 1) / cells, b = lo + (hi - lo) * k / cells;
    cdf[k] = cdf[k - 1] + 0.5 * (density(a) + density(b)) * (b - a);
  }
  for (double& c : cdf) c /= cdf.back();
  auto model = [&](double H) {
    const double u = (H - lo) / (hi - lo) * cells;
    if (u <= 0) return 0.0;
    if (u >= cells) return 1.0;
    const int k = int(u);
    return cdf[k] + (u - k) * (cdf[k + 1] - cdf[k]);
  };
  double worst = 0;
  const double m = double(gaps.size());
  for (std::size_t k = 0; k < gaps.size(); ++k) {
    const double f = model(gaps[k]);
    worst = std::max({worst, std::fabs(f - k / m), std::fabs(f - (k + 1) / m)});
  }
  std::printf("Kolmogorov-Smirnov distance %.4f over %.0f gaps (1 %% critical value %.4f)\n", worst, m,
              1.628 / std::sqrt(m));
  EXPECT_LT(worst, 1.628 / std::sqrt(m)) << "Kolmogorov-Smirnov distance " << worst << " over " << m << " gaps; "
                                         << "median gap " << gaps[gaps.size() / 2] << " m";
}

TEST(BrownianMotion, ForcesFollowTheIdsNotTheMemoryOrderAndAreIndependent) {
  // The same two spheres with their storage swapped draw the same numbers:
  // each sphere's force is the same, wherever it is stored.
  Scene s = coagflow::testing::quiet_scene(false);
  s.particles.hamaker = 0;
  s.particles.surface_energy = 0;
  const double R = s.particles.radius, L = 40 * R;
  auto a = make_system(s, {0.3 * L, 0.5 * L, 0.5 * L, 0.7 * L, 0.5 * L, 0.5 * L}, {}, {}, {}, L);
  auto b = make_system(s, {0.7 * L, 0.5 * L, 0.5 * L, 0.3 * L, 0.5 * L, 0.5 * L}, {}, {}, {}, L);
  auto ids = Kokkos::create_mirror_view(b->P.id);
  ids(0) = 1;
  ids(1) = 0;
  Kokkos::deep_copy(b->P.id, ids);
  for (auto* sys : {a.get(), b.get()}) {
    Kokkos::deep_copy(sys->P.force, 0.0);
    Kokkos::deep_copy(sys->P.torque, 0.0);
    add_brownian_forces(sys->P, sys->stepper->neighbors(), sys->ip, 1e-3, 1e-9, 42, kT293, 3);
  }
  const std::vector<double> fa = a->force(), fb = b->force(), ta = a->torque(), tb = b->torque();
  for (int d = 0; d < 3; ++d) {
    EXPECT_EQ(fa[d], fb[3 + d]);
    EXPECT_EQ(fa[3 + d], fb[d]);
    EXPECT_EQ(ta[d], tb[3 + d]);
  }
  EXPECT_NE(fa[0], fa[3]);
  // The six numbers of a sphere's step are independent: over 4000 steps the
  // correlations of F_x with F_y, F_z and the torque's components stay
  // within 4 standard errors of 0.
  const int steps = 4000;
  std::vector<double> sums(6, 0.0), cross(6, 0.0), squares(6, 0.0);
  for (int step = 0; step < steps; ++step) {
    Kokkos::deep_copy(a->P.force, 0.0);
    Kokkos::deep_copy(a->P.torque, 0.0);
    add_brownian_forces(a->P, a->stepper->neighbors(), a->ip, 1e-3, 1e-9, step, kT293, 3);
    const std::vector<double> f = a->force(), t = a->torque();
    const double q[6] = {f[0], f[1], f[2], t[0], t[1], t[2]};
    for (int k = 0; k < 6; ++k) {
      sums[k] += q[k];
      squares[k] += q[k] * q[k];
      cross[k] += q[0] * q[k];
    }
  }
  for (int k = 1; k < 6; ++k) {
    const double cov = cross[k] / steps - sums[0] / steps * sums[k] / steps;
    const double var0 = squares[0] / steps - std::pow(sums[0] / steps, 2);
    const double vark = squares[k] / steps - std::pow(sums[k] / steps, 2);
    EXPECT_LT(std::fabs(cov / std::sqrt(var0 * vark)), 4.0 / std::sqrt(double(steps))) << "component " << k;
  }
}

TEST(BrownianMotion, LubricationSlopesMatchFiniteDifferences) {
  const law::LubricationParams lub{1e-3, 0.01, 0.5};
  const double R = 125e-9;
  for (double Rj : {R, 0.6 * R}) {
    for (double eps : {0.02, 0.05, 0.1, 0.3, 0.45}) {
      const double h = eps * std::min(R, Rj), dh = 1e-6 * h;
      const double fd = (law::lub_normal_pair_coefficient(h + dh, R, Rj, lub) -
                         law::lub_normal_pair_coefficient(h - dh, R, Rj, lub)) / (2 * dh);
      EXPECT_NEAR(law::lub_normal_pair_coefficient_slope(h, R, Rj, lub) / fd, 1.0, 1e-6) << eps;
      const double fw = (law::lub_normal_wall_coefficient(h + dh, Rj, lub) -
                         law::lub_normal_wall_coefficient(h - dh, Rj, lub)) / (2 * dh);
      EXPECT_NEAR(law::lub_normal_wall_coefficient_slope(h, Rj, lub) / fw, 1.0, 1e-6) << eps;
    }
    // Clamped (inside eps_in) and beyond eps_out: flat.
    EXPECT_EQ(law::lub_normal_pair_coefficient_slope(0.005 * R, R, Rj, lub), 0.0);
    EXPECT_EQ(law::lub_normal_pair_coefficient_slope(0.6 * R, R, Rj, lub), 0.0);
    EXPECT_EQ(law::lub_normal_wall_coefficient_slope(-1e-9, R, lub), 0.0);
  }
  // Honig's resistance, out to 8 R_h, through its taper from 4 R_h.
  law::LubricationParams honig = lub;
  honig.honig_reach = 8;
  for (double Rj : {R, 0.6 * R}) {
    const double a = 2 * R * Rj / (R + Rj);
    for (double u : {0.02, 0.3, 1.0, 3.0, 4.5, 6.0, 7.9}) {
      const double h = u * a, dh = 1e-6 * h;
      const double fd = (law::lub_normal_pair_coefficient(h + dh, R, Rj, honig) -
                         law::lub_normal_pair_coefficient(h - dh, R, Rj, honig)) / (2 * dh);
      EXPECT_NEAR(law::lub_normal_pair_coefficient_slope(h, R, Rj, honig) / fd, 1.0, 1e-6) << u;
    }
    EXPECT_EQ(law::lub_normal_pair_coefficient_slope(0.005 * std::min(R, Rj), R, Rj, honig), 0.0);
    EXPECT_EQ(law::lub_normal_pair_coefficient_slope(8.1 * a, R, Rj, honig), 0.0);
  }
}

// Honig's far-field resistance summed pair by pair (lubrication.pair_normal
// = "honig") slows every sphere of a suspension: a free neighbour at r takes
// (beta - 1)/(2 beta) of the mobility along the line of centres, so a
// sphere's short-time diffusivity is D0 [1 - sum_j (beta_j - 1)/(6 beta_j)]
// to first order, on average 1 - K phi (crowding_coefficient: K = 24 at
// honig_reach = 8, where the exact many-sphere hydrodynamics give 1.83),
// and with the resistances summed (below) a little less slowed. 1000 spheres at
// phi = 0.01, no forces: the mean-squared displacement over windows of 20
// steps with the resistance, against the same spheres and noise without it.
TEST(BrownianMotion, HonigsPairwiseResistanceSlowsASuspensionAsItsSumSays) {
  Scene s = coagflow::testing::quiet_scene(true);
  s.particles.hamaker = 0;
  s.particles.surface_energy = 0;
  s.brownian.enabled = true;
  s.lubrication.pair_normal = "honig";
  const int n = 1000;
  const double R = s.particles.radius, phi = 0.01, dt = 2.5e-8;
  const double L = std::cbrt(n * 4.0 / 3.0 * M_PI * R * R * R / phi);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uni(0, 1);
  // From a to b, the nearest image in x and z (y has the walls).
  auto separation = [L](const double* a, const double* b, double d[3]) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) {
      d[k] = b[k] - a[k];
      if (k != 1) d[k] = unwrapped(d[k], L);
      d2 += d[k] * d[k];
    }
    return d2;
  };
  std::vector<double> x;
  while (int(x.size()) < 3 * n) {  // random, 0.1 R apart at least, 12 R from the walls
    const double p[3] = {L * uni(rng), 12 * R + (L - 24 * R) * uni(rng), L * uni(rng)};
    bool free = true;
    double d[3];
    for (std::size_t k = 0; free && k < x.size(); k += 3) free = separation(&x[k], p, d) > (2.1 * R) * (2.1 * R);
    if (free) x.insert(x.end(), p, p + 3);
  }
  StepperOptions o;
  o.dt = dt;
  o.integrator = Integrator::ImplicitStiff;
  o.implicit_tolerance = 1e-8;
  auto msd = [&](bool resistance, double* predicted) {
    Scene t = s;
    t.lubrication.enabled = resistance;
    auto sys = make_system(t, x, {}, {}, {}, L, StepperSetup(o));
    const law::LubricationParams lub = make_interaction_params(s, L, R).lub;
    const double c_d = law::stokes_drag_coefficient(s.flow.viscosity, R);
    // The configuration's own prediction, at the start and the end: each
    // sphere's resistance c_d (1 + sum_j e_j n_j n_j), a free neighbour's
    // link in series with its drag, e_j = (beta_j - 1)/(beta_j + 1) (exact
    // for one neighbour: mobility along n (1 - (beta - 1)/(2 beta))/c_d);
    // the mean of a third of the trace of its inverse.
    auto slowing = [&](const std::vector<double>& y) {
      double sum = 0;
      for (int i = 0; i < n; ++i) {
        double A[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
        for (int j = 0; j < n; ++j) {
          if (i == j) continue;
          double d[3];
          const double d2 = separation(&y[3 * i], &y[3 * j], d);
          const double r = std::sqrt(d2);
          const double beta = 1 + 2 * law::lub_normal_pair_coefficient(r - 2 * R, R, R, lub) / c_d;
          const double e = (beta - 1) / (beta + 1);
          for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) A[a][b] += e * d[a] * d[b] / d2;
        }
        const double det = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
                           A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                           A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
        const double trace_inverse = (A[1][1] * A[2][2] - A[1][2] * A[2][1]) + (A[0][0] * A[2][2] - A[0][2] * A[2][0]) +
                                     (A[0][0] * A[1][1] - A[0][1] * A[1][0]);
        sum += trace_inverse / (3 * det);
      }
      return sum / n;
    };
    const double before = slowing(sys->x());
    const double per_axis = mean_square_displacement(*sys, 30, 20, L);
    *predicted = 0.5 * (before + slowing(sys->x()));
    return per_axis;
  };
  double predicted = 0, ignored = 0;
  const double with = msd(true, &predicted), without = msd(false, &ignored);
  const double first_order =
      1 - phi * crowding_coefficient(brownian_pair(make_interaction_params(s, L, R), R, kT293, PairHydrodynamics::Model));
  std::printf("D_s/D0 = %.4f measured, %.4f from the configuration's summed resistances, 1 - K phi = %.4f\n",
              with / without, predicted, first_order);
  EXPECT_LT(predicted, 0.85);  // a large effect: 1.83 phi would be 0.018
  // 90000 squared displacements a run, the same noise in both: ~0.5 %.
  EXPECT_NEAR(with / without, predicted, 0.02);
  EXPECT_NEAR(with / without, first_order, 0.04);  // what `coagflow check` and the warning say
}
