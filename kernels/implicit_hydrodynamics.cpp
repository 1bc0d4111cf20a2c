#include "kernels/implicit_hydrodynamics.hpp"

#include <limits>
#include <utility>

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

// Right-hand side, the inverse diagonal blocks, and the rotation update
// (diagonal: fluid torque only). Returns the number of active pair links.
int ImplicitHydrodynamics::setup(const Particles& P, const ResistanceOperator& A, const FlowAtParticles& flow,
                                 double& bnorm2) {
  auto x = P.x;
  auto v = P.v;
  auto om = P.omega;
  auto inertia = P.inertia;
  auto F = P.force;
  auto T = P.torque;
  auto rhs = rhs_;
  auto D = block_inv_;
  const FlowAtParticles fl = flow;
  int links = 0;
  double b2 = 0;
  Kokkos::parallel_reduce(
      "coagflow::implicit_setup", Kokkos::RangePolicy<ExecSpace>(0, P.n),
      KOKKOS_LAMBDA(int i, int& nlinks, double& bb) {
        const Real Ri = A.radius(i);
        const Real cd = law::stokes_drag_coefficient(A.viscosity, Ri);
        const Real m_dt = A.mass(i) / A.dt;
        const Vec3 b = m_dt * load3(v, i) + load3(F, i) + cd * fl.velocity(i, x(i, 1));
        store3(rhs, i, b);
        bb += double(dot(b, b));
        Real Axx = m_dt + cd, Ayy = Axx, Azz = Axx, Axy = 0, Axz = 0, Ayz = 0;
        for (int k = A.offsets(i); k < A.offsets(i + 1); ++k) {
          const Real c = A.c(k);
          if (c == Real(0)) continue;
          ++nlinks;
          const Vec3 n = load3(A.n, k);
          Axx += c * n.x * n.x; Ayy += c * n.y * n.y; Azz += c * n.z * n.z;
          Axy += c * n.x * n.y; Axz += c * n.x * n.z; Ayz += c * n.y * n.z;
        }
        Ayy += A.c_lower(i) + A.c_upper(i);
        // Inverse of the symmetric 3x3 block by its adjugate (the block is
        // SPD: m/dt > 0 plus positive semi-definite links).
        const Real cxx = Ayy * Azz - Ayz * Ayz, cyy = Axx * Azz - Axz * Axz, czz = Axx * Ayy - Axy * Axy;
        const Real cxy = Axz * Ayz - Axy * Azz, cxz = Axy * Ayz - Axz * Ayy, cyz = Axy * Axz - Axx * Ayz;
        const Real inv_det = Real(1) / (Axx * cxx + Axy * cxy + Axz * cxz);
        D(i, 0) = cxx * inv_det; D(i, 1) = cyy * inv_det; D(i, 2) = czz * inv_det;
        D(i, 3) = cxy * inv_det; D(i, 4) = cxz * inv_det; D(i, 5) = cyz * inv_det;
        // Rotation: (I/dt + c_r) Omega = I Omega/dt + M + c_r omega_f/2.
        const Real cr = law::rotational_drag_coefficient(A.viscosity, Ri);
        const Real I_dt = inertia(i) / A.dt;
        store3(om, i, (Real(1) / (I_dt + cr)) * (I_dt * load3(om, i) + load3(T, i) + (Real(0.5) * cr) * fl.vort(i)));
      },
      Kokkos::Sum<int>(links), Kokkos::Sum<double>(b2));
  bnorm2 = b2;
  return links;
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

  // Preconditioned conjugate gradients, warm-started from the old velocity
  // (which the system moves only a little per step). Two kernels per
  // iteration, each fused with its reductions: (p = z + beta p, A p, p.Ap),
  // then (v, r, z = D r, r.r, r.z).
  const Real tol = math::max(tolerance, Real(16) * std::numeric_limits<Real>::epsilon());
  const double tol2 = double(tol) * double(tol) * bnorm2;
  auto v = P.v;
  double rr = 0, rz = 0;
  initial_residual(A, v, rr, rz);
  int it = 0;
  double rz_old = 0;
  while (rr > tol2 && it < max_iterations) {
    const double pAp = new_direction_apply_and_dot(A, it == 0 ? Real(0) : Real(rz / rz_old));
    if (!(pAp > 0.0)) break;  // only at round-off level: A is SPD
    const double alpha = rz / pAp;
    rz_old = rz;
    update(v, Real(alpha), rr, rz);
    ++it;
  }
  res.iterations = it;
  res.relative_residual = Real(std::sqrt(rr / bnorm2));
  res.converged = rr <= tol2;
  return res;
}

}  // namespace coagflow
