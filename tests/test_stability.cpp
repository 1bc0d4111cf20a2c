// Stability at the extremes of the parameter space (docs/physics.md §8): bonded
// pairs at the lubrication clamp, particles pressed on both walls, a compact
// cluster with every bond at the clamp, and a dense, strongly adhesive,
// charged suspension in fast shear. The implicit integrator must hold all of
// them at the paper's dt = 1e-10 s with a finite, bounded state and no guard
// trip; the explicit one (velocity Verlet) must fail where the lubrication
// rate passes 2/dt, with the guard's InstabilityError, and hold at a small
// enough step.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <random>
#include <sstream>
#include <vector>

#include "core/placement.hpp"
#include "kernels/contact_seeding.hpp"
#include "kernels/laws/jkr.hpp"
#include "kernels/laws/lubrication.hpp"
#include "tests/test_support.hpp"

using namespace coagflow;
using coagflow::testing::make_system;
using coagflow::testing::TestSystem;
using coagflow::testing::extreme_scene;
using coagflow::testing::fcc13;

namespace {

StepperOptions options(Integrator integ, double dt) {
  StepperOptions o;
  o.integrator = integ;
  o.dt = dt;
  return o;
}

VecView host_to_view(int n, const std::vector<double>& f) {
  VecView v("test::vectors", n);
  auto hv = Kokkos::create_mirror_view(v);
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) hv(i, d) = f[3 * i + d];
  Kokkos::deep_copy(v, hv);
  return v;
}

// JKR zero-load overlap (2/3) 6^{1/3} deltaC of a pair of radius R (R* = R/2) or of a particle on the wall (R* = R).
double zero_load_overlap(const Scene& s, double Rstar, double gamma, double E_other, double nu_other) {
  const double Es = law::effective_young(s.particles.young_modulus, s.particles.poisson_ratio, E_other, nu_other);
  return 2.0 / 3.0 * law::kCbrt6 * law::jkr_scales(gamma, Rstar, Es).deltaC;
}

// Fluid velocity (G y, 0, 0) at each particle, so they start moving with the flow.
std::vector<double> flow_velocities(const std::vector<double>& x, double G) {
  std::vector<double> v(x.size(), 0.0);
  for (size_t i = 0; i < x.size() / 3; ++i) v[3 * i] = G * x[3 * i + 1];
  return v;
}

struct RunRecord {
  double max_overlap = 0, max_speed = 0, max_cg_residual = 0;
  int max_cg_iterations = 0;
  bool finite = true;
};

// Steps the system and records what the assertions need (the guard runs
// inside every step and throws on NaN, wall crossing, runaway speed or
// an overlap beyond time.max_overlap).
RunRecord run_recorded(TestSystem& s, long long steps, int sample_every = 50) {
  RunRecord r;
  for (long long k = 0; k < steps; ++k) {
    const StepStats st = s.step();
    r.max_overlap = std::max(r.max_overlap, double(st.max_overlap_ratio));
    r.max_cg_iterations = std::max(r.max_cg_iterations, st.cg_iterations);
    r.max_cg_residual = std::max(r.max_cg_residual, double(st.cg_relative_residual));
    if (k % sample_every == 0 || k == steps - 1) {
      const auto v = s.v(), x = s.x(), w = s.omega();
      for (size_t i = 0; i < v.size() / 3; ++i) {
        r.max_speed = std::max(r.max_speed, std::hypot(v[3 * i], v[3 * i + 1], v[3 * i + 2]));
        for (int d = 0; d < 3; ++d)
          r.finite = r.finite && std::isfinite(x[3 * i + d]) && std::isfinite(v[3 * i + d]) && std::isfinite(w[3 * i + d]);
      }
    }
  }
  return r;
}

int total_bonds(const TestSystem& s) {
  int b = 0;
  for (int i = 0; i < s.P.n; ++i) b += s.contacts_of(i);
  return b / 2;
}

