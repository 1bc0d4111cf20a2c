#include "kernels/implicit_hydrodynamics.hpp"

#include "core/conjugate_gradients.hpp"

#include <limits>
#include <utility>

#include "core/kokkos_compat.hpp"
#include "core/layout.hpp"

namespace coagflow {

namespace {

// z = D r with D the inverse of the symmetric 3x3 diagonal block.
template <class Blocks>
KOKKOS_INLINE_FUNCTION Vec3 block_solve(const Blocks& D, int i, Vec3 r) {
  return Vec3(D(i, 0) * r.x + D(i, 3) * r.y + D(i, 4) * r.z, D(i, 3) * r.x + D(i, 1) * r.y + D(i, 5) * r.z,
              D(i, 4) * r.x + D(i, 5) * r.y + D(i, 2) * r.z);
}

}  // namespace

ResistanceOperator ImplicitHydrodynamics::make_operator(const Particles& P, const NeighborList& nl,
                                                        const LubricationLinks& links, const WallLubrication& wl,
                                                        Real viscosity, Real dt) {
  ResistanceOperator A;
  A.mass = P.mass;
  A.radius = P.radius;
  A.offsets = nl.offsets;
  A.neighbors = nl.neighbors;
  A.c = links.coefficient;
  A.n = links.normal;
  A.c_lower = wl.lower;
  A.c_upper = wl.upper;
  A.viscosity = viscosity;
  A.dt = dt;
  return A;
}

void ImplicitHydrodynamics::apply(const Particles& P, const NeighborList& nl, const LubricationLinks& links,
                                  const WallLubrication& wl, Real viscosity, Real dt, const VecView& in,
                                  const VecView& out) const {
  const ResistanceOperator A = make_operator(P, nl, links, wl, viscosity, dt);
  Kokkos::parallel_for(
      "coagflow::implicit_apply", Kokkos::RangePolicy<ExecSpace>(0, P.n),
      KOKKOS_LAMBDA(int i) { store3(out, i, A.row(i, in)); });
}

namespace {

// A particle's setup, one law for both paths of ImplicitSetup: the diagonal
// block A_ii = (m/dt + c_d) I + sum_j c_ij n n^T + c_w y y^T is built by the
// caller (links in the caller's order), inverted here by its adjugate (SPD:
// m/dt > 0 plus positive semi-definite links).
struct Block3 {
  Real xx, yy, zz, xy, xz, yz;
};
KOKKOS_FORCEINLINE_FUNCTION Block3 inverse_of_spd(const Block3& A) {
  const Real cxx = A.yy * A.zz - A.yz * A.yz, cyy = A.xx * A.zz - A.xz * A.xz, czz = A.xx * A.yy - A.xy * A.xy;
  const Real cxy = A.xz * A.yz - A.xy * A.zz, cxz = A.xy * A.yz - A.xz * A.yy, cyz = A.xy * A.xz - A.xx * A.yz;
  const Real inv_det = Real(1) / (A.xx * cxx + A.xy * cxy + A.xz * cxz);
  return Block3{cxx * inv_det, cyy * inv_det, czz * inv_det, cxy * inv_det, cxz * inv_det, cyz * inv_det};
}
// b = m v/dt + F + c_d u_fluid.
KOKKOS_FORCEINLINE_FUNCTION Vec3 translation_rhs(Real m_dt, const Vec3& v, const Vec3& F, Real cd, const Vec3& u) {
  return m_dt * v + F + cd * u;
}
// Rotation, diagonal (fluid torque only): (I/dt + c_r) Omega = I Omega/dt + M + c_r omega_f/2.
KOKKOS_FORCEINLINE_FUNCTION Vec3 rotation_update(Real I_dt, Real cr, const Vec3& om, const Vec3& T, const Vec3& w) {
  return (Real(1) / (I_dt + cr)) * (I_dt * om + T + (Real(0.5) * cr) * w);
}

// setup's lanes: a block of particles without pair links under the prescribed
// shear, in one vector loop (restrict parameters from the block's first
// particle; see quiet_lanes in kernels/step_kernels.hpp). bb: each lane's b.b.
template <int Lanes>
KOKKOS_INLINE_FUNCTION void setup_lanes(const Real* __restrict__ mass, const Real* __restrict__ radius,
                                        const Real* __restrict__ inertia, const PosReal* __restrict__ x,
                                        const Real* __restrict__ v, Real* __restrict__ om,
                                        const Real* __restrict__ F, const Real* __restrict__ T,
                                        const Real* __restrict__ c_lower, const Real* __restrict__ c_upper,
                                        Real* __restrict__ rhs, Real* __restrict__ D, Real viscosity, Real dt,
                                        Real G, double* __restrict__ bb) {
  for (int c = 0; c < Lanes; ++c) {
    const int r = 3 * c;
    const Real Ri = radius[c];
    const Real cd = law::stokes_drag_coefficient(viscosity, Ri);
    const Real m_dt = mass[c] / dt;
    const Vec3 b = translation_rhs(m_dt, Vec3(v[r], v[r + 1], v[r + 2]), Vec3(F[r], F[r + 1], F[r + 2]), cd,
                                   FlowAtParticles::shear_velocity(G, x[r + 1]));
    rhs[r] = b.x; rhs[r + 1] = b.y; rhs[r + 2] = b.z;
    bb[c] = double(dot(b, b));
    Block3 A{m_dt + cd, m_dt + cd, m_dt + cd, 0, 0, 0};
    A.yy += c_lower[c] + c_upper[c];
    const Block3 Di = inverse_of_spd(A);
    Real* const d = D + 6 * c;
    d[0] = Di.xx; d[1] = Di.yy; d[2] = Di.zz; d[3] = Di.xy; d[4] = Di.xz; d[5] = Di.yz;
    const Real cr = law::rotational_drag_coefficient(viscosity, Ri);
    const Vec3 w = rotation_update(inertia[c] / dt, cr, Vec3(om[r], om[r + 1], om[r + 2]),
                                   Vec3(T[r], T[r + 1], T[r + 2]), FlowAtParticles::shear_vorticity(G));
    om[r] = w.x; om[r + 1] = w.y; om[r + 2] = w.z;
  }
}

struct SetupSums {
  int links = 0;
  double bb = 0;
};

// Right-hand side, the inverse diagonal blocks and the rotation update, in
// blocks of kParticleBlock particles: in the host layout a whole block without
// pair links under the prescribed flow takes setup_lanes, any other one
// particle at a time, with the same arithmetic (adding a zero link changes
// no bit) and b.b summed in the same order.
struct ImplicitSetup {
  using value_type = SetupSums;
  static constexpr int kBlock = kParticleBlock;
  ResistanceOperator A;
  PosView x;
  VecView v, om, F, T, rhs;
  RealView inertia;
  Kokkos::View<Real* [6], Kokkos::LayoutRight, MemSpace> D;
  FlowAtParticles flow;
  int n = 0;
  bool vector_lanes = true;

