// The contact links of the implicit-stiff integrator (docs/integrators.md):
// a sticking contact hands kappa = kT dt + etaT on its slip, and its
// twisting and rolling links on its relative spin, at the new velocities to
// the implicit solve, which then runs over the translation and the scaled
// rotation (2n rows, kernels/implicit_hydrodynamics.hpp). The operator must
// be symmetric positive definite, leave a rigid motion of an aggregate alone
// (no slip, so no link force: this fixes the signs of the normals and the
// lever arms), resist a particle rolling on the wall by its rolling link
// alone, and the conjugate gradients must solve it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "kernels/contact_seeding.hpp"
#include "kernels/implicit_hydrodynamics.hpp"
#include "kernels/laws/drag.hpp"
#include "kernels/laws/jkr.hpp"
#include "kernels/pair_forces.hpp"
#include "kernels/wall_forces.hpp"
#include "tests/test_support.hpp"

using namespace coagflow;
using coagflow::testing::make_system;
using coagflow::testing::TestSystem;

namespace {

constexpr bool kDouble = sizeof(Real) == 8;
constexpr double kDt = 4e-9;

// A compact 13-particle aggregate (36 bonds, each at twice the zero-load
// overlap) at the box centre, and a 14th particle in contact with the
// adhesive lower wall, all at rest; their contacts seeded.
struct Aggregate {
  std::unique_ptr<TestSystem> sys;
  LubricationLinks links;
  WallLubrication wl;
  PairResults res;
  double L = 0;
};

Aggregate aggregate_with_wall_particle() {
  Scene sc = coagflow::testing::quiet_scene();
  sc.walls.lower = "adhesive";
  sc.walls.surface_energy = sc.particles.surface_energy;
  const double R = sc.particles.radius;
  Aggregate a;
  a.L = 16 * R;
  const double Es = law::effective_young(sc.particles.young_modulus, sc.particles.poisson_ratio,
                                         sc.particles.young_modulus, sc.particles.poisson_ratio);
  const law::JkrScales js = law::jkr_scales(sc.particles.surface_energy, R / 2, Es);
  const double d_eq = 2.0 / 3.0 * law::kCbrt6 * js.deltaC;
  std::vector<double> x = coagflow::testing::fcc13(a.L / 2, a.L / 2, a.L / 2, 2 * R - 2 * d_eq);
  for (double c : {a.L / 5, R - 0.5 * js.deltaC, a.L / 5}) x.push_back(c);  // pressed into the wall
  StepperOptions o;
  o.integrator = Integrator::ImplicitStiff;
  o.dt = kDt;
  a.sys = make_system(sc, x, {}, {}, {}, a.L, o);
  TestSystem& s = *a.sys;
  EXPECT_EQ(seed_contacts(s.P, s.stepper->neighbors(), s.C, s.ip), 36);
  const int entries = s.stepper->neighbors().total_pairs();
  a.links.ensure(entries, true);
  a.res.ensure(entries);
  a.wl.ensure(s.P.n, true);
  // Forces (and links) at the start, as a step of the integrator takes them.
  Kokkos::deep_copy(s.P.force, 0);
  Kokkos::deep_copy(s.P.torque, 0);
  evaluate_pairs(make_pair_evaluator(s.P, s.stepper->neighbors(), s.C, s.ip, kDt, true, a.links, a.res, kDt));
  compute_wall_forces(s.P, s.C, s.ip, kDt, true, a.wl, kDt);
  return a;
}

std::vector<double> random_rows(int rows, unsigned seed, double scale) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<double> r(3 * rows);
  for (double& e : r) e = scale * U(g);
  return r;
}

double dot_host(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

VecView rows_view(const std::vector<double>& h) {
  VecView v("test::rows", h.size() / 3);
  coagflow::testing::upload(v, h);
  return v;
}

int sliding_links(const Aggregate& a) {
  const auto k = TestSystem::copy(a.links.sliding);
  int count = 0;
  for (double c : k) count += c > 0;
  return count;
}

}  // namespace

TEST(ContactLinks, EveryStickingBondAndTheWallContactGetItsLinks) {
  Aggregate a = aggregate_with_wall_particle();
  EXPECT_EQ(sliding_links(a), 2 * 36) << "both entries of each of the 36 bonds";
  const auto spin = TestSystem::copy(a.links.spin);  // [twisting, rolling] per entry
  int twisting = 0, rolling = 0;
  for (size_t k = 0; k < spin.size() / 2; ++k) twisting += spin[2 * k] > 0, rolling += spin[2 * k + 1] > 0;
  EXPECT_EQ(twisting, 2 * 36);
  EXPECT_EQ(rolling, 2 * 36);
  const auto kw = TestSystem::copy(a.wl.sliding);
  const auto contact = TestSystem::copy(a.sys->C.wall_contact);
  EXPECT_EQ(contact[13], 1);
  // kappa = kT dt + etaT with kT = 8 G* a >= 8 G* a0 (6^(-2/3)): the wall
  // contact's spring alone gives kT dt of order 1e-8 N s/m.
  EXPECT_GT(kw[13], 1e-9);
  EXPECT_GT(TestSystem::copy(a.wl.rolling)[13], 0);
  EXPECT_GT(TestSystem::copy(a.wl.twisting)[13], 0);
}