// Minimum-image separation j - i (periodic in x and z).
std::vector<double> separation(const std::vector<double>& x, int i, int j, double L) {
  std::vector<double> d(3);
  for (int c = 0; c < 3; ++c) {
    d[c] = x[3 * j + c] - x[3 * i + c];
    if (c != 1) d[c] -= L * std::round(d[c] / L);
  }
  return d;
}

// Surface gap of particles i and j.
double gap(const std::vector<double>& x, int i, int j, double R, double L) {
  const auto d = separation(x, i, j, L);
  return std::hypot(d[0], d[1], d[2]) - 2 * R;
}

// Hydration balance of a particle pressed on a repulsive wall with force F
// (docs/physics.md §6, eq. 8, with its linear continuation below contact).
double hydration_equilibrium_gap(double F, double R, const Scene& s) {
  const double k0 = kPi * R * s.walls.hydration_F0, d0 = s.walls.hydration_delta0;
  return F <= k0 * d0 ? d0 * std::log(k0 * d0 / F) : d0 - F / k0;
}

}  // namespace

// ================================================================ implicit

TEST(ImplicitStability, BondedPairHeldAtTheClamp) {
  // A strongly adhesive, charged pair in JKR contact (gap below eps_in R: the
  // lubrication is clamped at its largest value, c/m* ~ 9e10 s^-1 at 50 nm,
  // nine times 1/dt), kicked apart and spun by a 1e6 s^-1 shear.
  Scene sc = extreme_scene();
  const double R = sc.particles.radius, L = 20 * R;
  const double d = 2 * R - zero_load_overlap(sc, R / 2, sc.particles.surface_energy, sc.particles.young_modulus,
                                              sc.particles.poisson_ratio);
  const double c = L / 2, q = d / (2 * std::sqrt(2.0));
  std::vector<double> x = {c - q, c - q, c, c + q, c + q, c};  // bond at 45 degrees in the shear plane
  std::vector<double> v = flow_velocities(x, sc.flow.shear_rate);
  for (int dd = 0; dd < 2; ++dd) v[dd] -= 0.02, v[3 + dd] += 0.02;  // separating at 0.057 m/s
  auto sys = make_system(sc, x, v, {}, {}, L, options(Integrator::Implicit, 1e-10));
  ASSERT_EQ(seed_contacts(sys->P, sys->stepper->neighbors(), sys->C, sys->ip), 1);
  RunRecord r;
  ASSERT_NO_THROW(r = run_recorded(*sys, 10000));  // 2e4 particle steps, G t = 1
  EXPECT_TRUE(r.finite);
  EXPECT_EQ(total_bonds(*sys), 1) << "gamma = 1 mJ/m^2 holds the pair against the kick and the shear";
  const auto xe = sys->x(), ve = sys->v();
  EXPECT_LT(gap(xe, 0, 1, R, L), sc.lubrication.eps_in * R) << "still at the clamp";
  EXPECT_LT(r.max_overlap, 0.05);
  // The kick is damped out: the pair co-rotates, no relative normal motion left.
  const auto sep = separation(xe, 0, 1, L);
  const double nx = sep[0], ny = sep[1], nz = sep[2], nn = std::hypot(nx, ny, nz);
  const double wn = ((ve[0] - ve[3]) * nx + (ve[1] - ve[4]) * ny + (ve[2] - ve[5]) * nz) / nn;
  EXPECT_LT(std::fabs(wn), 1e-2 * 0.057);
  EXPECT_LT(r.max_speed, sc.flow.shear_rate * L) << "bounded by the wall speed";
}

