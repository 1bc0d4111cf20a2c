// Two-way coupling: the projection enforces div(phi_v u) = -d phi_v/dt with
// moving particles, a suspension at rest stays at rest, a held particle slows
// the fluid and the fluid's momentum changes exactly by the wall forces and
// the reaction impulse; the CG recovers a manufactured solution; the state
// round-trips.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fluid/operators.hpp"
#include "tests/test_fluid_helpers.hpp"

using namespace coagflow;
using namespace coagflow::fluid;
using namespace coagflow::fluid::testing;

TEST(FluidTwoWay, ProjectionSatisfiesVolumeAveragedContinuity) {
  Scale s;
  const double U = s.G * s.L;
  FluidSolver f(params_for(s, 12, U));
  f.set_linear_profile();
  const double dt = 1.0 / (100 * s.G);
  const double R = f.dx() / 2.5;
  std::vector<Vec3> pos = {Vec3(Real(0.2 * s.L), Real(0.3 * s.L), Real(0.5 * s.L)),
                           Vec3(Real(0.6 * s.L), Real(0.8 * s.L), Real(0.1 * s.L)),
                           Vec3(Real(0.9 * s.L), Real(0.5 * s.L), Real(0.95 * s.L)),
                           Vec3(Real(0.4 * s.L), Real(0.06 * s.L), Real(0.7 * s.L))};
  for (int step = 0; step < 15; ++step) {
    // Particles carried by the undisturbed shear (and a little across it).
    std::vector<Vec3> now;
    for (const Vec3& p : pos) {
      Real x = Real(p.x + s.G * p.y * dt * step);
      x = Real(x - s.L * std::floor(x / s.L));
      now.push_back(Vec3(x, Real(p.y + 0.002 * s.L * step), p.z));
    }
    Particles P = make_particles(now, std::vector<double>(now.size(), 1.5 * R));
    f.deposit_volume_fraction(P);
    f.step(dt);
    if (step > 0) {
      EXPECT_GT(f.max_divergence_before_projection(), 0.0);
    }
    EXPECT_LT(f.max_divergence(), 1e-7 * f.max_divergence_before_projection() + 1e-12 * s.G) << "step " << step;
    EXPECT_TRUE(f.last_step_stats().pressure.converged);
  }
}

TEST(FluidTwoWay, SuspensionAtRestStaysAtRest) {
  Scale s;
  FluidSolver f(params_for(s, 12, 0.0));
  f.set_rest();
  // A lattice incommensurate with the grid: phi' is non-uniform.
  std::vector<Vec3> pos;
  const int m = 5;
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b)
      for (int c = 0; c < m; ++c)
        pos.push_back(Vec3(Real((a + 0.5) * s.L / m), Real((b + 0.5) * s.L / m), Real((c + 0.5) * s.L / m)));
  Particles P = make_particles(pos, std::vector<double>(pos.size(), 0.1 * s.L / m));
  const double dt = 1.0 / (100 * s.G);
  for (int step = 0; step < 10; ++step) {
    f.deposit_volume_fraction(P);
    f.clear_particle_force();
    f.step(dt);
  }
  std::vector<double> vel, p, phi;
  f.cell_centre_fields(vel, p, phi);
  double vmax = 0, phimin = 1, phimax = 0;
  for (double v : vel) vmax = std::max(vmax, std::fabs(v));
  for (double x : phi) { phimin = std::min(phimin, x); phimax = std::max(phimax, x); }
  EXPECT_GT(phimax - phimin, 1e-3);  // the test has teeth: phi' does vary
  EXPECT_LT(vmax, 1e-12 * s.G * s.L);
}

