#pragma once
// Particle <-> grid transfer (PHYSICS.md §3-4):
//  - phi' by a discretely normalised Gaussian, mirrored at the walls, so that
//    sum_n phi'_n V_cell = sum_i V_p,i exactly;
//  - the particle reaction by cloud-in-cell weights of the 8 cell centres
//    around a particle (renormalised over the cells that exist at a wall);
//  - trilinear interpolation of staggered fields (velocity, vorticity) to
//    particle centres, using the wall values beyond the last interior row.
#include "core/particles.hpp"
#include "core/vec3.hpp"
#include "fluid/grid.hpp"

namespace coagflow::fluid {

struct GaussianKernel {
  Real sigma;   // m
  Real cutoff;  // m (truncation radius, 3 sigma by default)
  KOKKOS_INLINE_FUNCTION Real operator()(Real r2) const {
    return r2 <= cutoff * cutoff ? math::exp(-r2 / (Real(2) * sigma * sigma)) : Real(0);
  }
};

// Weight of cell (ci, cj, ck) (unwrapped indices) for a particle at p, with
// the mirror images of the particle across both walls.
KOKKOS_INLINE_FUNCTION Real mirrored_gaussian_weight(const Grid& g, const GaussianKernel& kern, const Vec3& p,
                                                     int ci, int cj, int ck) {
  const Real dxc = (Real(ci) + Real(0.5)) * g.dx - p.x;
  const Real dzc = (Real(ck) + Real(0.5)) * g.dx - p.z;
  const Real yc = (Real(cj) + Real(0.5)) * g.dx;
  const Real h2 = dxc * dxc + dzc * dzc;
  const Real d0 = yc - p.y, d1 = yc + p.y, d2 = yc - (Real(2) * g.L - p.y);
  return kern(h2 + d0 * d0) + kern(h2 + d1 * d1) + kern(h2 + d2 * d2);
}

// phi' at cell centres (overwrites phi).
inline void deposit_gaussian_volume_fraction(const Grid& g, const Particles& P, const RealView& phi,
                                             const GaussianKernel& kern) {
  Kokkos::deep_copy(phi, Real(0));
  if (P.n == 0) return;
  const VecView x = P.x;
  const RealView radius = P.radius;
  const int reach = int(math::floor(kern.cutoff / g.dx)) + 1;
  const Real inv_vcell = Real(1.0 / g.cell_volume());
  Kokkos::parallel_for(
      "coagflow::fluid_deposit_volume_fraction", Kokkos::RangePolicy<ExecSpace>(0, P.n), KOKKOS_LAMBDA(int p) {
        const Vec3 xp = load3(x, p);
        const Real R = radius(p);
        const Real vp = Real(4.0 / 3.0 * kPi) * R * R * R;
        const int ic = int(math::floor(xp.x / g.dx)), jc = int(math::floor(xp.y / g.dx)),
                  kc = int(math::floor(xp.z / g.dx));
        const int j_lo = math::max(jc - reach, 0), j_hi = math::min(jc + reach, g.n - 1);
        Real sum = 0;
        for (int ci = ic - reach; ci <= ic + reach; ++ci)
          for (int cj = j_lo; cj <= j_hi; ++cj)
            for (int ck = kc - reach; ck <= kc + reach; ++ck) sum += mirrored_gaussian_weight(g, kern, xp, ci, cj, ck);
        if (!(sum > 0)) return;  // cannot happen for a particle inside the box
        const Real scale = vp * inv_vcell / sum;
        for (int ci = ic - reach; ci <= ic + reach; ++ci)
          for (int cj = j_lo; cj <= j_hi; ++cj)
            for (int ck = kc - reach; ck <= kc + reach; ++ck) {
              const Real wgt = mirrored_gaussian_weight(g, kern, xp, ci, cj, ck);
              if (wgt > 0) Kokkos::atomic_add(&phi(g.cell(ci, cj, ck)), scale * wgt);
            }
      });
}

// Cloud-in-cell weights over the 8 cell centres around a point. In y a point
// closer to a wall than half a cell has only one row of cells: all the weight
// goes there (the renormalisation over the cells that exist).
struct CicStencil {
  int i[2], j[2], k[2];
  Real wx[2], wy[2], wz[2];
};

KOKKOS_INLINE_FUNCTION CicStencil cic_stencil(const Grid& g, const Vec3& p) {
  CicStencil s;
  const Real sx = p.x / g.dx - Real(0.5), sy = p.y / g.dx - Real(0.5), sz = p.z / g.dx - Real(0.5);
  const int i0 = int(math::floor(sx)), j0 = int(math::floor(sy)), k0 = int(math::floor(sz));
  const Real tx = sx - Real(i0), ty = sy - Real(j0), tz = sz - Real(k0);
  s.i[0] = g.wrap(i0); s.i[1] = g.wrap(i0 + 1); s.wx[0] = Real(1) - tx; s.wx[1] = tx;
  s.k[0] = g.wrap(k0); s.k[1] = g.wrap(k0 + 1); s.wz[0] = Real(1) - tz; s.wz[1] = tz;
  if (j0 < 0) {
    s.j[0] = s.j[1] = 0; s.wy[0] = 1; s.wy[1] = 0;
  } else if (j0 >= g.n - 1) {
    s.j[0] = s.j[1] = g.n - 1; s.wy[0] = 1; s.wy[1] = 0;
  } else {
    s.j[0] = j0; s.j[1] = j0 + 1; s.wy[0] = Real(1) - ty; s.wy[1] = ty;
  }
  return s;
}

// force(n) += -weight * sum_i w_n,i F_i / V_cell (Newton's third law on the drag).
inline void deposit_cic_reaction(const Grid& g, const Particles& P, const VecView& drag, Real weight,
                                 const VecView& force) {
  if (P.n == 0) return;
  const VecView x = P.x;
  const Real scale = Real(-double(weight) / g.cell_volume());
  Kokkos::parallel_for(
      "coagflow::fluid_deposit_reaction", Kokkos::RangePolicy<ExecSpace>(0, P.n), KOKKOS_LAMBDA(int p) {
        const CicStencil s = cic_stencil(g, load3(x, p));
        const Vec3 f = scale * load3(drag, p);
        for (int a = 0; a < 2; ++a)
          for (int b = 0; b < 2; ++b)
            for (int c = 0; c < 2; ++c) {
              const Real wgt = s.wx[a] * s.wy[b] * s.wz[c];
              if (wgt == Real(0)) continue;
              const int n = g.cell(s.i[a], s.j[b], s.k[c]);
              for (int d = 0; d < 3; ++d) Kokkos::atomic_add(&force(n, d), wgt * f[d]);
            }
      });
}

// Trilinear sampling of one staggered scalar field. x and z are periodic with
// node positions (i + offset) dx. In y the rows are either at j dx, j = 0..n
// (the wall rows are stored), or at (j+½)dx, j = 0..n-1, with the wall values
// wall_lo at y = 0 and wall_hi at y = L used beyond the first/last row.
struct StaggeredSampler {
  Grid g;
  RealView data;
  Real offset_x = 0, offset_z = 0;
  bool rows_on_walls = false;
  Real wall_lo = 0, wall_hi = 0;

