// Lubrication through the force kernels and the time integrator:
//  - the pair and wall loops give F_j = -F_i = c (w.n) n with the docs/physics.md §5
//    coefficient, zero at and beyond eps_out, and the unequal-sphere form
//    reduces to the equal-sphere one at lambda = 1;
//  - the implicit resistance operator is symmetric positive definite, CG
//    solves it, and without pair links the solve is direct (no iteration);
//  - two spheres pushed together by a constant force, and a sphere pushed
//    toward a wall, follow the gap ODE
//        m* h'' = -F - (c(h) + c_drag) h'
//    within 1% down to eps_in with the implicit integrator at the paper's
//    dt = 1e-10 s, R = 125 nm (reference: RK4 in long double with tiny steps,
//    and the exact first integral m* h' + int (c + c_drag) dh + F t = const).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <vector>

#include "kernels/implicit_hydrodynamics.hpp"
#include "kernels/pair_forces.hpp"
#include "kernels/wall_forces.hpp"
#include "tests/test_support.hpp"

using namespace coagflow;
using coagflow::testing::make_system;
using coagflow::testing::TestSystem;
using LD = long double;

namespace {

constexpr double kR = 125e-9;  // the paper's radius
constexpr double kEta = 1e-3;
constexpr double kEpsIn = 0.01, kEpsOut = 0.5;
constexpr double kL = 16 * kR;  // box: walls 7 R away from the pair
constexpr bool kDouble = sizeof(Real) == 8;

// No DLVO, no hydration, no flow: lubrication (and drag) are the only
// hydrodynamics, the push the only other force. With gamma = 0 a contact
// would be Hertz: every run stops before the surfaces touch.
Scene quiet_scene() {
  Scene s;
  s.particles.radius = kR;
  s.particles.hamaker = 0;
  s.particles.surface_energy = 0;
  s.particles.surface_potential = 0;
  s.walls.hydration_F0 = 0;
  s.walls.hamaker = 0;
  s.flow.shear_rate = 0;
  s.flow.viscosity = kEta;
  s.lubrication.eps_in = kEpsIn;
  s.lubrication.eps_out = kEpsOut;
  return s;
}

LD mass_of(LD R) { return LD(4) / 3 * LD(kPi) * R * R * R * 1000; }

// ---------------------------------------------------------------- references
// The resistance laws of docs/physics.md §5 written out again in long double
// (independent of kernels/laws/lubrication.hpp), with their antiderivatives.
enum class Law { PairFull, PairLeading, WallCoxBrenner };

struct Resistance {
  Law law;
  LD R = kR, eps_in = kEpsIn, eps_out = kEpsOut, eta = kEta;

