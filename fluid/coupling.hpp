#pragma once
// Particle <-> grid transfer (docs/physics.md §3-4):
//  - phi' by a discretely normalised Gaussian, mirrored at the walls, so that
//    sum_n phi'_n V_cell = sum_i V_p,i exactly;
//  - the particle reaction by cloud-in-cell weights of the 8 cell centres
//    around a particle (renormalised over the cells that exist at a wall);
//  - trilinear interpolation of staggered fields (velocity, vorticity) to
//    particle centres, using the wall values beyond the last interior row.
// The two depositions scatter through a Kokkos ScatterView: on a CPU each
// thread sums into a copy of its own and the copies are added in thread
// order, so a run gives the same bits every time on a given thread count
// (atomic additions summed in whatever order the threads came); on a GPU
// the ScatterView adds atomically, and the bits may differ from run to run.
#include <Kokkos_ScatterView.hpp>
#include <stdexcept>
#include <string>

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

// The largest kernel reach (in cells either side) the separable deposition
// holds on its stack: floor(cutoff / dx) + 1 <= 12, i.e. sigma <= 3.6 dx at
// the 3-sigma cut-off (scene validation keeps flow.kernel_width inside it).
constexpr int kMaxKernelReach = 12;

// The Gaussian factorises: exp(-r^2/2s^2) = ex(dx) ey(dy) ez(dz). A
// particle's 1-D factors (and squared distances, for the spherical cut-off)
// along each axis, for the cells within reach; in y one entry per row and
// image (the particle and its mirrors across both walls) inside the cut-off.
struct SeparableGaussian {
  static constexpr int kSpan = 2 * kMaxKernelReach + 1;
  Real fx[kSpan], fz[kSpan], qx[kSpan], qz[kSpan];
  Real fy[3 * kSpan], qy[3 * kSpan];
  int row[3 * kSpan];
  int n_y = 0, span, i_first, k_first;  // x and z cells i_first .. i_first + span - 1 (unwrapped)
  Real cutoff2;

  KOKKOS_INLINE_FUNCTION SeparableGaussian(const Grid& g, const GaussianKernel& kern, const Vec3& p, int reach) {
    const Real inv_two_s2 = Real(1) / (Real(2) * kern.sigma * kern.sigma);
    cutoff2 = kern.cutoff * kern.cutoff;
    span = 2 * reach + 1;
    i_first = int(math::floor(p.x / g.dx)) - reach;
    k_first = int(math::floor(p.z / g.dx)) - reach;
    for (int a = 0; a < span; ++a) {
      const Real dxc = (Real(i_first + a) + Real(0.5)) * g.dx - p.x;
      const Real dzc = (Real(k_first + a) + Real(0.5)) * g.dx - p.z;
      qx[a] = dxc * dxc;
      qz[a] = dzc * dzc;
      fx[a] = math::exp(-qx[a] * inv_two_s2);
      fz[a] = math::exp(-qz[a] * inv_two_s2);
    }
    const int jc = int(math::floor(p.y / g.dx));
    const int j_lo = math::max(jc - reach, 0), j_hi = math::min(jc + reach, g.n - 1);
    for (int j = j_lo; j <= j_hi; ++j) {
      const Real yc = (Real(j) + Real(0.5)) * g.dx;
      const Real d[3] = {yc - p.y, yc + p.y, yc - (Real(2) * g.L - p.y)};
      for (int m = 0; m < 3; ++m)
        if (d[m] * d[m] <= cutoff2) {
          qy[n_y] = d[m] * d[m];
          fy[n_y] = math::exp(-qy[n_y] * inv_two_s2);
          row[n_y++] = j;
        }
    }
  }
  // visit(i, j, k, w) for every cell and image inside the cut-off; i and k
  // unwrapped (a cell reached by two images is visited twice).
  template <class Visit>
  KOKKOS_INLINE_FUNCTION void for_each_cell(Visit&& visit) const {
    for (int a = 0; a < span; ++a)
      for (int e = 0; e < n_y; ++e) {
        const Real room = cutoff2 - qx[a] - qy[e];
        if (room < 0) continue;
        const Real fxy = fx[a] * fy[e];
        for (int c = 0; c < span; ++c)
          if (qz[c] <= room) visit(i_first + a, row[e], k_first + c, fxy * fz[c]);
      }
  }
};

