#include "fluid/navier_stokes.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "fluid/operators.hpp"
#include "fluid/suspension_stress.hpp"

namespace coagflow::fluid {
namespace detail {

// Staggered velocity fields with their mass fluxes phi_v u (old void fraction).
struct VelocityField {
  Grid g;
  VoidFraction vf;
  RealView u, v, w;
  KOKKOS_INLINE_FUNCTION Real U(int i, int j, int k) const { return u(g.cell(i, j, k)); }
  KOKKOS_INLINE_FUNCTION Real V(int i, int j, int k) const { return v(g.yface(i, j, k)); }
  KOKKOS_INLINE_FUNCTION Real W(int i, int j, int k) const { return w(g.cell(i, j, k)); }
  KOKKOS_INLINE_FUNCTION Real mx(int i, int j, int k) const { return vf.xface(i, j, k) * U(i, j, k); }
  KOKKOS_INLINE_FUNCTION Real my(int i, int j, int k) const { return vf.yface(i, j, k) * V(i, j, k); }
  KOKKOS_INLINE_FUNCTION Real mz(int i, int j, int k) const { return vf.zface(i, j, k) * W(i, j, k); }

  // div(phi_v u) at cell (i, j, k), 1/s.
  KOKKOS_INLINE_FUNCTION Real divergence(int i, int j, int k) const {
    return (mx(i + 1, j, k) - mx(i, j, k) + my(i, j + 1, k) - my(i, j, k) + mz(i, j, k + 1) - mz(i, j, k)) / g.dx;
  }