  int call_count() const { return (n + kBlock - 1) / kBlock; }

  KOKKOS_INLINE_FUNCTION void init(SetupSums& s) const { s = SetupSums(); }
  KOKKOS_INLINE_FUNCTION void join(COAGFLOW_JOIN_VOLATILE SetupSums& dst,
                                   const COAGFLOW_JOIN_VOLATILE SetupSums& src) const {
    dst.links += src.links;
    dst.bb += src.bb;
  }

  KOKKOS_INLINE_FUNCTION void operator()(int call, SetupSums& s) const {
    const int i0 = call * kBlock, i1 = math::min(i0 + kBlock, n);
    if (kBlock > 1 && i1 - i0 == kBlock && vector_lanes && flow.prescribed && unlinked(i0, i1)) {
      double bb[kBlock];
      setup_lanes<kBlock>(A.mass.data() + i0, A.radius.data() + i0, inertia.data() + i0, row3(x, i0), row3(v, i0),
                          row3(om, i0), row3(F, i0), row3(T, i0), A.c_lower.data() + i0, A.c_upper.data() + i0,
                          row3(rhs, i0), D.data() + 6 * static_cast<std::size_t>(i0), A.viscosity, A.dt,
                          flow.shear_rate, bb);
      for (int c = 0; c < kBlock; ++c) s.bb += bb[c];
      return;
    }
    for (int i = i0; i < i1; ++i) particle(i, s);
  }

