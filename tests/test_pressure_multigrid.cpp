// The multigrid preconditioner of the pressure solve: a symmetric positive
// definite operator (what conjugate gradients needs), the same solutions as
// Jacobi, and iteration counts that stay flat as the grid grows (Jacobi's
// grow like the cells per side).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fluid/linear_solvers.hpp"
#include "fluid/operators.hpp"
#include "fluid/pressure_multigrid.hpp"
#include "tests/test_fluid_helpers.hpp"

using namespace coagflow;
using namespace coagflow::fluid;
using namespace coagflow::fluid::testing;

namespace {

// The pressure operator of a grid with a random void fraction 0.7 .. 1.
struct PressureProblem {
  Grid g;
  RealView phi;
  PressureOperator op;
  explicit PressureProblem(int n, unsigned seed = 3) : g(make_grid(1.0, n)), phi("phi", g.cells()) {
    auto h = Kokkos::create_mirror_view(phi);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> uni(0.0, 0.3);
    for (int c = 0; c < g.cells(); ++c) h(c) = Real(uni(rng));
    Kokkos::deep_copy(phi, h);
    op = PressureOperator{g, VoidFraction{g, phi}, RealView("inv", g.cells()), StencilView("coef", g.cells())};
    op.prepare();
  }
};

RealView random_field(int size, unsigned seed, bool mean_free) {
  RealView v("v", size);
  auto h = Kokkos::create_mirror_view(v);
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < size; ++i) h(i) = Real(normal(rng));
  Kokkos::deep_copy(v, h);
  if (mean_free) subtract_constant(v, mean(v));
  return v;
}

// b = A x_exact for a smooth mean-free x_exact; solves from x = 0.
SolveStats solve_manufactured(const PressureProblem& pb, const PressureMultigrid* mg, double& max_error) {
  const int nc = pb.g.cells();
  RealView exact("exact", nc), b("b", nc), x("x", nc);
  auto he = Kokkos::create_mirror_view(exact);
  for (int c = 0; c < nc; ++c) {
    int i, j, k;
    pb.g.decode_cell(c, i, j, k);
    const double s = 2 * kPi / pb.g.n;
    he(c) = Real(std::sin(s * i) * std::cos(0.5 * s * j) + 0.3 * std::cos(2 * s * k + 0.4 * j));
  }
  Kokkos::deep_copy(exact, he);
  subtract_constant(exact, mean(exact));
  pb.op.apply(exact, b);
  CGWorkspace ws(nc);
  const SolveStats st = mg ? solve_pcg(pb.op, *mg, x, b, ws, SolverSettings{}, true)
                           : solve_pcg(pb.op, x, b, ws, SolverSettings{}, true);
  const auto hx = host(x), hex = host(exact);
  max_error = 0;
  double scale = 0;
  for (int c = 0; c < nc; ++c) {
    max_error = std::max(max_error, std::fabs(hx[size_t(c)] - hex[size_t(c)]));
    scale = std::max(scale, std::fabs(hex[size_t(c)]));
  }
  max_error /= scale;
  return st;
}

}  // namespace

TEST(PressureMultigrid, LevelsCoarsenToAtMostFourCellsPerSide) {
  PressureMultigrid a(16), b(33), c(9);
  EXPECT_EQ(a.levels(), 2);   // 8, 4
  EXPECT_EQ(a.coarsest_cells(), 64);
  EXPECT_EQ(b.levels(), 4);   // 17, 9, 5, 3
  EXPECT_EQ(b.coarsest_cells(), 27);
  EXPECT_EQ(c.levels(), 2);   // 5, 3
  EXPECT_THROW(PressureMultigrid(4), std::invalid_argument);
}

