#pragma once
// Host-side summary of the clusters (docs/physics.md §7): counts, averaged radii
// of gyration, size histogram, percolation, shape and a fractal dimension.
// The per-particle and per-cluster work runs as Kokkos kernels
// (kernels/cluster_labels.hpp, kernels/cluster_geometry.hpp); only the
// per-cluster table is copied to the host and reduced here.
//
// Definitions (documented choices):
//  - n_clusters counts every cluster, free particles (size 1) and
//    percolating clusters included; largest likewise.
//  - n_p: particles in clusters of size >= 2 (percolating ones included).
//  - n_w: particles whose cluster holds a particle in JKR contact with the
//    lower wall.
//  - Rg_z = sqrt( sum_k i_k^2 Rg_k^2 / sum_k i_k^2 ) over all non-percolating
//    clusters, singles included (docs/physics.md's z-average).
//  - Rg_n = sqrt( sum_k Rg_k^2 / K ) over the K non-percolating clusters of
//    size >= 2 (root mean square, number-weighted).
//    Either is NaN when it has no cluster to average over.
//  - size_histogram[i] = number of clusters of size i (dense; entry 0 is 0;
//    length largest + 1; percolating clusters included).
//  - fractal_dimension: least-squares slope D of ln(i) against
//    ln(Rg / R), R = sqrt(<R^2>) of the cluster, over non-percolating clusters
//    of size >= 3, with ln(Rg / R) first averaged over the clusters of each
//    size so that every distinct size is one point (many small clusters do not
//    outweigh the few large ones). NaN with fewer than 2 distinct sizes.
//  - asphericity of a cluster from the eigenvalues l1, l2, l3 of its gyration
//    tensor S (spheres' own extent included, trace S = Rg^2):
//    A = [(l1-l2)^2 + (l2-l3)^2 + (l3-l1)^2] / [2 (l1+l2+l3)^2]
//    (Rudnick-Gaspari; 0 for isotropic, -> 1 for a rod). mean_asphericity is
//    its size-weighted mean over non-percolating clusters of size >= 3 (NaN
//    if none).
//  - largest_principal_radii: sqrt of S's eigenvalues, descending, for the
//    largest cluster (the one with the smallest root among equals); NaN if it
//    percolates.
#include <vector>

#include "core/contacts.hpp"
#include "core/particles.hpp"
#include "core/types.hpp"
#include "kernels/cluster_geometry.hpp"

namespace coagflow {

struct ClusterSummary {
  int n_clusters = 0;
  int n_p = 0;
  int n_w = 0;
  int largest = 0;
  int n_percolating = 0;
  double Rg_z = 0;  // m
  double Rg_n = 0;  // m
  std::vector<int> size_histogram;
  double fractal_dimension = 0;
  double mean_asphericity = 0;
  double largest_principal_radii[3] = {0, 0, 0};  // m, descending
};

// Principal radii (sqrt of the eigenvalues, descending) and asphericity of a
// symmetric gyration tensor given as xx, yy, zz, xy, xz, yz.
struct ClusterShape {
  double principal_radii[3];
  double asphericity;
};
ClusterShape cluster_shape(const double S[6]);

// The summary of an already measured table (copies it to the host).
ClusterSummary summarise_clusters(const ClusterTable& table);

// Labels (smallest index in each component), per-particle wall attachment,
// and the summary. labels and wall_attached must hold at least P.n entries.
ClusterSummary analyse_clusters(const Particles& P, const ContactStore& C, Box box, IntView labels,
                                IntView wall_attached);

// The same, also handing back the per-cluster table and the positions
// unwrapped along the bonds (unwrapped must hold P.n rows), for output.
ClusterSummary analyse_clusters(const Particles& P, const ContactStore& C, Box box, IntView labels,
                                IntView wall_attached, ClusterTable& table, PosView unwrapped);

}  // namespace coagflow
