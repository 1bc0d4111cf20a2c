// The implicit-stiff integrator (docs/integrators.md): the contact and wall
// normal stiffness in the implicit solve must leave every equilibrium where
// the laws put it and reach it without overshoot at 40 times the paper's
// step, break a pair at the pull-off force, hold the extreme scene (or stop
// it with advice), with its sliding springs in the solve let a compact
// cluster settle without gaining energy at 7 times the step their explicit
// form allows, and with its stick-or-slip law scaled to the Coulomb cap
// slide a particle at the friction limit and stop it below it.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "core/derived.hpp"
#include "kernels/contact_seeding.hpp"
#include "kernels/laws/hydration.hpp"
#include "kernels/laws/jkr.hpp"
#include "tests/test_support.hpp"

using namespace coagflow;
using coagflow::testing::make_system;
using coagflow::testing::TestSystem;

namespace {

// Twice the `fast` preset's step and 40 times the paper's: twice the
// period of the hydration wall (2.03e-9 s), whose stiffness k0 = pi R F0 =
// 79 N/m the implicit integrator takes explicitly; the implicit-stiff one
// takes it in the solve.
constexpr double kLargeStep = 4e-9;

StepperOptions stiff(double dt, Integrator integ = Integrator::ImplicitStiff) {
  StepperOptions o;
  o.integrator = integ;
  o.dt = dt;
  return o;
}

VecView forces_view(const std::vector<double>& f) {
  const int n = static_cast<int>(f.size() / 3);
  VecView v("test::external_force", n);
  coagflow::testing::upload(v, f);
  return v;
}

// The JKR scales of a pair of equal spheres of radius R (R* = R/2).
law::JkrScales pair_scales(const Scene& s) {
  const double Es = law::effective_young(s.particles.young_modulus, s.particles.poisson_ratio,
                                         s.particles.young_modulus, s.particles.poisson_ratio);
  return law::jkr_scales(s.particles.surface_energy, s.particles.radius / 2, Es);
}

double pair_overlap(const TestSystem& s) {
  const auto x = s.x();
  return 2 * s.scene.particles.radius - std::hypot(x[3] - x[0], x[4] - x[1], x[5] - x[2]);
}

// A pair along x at the box centre, with the given surface gap, at rest.
std::unique_ptr<TestSystem> pair_at_gap(const Scene& sc, double gap, StepperOptions o) {
  const double R = sc.particles.radius, L = 16 * R, c = L / 2;
  const std::vector<double> x = {c - R - gap / 2, c, c, c + R + gap / 2, c, c};
  return make_system(sc, x, {}, {}, {}, L, o);
}

}  // namespace

TEST(StiffIntegrator, JkrPairReleasedAtZeroGapSettlesAtTheEquilibriumOverlap) {
  // Paper defaults (gamma = 0.1 mJ/m^2, Rp = 125 nm), fluid at rest,
  // lubrication on. At zero gap the JKR force pulls the pair in; it must
  // settle at delta_eq = (2/3) 6^{1/3} deltaC = 1.2114 deltaC (F = 0), not
  // overshoot it, and never come near the break point -deltaC.
  Scene sc = coagflow::testing::quiet_scene();
  const double dt = kLargeStep;
  const law::JkrScales js = pair_scales(sc);
  const double d_eq = 2.0 / 3.0 * law::kCbrt6 * js.deltaC;
  ASSERT_NEAR(d_eq / js.deltaC, 1.2114, 1e-4);
  auto sys = pair_at_gap(sc, 0.0, stiff(dt));
  double max_overlap = -1, min_overlap = 1;
  const long long steps = static_cast<long long>(std::ceil(2e-5 / dt));  // 2e-5 s: 100 relaxation times c/k
  for (long long k = 0; k < steps; ++k) {
    sys->step();
    const double ov = pair_overlap(*sys);
    max_overlap = std::max(max_overlap, ov);
    min_overlap = std::min(min_overlap, ov);
  }
  EXPECT_EQ(sys->contacts_of(0), 1) << "still in contact";
  EXPECT_NEAR(pair_overlap(*sys), d_eq, 5e-3 * d_eq) << "settled at delta_eq";
  EXPECT_LE(max_overlap, d_eq * (1 + 5e-3)) << "no overshoot past delta_eq";
  EXPECT_GT(min_overlap, -0.5 * js.deltaC) << "far from the break point -deltaC";
}

