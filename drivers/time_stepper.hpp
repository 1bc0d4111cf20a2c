#pragma once
// One particle time step: neighbour list upkeep, forces, and the velocity
// and position update, with either
//  - "implicit": drag, fluid torque and normal lubrication implicit (PCG on
//    the resistance system), everything else explicit; semi-implicit Euler
//    (v^{n+1} from forces at x^n, then x^{n+1} = x^n + dt v^{n+1});
//  - "implicit-stiff": the same, with the stiff conservative forces (contact
//    and wall normal stiffness, hydration, double layer) also linearised
//    into the implicit solve and the contacts' damping and sliding,
//    twisting and rolling springs taken at the new velocities, which
//    couples translation and rotation (a 2n-row system), so that no contact
//    spring limits the step (docs/integrators.md); or
//  - "explicit": velocity Verlet with every force explicit.
// Also the stability guard, which every step checks for NaN/Inf, overlaps
// beyond a bound, particles through a wall and runaway speeds.
// docs/integrators.md explains both integrators and their stable steps.
#include <array>
#include <stdexcept>
#include <string>

#include "core/contacts.hpp"
#include "core/neighbor_list.hpp"
#include "core/particles.hpp"
#include "kernels/step_kernels.hpp"
#include "kernels/drag_forces.hpp"
#include "kernels/implicit_hydrodynamics.hpp"
#include "kernels/laws/interaction_params.hpp"
#include "kernels/pair_forces.hpp"
#include "kernels/wall_forces.hpp"

namespace coagflow {

enum class Integrator { Implicit, ImplicitStiff, Explicit };

// The integrators that solve the implicit system (all but velocity Verlet).
inline bool solves_implicitly(Integrator i) { return i != Integrator::Explicit; }

struct StepperOptions {
  Integrator integrator = Integrator::Implicit;
  Real dt = 1e-10;
  Real skin = 0;              // m
  int rebuild_every = 0;      // 0 = when the list could miss a pair (NeighborList::list_valid)
  Real max_overlap = 0.05;    // guard: overlap / R
  Real speed_limit = 10;      // guard: m/s
  Real implicit_tolerance = 1e-10;  // relative CG residual
  int implicit_iterations = 50;     // CG iteration cap
  // Guard: a CG solve stopped by the cap with a relative residual above this
  // has not found the new velocities (raise implicit_iterations or reduce dt).
  Real implicit_fail_residual = 1e-6;
};

// Switches only tests and benchmarks turn, to compare a code path with the
// one it must equal to the bit or to isolate one force; a run (Simulation)
// always takes these defaults.
struct StepperSeams {
  bool drag = true;  // Stokes drag and fluid torque
  // Guard, explicit only: stop when dt times the Gershgorin bound of the
  // lubrication + drag rates (M^-1 C) passes 2, the stability limit of an
  // explicit damping update. Without it a particle pressed on a wall settles
  // into a bounded but wrong oscillation above the gap where dt*rate = 2,
  // which no NaN/speed/overlap check sees. Off only to study that failure.
  bool explicit_rate_guard = true;
  // Host: blocks of particles without pair, wall or external loads advance
  // in vector lanes in fused explicit steps (ForceAssembly::quiet_block),
  // with the same bits as one at a time.
  bool vector_lanes = true;
  // The histories of the contacts that existed at the last neighbour build
  // kept in entry order (ContactRecords), with the same bits as in the table
  // slots only.
  bool contact_records = true;
};

struct StepStats {
  Real max_overlap_ratio = 0;
  Real upper_wall_force_x = 0;  // x-force of the upper wall on the particles
  // x-force of the lower wall on the particles: its explicit part (with the
  // implicit-stiff integrator a wall contact's sliding link acts
  // in the solve and is not in it).
  Real lower_wall_force_x = 0;
  int wall_contacts = 0;
  int cg_iterations = 0;         // implicit only; 0 when no pair links (block-diagonal solve)
  Real cg_relative_residual = 0; // implicit only
  int vector_blocks = 0;         // blocks of particles advanced in vector lanes (StepperOptions::vector_lanes)
};

// Thrown by the guard: what happened, at which step, which particle, what to change.
struct InstabilityError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

Real neighbor_cutoff(const Particles& P, const InteractionParams& ip);

class TimeStepper {
 public:
  TimeStepper(Particles& P, ContactStore& C, const InteractionParams& ip, StepperOptions opt,
              StepperSeams seams = StepperSeams{});

  // Advances one step of opt.dt; `flow` is the fluid seen by the particles.
  StepStats step(const FlowAtParticles& flow);

