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

ResistanceOperator ImplicitHydrodynamics::make_coupled_operator(const Particles& P, const NeighborList& nl,
                                                                const LubricationLinks& links,
                                                                const WallLubrication& wl, const IntView& wall_contact,
                                                                Real viscosity, Real dt) {
  ResistanceOperator A = make_operator(P, nl, links, wl, viscosity, dt);
  A.coupled = true;
  A.particles = P.n;
  A.kappa = links.sliding;
  A.arm = links.arm;
  A.inertia = P.inertia;
  A.spin = links.spin;
  A.kappa_wall = wl.sliding;
  A.twisting_wall = wl.twisting;
  A.rolling_wall = wl.rolling;
  A.wall_contact = wall_contact;
  return A;
}

void ImplicitHydrodynamics::apply_coupled(const Particles& P, const NeighborList& nl, const LubricationLinks& links,
                                          const WallLubrication& wl, const IntView& wall_contact, Real viscosity,
                                          Real dt, const VecView& in, const VecView& out) const {
  ResistanceOperator A = make_coupled_operator(P, nl, links, wl, wall_contact, viscosity, dt);
  A.has_contact_links = IntView("coagflow::apply_has_contact_links", P.n);
  A.inv_radius = RealView("coagflow::apply_inv_radius", P.n);
  Kokkos::parallel_for(
      "coagflow::implicit_mark_contact_links", Kokkos::RangePolicy<ExecSpace>(0, P.n), KOKKOS_LAMBDA(int i) {
        A.has_contact_links(i) = A.touches_contact_links(i);
        A.inv_radius(i) = Real(1) / A.radius(i);
      });
  const int n = P.n;
  Kokkos::parallel_for(
      "coagflow::implicit_apply_coupled", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int i) {
        Vec3 t, r;
        A.particle_rows(i, in, t, r);
        store3(out, i, t);
        store3(out, n + i, r);
      });
}

void ImplicitHydrodynamics::ensure_rows(int rows) {
  n_ = rows;
  if (static_cast<int>(rhs_.extent(0)) >= rows) return;
  rhs_ = VecView("coagflow::cg_rhs", rows);
  r_ = VecView("coagflow::cg_r", rows);
  z_ = VecView("coagflow::cg_z", rows);
  p_ = VecView("coagflow::cg_p", rows);
  p_next_ = VecView("coagflow::cg_p_next", rows);
  Ap_ = VecView("coagflow::cg_Ap", rows);
  block_inv_ = Kokkos::View<Real* [6], Kokkos::LayoutRight, MemSpace>("coagflow::cg_block_inv", rows);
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

// The reduction both setups share: active links and b.b.
struct SetupReduction {
  using value_type = SetupSums;
  KOKKOS_INLINE_FUNCTION void init(SetupSums& s) const { s = SetupSums(); }
  KOKKOS_INLINE_FUNCTION void join(COAGFLOW_JOIN_VOLATILE SetupSums& dst,
                                   const COAGFLOW_JOIN_VOLATILE SetupSums& src) const {
    dst.links += src.links;
    dst.bb += src.bb;
  }
};

// B += c n n^T, and B += c (I - n n^T).
KOKKOS_FORCEINLINE_FUNCTION void add_normal(Block3& B, Real c, const Vec3& nk) {
  B.xx += c * nk.x * nk.x; B.yy += c * nk.y * nk.y; B.zz += c * nk.z * nk.z;
  B.xy += c * nk.x * nk.y; B.xz += c * nk.x * nk.z; B.yz += c * nk.y * nk.z;
}
KOKKOS_FORCEINLINE_FUNCTION void add_tangential(Block3& B, Real c, const Vec3& nk) {
  B.xx += c * (Real(1) - nk.x * nk.x); B.yy += c * (Real(1) - nk.y * nk.y); B.zz += c * (Real(1) - nk.z * nk.z);
  B.xy -= c * nk.x * nk.y; B.xz -= c * nk.x * nk.z; B.yz -= c * nk.y * nk.z;
}
// Row `row` of D: the inverse of the SPD block B.
template <class Blocks>
KOKKOS_FORCEINLINE_FUNCTION void store_inverse(const Blocks& D, int row, const Block3& B) {
  const Block3 Di = inverse_of_spd(B);
  D(row, 0) = Di.xx; D(row, 1) = Di.yy; D(row, 2) = Di.zz;
  D(row, 3) = Di.xy; D(row, 4) = Di.xz; D(row, 5) = Di.yz;
}

// Right-hand side, the inverse diagonal blocks and the rotation update, in
// blocks of kParticleBlock particles: in the host layout a whole block without
// pair links under the prescribed flow takes setup_lanes, any other one
// particle at a time, with the same arithmetic (adding a zero link changes
// no bit) and b.b summed in the same order.
struct ImplicitSetup : SetupReduction {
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
      add_normal(Ai, c, load3(A.n, k));
    }
    Ai.yy += A.c_lower(i) + A.c_upper(i);
    store_inverse(D, i, Ai);
    const Real cr = law::rotational_drag_coefficient(A.viscosity, Ri);
    store3(om, i, rotation_update(inertia(i) / A.dt, cr, load3(om, i), load3(T, i), flow.vort(i)));
  }
};

