// Plane Couette flow: start-up from rest against the series solution, the
// steady linear profile, and the wall forces (the viscometer of docs/physics.md §7).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "tests/test_fluid_helpers.hpp"

using namespace coagflow;
using namespace coagflow::fluid;
using namespace coagflow::fluid::testing;

namespace {



}  // namespace

TEST(FluidCouette, StartupFromRestMatchesSeriesSolution) {
  Scale s;
  const double U = s.G * s.L;
  FluidSolver f(params_for(s, 16, U));
  expect_couette_startup_from_rest(f, s, U);
}

TEST(FluidCouette, LinearProfileIsSteadyToSolverTolerance) {
  Scale s;
  const double U = s.G * s.L;
  FluidSolver f(params_for(s, 16, U));
  f.set_linear_profile();
  const double dt = 1.0 / (100 * s.G);
  for (int i = 0; i < 20; ++i) f.step(dt);
  const double err = max_error_vs(f, [&](double y) { return U * y / s.L; });
  EXPECT_LT(err, 1e-9 * U);
  std::vector<double> vel, p, phi;
  f.cell_centre_fields(vel, p, phi);
  for (size_t c = 0; c < p.size(); ++c) {
    EXPECT_NEAR(vel[3 * c + 1], 0.0, 1e-9 * U);
    EXPECT_NEAR(vel[3 * c + 2], 0.0, 1e-9 * U);
  }
}

TEST(FluidCouette, WallForcesGiveFluidViscosityAndBalance) {
  Scale s;
  const double U = s.G * s.L;
  FluidSolver f(params_for(s, 12, U));
  f.set_linear_profile();
  const double dt = 1.0 / (100 * s.G);
  for (int i = 0; i < 10; ++i) f.step(dt);
  const double eta_r = f.top_wall_force_x() / (s.L * s.L * s.G) / s.eta;
  EXPECT_NEAR(eta_r, 1.0, 1e-3);
  EXPECT_GT(f.top_wall_force_x(), 0.0);
  EXPECT_LT(f.bottom_wall_force_x(), 0.0);
  EXPECT_NEAR(f.top_wall_force_x() + f.bottom_wall_force_x(), 0.0, 1e-8 * f.top_wall_force_x());
}