  // Advances `steps` steps with the same `flow`, calling after_step(stats)
  // after each, exactly as `steps` calls of step() would. With the explicit
  // integrator the closing kick of each step and the opening kick and drift
  // of the next run in one kernel (two parallel regions a step instead of
  // three); between steps the state is then at mid-step, so only the state
  // after the last step is observable. The trajectory is the same to the bit.
  template <class AfterStep>
  void advance(int steps, const FlowAtParticles& flow, AfterStep&& after_step) {
    if (opt_.integrator != Integrator::Explicit || steps <= 1 || opt_.rebuild_every > 0) {
      for (int k = 0; k < steps; ++k) after_step(step(flow));
      return;
    }
    Real max_nonaffine2 = open_explicit_step(flow);
    for (int k = 0; k < steps; ++k) {
      const bool last = k == steps - 1;
      StepStats st;
      max_nonaffine2 = close_explicit_step(flow, max_nonaffine2, !last, st);
      after_step(st);
    }
  }

  // The diagonal of the last step's pair virial, sum over pairs of
  // r_ij,a F_ij,a for a = x, y, z (N m; kernels/particle_stress.hpp).
  std::array<double, 3> pair_virial_diagonal() const;

  long long steps() const { return step_; }
  void set_steps(long long s) { step_ = s; build_step_ = s; }
  const NeighborList& neighbors() const { return nl_; }
  NeighborList& neighbors() { return nl_; }
  const StepperOptions& options() const { return opt_; }
  // Call after moving, reordering or changing the masses of particles from
  // outside the stepper (it caches 1/m and 1/I). Whoever rewrote the contact
  // tables must have discarded their records first (discard_contact_records).
  void rebuild_neighbors();

  // The neighbour list's schedule, for checkpoints: the step at whose
  // positions the list was built (neighbors().build_positions() holds them)
  // and whether the last drift left it incomplete for the next step.
  long long list_build_step() const { return build_step_; }
  bool list_outdated() const { return moved_; }
  // A resumed run's list: built from the positions of step build_step, with
  // the schedule it had, so that the run rebuilds where the uninterrupted one
  // did (the particles stay where they are). Otherwise as rebuild_neighbors.
  void restore_list(const PosView& x_at_build, long long build_step, bool outdated);

  // A constant external force per particle (N, n x 3), added every step to
  // the explicit forces; a zero-size View (the default) means none. A test
  // and driver facility, e.g. "two spheres pushed together by a force F".
  // The View is kept by reference: edits to it act from the next step on.
  void set_external_force(VecView f);
  const VecView& external_force() const { return external_force_; }

  // Every force of the step into P.force / P.torque (pair pass 1, then the
  // fused ForceAssembly). Normal lubrication goes to the links (links_,
  // wall_lub_); `implicit` leaves it and the drag to the implicit solve,
  // otherwise both are added explicitly here. `kick` closes a velocity-Verlet
  // step in the same kernel (and runs the guard on the new velocities).
  // `drift_next` (with kick): also the opening kick and drift of the next
  // step (ForceAssembly::drift_next); the summary's max_nonaffine2 is then the
  // next positions'.
  StepSummary compute_forces(const FlowAtParticles& flow, Real dt_history, bool implicit, bool kick, StepStats& st,
                             bool drift_next = false);

 private:
  void throw_rate_guard(Real rate, int particle) const;
  // A new neighbour list, with the contact records moved over to it
  // (core/contacts.hpp: ContactRecords).
  void relist();
  // Throws InstabilityError for a guard code of step_kernels.hpp (or for an
  // overlap beyond opt_.max_overlap when code is kGuardOk). opened_next: the
  // step also opened the next one (its half kick and drift), so the
  // particle's velocity read now is half a step later and its position a
  // step later.
  [[noreturn]] void throw_guard(int code, int particle, Real overlap, bool opened_next = false) const;
  void ensure_buffers();
  // Velocity Verlet in two halves: the opening kick and drift of step_
  // (returns the largest squared non-affine displacement), and the rest of
  // the step: the list test, the forces at the new positions, the closing
  // kick and the guard, then ++step_. With open_next the closing kernel also
  // opens step_ + 1 and returns its displacement, else 0.
  Real open_explicit_step(const FlowAtParticles& flow);
  Real close_explicit_step(const FlowAtParticles& flow, Real max_nonaffine2, bool open_next, StepStats& st);

 public:  // CUDA extended lambdas may not live in private member functions
  void refresh_inverse_masses();

 private:

  Particles& P_;
  ContactStore& C_;
  InteractionParams ip_;
  StepperOptions opt_;
  StepperSeams seams_;
  NeighborList nl_;
  LubricationLinks links_;
  PairResults pair_results_;
  RealView inv_mass_, inv_inertia_;  // 1/m and 1/I of the current order
  struct { Real rate = 0; int particle = -1; } drag_rate_;  // largest c_d/m and its particle
  WallLubrication wall_lub_;
  ImplicitHydrodynamics implicit_;
  VecView external_force_;
  long long step_ = 0;
  bool have_forces_ = false;  // velocity Verlet keeps F(t) from the last step
  bool moved_ = false;        // the last drift left the neighbour list incomplete for the next step
  long long build_step_ = 0;  // step at whose positions the list was last built
};

}  // namespace coagflow