// The coupled system's setup, one particle per call: the warm start
// u = (v, R W), both right-hand sides and both 3x3 diagonal blocks
// (translation: as ImplicitSetup plus kappa P_t per sliding link; rotation:
// (I/dt + c_r)/R^2 + kappa alpha^2 P_t per link). The blocks leave out the
// coupling of a particle's own v and W (skew, kappa alpha [n]x per link):
// block-Jacobi with two 3x3 blocks, exact without links.
struct CoupledSetup : SetupReduction {
  ResistanceOperator A;  // A.has_contact_links: written here
  PosView x;
  VecView v, om, F, T, rhs, u;
  Kokkos::View<Real* [6], Kokkos::LayoutRight, MemSpace> D;
  FlowAtParticles flow;

  KOKKOS_INLINE_FUNCTION void operator()(int i, SetupSums& s) const {
    const int n = A.particles;
    const Real Ri = A.radius(i);
    const Real cd = law::stokes_drag_coefficient(A.viscosity, Ri);
    const Real m_dt = A.mass(i) / A.dt;
    const Vec3 b = translation_rhs(m_dt, load3(v, i), load3(F, i), cd, flow.velocity(i, x(i, 1)));
    store3(rhs, i, b);
    const Real cr = law::rotational_drag_coefficient(A.viscosity, Ri);
    const Real I_dt = A.inertia(i) / A.dt;
    const Vec3 om_i = load3(om, i);
    // (I W/dt + M + c_r omega_f/2) / R
    const Vec3 b_rot = (Real(1) / Ri) * (I_dt * om_i + load3(T, i) + (Real(0.5) * cr) * flow.vort(i));
    store3(rhs, n + i, b_rot);
    s.bb += double(dot(b, b)) + double(dot(b_rot, b_rot));
    store3(u, i, load3(v, i));
    store3(u, n + i, Ri * om_i);
    Block3 Bt{m_dt + cd, m_dt + cd, m_dt + cd, 0, 0, 0};
    const Real rot_diag = (I_dt + cr) / (Ri * Ri);
    Block3 Br{rot_diag, rot_diag, rot_diag, 0, 0, 0};
    const Real inv_R2 = Real(1) / (Ri * Ri);
    for (int k = A.offsets(i); k < A.offsets(i + 1); ++k) {
      const Real c = A.c(k), kk = A.kappa(k), kq = A.spin(k, 0), kr = A.spin(k, 1);
      if (c == Real(0) && kk == Real(0) && kq == Real(0) && kr == Real(0)) continue;
      ++s.links;
      const Vec3 nk = load3(A.n, k);
      add_normal(Bt, c, nk);
      if (kk != Real(0)) {
        add_tangential(Bt, kk, nk);
        const Real alpha = A.arm(k, 0);
        add_tangential(Br, kk * alpha * alpha, nk);
      }
      // kQ n n^T + kR P_t over R^2
      add_normal(Br, kq * inv_R2, nk);
      add_tangential(Br, kr * inv_R2, nk);
    }
    Bt.yy += A.c_lower(i) + A.c_upper(i);
    if (A.wall_contact(i) != 0) {
      const Real kw = A.kappa_wall(i);
      if (kw != Real(0)) {
        ++s.links;  // couples the particle's own v and W: not block diagonal
        const Vec3 ny(0, 1, 0);
        add_tangential(Bt, kw, ny);
        add_tangential(Br, kw, ny);
      }
      // The wall's spin links are diagonal: exact in the block.
      Br.xx += A.rolling_wall(i) * inv_R2;
      Br.yy += A.twisting_wall(i) * inv_R2;
      Br.zz += A.rolling_wall(i) * inv_R2;
    }
    store_inverse(D, i, Bt);
    store_inverse(D, n + i, Br);
    A.has_contact_links(i) = A.touches_contact_links(i);
    A.inv_radius(i) = Real(1) / Ri;
  }
};

}  // namespace