  // div(phi_v u u) for each component at its face (without rho). Fluxes are
  // central: mass flux interpolated to the flux point times the mean of the
  // transported component; the wall fluxes vanish because v = 0 there.
  KOKKOS_INLINE_FUNCTION Real advection_u(int i, int j, int k) const {
    auto fxx = [&](int ic) { return Real(0.25) * (mx(ic, j, k) + mx(ic + 1, j, k)) * (U(ic, j, k) + U(ic + 1, j, k)); };
    auto fxy = [&](int jn) {
      if (jn == 0 || jn == g.n) return Real(0);
      return Real(0.25) * (my(i - 1, jn, k) + my(i, jn, k)) * (U(i, jn - 1, k) + U(i, jn, k));
    };
    auto fxz = [&](int kn) { return Real(0.25) * (mz(i - 1, j, kn) + mz(i, j, kn)) * (U(i, j, kn - 1) + U(i, j, kn)); };
    return (fxx(i) - fxx(i - 1) + fxy(j + 1) - fxy(j) + fxz(k + 1) - fxz(k)) / g.dx;
  }
  KOKKOS_INLINE_FUNCTION Real advection_v(int i, int j, int k) const {  // 0 < j < n
    auto fyx = [&](int in) { return Real(0.25) * (mx(in, j - 1, k) + mx(in, j, k)) * (V(in - 1, j, k) + V(in, j, k)); };
    auto fyy = [&](int jc) { return Real(0.25) * (my(i, jc, k) + my(i, jc + 1, k)) * (V(i, jc, k) + V(i, jc + 1, k)); };
    auto fyz = [&](int kn) { return Real(0.25) * (mz(i, j - 1, kn) + mz(i, j, kn)) * (V(i, j, kn - 1) + V(i, j, kn)); };
    return (fyx(i + 1) - fyx(i) + fyy(j) - fyy(j - 1) + fyz(k + 1) - fyz(k)) / g.dx;
  }
  KOKKOS_INLINE_FUNCTION Real advection_w(int i, int j, int k) const {
    auto fzx = [&](int in) { return Real(0.25) * (mx(in, j, k - 1) + mx(in, j, k)) * (W(in - 1, j, k) + W(in, j, k)); };
    auto fzy = [&](int jn) {
      if (jn == 0 || jn == g.n) return Real(0);
      return Real(0.25) * (my(i, jn, k - 1) + my(i, jn, k)) * (W(i, jn - 1, k) + W(i, jn, k));
    };
    auto fzz = [&](int kc) { return Real(0.25) * (mz(i, j, kc) + mz(i, j, kc + 1)) * (W(i, j, kc) + W(i, j, kc + 1)); };
    return (fzx(i + 1) - fzx(i) + fzy(j + 1) - fzy(j) + fzz(k) - fzz(k - 1)) / g.dx;
  }
};

struct StepConstants {
  Real rho, eta, wall_speed, dt;
  Vec3 body;
  bool advection;
  ViscousForm viscous_form;
};

// Right-hand side of the viscous Helmholtz system of one component:
// (rho/dt) phi_v^n u^n - rho div(phi_v u u) + f + body - phi_v^{n+1} grad p^n + wall terms.
// In the paper form the momentum equation is divided by phi_v^{n+1} of the
// face (so that its operator is the symmetric rho/dt - eta lap): every term
// but the wall terms of the constant-coefficient stencil is divided.
void viscous_rhs(int component, const Grid& g, const VelocityField& old_field, const VoidFraction& vf_new,
                 const RealView& p, const VecView& force, const StepConstants& k_, const RealView& rhs) {
  const int size = component == 1 ? g.yfaces() : g.cells();
  const VelocityField fld = old_field;
  const VoidFraction vfn = vf_new;
  const StepConstants c = k_;
  const Grid gr = g;
  // Suspension form: the stresslet's grad u^T half, from the old velocities.
  const bool transpose = c.viscous_form == ViscousForm::Suspension;
  const StressletTranspose tr{g, vf_new, old_field.u, old_field.v, old_field.w, Real(kIntrinsicViscosity) * c.eta};
  Kokkos::parallel_for(
      "coagflow::fluid_viscous_rhs", Kokkos::RangePolicy<ExecSpace>(0, size), KOKKOS_LAMBDA(int idx) {
        const VelocityStencil s =
            velocity_stencil(component, idx, gr, viscous_coefficients(vfn, c.viscous_form), c.eta, c.wall_speed);
        if (s.fixed) {
          rhs(idx) = 0;
          return;
        }
        int i, j, k;
        Real old_momentum, adv, f_face, grad_p, phi_face;
        if (component == 1) {
          gr.decode_yface(idx, i, j, k);
          old_momentum = fld.vf.yface(i, j, k) * fld.V(i, j, k);
          adv = c.advection ? fld.advection_v(i, j, k) : Real(0);
          f_face = Real(0.5) * (force(gr.cell(i, j - 1, k), 1) + force(gr.cell(i, j, k), 1));
          grad_p = (p(gr.cell(i, j, k)) - p(gr.cell(i, j - 1, k))) / gr.dx;
          phi_face = vfn.yface(i, j, k);
          if (transpose) f_face += tr.y(i, j, k);
        } else if (component == 0) {
          gr.decode_cell(idx, i, j, k);
          old_momentum = fld.vf.xface(i, j, k) * fld.U(i, j, k);
          adv = c.advection ? fld.advection_u(i, j, k) : Real(0);
          f_face = Real(0.5) * (force(gr.cell(i - 1, j, k), 0) + force(gr.cell(i, j, k), 0));
          grad_p = (p(gr.cell(i, j, k)) - p(gr.cell(i - 1, j, k))) / gr.dx;
          phi_face = vfn.xface(i, j, k);
          if (transpose) f_face += tr.x(i, j, k);
        } else {
          gr.decode_cell(idx, i, j, k);
          old_momentum = fld.vf.zface(i, j, k) * fld.W(i, j, k);
          adv = c.advection ? fld.advection_w(i, j, k) : Real(0);
          f_face = Real(0.5) * (force(gr.cell(i, j, k - 1), 2) + force(gr.cell(i, j, k), 2));
          grad_p = (p(gr.cell(i, j, k)) - p(gr.cell(i, j, k - 1))) / gr.dx;
          phi_face = vfn.zface(i, j, k);
          if (transpose) f_face += tr.z(i, j, k);
        }
        const Real row_scale = c.viscous_form == ViscousForm::Paper ? Real(1) / phi_face : Real(1);
        Real r = row_scale * (c.rho / c.dt * old_momentum - c.rho * adv + f_face + c.body[component] - phi_face * grad_p);
        for (int m = 0; m < 6; ++m)
          if (s.nb[m] < 0) r += s.c[m] * s.wall_value[m];
        rhs(idx) = r;
      });
}

// Tangential force of the two walls on the fluid (component 0: x from u,
// 2: z from w), sum of eta phi_v (u_wall - u)/(dx/2) dA, read off the same
// stencil coefficients the viscous operator uses. phi_v = 1 on the plate in
// both forms (VoidFraction::zedge; the paper form's coefficients are all 1),
// so both read eta du/dy at the wall, the viscometer of docs/physics.md §7.
void wall_forces(int component, const Grid& g, const ViscousCoefficients& vf, const RealView& vel, Real eta,
                 Real wall_speed, double& top, double& bottom) {
  const Grid gr = g;
  const ViscousCoefficients v = vf;
  const double volume = g.cell_volume();  // c[m] carries eta phi_v / dx^2; times dx^3 = flux * dA
  double t = 0, b = 0;
  Kokkos::parallel_reduce(
      "coagflow::fluid_wall_force", Kokkos::RangePolicy<ExecSpace>(0, g.n * g.n),
      KOKKOS_LAMBDA(int ik, double& acc) {
        const int hi = gr.cell(ik / gr.n, gr.n - 1, ik % gr.n);
        const VelocityStencil s = velocity_stencil(component, hi, gr, v, eta, wall_speed);
        acc += double(s.c[3]) * (double(s.wall_value[3]) - double(vel(hi)));
      },
      t);
  Kokkos::parallel_reduce(
      "coagflow::fluid_wall_force", Kokkos::RangePolicy<ExecSpace>(0, g.n * g.n),
      KOKKOS_LAMBDA(int ik, double& acc) {
        const int lo = gr.cell(ik / gr.n, 0, ik % gr.n);
        const VelocityStencil s = velocity_stencil(component, lo, gr, v, eta, wall_speed);
        acc += double(s.c[2]) * (double(s.wall_value[2]) - double(vel(lo)));
      },
      b);
  top = t * volume;
  bottom = b * volume;
}

// max |div(phi_v^{n+1} u) + (phi_v^{n+1} - phi_v^n)/dt| over the cells.
double max_mass_residual(const VelocityField& fld, const RealView& phi, const RealView& phi_prev, Real dt) {
  const VelocityField f = fld;
  double m = 0;
  Kokkos::parallel_reduce(
      "coagflow::fluid_max_divergence", Kokkos::RangePolicy<ExecSpace>(0, fld.g.cells()),
      KOKKOS_LAMBDA(int idx, double& acc) {
        int i, j, k;
        f.g.decode_cell(idx, i, j, k);
        const double r = double(f.divergence(i, j, k)) - double(phi(idx) - phi_prev(idx)) / double(dt);
        const double a = r < 0 ? -r : r;
        if (a > acc) acc = a;
      },
      Kokkos::Max<double>(m));
  return m;
}

}  // namespace detail

FluidSolver::FluidSolver(FluidParams p) : params_(p), grid_(make_grid(p.L, p.n)), f_(grid_) {
  const int nc = grid_.cells(), ny = grid_.yfaces();
  for (int c = 0; c < 3; ++c) {
    const int size = c == 1 ? ny : nc;
    rhs_[c] = RealView("coagflow::fluid_rhs", size);
    inv_diag_[c] = RealView("coagflow::fluid_inv_diag", size);
    coef_[c] = StencilView("coagflow::fluid_viscous_stencil", size);
  }
  inv_diag_p_ = RealView("coagflow::fluid_inv_diag_p", nc);
  coef_p_ = StencilView("coagflow::fluid_pressure_stencil", nc);
  rhs_p_ = RealView("coagflow::fluid_rhs_p", nc);
  dp_ = RealView("coagflow::fluid_dp", nc);
  vort_x_ = RealView("coagflow::fluid_vorticity_x", ny);
  vort_y_ = RealView("coagflow::fluid_vorticity_y", nc);
  vort_z_ = RealView("coagflow::fluid_vorticity_z", ny);
  strain_xy_ = RealView("coagflow::fluid_strain_xy", ny);
  ws_cells_ = CGWorkspace(nc);
  ws_yfaces_ = CGWorkspace(ny);
  if (grid_.n >= std::max(p.multigrid_min_cells, PressureMultigrid::kCoarsestCells + 1))
    multigrid_ = std::make_shared<PressureMultigrid>(grid_.n);
  set_linear_profile();
}

void FluidSolver::update_wall_forces() {
  const ViscousCoefficients vf = viscous_coefficients(VoidFraction{grid_, f_.phi}, params_.viscous_form);
  const Real eta = Real(params_.viscosity), U = Real(params_.wall_speed);
  detail::wall_forces(0, grid_, vf, f_.u, eta, U, top_force_, bottom_force_);
  detail::wall_forces(2, grid_, vf, f_.w, eta, U, top_force_z_, bottom_force_z_);
}

void FluidSolver::set_linear_profile() {
  vorticity_stale_ = true;
  const Grid g = grid_;
  const RealView u = f_.u;
  const Real shear = Real(params_.wall_speed / params_.L);
  Kokkos::parallel_for(
      "coagflow::fluid_set_linear_profile", Kokkos::RangePolicy<ExecSpace>(0, g.cells()), KOKKOS_LAMBDA(int idx) {
        int i, j, k;
        g.decode_cell(idx, i, j, k);
        u(idx) = shear * (Real(j) + Real(0.5)) * g.dx;
      });
  Kokkos::deep_copy(f_.v, Real(0));
  Kokkos::deep_copy(f_.w, Real(0));
  Kokkos::deep_copy(f_.p, Real(0));
  update_wall_forces();
}

void FluidSolver::set_rest() {
  vorticity_stale_ = true;
  Kokkos::deep_copy(f_.u, Real(0));
  Kokkos::deep_copy(f_.v, Real(0));
  Kokkos::deep_copy(f_.w, Real(0));
  Kokkos::deep_copy(f_.p, Real(0));
  update_wall_forces();
}

void FluidSolver::deposit_volume_fraction(const Particles& P) {
  const Real sigma = Real(params_.kernel_sigma_cells * grid_.dx);
  deposit_gaussian_volume_fraction(grid_, P, f_.phi, GaussianKernel{sigma, Real(params_.kernel_cutoff_sigmas) * sigma});
  // The first deposit has no history: no d phi_v/dt at the first step.
  if (!volume_fraction_set_) Kokkos::deep_copy(f_.phi_prev, f_.phi);
  volume_fraction_set_ = true;
}

void FluidSolver::clear_particle_force() { Kokkos::deep_copy(f_.force, Real(0)); }

void FluidSolver::add_particle_reaction(const Particles& P, const VecView& drag_on_particles, Real weight) {
  deposit_cic_reaction(grid_, P, drag_on_particles, weight, f_.force);
}

void FluidSolver::set_body_force(Real fx, Real fy, Real fz) { body_force_ = Vec3(fx, fy, fz); }

void FluidSolver::step(double dt) {
  vorticity_stale_ = true;
  const Grid g = grid_;
  const VoidFraction vf_old{g, f_.phi_prev}, vf_new{g, f_.phi};
  const detail::VelocityField old_field{g, vf_old, f_.u, f_.v, f_.w};
  const detail::StepConstants c{Real(params_.density), Real(params_.viscosity), Real(params_.wall_speed), Real(dt),
                                body_force_, params_.advection, params_.viscous_form};
  // 1. Explicit parts of all three components from u^n, then the implicit solves.
  for (int comp = 0; comp < 3; ++comp) detail::viscous_rhs(comp, g, old_field, vf_new, f_.p, f_.force, c, rhs_[comp]);
  const RealView vel[3] = {f_.u, f_.v, f_.w};
  for (int comp = 0; comp < 3; ++comp) {
    ViscousOperator op{g, viscous_coefficients(vf_new, c.viscous_form), c.eta, Real(params_.density / dt), c.wall_speed, comp, inv_diag_[comp], coef_[comp]};
    op.prepare();
    stats_.viscous[comp] = solve_pcg(op, vel[comp], rhs_[comp], comp == 1 ? ws_yfaces_ : ws_cells_, params_.viscous_solver);
  }
  update_wall_forces();

  // 2. Projection: -div(phi_v grad dp) = -(rho/dt) (div(phi_v u*) + d phi_v/dt).
  const detail::VelocityField star{g, vf_new, f_.u, f_.v, f_.w};
  max_div_before_ = detail::max_mass_residual(star, f_.phi, f_.phi_prev, c.dt);
  {
    const RealView rhs = rhs_p_, phi = f_.phi, phi_prev = f_.phi_prev;
    const Real rho_dt = Real(params_.density / dt), inv_dt = Real(1.0 / dt);
    Kokkos::parallel_for(
        "coagflow::fluid_projection_rhs", Kokkos::RangePolicy<ExecSpace>(0, g.cells()), KOKKOS_LAMBDA(int idx) {
          int i, j, k;
          g.decode_cell(idx, i, j, k);
          rhs(idx) = -rho_dt * (star.divergence(i, j, k) - (phi(idx) - phi_prev(idx)) * inv_dt);
        });
  }
  PressureOperator pop{g, vf_new, inv_diag_p_, coef_p_};
  pop.prepare();
  Kokkos::deep_copy(dp_, Real(0));
  if (multigrid_) {
    multigrid_->prepare(coef_p_, inv_diag_p_);
    stats_.pressure = solve_pcg(pop, *multigrid_, dp_, rhs_p_, ws_cells_, params_.pressure_solver, true);
  } else {
    stats_.pressure = solve_pcg(pop, dp_, rhs_p_, ws_cells_, params_.pressure_solver, true);
  }

  // 3. Correct: u = u* - (dt/rho) grad dp (not on the wall rows of v), p += dp.
  {
    const RealView u = f_.u, v = f_.v, w = f_.w, p = f_.p, dp = dp_;
    const Real k_dt = Real(dt / params_.density) / g.dx;
    Kokkos::parallel_for(
        "coagflow::fluid_projection_correct", Kokkos::RangePolicy<ExecSpace>(0, g.cells()), KOKKOS_LAMBDA(int idx) {
          int i, j, k;
          g.decode_cell(idx, i, j, k);
          const Real here = dp(idx);
          u(idx) -= k_dt * (here - dp(g.cell(i - 1, j, k)));
          w(idx) -= k_dt * (here - dp(g.cell(i, j, k - 1)));
          if (j > 0) v(g.yface(i, j, k)) -= k_dt * (here - dp(g.cell(i, j - 1, k)));
          p(idx) += here;
        });
  }
  max_div_after_ = detail::max_mass_residual(star, f_.phi, f_.phi_prev, c.dt);
  {
    const RealView p = f_.p;
    double sum = 0;  // sum over the u-faces of phi_v dp/dx
    Kokkos::parallel_reduce(
        "coagflow::fluid_pressure_force", Kokkos::RangePolicy<ExecSpace>(0, g.cells()),
        KOKKOS_LAMBDA(int idx, double& acc) {
          int i, j, k;
          g.decode_cell(idx, i, j, k);
          acc += double(vf_new.xface(i, j, k)) * (double(p(idx)) - double(p(g.cell(i - 1, j, k))));
        },
        sum);
    bulk_force_x_ = -sum * g.dx * g.dx + double(body_force_.x) * g.cell_volume() * g.cells();
  }
  Kokkos::deep_copy(f_.phi_prev, f_.phi);
}

Vec3 FluidSolver::fluid_momentum() const {
  const Grid g = grid_;
  const VoidFraction vf{g, f_.phi};
  const RealView u = f_.u, v = f_.v, w = f_.w;
  double m[3] = {0, 0, 0};
  for (int comp = 0; comp < 3; ++comp) {
    const RealView vel = comp == 0 ? u : (comp == 1 ? v : w);
    Kokkos::parallel_reduce(
        "coagflow::fluid_momentum", Kokkos::RangePolicy<ExecSpace>(0, int(vel.extent(0))),
        KOKKOS_LAMBDA(int idx, double& acc) {
          int i, j, k;
          if (comp == 1) {
            g.decode_yface(idx, i, j, k);
            acc += double(vf.yface(i, j, k)) * double(vel(idx));
          } else {
            g.decode_cell(idx, i, j, k);
            acc += double(comp == 0 ? vf.xface(i, j, k) : vf.zface(i, j, k)) * double(vel(idx));
          }
        },
        m[comp]);
  }
  const double scale = params_.density * g.cell_volume();
  return Vec3(Real(m[0] * scale), Real(m[1] * scale), Real(m[2] * scale));
}

BoxShearStress FluidSolver::box_shear_stress() const {
  const Grid g = grid_;
  const VoidFraction vf{g, f_.phi};
  const RealView u = f_.u, v = f_.v;
  const Real U = Real(params_.wall_speed);
  // The fluid's own coefficient of eta du/dy on the z-edges: phi_v in the
  // flux form (1 on the plate), 1 otherwise; the suspension form's
  // stresslets apart (they are the particles').
  const bool flux = params_.viscous_form == ViscousForm::Flux;
  const bool suspension = params_.viscous_form == ViscousForm::Suspension;
  double visc = 0, conv = 0, stresslet = 0;
  // z-edges (i dx, j dx, (k+½)dx), j = 0..n; a wall edge stands for half a cell.
  Kokkos::parallel_reduce(
      "coagflow::fluid_box_shear_stress", Kokkos::RangePolicy<ExecSpace>(0, g.yfaces()),
      KOKKOS_LAMBDA(int idx, double& a_visc, double& a_conv, double& a_stresslet) {
        int i, j, k;
        g.decode_yface(idx, i, j, k);
        const bool wall = j == 0 || j == g.n;
        const double inv = 1.0 / double(g.dx);
        double dudy;
        if (j == 0) dudy = double(u(g.cell(i, 0, k))) * 2 * inv;
        else if (j == g.n) dudy = (double(U) - double(u(g.cell(i, g.n - 1, k)))) * 2 * inv;
        else dudy = (double(u(g.cell(i, j, k))) - double(u(g.cell(i, j - 1, k)))) * inv;
        const double dvdx = wall ? 0.0 : (double(v(g.yface(i, j, k))) - double(v(g.yface(i - 1, j, k)))) * inv;
        const double weight = wall ? 0.5 : 1.0;
        a_visc += weight * (flux ? double(vf.zedge(i, j, k)) : 1.0) * dudy;
        if (suspension) a_stresslet += weight * (1.0 - double(vf.zedge_mean(i, j, k))) * (dudy + dvdx);
        if (!wall) {  // the advection's x-flux through the y-faces (VelocityField::advection_u)
          const double my = 0.5 * (double(vf.yface(i - 1, j, k)) * double(v(g.yface(i - 1, j, k))) +
                                   double(vf.yface(i, j, k)) * double(v(g.yface(i, j, k))));
          a_conv += my * 0.5 * (double(u(g.cell(i, j - 1, k))) + double(u(g.cell(i, j, k))));
        }
      },
      visc, conv, stresslet);
  const double cells = double(g.cells());
  BoxShearStress s;
  s.viscous = params_.viscosity * visc / cells;
  s.reynolds = -params_.density * conv / cells;
  s.grid_stresslet = kIntrinsicViscosity * params_.viscosity * stresslet / cells;
  return s;
}

double FluidSolver::stresslet_xy_sum(const Particles& P) const {
  if (params_.viscous_form != ViscousForm::Suspension) return 0;  // the form carries no stresslet
  update_edge_fields();
  StaggeredSampler se = sampler(strain_xy_, 5);  // the z-edges of the vorticity's z-component
  const PosView x = P.x;
  const RealView R = P.radius;
  const Grid g = grid_;
  const double scale = 20.0 / 3.0 * kPi * params_.viscosity;
  double sum = 0;
  Kokkos::parallel_reduce(
      "coagflow::fluid_stresslet_sum", Kokkos::RangePolicy<ExecSpace>(0, P.n),
      KOKKOS_LAMBDA(int p, double& acc) {
        const double r = double(R(p));
        acc += r * r * r * double(se(point_stencil(g, load3(x, p))));
      },
      sum);
  return scale * sum;
}

StaggeredSampler FluidSolver::sampler(const RealView& data, int component) const {
  // component 0..2: u, v, w; 3..5: vorticity x, y, z (on cell edges).
  StaggeredSampler s;
  s.g = grid_;
  s.data = data;
  switch (component) {
    case 0: s.half_z = true; s.wall_hi = Real(params_.wall_speed); break;
    case 1: s.half_x = true; s.half_z = true; s.rows_on_walls = true; break;
    case 2: s.half_x = true; break;
    case 3: s.half_x = true; s.rows_on_walls = true; break;
    case 4: break;  // uniform wall velocity: omega_y = 0 on the walls
    default: s.half_z = true; s.rows_on_walls = true; break;
  }
  return s;
}

void FluidSolver::update_edge_fields() const {
  if (!vorticity_stale_) return;
  const Grid g = grid_;
  const RealView u = f_.u, v = f_.v, w = f_.w;
  const RealView ox = vort_x_, oy = vort_y_, oz = vort_z_, exy = strain_xy_;
  const Real U = Real(params_.wall_speed);
  // Curl (and E_xy) on the cell edges; at the walls the tangential velocity
  // jumps to the wall value over half a cell. Only when the velocity has
  // changed since the last call: the particles sample the field every
  // particle step, the fluid steps only every ~100 of them, and on a
  // 1e6-cell grid the curl costs as much as the particles.
  Kokkos::parallel_for(
      "coagflow::fluid_vorticity_edges", Kokkos::RangePolicy<ExecSpace>(0, g.yfaces()), KOKKOS_LAMBDA(int idx) {
        int i, j, k;
        g.decode_yface(idx, i, j, k);
        const Real inv = Real(1) / g.dx, inv_half = Real(2) / g.dx;
        auto dy_tangential = [&](const RealView& f, int ii, int kk, Real lo, Real hi) {
          if (j == 0) return (f(g.cell(ii, 0, kk)) - lo) * inv_half;
          if (j == g.n) return (hi - f(g.cell(ii, g.n - 1, kk))) * inv_half;
          return (f(g.cell(ii, j, kk)) - f(g.cell(ii, j - 1, kk))) * inv;
        };
        const bool wall = (j == 0 || j == g.n);
        // omega_x = dw/dy - dv/dz at ((i+½)dx, j dx, k dx)
        const Real dvdz = wall ? Real(0) : (v(g.yface(i, j, k)) - v(g.yface(i, j, k - 1))) * inv;
        ox(idx) = dy_tangential(w, i, k, 0, 0) - dvdz;
        // omega_z = dv/dx - du/dy at (i dx, j dx, (k+½)dx)
        const Real dvdx = wall ? Real(0) : (v(g.yface(i, j, k)) - v(g.yface(i - 1, j, k))) * inv;
        const Real dudy = dy_tangential(u, i, k, 0, U);
        oz(idx) = dvdx - dudy;
        exy(idx) = Real(0.5) * (dvdx + dudy);
        // omega_y = du/dz - dw/dx at (i dx, (j+½)dx, k dx)
        if (j < g.n) {
          const int c = g.cell(i, j, k);
          oy(c) = (u(c) - u(g.cell(i, j, k - 1))) * inv - (w(c) - w(g.cell(i - 1, j, k))) * inv;
        }
      });
  vorticity_stale_ = false;
}

void FluidSolver::interpolate(const Particles& P, const VecView& u_out, const VecView& vorticity_out) const {
  const Grid g = grid_;
  const RealView u = f_.u, v = f_.v, w = f_.w;
  const RealView ox = vort_x_, oy = vort_y_, oz = vort_z_;
  update_edge_fields();
  const StaggeredSampler su = sampler(u, 0), sv = sampler(v, 1), sw = sampler(w, 2);
  const StaggeredSampler sx = sampler(ox, 3), sy = sampler(oy, 4), sz = sampler(oz, 5);
  const PosView x = P.x;
  Kokkos::parallel_for(
      "coagflow::fluid_interpolate", Kokkos::RangePolicy<ExecSpace>(0, P.n), KOKKOS_LAMBDA(int p) {
        const PointStencil st = point_stencil(g, load3(x, p));
        store3(u_out, p, Vec3(su(st), sv(st), sw(st)));
        store3(vorticity_out, p, Vec3(sx(st), sy(st), sz(st)));
      });
}

void FluidSolver::pressure_force(const Particles& P, const VecView& out) {
  if (P.n == 0) return;
  const Grid g = grid_;
  const int nc = g.cells();
  if (cell_grad_p_[0].extent(0) == 0)
    for (auto& c : cell_grad_p_) c = RealView("coagflow::fluid_cell_grad_p", nc);
  const RealView p = f_.p, gx = cell_grad_p_[0], gy = cell_grad_p_[1], gz = cell_grad_p_[2];
  const Real half_inv = Real(0.5) / g.dx;
  // Each cell's gradient is the mean of its two faces' differences; the wall
  // faces carry no flux, dp/dy = 0 there.
  Kokkos::parallel_for(
      "coagflow::fluid_cell_pressure_gradient", Kokkos::RangePolicy<ExecSpace>(0, nc), KOKKOS_LAMBDA(int c) {
        int i, j, k;
        g.decode_cell(c, i, j, k);
        const Real lo_y = j > 0 ? p(c) - p(g.cell(i, j - 1, k)) : Real(0);
        const Real hi_y = j < g.n - 1 ? p(g.cell(i, j + 1, k)) - p(c) : Real(0);
        gx(c) = half_inv * (p(g.cell(i + 1, j, k)) - p(g.cell(i - 1, j, k)));
        gy(c) = half_inv * (lo_y + hi_y);
        gz(c) = half_inv * (p(g.cell(i, j, k + 1)) - p(g.cell(i, j, k - 1)));
      });
  const PosView x = P.x;
  const RealView radius = P.radius;
  const Real sigma = Real(params_.kernel_sigma_cells * g.dx);
  const GaussianKernel kern{sigma, Real(params_.kernel_cutoff_sigmas) * sigma};
  const int reach = gaussian_reach(g, kern);
  Kokkos::parallel_for(
      "coagflow::fluid_pressure_force_on_particles", Kokkos::RangePolicy<ExecSpace>(0, P.n), KOKKOS_LAMBDA(int n) {
        const SeparableGaussian sg(g, kern, load3(x, n), reach);
        Real sum = 0, ax = 0, ay = 0, az = 0;
        sg.for_each_cell([&](int i, int j, int k, Real w) {
          const int c = g.cell(i, j, k);
          ax += w * gx(c);
          ay += w * gy(c);
          az += w * gz(c);
          sum += w;
        });
        const Real R = radius(n);
        const Real volume = Real(4.0 / 3.0 * kPi) * R * R * R;
        store3(out, n, sum > 0 ? (-volume / sum) * Vec3(ax, ay, az) : Vec3(0, 0, 0));
      });
}

void FluidSolver::cell_centre_fields(std::vector<double>& velocity, std::vector<double>& pressure,
                                     std::vector<double>& volume_fraction) const {
  const Grid g = grid_;
  const int nc = g.cells();
  auto hu = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), f_.u);
  auto hv = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), f_.v);
  auto hw = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), f_.w);
  auto hp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), f_.p);
  auto hphi = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), f_.phi);
  velocity.assign(size_t(nc) * 3, 0.0);
  pressure.assign(size_t(nc), 0.0);
  volume_fraction.assign(size_t(nc), 0.0);
  for (int i = 0; i < g.n; ++i)
    for (int j = 0; j < g.n; ++j)
      for (int k = 0; k < g.n; ++k) {
        const int c = g.cell(i, j, k);
        velocity[size_t(c) * 3 + 0] = 0.5 * (double(hu(c)) + double(hu(g.cell(i + 1, j, k))));
        velocity[size_t(c) * 3 + 1] = 0.5 * (double(hv(g.yface(i, j, k))) + double(hv(g.yface(i, j + 1, k))));
        velocity[size_t(c) * 3 + 2] = 0.5 * (double(hw(c)) + double(hw(g.cell(i, j, k + 1))));
        pressure[size_t(c)] = double(hp(c));
        volume_fraction[size_t(c)] = double(hphi(c));
      }
}