TEST(ImplicitStability, ParticlesPressedOnBothWalls) {
  // One particle pressed on each wall (repulsive: hydration), at two loads:
  // one holding it just inside the clamp (H ~ 0.009 R) and one pressing it
  // through the contact plane onto the linear branch; Rp = 50 nm, so the wall
  // lubrication rate c/m ~ 1.8e11 s^-1 is 18 / dt. Then the adhesive lower
  // wall at gamma_w = 1 mJ/m^2 with the same loads.
  for (bool adhesive : {false, true}) {
    for (double push : {2e-9, 2e-8}) {
      SCOPED_TRACE(std::string(adhesive ? "adhesive" : "repulsive") + " lower wall, push " + std::to_string(push));
      Scene sc = extreme_scene();
      sc.walls.lower = adhesive ? "adhesive" : "repulsive";
      const double R = sc.particles.radius, L = 20 * R;
      const std::vector<double> x = {L / 3, 1.02 * R, L / 2, 2 * L / 3, L - 1.02 * R, L / 2};
      auto sys = make_system(sc, x, flow_velocities(x, sc.flow.shear_rate), {}, {}, L,
                             options(Integrator::Implicit, 1e-10));
      sys->stepper->set_external_force(host_to_view(2, {0, -push, 0, 0, push, 0}));
      RunRecord r;
      ASSERT_NO_THROW(r = run_recorded(*sys, 5000));
      EXPECT_TRUE(r.finite);
      EXPECT_LT(r.max_overlap, 0.05);
      const auto xe = sys->x(), ve = sys->v();
      const double H_up = L - xe[4] - R;
      // The upper wall is repulsive: the gap balances hydration against the push.
      EXPECT_NEAR(H_up, hydration_equilibrium_gap(push, R, sc), 1e-3 * R);
      EXPECT_LT(std::fabs(ve[4]), 1e-6) << "at rest normal to the wall";
      if (!adhesive) {
        EXPECT_NEAR(xe[1] - R, hydration_equilibrium_gap(push, R, sc), 1e-3 * R);
      } else {
        EXPECT_EQ(sys->step().wall_contacts, 1) << "in JKR contact with the adhesive wall";
        EXPECT_LT(std::fabs(ve[1]), 1e-6);
      }
      EXPECT_LT(r.max_speed, 2 * sc.flow.shear_rate * L);
    }
  }
}

TEST(ImplicitStability, CompactClusterWithEveryBondAtTheClamp) {
  // 13 particles, 36 JKR bonds at zero load (all gaps below eps_in R), in a
  // 1e6 s^-1 shear with psi = 100 mV: the centre has 12 clamped links, whose
  // coupled rate is ~0.72 (z+1) c/m* ~ 9e11 s^-1 = 90 / dt at 50 nm.
  Scene sc = extreme_scene();
  const double R = sc.particles.radius, L = 20 * R;
  const double d = 2 * R - zero_load_overlap(sc, R / 2, sc.particles.surface_energy, sc.particles.young_modulus,
                                              sc.particles.poisson_ratio);
  const std::vector<double> x = fcc13(L / 2, L / 2, L / 2, d);
  auto sys = make_system(sc, x, flow_velocities(x, sc.flow.shear_rate), {}, {}, L, options(Integrator::Implicit, 1e-10));
  ASSERT_EQ(seed_contacts(sys->P, sys->stepper->neighbors(), sys->C, sys->ip), 36);
  RunRecord r;
  ASSERT_NO_THROW(r = run_recorded(*sys, 2000));  // 2.6e4 particle steps
  EXPECT_TRUE(r.finite);
  EXPECT_EQ(total_bonds(*sys), 36) << "the aggregate holds together";
  EXPECT_LT(r.max_overlap, 0.05);
  EXPECT_GT(r.max_cg_iterations, 0) << "the links are coupled: CG must run";
  EXPECT_LE(r.max_cg_residual, 1e-9);
  // Bounded: nothing moves faster than the flow across the cluster plus a margin.
  EXPECT_LT(r.max_speed, 2 * sc.flow.shear_rate * (L / 2 + 2 * d));
}