// The coupled system's setup (CoupledSetup); returns the number of links.
int ImplicitHydrodynamics::setup_coupled(const Particles& P, const ResistanceOperator& A,
                                         const FlowAtParticles& flow, double& bnorm2) {
  ensure_rows(2 * P.n);
  if (static_cast<int>(u_.extent(0)) < 2 * P.n) u_ = VecView("coagflow::cg_u", 2 * P.n);
  CoupledSetup f;
  f.A = A;
  f.A.has_contact_links = has_contact_links_;
  f.A.inv_radius = inv_radius_;
  f.x = P.x; f.v = P.v; f.om = P.omega; f.F = P.force; f.T = P.torque; f.rhs = rhs_; f.u = u_;
  f.D = block_inv_;
  f.flow = flow;
  SetupSums sums;
  Kokkos::parallel_reduce("coagflow::implicit_setup_coupled", Kokkos::RangePolicy<ExecSpace>(0, P.n), f, sums);
  bnorm2 = sums.bb;
  return sums.links;
}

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
  if (A.coupled) {  // both rows of a particle in one pass over its entries
    const int np = A.particles;
    Kokkos::parallel_reduce(
        "coagflow::implicit_residual_coupled", Kokkos::RangePolicy<ExecSpace>(0, np),
        KOKKOS_LAMBDA(int i, double& a, double& b) {
          Vec3 At, Ar;
          A.particle_rows(i, v, At, Ar);
          const Vec3 rt = load3(rhs, i) - At, rr_ = load3(rhs, np + i) - Ar;
          const Vec3 zt = block_solve(D, i, rt), zr = block_solve(D, np + i, rr_);
          store3(r, i, rt); store3(r, np + i, rr_);
          store3(z, i, zt); store3(z, np + i, zr);
          store3(p, i, zt); store3(p, np + i, zr);
          a += double(dot(rt, rt)) + double(dot(rr_, rr_));
          b += double(dot(rt, zt)) + double(dot(rr_, zr));
        },
        Kokkos::Sum<double>(s_rr), Kokkos::Sum<double>(s_rz));
    rr = s_rr;
    rz = s_rz;
    return;
  }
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
  if (A.coupled) {  // both rows of a particle in one pass over its entries
    const int np = A.particles;
    Kokkos::parallel_reduce(
        "coagflow::implicit_direction_apply_dot_coupled", Kokkos::RangePolicy<ExecSpace>(0, np),
        KOKKOS_LAMBDA(int i, double& acc) {
          const Vec3 pt = d(i), pr = d(np + i);
          store3(p_new, i, pt);
          store3(p_new, np + i, pr);
          Vec3 qt, qr;
          A.particle_rows(i, d, qt, qr);
          store3(Ap, i, qt);
          store3(Ap, np + i, qr);
          acc += double(dot(pt, qt)) + double(dot(pr, qr));
        },
        pAp);
    std::swap(p_, p_next_);
    return pAp;
  }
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
  ensure_rows(P.n);
  ImplicitSolveResult res;
  double bnorm2 = 0;
  res.links = setup(P, A, flow, bnorm2);
  if (res.links == 0 || bnorm2 == 0.0) {
    // Block diagonal (or b = 0, whose solution is v = 0 = D b): exact in one kernel.
    solve_block_diagonal(P);
    return res;
  }
  run_cg(A, P.v, bnorm2, tolerance, max_iterations, res);
  return res;
}

