#pragma once
// Full Verlet neighbour list (each pair appears in both particles' rows) in
// CSR form, built from a cell list on the device, correct across the
// periodic images in x and z; y is bounded by the walls. Rows are sorted by
// neighbour index, so the force summation order does not depend on thread
// timing and trajectories do not depend on when the list was rebuilt.
//
// Why a full list: each pair is evaluated once by its lower index and read
// back by the other particle through `mirror` (kernels/pair_forces.hpp), so
// each thread writes only its own particle's force, torque and contact
// slots: no atomics, and identical results on OpenMP and CUDA.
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

  // The same test for one particle, as a value type for fused kernels (the
  // stepper's drift kernel asks it while it moves the particle).
  struct DisplacementCheck {
    VecView x_at_build;
    Box box;
    Real half_skin2 = 0;
    KOKKOS_INLINE_FUNCTION bool moved_too_far(int i, Real x, Real y, Real z) const {
      const Real dx = box.wrap_delta(x - x_at_build(i, 0)), dy = y - x_at_build(i, 1),
                 dz = box.wrap_delta(z - x_at_build(i, 2));
      return dx * dx + dy * dy + dz * dz > half_skin2;
    }
  };
  DisplacementCheck displacement_check() const { return DisplacementCheck{x_at_build_, box, Real(0.25) * skin * skin}; }

  Kokkos::View<int*, MemSpace> offsets;    // n+1
  Kokkos::View<int*, MemSpace> neighbors;  // offsets(n)
  // mirror(k): the entry of the same pair in the partner's row (entry k of
  // row i holds j; mirror(k) is the entry of row j that holds i). Lets a pair
  // be evaluated once, by its lower index, and read back by the other.
  Kokkos::View<int*, MemSpace> mirror;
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
