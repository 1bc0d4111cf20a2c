// Particle core in the prescribed shear flow: Stokes relaxation against the
// analytic exponential, a free particle adopting the local fluid velocity
// and spin, and particles launched at the walls never crossing them.
#include <gtest/gtest.h>

#include <cmath>

#include "test_support.hpp"

using namespace coagflow;
using coagflow::testing::make_system;

namespace {
// At rest, without lubrication and the pair forces.
Scene quiet_scene() {
  Scene s = coagflow::testing::quiet_scene(false);
  s.particles.hamaker = 0;
  s.particles.surface_energy = 0;
  return s;
}
}  // namespace

TEST(ParticleMotion, StokesRelaxationFollowsTheAnalyticExponential) {
  // Uniform flow u = G y at the particle's height, seen as a constant: put the
  // particle in a shear flow and keep it moving only along x (y is fixed by
  // symmetry), so u_f is constant along its path.
  Scene s = quiet_scene();
  s.flow.shear_rate = 1e5;
  const double R = s.particles.radius, L = 40 * R, y = 0.5 * L;
  const double u = s.flow.shear_rate * y;
  StepperOptions opt;
  opt.dt = 1.5e-14;  // implicit Euler: error <= dt/(2 e tau) = 8e-7 of the initial slip
  auto sys = make_system(s, {0.5 * L, y, 0.5 * L}, {0, 0, 0}, {0, 0, -0.5 * s.flow.shear_rate}, {}, L, opt);
  const double m = 4.0 / 3.0 * M_PI * R * R * R * s.particles.density;
  const double tau = m / (6 * M_PI * s.flow.viscosity * R);
  long long done = 0;
  for (double frac : {0.25, 0.5, 1.0}) {
    const long long target = std::llround(frac * tau / opt.dt);
    sys->run(target - done);
    done = target;
    const double t = done * opt.dt;
    const double vx = sys->v()[0];
    const double expected = u * (1 - std::exp(-t / tau));
    EXPECT_NEAR(vx / u, expected / u, 1e-6) << "at t = " << t / tau << " tau";
  }
}

TEST(ParticleMotion, FreeParticleMovesWithTheLocalFluidAndSpinsAtHalfTheVorticity) {
  Scene s = quiet_scene();
  s.flow.shear_rate = 1e5;
  const double R = s.particles.radius, L = 40 * R;
  auto sys = make_system(s, {0.3 * L, 0.3 * L, 0.6 * L}, {0, 0, 0}, {0, 0, 0}, {}, L);
  const double tau = 3.47e-9;
  sys->run(std::llround(30 * tau / s.time.dt));
  const auto x = sys->x(), v = sys->v(), w = sys->omega();
  const double G = s.flow.shear_rate;
  EXPECT_NEAR(v[0], G * x[1], 1e-6 * G * x[1]);
  EXPECT_NEAR(v[1], 0.0, 1e-9);
  EXPECT_NEAR(v[2], 0.0, 1e-9);
  EXPECT_NEAR(w[2], -0.5 * G, 1e-6 * 0.5 * G);
  EXPECT_NEAR(w[0], 0.0, 1e-6);
  EXPECT_NEAR(w[1], 0.0, 1e-6);
}

TEST(ParticleMotion, ParticlesLaunchedAtTheWallsNeverCrossThem) {
  for (bool lubrication : {false, true}) {
    Scene s = quiet_scene();
    s.lubrication.enabled = lubrication;
    const double R = s.particles.radius, L = 40 * R;
    // Fast launches: 1 m/s is about 4e5 times the speed of a particle in the paper's flow near the wall.
    auto sys = make_system(s, {0.5 * L, 1.2 * R, 0.5 * L, 0.2 * L, L - 1.2 * R, 0.7 * L},
                           {0, -1.0, 0, 0.3, 1.0, 0}, {}, {}, L);
    double lowest_gap = 1e9, highest_gap = 1e9;
    for (int k = 0; k < 4000; ++k) {
      sys->step();
      const auto x = sys->x();
      lowest_gap = std::min(lowest_gap, x[1] - R);
      highest_gap = std::min(highest_gap, L - x[4] - R);
    }
    const auto v = sys->v();
    EXPECT_GT(lowest_gap, -0.01 * R) << "lubrication " << lubrication;
    EXPECT_GT(highest_gap, -0.01 * R) << "lubrication " << lubrication;
    EXPECT_GE(v[1], -1e-6) << "the lower particle must have stopped or turned back";
    EXPECT_LE(v[4], 1e-6) << "the upper particle must have stopped or turned back";
  }
}
