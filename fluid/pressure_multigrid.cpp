#include "fluid/pressure_multigrid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace coagflow::fluid {

namespace detail {

// The aggregate of coarse index I along an axis of n fine cells: 2I .. last.
KOKKOS_INLINE_FUNCTION int last_child(int I, int n_fine) { return 2 * I + 1 < n_fine ? 2 * I + 1 : 2 * I; }

// x = w D^-1 b: the first Jacobi sweep from x = 0.
void jacobi_first_sweep(const RealView& inv_diag, const RealView& b, const RealView& x, Real w) {
  Kokkos::parallel_for(
      "coagflow::fluid_mg_first_sweep", Kokkos::RangePolicy<ExecSpace>(0, int(x.extent(0))),
      KOKKOS_LAMBDA(int i) { x(i) = w * inv_diag(i) * b(i); });
}

// out = in + w D^-1 (b - A in).
void jacobi_sweep(const Grid& g, const StencilView& coef, const RealView& inv_diag, const RealView& b,
                  const RealView& in, const RealView& out, Real w) {
  Kokkos::parallel_for(
      "coagflow::fluid_mg_sweep", Kokkos::RangePolicy<ExecSpace>(0, int(in.extent(0))), KOKKOS_LAMBDA(int i) {
        out(i) = in(i) + w * inv_diag(i) * (b(i) - stencil_row(g, coef, g.n, i, in));
      });
}

// b_c(C) = sum over the fine cells f of aggregate C of (b - A x)(f) (= P^T r).
void restrict_residual(const Grid& gf, const StencilView& coef, const RealView& b, const RealView& x, const Grid& gc,
                       const RealView& b_coarse) {
  Kokkos::parallel_for(
      "coagflow::fluid_mg_restrict", Kokkos::RangePolicy<ExecSpace>(0, gc.cells()), KOKKOS_LAMBDA(int c) {
        int I, J, K;
        gc.decode_cell(c, I, J, K);
        Real sum = 0;
        for (int i = 2 * I; i <= last_child(I, gf.n); ++i)
          for (int j = 2 * J; j <= last_child(J, gf.n); ++j)
            for (int k = 2 * K; k <= last_child(K, gf.n); ++k) {
              const int f = (i * gf.n + j) * gf.n + k;
              sum += b(f) - stencil_row(gf, coef, gf.n, f, x);
            }
        b_coarse(c) = sum;
      });
}

// x(f) += s x_c(aggregate of f) (= x + s P x_c).
void correct(const Grid& gf, const Grid& gc, const RealView& x_coarse, const RealView& x, Real s) {
  Kokkos::parallel_for(
      "coagflow::fluid_mg_correct", Kokkos::RangePolicy<ExecSpace>(0, gf.cells()), KOKKOS_LAMBDA(int f) {
        int i, j, k;
        gf.decode_cell(f, i, j, k);
        x(f) += s * x_coarse((i / 2 * gc.n + j / 2) * gc.n + k / 2);
      });
}

// P^T A P for piecewise-constant P: the coupling across each face of an
// aggregate is the sum of the fine couplings across it (couplings inside an
// aggregate cancel because the rows sum to zero); the diagonal is their sum.
void coarse_operator(const Grid& gf, const StencilView& fine, const Grid& gc, const StencilView& coarse,
                     const RealView& inv_diag) {
  Kokkos::parallel_for(
      "coagflow::fluid_mg_coarse_operator", Kokkos::RangePolicy<ExecSpace>(0, gc.cells()), KOKKOS_LAMBDA(int c) {
        int I, J, K;
        gc.decode_cell(c, I, J, K);
        const int lo[3] = {2 * I, 2 * J, 2 * K};
        const int hi[3] = {last_child(I, gf.n), last_child(J, gf.n), last_child(K, gf.n)};
        Real cpl[6] = {0, 0, 0, 0, 0, 0};
        for (int i = lo[0]; i <= hi[0]; ++i)
          for (int j = lo[1]; j <= hi[1]; ++j)
            for (int k = lo[2]; k <= hi[2]; ++k) {
              const int f = (i * gf.n + j) * gf.n + k;
              const int at[3] = {i, j, k};
              for (int axis = 0; axis < 3; ++axis) {
                if (at[axis] == lo[axis]) cpl[2 * axis] += fine(f, 1 + 2 * axis);          // the "-" face
                if (at[axis] == hi[axis]) cpl[2 * axis + 1] += fine(f, 2 + 2 * axis);      // the "+" face
              }
            }
        Real d = 0;
        for (int m = 0; m < 6; ++m) {
          coarse(c, 1 + m) = cpl[m];
          d += cpl[m];
        }
        coarse(c, 0) = d;
        inv_diag(c) = d > 0 ? Real(1) / d : Real(0);
      });
}

// x = A_inv b on the coarsest level.
void dense_solve(const Kokkos::View<Real**, Kokkos::LayoutRight, MemSpace>& inverse, const RealView& b,
                 const RealView& x) {
  const int m = int(b.extent(0));
  Kokkos::parallel_for(
      "coagflow::fluid_mg_coarsest_solve", Kokkos::RangePolicy<ExecSpace>(0, m), KOKKOS_LAMBDA(int i) {
        Real s = 0;
        for (int j = 0; j < m; ++j) s += inverse(i, j) * b(j);
        x(i) = s;
      });
}

}  // namespace detail

