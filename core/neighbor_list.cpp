#include "core/neighbor_list.hpp"

#include <algorithm>
#include <cmath>

#include "core/vec3.hpp"

namespace coagflow {

NeighborList::NeighborList(int n_, Real cutoff_, Real skin_, Box box_)
    : n(n_), cutoff(cutoff_), skin(skin_), box(box_) {
  const Real reach = cutoff + skin;
  // Cells at least one reach wide, and no more of them than about 8 a
  // particle: a dilute box needs no memory beyond O(N) for empty cells
  // (wider cells hold the same pairs; rows are sorted, so the list is the same).
  const double most = std::cbrt(8.0 * n + 64.0);
  nc_xz_ = std::max(1, static_cast<int>(std::min(std::floor(double(box.L) / double(reach)), std::floor(most))));
  nc_y_ = nc_xz_;
  offsets = Kokkos::View<int*, MemSpace>("coagflow::nl_offsets", n + 1);
  x_at_build_ = PosView("coagflow::nl_x_at_build", n);
  cell_of_ = Kokkos::View<int*, MemSpace>("coagflow::nl_cell_of", n);
  const int ncell = nc_xz_ * nc_y_ * nc_xz_;
  cell_start_ = Kokkos::View<int*, MemSpace>("coagflow::nl_cell_start", ncell + 1);
  cell_count_ = Kokkos::View<int*, MemSpace>("coagflow::nl_cell_count", ncell);
  cell_particles_ = Kokkos::View<int*, MemSpace>("coagflow::nl_cell_particles", n);
  row_count_ = Kokkos::View<int*, MemSpace>("coagflow::nl_row_count", n);
}

void NeighborList::build(const Particles& P) {
  const int np = n, ncx = nc_xz_, ncy = nc_y_;
  const Real L = box.L, reach = cutoff + skin, reach2 = reach * reach;
  const Real cell_x = L / ncx, cell_y = L / ncy;
  auto x = P.x;
  auto cell_of = cell_of_, cell_start = cell_start_, cell_count = cell_count_, cell_particles = cell_particles_;
  const int ncell = ncx * ncy * ncx;
  Kokkos::deep_copy(cell_count, 0);

  // 1. Bin particles (counting sort by cell).
  Kokkos::parallel_for(
      "coagflow::nl_bin", Kokkos::RangePolicy<ExecSpace>(0, np), KOKKOS_LAMBDA(int i) {
        int cx = static_cast<int>(x(i, 0) / cell_x), cy = static_cast<int>(x(i, 1) / cell_y),
            cz = static_cast<int>(x(i, 2) / cell_x);
        cx = cx < 0 ? 0 : (cx >= ncx ? ncx - 1 : cx);
        cy = cy < 0 ? 0 : (cy >= ncy ? ncy - 1 : cy);
        cz = cz < 0 ? 0 : (cz >= ncx ? ncx - 1 : cz);
        const int c = (cx * ncy + cy) * ncx + cz;
        cell_of(i) = c;
        Kokkos::atomic_add(&cell_count(c), 1);
      });
  Kokkos::parallel_scan(
      "coagflow::nl_cell_scan", Kokkos::RangePolicy<ExecSpace>(0, ncell),
      KOKKOS_LAMBDA(int c, int& sum, bool final) {
        if (final) cell_start(c) = sum;
        sum += cell_count(c);
        if (final && c == ncell - 1) cell_start(ncell) = sum;
      });
  Kokkos::deep_copy(cell_count, 0);
  Kokkos::parallel_for(
      "coagflow::nl_fill_cells", Kokkos::RangePolicy<ExecSpace>(0, np), KOKKOS_LAMBDA(int i) {
        const int c = cell_of(i);
        const int slot = Kokkos::atomic_fetch_add(&cell_count(c), 1);
        cell_particles(cell_start(c) + slot) = i;
      });

  // 2. Visit the 27 neighbouring cells (all cells along an axis with fewer
  //    than 3), first to count, then to fill. Walls: no wrap in y.
  const Box bx = box;
  auto visit = [=] KOKKOS_FUNCTION(int i, int* out, int cap) -> int {
    const int c = cell_of(i);
    const int cx = c / (ncy * ncx), cy = (c / ncx) % ncy, cz = c % ncx;
    const int x0 = ncx >= 3 ? cx - 1 : 0, x1 = ncx >= 3 ? cx + 1 : ncx - 1;
    const int y0 = cy > 0 ? cy - 1 : 0, y1 = cy < ncy - 1 ? cy + 1 : ncy - 1;
    // The cells' indices along the periodic x and z, wrapped once here, not
    // by a modulo per cell visited (two integer divisions each, which were
    // most of the build's time in a dilute scene).
    const int span = x1 - x0 + 1;
    int wx[3], wz[3];
    for (int t = 0; t < span; ++t) {
      const int a = x0 + t, d = x0 - cx + cz + t;  // in [-ncx, 2 ncx)
      wx[t] = a < 0 ? a + ncx : (a >= ncx ? a - ncx : a);
      wz[t] = d < 0 ? d + ncx : (d >= ncx ? d - ncx : d);
    }
    // Along z the cells of a row (a, b) are consecutive in memory unless the
    // row wraps: their particles are then one run of cell_particles.
    const bool z_run = wz[span - 1] - wz[0] == span - 1;
    int count = 0;
    for (int ta = 0; ta < span; ++ta)
      for (int b = y0; b <= y1; ++b) {
        const int row = (wx[ta] * ncy + b) * ncx;
        for (int td = 0; td < (z_run ? 1 : span); ++td) {
          const int first = row + wz[td], last = z_run ? row + wz[span - 1] : first;
          for (int s = cell_start(first); s < cell_start(last + 1); ++s) {
            const int j = cell_particles(s);
            if (j == i) continue;
            Real dx, dy, dz;
            bx.delta(x, i, j, dx, dy, dz);
            if (dx * dx + dy * dy + dz * dz < reach2) {
              if (out && count < cap) out[count] = j;
              ++count;
            }
          }
        }
      }
    return count;
  };
  auto offsets_ = offsets;
  auto row_count = row_count_;
  // Counted in a parallel_for and then scanned: a scan runs its functor
  // twice, and the visit is most of a build.
  Kokkos::parallel_for(
      "coagflow::nl_count", Kokkos::RangePolicy<ExecSpace>(0, np),
      KOKKOS_LAMBDA(int i) { row_count(i) = visit(i, nullptr, 0); });
  Kokkos::parallel_scan(
      "coagflow::nl_offsets", Kokkos::RangePolicy<ExecSpace>(0, np), KOKKOS_LAMBDA(int i, int& sum, bool final) {
        if (final) offsets_(i) = sum;
        sum += row_count(i);
        if (final && i == np - 1) offsets_(np) = sum;
      });
  int total = 0;
  if (np > 0) Kokkos::deep_copy(total, Kokkos::subview(offsets, np));
  total_ = total;
  if (static_cast<int>(neighbors.extent(0)) < total) {
    const size_t capacity = static_cast<size_t>(total * 1.2) + 16;
    neighbors = Kokkos::View<int*, MemSpace>("coagflow::nl_neighbors", capacity);
    mirror = Kokkos::View<int*, MemSpace>("coagflow::nl_mirror", capacity);
  }
  auto nbr = neighbors;
  Kokkos::parallel_for(
      "coagflow::nl_fill", Kokkos::RangePolicy<ExecSpace>(0, np), KOKKOS_LAMBDA(int i) {
        const int begin = offsets_(i), end = offsets_(i + 1);
        visit(i, nbr.data() + begin, end - begin);  // not &nbr(begin): a row may be empty, the View too
        // Insertion sort of the row: deterministic summation order.
        for (int a = begin + 1; a < end; ++a) {
          const int key = nbr(a);
          int b = a - 1;
          while (b >= begin && nbr(b) > key) {
            nbr(b + 1) = nbr(b);
            --b;
          }
          nbr(b + 1) = key;
        }
      });
  // 3. Mirror entries: binary search of i in the sorted row of j.
  auto mirror_ = mirror;
  Kokkos::parallel_for(
      "coagflow::nl_mirror", Kokkos::RangePolicy<ExecSpace>(0, np), KOKKOS_LAMBDA(int i) {
        for (int k = offsets_(i); k < offsets_(i + 1); ++k) {
          const int j = nbr(k);
          int lo = offsets_(j), hi = offsets_(j + 1) - 1;
          while (lo < hi) {
            const int mid = (lo + hi) / 2;
            if (nbr(mid) < i) lo = mid + 1;
            else hi = mid;
          }
          mirror_(k) = lo;  // the list is symmetric, so nbr(lo) == i
        }
      });
  // 4. The rows with a partner above their particle (rows are sorted, so the
  // last entry tells).
  if (static_cast<int>(evaluators.extent(0)) < np) evaluators = Kokkos::View<int*, MemSpace>("coagflow::nl_evaluators", np);
  auto ev = evaluators;
  int count = 0;
  Kokkos::parallel_scan(
      "coagflow::nl_evaluators", Kokkos::RangePolicy<ExecSpace>(0, np),
      KOKKOS_LAMBDA(int i, int& slot, bool final) {
        const int end = offsets_(i + 1);
        if (end > offsets_(i) && nbr(end - 1) > i) {
          if (final) ev(slot) = i;
          ++slot;
        }
      },
      count);
  evaluators_ = count;
  Kokkos::deep_copy(x_at_build_, P.x);
  ++builds;
}

}  // namespace coagflow
