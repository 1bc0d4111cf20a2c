#pragma once
// Spatial sorting of the particles: a permutation that puts particles of the
// same (and of nearby) cells next to each other in memory, and its
// application to every per-particle array.
//
// Why: random placement leaves the neighbours of a particle at random
// indices, so the pair loop, the implicit solve and the fluid interpolation
// miss the cache on nearly every neighbour load once N is ~1e5
// (perf/RESULTS.md §1, §8 spatial sort). Reordering by cell every few hundred steps
// keeps neighbours within a few kB of each other.
//
// Conventions. A permutation is given as `new_to_old`: the particle stored at
// index k after the permutation is the one that was at index new_to_old(k).
// The sort is a stable radix sort on the cell key starting from the current
// order, so ties (same cell) keep their current relative order and the
// result is a deterministic function of the positions and the current order:
// a resumed run re-sorts exactly as the uninterrupted one did.
#include <stdexcept>
#include <string>

#include "core/contacts.hpp"
#include "core/particles.hpp"
#include "core/types.hpp"

namespace coagflow {

// Order of the cells along the sorted array. Morton (Z-order) interleaves the
// bits of the three cell coordinates, so cells close in space are close in
// the order in all three directions; lexicographic (x slowest, z fastest, as
// the neighbour list numbers its cells) keeps only z-neighbours close.
enum class CellOrder { Morton, Lexicographic };

// The cell grid of a sort: at most kMaxSortCellsPerAxis cells per axis, each
// at least `cell_size` wide (the last cell takes positions on the upper wall).
inline constexpr int kMaxSortCellsPerAxis = 1024;  // 10 bits per axis: 30-bit Morton keys
struct SortGrid {
  int cells = 1;     // per axis (x, y and z alike: the box is a cube)
  Real width = 0;    // cell edge, m
};
SortGrid make_sort_grid(Box box, Real cell_size);

// The cell key of every particle (x and z periodic in [0, L), y clamped to the
// walls' [0, L]); a sort by key gives the spatial order.
using KeyView = Kokkos::View<unsigned*, MemSpace>;
KeyView spatial_cell_keys(const Particles& P, Box box, Real cell_size, CellOrder order = CellOrder::Morton);

// new_to_old of the stable sort of the particles by cell key.
IntView spatial_sort_permutation(const Particles& P, Box box, Real cell_size, CellOrder order = CellOrder::Morton);

// old_to_new(new_to_old(k)) = k.
IntView inverse_permutation(const IntView& new_to_old);

// The history of a pair is stored in its canonical orientation, seen from the
// lower index (kernels/pair_forces.hpp). Relabelling the pair (i, j) as
// (i', j') reverses that orientation when the order of the two indices
// changes; then the normal n and the relative contact velocity w both flip,
// so the sliding spring (integral of w_t) and the rolling angle (integral of
// the tangential part of Omega_a - Omega_b) change sign, while the twist angle
// (integral of (Omega_a - Omega_b).n) does not. Returns the factor (+1 or -1)
// for the sliding spring and the rolling angle.
KOKKOS_INLINE_FUNCTION Real pair_history_sign(int old_i, int old_j, int new_i, int new_j) {
  return ((old_i < old_j) == (new_i < new_j)) ? Real(1) : Real(-1);
}

// Reorders the rows (first index) of a per-particle View in place:
// v_new(k, ...) = v_old(new_to_old(k), ...). For the drivers' own arrays.
// The View keeps its allocation, so every copy of it sees the new order.
namespace detail {
// Row k of dst = row o of src, by rank (a template, not `if constexpr`
// inside the kernel: CUDA extended lambdas may not capture there).
template <unsigned Rank>
struct RowCopy;
template <>
struct RowCopy<1> {
  template <class D, class S>
  KOKKOS_INLINE_FUNCTION static void copy(const D& d, int k, const S& s, int o, int, int) { d(k) = s(o); }
};
template <>
struct RowCopy<2> {
  template <class D, class S>
  KOKKOS_INLINE_FUNCTION static void copy(const D& d, int k, const S& s, int o, int e1, int) {
    for (int a = 0; a < e1; ++a) d(k, a) = s(o, a);
  }
};
template <>
struct RowCopy<3> {
  template <class D, class S>
  KOKKOS_INLINE_FUNCTION static void copy(const D& d, int k, const S& s, int o, int e1, int e2) {
    for (int a = 0; a < e1; ++a)
      for (int b = 0; b < e2; ++b) d(k, a, b) = s(o, a, b);
  }
};
}  // namespace detail

template <class View>
void permute_rows(const View& v, const IntView& new_to_old) {
  constexpr unsigned rank = View::traits::rank;
  static_assert(rank >= 1 && rank <= 3, "permute_rows: rank 1 to 3");
  if (v.extent(0) == 0) return;  // an unallocated optional array
  if (v.extent(0) != new_to_old.extent(0))
    throw std::invalid_argument("permute_rows: " + std::string(v.label()) + " has " + std::to_string(v.extent(0)) +
                                " rows for a permutation of " + std::to_string(new_to_old.extent(0)));
  using Scratch = Kokkos::View<typename View::non_const_data_type, typename View::array_layout,
                               typename View::memory_space>;
  Scratch tmp(Kokkos::view_alloc(Kokkos::WithoutInitializing, std::string("coagflow::permute_scratch")), v.layout());
  const int n = static_cast<int>(v.extent(0));
  const int e1 = static_cast<int>(v.extent(1)), e2 = static_cast<int>(v.extent(2));
  auto src = v;
  auto perm = new_to_old;
  Kokkos::parallel_for(
      "coagflow::permute_rows", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int k) {
        detail::RowCopy<View::traits::rank>::copy(tmp, k, src, perm(k), e1, e2);
      });
  Kokkos::deep_copy(v, tmp);
}

// Permutes every View of P (x, v, omega, force, torque, radius, mass,
// inertia, id) and of C (contact rows, with the partner indices remapped to
// the new indices and the pair histories turned to the new canonical
// orientation; the wall contacts), in place. The neighbour list is stale
// afterwards: rebuild it (TimeStepper::rebuild_neighbors).
void apply_permutation(Particles& P, ContactStore& C, const IntView& new_to_old);

}  // namespace coagflow
