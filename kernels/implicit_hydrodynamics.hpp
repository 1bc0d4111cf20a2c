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
// between the partners; walls: c_w y y^T).
struct ResistanceOperator {
  RealView mass, radius;
  Kokkos::View<int*, MemSpace> offsets, neighbors;
  RealView c;         // pair link coefficient per neighbour entry
  VecView n;          // pair link normal per neighbour entry
  RealView c_lower, c_upper;  // wall links per particle
  Real viscosity = 0, dt = 0;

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

  template <class Vectors>
  KOKKOS_INLINE_FUNCTION Vec3 row(int i, const Vectors& in) const {
    return (mass(i) / dt + law::stokes_drag_coefficient(viscosity, radius(i))) * at(in, i) - link_force(i, in);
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
  // tolerance: relative residual |b - A v| <= tolerance |b| (raised to a few
  // machine epsilons of Real, so float builds do not spin to the cap).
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

  // Public because CUDA extended lambdas may not live in private members.
  int setup(const Particles& P, const ResistanceOperator& A, const FlowAtParticles& flow, double& bnorm2);
  void solve_block_diagonal(const Particles& P);
  void initial_residual(const ResistanceOperator& A, const VecView& v, double& rr, double& rz);
  double new_direction_apply_and_dot(const ResistanceOperator& A, Real beta);
  void update(const VecView& v, Real alpha, double& rr, double& rz);

 private:
  int n_;
  VecView rhs_, r_, z_, p_, p_next_, Ap_;  // p_next_: the direction being built (swapped with p_)
  Kokkos::View<Real* [6], Kokkos::LayoutRight, MemSpace> block_inv_;  // xx, yy, zz, xy, xz, yz
};

}  // namespace coagflow