namespace {
// Inverse of a small dense SPD matrix (row-major, m x m) by Cholesky,
// A = L L^T, then A^-1 = L^-T L^-1 column by column. Host only, m <= 64.
std::vector<double> spd_inverse(std::vector<double> a, int m) {
  for (int j = 0; j < m; ++j) {
    double d = a[size_t(j) * m + j];
    for (int k = 0; k < j; ++k) d -= a[size_t(j) * m + k] * a[size_t(j) * m + k];
    if (!(d > 0)) throw std::runtime_error("coagflow::fluid: coarsest multigrid operator is not positive definite");
    const double ljj = std::sqrt(d);
    a[size_t(j) * m + j] = ljj;
    for (int i = j + 1; i < m; ++i) {
      double s = a[size_t(i) * m + j];
      for (int k = 0; k < j; ++k) s -= a[size_t(i) * m + k] * a[size_t(j) * m + k];
      a[size_t(i) * m + j] = s / ljj;
    }
  }
  std::vector<double> inv(size_t(m) * m, 0.0), y(static_cast<size_t>(m), 0.0);
  for (int c = 0; c < m; ++c) {
    for (int i = 0; i < m; ++i) {  // L y = e_c
      double s = i == c ? 1.0 : 0.0;
      for (int k = 0; k < i; ++k) s -= a[size_t(i) * m + k] * y[size_t(k)];
      y[size_t(i)] = s / a[size_t(i) * m + i];
    }
    for (int i = m - 1; i >= 0; --i) {  // L^T x = y
      double s = y[size_t(i)];
      for (int k = i + 1; k < m; ++k) s -= a[size_t(k) * m + i] * inv[size_t(k) * m + c];
      inv[size_t(i) * m + c] = s / a[size_t(i) * m + i];
    }
  }
  return inv;
}
}  // namespace

PressureMultigrid::PressureMultigrid(int n) : fine_n_(n) {
  if (n <= kCoarsestCells)
    throw std::invalid_argument("coagflow::fluid: multigrid needs more than " + std::to_string(kCoarsestCells) +
                                " cells per side, got " + std::to_string(n));
  fine_scratch_ = RealView("coagflow::fluid_mg_scratch", n * n * n);
  int m = n;
  while (m > kCoarsestCells) {
    m = (m + 1) / 2;
    MultigridLevel L;
    L.g.n = m;
    const int cells = m * m * m;
    L.coef = StencilView("coagflow::fluid_mg_coef", cells);
    L.inv_diag = RealView("coagflow::fluid_mg_inv_diag", cells);
    L.x = RealView("coagflow::fluid_mg_x", cells);
    L.b = RealView("coagflow::fluid_mg_b", cells);
    L.scratch = RealView("coagflow::fluid_mg_scratch", cells);
    levels_.push_back(L);
  }
  coarsest_n_ = m;
  coarsest_inverse_ = Kokkos::View<Real**, Kokkos::LayoutRight, MemSpace>("coagflow::fluid_mg_coarsest_inverse",
                                                                         m * m * m, m * m * m);
}

