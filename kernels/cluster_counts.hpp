#pragma once
// The two counts behind the characteristic times t_c and t_f (docs/physics.md
// §7), cheap enough to take every few particle steps, between the
// time-series rows that measure the clusters in full
// (kernels/cluster_geometry.hpp):
//  - n_p, the particles in clusters of size >= 2, is the number of particles
//    holding a bond: the contact tables are symmetric (core/contacts.hpp), so
//    a particle with a partner is in a cluster of two or more, and one
//    without is alone. One reduction, no labels.
//  - n_w, the particles attached to the lower wall (in contact with it or
//    through their cluster), needs the clusters: labels, a flag on every
//    cluster root with a wall contact, and a count of the particles whose
//    root is flagged.
#include "core/contacts.hpp"
#include "core/types.hpp"
#include "kernels/cluster_labels.hpp"

namespace coagflow {

inline int count_particles_in_clusters(const ContactStore& C, int n) {
  int bonded = 0;
  Kokkos::parallel_reduce(
      "coagflow::count_bonded", Kokkos::RangePolicy<ExecSpace>(0, n),
      KOKKOS_LAMBDA(const int i, int& sum) { sum += C.any(i) ? 1 : 0; }, bonded);
  return bonded;
}

// labels and root_flags: at least n entries each (scratch; labels holds
// the clusters afterwards).
inline int count_wall_attached(const ContactStore& C, int n, IntView labels, IntView root_flags) {
  label_clusters(C, n, labels);
  IntView wall_contact = C.wall_contact;
  Kokkos::deep_copy(root_flags, 0);
  Kokkos::parallel_for(
      "coagflow::flag_wall_clusters", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const int i) {
        // Every writer sets the same bit: the atomic only keeps it a defined race.
        if (wall_contact(i)) Kokkos::atomic_fetch_or(&root_flags(labels(i)), 1);
      });
  int attached = 0;
  Kokkos::parallel_reduce(
      "coagflow::count_wall_attached", Kokkos::RangePolicy<ExecSpace>(0, n),
      KOKKOS_LAMBDA(const int i, int& sum) { sum += root_flags(labels(i)); }, attached);
  return attached;
}

}  // namespace coagflow