// The reach in cells of a kernel on a grid; <= kMaxKernelReach for the widths
// scene validation allows.
inline int gaussian_reach(const Grid& g, const GaussianKernel& kern) {
  return int(math::floor(kern.cutoff / g.dx)) + 1;
}

// phi' at cell centres (overwrites phi).
inline void deposit_gaussian_volume_fraction(const Grid& g, const Particles& P, const RealView& phi,
                                             const GaussianKernel& kern) {
  Kokkos::deep_copy(phi, Real(0));
  if (P.n == 0) return;
  const PosView x = P.x;
  const RealView radius = P.radius;
  const int reach = gaussian_reach(g, kern);
  if (reach > kMaxKernelReach)
    throw std::invalid_argument("coagflow::fluid: the Gaussian kernel reaches " + std::to_string(reach) +
                                " cells; at most " + std::to_string(kMaxKernelReach) + " are supported");
  const Real inv_vcell = Real(1.0 / g.cell_volume());
  auto scatter = Kokkos::Experimental::create_scatter_view(phi);
  Kokkos::parallel_for(
      "coagflow::fluid_deposit_volume_fraction", Kokkos::RangePolicy<ExecSpace>(0, P.n), KOKKOS_LAMBDA(int p) {
        const Vec3 xp = load3(x, p);
        const Real R = radius(p);
        const Real vp = Real(4.0 / 3.0 * kPi) * R * R * R;
        const SeparableGaussian sg(g, kern, xp, reach);
        Real sum = 0;
        sg.for_each_cell([&](int, int, int, Real w) { sum += w; });
        if (!(sum > 0)) return;  // cannot happen for a particle inside the box
        const Real scale = vp * inv_vcell / sum;
        auto to_phi = scatter.access();
        sg.for_each_cell([&](int i, int j, int k, Real w) { to_phi(g.cell(i, j, k)) += scale * w; });
      });
  scatter.contribute_into(phi);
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
  const PosView x = P.x;
  const Real scale = Real(-double(weight) / g.cell_volume());
  auto scatter = Kokkos::Experimental::create_scatter_view(force);
  Kokkos::parallel_for(
      "coagflow::fluid_deposit_reaction", Kokkos::RangePolicy<ExecSpace>(0, P.n), KOKKOS_LAMBDA(int p) {
        auto to_force = scatter.access();
        const CicStencil s = cic_stencil(g, load3(x, p));
        const Vec3 f = scale * load3(drag, p);
        for (int a = 0; a < 2; ++a)
          for (int b = 0; b < 2; ++b)
            for (int c = 0; c < 2; ++c) {
              const Real wgt = s.wx[a] * s.wy[b] * s.wz[c];
              if (wgt == Real(0)) continue;
              const int n = g.cell(s.i[a], s.j[b], s.k[c]);
              for (int d = 0; d < 3; ++d) to_force(n, d) += wgt * f[d];
            }
      });
  scatter.contribute_into(force);
}

// Where a point falls between two nodes of one axis: the node indices (lo,
// hi) and the weight t of hi.
struct NodePair {
  int lo, hi;
  Real t;
};

// Periodic axis with nodes at (i + offset) dx; s = coordinate / dx - offset.
// The indices come wrapped into [0, n).
KOKKOS_INLINE_FUNCTION NodePair periodic_nodes(const Grid& g, Real s) {
  const int i0 = int(math::floor(s));
  return NodePair{g.wrap(i0), g.wrap(i0 + 1), s - Real(i0)};
}