void PressureMultigrid::prepare(const StencilView& fine_coef, const RealView& fine_inv_diag) {
  fine_coef_ = fine_coef;
  fine_inv_diag_ = fine_inv_diag;
  Grid gf;
  gf.n = fine_n_;
  StencilView coef = fine_coef;
  for (auto& L : levels_) {
    detail::coarse_operator(gf, coef, L.g, L.coef, L.inv_diag);
    gf = L.g;
    coef = L.coef;
  }
  // The coarsest operator as a dense matrix, singular with the constants as
  // its null space; adding s 11^T / m pins that mode (A + s 11^T/m is SPD and
  // its inverse maps a mean-free b to the mean-free solution).
  const MultigridLevel& C = levels_.back();
  const int m = C.g.cells();
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), C.coef);
  std::vector<double> A(size_t(m) * m, 0.0);
  double diag_max = 0;
  for (int c = 0; c < m; ++c) {
    int i, j, k;
    C.g.decode_cell(c, i, j, k);
    int nb[6];
    C.g.neighbours(i, j, k, C.g.n, nb);
    A[size_t(c) * m + c] += double(h(c, 0));
    for (int q = 0; q < 6; ++q) A[size_t(c) * m + nb[q]] -= double(h(c, 1 + q));
    diag_max = std::max(diag_max, double(h(c, 0)));
  }
  const double pin = (diag_max > 0 ? diag_max : 1.0) / m;
  for (double& a : A) a += pin;
  const std::vector<double> inv = spd_inverse(A, m);
  auto hinv = Kokkos::create_mirror_view(coarsest_inverse_);
  for (int r = 0; r < m; ++r)
    for (int c = 0; c < m; ++c) hinv(r, c) = Real(inv[size_t(r) * m + c]);
  Kokkos::deep_copy(coarsest_inverse_, hinv);
}

void PressureMultigrid::apply(const RealView& r, const RealView& z) const {
  // The fine level's sweeps alternate between the scratch array and z so
  // that the last one lands in z (see cycle()).
  Grid gf;
  gf.n = fine_n_;
  const Real w = Real(kJacobiWeight);
  detail::jacobi_first_sweep(fine_inv_diag_, r, fine_scratch_, w);
  detail::jacobi_sweep(gf, fine_coef_, fine_inv_diag_, r, fine_scratch_, z, w);
  const MultigridLevel& L = levels_.front();
  detail::restrict_residual(gf, fine_coef_, r, z, L.g, L.b);
  cycle(0, L.b, L.x);
  detail::correct(gf, L.g, L.x, z, Real(kCoarseCorrectionScale));
  detail::jacobi_sweep(gf, fine_coef_, fine_inv_diag_, r, z, fine_scratch_, w);
  detail::jacobi_sweep(gf, fine_coef_, fine_inv_diag_, r, fine_scratch_, z, w);
}

// x = V-cycle(b) on coarse level `level` (x's previous contents unused).
void PressureMultigrid::cycle(int level, const RealView& b, const RealView& x) const {
  const MultigridLevel& L = levels_[size_t(level)];
  if (level + 1 == int(levels_.size())) {
    detail::dense_solve(coarsest_inverse_, b, x);
    return;
  }
  const Real w = Real(kJacobiWeight);
  detail::jacobi_first_sweep(L.inv_diag, b, L.scratch, w);
  detail::jacobi_sweep(L.g, L.coef, L.inv_diag, b, L.scratch, x, w);
  const MultigridLevel& C = levels_[size_t(level) + 1];
  detail::restrict_residual(L.g, L.coef, b, x, C.g, C.b);
  cycle(level + 1, C.b, C.x);
  detail::correct(L.g, C.g, C.x, x, Real(kCoarseCorrectionScale));
  detail::jacobi_sweep(L.g, L.coef, L.inv_diag, b, x, L.scratch, w);
  detail::jacobi_sweep(L.g, L.coef, L.inv_diag, b, L.scratch, x, w);
}

double precondition_first(const PressureMultigrid& M, const RealView& r, const RealView& z, const RealView& p) {
  M.apply(r, z);
  double rz = 0;
  Kokkos::parallel_reduce(
      "coagflow::fluid_mg_first_direction", Kokkos::RangePolicy<ExecSpace>(0, int(r.extent(0))),
      KOKKOS_LAMBDA(int i, double& acc) {
        p(i) = z(i);
        acc += double(r(i)) * double(z(i));
      },
      rz);
  return rz;
}

void update_and_precondition(const PressureMultigrid& M, const RealView& x, const RealView& r, const RealView& z,
                             const RealView& p, const RealView& Ap, Real alpha, double target2, double& rr,
                             double& rz) {
  rr = 0;
  Kokkos::parallel_reduce(
      "coagflow::fluid_cg_update", Kokkos::RangePolicy<ExecSpace>(0, int(x.extent(0))),
      KOKKOS_LAMBDA(int i, double& acc) {
        x(i) += alpha * p(i);
        r(i) -= alpha * Ap(i);
        acc += double(r(i)) * double(r(i));
      },
      rr);
  rz = 0;
  if (rr <= target2) return;  // converged: no new direction needed
  M.apply(r, z);
  rz = dot(r, z);
}

}  // namespace coagflow::fluid