  LD shape(LD e) const {
    const LD L = -std::log(e);
    switch (law) {
      case Law::PairFull: return 1 / (4 * e) + LD(9) / 40 * L + LD(3) / 112 * e * L;
      case Law::PairLeading: return 1 / (4 * e);
      case Law::WallCoxBrenner: return 1 / e + L / 5 + e * L / 21;
    }
    return 0;
  }
  // d/de of this is shape(e) - shape(eps_out) (without the clamp).
  LD shape_integral(LD e) const {
    const LD ln = std::log(e);
    const LD I1 = e - e * ln;                  // int ln(1/e) de
    const LD I2 = e * e / 4 - e * e * ln / 2;  // int e ln(1/e) de
    const LD out = shape(eps_out) * e;
    switch (law) {
      case Law::PairFull: return ln / 4 + LD(9) / 40 * I1 + LD(3) / 112 * I2 - out;
      case Law::PairLeading: return ln / 4 - out;
      case Law::WallCoxBrenner: return ln + I1 / 5 + I2 / 21 - out;
    }
    return 0;
  }
  LD six_pi_eta_R() const { return 6 * LD(kPi) * eta * R; }
  // c(h): zero beyond eps_out, clamped below eps_in.
  LD operator()(LD h) const {
    LD e = h / R;
    if (!(e < eps_out)) return 0;
    if (e < eps_in) e = eps_in;
    return six_pi_eta_R() * (shape(e) - shape(eps_out));
  }
  // int_{h_out}^{h} c dh' for eps_in R <= h (zero beyond the window).
  LD integral(LD h) const {
    const LD e = h / R;
    if (!(e < eps_out)) return 0;
    return six_pi_eta_R() * R * (shape_integral(e) - shape_integral(eps_out));
  }
};

// m* h'' = -F - (c(h) + c_drag) h', from rest at h0.
struct GapOde {
  LD mstar, F, c_drag;
  std::function<LD(LD)> c;
};

struct Crossing {
  LD level, t = -1, hdot = 0;
};

// Classic RK4 with a fixed step far below the fastest relaxation time
// m*/c(eps_in); records when h first falls below each level (linear
// interpolation inside the step, whose error is far below the 1% asked).
std::vector<Crossing> reference_crossings(const GapOde& ode, LD h0, std::vector<LD> levels, LD dt, LD t_max) {
  std::vector<Crossing> out;
  for (LD l : levels) out.push_back({l});
  auto acc = [&](LD h, LD hd) { return (-ode.F - (ode.c(h) + ode.c_drag) * hd) / ode.mstar; };
  LD h = h0, hd = 0, t = 0;
  size_t next = 0;
  while (next < out.size() && t < t_max) {
    const LD k1h = hd, k1v = acc(h, hd);
    const LD k2h = hd + dt / 2 * k1v, k2v = acc(h + dt / 2 * k1h, hd + dt / 2 * k1v);
    const LD k3h = hd + dt / 2 * k2v, k3v = acc(h + dt / 2 * k2h, hd + dt / 2 * k2v);
    const LD k4h = hd + dt * k3v, k4v = acc(h + dt * k3h, hd + dt * k3v);
    const LD h1 = h + dt / 6 * (k1h + 2 * k2h + 2 * k3h + k4h);
    const LD hd1 = hd + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    while (next < out.size() && h1 <= out[next].level) {
      const LD f = (h - out[next].level) / (h - h1);
      out[next].t = t + f * dt;
      out[next].hdot = hd + f * (hd1 - hd);
      ++next;
    }
    h = h1, hd = hd1, t += dt;
  }
  return out;
}

std::vector<LD> gap_levels(LD R) {
  std::vector<LD> l;
  for (double e : {0.45, 0.4, 0.3, 0.2, 0.1, 0.05, 0.03, 0.02, 0.015, 0.012, kEpsIn}) l.push_back(e * R);
  return l;
}

// --------------------------------------------------------------- simulation
// Runs the system with a constant push until the gap (from `gap_of`) has
// crossed every level; the gap rate is (h_n - h_{n-1})/dt, the velocity the
// semi-implicit step moved with.
std::vector<Crossing> simulated_crossings(TestSystem& sys, std::function<double(const TestSystem&)> gap_of,
                                          std::vector<LD> levels, long long max_steps) {
  std::vector<Crossing> out;
  for (LD l : levels) out.push_back({l});
  const double dt = sys.stepper->options().dt;
  double h = gap_of(sys);
  size_t next = 0;
  for (long long n = 0; n < max_steps && next < out.size(); ++n) {
    sys.step();
    const double h1 = gap_of(sys);
    while (next < out.size() && h1 <= out[next].level) {
      const double f = (h - double(out[next].level)) / (h - h1);
      out[next].t = (n + f) * dt;
      out[next].hdot = (h1 - h) / dt;
      ++next;
    }
    h = h1;
  }
  return out;
}

VecView constant_force(int n, const std::vector<double>& f) {
  VecView v("test::external_force", n);
  auto hv = Kokkos::create_mirror_view(v);
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) hv(i, d) = f[3 * i + d];
  Kokkos::deep_copy(v, hv);
  return v;
}

double pair_gap(const TestSystem& s) {
  const auto x = s.x();
  const double dx = x[3] - x[0], dy = x[4] - x[1], dz = x[5] - x[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz) - 2 * kR;
}

double wall_gap(const TestSystem& s) { return s.x()[1] - kR; }

coagflow::testing::StepperSetup implicit_at_paper_step(bool drag) {
  StepperOptions o;
  o.integrator = Integrator::Implicit;
  o.dt = 1e-10;
  StepperSeams seams;
  seams.drag = drag;
  return {o, seams};
}

// Compares simulated and reference crossings, and checks the exact first
// integral m* h' + int (c + c_drag) dh + F t = const on the simulated path.
void expect_follows_reference(const std::vector<Crossing>& sim, const std::vector<Crossing>& ref, const GapOde& ode,
                              const Resistance& lub, LD h0, double rel) {
  ASSERT_EQ(sim.size(), ref.size());
  const LD I0 = lub.integral(h0) + ode.c_drag * h0;
  double worst = 0;
  for (size_t k = 0; k < sim.size(); ++k) worst = std::max(worst, std::fabs(double(sim[k].t / ref[k].t) - 1));
  std::printf("  largest relative deviation of the arrival times from the reference: %.2e\n", worst);
  for (size_t k = 0; k < sim.size(); ++k) {
    SCOPED_TRACE("gap level eps = " + std::to_string(double(sim[k].level / lub.R)));
    ASSERT_GT(ref[k].t, 0) << "reference never reached the level";
    ASSERT_GT(sim[k].t, 0) << "simulation never reached the level";
    EXPECT_NEAR(double(sim[k].t / ref[k].t), 1.0, rel);
    const LD I = ode.mstar * sim[k].hdot + lub.integral(sim[k].level) + ode.c_drag * sim[k].level + ode.F * sim[k].t;
    EXPECT_NEAR(double((I - I0) / (ode.F * sim[k].t)), 0.0, rel);
  }
  // At eps_in the motion is quasi-steady: h' = -F/(c(eps_in) + c_drag).
  const LD h_in = lub.eps_in * lub.R;
  const LD hdot_qs = -ode.F / (lub(h_in) + ode.c_drag);
  EXPECT_NEAR(double(sim.back().hdot / hdot_qs), 1.0, rel);
  EXPECT_NEAR(double(ref.back().hdot / hdot_qs), 1.0, rel);
}

