#pragma once
// Preconditioned conjugate gradients (the recurrence of
// core/conjugate_gradients.hpp) for every SPD system of the fluid (the three viscous Helmholtz systems and the pressure
// Poisson equation). Matrix-free: an Operator supplies
//   void apply(const RealView& in, const RealView& out) const;   // out = A in
//   KOKKOS_INLINE_FUNCTION Real row(int i, const RealView& in) const;  // (A in)(i)
//   RealView inverse_diagonal;                                    // 1 / diag(A)
// With Jacobi, three kernels per iteration (A p fused with p.Ap; the update
// fused with the preconditioner and both dot products; the new direction):
// on small grids the kernel launches, not the arithmetic, set the cost.
// Reductions accumulate in double so that a float build still converges to
// the tolerance float allows.
#include <algorithm>
#include <cmath>

#include "core/conjugate_gradients.hpp"
#include "core/types.hpp"

namespace coagflow::fluid {

struct SolverSettings {
  double rel_tol = 1e-10;  // stop when |r| <= rel_tol |b| ...
  double abs_tol = 0.0;    // ... or |r| <= abs_tol
  int max_iterations = 5000;
};

struct SolveStats {
  int iterations = 0;
  double rhs_norm = 0;
  double residual_norm = 0;
  bool converged = true;
};

struct CGWorkspace {
  RealView r, z, p, Ap;
  CGWorkspace() = default;
  explicit CGWorkspace(int size)
      : r("coagflow::fluid_cg_r", size),
        z("coagflow::fluid_cg_z", size),
        p("coagflow::fluid_cg_p", size),
        Ap("coagflow::fluid_cg_Ap", size) {}
};

inline double dot(const RealView& a, const RealView& b) {
  double s = 0;
  Kokkos::parallel_reduce(
      "coagflow::fluid_cg_dot", Kokkos::RangePolicy<ExecSpace>(0, int(a.extent(0))),
      KOKKOS_LAMBDA(int i, double& acc) { acc += double(a(i)) * double(b(i)); }, s);
  return s;
}

inline double mean(const RealView& a) {
  double s = 0;
  Kokkos::parallel_reduce(
      "coagflow::fluid_mean", Kokkos::RangePolicy<ExecSpace>(0, int(a.extent(0))),
      KOKKOS_LAMBDA(int i, double& acc) { acc += double(a(i)); }, s);
  return s / double(a.extent(0));
}

inline void subtract_constant(const RealView& a, double c) {
  const Real cr = Real(c);
  Kokkos::parallel_for(
      "coagflow::fluid_subtract_constant", Kokkos::RangePolicy<ExecSpace>(0, int(a.extent(0))),
      KOKKOS_LAMBDA(int i) { a(i) -= cr; });
}

// Diagonal (Jacobi) preconditioning, z = D^-1 r, fused into the CG kernels.
// A preconditioner type supplies the two overloads below: the first
// z = M^-1 r of a solve (also p = z; returns r.z), and the CG update
// x += alpha p, r -= alpha Ap with its residual r.r, followed (unless r.r
// already meets target2) by z = M^-1 r and r.z. PressureMultigrid
// (pressure_multigrid.hpp) is the other one.
struct JacobiPreconditioner {
  RealView inverse_diagonal;
};

inline double precondition_first(const JacobiPreconditioner& M, const RealView& r, const RealView& z,
                                 const RealView& p) {
  const RealView inv_diag = M.inverse_diagonal;
  double rz = 0;
  Kokkos::parallel_reduce(
      "coagflow::fluid_cg_precondition", Kokkos::RangePolicy<ExecSpace>(0, int(r.extent(0))),
      KOKKOS_LAMBDA(int i, double& acc) {
        z(i) = inv_diag(i) * r(i);
        p(i) = z(i);
        acc += double(r(i)) * double(z(i));
      },
      rz);
  return rz;
}

inline void update_and_precondition(const JacobiPreconditioner& M, const RealView& x, const RealView& r,
                                    const RealView& z, const RealView& p, const RealView& Ap, Real alpha,
                                    double /*target2*/, double& rr, double& rz) {
  const RealView inv_diag = M.inverse_diagonal;
  rr = 0;
  rz = 0;
  Kokkos::parallel_reduce(
      "coagflow::fluid_cg_update", Kokkos::RangePolicy<ExecSpace>(0, int(x.extent(0))),
      KOKKOS_LAMBDA(int i, double& acc_rr, double& acc_rz) {
        x(i) += alpha * p(i);
        const Real ri = r(i) - alpha * Ap(i);
        const Real zi = inv_diag(i) * ri;
        r(i) = ri;
        z(i) = zi;
        acc_rr += double(ri) * double(ri);
        acc_rz += double(ri) * double(zi);
      },
      Kokkos::Sum<double>(rr), Kokkos::Sum<double>(rz));
}

// The fluid's kernels for the recurrence (core/conjugate_gradients.hpp):
// A p fused with p.Ap (after the new direction), and the update fused with
// the preconditioner and both dot products.
template <class Operator, class Preconditioner>
struct FluidCgKernels {
  const Operator& A;
  const Preconditioner& M;
  RealView x, r, z, p, Ap;
  Kokkos::RangePolicy<ExecSpace> policy;
  double target2;  // |r|^2 that ends the solve (a multigrid update stops early at it)

