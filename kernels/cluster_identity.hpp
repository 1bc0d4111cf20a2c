#pragma once
// Clusters named by their members, so that one labelling can be compared
// with the next (drivers/event_tracker.hpp): every cluster is named by the
// smallest particle id in it, which the spatial sorts that reorder the
// particles in memory do not change, and the per-cluster tables are indexed
// by that name. All on the device; what changed between two labellings is
// compacted there, so only the changed particles travel to the host.
#include <Kokkos_Core.hpp>
#include <vector>

#include "core/contacts.hpp"
#include "core/particles.hpp"
#include "core/types.hpp"
#include "kernels/cluster_labels.hpp"

namespace coagflow {

// Indexed by particle id (0 ... n-1):
struct ClusterIdentity {
  IntView name;  // per particle id: the smallest id in its cluster
  IntView size;  // per name: the cluster's particle count (0 where no cluster has that name)
  IntView wall;  // per name: 1 if a particle of the cluster is in contact with the lower wall

  explicit ClusterIdentity(int n = 0)
      : name("coagflow::cluster_name", n), size("coagflow::cluster_size", n), wall("coagflow::cluster_wall", n) {}
  int n() const { return int(name.extent(0)); }
};

// The identity of the clusters of the bond graph C.partner. root_scratch
// (at least P.n entries) is overwritten.
inline void identify_clusters(const Particles& P, const ContactStore& C, IntView root_scratch, ClusterIdentity& out) {
  const int n = P.n;
  label_clusters(C, n, root_scratch);
  IntView root = root_scratch, id = P.id, wall_contact = C.wall_contact;
  IntView name = out.name, size = out.size, wall = out.wall;
  // Smallest id per root, kept in the root's slot of `size` for the moment.
  Kokkos::deep_copy(size, n);
  Kokkos::parallel_for(
      "coagflow::cluster_smallest_id", Kokkos::RangePolicy<ExecSpace>(0, n),
      KOKKOS_LAMBDA(const int i) { Kokkos::atomic_fetch_min(&size(root(i)), id(i)); });
  Kokkos::parallel_for(
      "coagflow::cluster_name", Kokkos::RangePolicy<ExecSpace>(0, n),
      KOKKOS_LAMBDA(const int i) { name(id(i)) = size(root(i)); });
  Kokkos::deep_copy(size, 0);
  Kokkos::deep_copy(wall, 0);
  Kokkos::parallel_for(
      "coagflow::cluster_size_and_wall", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const int i) {
        const int c = name(id(i));
        Kokkos::atomic_add(&size(c), 1);
        if (wall_contact(i)) Kokkos::atomic_fetch_or(&wall(c), 1);
      });
}

// The particles whose cluster changed from `before` to `after` (another
// name, or the same name and another wall contact), as (id, name before,
// name after) in id order, copied to the host.
struct ClusterChanges {
  std::vector<int> id, before, after;
};

namespace cluster_detail {
struct Changed {
  IntView nb, na, wb, wa;
  KOKKOS_INLINE_FUNCTION bool operator()(const int k) const { return nb(k) != na(k) || wb(nb(k)) != wa(na(k)); }
};
}  // namespace cluster_detail

inline ClusterChanges changed_particles(const ClusterIdentity& before, const ClusterIdentity& after) {
  const int n = after.n();
  const cluster_detail::Changed changed{before.name, after.name, before.wall, after.wall};
  IntView nb = before.name, na = after.name;
  IntView offset("coagflow::cluster_change_offset", n + 1);
  Kokkos::parallel_scan(
      "coagflow::cluster_change_scan", Kokkos::RangePolicy<ExecSpace>(0, n),
      KOKKOS_LAMBDA(const int k, int& sum, const bool final) {
        if (final) offset(k) = sum;
        sum += changed(k) ? 1 : 0;
        if (final && k == n - 1) offset(n) = sum;
      });
  int count = 0;
  if (n > 0) Kokkos::deep_copy(count, Kokkos::subview(offset, n));
  Kokkos::View<int* [3], Kokkos::LayoutRight, MemSpace> packed("coagflow::cluster_changes", count);
  Kokkos::parallel_for(
      "coagflow::cluster_change_pack", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const int k) {
        if (!changed(k)) return;
        const int at = offset(k);
        packed(at, 0) = k;
        packed(at, 1) = nb(k);
        packed(at, 2) = na(k);
      });
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), packed);
  ClusterChanges out;
  for (int r = 0; r < count; ++r) {
    out.id.push_back(h(r, 0));
    out.before.push_back(h(r, 1));
    out.after.push_back(h(r, 2));
  }
  return out;
}

}  // namespace coagflow
