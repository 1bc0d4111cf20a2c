#pragma once
// Implicit treatment of the velocity-linear hydrodynamic forces: Stokes drag,
// fluid torque and normal lubrication (pairs and walls). At the paper's step
// the lubrication rate at the clamp is ~1.5e10 s^-1 per pair and ~2.9e10 s^-1
// at a wall, and in a cluster the coupled rate grows with the coordination,
// so an explicit update is unstable (docs/physics.md §8). With F_other the
// explicit forces of the step, the new velocity solves
//   (m/dt + c_d) v_i + sum_j c_ij n n.(v_i - v_j) + c_w,i (v_i.y) y
//       = m v_i/dt + F_other,i + c_d u_f,i
// a sparse symmetric positive definite system (c >= 0, and both entries of a
// pair carry the same c and the same n n^T), solved matrix-free with
// block-Jacobi preconditioned conjugate gradients. Rotation is diagonal.
//
// The implicit-stiff integrator also links the rotation: a sliding contact
// (pair or lower wall) adds kappa J^T J, J the map from the velocities
// (v, W) of both particles to the slip w_t = P_t(v_i - v_j +
// (a_i W_i + a_j W_j) x n_ij) (kappa = s (kT dt + etaT), s the share its
// Coulomb cap keeps, law::sliding_force_implicit).
// The unknowns are then 2n rows: v_i (rows i) and R_i W_i (rows n + i, a
// velocity too, so that both halves of the residual are forces and the
// CG's norm weighs them alike), the rotation rows being the torque balance
// (I/dt + c_r) W + ... divided by R_i. The contacts' twisting and rolling
// links (law::twisting_moment_implicit, rolling_moment_implicit) add
// (kQ n n^T + kR P_t)(W_i - W_j) to the rotation rows. The system stays
// symmetric positive definite (a diagonal scaling of one).
//
// The 3x3 diagonal blocks hold the mass, drag, wall and the diagonal part of
// every pair link, so without pair links the preconditioner is the exact
// inverse: the solve is then a single kernel and no CG iteration runs.
#include "core/neighbor_list.hpp"
#include "core/particles.hpp"
#include "core/vec3.hpp"
#include "kernels/laws/drag.hpp"
#include "kernels/drag_forces.hpp"
#include "kernels/pair_evaluator.hpp"  // LubricationLinks
#include "kernels/wall_forces.hpp"

namespace coagflow {

struct ImplicitSolveResult {
  int iterations = 0;          // CG iterations (0: no pair links, solved directly)
  Real relative_residual = 0;  // |b - A v| / |b| at exit
  bool converged = true;       // false if max_iterations stopped CG first
  int links = 0;               // active pair-lubrication entries (twice the pairs)
};

// The translational resistance operator A = M/dt + C, one row at a time, as
// a small value type that kernels capture by copy. C holds the drag (c_d I)
// and the lubrication links (pairs: c n n^T on the diagonal and -c n n^T
// between the partners; walls: c_w y y^T). With sliding links (`coupled`)
// rows n .. 2n - 1 are the scaled rotation rows (see above).
struct ResistanceOperator {
  RealView mass, radius;
  Kokkos::View<int*, MemSpace> offsets, neighbors;
  RealView c;         // pair link coefficient per neighbour entry
  VecView n;          // pair link normal per neighbour entry (lower index to higher)
  RealView c_lower, c_upper;  // wall links per particle
  Real viscosity = 0, dt = 0;
  // implicit-stiff: the contact links (LubricationLinks::sliding, arm,
  // spin; WallLubrication::sliding, twisting, rolling while wall_contact is
  // set) and the inertia.
  bool coupled = false;
  int particles = 0;
  RealView kappa, inertia;
  Kokkos::View<Real* [2], Kokkos::LayoutRight, MemSpace> arm, spin;
  RealView kappa_wall, twisting_wall, rolling_wall;
  IntView wall_contact;
  // Per particle: 1 when any contact link (pair or wall) touches it, set by
  // the coupled setup; a particle without one (most, in a dilute scene)
  // takes the translational links only and a diagonal rotation row.
  IntView has_contact_links;
  RealView inv_radius;  // 1/R, set by the coupled setup (a load, not a division, per entry)

  // The lubrication force of the links on particle i at velocities v:
  // -sum_j c n n.(v_i - v_j) - (c_lower + c_upper) v_y y (the walls do not move in y).
  // v: a VecView, or any value type with Vec3 operator()(int) (see NextDirection).
  template <class Vectors>
  KOKKOS_INLINE_FUNCTION Vec3 link_force(int i, const Vectors& v) const {
    const Vec3 vi = at(v, i);
    Vec3 f;
    for (int k = offsets(i); k < offsets(i + 1); ++k) {
      const Real ck = c(k);
      if (ck == Real(0)) continue;
      const Vec3 nk = load3(n, k);
      f -= (ck * coagflow::dot(nk, vi - at(v, neighbors(k)))) * nk;
    }
    f.y -= (c_lower(i) + c_upper(i)) * vi.y;
    return f;
  }

