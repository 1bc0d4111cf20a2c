// A particle on the lower wall through the real time stepper (docs/physics.md §6):
// on the adhesive wall it settles at the JKR zero-load overlap, sticks
// against a tangential pull below the sliding limit mu |F_ne + 2 F_C| and
// slides above it; on the repulsive wall (hydration only, no tangential
// contact forces) it never sticks.
//
// The pull is a constant external force on the particle (TimeStepper::
// set_external_force), ramped up over the first steps; drag is on in a
// quiescent fluid (shear_rate = 0), so a sliding particle reaches the speed
// (F - F_crit)/(6 pi eta R); lubrication is on (normal only, the default).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kernels/contact_seeding.hpp"
#include "kernels/laws/hydration.hpp"
#include "kernels/laws/jkr.hpp"
#include "kernels/laws/vdw.hpp"
#include "tests/test_support.hpp"

namespace coagflow {
namespace {

using testing::TestSystem;
using testing::upload;
using V = std::vector<double>;

constexpr double kR = 125e-9;
constexpr double kL = 20 * kR;

int wall_contact(const TestSystem& s) {
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.C.wall_contact);
  return h(0);
}

Scene wall_scene(const char* lower) {
  Scene s;
  s.flow.shear_rate = 0;
  s.walls.lower = lower;
  return s;
}

// The stick/slide tests use a strong wall, gamma_w = 1 mJ m^-2 (the paper
// varies gamma_w over more than a decade): its rolling spring relaxes ten
// times faster than at 0.1 mJ m^-2, which keeps the runs short.
Scene strong_wall_scene() {
  Scene s = wall_scene("adhesive");
  s.walls.surface_energy = 1e-3;
  return s;
}

// One particle touching the lower wall, in the middle of the box.
std::unique_ptr<TestSystem> particle_on_wall(const Scene& scene, double gap, double dt) {
  StepperOptions opt;
  opt.dt = dt;
  return testing::make_system(scene, {0.5 * kL, kR + gap, 0.5 * kL}, {}, {}, {}, kL, opt);
}

law::JkrScales wall_scales(const TestSystem& s) {
  return law::jkr_scales(s.scene.walls.surface_energy, kR, s.ip.wall.Estar);
}

// Runs `steps` steps under the external force (fx, fy, 0), ramped linearly
// from zero over the first `ramp` steps.
void pull(TestSystem& s, VecView ext, double fx, double fy, int steps, int ramp) {
  for (int k = 0; k < steps; ++k) {
    const double r = k < ramp ? double(k + 1) / ramp : 1.0;
    if (k <= ramp) upload(ext, {r * fx, r * fy, 0});
    s.step();
  }
}

// The step of these tests: the wall contact's stiffest explicit term (the
// tangential spring on the reduced mass of a rolling sphere) allows ~1e-9 s
// at gamma_w = 0.1 mJ m^-2 and ~4e-10 s at 1 mJ m^-2; a long step lets the
// slow rolling spring and the hydration layer relax within the run.
constexpr double kDt = 4e-10, kDtStrong = 2e-10;

TEST(WallContact, AdhesiveWallSettlesAtZeroLoadOverlap) {
  auto sys = particle_on_wall(wall_scene("adhesive"), 0, kDt);
  const law::JkrScales js = wall_scales(*sys);
  sys->run(3000);
  ASSERT_EQ(wall_contact(*sys), 1);
  const double overlap = kR - sys->x()[1];
  const double delta_eq = 2.0 / 3.0 * law::kCbrt6 * js.deltaC;
  EXPECT_NEAR(overlap, delta_eq, 0.005 * delta_eq);
}

struct PullResult {
  double dx;     // centre displacement along the pull
  double speed;  // final speed along the pull
  int contact;
};

// Normal load fn_press (N, pressing onto the wall) and tangential pull ft.
PullResult pull_on_adhesive_wall(double fn_press, double ft, int steps) {
  auto sys = particle_on_wall(strong_wall_scene(), 0, kDtStrong);
  sys->run(1000);  // settle normally
  VecView ext("pull", 1);
  sys->stepper->set_external_force(ext);
  pull(*sys, ext, 0, -fn_press, 1000, 300);  // apply the normal load first
  const double x0 = sys->x()[0];
  pull(*sys, ext, ft, -fn_press, steps, 300);
  return {sys->x()[0] - x0, sys->v()[0], wall_contact(*sys)};
}

// Sliding limit of the contact under the normal load fn_press: at rest the
// elastic force balances it, F_ne = fn_press, so F_crit = mu |fn_press + 2 F_C|.
struct WallLimits {
  double Fcrit, kT, kR;
};
WallLimits limits(double fn_press) {
  auto sys = particle_on_wall(strong_wall_scene(), 0, kDtStrong);
  const law::JkrScales js = wall_scales(*sys);
  const double mu = sys->scene.particles.friction;
  // The overlap at which the JKR force equals the load (bisection, F increasing in overlap).
  double lo = -js.deltaC * 0.48, hi = 20 * js.deltaC;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (law::jkr_force(mid, js) < fn_press ? lo : hi) = mid;
  }
  const double a = law::jkr_contact_radius(lo, js);
  const double x = a / js.a0;
  return {mu * std::fabs(fn_press + 2 * js.FC), 8 * sys->ip.wall.Gstar * a, 4 * js.FC * std::pow(x, 1.5) * kR};
}