// ----------------------------------------------------------------- kernels
struct PairSetup {
  std::unique_ptr<TestSystem> sys;
  Vec3 n;
};

// Two particles (radii Ri, Rj) at surface gap h along a random direction,
// with random velocities and spins, in the middle of the box.
PairSetup pair_at_gap(double h, double Ri, double Rj, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  Vec3 n;
  do n = Vec3(U(g), U(g), U(g)); while (norm(n) < 0.2 || norm(n) > 1);
  n = (1 / norm(n)) * n;
  const double u = Ri + Rj + h;
  const Vec3 c(kL / 2, kL / 2, kL / 2);
  const Vec3 xi = c - (0.5 * u) * n, xj = c + (0.5 * u) * n;
  std::vector<double> v, w;
  for (int k = 0; k < 6; ++k) v.push_back(1e-3 * U(g)), w.push_back(1e4 * U(g));
  PairSetup s;
  s.sys = make_system(quiet_scene(), {xi.x, xi.y, xi.z, xj.x, xj.y, xj.z}, v, w, {Ri, Rj}, 3 * kL);
  s.n = n;
  return s;
}

struct KernelForces {
  std::vector<double> F, T;
  std::vector<double> link_c;  // implicit mode: coefficient per neighbour entry
};

KernelForces pair_kernel(TestSystem& s) {
  Kokkos::deep_copy(s.P.force, 0);
  Kokkos::deep_copy(s.P.torque, 0);
  const NeighborList& nl = s.stepper->neighbors();
  compute_pair_forces(s.P, nl, s.C, s.ip, 0, false, LubricationLinks{});
  KernelForces k{s.force(), s.torque(), {}};
  LubricationLinks links;
  links.ensure(nl.total_pairs());
  Kokkos::deep_copy(s.P.force, 0);
  compute_pair_forces(s.P, nl, s.C, s.ip, 0, true, links);
  auto hc = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), links.coefficient);
  for (int e = 0; e < nl.total_pairs(); ++e) k.link_c.push_back(hc(e));
  return k;
}

// Jeffrey-Onishi X for lambda = Rj/Ri at xi (docs/physics.md §5), in long double.
LD jo_X(LD xi, LD l) {
  const LD q = (1 + l) * (1 + l) * (1 + l);
  const LD L = -std::log(xi);
  return 2 * l * l / q / xi + l * (1 + 7 * l + l * l) / (5 * q) * L +
         (1 + 18 * l - 29 * l * l + 18 * l * l * l + l * l * l * l) / (42 * q) * xi * L;
}

// The expected pair coefficient from the docs/physics.md formula.
LD expected_pair_c(LD h, LD Ri, LD Rj) {
  const LD rmin = std::min(Ri, Rj);
  if (!(h < kEpsOut * rmin)) return 0;
  const LD hc = std::max(h, LD(kEpsIn) * rmin);
  const LD s = Ri + Rj;
  return 6 * LD(kPi) * kEta * Ri * (jo_X(2 * hc / s, Rj / Ri) - jo_X(2 * kEpsOut * rmin / s, Rj / Ri));
}

// Equal-sphere formula, eps = h/R.
LD expected_equal_c(LD h, LD R) {
  Resistance r{Law::PairFull, R};
  return r(h);
}

}  // namespace

// ======================================================= through the kernels