TEST(StiffIntegrator, ParticlePressedOnTheRepulsiveWallSettlesAtTheHydrationBalance) {
  // A constant force pushes a particle onto the repulsive lower wall; the
  // gap must settle where hydration balances it,
  // F = pi R F0 delta0 e^{-H/delta0}, without overshooting into the wall, at
  // a light push (H = 4.6 delta0) and a heavy one (H = delta0 ln 2, where the
  // wall is 40 N/m stiff). With lubrication (the model) from a gap of 4 nm;
  // without it from 5 % above the balance, where drag alone damps: there
  // the explicit hydration of the `implicit` integrator is unstable at this
  // step (k dt^2 > 4 m + 2 c_d dt) and the implicit-stiff one must not be.
  for (bool lubrication : {true, false}) {
    Scene sc = coagflow::testing::quiet_scene(lubrication);
    const double dt = kLargeStep;
    const double R = sc.particles.radius, L = 16 * R;
    const law::HydrationParams hp{sc.walls.hydration_F0, sc.walls.hydration_delta0};
    const double k0 = kPi * R * hp.F0;
    for (double push : {0.01 * k0 * hp.delta0, 0.5 * k0 * hp.delta0}) {
      SCOPED_TRACE(std::string(lubrication ? "lubrication" : "no lubrication") + ", push " + std::to_string(push) +
                   " N");
      const double H_eq = hp.delta0 * std::log(k0 * hp.delta0 / push);
      ASSERT_NEAR(law::hydration_force(H_eq, R, hp), push, 1e-9 * push);
      const std::vector<double> x = {L / 2, R + (lubrication ? 4e-9 : 1.05 * H_eq), L / 2};
      auto sys = make_system(sc, x, {}, {}, {}, L, stiff(dt));
      sys->stepper->set_external_force(forces_view({0, -push, 0}));
      const long long steps = static_cast<long long>(std::ceil(2e-5 / dt));
      double min_gap = 1;
      for (long long k = 0; k < steps; ++k) {
        sys->step();
        min_gap = std::min(min_gap, sys->x()[1] - R);
      }
      const double H = sys->x()[1] - R;
      EXPECT_NEAR(H, H_eq, 5e-3 * H_eq);
      EXPECT_GT(min_gap, H_eq * (1 - 5e-3)) << "no overshoot into the wall";
    }
  }
}

TEST(StiffIntegrator, PairPulledApartSlowlyBreaksAtThePullOffForce) {
  // A bonded pair at zero load pulled apart by opposite forces that rise
  // slowly (to 0.95 F_C in 1e-5 s, then F_C per 1e-3 s): under force
  // control JKR has no equilibrium beyond F_C (x^{3/2} = 1/2), so the pair
  // must break (overlap below -deltaC) when the force has just passed F_C.
  Scene sc = coagflow::testing::quiet_scene();
  const double dt = kLargeStep;
  const law::JkrScales js = pair_scales(sc);
  const double d_eq = 2.0 / 3.0 * law::kCbrt6 * js.deltaC;
  auto sys = pair_at_gap(sc, -d_eq, stiff(dt));
  ASSERT_EQ(seed_contacts(sys->P, sys->stepper->neighbors(), sys->C, sys->ip), 1);
  VecView pull("test::pull", 2);
  sys->stepper->set_external_force(pull);
  auto force_at = [&](double t) {
    const double t1 = 1e-5;
    return t < t1 ? 0.95 * js.FC * t / t1 : js.FC * (0.95 + (t - t1) / 1e-3);
  };
  double broke_at = -1;
  const long long max_steps = static_cast<long long>(std::ceil(2e-4 / dt));
  for (long long k = 0; k < max_steps && broke_at < 0; ++k) {
    const double F = force_at(k * dt);
    coagflow::testing::upload(pull, {-F, 0, 0, F, 0, 0});
    sys->step();
    if (pair_overlap(*sys) < -js.deltaC) broke_at = F;
  }
  ASSERT_GT(broke_at, 0) << "the pair did not break";
  EXPECT_NEAR(broke_at / js.FC, 1.0, 0.01) << "breaks at F_C";
  sys->step();  // the contact's state follows at the next force evaluation
  EXPECT_EQ(sys->contacts_of(0), 0);
}

