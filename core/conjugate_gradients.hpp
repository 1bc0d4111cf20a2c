#pragma once
// The preconditioned conjugate-gradient recurrence, written once for the
// fluid's systems (fluid/linear_solvers.hpp) and the particles' implicit
// velocities (kernels/implicit_hydrodynamics.cpp). Each supplies its own
// fused kernels, for its own unknowns (a scalar per cell, a 3-vector per
// particle with a 3x3 block preconditioner):
//   double direction_apply_dot(double beta, bool first);
//       p = z + beta p (first: p = z already), Ap = A p; returns p.Ap
//   void update(double alpha, double& rr, double& rz);
//       x += alpha p, r -= alpha Ap, z = M^-1 r; returns r.r and r.z
// The caller has formed r = b - A x, z = M^-1 r, p = z and their r.r, r.z.
// Scalars are double whatever the precision of the unknowns.

namespace coagflow {

struct ConjugateGradientOutcome {
  int iterations = 0;
  double rr = 0;  // r.r at the end
  bool converged = false;
};

// Iterates until converged(r.r) or max_iterations. A non-positive p.Ap
// (the exact solution reached, or definiteness lost to round-off) ends it
// unconverged.
template <class Kernels, class Converged>
ConjugateGradientOutcome conjugate_gradients(Kernels& kernels, double rr, double rz, Converged converged,
                                             int max_iterations) {
  int it = 0;
  double rz_old = 0;
  while (!converged(rr) && it < max_iterations) {
    const double pAp = kernels.direction_apply_dot(it == 0 ? 0.0 : rz / rz_old, it == 0);
    if (!(pAp > 0.0)) break;
    rz_old = rz;
    kernels.update(rz / pAp, rr, rz);
    ++it;
  }
  return {it, rr, converged(rr)};
}

}  // namespace coagflow