TEST(WallContact, AdhesiveWallSticksBelowSlidingLimitAndSlidesAbove) {
  const double FC = law::jkr_scales(1e-3, kR, law::effective_young(1.6e9, 0.2, 1.6e9, 0.2)).FC;
  const double drag = 6 * kPi * 1e-3 * kR;
  for (double fn_press : {0.0, FC}) {
    const WallLimits lim = limits(fn_press);
    // The rolling spring relaxes on (8 pi eta R^3 + eta_R)/k_R ~ 0.2 us: run ~6 of those.
    const int steps = 8000;

    // Below the limit: the contact point holds; the sphere turns on its
    // rolling spring and comes to rest at the static displacement
    // F (R^2/k_R + 1/k_T) (rolling by theta = R F/k_R, sliding spring F/k_T).
    const double f_stick = 0.8 * lim.Fcrit;
    const PullResult stuck = pull_on_adhesive_wall(fn_press, f_stick, steps);
    EXPECT_EQ(stuck.contact, 1);
    const double dx_static = f_stick * (kR * kR / lim.kR + 1 / lim.kT);
    EXPECT_NEAR(stuck.dx, dx_static, 0.02 * dx_static) << "load " << fn_press / FC << " F_C";
    EXPECT_LT(std::fabs(stuck.speed), 5e-3 * f_stick / drag) << "at rest";

    // Above it: slides at the drag-limited speed (F - F_crit)/(6 pi eta R).
    const double f_slide = 1.25 * lim.Fcrit;
    const PullResult slid = pull_on_adhesive_wall(fn_press, f_slide, steps);
    EXPECT_EQ(slid.contact, 1) << "slides while staying attached";
    const double v_slide = (f_slide - lim.Fcrit) / drag;
    EXPECT_NEAR(slid.speed, v_slide, 0.02 * v_slide) << "load " << fn_press / FC << " F_C";
    EXPECT_GT(slid.dx, dx_static + 0.5 * v_slide * steps * kDtStrong) << "and keeps going";
  }
}

// An adhesive wall without surface energy (gamma_w = 0) is a Hertz contact
// with van der Waals kept on at h_min (DMT-like, as for pairs): the particle
// is drawn in and rests where the Hertz force balances the capped attraction.
TEST(WallContact, AdhesiveWallWithoutSurfaceEnergyIsHertz) {
  Scene scene = wall_scene("adhesive");
  scene.walls.surface_energy = 0;
  auto sys = particle_on_wall(scene, 0.2e-9, 1e-10);
  sys->run(3000);
  const double y = sys->x()[1];
  ASSERT_TRUE(std::isfinite(y));
  EXPECT_EQ(wall_contact(*sys), 1);
  const double attraction = -law::vdw_pw_force(scene.particles.min_gap_no_adhesion, kR, scene.walls.hamaker);
  const double delta = std::pow(3 * attraction / (4 * sys->ip.wall.Estar * std::sqrt(kR)), 2.0 / 3.0);
  EXPECT_NEAR(kR - y, delta, 0.005 * delta);
}