TEST(ContactLinks, CoupledOperatorIsSymmetricPositiveDefinite) {
  Aggregate a = aggregate_with_wall_particle();
  TestSystem& s = *a.sys;
  const int n = s.P.n, rows = 2 * n;
  const double eta = s.ip.viscosity;
  ImplicitHydrodynamics ih(n);
  VecView Aa("Aa", rows), Ab("Ab", rows);
  const auto m = TestSystem::copy(s.P.mass), I = TestSystem::copy(s.P.inertia), R = TestSystem::copy(s.P.radius);
  for (unsigned seed = 1; seed <= 4; ++seed) {
    // Velocities ~1 mm/s and R W of the same size.
    const auto ha = random_rows(rows, seed, 1e-3), hb = random_rows(rows, 100 + seed, 1e-3);
    ih.apply_coupled(s.P, s.stepper->neighbors(), a.links, a.wl, s.C.wall_contact, eta, kDt, rows_view(ha), Aa);
    ih.apply_coupled(s.P, s.stepper->neighbors(), a.links, a.wl, s.C.wall_contact, eta, kDt, rows_view(hb), Ab);
    const auto hAa = TestSystem::copy(Aa), hAb = TestSystem::copy(Ab);
    const double bAa = dot_host(hb, hAa), aAb = dot_host(ha, hAb);
    EXPECT_NEAR(bAa, aAb, (kDouble ? 1e-10 : 1e-4) * std::sqrt(dot_host(hAa, hAa) * dot_host(hb, hb))) << "symmetric";
    // a.Aa above its inertial part: the links only add dissipation.
    double inertial = 0;
    for (int i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) {
        inertial += m[i] / kDt * ha[3 * i + c] * ha[3 * i + c];
        inertial += I[i] / kDt / (R[i] * R[i]) * ha[3 * (n + i) + c] * ha[3 * (n + i) + c];
      }
    EXPECT_GT(dot_host(ha, hAa), inertial);
  }
}

TEST(ContactLinks, ARigidMotionOfTheAggregateSlipsNowhere) {
  // The aggregate translating and turning as a rigid body: v_i = V + W x
  // (x_i - x_c), every spin W. No contact slips (the lever arms add up to
  // the centre distance), none closes and none turns against its partner,
  // so the links add nothing: A u is the diagonal (m/dt + c_d) v,
  // (I/dt + c_r) W / R exactly, to round-off. The particle rolling on the
  // wall does not slip either: only its rolling link, kR P_t W / R, acts.
  Aggregate a = aggregate_with_wall_particle();
  TestSystem& s = *a.sys;
  const int n = s.P.n, rows = 2 * n;
  const double eta = s.ip.viscosity;
  const auto x = s.x();
  const auto m = TestSystem::copy(s.P.mass), I = TestSystem::copy(s.P.inertia), R = TestSystem::copy(s.P.radius);
  const Vec3 V(1e-3, -2e-3, 0.5e-3), W(3e3, -1e4, 7e3);  // m/s, 1/s: |W| R ~ |V|
  std::vector<double> u(3 * rows, 0.0);
  for (int i = 0; i < 13; ++i) {
    const Vec3 r(x[3 * i] - x[0], x[3 * i + 1] - x[1], x[3 * i + 2] - x[2]);  // particle 0 is the centre
    const Vec3 vi = V + cross(W, r);
    for (int c = 0; c < 3; ++c) {
      u[3 * i + c] = vi[c];
      u[3 * (n + i) + c] = R[i] * W[c];
    }
  }
  // The wall particle rolls without slipping: v = W x (R y) (its contact
  // point, at -R y, is at rest); W about z, so it stays tangential.
  const Vec3 Ww(0, 0, 2e4);
  const Vec3 vw = cross(Ww, Vec3(0, R[13], 0));
  for (int c = 0; c < 3; ++c) {
    u[3 * 13 + c] = vw[c];
    u[3 * (n + 13) + c] = R[13] * Ww[c];
  }
  ImplicitHydrodynamics ih(n);
  VecView Au("Au", rows);
  ih.apply_coupled(s.P, s.stepper->neighbors(), a.links, a.wl, s.C.wall_contact, eta, kDt, rows_view(u), Au);
  const auto hAu = TestSystem::copy(Au);
  const double roll_w = TestSystem::copy(a.wl.rolling)[13];
  ASSERT_GT(roll_w, 0);
  double err2 = 0, ref2 = 0;
  for (int i = 0; i < n; ++i) {
    const double diag_v = m[i] / kDt + double(law::stokes_drag_coefficient(eta, R[i]));
    double diag_w = (I[i] / kDt + double(law::rotational_drag_coefficient(eta, R[i]))) / (R[i] * R[i]);
    if (i == 13) diag_w += roll_w / (R[i] * R[i]);  // W about z: P_t W = W
    for (int c = 0; c < 3; ++c) {
      const double ev = diag_v * u[3 * i + c], ew = diag_w * u[3 * (n + i) + c];
      err2 += std::pow(hAu[3 * i + c] - ev, 2) + std::pow(hAu[3 * (n + i) + c] - ew, 2);
      ref2 += ev * ev + ew * ew;
    }
  }
  // The links' own size, for scale: kappa |u| is ~10 times (m/dt) |u| here.
  ASSERT_GT(sliding_links(a), 0);
  EXPECT_LT(std::sqrt(err2 / ref2), kDouble ? 1e-9 : 1e-4) << "a rigid motion met link forces";

  // The same aggregate with one particle's spin reversed does slip: the
  // operator must then differ from the diagonal (the test above can fail).
  for (int c = 0; c < 3; ++c) u[3 * (n + 1) + c] = -u[3 * (n + 1) + c];
  ih.apply_coupled(s.P, s.stepper->neighbors(), a.links, a.wl, s.C.wall_contact, eta, kDt, rows_view(u), Au);
  const auto hAu2 = TestSystem::copy(Au);
  double diff2 = 0;
  for (int i = 0; i < n; ++i) {
    const double diag_v = m[i] / kDt + double(law::stokes_drag_coefficient(eta, R[i]));
    for (int c = 0; c < 3; ++c) diff2 += std::pow(hAu2[3 * i + c] - diag_v * u[3 * i + c], 2);
  }
  EXPECT_GT(std::sqrt(diff2 / ref2), 1e-2);
}

