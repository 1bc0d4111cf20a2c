#pragma once
// Volume-averaged Navier-Stokes with two-way coupling (docs/physics.md §4), on the
// MAC grid of grid.hpp:
//   d(phi_v rho u)/dt + div(phi_v rho u u) = div(tau) - phi_v grad p + f
//   div(phi_v u) = -d phi_v / dt,
// with the suspension's stress tau = eta (1 + [eta] phi') (grad u + grad u^T)
// less the fluid's own eta grad u^T (fluid/suspension_stress.hpp), or one of
// the older forms div(phi_v eta grad u) (flux) and the paper's phi_v eta lap u
// (see ViscousForm in operators.hpp; advection is in flux form in all three).
// One step: explicit central advection (forward Euler; stable for box
// Reynolds numbers rho U L / eta below ~200 at dt = 1/(100 G)), backward-Euler
// viscous Helmholtz solve per component, incremental pressure projection with
// the variable coefficient phi_v. All linear systems use solve_pcg; the
// pressure one with a multigrid preconditioner on grids of 16^3 and more.
// Body and particle force densities are per unit total volume (N/m^3).
#include <memory>
#include <vector>

#include "core/particles.hpp"
#include "fluid/coupling.hpp"
#include "fluid/linear_solvers.hpp"
#include "fluid/mac_fields.hpp"
#include "fluid/operators.hpp"
#include "fluid/pressure_multigrid.hpp"

namespace coagflow::fluid {

struct FluidParams {
  double viscosity;   // eta_f, Pa s
  double density;     // rho_f, kg/m^3
  double wall_speed;  // U = G L of the upper wall, m/s
  double L;           // box edge, m
  int n;              // cells per edge
  double kernel_sigma_cells = 1.0;   // [choice] Gaussian sigma for phi', in dx
  double kernel_cutoff_sigmas = 3.0; // [choice] truncation radius, in sigma
  bool advection = true;             // off: Stokes + unsteady term only
  ViscousForm viscous_form = ViscousForm::Suspension;  // flow.viscous_form
  SolverSettings viscous_solver{};   // relative 1e-10 by default
  SolverSettings pressure_solver{};
  // The pressure solve is multigrid-preconditioned from this many cells per
  // side up, Jacobi below (a V-cycle is ~20 kernels: on small grids their
  // launches cost more than the iterations they save).
  int multigrid_min_cells = 16;
};

// The whole fluid state as flat host vectors (checkpoints). Layouts as in
// grid.hpp: u, w, p, phi: n^3; v: n (n+1) n.
struct FluidState {
  std::vector<double> u, v, w, p, phi, phi_prev;
  bool volume_fraction_set = false;
};

// The fluid's share of the box-averaged shear stress sigma_xy, Pa, from the
// same discrete fluxes the step uses (z-edges, the walls' half cells
// included): its viscous stress, eta du/dy (eta G exactly with no-slip
// walls) or eta phi_v du/dy in the flux form, its convective flux
// -rho phi_v u v, and the stresslet stress the suspension form puts on the
// grid, [eta] eta phi' (du/dy + dv/dx) (0 in the other forms).
struct BoxShearStress {
  double viscous = 0, reynolds = 0, grid_stresslet = 0;
};

struct FluidStepStats {
  SolveStats viscous[3];
  SolveStats pressure;
};

class FluidSolver {
 public:
  explicit FluidSolver(FluidParams p);

  void set_linear_profile();  // u_x = U y / L, p = 0
  void set_rest();            // u = 0, p = 0

  // Two-way coupling inputs, once per fluid step before step().
  void deposit_volume_fraction(const Particles& P);
  void clear_particle_force();
  void add_particle_reaction(const Particles& P, const VecView& drag_on_particles, Real weight);
  void set_body_force(Real fx, Real fy, Real fz);

  void step(double dt);

