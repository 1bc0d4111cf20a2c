#pragma once
// What happened to the clusters between two labellings (docs/outputs.md,
// events.csv), from the particles that changed cluster
// (kernels/cluster_identity.hpp). Clusters are named by their smallest
// particle id; sizes and wall flags are per name, before and after.
//
// The old and the new clusters that share particles form a bipartite graph;
// each connected piece of it is one thing that happened in the interval:
//  - several old clusters -> one new: aggregation (sizes before, size after);
//  - one old -> several new: erosion if exactly one fragment is a single
//    particle and the other holds the rest, breakage otherwise (fragment
//    sizes);
//  - several -> several (a merge and a split within one interval): an
//    aggregation into their sum followed by the breakage of that sum;
//  - wall contact: where only the new clusters of a piece touch the wall,
//    they deposited (their sizes); where only the old ones did, they
//    detached; where both do, the old clusters off the wall deposited and
//    the new ones off it detached. The sizes deposited less those detached
//    are always the piece's change in particles on the wall (n_w).
// Unchanged clusters (same members, same wall contact) make no event.
#include <string>
#include <vector>

namespace coagflow {

struct ClusterEvent {
  std::string kind;  // "aggregation", "breakage", "erosion", "deposition", "detachment"
  std::vector<int> before, after;  // cluster sizes involved, descending
};

struct ClusterTables {
  const std::vector<int>& size;  // per name
  const std::vector<int>& wall;  // per name, 0/1
};

// before_name[k], after_name[k]: the clusters of the k-th changed particle.
std::vector<ClusterEvent> classify_cluster_changes(const std::vector<int>& before_name,
                                                   const std::vector<int>& after_name, ClusterTables before,
                                                   ClusterTables after);

}  // namespace coagflow
