#pragma once
// Stokes drag and fluid torque on every particle (docs/physics.md §3, eqs. 3-4),
// for the prescribed shear flow (one-way) or the interpolated fluid (two-way).
#include "core/particles.hpp"
#include "core/vec3.hpp"
#include "kernels/laws/drag.hpp"

namespace coagflow {

// Fluid velocity and vorticity seen by each particle.
struct FlowAtParticles {
  bool prescribed = true;  // u = (G y, 0, 0), vorticity = (0, 0, -G)
  Real shear_rate = 0;
  VecView u, vorticity;    // two-way: interpolated at the particle centres
  KOKKOS_INLINE_FUNCTION Vec3 velocity(int i, Real y) const {
    return prescribed ? shear_velocity(shear_rate, y) : load3(u, i);
  }
  KOKKOS_INLINE_FUNCTION Vec3 vort(int i) const { return prescribed ? shear_vorticity(shear_rate) : load3(vorticity, i); }
  // The prescribed simple shear of rate G at height y.
  KOKKOS_FORCEINLINE_FUNCTION static Vec3 shear_velocity(Real G, Real y) { return Vec3(G * y, 0, 0); }
  KOKKOS_FORCEINLINE_FUNCTION static Vec3 shear_vorticity(Real G) { return Vec3(0, 0, -G); }
};

// Drag on each particle at its current velocity (for the fluid's reaction).
inline void drag_on_particles(const Particles& P, Real viscosity, const FlowAtParticles& flow, const VecView& out) {
  auto x = P.x;
  auto v = P.v;
  auto R = P.radius;
  const FlowAtParticles fl = flow;
  Kokkos::parallel_for(
      "coagflow::drag_on_particles", Kokkos::RangePolicy<ExecSpace>(0, P.n), KOKKOS_LAMBDA(int i) {
        store3(out, i, law::stokes_drag(viscosity, R(i), fl.velocity(i, x(i, 1)), load3(v, i)));
      });
}

}  // namespace coagflow