  // Row i of the translational system (not `coupled`: that one goes by
  // particle_rows).
  template <class Vectors>
  KOKKOS_INLINE_FUNCTION Vec3 row(int i, const Vectors& in) const {
    return (mass(i) / dt + law::stokes_drag_coefficient(viscosity, radius(i))) * at(in, i) - link_force(i, in);
  }

  // Whether any contact link (pair or wall) touches particle i (what the
  // coupled setup stores in has_contact_links).
  KOKKOS_INLINE_FUNCTION int touches_contact_links(int i) const {
    int any = wall_contact(i) != 0;
    for (int k = offsets(i); k < offsets(i + 1); ++k)
      any |= kappa(k) != Real(0) || spin(k, 0) != Real(0) || spin(k, 1) != Real(0);
    return any;
  }

  // Entry k of row i: the unit normal from i to its partner j (the links
  // store it from the lower index to the higher).
  KOKKOS_FORCEINLINE_FUNCTION Vec3 normal_from(int i, int k, const Vec3& nk) const {
    return neighbors(k) > i ? nk : -nk;
  }
  // The spin links of an entry, kQ n n^T + kR P_t, on a relative spin.
  KOKKOS_FORCEINLINE_FUNCTION static Vec3 spin_link(Real kq, Real kr, const Vec3& nk, const Vec3& dW) {
    const Real along = coagflow::dot(dW, nk);
    return kr * (dW - along * nk) + (kq * along) * nk;
  }

  // Both rows of particle i of the coupled system, in one pass over its
  // entries: t (row i, the force balance) and r (row n + i, the torque
  // balance over R_i), at velocities in (rows v, then R W). A sliding
  // link's slip is w = P_t(v_i - v_j) + (alpha_i R_i W_i + alpha_j R_j W_j) x n_ij
  // (the rotation terms are tangential already); it adds kappa w to t and
  // kappa alpha_i n_ij x w to r. The lower wall (n = -y, arm R) likewise on
  // w = P_t v + R W x n, and its spin links on W alone (the wall does not turn).
  template <class Vectors>
  KOKKOS_INLINE_FUNCTION void particle_rows(int i, const Vectors& in, Vec3& t, Vec3& r) const {
    const Real Ri = radius(i), inv_Ri = Real(1) / Ri;
    const Vec3 vi = at(in, i), si = at(in, particles + i);
    t = (mass(i) / dt + law::stokes_drag_coefficient(viscosity, Ri)) * vi;
    r = ((inertia(i) / dt + law::rotational_drag_coefficient(viscosity, Ri)) * inv_Ri * inv_Ri) * si;
    if (has_contact_links(i) == 0) {
      for (int k = offsets(i); k < offsets(i + 1); ++k) {
        const Real ck = c(k);
        if (ck == Real(0)) continue;
        const Vec3 nk = load3(n, k);
        t += (ck * coagflow::dot(nk, vi - at(in, neighbors(k)))) * nk;
      }
      t.y += (c_lower(i) + c_upper(i)) * vi.y;
      return;
    }
    for (int k = offsets(i); k < offsets(i + 1); ++k) {
      const Real ck = c(k), kk = kappa(k), kq = spin(k, 0), kr = spin(k, 1);
      if (ck == Real(0) && kk == Real(0) && kq == Real(0) && kr == Real(0)) continue;
      const int j = neighbors(k);
      const Vec3 nk = load3(n, k), dv = vi - at(in, j);
      if (ck != Real(0)) t += (ck * coagflow::dot(nk, dv)) * nk;
      if (kk == Real(0) && kq == Real(0) && kr == Real(0)) continue;
      const Vec3 nij = normal_from(i, k, nk), sj = at(in, particles + j);
      if (kk != Real(0)) {
        const Vec3 w = dv - coagflow::dot(dv, nij) * nij + cross(arm(k, 0) * si + arm(k, 1) * sj, nij);
        t += kk * w;
        r += (kk * arm(k, 0)) * cross(nij, w);
      }
      if (kq != Real(0) || kr != Real(0))
        r += inv_Ri * spin_link(kq, kr, nij, inv_Ri * si - inv_radius(j) * sj);
    }
    t.y += (c_lower(i) + c_upper(i)) * vi.y;
    if (wall_contact(i) != 0) {
      const Vec3 nw(0, -1, 0);
      const Real kw = kappa_wall(i);
      if (kw != Real(0)) {
        const Vec3 w = Vec3(vi.x, 0, vi.z) + cross(si, nw);
        t += kw * w;
        r += kw * cross(nw, w);
      }
      const Real kq = twisting_wall(i), kr = rolling_wall(i);
      r += (inv_Ri * inv_Ri) * Vec3(kr * si.x, kq * si.y, kr * si.z);
    }
  }