namespace {
std::vector<double> to_host_vector(const RealView& v) {
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
  std::vector<double> out(h.extent(0));
  for (size_t i = 0; i < out.size(); ++i) out[i] = double(h(i));
  return out;
}
void from_host_vector(const std::vector<double>& in, const RealView& v) {
  auto h = Kokkos::create_mirror_view(v);
  for (size_t i = 0; i < in.size(); ++i) h(i) = Real(in[i]);
  Kokkos::deep_copy(v, h);
}
}  // namespace

FluidState FluidSolver::state() const {
  FluidState s;
  s.u = to_host_vector(f_.u);
  s.v = to_host_vector(f_.v);
  s.w = to_host_vector(f_.w);
  s.p = to_host_vector(f_.p);
  s.phi = to_host_vector(f_.phi);
  s.phi_prev = to_host_vector(f_.phi_prev);
  s.volume_fraction_set = volume_fraction_set_;
  return s;
}

void FluidSolver::set_state(const FluidState& s) {
  vorticity_stale_ = true;
  const size_t nc = size_t(grid_.cells()), ny = size_t(grid_.yfaces());
  if (s.u.size() != nc || s.v.size() != ny || s.w.size() != nc || s.p.size() != nc || s.phi.size() != nc ||
      s.phi_prev.size() != nc)
    throw std::invalid_argument("coagflow::fluid: state sizes do not match a grid of " + std::to_string(grid_.n) +
                                "^3 cells");
  from_host_vector(s.u, f_.u);
  from_host_vector(s.v, f_.v);
  from_host_vector(s.w, f_.w);
  from_host_vector(s.p, f_.p);
  from_host_vector(s.phi, f_.phi);
  from_host_vector(s.phi_prev, f_.phi_prev);
  volume_fraction_set_ = s.volume_fraction_set;
  update_wall_forces();
}

}  // namespace coagflow::fluid