TEST(ImplicitStability, DenseAdhesiveChargedSuspensionInFastShear) {
  // All the extremes at once: phi = 0.3, Rp = 50 nm, gamma = 1 mJ/m^2,
  // psi = 100 mV, G = 1e6 s^-1, adhesive lower wall (gamma_w = 1 mJ/m^2),
  // random placement with the minimum gap 0.05 Rp (every neighbour is in the
  // lubrication window).
  const Scene sc = extreme_scene();
  double L = 0;
  auto sys = coagflow::testing::dense_extreme_suspension(options(Integrator::Implicit, 1e-10), &L);
  RunRecord r;
  ASSERT_NO_THROW(r = run_recorded(*sys, 600));  // 6e4 particle steps
  EXPECT_TRUE(r.finite);
  EXPECT_LT(r.max_overlap, 0.05);
  EXPECT_LT(r.max_speed, 2 * sc.flow.shear_rate * L);
  EXPECT_LE(r.max_cg_residual, 1e-9) << "every implicit solve converged";
  EXPECT_GT(r.max_cg_iterations, 0);
}

// ================================================================ explicit

namespace {

// A particle at the paper's radius pressed on the repulsive lower wall: the
// hydration balance puts it at H ~ 0.004 R, inside the clamp, where the wall
// lubrication rate is c/m ~ 2.9e10 s^-1 (docs/physics.md §8).
std::unique_ptr<TestSystem> pressed_on_wall(Integrator integ, double dt, double push, bool rate_guard = true) {
  Scene sc;  // paper defaults, R = 125 nm, G = 1e5
  const double R = sc.particles.radius, L = 16 * R;
  const std::vector<double> x = {L / 2, 1.008 * R, L / 2};
  StepperSeams seams;
  seams.explicit_rate_guard = rate_guard;
  auto sys = make_system(sc, x, flow_velocities(x, sc.flow.shear_rate), {}, {}, L, {options(integ, dt), seams});
  sys->stepper->set_external_force(host_to_view(1, {0, -push, 0}));
  return sys;
}

// The compact 13-particle aggregate at the paper's radius and gamma = 0.1 mJ/m^2, bonded at zero load.
std::unique_ptr<TestSystem> clamped_cluster(Integrator integ, double dt, bool rate_guard = true) {
  Scene sc;
  const double R = sc.particles.radius, L = 16 * R;
  const double d = 2 * R - zero_load_overlap(sc, R / 2, sc.particles.surface_energy, sc.particles.young_modulus,
                                              sc.particles.poisson_ratio);
  const std::vector<double> x = fcc13(L / 2, L / 2, L / 2, d);
  StepperSeams seams;
  seams.explicit_rate_guard = rate_guard;
  auto sys = make_system(sc, x, flow_velocities(x, sc.flow.shear_rate), {}, {}, L, {options(integ, dt), seams});
  EXPECT_EQ(seed_contacts(sys->P, sys->stepper->neighbors(), sys->C, sys->ip), 36);
  return sys;
}

double mean_spin_z(const TestSystem& s) {
  const auto w = s.omega();
  double m = 0;
  for (int i = 0; i < s.P.n; ++i) m += w[3 * i + 2];
  return m / s.P.n;
}

}  // namespace

