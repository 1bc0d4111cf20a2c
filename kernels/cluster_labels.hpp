#pragma once
// Connected components of the bond graph (docs/physics.md §7): lock-free parallel
// union-find with atomic hooking and path halving, as Kokkos kernels.
//
// Every particle owns one 64-bit word: its parent (32 bits) and its periodic
// image shift relative to that parent in x and z (16 bits each). Packing the
// two lets one compare-and-swap hook a root together with its offset, so the
// same pass that finds the components also unwraps them across the periodic
// boundaries (the image shift of every particle relative to its cluster's
// root), in O(N alpha(N)) work however long the chains are; propagating
// images hop by hop would cost one sweep per bond of the cluster's diameter.
//
// Invariants that make the concurrency safe:
//  - a root is only ever changed by a successful CAS from (r, 0, 0) to a
//    smaller index, so parent(i) <= i: no cycles, and the surviving root of a
//    component is its smallest index (deterministic labels);
//  - any stored (parent, shift) is a relation that stays true for good
//    (merging shifts whole trees, never relations inside one), so a stale
//    read or a lost path-halving write costs only an extra hop.
// The image shifts are meaningful for non-percolating clusters only; a cluster
// that wraps the box onto itself has no consistent unwrapping (see
// kernels/cluster_geometry.hpp for the check). |shift| must stay < 32768.
#include "core/contacts.hpp"
#include "core/math.hpp"
#include "core/particles.hpp"
#include "core/types.hpp"

