#include "kernels/step_resolution.hpp"

#include <cstdio>

namespace coagflow {

double shear_step(const Scene& s) { return 2 * s.flow.shear_rate * s.particles.radius * s.time.dt; }

double resolving_step(const Scene& s, const InteractionParams& ip) {
  const double h0 = ip.pair.adhesive ? double(ip.pair.h0) : 0.0;
  const double per_dt = 2 * s.flow.shear_rate * s.particles.radius;  // shear_step / dt
  return h0 > 0 && per_dt > 0 ? h0 / (2 * per_dt) : 0.0;
}

std::string shear_step_warning(const Scene& s, const InteractionParams& ip) {
  const double dt_max = resolving_step(s, ip);
  if (!(dt_max > 0) || !(s.time.dt > dt_max)) return "";
  const double h0 = ip.pair.h0, step = shear_step(s);
  char buf[600];
  std::snprintf(buf, sizeof buf,
                "warning: in a step of time.dt = %.3g s the shear (G = %.3g 1/s, Rp = %.3g m) moves a touching "
                "neighbour 2 G Rp dt = %.3g nm, more than half the attraction's range h0 = %.3g nm: "
                "collisions are captured coarsely (t_c moved by 7-22 %% at 1-1.6 nm where h0 = 1.6 nm, perf/RESULTS.md "
                "§4.12; at other h0 the bound h0/2 is an estimate); "
                "take time.dt <= %.3g s, or check the quantity of interest against a halved time.dt",
                s.time.dt, s.flow.shear_rate, s.particles.radius, step * 1e9, h0 * 1e9, dt_max);
  return buf;
}

}  // namespace coagflow