TEST(ContactLinks, ConjugateGradientsSolveTheCoupledSystem) {
  Aggregate a = aggregate_with_wall_particle();
  TestSystem& s = *a.sys;
  const int n = s.P.n, rows = 2 * n;
  const double eta = s.ip.viscosity;
  // Random explicit forces and torques, and a random start (the warm start).
  const auto hF = random_rows(n, 7, 1e-9), hT = random_rows(n, 8, 1e-16);
  coagflow::testing::upload(s.P.force, hF);
  coagflow::testing::upload(s.P.torque, hT);
  const auto hv = random_rows(n, 9, 1e-3), hw = random_rows(n, 10, 1e4);
  coagflow::testing::upload(s.P.v, hv);
  coagflow::testing::upload(s.P.omega, hw);
  const auto m = TestSystem::copy(s.P.mass), I = TestSystem::copy(s.P.inertia), R = TestSystem::copy(s.P.radius);
  // b: (m v/dt + F) and (I W/dt + T)/R (fluid at rest).
  std::vector<double> b(3 * rows);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      b[3 * i + c] = m[i] / kDt * hv[3 * i + c] + hF[3 * i + c];
      b[3 * (n + i) + c] = (I[i] / kDt * hw[3 * i + c] + hT[3 * i + c]) / R[i];
    }
  FlowAtParticles still;
  ImplicitHydrodynamics ih(n);
  const ImplicitSolveResult r = ih.solve_coupled(s.P, s.stepper->neighbors(), a.links, a.wl, s.C.wall_contact, eta,
                                                 still, kDt, kDouble ? 1e-12 : 1e-6, 500);
  std::printf("  coupled CG: %d iterations to relative residual %.1e, %d links\n", r.iterations,
              double(r.relative_residual), r.links);
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.iterations, 0);
  // The solution, (v, R W), through the operator again.
  const auto v = s.v(), w = s.omega();
  std::vector<double> u(3 * rows);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      u[3 * i + c] = v[3 * i + c];
      u[3 * (n + i) + c] = R[i] * w[3 * i + c];
    }
  VecView Au("Au", rows);
  ih.apply_coupled(s.P, s.stepper->neighbors(), a.links, a.wl, s.C.wall_contact, eta, kDt, rows_view(u), Au);
  const auto hAu = TestSystem::copy(Au);
  double res2 = 0, b2 = 0;
  for (int k = 0; k < 3 * rows; ++k) res2 += std::pow(hAu[k] - b[k], 2), b2 += b[k] * b[k];
  EXPECT_LT(std::sqrt(res2 / b2), kDouble ? 1e-10 : 1e-4);
}