  KOKKOS_INLINE_FUNCTION int rows() const { return rows_on_walls ? g.n + 1 : g.n; }
  KOKKOS_FORCEINLINE_FUNCTION Real at(int i, int j, int k) const { return data((g.wrap(i) * rows() + j) * g.n + g.wrap(k)); }
  KOKKOS_FORCEINLINE_FUNCTION Real row(int j, int i0, Real tx, int k0, Real tz) const {
    return (Real(1) - tx) * ((Real(1) - tz) * at(i0, j, k0) + tz * at(i0, j, k0 + 1)) +
           tx * ((Real(1) - tz) * at(i0 + 1, j, k0) + tz * at(i0 + 1, j, k0 + 1));
  }
  KOKKOS_INLINE_FUNCTION Real operator()(const Vec3& p) const {
    const Real sx = p.x / g.dx - offset_x, sz = p.z / g.dx - offset_z;
    const int i0 = int(math::floor(sx)), k0 = int(math::floor(sz));
    const Real tx = sx - Real(i0), tz = sz - Real(k0);
    if (rows_on_walls) {
      Real sy = p.y / g.dx;
      int j0 = int(math::floor(sy));
      j0 = j0 < 0 ? 0 : (j0 > g.n - 1 ? g.n - 1 : j0);
      const Real ty = sy - Real(j0);
      return (Real(1) - ty) * row(j0, i0, tx, k0, tz) + ty * row(j0 + 1, i0, tx, k0, tz);
    }
    const Real sy = p.y / g.dx - Real(0.5);
    if (sy < 0) {  // between the wall (y = 0) and the first row (y = dx/2)
      const Real ty = p.y / (Real(0.5) * g.dx);
      return (Real(1) - ty) * wall_lo + ty * row(0, i0, tx, k0, tz);
    }
    if (sy >= Real(g.n - 1)) {  // between the last row and the wall at y = L
      const Real ty = (p.y - (Real(g.n) - Real(0.5)) * g.dx) / (Real(0.5) * g.dx);
      return (Real(1) - ty) * row(g.n - 1, i0, tx, k0, tz) + ty * wall_hi;
    }
    const int j0 = int(math::floor(sy));
    const Real ty = sy - Real(j0);
    return (Real(1) - ty) * row(j0, i0, tx, k0, tz) + ty * row(j0 + 1, i0, tx, k0, tz);
  }
};

}  // namespace coagflow::fluid