  double direction_apply_dot(double beta, bool first) const {
    auto pp = p, zz = z, q = Ap;
    const Operator op = A;
    if (!first) {
      const Real b = Real(beta);
      Kokkos::parallel_for(
          "coagflow::fluid_cg_direction", policy, KOKKOS_LAMBDA(int i) { pp(i) = zz(i) + b * pp(i); });
    }
    double pAp = 0;
    Kokkos::parallel_reduce(
        "coagflow::fluid_cg_apply_dot", policy,
        KOKKOS_LAMBDA(int i, double& acc) {
          const Real qi = op.row(i, pp);
          q(i) = qi;
          acc += double(pp(i)) * double(qi);
        },
        pAp);
    return pAp;
  }
  void update(double alpha, double& rr, double& rz) const {
    update_and_precondition(M, x, r, z, p, Ap, Real(alpha), target2, rr, rz);
  }
};

// Solves A x = b from the initial guess in x, preconditioned by M. With
// constant_null_space (the periodic/Neumann pressure) b is first made
// mean-free (compatible) and the returned x has zero mean.
template <class Operator, class Preconditioner>
SolveStats solve_pcg(const Operator& A, const Preconditioner& M, const RealView& x, const RealView& b,
                     CGWorkspace& ws, const SolverSettings& settings, bool constant_null_space = false) {
  SolveStats stats;
  const int N = int(x.extent(0));
  auto policy = Kokkos::RangePolicy<ExecSpace>(0, N);
  if (constant_null_space) subtract_constant(b, mean(b));
  stats.rhs_norm = std::sqrt(dot(b, b));
  const double target = std::max(settings.rel_tol * stats.rhs_norm, settings.abs_tol);

  RealView r = ws.r, z = ws.z, p = ws.p, Ap = ws.Ap;
  A.apply(x, Ap);
  double rr = 0;
  Kokkos::parallel_reduce(
      "coagflow::fluid_cg_residual", policy,
      KOKKOS_LAMBDA(int i, double& acc) {
        r(i) = b(i) - Ap(i);
        acc += double(r(i)) * double(r(i));
      },
      rr);
  stats.residual_norm = std::sqrt(rr);
  if (stats.residual_norm <= target) {
    if (constant_null_space) subtract_constant(x, mean(x));
    return stats;
  }
  // The recurrence of core/conjugate_gradients.hpp over the fluid's kernels.
  const double rz = precondition_first(M, r, z, p);
  FluidCgKernels<Operator, Preconditioner> kernels{A, M, x, r, z, p, Ap, policy, target * target};
  const ConjugateGradientOutcome cg = conjugate_gradients(
      kernels, rr, rz, [&](double rr_now) { return std::sqrt(rr_now) <= target; }, settings.max_iterations);
  stats.iterations = cg.iterations;
  stats.residual_norm = std::sqrt(cg.rr);
  stats.converged = cg.converged;
  if (constant_null_space) subtract_constant(x, mean(x));
  return stats;
}

// Jacobi-preconditioned (the operator's own diagonal).
template <class Operator>
SolveStats solve_pcg(const Operator& A, const RealView& x, const RealView& b, CGWorkspace& ws,
                     const SolverSettings& settings, bool constant_null_space = false) {
  return solve_pcg(A, JacobiPreconditioner{A.inverse_diagonal}, x, b, ws, settings, constant_null_space);
}

}  // namespace coagflow::fluid