TEST(LubricationKernel, PairForceIsSymmetricAndMatchesTheLaw) {
  int seed = 1;
  for (double eps : {0.005, 0.01, 0.02, 0.1, 0.3, 0.49}) {
    for (double lambda : {1.0, 0.5, 2.0, 3.7}) {
      const double Ri = kR, Rj = lambda * kR, h = eps * std::min(Ri, Rj);
      auto ps = pair_at_gap(h, Ri, Rj, seed++);
      TestSystem& s = *ps.sys;
      const KernelForces k = pair_kernel(s);
      const auto v = s.v();
      const Vec3 dv(v[0] - v[3], v[1] - v[4], v[2] - v[5]);
      const LD c = expected_pair_c(h, Ri, Rj);
      const Vec3 Fexp = Real(-c * dot(dv, ps.n)) * ps.n;  // (w.n) = (v_i - v_j).n: spins add nothing normal
      SCOPED_TRACE("eps = " + std::to_string(eps) + ", lambda = " + std::to_string(lambda));
      const double scale = norm(Fexp);
      ASSERT_GT(scale, 0);
      for (int d = 0; d < 3; ++d) {
        EXPECT_EQ(k.F[d], -k.F[3 + d]) << "Newton's third law, bit for bit";
        EXPECT_NEAR(k.F[d], Fexp[d], (kDouble ? 1e-9 : 1e-4) * scale);
        EXPECT_EQ(k.T[d], 0.0) << "normal lubrication exerts no torque";
      }
      // Implicit mode stores the same coefficient in both entries of the pair.
      ASSERT_EQ(k.link_c.size(), 2u);
      EXPECT_EQ(k.link_c[0], k.link_c[1]);
      EXPECT_NEAR(k.link_c[0], double(c), (kDouble ? 1e-9 : 1e-4) * double(c));
    }
  }
}

TEST(LubricationKernel, PairForceVanishesAtAndBeyondEpsOut) {
  for (double lambda : {1.0, 0.6, 2.5}) {
    const double Ri = kR, Rj = lambda * kR, rmin = std::min(Ri, Rj);
    // At h_out (up to the rounding of the positions) and beyond: nothing.
    const double c_clamp = double(expected_pair_c(0, Ri, Rj));
    for (double f : {1.0, 1.0 + 1e-9, 1.01, 1.5, 2.0}) {
      auto ps = pair_at_gap(f * kEpsOut * rmin, Ri, Rj, 7);
      const KernelForces k = pair_kernel(*ps.sys);
      const double tol = f == 1.0 ? 1e-12 * c_clamp * 1e-3 : 0.0;  // |v| <~ 1e-3 m/s
      for (int d = 0; d < 6; ++d) EXPECT_NEAR(k.F[d], 0.0, tol) << "lambda " << lambda << ", h/h_out = " << f;
      for (double c : k.link_c) EXPECT_NEAR(c, 0.0, f == 1.0 ? 1e-12 * c_clamp : 0.0);
    }
    // Continuous at eps_out: just inside, the force is tiny and proportional to the distance.
    double F1 = 0, F2 = 0;
    for (int rep = 0; rep < 2; ++rep) {
      auto ps = pair_at_gap((1 - (rep ? 2e-3 : 1e-3)) * kEpsOut * rmin, Ri, Rj, 7);
      const KernelForces k = pair_kernel(*ps.sys);
      (rep ? F2 : F1) = std::hypot(k.F[0], k.F[1], k.F[2]);
    }
    EXPECT_GT(F1, 0.0);
    EXPECT_NEAR(F2 / F1, 2.0, 0.01);
  }
}

TEST(LubricationKernel, UnequalRadiiReduceToTheEqualSphereFormulaAtLambdaOne) {
  for (double eps : {0.002, 0.01, 0.03, 0.2, 0.45}) {
    const double h = eps * kR;
    auto eq = pair_at_gap(h, kR, kR, 3);
    const KernelForces keq = pair_kernel(*eq.sys);
    const LD c_formula = expected_equal_c(h, kR);
    EXPECT_NEAR(keq.link_c[0], double(c_formula), (kDouble ? 1e-10 : 1e-5) * double(c_formula)) << "eps " << eps;
    // lambda -> 1 from both sides: the unequal-sphere coefficient is continuous.
    for (double dl : {1e-6, -1e-6}) {
      auto un = pair_at_gap(h, kR, kR * (1 + dl), 3);
      const KernelForces kun = pair_kernel(*un.sys);
      EXPECT_NEAR(kun.link_c[0] / keq.link_c[0], 1.0, kDouble ? 1e-5 : 1e-3) << "eps " << eps << ", dl " << dl;
    }
  }
}

