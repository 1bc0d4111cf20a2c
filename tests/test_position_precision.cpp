// Positions far from the origin: what the mixed build (positions in double,
// every other field in float) is for. A float position at x ~ 25 um resolves
// ~2e-12 m, a tenth of a JKR overlap and more than a step's advection, so the
// laws must see differences taken in PosReal and rounded only once short.
//
// Each check compares a configuration near the far corner of a large box with
// the same configuration near the origin (or the expected motion). Its
// tolerance is that of the build's position type: `position_quantum` below is
// the spacing of PosReal at the box edge. The checks bind in the double and
// mixed builds (quantum ~5e-21 m) and are loose in the all-float build
// (quantum ~2e-12 m), where the error they guard against is real.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "kernels/laws/jkr.hpp"
#include "kernels/pair_forces.hpp"
#include "kernels/wall_forces.hpp"
#include "tests/test_support.hpp"

namespace coagflow {
namespace {

using testing::upload;
using V = std::vector<double>;

constexpr double kR = 125e-9;
constexpr double kL = 200 * kR;  // 25 um: float positions at the far side resolve ~1.8e-12 m

// The spacing of representable positions at the far side of the box.
double position_quantum() { return kL * std::numeric_limits<PosReal>::epsilon(); }

// At rest, without lubrication.
Scene quiet_scene() { return testing::quiet_scene(false); }

// x-force on particle 0 of a bonded equal pair along x, centred at (cx, cy, cz)
// with the given overlap; the contact is formed pressed, then pulled to the overlap.
double pair_force_x(double cx, double cy, double cz, double overlap) {
  const auto place = [&](double ov) {
    const double u = 2 * kR - ov;
    return V{cx - 0.5 * u, cy, cz, cx + 0.5 * u, cy, cz};
  };
  auto sys = testing::make_system(quiet_scene(), place(overlap), {}, {}, {}, kL);
  const law::JkrScales js = law::jkr_scales(sys->scene.particles.surface_energy, 0.5 * kR, sys->ip.pair.Estar);
  for (double ov : {double(js.deltaC), overlap}) {
    upload(sys->P.x, place(ov));
    sys->stepper->rebuild_neighbors();
    Kokkos::deep_copy(sys->P.force, 0.0);
    Kokkos::deep_copy(sys->P.torque, 0.0);
    compute_pair_forces(sys->P, sys->stepper->neighbors(), sys->C, sys->ip, 0, false, LubricationLinks{});
  }
  return sys->force()[0];
}

TEST(PositionPrecision, PairForceIsTheSameAtTheFarCornerOfALargeBox) {
  const Scene s = quiet_scene();
  const law::JkrScales js = law::jkr_scales(s.particles.surface_energy, 0.5 * kR,
                                            testing::make_system(s, {kL / 2, kL / 2, kL / 2})->ip.pair.Estar);
  // An overlap that is no round number, so no rounding lands exactly.
  const double overlap = 0.3712 * js.deltaC;
  const double near = pair_force_x(3.1 * kR, 0.5 * kL, 3.3 * kR, overlap);
  const double far = pair_force_x(kL - 3.1 * kR, 0.5 * kL, kL - 3.3 * kR, overlap);
  ASSERT_NE(near, 0.0);
  // A position error q moves the overlap by up to 2q; the JKR force changes by
  // at most ~|dF/ddelta| 2q, bounded here by 4 F_C / deltaC per unit overlap.
  const double tolerance = 8 * js.FC * position_quantum() / js.deltaC + 1e-6 * std::fabs(near);
  EXPECT_NEAR(far, near, tolerance) << "position type " << kPrecisionName << ", quantum " << position_quantum();
}

// y-force of the wall on one particle at height y (the lower wall repulsive:
// both walls then act by the same hydration law).
double wall_force_y(double y) {
  Scene s = quiet_scene();
  s.walls.lower = "repulsive";
  auto sys = testing::make_system(s, {0.5 * kL, y, 0.5 * kL}, {}, {}, {}, kL);
  Kokkos::deep_copy(sys->P.force, 0.0);
  Kokkos::deep_copy(sys->P.torque, 0.0);
  compute_wall_forces(sys->P, sys->C, sys->ip, 0, false, WallLubrication{});
  return sys->force()[1];
}

TEST(PositionPrecision, UpperWallGapIsResolvedAtTheTopOfALargeBox) {
  const double gap = 0.4137e-9;  // a little over one hydration decay length (0.3 nm)
  const double lower = wall_force_y(kR + gap), upper = wall_force_y(kL - kR - gap);
  ASSERT_GT(lower, 0.0);  // pushed up, away from the lower wall
  // Mirror images: the same force, downwards. A gap error q changes the
  // hydration force by a factor ~ q / lambda (lambda = 0.3 nm).
  const double tolerance = std::fabs(lower) * (2 * position_quantum() / 0.3e-9 + 1e-6);
  EXPECT_NEAR(-upper, lower, tolerance) << "position type " << kPrecisionName;
}

TEST(PositionPrecision, SlowParticleAdvancesAtTheFarSideOfALargeBox) {
  // A particle moving with the local shear flow (no net force) at a speed
  // whose displacement per step, 1.25e-13 m, is below a float position's
  // resolution there: float positions would not move at all.
  Scene s;
  s.flow.shear_rate = 100;
  s.lubrication.enabled = false;
  const double y = 0.5 * kL, u = s.flow.shear_rate * y, dt = 1e-10;
  StepperOptions opt;
  opt.dt = dt;
  auto sys = testing::make_system(s, {kL - 4.7 * kR, y, kL - 4.3 * kR}, {u, 0, 0}, {0, 0, -0.5 * s.flow.shear_rate},
                                  {}, kL, opt);
  const double x0 = sys->x()[0];
  const int steps = 2000;
  sys->run(steps);
  const double moved = sys->x()[0] - x0, expected = u * dt * steps;
  // Velocity rounding (float) and the position quantum once per step.
  const double tolerance = 1e-5 * expected + steps * position_quantum();
  EXPECT_NEAR(moved, expected, tolerance) << "position type " << kPrecisionName;
  EXPECT_NEAR(sys->x()[1], y, 1e-3 * expected + steps * position_quantum());
}

}  // namespace
}  // namespace coagflow