// y rows at j dx, j = 0..n (the wall rows are stored).
KOKKOS_INLINE_FUNCTION NodePair rows_on_walls(const Grid& g, Real y) {
  const Real sy = y / g.dx;
  int j0 = int(math::floor(sy));
  j0 = j0 < 0 ? 0 : (j0 > g.n - 1 ? g.n - 1 : j0);
  return NodePair{j0, j0 + 1, sy - Real(j0)};
}

// y rows at (j+½)dx, j = 0..n-1; row -1 stands for the wall at y = 0 and row
// n for the wall at y = L, half a cell beyond the last rows.
KOKKOS_INLINE_FUNCTION NodePair rows_between_walls(const Grid& g, Real y) {
  const Real sy = y / g.dx - Real(0.5);
  if (sy < 0) return NodePair{-1, 0, y / (Real(0.5) * g.dx)};
  if (sy >= Real(g.n - 1)) return NodePair{g.n - 1, g.n, (y - (Real(g.n) - Real(0.5)) * g.dx) / (Real(0.5) * g.dx)};
  const int j0 = int(math::floor(sy));
  return NodePair{j0, j0 + 1, sy - Real(j0)};
}

// A point's node pairs for every staggering a MAC field can have: x and z
// nodes at i dx or (i+½)dx, y rows on or between the walls. Computed once,
// it serves all six fields sampled at the point.
struct PointStencil {
  NodePair x[2], z[2];  // [0]: nodes at i dx, [1]: at (i+½) dx
  NodePair y[2];        // [0]: rows between the walls, [1]: rows on the walls
};

KOKKOS_INLINE_FUNCTION PointStencil point_stencil(const Grid& g, const Vec3& p) {
  PointStencil s;
  const Real sx = p.x / g.dx, sz = p.z / g.dx;
  s.x[0] = periodic_nodes(g, sx);
  s.x[1] = periodic_nodes(g, sx - Real(0.5));
  s.z[0] = periodic_nodes(g, sz);
  s.z[1] = periodic_nodes(g, sz - Real(0.5));
  s.y[0] = rows_between_walls(g, p.y);
  s.y[1] = rows_on_walls(g, p.y);
  return s;
}

// Trilinear sampling of one staggered scalar field. x and z are periodic with
// node positions i dx or (i+½)dx. In y the rows are either at
// j dx, j = 0..n (the wall rows are stored), or at (j+½)dx, j = 0..n-1, with
// the wall values wall_lo at y = 0 and wall_hi at y = L used beyond the
// first/last row.
struct StaggeredSampler {
  Grid g;
  RealView data;
  bool half_x = false, half_z = false;  // nodes at (i+½)dx instead of i dx
  bool rows_on_walls = false;
  Real wall_lo = 0, wall_hi = 0;

  KOKKOS_INLINE_FUNCTION int rows() const { return rows_on_walls ? g.n + 1 : g.n; }
  // Bilinear in x and z on row j (wrapped indices), or the wall value.
  KOKKOS_FORCEINLINE_FUNCTION Real row(int j, const NodePair& x, const NodePair& z) const {
    if (j < 0) return wall_lo;
    if (j >= rows()) return wall_hi;
    const int r = rows();
    const Real* lo = &data((x.lo * r + j) * g.n);  // the z-line at x.lo on row j
    const Real* hi = &data((x.hi * r + j) * g.n);
    return (Real(1) - x.t) * ((Real(1) - z.t) * lo[z.lo] + z.t * lo[z.hi]) +
           x.t * ((Real(1) - z.t) * hi[z.lo] + z.t * hi[z.hi]);
  }
  KOKKOS_FORCEINLINE_FUNCTION Real operator()(const PointStencil& s) const {
    const NodePair& x = s.x[half_x ? 1 : 0];
    const NodePair& z = s.z[half_z ? 1 : 0];
    const NodePair& y = s.y[rows_on_walls ? 1 : 0];
    return (Real(1) - y.t) * row(y.lo, x, z) + y.t * row(y.hi, x, z);
  }
  KOKKOS_INLINE_FUNCTION Real operator()(const Vec3& p) const { return (*this)(point_stencil(g, p)); }
};

}  // namespace coagflow::fluid