TEST(LubricationKernel, WallForceIsCoxBrennerAndVanishesBeyondEpsOut) {
  for (double eps : {0.003, 0.01, 0.05, 0.2, 0.49, 0.5, 0.7}) {
    // One particle near each wall, moving toward it.
    const double H = eps * kR, vy = 2e-3;
    auto sys = make_system(quiet_scene(), {kL / 2, kR + H, kL / 2, kL / 3, kL - kR - H, kL / 2},
                           {0.1, -vy, 0.2, -0.3, vy, 0.1}, {}, {}, kL);
    WallLubrication wl;
    wl.ensure(2);
    Kokkos::deep_copy(sys->P.force, 0);
    compute_wall_forces(sys->P, sys->C, sys->ip, 0, false, wl);
    const auto F = sys->force();
    Kokkos::deep_copy(sys->P.force, 0);
    compute_wall_forces(sys->P, sys->C, sys->ip, 0, true, wl);
    auto lo = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), wl.lower);
    auto up = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), wl.upper);
    const LD c = Resistance{Law::WallCoxBrenner}(H);
    // Relative to the formula, plus the rounding of H = y - R near eps_out.
    const double c_tol = (kDouble ? 1e-10 : 1e-5) * double(c) + 1e-12 * double(Resistance{Law::WallCoxBrenner}(0));
    SCOPED_TRACE("eps = " + std::to_string(eps));
    EXPECT_NEAR(F[1], double(c * vy), c_tol * vy);
    EXPECT_NEAR(F[4], -double(c * vy), c_tol * vy);
    for (int i : {0, 2, 3, 5}) EXPECT_EQ(F[i], 0.0) << "normal lubrication only (tangential is off)";
    EXPECT_NEAR(lo(0), double(c), c_tol);
    EXPECT_NEAR(up(1), double(c), c_tol);
    EXPECT_EQ(lo(1), 0.0);
    EXPECT_EQ(up(0), 0.0);
    if (eps > kEpsOut) {
      EXPECT_EQ(F[1], 0.0) << "beyond eps_out: exactly nothing";
    }
  }
}

// ================================================== the implicit resistance

namespace {

// A compact 13-particle FCC aggregate (centre + 12 neighbours) with every
// contact gap below the clamp, and one particle near each wall.
std::unique_ptr<TestSystem> clamped_cluster(double gap_eps) {
  std::vector<double> x;
  const double d = (2 + gap_eps) * kR, a = d / std::sqrt(2.0);
  const Vec3 c(kL / 2, kL / 2, kL / 2);
  x.insert(x.end(), {c.x, c.y, c.z});
  for (int s1 : {-1, 1})
    for (int s2 : {-1, 1}) {
      const Vec3 p[3] = {Vec3(s1 * a, s2 * a, 0), Vec3(s1 * a, 0, s2 * a), Vec3(0, s1 * a, s2 * a)};
      for (const Vec3& q : p) x.insert(x.end(), {c.x + q.x, c.y + q.y, c.z + q.z});
    }
  x.insert(x.end(), {kL / 5, kR * (1 + gap_eps), kL / 5, kL / 5, kL - kR * (1 + gap_eps), 4 * kL / 5});
  const int n = static_cast<int>(x.size() / 3);
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<double> v(3 * n);
  for (double& e : v) e = 1e-2 * U(g);
  return make_system(quiet_scene(), x, v, {}, {}, kL, implicit_at_paper_step(true));
}

struct ImplicitFixture {
  std::unique_ptr<TestSystem> sys;
  LubricationLinks links;
  WallLubrication wl;
};

ImplicitFixture implicit_fixture(double gap_eps) {
  ImplicitFixture f;
  f.sys = clamped_cluster(gap_eps);
  TestSystem& s = *f.sys;
  f.links.ensure(s.stepper->neighbors().total_pairs());
  f.wl.ensure(s.P.n);
  Kokkos::deep_copy(s.P.force, 0);
  compute_pair_forces(s.P, s.stepper->neighbors(), s.C, s.ip, 0, true, f.links);
  compute_wall_forces(s.P, s.C, s.ip, 0, true, f.wl);
  return f;
}

std::vector<double> random_vectors(int n, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<double> r(3 * n);
  for (double& e : r) e = U(g);
  return r;
}

double dot_host(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

}  // namespace

TEST(ImplicitResistance, OperatorIsSymmetricPositiveDefinite) {
  ImplicitFixture f = implicit_fixture(0.005);
  TestSystem& s = *f.sys;
  const int n = s.P.n;
  ImplicitHydrodynamics ih(n);
  VecView a("a", n), b("b", n), Aa("Aa", n), Ab("Ab", n);
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const auto ha = random_vectors(n, seed), hb = random_vectors(n, 100 + seed);
    Kokkos::deep_copy(a, constant_force(n, ha));
    Kokkos::deep_copy(b, constant_force(n, hb));
    ih.apply(s.P, s.stepper->neighbors(), f.links, f.wl, kEta, 1e-10, a, Aa);
    ih.apply(s.P, s.stepper->neighbors(), f.links, f.wl, kEta, 1e-10, b, Ab);
    const double bAa = dot_host(hb, TestSystem::copy(Aa)), aAb = dot_host(ha, TestSystem::copy(Ab));
    EXPECT_NEAR(bAa, aAb, 1e-12 * std::fabs(aAb));
    // x.Ax > x.(m/dt) x: the links only add dissipation.
    const double m_dt = double(mass_of(kR)) / 1e-10;
    EXPECT_GT(dot_host(ha, TestSystem::copy(Aa)), m_dt * dot_host(ha, ha));
  }
  // Moving one shell particle (1) away from the centre (0) along their normal
  // stretches its clamped bond to the centre (n.e = 1) and the four clamped
  // bonds to its shell neighbours, each at 120 degrees to e ((n.e)^2 = 1/4):
  // e.A e = m/dt + 2 c(eps_in) without drag.
  std::vector<double> hx = s.x(), e(3 * n, 0.0);
  Vec3 nrm(hx[3] - hx[0], hx[4] - hx[1], hx[5] - hx[2]);
  nrm = (1 / norm(nrm)) * nrm;
  for (int d = 0; d < 3; ++d) e[3 + d] = nrm[d];
  Kokkos::deep_copy(a, constant_force(n, e));
  ih.apply(s.P, s.stepper->neighbors(), f.links, f.wl, 0, 1e-10, a, Aa);
  const double eAe = dot_host(e, TestSystem::copy(Aa));
  const double c_clamp = double(Resistance{Law::PairFull}(kEpsIn * kR));
  EXPECT_NEAR(eAe, double(mass_of(kR)) / 1e-10 + 2 * c_clamp, 1e-9 * eAe);
}

