#pragma once
// Per-cluster geometry (docs/physics.md §7) as Kokkos kernels: a compact table of
// the clusters found by kernels/cluster_labels.hpp with size, wall contact,
// percolation flag, centre and gyration tensor, all measured on positions
// unwrapped along the bonds across the periodic x and z boundaries.
//
// Definitions (documented choices):
//  - centre x_cm = (1/i) sum x over the cluster's particles (number-weighted,
//    as in the R_g of docs/physics.md §7; equal to the centre of mass when the
//    particles share a density and radius);
//  - gyration tensor S = (1/i) sum (x - x_cm)(x - x_cm)^T + (1/5) <R^2> I, the
//    second term being the spheres' own extent (a uniform sphere has
//    (1/5) R^2 per axis), so trace S = R_g^2 = (1/i) sum |x - x_cm|^2 + (3/5) <R^2>
//    with <R^2> the mean squared radius of the cluster's particles (for equal
//    spheres (3/5) R^2; a single particle has R_g = sqrt(3/5) R);
//  - a cluster percolates when some bond's two ends disagree, after
//    unwrapping, with that bond's minimum image: a bond cycle whose summed
//    minimum-image shifts is a nonzero multiple of L, i.e. the cluster wraps
//    the box onto itself in x or z. Its S and R_g are then meaningless.
// Sums are taken relative to the root particle's position (then relative to
// x_cm in a second pass), so nothing cancels at the scale of the box.
#include "core/contacts.hpp"
#include "core/particles.hpp"
#include "core/types.hpp"
#include "kernels/cluster_labels.hpp"

namespace coagflow {

// Components of a symmetric 3x3 tensor: xx, yy, zz, xy, xz, yz.
using SymTensorView = Kokkos::View<double* [6], Kokkos::LayoutRight, MemSpace>;
using DoubleVecView = Kokkos::View<double* [3], Kokkos::LayoutRight, MemSpace>;
using DoubleView = Kokkos::View<double*, MemSpace>;

namespace cluster_detail {
// Unwrapped separation of particle i from its cluster's root (image 0).
struct SeparationFromRoot {
  PosView x;
  IntView labels;
  ImageView images;
  PosReal L;
  KOKKOS_INLINE_FUNCTION void operator()(int i, double d[3]) const {
    const int r = labels(i);
    d[0] = double(x(i, 0) - x(r, 0)) + double(L) * images(i, 0);
    d[1] = double(x(i, 1) - x(r, 1));
    d[2] = double(x(i, 2) - x(r, 2)) + double(L) * images(i, 1);
  }
};
}  // namespace cluster_detail

struct ClusterTable {
  int n_clusters = 0;
  IntView index;          // per particle: its cluster in [0, n_clusters), clusters ordered by root
  IntView root;           // per cluster: smallest particle index (= label of its particles)
  IntView size;           // per cluster: number of particles
  IntView wall;           // per cluster: 1 if one of its particles is in contact with the lower wall
  IntView percolating;    // per cluster: 1 if it wraps the periodic box onto itself
  DoubleVecView centre;   // per cluster: x_cm, x and z wrapped into [0, L)
  DoubleView mean_R2;     // per cluster: <R^2> of its particles, m^2
  SymTensorView gyration; // per cluster: S as defined above (trace = R_g^2), m^2
};

// Unwrapped positions: x + L * image in x and z (y has walls, never wraps).
inline void unwrap_positions(PosView x, ImageView images, Box box, int n, PosView unwrapped) {
  const PosReal L = box.L;
  Kokkos::parallel_for(
      "coagflow::cluster_unwrap", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const int i) {
        unwrapped(i, 0) = x(i, 0) + L * images(i, 0);
        unwrapped(i, 1) = x(i, 1);
        unwrapped(i, 2) = x(i, 2) + L * images(i, 1);
      });
}

