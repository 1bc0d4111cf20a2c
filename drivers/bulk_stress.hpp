#pragma once
// The suspension's box-averaged shear stress sigma_xy, the bulk measure of
// the viscosity beside the upper-wall viscometer (docs/outputs.md,
// docs/model.md "Suspension stress"), averaged over the window between two
// output rows:
//   sigma_xy = sigma_fluid + sigma_stresslet + sigma_interparticle,
//   sigma_fluid          the fluid's viscous stress and convective flux
//                        (fluid::BoxShearStress: viscous + reynolds),
//   sigma_stresslet      sum_i (20/3) pi eta R_i^3 E_xy(x_i) / V,
//   sigma_interparticle  the particles' virial of every force between them
//                        and with the walls (contacts, DLVO, lubrication,
//                        hydration) and their kinetic stress.
// The last is taken from each particle's momentum balance rather than from
// the pairs: with F_pair,i = m_i a_i - F_fluid,i - F_top,i - F_bottom,i the
// virial -sum_pairs (y_i - y_j) F_ij,x, the walls' shares
// sum_i (L - y_i) F_top,i,x - y_i F_bottom,i,x and the kinetic
// -sum_i m_i v_x,i v_y,i add up to
//   V sigma_interparticle = L F_top,x + sum_i y_i F_fluid,x,i - d/dt sum_i m_i y_i v_x,i,
// exact for every force and every integrator, and free of the periodic
// images (y is not periodic). F_top is the upper wall's force on the
// particles, F_fluid the drag the particles feel and, with flow.pressure_force,
// the pressure's -V_p grad p.
//
// The normal-stress differences N1 = sigma_xx - sigma_yy and
// N2 = sigma_yy - sigma_zz are the particles': the pair virial and the
// kinetic stress (kernels/particle_stress.hpp), sampled every fluid step.
// The fluid adds none in the box average (its viscous normal stresses
// average to zero between no-slip walls and periodic faces, its pressure is
// isotropic), nor do the stresslets in a mean simple shear (E_aa = 0); the
// walls' normal forces on the particles next to them act on the boundary
// and are left out.
#include <array>
#include <cmath>
#include <limits>

namespace coagflow {

struct BulkStressWindow {
  // Every particle step.
  double top_force_sum = 0;   // sum of F_top,x (N)
  double drag_moment_sum = 0; // sum of sum_i y_i F_fluid,x,i (N m)
  long long particle_samples = 0;
  // Every fluid step.
  double fluid_stress_sum = 0;      // Pa
  double stresslet_moment_sum = 0;  // sum_i (20/3) pi eta R^3 E_xy (N m)
  std::array<double, 3> normal_sum{};  // sum of the pair virial + kinetic diagonal (N m)
  long long fluid_samples = 0;
  // The window's start: sum_i m_i y_i v_x,i (kg m^2/s) and its time (s).
  double start_moment = std::numeric_limits<double>::quiet_NaN();
  double start_time = 0;

  void add_particle_step(double top_force_x, double drag_moment) {
    top_force_sum += top_force_x;
    drag_moment_sum += drag_moment;
    ++particle_samples;
  }
  // virial, kinetic: the diagonals of kernels/particle_stress.hpp.
  void add_fluid_step(double fluid_stress, double stresslet_moment, const std::array<double, 3>& virial,
                      const std::array<double, 3>& kinetic) {
    fluid_stress_sum += fluid_stress;
    stresslet_moment_sum += stresslet_moment;
    for (int a = 0; a < 3; ++a) normal_sum[a] += virial[a] + kinetic[a];
    ++fluid_samples;
  }
};

// The window's means, Pa; NaN where the window holds no sample.
struct BulkStress {
  double fluid = std::numeric_limits<double>::quiet_NaN();
  double stresslet = std::numeric_limits<double>::quiet_NaN();
  double interparticle = std::numeric_limits<double>::quiet_NaN();
  double N1 = std::numeric_limits<double>::quiet_NaN();
  double N2 = std::numeric_limits<double>::quiet_NaN();
  double total() const { return fluid + stresslet + interparticle; }
};

// Closes the window at time t with the particles' momentum moment `moment`
// (sum_i m_i y_i v_x,i) in a box of edge L, and opens the next one.
inline BulkStress close_window(BulkStressWindow& w, double t, double moment, double L) {
  BulkStress s;
  const double volume = L * L * L;
  const double elapsed = t - w.start_time;
  if (w.fluid_samples > 0 && w.particle_samples > 0 && std::isfinite(w.start_moment) && elapsed > 0) {
    s.fluid = w.fluid_stress_sum / w.fluid_samples;
    s.stresslet = w.stresslet_moment_sum / w.fluid_samples / volume;
    const double top = w.top_force_sum / w.particle_samples, drag = w.drag_moment_sum / w.particle_samples;
    s.interparticle = (L * top + drag - (moment - w.start_moment) / elapsed) / volume;
    double sigma[3];
    for (int a = 0; a < 3; ++a) sigma[a] = -w.normal_sum[a] / w.fluid_samples / volume;
    s.N1 = sigma[0] - sigma[1];
    s.N2 = sigma[1] - sigma[2];
  }
  w = BulkStressWindow{};
  w.start_moment = moment;
  w.start_time = t;
  return s;
}

}  // namespace coagflow