namespace coagflow {

// Per-particle periodic image (nx, nz) relative to the cluster's root:
// unwrapped x = x + L * nx, unwrapped z = z + L * nz.
using ImageView = Kokkos::View<int* [2], Kokkos::LayoutRight, MemSpace>;

namespace cluster_detail {

using Word = unsigned long long;
using WordView = Kokkos::View<Word*, MemSpace>;

KOKKOS_INLINE_FUNCTION Word pack(int parent, int sx, int sz) {
  return (Word(unsigned(parent)) << 32) | (Word(unsigned(sx) & 0xffffu) << 16) | Word(unsigned(sz) & 0xffffu);
}
KOKKOS_INLINE_FUNCTION int parent_of(Word w) { return int(unsigned(w >> 32)); }
KOKKOS_INLINE_FUNCTION int shift_x(Word w) { return int(short((unsigned(w >> 16)) & 0xffffu)); }
KOKKOS_INLINE_FUNCTION int shift_z(Word w) { return int(short(unsigned(w) & 0xffffu)); }

// Other threads write these words; volatile keeps every read a fresh load
// (on a GPU, L1 is not coherent between multiprocessors). Aligned 64-bit
// loads and stores are single instructions, never torn.
KOKKOS_INLINE_FUNCTION Word load(const Word* p) { return *static_cast<const volatile Word*>(p); }
KOKKOS_INLINE_FUNCTION void store(Word* p, Word w) { *static_cast<volatile Word*>(p) = w; }

struct RootAndShift {
  int root;
  int sx, sz;  // image of the particle minus image of the root
};

// Root of i with i's image shift relative to it; halves the path on the way.
KOKKOS_INLINE_FUNCTION RootAndShift find_root(Word* words, int i) {
  int sx = 0, sz = 0;
  int k = i;
  while (true) {
    const Word wk = load(words + k);
    const int p = parent_of(wk);
    if (p == k) return RootAndShift{k, sx, sz};
    const Word wp = load(words + p);
    const int pp = parent_of(wp);
    if (pp == p) {  // p is the root
      return RootAndShift{p, sx + shift_x(wk), sz + shift_z(wk)};
    }
    // Path halving: k now points to its grandparent. k is not a root, so
    // only other halvings write its word, all with true relations.
    const int kx = shift_x(wk) + shift_x(wp), kz = shift_z(wk) + shift_z(wp);
    store(words + k, pack(pp, kx, kz));
    sx += kx;
    sz += kz;
    k = pp;
  }
}

// Merge the trees of i and j given the bond relation image(j) - image(i) = (wx, wz).
KOKKOS_INLINE_FUNCTION void unite(Word* words, int i, int j, int wx, int wz) {
  while (true) {
    const RootAndShift a = find_root(words, i);
    const RootAndShift b = find_root(words, j);
    if (a.root == b.root) return;
    // image(root_a) - image(root_b) = (image(i) - a.s) - (image(j) - b.s) = b.s - a.s - w
    const int dx = b.sx - a.sx - wx, dz = b.sz - a.sz - wz;
    // Hook the larger root under the smaller, so the minimum survives.
    const int hi = a.root > b.root ? a.root : b.root;
    const int lo = a.root > b.root ? b.root : a.root;
    const int hx = a.root > b.root ? dx : -dx;
    const int hz = a.root > b.root ? dz : -dz;
    const Word expected = pack(hi, 0, 0);
    if (Kokkos::atomic_compare_exchange(words + hi, expected, pack(lo, hx, hz)) == expected) return;
    // Someone hooked `hi` first: look again.
  }
}

// Bond relations: no periodic shifts (labels only) ...
struct NoImages {
  KOKKOS_INLINE_FUNCTION void operator()(int, int, int& wx, int& wz) const { wx = 0; wz = 0; }
};

// ... or the minimum image per bond: image(j) - image(i) such that
// x_j + L n_j - (x_i + L n_i) is the minimum-image separation (bonds are
// short, well under L/2).
struct MinimumImages {
  PosView x;
  PosReal L;
  KOKKOS_INLINE_FUNCTION void operator()(int i, int j, int& wx, int& wz) const {
    wx = -int(math::rint((x(j, 0) - x(i, 0)) / L));
    wz = -int(math::rint((x(j, 2) - x(i, 2)) / L));
  }
};

template <class Images>
inline void union_find(const ContactStore& C, int n, Images images, IntView labels, ImageView shifts) {
  WordView words(Kokkos::ViewAllocateWithoutInitializing("coagflow::cluster_words"), n > 0 ? n : 1);
  Word* w = words.data();
  Int2View partner = C.partner;
  Kokkos::parallel_for(
      "coagflow::cluster_init", Kokkos::RangePolicy<ExecSpace>(0, n),
      KOKKOS_LAMBDA(const int i) { w[i] = pack(i, 0, 0); });
  // Every table entry, both orientations: harmless if the table is
  // symmetric, and still right if it is not.
  Kokkos::parallel_for(
      "coagflow::cluster_unite", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const int i) {
        for (int s = 0; s < kMaxContacts; ++s) {
          const int j = partner(i, s);
          if (j < 0 || j >= n || j == i) continue;
          int wx, wz;
          images(i, j, wx, wz);
          unite(w, i, j, wx, wz);
        }
      });
  const bool want_shifts = shifts.extent(0) > 0;
  Kokkos::parallel_for(
      "coagflow::cluster_finish", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const int i) {
        const RootAndShift r = find_root(w, i);
        labels(i) = r.root;
        if (want_shifts) {
          shifts(i, 0) = r.sx;
          shifts(i, 1) = r.sz;
        }
      });
}

}  // namespace cluster_detail

// labels(i) = smallest particle index in i's connected component of the bond
// graph C.partner (deterministic). labels must hold at least n entries.
inline void label_clusters(const ContactStore& C, int n, IntView labels) {
  cluster_detail::union_find(C, n, cluster_detail::NoImages{}, labels, ImageView());
}

// The same labels, and each particle's periodic image relative to its
// cluster's root (which has image (0, 0)), chained along the bonds with the
// minimum image per bond. x: absolute positions; x and z periodic with box.L.
inline void label_clusters_with_images(const ContactStore& C, int n, PosView x, Box box, IntView labels,
                                       ImageView images) {
  cluster_detail::union_find(C, n, cluster_detail::MinimumImages{x, box.L}, labels, images);
}

}  // namespace coagflow