TEST(ExplicitStability, ParticlePressedOnTheWallFailsAtThePaperStep) {
  const double push = 5e-9;
  Scene sc;
  const double H_eq = hydration_equilibrium_gap(push, sc.particles.radius, sc);
  ASSERT_LT(H_eq, sc.lubrication.eps_in * sc.particles.radius) << "the load must hold it inside the clamp";

  // The rate guard stops it as soon as the particle is inside the clamp
  // (c_w/m = 2.9e10 s^-1, rate*dt = 2.9 > 2).
  auto bad = pressed_on_wall(Integrator::Explicit, 1e-10, push);
  EXPECT_THROW(bad->run(2000), InstabilityError);
  EXPECT_LT(bad->stepper->steps(), 10);

  // Why that guard: without it the failure is silent. The normal velocity
  // flips sign and grows ~1.9x a step until the particle is thrown out to
  // where dt*rate < 2, creeps back, and is thrown out again: a bounded
  // oscillation that never reaches the hydration balance and trips none of
  // the NaN / speed / overlap / wall checks.
  {
    auto silent = pressed_on_wall(Integrator::Explicit, 1e-10, push, false);
    double H_min = 1, v_max = 0;
    for (int k = 0; k < 3000; ++k) {
      ASSERT_NO_THROW(silent->step());
      if (k < 1000) continue;
      H_min = std::min(H_min, silent->x()[1] - sc.particles.radius);
      v_max = std::max(v_max, std::fabs(silent->v()[1]));
    }
    EXPECT_GT(H_min, 2 * H_eq) << "it hovers far above the balance";
    const double c_clamp = law::lub_normal_wall_coefficient(0, sc.particles.radius, silent->ip.lub);
    EXPECT_GT(v_max, 10 * push / c_clamp) << "and it rattles far faster than the push could drive it at the clamp";
  }

  // At dt = 2e-11 (lambda dt ~ 0.6) velocity Verlet holds and finds the same
  // balance as the implicit integrator at the paper's step.
  for (auto [integ, dt] : {std::pair{Integrator::Explicit, 2e-11}, std::pair{Integrator::Implicit, 1e-10}}) {
    auto good = pressed_on_wall(integ, dt, push);
    RunRecord r;
    ASSERT_NO_THROW(r = run_recorded(*good, long(1e-7 / dt)));
    EXPECT_TRUE(r.finite);
    EXPECT_NEAR(good->x()[1] - sc.particles.radius, H_eq, 1e-3 * sc.particles.radius);
  }
}

TEST(ExplicitStability, ClusterAtTheClampFailsAtThePaperStep) {
  // Stopped by the rate guard at once, and, without it, by the blow-up the
  // guard foresees (speed limit or overlap within a few hundred steps).
  auto bad = clamped_cluster(Integrator::Explicit, 1e-10);
  EXPECT_THROW(bad->run(2000), InstabilityError);
  EXPECT_LT(bad->stepper->steps(), 2);
  auto blowup = clamped_cluster(Integrator::Explicit, 1e-10, false);
  EXPECT_THROW(blowup->run(2000), InstabilityError);

  // dt = 1e-11 (~0.94 of the docs/physics.md §8 estimate 0.72 (z+1) per 1e-10 s
  // for the centre's z = 12) holds; the implicit integrator holds at 1e-10 s.
  // Both keep all bonds and spin the near-spherical aggregate with the
  // fluid, Omega_z ~ -G/2.
  double spin[2] = {0, 0};
  int k = 0;
  for (auto [integ, dt] : {std::pair{Integrator::Explicit, 1e-11}, std::pair{Integrator::Implicit, 1e-10}}) {
    auto good = clamped_cluster(integ, dt);
    RunRecord r;
    ASSERT_NO_THROW(r = run_recorded(*good, long(3e-8 / dt)));
    EXPECT_TRUE(r.finite);
    EXPECT_EQ(total_bonds(*good), 36);
    spin[k++] = mean_spin_z(*good);
  }
  const double G = Scene{}.flow.shear_rate;
  EXPECT_NEAR(spin[0] / (-G / 2), 1.0, 0.1);
  EXPECT_NEAR(spin[1] / spin[0], 1.0, 0.02) << "both integrators give the same rotation";
}

// ================================================================ the guard

TEST(ExplicitStability, DragAloneBoundsTheStepWithoutLubrication) {
  // Without lubrication the rate bound is the drag's c_d/m = 1/tau, checked
  // once per particle order instead of in every step's kernel: it must still
  // stop a step above 2 tau at once, and let one below it run.
  Scene sc;
  sc.lubrication.enabled = false;
  const double R = sc.particles.radius, L = 40 * R;
  const double m = 4.0 / 3.0 * kPi * R * R * R * sc.particles.density;
  const double tau = m / (6 * kPi * sc.flow.viscosity * R);
  const std::vector<double> x = {0.5 * L, 0.5 * L, 0.5 * L};
  auto bad = make_system(sc, x, {}, {}, {}, L, options(Integrator::Explicit, 2.2 * tau));
  try {
    bad->step();
    ADD_FAILURE() << "dt = 2.2 tau must be refused";
  } catch (const InstabilityError& e) {
    EXPECT_NE(std::string(e.what()).find("damping rate"), std::string::npos) << e.what();
  }
  auto good = make_system(sc, x, {}, {}, {}, L, options(Integrator::Explicit, 1.8 * tau));
  EXPECT_NO_THROW(good->run(50));
}