namespace {

// Kinetic plus JKR energy of the bonded pairs (the tangential springs start
// relaxed and, the compression being uniform, stay so).
double cluster_energy(const TestSystem& s, const law::JkrScales& js) {
  const auto x = s.x(), v = s.v(), w = s.omega();
  const auto m = TestSystem::copy(s.P.mass), I = TestSystem::copy(s.P.inertia);
  const double R = s.scene.particles.radius;
  double E = 0;
  for (int i = 0; i < s.P.n; ++i) {
    E += 0.5 * m[i] * (v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] + v[3 * i + 2] * v[3 * i + 2]);
    E += 0.5 * I[i] * (w[3 * i] * w[3 * i] + w[3 * i + 1] * w[3 * i + 1] + w[3 * i + 2] * w[3 * i + 2]);
    for (int j = i + 1; j < s.P.n; ++j) {
      const double u = std::hypot(x[3 * j] - x[3 * i], x[3 * j + 1] - x[3 * i + 1], x[3 * j + 2] - x[3 * i + 2]);
      const double overlap = 2 * R - u;
      if (overlap >= -js.deltaC && u < 2.5 * R) E += law::jkr_energy(overlap, js);
    }
  }
  return E;
}

}  // namespace

TEST(StiffIntegrator, BondedClusterSettlesWithoutGainingEnergyAtSevenTimesTheExplicitSlidingSpringBound) {
  // The compact 13-particle FCC aggregate (36 bonds), each bond compressed
  // to twice its zero-load overlap, released at rest in a fluid at rest:
  // 1e5 steps of 4e-9 s, 7 times the bound of the sliding springs of a
  // 12-bond particle on its spin were they explicit (5.4e-10 s; with them
  // explicit the aggregate keeps a jitter of mm/s from 4e-10 s on). The
  // dissipative forces (lubrication, drag, contact damping) may only take
  // energy out: the kinetic + JKR energy must never rise above its start,
  // the aggregate must come to rest and the bonds must hold.
  Scene sc = coagflow::testing::quiet_scene();
  const double dt = kLargeStep;
  const double R = sc.particles.radius, L = 16 * R;
  const law::JkrScales js = pair_scales(sc);
  const double d_eq = 2.0 / 3.0 * law::kCbrt6 * js.deltaC;
  const double d = 2 * R - 2 * d_eq;  // centre distance: twice the zero-load overlap
  const std::vector<double> x = coagflow::testing::fcc13(L / 2, L / 2, L / 2, d);
  auto sys = make_system(sc, x, {}, {}, {}, L, stiff(dt));
  ASSERT_EQ(seed_contacts(sys->P, sys->stepper->neighbors(), sys->C, sys->ip), 36);
  const double E0 = cluster_energy(*sys, js);
  const double E_rest = 36 * law::jkr_energy(d_eq, js);  // every bond at rest at delta_eq
  ASSERT_GT(E0 - E_rest, 0.1 * std::fabs(E_rest)) << "the start stores energy to release";
  double E_max = E0;
  for (int k = 0; k < 100000; ++k) {
    sys->step();
    if (k % 10 == 9) E_max = std::max(E_max, cluster_energy(*sys, js));
  }
  EXPECT_LE(E_max, E0 + 1e-6 * std::fabs(E0)) << "the energy rose above its start";
  EXPECT_NEAR(cluster_energy(*sys, js), E_rest, 1e-3 * std::fabs(E_rest)) << "every bond at delta_eq";
  const auto v = sys->v();
  double v_max = 0;
  for (double vc : v) v_max = std::max(v_max, std::fabs(vc));
  EXPECT_LT(v_max, 1e-9) << "at rest (m/s)";
  int bonds = 0;
  for (int i = 0; i < sys->P.n; ++i) bonds += sys->contacts_of(i);
  EXPECT_EQ(bonds / 2, 36) << "the aggregate holds together";
}