  // Trilinear u and curl u at the particle centres.
  void interpolate(const Particles& P, const VecView& u_out, const VecView& vorticity_out) const;
  // The pressure's force on each sphere's share of the fluid volume,
  // -V_p <grad p>: grad p at the cell centres (each the mean of its two
  // faces' differences, 0 through a wall) averaged with the weights that
  // deposited the sphere's volume into phi' (deposit_volume_fraction, at the
  // particles' current positions). Its sum is then exactly the particles'
  // share of the pressure, sum_faces phi' grad p V, so with the fluid's
  // share (bulk_force_x) it adds up to -sum grad p V (0 in x): fluid and
  // particles exchange momentum in pairs (docs/model.md "Pressure force").
  void pressure_force(const Particles& P, const VecView& out);

  // x-force each wall exerts on the fluid, from the viscous flux of the last
  // implicit solve (or of the current field before any step).
  double top_wall_force_x() const { return top_force_; }
  double bottom_wall_force_x() const { return bottom_force_; }
  // z-forces of the walls on the fluid (non-zero once w != 0 near a wall).
  double top_wall_force_z() const { return top_force_z_; }
  double bottom_wall_force_z() const { return bottom_force_z_; }
  // The x-force of the last step on the fluid that neither the walls nor
  // the particles exert (N): the pressure, -sum phi_v dp/dx V over the
  // u-faces at the new pressure (the void fraction has it act on the fluid
  // share of each face only; the particles' share is pressure_force), and
  // the body force.
  // With the walls' forces and the particles' reaction it closes the
  // fluid's momentum balance of the step (flux and suspension forms).
  double bulk_force_x() const { return bulk_force_x_; }
  double max_divergence() const { return max_div_after_; }
  double max_divergence_before_projection() const { return max_div_before_; }
  const FluidStepStats& last_step_stats() const { return stats_; }

  // Total x/y/z momentum of the fluid, sum phi_v rho u V_cell over the faces.
  Vec3 fluid_momentum() const;
  BoxShearStress box_shear_stress() const;
  // Sum over the particles of their stresslets' xy component,
  // (20/3) pi eta R^3 E_xy at each centre (E_xy interpolated from the
  // z-edges), N m: divided by the box volume, the particles' stresslet
  // stress. 0 in the flux and paper forms, which carry no stresslet.
  double stresslet_xy_sum(const Particles& P) const;
  // The curl and E_xy on the edges, if the velocity changed since the last
  // call (public only because CUDA lambdas may not live in private members).
  void update_edge_fields() const;

  void cell_centre_fields(std::vector<double>& velocity, std::vector<double>& pressure,
                          std::vector<double>& volume_fraction) const;
  int cells() const { return grid_.n; }
  double dx() const { return grid_.dx; }
  const Grid& grid() const { return grid_; }
  const MacFields& fields() const { return f_; }

  FluidState state() const;
  void set_state(const FluidState& s);

 private:
  void update_wall_forces();
  StaggeredSampler sampler(const RealView& data, int component) const;

  FluidParams params_;
  Grid grid_;
  MacFields f_;
  Vec3 body_force_{};
  bool volume_fraction_set_ = false;
  double top_force_ = 0, bottom_force_ = 0, top_force_z_ = 0, bottom_force_z_ = 0, max_div_before_ = 0, max_div_after_ = 0;
  double bulk_force_x_ = 0;
  FluidStepStats stats_;
  // Work arrays, allocated once.
  RealView rhs_[3], inv_diag_[3], inv_diag_p_, rhs_p_, dp_;
  StencilView coef_[3], coef_p_;
  RealView vort_x_, vort_y_, vort_z_, strain_xy_;  // strain_xy_: E_xy on the z-edges
  RealView cell_grad_p_[3];  // grad p at the cell centres (pressure_force), allocated on first use
  // The edge fields above are out of date: every method that changes the
  // velocity sets this (update_edge_fields recomputes them only then).
  mutable bool vorticity_stale_ = true;
  CGWorkspace ws_cells_, ws_yfaces_;
  std::shared_ptr<PressureMultigrid> multigrid_;  // null below multigrid_min_cells
};

}  // namespace coagflow::fluid
