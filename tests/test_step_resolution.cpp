// kernels/step_resolution.hpp: the warning where a step's shear
// displacement of a touching neighbour, 2 G Rp dt, exceeds half the
// attraction's range h0 (perf/RESULTS.md §4.12).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "core/scene/scene_io.hpp"
#include "drivers/scene_file.hpp"
#include "kernels/interaction_setup.hpp"
#include "kernels/step_resolution.hpp"

using namespace coagflow;

namespace {

std::string warning_at(const std::vector<std::string>& overrides) {
  const Scene s = load_scene("", overrides);
  return shear_step_warning(s, make_interaction_params(s, box_length(s), s.particles.radius));
}

double join_gap(const std::vector<std::string>& overrides) {
  const Scene s = load_scene("", overrides);
  return make_interaction_params(s, box_length(s), s.particles.radius).pair.h0;
}

}  // namespace

TEST(StepResolution, ShearStepIsTwiceTheShearRateTimesTheRadiusAndTheStep) {
  const Scene s = load_scene("", {"flow.shear_rate=1e6", "particles.radius=125e-9", "time.dt=2e-9"});
  EXPECT_NEAR(shear_step(s), 0.5e-9, 1e-12 * 0.5e-9);
}

TEST(StepResolution, TheResolvingStepPutsTheShearStepAtHalfTheJoinGap) {
  for (const char* radius : {"particles.radius=125e-9", "particles.radius=400e-9"})
    for (const char* gamma : {"particles.surface_energy=1e-4", "particles.surface_energy=3e-4"}) {
      const Scene s = load_scene("", {"flow.shear_rate=1e5", radius, gamma});
      const InteractionParams ip = make_interaction_params(s, box_length(s), s.particles.radius);
      Scene at = s;
      at.time.dt = resolving_step(s, ip);
      EXPECT_NEAR(shear_step(at), ip.pair.h0 / 2, 1e-12 * ip.pair.h0) << radius << " " << gamma;
    }
  // Nothing to resolve without adhesion or without shear.
  const std::vector<std::vector<std::string>> nothing_to_resolve = {
      {"particles.surface_energy=0"}, {"flow.shear_rate=0", "time.end_tGphi=0", "time.end_time=1e-6"}};
  for (const std::vector<std::string>& o : nothing_to_resolve) {
    const Scene s = load_scene("", o);
    EXPECT_EQ(resolving_step(s, make_interaction_params(s, box_length(s), s.particles.radius)), 0.0);
  }
}

TEST(StepResolution, WarnedBeyondHalfTheJoinGapAndNotBelow) {
  // The `fast` preset's step at the paper's values: 0.5 nm against
  // h0 / 2 = 0.79 nm at G = 1e6 and Rp = 125 nm, no warning; at 400 nm
  // (1.6 nm) a warning that names the key and the step that would do.
  EXPECT_EQ(warning_at({"flow.shear_rate=1e6", "time.dt=2e-9"}), "");
  const std::string w = warning_at({"flow.shear_rate=1e6", "particles.radius=400e-9", "time.dt=2e-9"});
  EXPECT_NE(w.find("time.dt"), std::string::npos) << w;
  EXPECT_NE(w.find("h0"), std::string::npos) << w;
  // The threshold itself: dt = h0 / (4 G Rp), just below and just above.
  const std::vector<std::string> big = {"flow.shear_rate=1e6", "particles.radius=400e-9"};
  const double dt_max = join_gap(big) / (4 * 1e6 * 400e-9);
  auto with_dt = [&](double dt) {
    std::vector<std::string> o = big;
    char value[64];
    std::snprintf(value, sizeof value, "time.dt=%.17g", dt);
    o.push_back(value);
    return warning_at(o);
  };
  EXPECT_EQ(with_dt(0.99 * dt_max), "");
  EXPECT_NE(with_dt(1.01 * dt_max), "");
  // No shear, or no adhesion (nothing to capture): no warning at any step.
  EXPECT_EQ(warning_at({"flow.shear_rate=0", "time.end_tGphi=0", "time.end_time=1e-6", "time.dt=1e-7"}), "");
  EXPECT_EQ(warning_at({"flow.shear_rate=1e6", "particles.surface_energy=0", "time.dt=1e-7"}), "");
}