TEST(ImplicitResistance, ConjugateGradientsSolveTheCoupledSystem) {
  ImplicitFixture f = implicit_fixture(0.005);
  TestSystem& s = *f.sys;
  const int n = s.P.n;
  const double dt = 1e-10;
  // b = m v/dt + F + c_d u_f with a random F and no flow.
  const auto hF = random_vectors(n, 5);
  std::vector<double> F(3 * n);
  for (int k = 0; k < 3 * n; ++k) F[k] = 1e-9 * hF[k];
  Kokkos::deep_copy(s.P.force, constant_force(n, F));
  Kokkos::deep_copy(s.P.torque, 0);
  const auto v0 = s.v();
  std::vector<double> b(3 * n);
  for (int k = 0; k < 3 * n; ++k) b[k] = double(mass_of(kR)) / dt * v0[k] + F[k];
  FlowAtParticles still;
  ImplicitHydrodynamics ih(n);
  const ImplicitSolveResult r =
      ih.solve(s.P, s.stepper->neighbors(), f.links, f.wl, kEta, still, dt, kDouble ? 1e-12 : 1e-6, 200);
  std::printf("  CG: %d iterations to relative residual %.1e\n", r.iterations, double(r.relative_residual));
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.iterations, 0);
  EXPECT_LT(r.iterations, 60) << "block-Jacobi CG on 13 clamped links should converge fast";
  EXPECT_EQ(r.links, 2 * 36 + 2 * 0) << "12 centre bonds + 24 shell bonds, two entries each";
  VecView Av("Av", n);
  ih.apply(s.P, s.stepper->neighbors(), f.links, f.wl, kEta, dt, s.P.v, Av);
  const auto hAv = TestSystem::copy(Av);
  double res2 = 0, b2 = 0;
  for (int k = 0; k < 3 * n; ++k) res2 += (hAv[k] - b[k]) * (hAv[k] - b[k]), b2 += b[k] * b[k];
  EXPECT_LT(std::sqrt(res2 / b2), kDouble ? 1e-11 : 1e-5);
  EXPECT_NEAR(std::sqrt(res2 / b2), r.relative_residual, kDouble ? 1e-11 : 1e-5);
}

