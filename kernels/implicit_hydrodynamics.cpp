#include "kernels/implicit_hydrodynamics.hpp"

namespace coagflow {

void ImplicitHydrodynamics::apply(const Particles& P, const NeighborList& nl, const LubricationLinks& links,
                                  const WallLubrication& wl, Real viscosity, Real dt, const VecView& in,
                                  const VecView& out) const {
  auto mass = P.mass;
  auto R = P.radius;
  auto offsets = nl.offsets;
  auto nbr = nl.neighbors;
  auto c = links.coefficient;
  auto nn = links.normal;
  auto clo = wl.lower;
  auto cup = wl.upper;
  Kokkos::parallel_for(
      "coagflow::implicit_apply", Kokkos::RangePolicy<ExecSpace>(0, P.n), KOKKOS_LAMBDA(int i) {
        const Vec3 pi = load3(in, i);
        Vec3 out_i = (mass(i) / dt + law::stokes_drag_coefficient(viscosity, R(i))) * pi;
        for (int k = offsets(i); k < offsets(i + 1); ++k) {
          if (c(k) == Real(0)) continue;
          const Vec3 n = load3(nn, k);
          out_i += (c(k) * coagflow::dot(n, pi - load3(in, nbr(k)))) * n;
        }
        out_i.y += (clo(i) + cup(i)) * pi.y;
        store3(out, i, out_i);
      });
}

Real ImplicitHydrodynamics::dot(const VecView& a, const VecView& b) const {
  Real s = 0;
  Kokkos::parallel_reduce(
      "coagflow::implicit_dot", Kokkos::RangePolicy<ExecSpace>(0, n_),
      KOKKOS_LAMBDA(int i, Real& acc) { acc += a(i, 0) * b(i, 0) + a(i, 1) * b(i, 1) + a(i, 2) * b(i, 2); }, s);
  return s;
}

void ImplicitHydrodynamics::precondition(const VecView& in, const VecView& out) const {
  auto D = block_inv_;
  Kokkos::parallel_for(
      "coagflow::implicit_precondition", Kokkos::RangePolicy<ExecSpace>(0, n_), KOKKOS_LAMBDA(int i) {
        const Real a = in(i, 0), b = in(i, 1), c = in(i, 2);
        out(i, 0) = D(i, 0) * a + D(i, 3) * b + D(i, 4) * c;
        out(i, 1) = D(i, 3) * a + D(i, 1) * b + D(i, 5) * c;
        out(i, 2) = D(i, 4) * a + D(i, 5) * b + D(i, 2) * c;
      });
}

ImplicitSolveResult ImplicitHydrodynamics::solve(const Particles& P, const NeighborList& nl,
                                                 const LubricationLinks& links, const WallLubrication& wl,
                                                 Real viscosity, const FlowAtParticles& flow, Real dt, Real tolerance,
                                                 int max_iterations) {
  auto x = P.x;
  auto v = P.v;
  auto om = P.omega;
  auto mass = P.mass;
  auto inertia = P.inertia;
  auto R = P.radius;
  auto F = P.force;
  auto T = P.torque;
  auto offsets = nl.offsets;
  auto c = links.coefficient;
  auto nn = links.normal;
  auto clo = wl.lower;
  auto cup = wl.upper;
  auto rhs = rhs_;
  auto D = block_inv_;
  const FlowAtParticles fl = flow;

  // Right-hand side, 3x3 block-diagonal preconditioner, and the rotation
  // update (diagonal: fluid torque only).
  Kokkos::parallel_for(
      "coagflow::implicit_setup", Kokkos::RangePolicy<ExecSpace>(0, P.n), KOKKOS_LAMBDA(int i) {
        const Real cd = law::stokes_drag_coefficient(viscosity, R(i));
        const Real m_dt = mass(i) / dt;
        const Vec3 uf = fl.velocity(i, x(i, 1));
        store3(rhs, i, m_dt * load3(v, i) + load3(F, i) + cd * uf);
        Real Axx = m_dt + cd, Ayy = Axx, Azz = Axx, Axy = 0, Axz = 0, Ayz = 0;
        for (int k = offsets(i); k < offsets(i + 1); ++k) {
          if (c(k) == Real(0)) continue;
          const Vec3 n = load3(nn, k);
          Axx += c(k) * n.x * n.x; Ayy += c(k) * n.y * n.y; Azz += c(k) * n.z * n.z;
          Axy += c(k) * n.x * n.y; Axz += c(k) * n.x * n.z; Ayz += c(k) * n.y * n.z;
        }
        Ayy += clo(i) + cup(i);
        // Inverse of the symmetric 3x3 block by its adjugate.
        const Real cxx = Ayy * Azz - Ayz * Ayz, cyy = Axx * Azz - Axz * Axz, czz = Axx * Ayy - Axy * Axy;
        const Real cxy = Axz * Ayz - Axy * Azz, cxz = Axy * Ayz - Axz * Ayy, cyz = Axy * Axz - Axx * Ayz;
        const Real inv_det = Real(1) / (Axx * cxx + Axy * cxy + Axz * cxz);
        D(i, 0) = cxx * inv_det; D(i, 1) = cyy * inv_det; D(i, 2) = czz * inv_det;
        D(i, 3) = cxy * inv_det; D(i, 4) = cxz * inv_det; D(i, 5) = cyz * inv_det;
        // Rotation: (I/dt + c_r) Omega = I Omega/dt + M + c_r omega_f/2.
        const Real cr = law::rotational_drag_coefficient(viscosity, R(i));
        const Real I_dt = inertia(i) / dt;
        const Vec3 Om = (Real(1) / (I_dt + cr)) * (I_dt * load3(om, i) + load3(T, i) + (Real(0.5) * cr) * fl.vort(i));
        store3(om, i, Om);
      });

  // Preconditioned conjugate gradients, warm-started from the old velocity.
  ImplicitSolveResult res;
  apply(P, nl, links, wl, viscosity, dt, v, Ap_);
  auto r = r_, z = z_, p = p_, Ap = Ap_;
  Kokkos::parallel_for(
      "coagflow::implicit_residual", Kokkos::RangePolicy<ExecSpace>(0, P.n), KOKKOS_LAMBDA(int i) {
        for (int d = 0; d < 3; ++d) r(i, d) = rhs(i, d) - Ap(i, d);
      });
  const Real bnorm2 = dot(rhs, rhs);
  const Real tol2 = tolerance * tolerance * (bnorm2 > 0 ? bnorm2 : Real(1));
  Real rr = dot(r, r);
  precondition(r, z);
  Kokkos::deep_copy(p, z);
  Real rz = dot(r, z);
  int it = 0;
  while (rr > tol2 && it < max_iterations) {
    apply(P, nl, links, wl, viscosity, dt, p, Ap);
    const Real alpha = rz / dot(p, Ap);
    Kokkos::parallel_for(
        "coagflow::implicit_update", Kokkos::RangePolicy<ExecSpace>(0, P.n), KOKKOS_LAMBDA(int i) {
          for (int d = 0; d < 3; ++d) {
            v(i, d) += alpha * p(i, d);
            r(i, d) -= alpha * Ap(i, d);
          }
        });
    rr = dot(r, r);
    precondition(r, z);
    const Real rz_new = dot(r, z);
    const Real beta = rz_new / rz;
    rz = rz_new;
    Kokkos::parallel_for(
        "coagflow::implicit_direction", Kokkos::RangePolicy<ExecSpace>(0, P.n), KOKKOS_LAMBDA(int i) {
          for (int d = 0; d < 3; ++d) p(i, d) = z(i, d) + beta * p(i, d);
        });
    ++it;
  }
  res.iterations = it;
  res.relative_residual = bnorm2 > 0 ? math::sqrt(rr / bnorm2) : Real(0);
  return res;
}

}  // namespace coagflow