 private:
  KOKKOS_FORCEINLINE_FUNCTION static Vec3 at(const VecView& v, int i) { return load3(v, i); }
  template <class Vectors>
  KOKKOS_FORCEINLINE_FUNCTION static Vec3 at(const Vectors& v, int i) { return v(i); }
};

// The next CG direction z + beta p, evaluated where it is read: A can then be
// applied to it in the same kernel that stores it (one kernel launch fewer
// per iteration, which on small scenes costs more than the arithmetic).
struct NextDirection {
  VecView z, p;
  Real beta = 0;
  KOKKOS_FORCEINLINE_FUNCTION Vec3 operator()(int i) const { return load3(z, i) + beta * load3(p, i); }
};

class ImplicitHydrodynamics {
 public:
  explicit ImplicitHydrodynamics(int n)
      : n_(n), rhs_("coagflow::cg_rhs", n), r_("coagflow::cg_r", n), z_("coagflow::cg_z", n), p_("coagflow::cg_p", n),
        p_next_("coagflow::cg_p_next", n), Ap_("coagflow::cg_Ap", n), block_inv_("coagflow::cg_block_inv", n) {}

  // P.force / P.torque hold every force except drag, fluid torque and normal
  // lubrication. Overwrites P.v and P.omega with the new velocities.
  // tolerance: converged once |b - A v| <= tolerance |b - A v_warm|, the warm
  // start's residual (and never below a few machine epsilons of Real times
  // |b|, so float builds do not spin to the cap; docs/integrators.md).
  ImplicitSolveResult solve(const Particles& P, const NeighborList& nl, const LubricationLinks& links,
                            const WallLubrication& wl, Real viscosity, const FlowAtParticles& flow, Real dt,
                            Real tolerance, int max_iterations);

  // Host: blocks of particles without pair links set up in vector lanes,
  // with the same bits as one at a time (StepperSeams::vector_lanes, drivers/time_stepper.hpp).
  bool vector_lanes = true;

  // out = A in (for tests: the operator must be symmetric positive definite).
  void apply(const Particles& P, const NeighborList& nl, const LubricationLinks& links, const WallLubrication& wl,
             Real viscosity, Real dt, const VecView& in, const VecView& out) const;

  static ResistanceOperator make_operator(const Particles& P, const NeighborList& nl, const LubricationLinks& links,
                                          const WallLubrication& wl, Real viscosity, Real dt);
  // The same with the sliding links (the implicit-stiff integrator): 2n rows.
  static ResistanceOperator make_coupled_operator(const Particles& P, const NeighborList& nl,
                                                  const LubricationLinks& links, const WallLubrication& wl,
                                                  const IntView& wall_contact, Real viscosity, Real dt);

  // solve() with the sliding links of the implicit-stiff integrator: the
  // translation and the rotation in one system (2n rows).
  ImplicitSolveResult solve_coupled(const Particles& P, const NeighborList& nl, const LubricationLinks& links,
                                    const WallLubrication& wl, const IntView& wall_contact, Real viscosity,
                                    const FlowAtParticles& flow, Real dt, Real tolerance, int max_iterations);
  // out = A in over 2n rows (rows n + i: R_i W_i), for tests.
  void apply_coupled(const Particles& P, const NeighborList& nl, const LubricationLinks& links,
                     const WallLubrication& wl, const IntView& wall_contact, Real viscosity, Real dt,
                     const VecView& in, const VecView& out) const;

  // Public because CUDA extended lambdas may not live in private members.
  int setup(const Particles& P, const ResistanceOperator& A, const FlowAtParticles& flow, double& bnorm2);
  int setup_coupled(const Particles& P, const ResistanceOperator& A, const FlowAtParticles& flow, double& bnorm2);
  void solve_block_diagonal(const Particles& P);
  void scatter_coupled(const Particles& P);
  void initial_residual(const ResistanceOperator& A, const VecView& v, double& rr, double& rz);
  double new_direction_apply_and_dot(const ResistanceOperator& A, Real beta);
  void update(const VecView& v, Real alpha, double& rr, double& rz);

 private:
  // The CG's rows n_ (n, or 2n with sliding links) and its vectors;
  // u_: the coupled solve's unknowns (v, then R W).
  void ensure_rows(int rows);
  double run_cg(const ResistanceOperator& A, const VecView& v, double bnorm2, Real tolerance, int max_iterations,
                ImplicitSolveResult& res);
  int n_;
  VecView rhs_, r_, z_, p_, p_next_, Ap_, u_;  // p_next_: the direction being built (swapped with p_)
  IntView has_contact_links_;  // ResistanceOperator::has_contact_links
  RealView inv_radius_;        // ResistanceOperator::inv_radius
  Kokkos::View<Real* [6], Kokkos::LayoutRight, MemSpace> block_inv_;  // xx, yy, zz, xy, xz, yz
};

}  // namespace coagflow
