#include "drivers/run_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/derived.hpp"
#include "core/types.hpp"

namespace coagflow {

TimeUnit time_unit(const Scene& scene) {
  const double G = scene.flow.shear_rate, phi = scene.scene.volume_fraction;
  if (G * phi > 0) return {"1/(G phi)", G * phi, true};
  if (scene.brownian.enabled && phi > 0) {
    const double kT = kBoltzmann * scene.brownian.temperature;
    return {"smoluchowski_half_life",
            1.0 / scales::smoluchowski_half_life(scene.flow.viscosity, kT, scene.particles.radius, phi), true};
  }
  return {"1000 dt", 1.0 / (1000 * scene.time.dt), false};
}

RunSchedule RunSchedule::for_scene(const Scene& scene, bool two_way) {
  RunSchedule s;
  const double G = scene.flow.shear_rate;
  const TimeUnit unit = time_unit(scene);
  s.dt = scene.time.dt;
  double end_t = std::numeric_limits<double>::infinity();
  if (scene.time.end_time > 0) end_t = scene.time.end_time;
  if (scene.time.end_tGphi > 0 && unit.physical)
    end_t = std::min(end_t, scene.time.end_tGphi / unit.rate);
  s.end_step = std::isfinite(end_t) ? static_cast<long long>(std::llround(end_t / s.dt)) : -1;
  if (scene.time.max_steps > 0)
    s.end_step = s.end_step < 0 ? scene.time.max_steps : std::min(s.end_step, scene.time.max_steps);
  s.output_dt = scene.output.interval_tGphi / unit.rate;
  s.snapshot_dt = scene.output.snapshot_interval_tGphi / unit.rate;
  s.substeps = two_way ? std::max(1, static_cast<int>(std::llround(1.0 / (scene.time.fluid_steps_per_shear_time * G) / s.dt)))
                       : 1;
  s.fluid_dt = s.substeps * s.dt;
  s.sort_every = scene.time.sort_every;
  return s;
}

long long RunSchedule::quiet_batch(long long step, double next_output_t, double next_snapshot_t, long long cap) const {
  // Nothing for the loop to do before `later`: no row, snapshot, end or sort.
  auto quiet = [&](long long later) {
    const double t = static_cast<double>(later) * dt;
    return t < next_output_t - 0.5 * dt && t < next_snapshot_t - 0.5 * dt && !finished(later) && !sort_due(later);
  };
  long long k = 1;
  while (k < cap && quiet(step + k)) ++k;
  return k;
}

}  // namespace coagflow