// Every state of a grid for the guard tests: sane, non-finite anywhere,
// outside the walls, too fast, a spin whose square overflows while it is
// finite, and combinations of them. f(xp, x, v, om, what) with xp the
// position in PosReal and x in Real (L = 1e-5 m, vmax = 10 m/s).
template <class F>
void for_each_guard_state(F&& f) {
  const double L = 1e-5;
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> coords = {0.5 * L, 0.0, L, -1e-9, L + 1e-9, nan, inf, -inf};
  const std::vector<double> speeds = {0.0, 3.0, -9.9, 10.0, 10.5, nan, inf, -inf};
  const std::vector<double> spins = {0.0, 1e6, 1e200, nan, inf};
  for (double cx : coords)
    for (double cy : coords)
      for (double s : speeds)
        for (double w : spins) {
          const PosReal xp[3] = {PosReal(cx), PosReal(cy), PosReal(0.25 * L)};
          const Vec3 x(Real(cx), Real(cy), Real(0.25 * L)), v(Real(0.3 * s), Real(s), Real(0)), om(Real(w), 0, Real(w));
          std::ostringstream what;
          what << "x " << cx << " y " << cy << " v " << s << " spin " << w;
          f(xp, x, v, om, what.str());
        }
}

TEST(Guard, QuickGuardCodeIsTheFullClassification) {
  // The fused kernel's short test must return guard_code's answer for every state.
  const double L = 1e-5, vmax = 10;
  int cases = 0, not_ok = 0;
  for_each_guard_state([&](const PosReal* xp, const Vec3& x, const Vec3& v, const Vec3& om, const std::string& what) {
    const int full = guard_code(x, v, om, Real(L), Real(vmax));
    EXPECT_EQ(quick_guard_code(xp, v, om, Real(L), Real(vmax * vmax), Real(vmax)), full) << what;
    ++cases;
    not_ok += full != kGuardOk;
  });
  EXPECT_GT(not_ok, cases / 2) << "most cases must be failures of some kind";
}

// The guard's classification written out with early returns: the first
// failing test, in priority order.
static int reference_guard_code(const Vec3& x, const Vec3& v, const Vec3& om, double L, double vmax) {
  for (const Vec3* u : {&x, &v, &om})
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite((*u)[c])) return kGuardNotFinite;
  if (x.y < 0 || x.y > L) return kGuardThroughWall;
  if (double(norm2(v)) > vmax * vmax) return kGuardTooFast;
  return kGuardOk;
}

TEST(Guard, BranchFreeGuardCodeIsTheClassificationInPriorityOrder) {
  // The fused kernel classifies in vector lanes with selects; it must return
  // the first failing test's code for every state.
  const double L = 1e-5, vmax = 10;
  int cases = 0;
  std::map<int, int> seen;
  for_each_guard_state([&](const PosReal*, const Vec3& x, const Vec3& v, const Vec3& om, const std::string& what) {
    const int expected = reference_guard_code(x, v, om, L, vmax);
    EXPECT_EQ(guard_code(x, v, om, Real(L), Real(vmax)), expected) << what;
    ++cases;
    ++seen[expected];
  });
  for (int code : {kGuardNotFinite, kGuardThroughWall, kGuardTooFast, kGuardOk})
    EXPECT_GT(seen[code], cases / 50) << "code " << code << " must be exercised";
}

