#pragma once
// The regular fluid grid (docs/physics.md §4): n^3 cubic cells of edge dx = L/n,
// periodic in x and z, walls at y = 0 and y = L. MAC staggering:
//   u (x-velocity) on x-faces  (i dx,      (j+½)dx, (k+½)dx), n x n x n
//   v (y-velocity) on y-faces  ((i+½)dx,   j dx,    (k+½)dx), n x (n+1) x n,
//                                   j = 0 and j = n are the walls (v = 0)
//   w (z-velocity) on z-faces  ((i+½)dx,   (j+½)dx, k dx),    n x n x n
//   p, phi', forces at cell centres ((i+½)dx, (j+½)dx, (k+½)dx), n x n x n
// Flat index ((i*ny + j)*n + k): k fastest, the same order as the snapshot
// arrays, so host copies need no reordering.
#include "core/math.hpp"
#include "core/types.hpp"

namespace coagflow::fluid {

// n = floor(L/(cell_size Rp)) (the paper's "2.5 Rp" cells), at least 1.
inline int cells_for_box(double L, double particle_radius, double cell_size = 2.5) {
  const int n = static_cast<int>(L / (cell_size * particle_radius));
  return n < 1 ? 1 : n;
}

struct Grid {
  int n = 0;
  Real dx = 0;
  Real L = 0;

  // Periodic index; the stencils stay within one period, so the modulo (slow
  // on every backend) is only a fallback.
  KOKKOS_FORCEINLINE_FUNCTION int wrap(int i) const {
    if (i < 0) i += n;
    else if (i >= n) i -= n;
    if (i < 0 || i >= n) {
      i %= n;
      if (i < 0) i += n;
    }
    return i;
  }
  // Cell row clamped to the fluid: the mirror image of a cell across a wall is
  // the wall cell itself, which gives the one-sided face/edge averages there.
  KOKKOS_FORCEINLINE_FUNCTION int clamp_row(int j) const { return j < 0 ? 0 : (j >= n ? n - 1 : j); }

  // Cells, u-faces and w-faces share this layout; i and k may be any integer
  // (periodic), j must lie in [0, n).
  KOKKOS_FORCEINLINE_FUNCTION int cell(int i, int j, int k) const { return (wrap(i) * n + j) * n + wrap(k); }
  // y-faces: j in [0, n].
  KOKKOS_FORCEINLINE_FUNCTION int yface(int i, int j, int k) const {
    return (wrap(i) * (n + 1) + j) * n + wrap(k);
  }
  KOKKOS_FORCEINLINE_FUNCTION void decode_cell(int c, int& i, int& j, int& k) const {
    k = c % n;
    j = (c / n) % n;
    i = c / (n * n);
  }
  KOKKOS_FORCEINLINE_FUNCTION void decode_yface(int c, int& i, int& j, int& k) const {
    k = c % n;
    j = (c / n) % (n + 1);
    i = c / (n * (n + 1));
  }
  // The six neighbours (x-, x+, y-, y+, z-, z+) of an entry of a layout with
  // `rows` rows in y; a missing y-neighbour (beyond the last row) is the entry
  // itself, for stencils whose coefficient there is zero.
  KOKKOS_FORCEINLINE_FUNCTION void neighbours(int i, int j, int k, int rows, int nb[6]) const {
    const int base_i = wrap(i) * rows;
    const int ip = wrap(i + 1) * rows, im = wrap(i - 1) * rows;
    nb[0] = (im + j) * n + k;
    nb[1] = (ip + j) * n + k;
    nb[2] = (base_i + (j > 0 ? j - 1 : j)) * n + k;
    nb[3] = (base_i + (j < rows - 1 ? j + 1 : j)) * n + k;
    nb[4] = (base_i + j) * n + wrap(k - 1);
    nb[5] = (base_i + j) * n + wrap(k + 1);
  }
  int cells() const { return n * n * n; }
  int yfaces() const { return n * (n + 1) * n; }
  double cell_volume() const { return double(dx) * dx * dx; }
};

inline Grid make_grid(double L, int n) {
  Grid g;
  g.n = n;
  g.L = Real(L);
  g.dx = Real(L / n);
  return g;
}

}  // namespace coagflow::fluid