TEST(FluidTwoWay, HeldParticleSlowsFluidAndConservesMomentum) {
  Scale s;
  const double U = s.G * s.L;
  FluidSolver f(params_for(s, 12, U));
  f.set_linear_profile();
  const double dt = 1.0 / (100 * s.G);
  const double R = 1.2 * f.dx();
  const Vec3 xp(Real(0.43 * s.L), Real(0.61 * s.L), Real(0.52 * s.L));
  Particles P = make_particles({xp}, {R});
  VecView u("u", 1), om("om", 1), drag("drag", 1);
  // phi' = 0 here: with non-uniform phi_v the term -phi_v grad p exchanges
  // momentum with the particles (the interphase pressure force), which the
  // point-particle drag does not carry.
  for (int step = 0; step < 20; ++step) {
    f.interpolate(P, u, om);
    auto hu = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), u);
    auto hd = Kokkos::create_mirror_view(drag);
    const double c = 6 * kPi * s.eta * R;
    for (int d = 0; d < 3; ++d) hd(0, d) = Real(c * hu(0, d));  // particle at rest
    Kokkos::deep_copy(drag, hd);
    f.clear_particle_force();
    f.add_particle_reaction(P, drag, 1);
    const Vec3 m0 = f.fluid_momentum();
    f.step(dt);
    const Vec3 m1 = f.fluid_momentum();
    const double impulse_x = -hd(0, 0) * dt;
    const double expected = (f.top_wall_force_x() + f.bottom_wall_force_x()) * dt + impulse_x;
    EXPECT_NEAR(m1.x - m0.x, expected, 1e-6 * std::fabs(impulse_x)) << "step " << step;
    const double expected_z = (f.top_wall_force_z() + f.bottom_wall_force_z()) * dt - hd(0, 2) * dt;
    EXPECT_NEAR(m1.z - m0.z, expected_z, 1e-6 * std::fabs(impulse_x));
  }
  f.interpolate(P, u, om);
  auto hu = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), u);
  EXPECT_LT(hu(0, 0), 0.95 * s.G * xp.y);
  EXPECT_GT(hu(0, 0), 0.0);
}

TEST(FluidTwoWay, PcgRecoversManufacturedPressure) {
  const Grid g = make_grid(1.0, 10);
  RealView phi("phi", g.cells());
  auto hphi = Kokkos::create_mirror_view(phi);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(0.0, 0.3);
  for (int c = 0; c < g.cells(); ++c) hphi(c) = Real(uni(rng));
  Kokkos::deep_copy(phi, hphi);
  PressureOperator op{g, VoidFraction{g, phi}, RealView("inv", g.cells()), StencilView("coef", g.cells())};
  op.prepare();
  RealView exact("exact", g.cells()), b("b", g.cells()), x("x", g.cells());
  auto he = Kokkos::create_mirror_view(exact);
  for (int c = 0; c < g.cells(); ++c) he(c) = Real(std::sin(0.37 * c) + 0.1);
  Kokkos::deep_copy(exact, he);
  subtract_constant(exact, mean(exact));
  op.apply(exact, b);
  CGWorkspace ws(g.cells());
  const SolveStats st = solve_pcg(op, x, b, ws, SolverSettings{}, true);
  EXPECT_TRUE(st.converged);
  EXPECT_LE(st.residual_norm, 1e-10 * st.rhs_norm);
  auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), x);
  auto hex = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), exact);
  for (int c = 0; c < g.cells(); ++c) EXPECT_NEAR(hx(c), hex(c), 1e-6);
}

TEST(FluidTwoWay, StateRoundTripReproducesTheNextStep) {
  Scale s;
  const double U = s.G * s.L;
  const double dt = 1.0 / (100 * s.G);
  FluidSolver a(params_for(s, 8, U));
  a.set_rest();
  Particles P = make_particles({Vec3(Real(0.3 * s.L), Real(0.4 * s.L), Real(0.5 * s.L))}, {a.dx() / 2.5});
  a.deposit_volume_fraction(P);
  for (int i = 0; i < 3; ++i) a.step(dt);
  FluidSolver b(params_for(s, 8, U));
  b.set_state(a.state());
  a.step(dt);
  b.step(dt);
  const FluidState sa = a.state(), sb = b.state();
  ASSERT_EQ(sa.u.size(), sb.u.size());
  for (size_t i = 0; i < sa.u.size(); ++i) ASSERT_EQ(sa.u[i], sb.u[i]);
  for (size_t i = 0; i < sa.p.size(); ++i) ASSERT_EQ(sa.p[i], sb.p[i]);
  EXPECT_EQ(a.top_wall_force_x(), b.top_wall_force_x());
}
