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
#include "core/vec3.hpp"

namespace coagflow {

class NeighborList {
 public:
  // cutoff: largest centre distance at which any pair interacts (m);
  // skin: extra margin (m); the list holds pairs closer than cutoff + skin.
  NeighborList(int n, Real cutoff, Real skin, Box box);

  void build(const Particles& P);

  // The rebuild test of the stepper, which knows the imposed shear: in
  // simple shear u = G y x every particle drifts by G y t along x, so the
  // plain test (some particle moved more than skin/2) fires after skin / (2 G L) (every step or two at
  // N ~ 1e6, where G L is tens of m/s), although neighbours move together.
  // Split each displacement since the build into the affine part G y0 t x
  // (y0: height at the build) and the rest d_i. A pair that was not listed
  // (|s0| >= cutoff + skin) but interacts now (|s| < cutoff) has
  // |y_i - y_j| < cutoff + 2 d at both times, so its relative displacement
  // is at most G (cutoff + 2 d) t + 2 d, with d = max_i |d_i|. The list is
  // therefore complete while G (cutoff + 2 d) t + 2 d <= skin (list_valid).
  // With G = 0 this is the plain test. Rigorous for any motion: the fluid's
  // deviation from simple shear is part of d.
  struct DisplacementCheck {
    PosView x_at_build;
    Box box;
    Real affine_shift = 0;  // G t: x-drift per unit height since the build
    // |d_i|^2 of the particle now at (x, y, z).
    KOKKOS_INLINE_FUNCTION Real nonaffine2(int i, PosReal x, PosReal y, PosReal z) const {
      return nonaffine2_from(row3(x_at_build, i), box, affine_shift, x, y, z);
    }
    // The same from the particle's position at the build, x0 (3 values).
    KOKKOS_FORCEINLINE_FUNCTION static Real nonaffine2_from(const PosReal* x0, const Box& box, Real affine_shift,
                                                            PosReal x, PosReal y, PosReal z) {
      const PosReal y0 = x0[1];
      const Real dx = Real(box.wrap_delta(x - x0[0] - affine_shift * y0)), dy = Real(y - y0),
                 dz = Real(box.wrap_delta(z - x0[2]));
      return dx * dx + dy * dy + dz * dz;
    }
  };
  // The positions the list was last built from.
  const PosView& build_positions() const { return x_at_build_; }
  // shear_rate G, elapsed time t since the last build.
  DisplacementCheck displacement_check(Real shear_rate, Real elapsed) const {
    return DisplacementCheck{x_at_build_, box, shear_rate * elapsed};
  }
  bool list_valid(Real max_nonaffine, Real shear_rate, Real elapsed) const {
    const Real d = max_nonaffine;
    return shear_rate * (cutoff + 2 * d) * elapsed + 2 * d <= skin;
  }

  Kokkos::View<int*, MemSpace> offsets;    // n+1
  Kokkos::View<int*, MemSpace> neighbors;  // offsets(n)
  // mirror(k): the entry of the same pair in the partner's row (entry k of
  // row i holds j; mirror(k) is the entry of row j that holds i). Lets a pair
  // be evaluated once, by its lower index, and read back by the other.
  Kokkos::View<int*, MemSpace> mirror;
  // The particles whose row holds a partner above them, ascending: the only
  // ones with work in pass 1 of the pair loop, which evaluates each pair from
  // its lower index (in a dilute scene most rows have none).
  Kokkos::View<int*, MemSpace> evaluators;
  int evaluator_count() const { return evaluators_; }
  int n = 0;
  Real cutoff = 0, skin = 0;
  Box box;
  long long builds = 0;
  int total_pairs() const { return total_; }

 private:
  int total_ = 0;
  int evaluators_ = 0;
  PosView x_at_build_;
  int nc_xz_ = 1, nc_y_ = 1;
  Kokkos::View<int*, MemSpace> cell_of_, cell_start_, cell_count_, cell_particles_;
  Kokkos::View<int*, MemSpace> row_count_;  // entries per row, before the offsets' scan
};

}  // namespace coagflow
