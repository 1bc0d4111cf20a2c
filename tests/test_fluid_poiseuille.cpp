// Flow between fixed plates driven by a uniform body force: the steady
// profile is the parabola u = f y (L - y) / (2 eta), reached at second order
// in dx (the no-slip wall half a cell beyond the first row of u).
#include <gtest/gtest.h>

#include <cmath>

#include "tests/test_fluid_helpers.hpp"

using namespace coagflow;
using namespace coagflow::fluid;
using namespace coagflow::fluid::testing;

namespace {
double steady_parabola_error(int n, double& u_max) {
  Scale s;
  FluidSolver f(params_for(s, n, 0.0));
  f.set_rest();
  const double body = 1e6;  // N/m^3
  f.set_body_force(Real(body), 0, 0);
  // Backward Euler with dt >> L^2/nu reaches the steady state in a few steps.
  for (int i = 0; i < 6; ++i) f.step(100 * s.diffusion_time());
  const auto u = host(f.fields().u);
  const Grid& g = f.grid();
  u_max = body * s.L * s.L / (8 * s.eta);
  double err = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const double y = (j + 0.5) * g.dx;
        err = std::max(err, std::fabs(u[g.cell(i, j, k)] - body * y * (s.L - y) / (2 * s.eta)));
      }
  return err;
}
}  // namespace

TEST(FluidPoiseuille, BodyForceGivesParabolaAtSecondOrder) {
  const int sizes[3] = {6, 12, 24};
  double err[3], u_max = 0;
  for (int m = 0; m < 3; ++m) err[m] = steady_parabola_error(sizes[m], u_max);
  for (int m = 0; m < 3; ++m) EXPECT_LT(err[m], 0.05 * u_max) << "n = " << sizes[m];
  // Least-squares slope of log(err) against log(dx).
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int m = 0; m < 3; ++m) {
    const double x = std::log(1.0 / sizes[m]), y = std::log(err[m]);
    sx += x; sy += y; sxx += x * x; sxy += x * y;
  }
  const double slope = (3 * sxy - sx * sy) / (3 * sxx - sx * sx);
  EXPECT_NEAR(slope, 2.0, 0.1);
}

TEST(FluidPoiseuille, WallForcesBalanceTheBodyForce) {
  Scale s;
  FluidSolver f(params_for(s, 10, 0.0));
  f.set_rest();
  const double body = 1e6;
  f.set_body_force(Real(body), 0, 0);
  for (int i = 0; i < 6; ++i) f.step(100 * s.diffusion_time());
  // Steady: the walls hold back exactly the total body force.
  const double total = body * s.L * s.L * s.L;
  EXPECT_NEAR(f.top_wall_force_x(), -0.5 * total, 1e-8 * total);
  EXPECT_NEAR(f.bottom_wall_force_x(), -0.5 * total, 1e-8 * total);
}
