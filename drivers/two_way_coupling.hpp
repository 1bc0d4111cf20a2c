#pragma once
// The fluid coupled both ways: the volume-averaged Navier-Stokes solver,
// the flow it gives the particles (and, with flow.pressure_force, the
// pressure's force on their share of the volume, -V_p <grad p> each), and
// the particles' drag it takes back, averaged over the particle steps of one
// fluid step
// (docs/physics.md §7, docs/model.md "Pressure force").
#include <memory>

#include "core/particles.hpp"
#include "core/scene/scene.hpp"
#include "kernels/drag_forces.hpp"

namespace coagflow {
namespace fluid { class FluidSolver; }

// The fluid's forces on the particles in one particle step, summed.
struct FluidForceSums {
  double moment_x = 0;    // sum_i y_i (F_drag + F_pressure)_x,i, N m (drivers/bulk_stress.hpp)
  double pressure_x = 0;  // sum_i F_pressure,x,i, N (drivers/momentum_balance.hpp)
};

class TwoWayCoupling {
 public:
  // A linear shear profile with the particles' volume fraction deposited;
  // `flow` is switched to the interpolated fluid velocity and vorticity.
  TwoWayCoupling(const Scene& scene, double box, const Particles& P, FlowAtParticles& flow);
  ~TwoWayCoupling();

  // The fluid velocity and vorticity at the particles, for the next step.
  void interpolate(const Particles& P, FlowAtParticles& flow) const;
  // After each particle step: the drag at the end-of-step velocities joins
  // the fluid step's sum. Returns the moment of that drag and of the
  // pressure force, the fluid's moment on the particles that the bulk
  // stress needs, and the pressure force's x-sum, which the momentum
  // balance counts as external (the pressure is the fluid's constraint, not
  // a force between fluid and particles).
  FluidForceSums add_step_drag(const Particles& P, Real viscosity, const FlowAtParticles& flow);
  // -V_p <grad p> at each particle, refreshed after each fluid step (the
  // stepper takes it as an external force); no rows without flow.pressure_force.
  const VecView& pressure_force() const { return pressure_force_; }
  // Recomputes it from the current pressure and positions (after a restart).
  void refresh_pressure_force(const Particles& P);
  // One fluid step of `substeps` particle steps: the averaged reaction and
  // the new volume fraction in, the fields advanced by `fluid_dt`, and the
  // new pressure's force on the particles out.
  void step_fluid(const Particles& P, int substeps, double fluid_dt);
  // The drag sums follow a spatial sort of the particles.
  void permute(const IntView& perm);

  fluid::FluidSolver& solver() { return *fluid_; }
  const fluid::FluidSolver& solver() const { return *fluid_; }

 private:
  std::unique_ptr<fluid::FluidSolver> fluid_;
  VecView drag_sum_;  // drag summed over the particle steps of a fluid step
  VecView drag_now_;  // drag of the current particle step
  VecView pressure_force_;
};

}  // namespace coagflow
