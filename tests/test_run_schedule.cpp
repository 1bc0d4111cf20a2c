// The run's schedule (drivers/run_schedule.hpp): when it ends, how often it
// writes, how many particle steps a fluid step holds, and how far a run
// without a fluid may step as one batch; each against the arithmetic of the
// scene keys it follows (docs/scenes.md).
#include <gtest/gtest.h>

#include <cmath>

#include "drivers/run_schedule.hpp"

using namespace coagflow;

namespace {

Scene sheared(double G, double phi, double dt) {
  Scene s;
  s.flow.shear_rate = G;
  s.scene.volume_fraction = phi;
  s.time.dt = dt;
  s.time.end_time = 0;
  s.time.max_steps = 0;
  return s;
}

}  // namespace

TEST(RunSchedule, TheEarliestOfTheThreeEndsEndsTheRun) {
  Scene s = sheared(1e6, 0.1, 1e-10);
  s.time.end_tGphi = 1.0;  // t = 1 / (G phi) = 1e-5 s = 1e5 steps
  EXPECT_EQ(RunSchedule::for_scene(s, false).end_step, 100000);
  s.time.end_time = 4e-6;  // earlier: 4e4 steps
  EXPECT_EQ(RunSchedule::for_scene(s, false).end_step, 40000);
  s.time.max_steps = 123;  // earlier still
  EXPECT_EQ(RunSchedule::for_scene(s, false).end_step, 123);
  s.time.max_steps = 1000000;  // later: the time ends it
  EXPECT_EQ(RunSchedule::for_scene(s, false).end_step, 40000);
}

TEST(RunSchedule, WithoutShearOnlyTimeAndStepsEndARun) {
  Scene s = sheared(0, 0.1, 1e-10);
  s.time.end_tGphi = 1.0;  // no meaning without shear
  EXPECT_EQ(RunSchedule::for_scene(s, false).end_step, -1);
  EXPECT_FALSE(RunSchedule::for_scene(s, false).finished(1000000000));
  s.time.max_steps = 50;
  EXPECT_EQ(RunSchedule::for_scene(s, false).end_step, 50);
  EXPECT_TRUE(RunSchedule::for_scene(s, false).finished(50));
  EXPECT_FALSE(RunSchedule::for_scene(s, false).finished(49));
  // Cadences count in units of 1000 steps.
  s.output.interval_tGphi = 0.5;
  EXPECT_DOUBLE_EQ(RunSchedule::for_scene(s, false).output_dt, 500 * 1e-10);
}

TEST(RunSchedule, BrownianRunsAtRestCountInSmoluchowskiHalfLives) {
  // Rp = 125 nm, phi = 0.01, water at 293.15 K: n0 = phi / (4/3 pi Rp^3),
  // t_1/2 = 3 eta / (4 kT n0) (the number of rapid perikinetic coagulation halves).
  Scene s = sheared(0, 0.01, 1e-8);
  s.brownian.enabled = true;
  const double kT = 1.380649e-23 * 293.15, n0 = 0.01 / (4.0 / 3.0 * 3.14159265358979 * std::pow(125e-9, 3));
  const double half_life = 3 * 1e-3 / (4 * kT * n0);
  const TimeUnit unit = time_unit(s);
  EXPECT_STREQ(unit.name, "smoluchowski_half_life");
  EXPECT_NEAR(unit.seconds(), half_life, 1e-12 * half_life);
  EXPECT_NEAR(half_life, 0.1516, 1e-4);  // by hand: n0 = 1.222e18 m^-3, 4 kT n0 = 1.979e-2 Pa
  s.time.end_tGphi = 2.0;  // two half-lives
  s.output.interval_tGphi = 0.1;
  const RunSchedule r = RunSchedule::for_scene(s, false);
  EXPECT_EQ(r.end_step, std::llround(2 * half_life / 1e-8));
  EXPECT_NEAR(r.output_dt, 0.1 * half_life, 1e-12 * half_life);
  s.time.end_time = 1e-4;  // earlier
  EXPECT_EQ(RunSchedule::for_scene(s, false).end_step, 10000);
  // Under shear the unit is 1/(G phi) whatever the Brownian motion.
  s.flow.shear_rate = 1e4;
  EXPECT_STREQ(time_unit(s).name, "1/(G phi)");
  EXPECT_DOUBLE_EQ(time_unit(s).seconds(), 1 / (1e4 * 0.01));
  // At rest without it: 1000 steps, and end_tGphi does not end the run.
  s.flow.shear_rate = 0;
  s.brownian.enabled = false;
  s.time.end_time = 0;
  EXPECT_STREQ(time_unit(s).name, "1000 dt");
  EXPECT_EQ(RunSchedule::for_scene(s, false).end_step, -1);
}

TEST(RunSchedule, CadencesAreInTGphiAndFluidStepsInShearTimes) {
  Scene s = sheared(2e5, 0.05, 2e-10);
  s.output.interval_tGphi = 0.01;
  s.output.snapshot_interval_tGphi = 0.2;
  s.time.fluid_steps_per_shear_time = 50;  // fluid step 1 / (50 G) = 1e-7 s = 500 particle steps
  const RunSchedule two_way = RunSchedule::for_scene(s, true);
  EXPECT_DOUBLE_EQ(two_way.output_dt, 0.01 / (2e5 * 0.05));
  EXPECT_DOUBLE_EQ(two_way.snapshot_dt, 0.2 / (2e5 * 0.05));
  EXPECT_EQ(two_way.substeps, 500);
  EXPECT_DOUBLE_EQ(two_way.fluid_dt, 500 * 2e-10);
  EXPECT_EQ(RunSchedule::for_scene(s, false).substeps, 1);
  // A fluid step shorter than a particle step still holds one.
  s.time.fluid_steps_per_shear_time = 1000000;
  EXPECT_EQ(RunSchedule::for_scene(s, true).substeps, 1);
}

TEST(RunSchedule, ABatchStopsBeforeTheNextEvent) {
  Scene s = sheared(1e6, 0.1, 1e-10);
  s.time.end_tGphi = 0;
  s.time.max_steps = 1000;
  s.time.sort_every = 0;
  RunSchedule r = RunSchedule::for_scene(s, false);
  const double far = 1.0;  // s: no row or snapshot due
  EXPECT_EQ(r.quiet_batch(0, far, far, 256), 256) << "the cap";
  EXPECT_EQ(r.quiet_batch(990, far, far, 256), 10) << "the end";
  // A row due at step 40 (t = 40 dt): the batch from step 10 ends there.
  EXPECT_EQ(r.quiet_batch(10, 40 * 1e-10, far, 256), 30);
  EXPECT_EQ(r.quiet_batch(10, far, 25 * 1e-10, 256), 15) << "a snapshot";
  // Half a step early counts as due, so rounding never skips an event.
  EXPECT_TRUE(r.reached(40, 40.4 * 1e-10));
  EXPECT_FALSE(r.reached(40, 40.6 * 1e-10));
  s.time.sort_every = 100;
  r = RunSchedule::for_scene(s, false);
  EXPECT_EQ(r.quiet_batch(30, far, far, 256), 70) << "a sort";
  EXPECT_TRUE(r.sort_due(200));
  EXPECT_FALSE(r.sort_due(201));
  EXPECT_EQ(r.quiet_batch(99, far, far, 256), 1) << "at least one step";
}