// The table of clusters from labels and images (label_clusters_with_images).
inline ClusterTable measure_clusters(const Particles& P, const ContactStore& C, Box box, IntView labels,
                                     ImageView images) {
  const int n = P.n;
  const PosReal L = box.L;
  PosView x = P.x;
  RealView radius = P.radius;
  Int2View partner = C.partner;
  IntView wall_contact = C.wall_contact;

  ClusterTable t;
  IntView index("coagflow::cluster_index", n > 0 ? n : 1);
  int n_clusters = 0;
  Kokkos::parallel_scan(
      "coagflow::cluster_enumerate", Kokkos::RangePolicy<ExecSpace>(0, n),
      KOKKOS_LAMBDA(const int i, int& next, const bool final) {
        if (labels(i) == i) {
          if (final) index(i) = next;
          ++next;
        }
      },
      n_clusters);
  t.n_clusters = n_clusters;
  const int m = n_clusters > 0 ? n_clusters : 1;
  IntView root("coagflow::cluster_root", m);
  IntView size("coagflow::cluster_size", m);
  IntView wall("coagflow::cluster_wall", m);
  IntView percolating("coagflow::cluster_percolating", m);
  DoubleVecView centre("coagflow::cluster_centre", m);
  DoubleView mean_R2("coagflow::cluster_mean_R2", m);
  SymTensorView S("coagflow::cluster_gyration", m);
  DoubleVecView offset("coagflow::cluster_offset", m);  // x_cm - x_root

  Kokkos::parallel_for(
      "coagflow::cluster_index_all", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const int i) {
        if (labels(i) == i) root(index(i)) = i;
      });
  Kokkos::parallel_for(
      "coagflow::cluster_index_members", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const int i) {
        if (labels(i) != i) index(i) = index(labels(i));
      });

  const cluster_detail::SeparationFromRoot from_root{x, labels, images, L};

  // Pass 1: size, wall contact, sums of separations and of R^2; bonds that
  // disagree with their minimum image flag the cluster as percolating.
  Kokkos::parallel_for(
      "coagflow::cluster_sums", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const int i) {
        const int c = index(i);
        double d[3];
        from_root(i, d);
        Kokkos::atomic_add(&size(c), 1);
        for (int k = 0; k < 3; ++k) Kokkos::atomic_add(&offset(c, k), d[k]);
        Kokkos::atomic_add(&mean_R2(c), double(radius(i)) * double(radius(i)));
        if (wall_contact(i)) Kokkos::atomic_fetch_or(&wall(c), 1);
        for (int s = 0; s < kMaxContacts; ++s) {
          const int j = partner(i, s);
          if (j < 0 || j >= n || j == i) continue;
          const int wx = -int(math::rint((x(j, 0) - x(i, 0)) / L));
          const int wz = -int(math::rint((x(j, 2) - x(i, 2)) / L));
          if (images(j, 0) - images(i, 0) != wx || images(j, 1) - images(i, 1) != wz)
            Kokkos::atomic_fetch_or(&percolating(c), 1);
        }
      });
  Kokkos::parallel_for(
      "coagflow::cluster_means", Kokkos::RangePolicy<ExecSpace>(0, n_clusters), KOKKOS_LAMBDA(const int c) {
        const double inv = 1.0 / size(c);
        for (int k = 0; k < 3; ++k) offset(c, k) *= inv;
        mean_R2(c) *= inv;
        const int r = root(c);
        for (int k = 0; k < 3; ++k) {
          double p = double(x(r, k)) + offset(c, k);
          if (k != 1 && L > 0) p -= double(L) * math::floor(p / double(L));
          centre(c, k) = p;
        }
      });
  // Pass 2: second moments about the centre.
  Kokkos::parallel_for(
      "coagflow::cluster_moments", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const int i) {
        const int c = index(i);
        double d[3];
        from_root(i, d);
        for (int k = 0; k < 3; ++k) d[k] -= offset(c, k);
        Kokkos::atomic_add(&S(c, 0), d[0] * d[0]);
        Kokkos::atomic_add(&S(c, 1), d[1] * d[1]);
        Kokkos::atomic_add(&S(c, 2), d[2] * d[2]);
        Kokkos::atomic_add(&S(c, 3), d[0] * d[1]);
        Kokkos::atomic_add(&S(c, 4), d[0] * d[2]);
        Kokkos::atomic_add(&S(c, 5), d[1] * d[2]);
      });
  Kokkos::parallel_for(
      "coagflow::cluster_tensor", Kokkos::RangePolicy<ExecSpace>(0, n_clusters), KOKKOS_LAMBDA(const int c) {
        const double inv = 1.0 / size(c);
        for (int k = 0; k < 6; ++k) S(c, k) *= inv;
        for (int k = 0; k < 3; ++k) S(c, k) += 0.2 * mean_R2(c);  // the spheres' own extent
      });

  t.index = index;
  t.root = root;
  t.size = size;
  t.wall = wall;
  t.percolating = percolating;
  t.centre = centre;
  t.mean_R2 = mean_R2;
  t.gyration = S;
  return t;
}

// wall_attached(i) = 1 if i's cluster has a particle in contact with the lower wall.
inline void mark_wall_attached(const ClusterTable& t, int n, IntView wall_attached) {
  IntView index = t.index, wall = t.wall;
  Kokkos::parallel_for(
      "coagflow::cluster_wall_attached", Kokkos::RangePolicy<ExecSpace>(0, n),
      KOKKOS_LAMBDA(const int i) { wall_attached(i) = wall(index(i)); });
}

}  // namespace coagflow