TEST(PressureMultigrid, CycleIsSymmetricPositiveDefinite) {
  for (int n : {9, 20}) {  // odd n: aggregates of one cell at the end of each axis
    PressureProblem pb(n);
    PressureMultigrid mg(n);
    mg.prepare(pb.op.coef, pb.op.inverse_diagonal);
    const int nc = pb.g.cells();
    RealView a = random_field(nc, 11, true), b = random_field(nc, 12, true), Ma("Ma", nc), Mb("Mb", nc);
    mg.apply(a, Ma);
    mg.apply(b, Mb);
    const double aMb = dot(a, Mb), bMa = dot(b, Ma);
    EXPECT_NEAR(aMb, bMa, 1e-10 * std::sqrt(dot(a, Ma) * dot(b, Mb))) << "n " << n;
    EXPECT_GT(dot(a, Ma), 0.0);
    EXPECT_GT(dot(b, Mb), 0.0);
    // Not a multiple of Jacobi: the coarse correction acts on the smooth part.
    RealView smooth("smooth", nc), Ms("Ms", nc);
    Kokkos::deep_copy(smooth, Real(0));
    auto hs = Kokkos::create_mirror_view(smooth);
    for (int c = 0; c < nc; ++c) {
      int i, j, k;
      pb.g.decode_cell(c, i, j, k);
      hs(c) = Real(std::cos(2 * kPi * i / n));
    }
    Kokkos::deep_copy(smooth, hs);
    mg.apply(smooth, Ms);
    // For the smoothest periodic mode D^-1 A has eigenvalue ~ (2 pi / n)^2 / 3:
    // M^-1 should invert A there far better than the 4 Jacobi sweeps would.
    RealView AMs("AMs", nc);
    pb.op.apply(Ms, AMs);
    const double gain = dot(smooth, AMs) / dot(smooth, smooth);
    EXPECT_GT(gain, 0.3) << "n " << n;
    EXPECT_LT(gain, 2.0) << "n " << n;
  }
}

TEST(PressureMultigrid, SolvesLikeJacobiInFarFewerIterations) {
  int iterations_mg[2] = {0, 0}, iterations_jacobi[2] = {0, 0};
  const int sizes[2] = {16, 32};
  for (int s = 0; s < 2; ++s) {
    PressureProblem pb(sizes[s]);
    PressureMultigrid mg(sizes[s]);
    mg.prepare(pb.op.coef, pb.op.inverse_diagonal);
    double err_mg = 0, err_jacobi = 0;
    const SolveStats a = solve_manufactured(pb, &mg, err_mg);
    const SolveStats b = solve_manufactured(pb, nullptr, err_jacobi);
    EXPECT_TRUE(a.converged);
    EXPECT_TRUE(b.converged);
    EXPECT_LT(err_mg, 1e-7) << "n " << sizes[s];
    EXPECT_LT(err_jacobi, 1e-7) << "n " << sizes[s];
    iterations_mg[s] = a.iterations;
    iterations_jacobi[s] = b.iterations;
  }
  // Jacobi's count roughly doubles with n; the V-cycle's stays put.
  EXPECT_GT(iterations_jacobi[1], 1.6 * iterations_jacobi[0]);
  EXPECT_LT(iterations_mg[1], 1.3 * iterations_mg[0] + 2);
  EXPECT_LT(4 * iterations_mg[1], iterations_jacobi[1]);
  RecordProperty("iterations_mg_32", iterations_mg[1]);
  RecordProperty("iterations_jacobi_32", iterations_jacobi[1]);
}

TEST(PressureMultigrid, FluidSolverUsesItFromSixteenCellsUp) {
  Scale s;
  const double U = s.G * s.L;
  // The same Couette start-up step on a 16^3 grid, with and without multigrid.
  FluidParams with = params_for(s, 16, U), without = with;
  without.multigrid_min_cells = 1000;
  FluidSolver a(with), b(without);
  a.set_rest();
  b.set_rest();
  Particles P = make_particles({Vec3(Real(0.3 * s.L), Real(0.4 * s.L), Real(0.5 * s.L))}, {a.dx() / 2.5});
  a.deposit_volume_fraction(P);
  b.deposit_volume_fraction(P);
  const double dt = 1.0 / (100 * s.G);
  for (int i = 0; i < 3; ++i) {
    a.step(dt);
    b.step(dt);
  }
  EXPECT_LT(a.last_step_stats().pressure.iterations, b.last_step_stats().pressure.iterations);
  const auto ua = host(a.fields().u), ub = host(b.fields().u);
  double err = 0;
  for (size_t i = 0; i < ua.size(); ++i) err = std::max(err, std::fabs(ua[i] - ub[i]));
  EXPECT_LT(err, 1e-6 * U);
  EXPECT_LT(a.max_divergence(), 1e-6 * s.G);
}
