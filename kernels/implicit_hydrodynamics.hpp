#pragma once
// Implicit treatment of the velocity-linear hydrodynamic forces: Stokes drag,
// fluid torque and normal lubrication (pairs and walls). At the paper's step
// the lubrication rate at the clamp is ~1.5e10 s^-1 per pair and ~2.9e10 s^-1
// at a wall, and in a cluster the coupled rate grows with the coordination,
// so an explicit update is unstable (PHYSICS.md §8). With F_other the
// explicit forces of the step, the new velocity solves
//   (m/dt + c_d) v_i + sum_j c_ij n n.(v_i - v_j) + c_w,i (v_i.y) y
//       = m v_i/dt + F_other,i + c_d u_f,i
// a sparse symmetric positive definite system, solved matrix-free with
// block-Jacobi preconditioned conjugate gradients. Rotation is diagonal.
#include "core/neighbor_list.hpp"
#include "core/particles.hpp"
#include "core/vec3.hpp"
#include "kernels/drag.hpp"
#include "kernels/drag_forces.hpp"
#include "kernels/pair_forces.hpp"
#include "kernels/wall_forces.hpp"

namespace coagflow {

struct ImplicitSolveResult {
  int iterations = 0;
  Real relative_residual = 0;
};

class ImplicitHydrodynamics {
 public:
  explicit ImplicitHydrodynamics(int n)
      : n_(n), rhs_("coagflow::cg_rhs", n), r_("coagflow::cg_r", n), z_("coagflow::cg_z", n), p_("coagflow::cg_p", n),
        Ap_("coagflow::cg_Ap", n), block_inv_("coagflow::cg_block_inv", n) {}

  // P.force / P.torque hold every force except drag, fluid torque and normal
  // lubrication. Overwrites P.v and P.omega with the new velocities.
  ImplicitSolveResult solve(const Particles& P, const NeighborList& nl, const LubricationLinks& links,
                            const WallLubrication& wl, Real viscosity, const FlowAtParticles& flow, Real dt,
                            Real tolerance, int max_iterations);

  // Public because CUDA extended lambdas may not live in private members.
  void apply(const Particles& P, const NeighborList& nl, const LubricationLinks& links, const WallLubrication& wl,
             Real viscosity, Real dt, const VecView& in, const VecView& out) const;
  Real dot(const VecView& a, const VecView& b) const;
  void precondition(const VecView& in, const VecView& out) const;

 private:

  int n_;
  VecView rhs_, r_, z_, p_, Ap_;
  Kokkos::View<Real* [6], Kokkos::LayoutRight, MemSpace> block_inv_;  // xx, yy, zz, xy, xz, yz
};

}  // namespace coagflow
