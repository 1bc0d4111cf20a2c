#pragma once
// The whole run's x-momentum balance of a two-way run (docs/outputs.md,
// `momentum_residual`): the fluid's and the particles' momentum change
// against the impulse of every external x-force, the walls' on the fluid
// (their viscous fluxes) and on the particles, the pressure on the fluid
// (fluid::FluidSolver::bulk_force_x, with the body force) and on the
// particles (flow.pressure_force). Forces between particles and
// between particles and fluid cancel in pairs, so
//   residual = (P(t) - P(0) - integral of the external forces dt) / integral of F_top dt
// is what the scheme leaves: the linear solvers' tolerances and, in the
// paper's viscous form (not a flux form), its non-conservation.
#include <cmath>
#include <limits>

namespace coagflow {

struct MomentumBalance {
  double start = std::numeric_limits<double>::quiet_NaN();  // P_x at the run's first row (kg m/s)
  double impulse = 0;      // integral of the external x-forces (N s)
  double top_impulse = 0;  // integral of the upper wall's x-force (fluid and particles), the scale (N s)

  // One particle step of dt: the walls' and the pressure's x-forces on the particles.
  void add_particle_step(double dt, double upper_on_particles, double lower_on_particles, double pressure_on_particles) {
    impulse += dt * (upper_on_particles + lower_on_particles + pressure_on_particles);
    top_impulse += dt * upper_on_particles;
  }
  // One fluid step of dt: the walls' x-forces on the fluid and its bulk force.
  void add_fluid_step(double dt, double top_on_fluid, double bottom_on_fluid, double bulk_on_fluid) {
    impulse += dt * (top_on_fluid + bottom_on_fluid + bulk_on_fluid);
    top_impulse += dt * top_on_fluid;
  }
  // The residual at total momentum `momentum`; the first call fixes P(0) (0 then).
  double residual(double momentum) {
    if (!std::isfinite(start)) start = momentum;
    if (top_impulse == 0) return 0;
    return (momentum - start - impulse) / top_impulse;
  }
};

}  // namespace coagflow