ImplicitSolveResult ImplicitHydrodynamics::solve_coupled(const Particles& P, const NeighborList& nl,
                                                         const LubricationLinks& links, const WallLubrication& wl,
                                                         const IntView& wall_contact, Real viscosity,
                                                         const FlowAtParticles& flow, Real dt, Real tolerance,
                                                         int max_iterations) {
  if (static_cast<int>(has_contact_links_.extent(0)) < P.n) {
    has_contact_links_ = IntView("coagflow::cg_has_contact_links", P.n);
    inv_radius_ = RealView("coagflow::cg_inv_radius", P.n);
  }
  ResistanceOperator A = make_coupled_operator(P, nl, links, wl, wall_contact, viscosity, dt);
  A.has_contact_links = has_contact_links_;
  A.inv_radius = inv_radius_;
  ImplicitSolveResult res;
  double bnorm2 = 0;
  res.links = setup_coupled(P, A, flow, bnorm2);
  if (res.links == 0 || bnorm2 == 0.0) {
    auto u = u_, rhs = rhs_;
    auto D = block_inv_;
    Kokkos::parallel_for(
        "coagflow::implicit_block_solve_coupled", Kokkos::RangePolicy<ExecSpace>(0, n_),
        KOKKOS_LAMBDA(int i) { store3(u, i, block_solve(D, i, load3(rhs, i))); });
  } else {
    run_cg(A, u_, bnorm2, tolerance, max_iterations, res);
  }
  scatter_coupled(P);
  return res;
}

// v = u (rows i), W = u / R (rows n + i).
void ImplicitHydrodynamics::scatter_coupled(const Particles& P) {
  auto u = u_;
  auto v = P.v, om = P.omega;
  auto R = P.radius;
  const int n = P.n;
  Kokkos::parallel_for(
      "coagflow::implicit_scatter_coupled", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int i) {
        store3(v, i, load3(u, i));
        store3(om, i, (Real(1) / R(i)) * load3(u, n + i));
      });
}

// Preconditioned conjugate gradients (core/conjugate_gradients.hpp) on
// the rows of A, warm-started from v (the old velocities, which the system
// moves only a little per step). Two kernels per iteration, each fused with
// its reductions: (p = z + beta p, A p, p.Ap), then (v, r, z = D r, r.r, r.z).
//
// Converged once the residual is `tolerance` times the warm start's. That
// residual, b - A v^n, is the net force on each particle at its old
// velocities, so the test bounds the error of the step's velocity change
// in any frame. Measured against |b| instead (|b| ~ M |v| / dt: the
// particles' own momentum), a loose tolerance is met by the warm start
// itself wherever particles are heavy and fast, and the step then changes
// no velocity: 0.2 iterations a step at Rp = 400 nm, G = 1e6 and 1e-4,
// and 28 % more particles in clusters than with the converged solve
// (docs/integrators.md). The floor, 16 machine epsilons of |b|, is what
// round-off in A v leaves.
double ImplicitHydrodynamics::run_cg(const ResistanceOperator& A, const VecView& v, double bnorm2, Real tolerance,
                                     int max_iterations, ImplicitSolveResult& res) {
  double rr = 0, rz = 0;
  initial_residual(A, v, rr, rz);
  const double round_off = double(Real(16) * std::numeric_limits<Real>::epsilon());
  const double tol2 = math::max(double(tolerance) * double(tolerance) * rr, round_off * round_off * bnorm2);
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
  return rr;
}

}  // namespace coagflow
