#pragma once
// Multigrid preconditioner for the pressure Poisson equation
// -div(phi_v grad p) on the cell centres (periodic x and z, closed walls in
// y). With Jacobi alone the conjugate-gradient iterations grow like the cells
// per side (69 at 14^3, 307 at 66^3); one V-cycle of this preconditioner per
// iteration keeps them nearly constant, which is what makes two-way runs
// scale linearly with N.
//
// Aggregation multigrid: each coarse cell is a block of 2 x 2 x 2 fine cells
// (1 at the end of an odd axis), the interpolation is piecewise constant and
// the coarse operator is its Galerkin product P^T A P. For a 7-point operator
// with zero row sums that is again a 7-point operator, whose coupling across
// a coarse face is the sum of the fine couplings across it. Because the
// piecewise-constant Galerkin operator is about twice too stiff, the coarse
// correction is scaled by kCoarseCorrectionScale (Braess' over-correction).
// Smoothing: two damped-Jacobi sweeps before and two after the coarse
// correction, so the cycle is symmetric; the coarsest level (at most 4^3
// cells) is solved exactly, with the constant null space pinned, by a dense
// inverse built on the host. The cycle is then a fixed symmetric positive
// definite operator, as conjugate gradients needs.
#include <vector>

#include "fluid/grid.hpp"
#include "fluid/linear_solvers.hpp"
#include "fluid/operators.hpp"

namespace coagflow::fluid {

struct MultigridLevel {
  Grid g;             // only n (and the index helpers) are used
  StencilView coef;   // 7-point operator, columns as in operators.hpp
  RealView inv_diag;  // 1 / coef(., 0), 0 where the row is empty
  RealView x, b, scratch;
};

class PressureMultigrid {
 public:
  static constexpr int kCoarsestCells = 4;  // exact solve at <= 4 cells per side
  static constexpr double kJacobiWeight = 2.0 / 3.0;
  static constexpr double kCoarseCorrectionScale = 1.8;

  PressureMultigrid() = default;
  // Levels for a fine grid of n^3 cells (the fine level is the caller's).
  explicit PressureMultigrid(int n);

  // Builds the coarse operators from the fine one (after PressureOperator::prepare).
  void prepare(const StencilView& fine_coef, const RealView& fine_inv_diag);

  // z = M^-1 r: one V-cycle from z = 0.
  void apply(const RealView& r, const RealView& z) const;

  int levels() const { return int(levels_.size()); }
  int coarsest_cells() const { return coarsest_n_ * coarsest_n_ * coarsest_n_; }

 private:
  void cycle(int level, const RealView& b, const RealView& x) const;

  int fine_n_ = 0;
  StencilView fine_coef_;
  RealView fine_inv_diag_, fine_scratch_;
  std::vector<MultigridLevel> levels_;  // levels_[0] is the first coarse level
  int coarsest_n_ = 0;
  Kokkos::View<Real**, Kokkos::LayoutRight, MemSpace> coarsest_inverse_;
};

// The PressureMultigrid overloads of the preconditioner interface of
// solve_pcg (linear_solvers.hpp).
double precondition_first(const PressureMultigrid& M, const RealView& r, const RealView& z, const RealView& p);
void update_and_precondition(const PressureMultigrid& M, const RealView& x, const RealView& r, const RealView& z,
                             const RealView& p, const RealView& Ap, Real alpha, double target2, double& rr,
                             double& rz);

}  // namespace coagflow::fluid
