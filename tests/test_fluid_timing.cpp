// Wall-clock cost of one fluid step (Couette with a few moving particles'
// volume fraction). Disabled by default; run with
//   test_fluid_timing --gtest_also_run_disabled_tests
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "tests/test_fluid_helpers.hpp"

using namespace coagflow;
using namespace coagflow::fluid;
using namespace coagflow::fluid::testing;

namespace {
void time_steps(int n) {
  Scale s;
  const double U = s.G * s.L;
  FluidSolver f(params_for(s, n, U));
  f.set_linear_profile();
  const double dt = 1.0 / (100 * s.G);
  std::vector<Vec3> pos;
  std::vector<double> rad;
  for (int i = 0; i < 50; ++i) {
    pos.push_back(Vec3(Real(s.L * ((i * 0.37) - int(i * 0.37))), Real(s.L * (0.1 + 0.8 * ((i * 0.61) - int(i * 0.61)))),
                       Real(s.L * ((i * 0.73) - int(i * 0.73)))));
    rad.push_back(s.L / n / 2.5);
  }
  Particles P = make_particles(pos, rad);
  f.deposit_volume_fraction(P);
  f.step(dt);  // warm-up
  const int steps = 5;
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < steps; ++i) {
    f.deposit_volume_fraction(P);
    f.step(dt);
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / steps;
  const auto& st = f.last_step_stats();
  std::printf("n=%d: %.2f ms per fluid step; CG iterations u %d v %d w %d p %d\n", n, ms, st.viscous[0].iterations,
              st.viscous[1].iterations, st.viscous[2].iterations, st.pressure.iterations);
  EXPECT_GT(ms, 0.0);
}
}  // namespace

TEST(FluidTiming, DISABLED_StepCost) {
  time_steps(24);
  if (std::getenv("FLUID_TIMING_48")) time_steps(48);
}
