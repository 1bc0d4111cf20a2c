// Where a force law is cut off or switched, the force steps by no more than
// the scene's threshold allows (docs/model.md, "DLVO cut-off", "Hydration
// cut-off", "No adhesion"):
//  - with the default numerics no cut-off steps a force by more than 1e-6 of
//    its contact value (DLVO at h0, the hydration wall at H = 0);
//  - the hydration wall keeps its own threshold when the DLVO one is raised
//    (the `fast` numerics);
//  - a Hertz contact (gamma = 0) keeps the double layer on, as van der Waals,
//    so the pair force is continuous where the contact forms and breaks.
// The JKR hysteresis (a contact forms at overlap 0 and breaks at -deltaC) is
// physics, not a cut-off, and is tested in test_jkr.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/scene/scene_io.hpp"
#include "kernels/laws/dlvo_join.hpp"
#include "kernels/laws/hydration.hpp"
#include "kernels/interaction_setup.hpp"
#include "kernels/pair_forces.hpp"
#include "tests/test_support.hpp"

namespace coagflow {
namespace {

constexpr double kDefaultThreshold = 1e-6;
// The cut-off gaps are bisected to the last digit of a double: the force
// there is the threshold to a few ulps of the exponential's slope.
constexpr double kSlack = 1e-9;

InteractionParams params_of(const Scene& s) {
  return make_interaction_params(s, box_length(s), s.particles.radius);
}

// Scenes that exercise every cut-off: the base case, a double layer, no
// adhesion, an adhesive lower wall, a smaller particle.
std::vector<Scene> default_numerics_scenes() {
  std::vector<Scene> out;
  Scene base;
  out.push_back(base);
  Scene charged = base;
  charged.particles.surface_potential = 0.05;
  out.push_back(charged);
  Scene hertz = charged;
  hertz.particles.surface_energy = 0;
  out.push_back(hertz);
  Scene fouling = base;
  fouling.walls.lower = "adhesive";
  out.push_back(fouling);
  Scene small = charged;
  small.particles.radius = 50e-9;
  small.particles.debye_length = 3e-9;
  out.push_back(small);
  return out;
}

TEST(ForceContinuity, NoCutOffStepsAForceByMoreThanItsThresholdWithTheDefaultNumerics) {
  int scene = 0;
  for (const Scene& s : default_numerics_scenes()) {
    ++scene;
    ASSERT_NO_THROW(validate_scene(s)) << "scene " << scene;
    const InteractionParams ip = params_of(s);
    const double R = s.particles.radius;
    // Hydration (both walls repulsive, or the upper one): F(H_c) / F(0).
    const double hyd0 = law::hydration_force(0, R, ip.wall.hydration);
    const double hyd_cut = law::hydration_force(ip.wall.hydration_cutoff_gap, R, ip.wall.hydration);
    EXPECT_LE(hyd_cut / hyd0, kDefaultThreshold * (1 + kSlack)) << "scene " << scene;
    // Particle-particle DLVO: |F(h_c)| / |F(h_ref)|, h_ref = h0 (or h_min).
    const PairLawParams& pp = ip.pair;
    auto dlvo = [&](double h) { return double(law::dlvo_pair_force(h, pp.h0, R, R, pp.hamaker, pp.double_layer)); };
    EXPECT_LE(std::fabs(dlvo(pp.dlvo_cutoff_gap)) / std::fabs(dlvo(pp.h0)), kDefaultThreshold * (1 + kSlack))
        << "scene " << scene;
    // Particle-wall van der Waals of the adhesive wall.
    if (ip.wall.lower_adhesive) {
      const WallLawParams& wp = ip.wall;
      auto vdw = [&](double H) { return double(law::dlvo_wall_force(H, wp.h0, R, wp.hamaker)); };
      EXPECT_LE(std::fabs(vdw(wp.dlvo_cutoff_gap)) / std::fabs(vdw(wp.h0)), kDefaultThreshold * (1 + kSlack))
          << "scene " << scene;
    }
  }
}

TEST(ForceContinuity, TheHydrationWallKeepsItsThresholdWhenTheDlvoOneIsRaised) {
  Scene defaults;
  Scene fast = defaults;
  fast.particles.dlvo_cutoff = 1e-3;  // examples/presets/fast.toml
  const InteractionParams a = params_of(defaults), b = params_of(fast);
  EXPECT_LT(b.pair.dlvo_cutoff_gap, a.pair.dlvo_cutoff_gap) << "the DLVO knob must still cut DLVO";
  EXPECT_EQ(b.wall.hydration_cutoff_gap, a.wall.hydration_cutoff_gap);
  // The wall's own knob moves the wall's cut-off, to delta0 ln(1/threshold).
  Scene loose = defaults;
  loose.walls.hydration_cutoff = 1e-3;
  const InteractionParams c = params_of(loose);
  EXPECT_NEAR(c.wall.hydration_cutoff_gap, defaults.walls.hydration_delta0 * std::log(1e3), 1e-20);
  const double R = defaults.particles.radius;
  EXPECT_NEAR(law::hydration_force(c.wall.hydration_cutoff_gap, R, c.wall.hydration) /
                  law::hydration_force(0, R, c.wall.hydration),
              1e-3, 1e-12);
}

// The x-force on particle 0 of an equal pair along x at surface gap h
// (negative: overlap), at rest, evaluated by the pair kernel.
double pair_force_x(testing::TestSystem& sys, double L, double R, double h) {
  const double c = 0.5 * L, u = 2 * R + h;
  testing::upload(sys.P.x, {c - 0.5 * u, c, c, c + 0.5 * u, c, c});
  sys.stepper->rebuild_neighbors();
  Kokkos::deep_copy(sys.P.force, 0.0);
  Kokkos::deep_copy(sys.P.torque, 0.0);
  compute_pair_forces(sys.P, sys.stepper->neighbors(), sys.C, sys.ip, 0, false, LubricationLinks{});
  return sys.force()[0];
}

TEST(ForceContinuity, AHertzContactWithADoubleLayerFormsAndBreaksWithoutAForceStep) {
  Scene s;
  s.particles.surface_energy = 0;       // no adhesion: Hertz contact while overlapping
  s.particles.surface_potential = 0.05;  // a double layer of 50 mV
  s.flow.shear_rate = 0;
  s.lubrication.enabled = false;
  const double R = s.particles.radius, L = 20 * R;
  auto sys = testing::make_system(s, {0.3 * L, 0.5 * L, 0.5 * L, 0.7 * L, 0.5 * L, 0.5 * L}, {}, {}, {}, L);
  ASSERT_GT(sys->ip.pair.hamaker, 0);
  const double eps = 1e-15;  // m: the Hertz force at this overlap is ~1e-17 N
  const double outside = pair_force_x(*sys, L, R, eps);
  const double touching = pair_force_x(*sys, L, R, -eps);  // forms the contact
  ASSERT_EQ(sys->contacts_of(0), 1) << "the overlapping pair must be in contact";
  const double parted = pair_force_x(*sys, L, R, eps);  // breaks it
  ASSERT_EQ(sys->contacts_of(0), 0);
  // The double layer's share of the force at contact, the step it made before.
  const double edl = double(law::edl_force(0, law::reduced_radius(R, R), sys->ip.pair.double_layer));
  ASSERT_GT(edl / std::fabs(outside), 0.01);
  EXPECT_NEAR(touching, outside, 1e-6 * std::fabs(outside)) << "forming the contact steps the force";
  EXPECT_NEAR(parted, touching, 1e-6 * std::fabs(outside)) << "breaking the contact steps the force";
}

}  // namespace
}  // namespace coagflow