  // No pair link in the rows of i0 .. i1 - 1 (one run of entries).
  KOKKOS_INLINE_FUNCTION bool unlinked(int i0, int i1) const {
    int none = 1;
    for (int k = A.offsets(i0), k1 = A.offsets(i1); k < k1; ++k) none &= A.c(k) == Real(0);
    return none != 0;
  }

  KOKKOS_INLINE_FUNCTION void particle(int i, SetupSums& s) const {
    const Real Ri = A.radius(i);
    const Real cd = law::stokes_drag_coefficient(A.viscosity, Ri);
    const Real m_dt = A.mass(i) / A.dt;
    const Vec3 b = translation_rhs(m_dt, load3(v, i), load3(F, i), cd, flow.velocity(i, x(i, 1)));
    store3(rhs, i, b);
    s.bb += double(dot(b, b));
    Block3 Ai{m_dt + cd, m_dt + cd, m_dt + cd, 0, 0, 0};
    for (int k = A.offsets(i); k < A.offsets(i + 1); ++k) {
      const Real c = A.c(k);
      if (c == Real(0)) continue;
      ++s.links;
      const Vec3 nk = load3(A.n, k);
      Ai.xx += c * nk.x * nk.x; Ai.yy += c * nk.y * nk.y; Ai.zz += c * nk.z * nk.z;
      Ai.xy += c * nk.x * nk.y; Ai.xz += c * nk.x * nk.z; Ai.yz += c * nk.y * nk.z;
    }
    Ai.yy += A.c_lower(i) + A.c_upper(i);
    const Block3 Di = inverse_of_spd(Ai);
    D(i, 0) = Di.xx; D(i, 1) = Di.yy; D(i, 2) = Di.zz;
    D(i, 3) = Di.xy; D(i, 4) = Di.xz; D(i, 5) = Di.yz;
    const Real cr = law::rotational_drag_coefficient(A.viscosity, Ri);
    store3(om, i, rotation_update(inertia(i) / A.dt, cr, load3(om, i), load3(T, i), flow.vort(i)));
  }
};

}  // namespace

// Right-hand side, the inverse diagonal blocks, and the rotation update
// (diagonal: fluid torque only). Returns the number of active pair links.
int ImplicitHydrodynamics::setup(const Particles& P, const ResistanceOperator& A, const FlowAtParticles& flow,
                                 double& bnorm2) {
  ImplicitSetup f;
  f.A = A;
  f.x = P.x; f.v = P.v; f.om = P.omega; f.F = P.force; f.T = P.torque; f.rhs = rhs_;
  f.inertia = P.inertia;
  f.D = block_inv_;
  f.flow = flow;
  f.n = P.n;
  f.vector_lanes = vector_lanes;
  SetupSums sums;
  Kokkos::parallel_reduce("coagflow::implicit_setup", Kokkos::RangePolicy<ExecSpace>(0, f.call_count()), f, sums);
  bnorm2 = sums.bb;
  return sums.links;
}

// Without pair links A is block diagonal and D is its exact inverse.
void ImplicitHydrodynamics::solve_block_diagonal(const Particles& P) {
  auto v = P.v;
  auto rhs = rhs_;
  auto D = block_inv_;
  Kokkos::parallel_for(
      "coagflow::implicit_block_solve", Kokkos::RangePolicy<ExecSpace>(0, P.n),
      KOKKOS_LAMBDA(int i) { store3(v, i, block_solve(D, i, load3(rhs, i))); });
}

// r = b - A v, z = D r, p = z; returns r.r and r.z.
void ImplicitHydrodynamics::initial_residual(const ResistanceOperator& A, const VecView& v, double& rr, double& rz) {
  auto rhs = rhs_;
  auto r = r_, z = z_, p = p_;
  auto D = block_inv_;
  double s_rr = 0, s_rz = 0;
  Kokkos::parallel_reduce(
      "coagflow::implicit_residual", Kokkos::RangePolicy<ExecSpace>(0, n_),
      KOKKOS_LAMBDA(int i, double& a, double& b) {
        const Vec3 ri = load3(rhs, i) - A.row(i, v);
        const Vec3 zi = block_solve(D, i, ri);
        store3(r, i, ri);
        store3(z, i, zi);
        store3(p, i, zi);
        a += double(dot(ri, ri));
        b += double(dot(ri, zi));
      },
      Kokkos::Sum<double>(s_rr), Kokkos::Sum<double>(s_rz));
  rr = s_rr;
  rz = s_rz;
}

// v += alpha p, r -= alpha Ap, z = D r; returns r.r and r.z.
void ImplicitHydrodynamics::update(const VecView& v, Real alpha, double& rr, double& rz) {
  auto r = r_, z = z_, p = p_, Ap = Ap_;
  auto D = block_inv_;
  double s_rr = 0, s_rz = 0;
  Kokkos::parallel_reduce(
      "coagflow::implicit_update", Kokkos::RangePolicy<ExecSpace>(0, n_),
      KOKKOS_LAMBDA(int i, double& a, double& b) {
        store3(v, i, load3(v, i) + alpha * load3(p, i));
        const Vec3 ri = load3(r, i) - alpha * load3(Ap, i);
        const Vec3 zi = block_solve(D, i, ri);
        store3(r, i, ri);
        store3(z, i, zi);
        a += double(dot(ri, ri));
        b += double(dot(ri, zi));
      },
      Kokkos::Sum<double>(s_rr), Kokkos::Sum<double>(s_rz));
  rr = s_rr;
  rz = s_rz;
}

// p = z + beta p, Ap = A p; returns p.Ap. The new p goes to a second buffer
// (its neighbours' old values are still being read), then the two swap. The
// first iteration passes beta = 0: p = z + 0 z = z, as initial_residual left it.
double ImplicitHydrodynamics::new_direction_apply_and_dot(const ResistanceOperator& A, Real beta) {
  const NextDirection d{z_, p_, beta};
  auto p_new = p_next_, Ap = Ap_;
  double pAp = 0;
  Kokkos::parallel_reduce(
      "coagflow::implicit_direction_apply_dot", Kokkos::RangePolicy<ExecSpace>(0, n_),
      KOKKOS_LAMBDA(int i, double& acc) {
        const Vec3 pi = d(i);
        store3(p_new, i, pi);
        const Vec3 q = A.row(i, d);
        store3(Ap, i, q);
        acc += double(dot(pi, q));
      },
      pAp);
  std::swap(p_, p_next_);
  return pAp;
}

ImplicitSolveResult ImplicitHydrodynamics::solve(const Particles& P, const NeighborList& nl,
                                                 const LubricationLinks& links, const WallLubrication& wl,
                                                 Real viscosity, const FlowAtParticles& flow, Real dt, Real tolerance,
                                                 int max_iterations) {
  const ResistanceOperator A = make_operator(P, nl, links, wl, viscosity, dt);
  ImplicitSolveResult res;
  double bnorm2 = 0;
  res.links = setup(P, A, flow, bnorm2);
  if (res.links == 0 || bnorm2 == 0.0) {
    // Block diagonal (or b = 0, whose solution is v = 0 = D b): exact in one kernel.
    solve_block_diagonal(P);
    return res;
  }

  // Preconditioned conjugate gradients (core/conjugate_gradients.hpp),
  // warm-started from the old velocity (which the system moves only a little
  // per step). Two kernels per iteration, each fused with its reductions:
  // (p = z + beta p, A p, p.Ap), then (v, r, z = D r, r.r, r.z).
  const Real tol = math::max(tolerance, Real(16) * std::numeric_limits<Real>::epsilon());
  const double tol2 = double(tol) * double(tol) * bnorm2;
  auto v = P.v;
  double rr = 0, rz = 0;
  initial_residual(A, v, rr, rz);
  struct Kernels {  // the recurrence's two kernels (core/conjugate_gradients.hpp)
    ImplicitHydrodynamics& solver;
    const ResistanceOperator& A;
    const VecView& v;
    double direction_apply_dot(double beta, bool) { return solver.new_direction_apply_and_dot(A, Real(beta)); }
    void update(double alpha, double& rr_new, double& rz_new) { solver.update(v, Real(alpha), rr_new, rz_new); }
  } kernels{*this, A, v};
  const ConjugateGradientOutcome cg =
      conjugate_gradients(kernels, rr, rz, [&](double rr_now) { return rr_now <= tol2; }, max_iterations);
  rr = cg.rr;
  res.iterations = cg.iterations;
  res.relative_residual = Real(std::sqrt(rr / bnorm2));
  res.converged = rr <= tol2;
  return res;
}

}  // namespace coagflow