// A prepared configuration (seed_wall_contacts, as for a positions file)
// starts attached to the adhesive wall where a particle lies within the
// wall's JKR break distance deltaC of it, and not farther; a repulsive wall
// holds no contacts.
TEST(WallContact, PreparedParticlesTouchingTheAdhesiveWallStartAttached) {
  Scene scene = wall_scene("adhesive");
  const double L = kL;
  auto probe = particle_on_wall(scene, 0, kDt);
  const double dC = wall_scales(*probe).deltaC;
  const std::vector<double> gaps = {-1e-12, 0.0, 0.5 * dC, 0.99 * dC, 1.01 * dC, 3 * dC};
  std::vector<double> x;
  for (size_t k = 0; k < gaps.size(); ++k) x.insert(x.end(), {(k + 0.5) * L / gaps.size(), kR + gaps[k], 0.5 * L});
  auto sys = testing::make_system(scene, x, {}, {}, {}, L);
  EXPECT_EQ(seed_wall_contacts(sys->P, sys->C, sys->ip), 4);
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sys->C.wall_contact);
  for (size_t k = 0; k < gaps.size(); ++k) EXPECT_EQ(h(k), gaps[k] < dC ? 1 : 0) << "gap " << gaps[k] / dC << " deltaC";
  EXPECT_EQ(seed_wall_contacts(sys->P, sys->C, sys->ip), 0) << "the bonds are made once";
  auto repulsive = testing::make_system(wall_scene("repulsive"), x, {}, {}, {}, L);
  EXPECT_EQ(seed_wall_contacts(repulsive->P, repulsive->C, repulsive->ip), 0);
}

// Repulsive wall: pressed on with F_n, the particle rests where the
// hydration force balances it and slides under any tangential pull with
// the free-drag speed F_t/(6 pi eta R): no tangential contact force acts.
TEST(WallContact, RepulsiveWallNeverSticks) {
  const Scene scene = wall_scene("repulsive");
  const double FC = law::jkr_scales(1e-4, kR, law::effective_young(1.6e9, 0.2, 1.6e9, 0.2)).FC;
  const double drag = 6 * kPi * scene.flow.viscosity * kR;
  const double fn = FC, ft = 0.1 * FC;  // a tenth of the adhesive wall's zero-load sliding limit
  auto sys = particle_on_wall(scene, 1.6e-9, kDt);
  VecView ext("pull", 1);
  sys->stepper->set_external_force(ext);
  // Relaxes on c_lub/k_hydration ~ 1 us (normal lubrication against the hydration stiffness).
  pull(*sys, ext, 0, -fn, 8000, 1000);
  // Hydration equilibrium: pi R F0 delta0 exp(-H/delta0) = F_n.
  const law::HydrationParams hp{Real(scene.walls.hydration_F0), Real(scene.walls.hydration_delta0)};
  const double H_eq = -hp.delta0 * std::log(fn / (kPi * kR * hp.F0 * hp.delta0));
  EXPECT_NEAR(sys->x()[1] - kR, H_eq, 0.01 * H_eq);
  EXPECT_EQ(wall_contact(*sys), 0);

  pull(*sys, ext, ft, -fn, 3000, 1000);
  EXPECT_NEAR(sys->v()[0], ft / drag, 0.01 * ft / drag) << "slides freely";
  EXPECT_NEAR(sys->omega()[2], 0.0, 1e-6 * ft / drag / kR) << "and does not roll";
}

}  // namespace
}  // namespace coagflow