// The tolerance is against the warm start's residual (the net force at the
// old velocities), so a loose one still bounds the error of the step's
// velocity change when the particles are fast: against |b| ~ m v/dt, the
// warm start alone would meet it here and the step change no velocity.
TEST(ImplicitResistance, ALooseToleranceBoundsTheVelocityChangeOfFastParticles) {
  if (!kDouble) GTEST_SKIP() << "in float a step's velocity change at 25 m/s is below the velocity's round-off";
  ImplicitFixture f = implicit_fixture(0.005);
  TestSystem& s = *f.sys;
  const int n = s.P.n;
  const double dt = 1e-10;
  const auto hF = random_vectors(n, 7);
  std::vector<double> F(3 * n), v0(3 * n, 0.0);
  for (int k = 0; k < 3 * n; ++k) F[k] = 1e-9 * hF[k];
  // The cluster carried at 25 m/s by a uniform flow (the upper wall's speed
  // at paper scale, Rp = 400 nm and G = 1e6): m v/dt is ~1e5 |F|.
  for (int i = 0; i < n; ++i) v0[3 * i] = 25.0;
  FlowAtParticles carried;
  carried.prescribed = false;
  carried.u = constant_force(n, v0);
  carried.vorticity = VecView("test::vorticity", n);
  ImplicitHydrodynamics ih(n);
  auto velocity_change = [&](double tolerance, ImplicitSolveResult& r) {
    Kokkos::deep_copy(s.P.force, constant_force(n, F));
    Kokkos::deep_copy(s.P.torque, 0);
    Kokkos::deep_copy(s.P.v, constant_force(n, v0));
    r = ih.solve(s.P, s.stepper->neighbors(), f.links, f.wl, kEta, carried, dt, tolerance, 200);
    std::vector<double> dv = s.v();
    for (int k = 0; k < 3 * n; ++k) dv[k] -= v0[k];
    return dv;
  };
  ImplicitSolveResult tight, loose;
  const auto dv_exact = velocity_change(1e-12, tight);
  const auto dv_loose = velocity_change(1e-2, loose);
  double err2 = 0, ref2 = 0;
  for (int k = 0; k < 3 * n; ++k) {
    err2 += (dv_loose[k] - dv_exact[k]) * (dv_loose[k] - dv_exact[k]);
    ref2 += dv_exact[k] * dv_exact[k];
  }
  std::printf("  tolerance 1e-2: %d iterations, velocity change within %.2e of the converged one's (%d iterations)\n",
              loose.iterations, std::sqrt(err2 / ref2), tight.iterations);
  EXPECT_TRUE(loose.converged);
  EXPECT_GT(loose.iterations, 0);
  EXPECT_LT(std::sqrt(err2 / ref2), 0.05);
}

TEST(ImplicitResistance, WithoutPairLinksTheSolveIsDirect) {
  // Gaps of 0.6 R: no pair inside the lubrication window, but the two wall
  // particles are (0.6 R from the walls is outside too: put them closer).
  std::vector<double> x = {kL / 2, kL / 2, kL / 2, kL / 2 + 2.6 * kR, kL / 2, kL / 2, kL / 5, 1.02 * kR, kL / 5};
  auto sys = make_system(quiet_scene(), x, {1e-3, 2e-3, -1e-3, 0, 0, 0, 0, -4e-3, 0}, {}, {}, kL,
                         implicit_at_paper_step(true));
  TestSystem& s = *sys;
  const int n = s.P.n;
  LubricationLinks links;
  links.ensure(s.stepper->neighbors().total_pairs());
  WallLubrication wl;
  wl.ensure(n);
  Kokkos::deep_copy(s.P.force, 0);
  compute_pair_forces(s.P, s.stepper->neighbors(), s.C, s.ip, 0, true, links);
  compute_wall_forces(s.P, s.C, s.ip, 0, true, wl);
  const auto v0 = s.v();
  FlowAtParticles still;
  ImplicitHydrodynamics ih(n);
  const double dt = 1e-10;
  const ImplicitSolveResult r = ih.solve(s.P, s.stepper->neighbors(), links, wl, kEta, still, dt, 1e-12, 50);
  EXPECT_EQ(r.links, 0);
  EXPECT_EQ(r.iterations, 0);
  const auto v1 = s.v();
  const double m_dt = double(mass_of(kR)) / dt, cd = 6 * kPi * kEta * kR;
  const double cw = double(Resistance{Law::WallCoxBrenner}(0.02 * kR));
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) {
      const double diag = m_dt + cd + (i == 2 && d == 1 ? cw : 0.0);
      EXPECT_NEAR(v1[3 * i + d], m_dt * v0[3 * i + d] / diag, 1e-12 * std::fabs(v0[3 * i + d]) + 1e-300);
    }
}

// ================================================ dynamics at dt = 1e-10 s

