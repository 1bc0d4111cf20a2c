#include "drivers/two_way_coupling.hpp"

#include "core/spatial_sort.hpp"
#include "drivers/fluid_setup.hpp"
#include "fluid/navier_stokes.hpp"

namespace coagflow {

namespace {
// out += add, row by row, and the sum of y_i add_x,i (free functions: CUDA
// lambdas may not live in private members).
double accumulate_rows(const VecView& out, const VecView& add, const PosView& x, int n) {
  double moment = 0;
  Kokkos::parallel_reduce(
      "coagflow::drag_accumulate", Kokkos::RangePolicy<ExecSpace>(0, n),
      KOKKOS_LAMBDA(int i, double& acc) {
        for (int c = 0; c < 3; ++c) out(i, c) += add(i, c);
        acc += double(x(i, 1)) * double(add(i, 0));
      },
      moment);
  return moment;
}
// sum_i f_x,i and sum_i y_i f_x,i.
void x_sum_and_moment(const VecView& f, const PosView& x, int n, double& sum, double& moment) {
  Kokkos::parallel_reduce(
      "coagflow::pressure_force_sums", Kokkos::RangePolicy<ExecSpace>(0, n),
      KOKKOS_LAMBDA(int i, double& s, double& m) {
        s += double(f(i, 0));
        m += double(x(i, 1)) * double(f(i, 0));
      },
      sum, moment);
}
}  // namespace

TwoWayCoupling::TwoWayCoupling(const Scene& scene, double box, const Particles& P, FlowAtParticles& flow)
    : fluid_(std::make_unique<fluid::FluidSolver>(fluid_params_for_scene(scene, box))) {
  fluid_->set_linear_profile();
  fluid_->deposit_volume_fraction(P);
  flow.prescribed = false;
  flow.u = VecView("coagflow::u_fluid_at_particles", P.n);
  flow.vorticity = VecView("coagflow::vorticity_at_particles", P.n);
  drag_sum_ = VecView("coagflow::drag_sum", P.n);
  drag_now_ = VecView("coagflow::drag_now", P.n);
  if (scene.flow.pressure_force) pressure_force_ = VecView("coagflow::pressure_force", P.n);
  interpolate(P, flow);
}

TwoWayCoupling::~TwoWayCoupling() = default;

void TwoWayCoupling::interpolate(const Particles& P, FlowAtParticles& flow) const {
  fluid_->interpolate(P, flow.u, flow.vorticity);
}

FluidForceSums TwoWayCoupling::add_step_drag(const Particles& P, Real viscosity, const FlowAtParticles& flow) {
  drag_on_particles(P, viscosity, flow, drag_now_);
  FluidForceSums s;
  s.moment_x = accumulate_rows(drag_sum_, drag_now_, P.x, P.n);
  if (pressure_force_.extent(0) > 0) {
    double moment = 0;
    x_sum_and_moment(pressure_force_, P.x, P.n, s.pressure_x, moment);
    s.moment_x += moment;
  }
  return s;
}

void TwoWayCoupling::step_fluid(const Particles& P, int substeps, double fluid_dt) {
  fluid_->clear_particle_force();
  fluid_->add_particle_reaction(P, drag_sum_, Real(1.0 / substeps));
  Kokkos::deep_copy(drag_sum_, 0);
  fluid_->deposit_volume_fraction(P);
  fluid_->step(fluid_dt);
  // The new pressure on the particles where their volume was deposited, for
  // the next fluid step's particle steps.
  refresh_pressure_force(P);
}

void TwoWayCoupling::refresh_pressure_force(const Particles& P) {
  if (pressure_force_.extent(0) > 0) fluid_->pressure_force(P, pressure_force_);
}

void TwoWayCoupling::permute(const IntView& perm) {
  permute_rows(drag_sum_, perm);
  permute_rows(drag_now_, perm);
  // pressure_force_ is the stepper's external force, which the stepper's
  // owner permutes.
}

}  // namespace coagflow