TEST(StiffIntegrator, ParticleOnTheAdhesiveWallSlidesAtTheFrictionLimitAndStopsBelowIt) {
  // A particle bonded to the adhesive lower wall (no normal load) in a fluid
  // at rest, with the rolling limit out of reach (rolling angle pi/2, so that
  // it slides rather than rolls), its sliding limit F_crit = mu 2 F_C,
  // F_C = 3 pi gamma R. Dragged along x by three times F_crit it must slide
  // at v = (F - F_crit) / (6 pi eta R), the capped friction and the drag in
  // balance, within 0.5 % and steadily from step to step; then pushed by
  // half F_crit, friction must stop it and its spring hold it (below 1e-4 v:
  // what remains is the rolling spring's slow creep, the same at every step).
  // Up to 7.5 times the large step. With the stick-or-slip choice an
  // explicit capped force, decided on the step's start velocities, the slip
  // reverses every step from 1e-8 s on (eta_T dt beyond the contact's
  // inertia) and the particle below the limit never stops: it chatters at
  // half the sliding speed.
  Scene sc = coagflow::testing::quiet_scene();
  sc.walls.lower = "adhesive";
  sc.walls.surface_energy = sc.particles.surface_energy;
  sc.particles.rolling_angle = kPi / 2;
  const double R = sc.particles.radius, L = 16 * R, eta = sc.flow.viscosity;
  const double Es = law::effective_young(sc.particles.young_modulus, sc.particles.poisson_ratio,
                                         sc.walls.young_modulus, sc.walls.poisson_ratio);
  const law::JkrScales js = law::jkr_scales(sc.walls.surface_energy, R, Es);
  const double F_crit = sc.particles.friction * 2 * js.FC;
  ASSERT_NEAR(js.FC, 3 * kPi * sc.walls.surface_energy * R, 1e-9 * js.FC);
  const double push = 3 * F_crit;
  const double v_slide = (push - F_crit) / (6 * kPi * eta * R);
  for (double dt : {1e-9, 2e-9, kLargeStep, 1e-8, 3e-8}) {
    SCOPED_TRACE("dt " + std::to_string(dt) + " s");
    auto sys = make_system(sc, {L / 2, R - 0.5 * js.deltaC, L / 2}, {}, {}, {}, L, stiff(dt));
    sys->run(static_cast<long long>(std::ceil(1e-5 / dt)));  // bonded at rest
    sys->stepper->set_external_force(forces_view({push, 0, 0}));
    sys->run(static_cast<long long>(std::ceil(2e-5 / dt)));  // 25 spin relaxation times c_r / k_R
    double v_min = 1e30, v_max = -1e30;
    for (int k = 0; k < 50; ++k) {
      sys->step();
      v_min = std::min(v_min, sys->v()[0]);
      v_max = std::max(v_max, sys->v()[0]);
    }
    EXPECT_NEAR(0.5 * (v_min + v_max), v_slide, 5e-3 * v_slide) << "sliding at the friction limit";
    EXPECT_LT(v_max - v_min, 1e-3 * v_slide) << "steady from step to step";
    EXPECT_NEAR(sys->x()[1], R - 2.0 / 3.0 * law::kCbrt6 * js.deltaC, 0.05 * js.deltaC) << "on the wall at delta_eq";
    sys->stepper->set_external_force(forces_view({0.5 * F_crit, 0, 0}));
    sys->run(static_cast<long long>(std::ceil(2e-5 / dt)));
    double speed = 0;
    for (int k = 0; k < 50; ++k) {
      sys->step();
      speed = std::max(speed, std::fabs(sys->v()[0]));
    }
    EXPECT_LT(speed, 1e-4 * v_slide) << "held at rest below the limit";
  }
}

TEST(StiffIntegrator, ExtremeSceneRunsStablyOrStopsWithAdvice) {
  // phi = 0.3, Rp = 50 nm, gamma = 1 mJ/m^2, psi = 100 mV, G = 1e6 s^-1,
  // adhesive lower wall, at the large step: either the state stays finite and
  // bounded, or the guard stops the run saying what to change.
  const Scene sc = coagflow::testing::extreme_scene();
  const double R = sc.particles.radius;
  double L = 0;
  const StepperOptions o = stiff(kLargeStep);
  auto sys = coagflow::testing::dense_extreme_suspension(o, &L);
  const int n = sys->P.n;
  const long long steps = static_cast<long long>(std::ceil(2.0 / sc.flow.shear_rate / o.dt));  // G t = 2
  try {
    double max_speed = 0;
    for (long long k = 0; k < steps; ++k) sys->step();
    const auto xe = sys->x(), ve = sys->v();
    for (int i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) ASSERT_TRUE(std::isfinite(xe[3 * i + c]) && std::isfinite(ve[3 * i + c]));
      max_speed = std::max(max_speed, std::hypot(ve[3 * i], ve[3 * i + 1], ve[3 * i + 2]));
      EXPECT_GT(xe[3 * i + 1], 0.9 * R);
      EXPECT_LT(xe[3 * i + 1], L - 0.9 * R);
    }
    EXPECT_LT(max_speed, 2 * sc.flow.shear_rate * L) << "bounded by the flow";
  } catch (const InstabilityError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("Reduce time.dt"), std::string::npos) << what;
    EXPECT_NE(what.find("coagflow check"), std::string::npos) << what;
  }
}