namespace {

constexpr double kPush = 2e-10;  // N: ~3 F_C at gamma = 0.1 mJ/m^2; the approach takes ~1.5 us

void run_pair_approach(bool drag) {
  const double h0 = kEpsOut * kR;
  const double xc = kL / 2, half = kR + 0.5 * h0;
  auto sys = make_system(quiet_scene(), {xc - half, xc, xc, xc + half, xc, xc}, {}, {}, {}, kL,
                         implicit_at_paper_step(drag));
  sys->stepper->set_external_force(constant_force(2, {kPush, 0, 0, -kPush, 0, 0}));
  const Resistance lub{Law::PairFull};
  const LD m = mass_of(kR);
  // Relative motion of two equal spheres each pushed by F and each dragged
  // by c_d: (m/2) h'' = -F - (c + c_d/2) h'.
  const GapOde ode{m / 2, kPush, drag ? 3 * LD(kPi) * kEta * kR : 0, lub};
  const auto levels = gap_levels(kR);
  const auto ref = reference_crossings(ode, h0, levels, 2e-12, 1e-4);
  const auto sim = simulated_crossings(*sys, pair_gap, levels, 200000);
  expect_follows_reference(sim, ref, ode, lub, h0, 0.01);
  EXPECT_EQ(sys->contacts_of(0), 0) << "stopped before contact";
  // The approach is symmetric: the pair's centre of mass has not moved.
  const auto x = sys->x();
  EXPECT_NEAR(0.5 * (x[0] + x[3]), xc, 1e-6 * kR);

  // The leading term alone would predict a clearly different approach, so
  // the 1% agreement above resolves the log terms of X11A.
  const GapOde lead{ode.mstar, ode.F, ode.c_drag, Resistance{Law::PairLeading}};
  const auto ref_lead = reference_crossings(lead, h0, levels, 2e-12, 1e-4);
  EXPECT_GT(std::fabs(double(ref_lead.back().t / sim.back().t) - 1), 0.05);
}

}  // namespace

TEST(LubricationDynamics, ReferenceSolverMatchesTheLeadingTermClosedForm) {
  // Leading term only, no outer subtraction, no drag:
  //   m* h'' = -F - (6 pi eta R^2 / (4 h)) h'
  // has the exact first integral m* h' + (6 pi eta R^2/4) ln h + F t = const
  // and, once overdamped, h(t) = h0 exp(-4 F t / (6 pi eta R^2)).
  const LD k = 6 * LD(kPi) * kEta * kR * kR / 4;
  const LD F = kPush, mstar = mass_of(kR) / 2, h0 = 0.5L * kR;
  const GapOde ode{mstar, F, 0, [&](LD h) { return k / h; }};
  std::vector<LD> levels;
  for (double e : {0.3, 0.1, 0.03, 0.01, 0.003}) levels.push_back(e * kR);
  const auto ref = reference_crossings(ode, h0, levels, 2e-12, 1e-4);
  for (const Crossing& c : ref) {
    ASSERT_GT(c.t, 0);
    const LD invariant = mstar * c.hdot + k * std::log(c.level) + F * c.t - k * std::log(h0);
    EXPECT_NEAR(double(invariant / (F * c.t)), 0.0, 1e-9);
    // Quasi-steady rate with its first inertial correction,
    //   h' = -(F h/k)(1 + m* F h/k^2),
    // and the time from the first integral with that rate.
    const LD hdot_qs = -(F * c.level / k) * (1 + mstar * F * c.level / (k * k));
    const LD t_closed = (k * std::log(h0 / c.level) - mstar * hdot_qs) / F;
    EXPECT_NEAR(double(c.t / t_closed), 1.0, 1e-4);
    EXPECT_NEAR(double(c.hdot / hdot_qs), 1.0, 1e-4);
  }
}

TEST(LubricationDynamics, PairPushedTogetherFollowsTheGapOdeWithoutDrag) { run_pair_approach(false); }

TEST(LubricationDynamics, PairPushedTogetherFollowsTheGapOdeWithDrag) { run_pair_approach(true); }

TEST(LubricationDynamics, SpherePushedTowardTheWallFollowsCoxBrenner) {
  for (bool drag : {false, true}) {
    SCOPED_TRACE(drag ? "with Stokes drag" : "without drag");
    const double H0 = kEpsOut * kR, push = 3 * kPush;
    auto sys = make_system(quiet_scene(), {kL / 2, kR + H0, kL / 2}, {}, {}, {}, kL, implicit_at_paper_step(drag));
    sys->stepper->set_external_force(constant_force(1, {0, -push, 0}));
    const Resistance lub{Law::WallCoxBrenner};
    const GapOde ode{mass_of(kR), push, drag ? 6 * LD(kPi) * kEta * kR : 0, lub};
    const auto levels = gap_levels(kR);
    const auto ref = reference_crossings(ode, H0, levels, 2e-12, 1e-4);
    const auto sim = simulated_crossings(*sys, wall_gap, levels, 200000);
    expect_follows_reference(sim, ref, ode, lub, H0, 0.01);
    const auto x = sys->x();
    EXPECT_EQ(x[0], kL / 2) << "no tangential motion without flow";
    EXPECT_EQ(x[2], kL / 2);
  }
}
