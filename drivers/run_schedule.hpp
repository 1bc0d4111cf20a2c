#pragma once
// When a run does what: its last step, the cadences of output rows and
// snapshots, the particle steps per fluid step, the spatial sorts, and how
// many particle steps a one-way run may take as one batch. Pure arithmetic
// on the scene; Simulation::run() follows it.
#include "core/scene/scene.hpp"

namespace coagflow {

// The unit of the outputs' dimensionless time (the `tGphi` columns and
// every *_tGphi key, scene and summary): 1/(G phi) under shear (the paper's
// t G phi); without shear, with Brownian motion, the Smoluchowski half-life
// 3 eta / (4 kT n0) of rapid perikinetic coagulation; without either,
// 1000 particle steps. `rate` is 1 over the unit (1/s), so that the
// sheared value is t * G * phi to the bit.
struct TimeUnit {
  const char* name;  // "1/(G phi)", "smoluchowski_half_life" or "1000 dt"
  double rate;       // 1/s
  bool physical;     // false for 1000 dt: then time.end_tGphi ends no run
  double seconds() const { return 1.0 / rate; }
};
TimeUnit time_unit(const Scene& scene);

struct RunSchedule {
  double dt = 0;              // particle step, s
  long long end_step = -1;    // step the run ends at; -1 = no end set (runs until stopped)
  double output_dt = 0;       // time between output rows, s
  double snapshot_dt = 0;     // time between snapshots, s
  int substeps = 1;           // particle steps per fluid step (1 without a fluid)
  double fluid_dt = 0;        // substeps * dt
  int sort_every = 0;         // spatial sort every this many steps; 0 = never

  // The earliest of time.end_time, time.end_tGphi and time.max_steps ends
  // the run (end_tGphi only where the time unit is physical, not 1000 dt).
  // Cadences count in the time unit. `two_way`: the fluid steps time.fluid_steps_per_shear_time
  // times per 1/G.
  static RunSchedule for_scene(const Scene& scene, bool two_way);

  bool finished(long long step) const { return end_step >= 0 && step >= end_step; }
  bool sort_due(long long step) const { return sort_every > 0 && step % sort_every == 0; }
  // Whether the time of `step` has reached an event due at time `due`
  // (half a step early, so rounding never skips one).
  bool reached(long long step, double due) const { return static_cast<double>(step) * dt >= due - 0.5 * dt; }
  // Particle steps from `step` on that a run without a fluid may take as
  // one batch: up to the next output row, snapshot, sort or the end, at
  // most `cap`, at least 1.
  long long quiet_batch(long long step, double next_output_t, double next_snapshot_t, long long cap) const;
};

}  // namespace coagflow
