#pragma once
// Full Verlet neighbour list (each pair appears in both particles' rows) in
// CSR form, built from a cell list on the device, correct across the
// periodic images in x and z; y is bounded by the walls. Rows are sorted by
// neighbour index, so the force summation order does not depend on thread
// timing and trajectories do not depend on when the list was rebuilt.
//
// Why a full list: every pair is evaluated by both of its particles in the
// same canonical orientation, so each thread writes only its own particle's
// force, torque and contact slots: no atomics, identical results on OpenMP
// and CUDA, and per-pair contact state stays consistent for free.
#include "core/particles.hpp"
#include "core/types.hpp"

namespace coagflow {

class NeighborList {
 public:
  // cutoff: largest centre distance at which any pair interacts (m);
  // skin: extra margin (m); the list holds pairs closer than cutoff + skin.
  NeighborList(int n, Real cutoff, Real skin, Box box);

  void build(const Particles& P);
  // True when some particle has moved more than skin/2 since the last build.
  bool needs_rebuild(const Particles& P) const;

  Kokkos::View<int*, MemSpace> offsets;    // n+1
  Kokkos::View<int*, MemSpace> neighbors;  // offsets(n)
  int n = 0;
  Real cutoff = 0, skin = 0;
  Box box;
  long long builds = 0;
  int total_pairs() const { return total_; }

 private:
  int total_ = 0;
  VecView x_at_build_;
  int nc_xz_ = 1, nc_y_ = 1;
  Kokkos::View<int*, MemSpace> cell_of_, cell_start_, cell_count_, cell_particles_;
};

}  // namespace coagflow
