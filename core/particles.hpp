#pragma once
// Particle state as a structure of Kokkos Views. Positions are absolute (m);
// x and z are periodic in [0, L), y lies between the walls at 0 and L.
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "core/types.hpp"
#include "core/vec3.hpp"

namespace coagflow {

struct Particles {
  int n = 0;
  PosView x;       // position, m (double in the mixed build)
  VecView v;       // velocity, m/s
  VecView omega;   // angular velocity, rad/s
  VecView force;   // total force of the current step, N
  VecView torque;  // total torque of the current step, N m
  RealView radius; // m
  RealView mass;   // kg
  RealView inertia;// kg m^2, (2/5) m R^2
  IntView id;      // stable particle id (index at creation)

  Particles() = default;
  explicit Particles(int n_) : n(n_) {
    x = PosView("coagflow::x", n);
    v = VecView("coagflow::v", n);
    omega = VecView("coagflow::omega", n);
    force = VecView("coagflow::force", n);
    torque = VecView("coagflow::torque", n);
    radius = RealView("coagflow::radius", n);
    mass = RealView("coagflow::mass", n);
    inertia = RealView("coagflow::inertia", n);
    id = IntView("coagflow::id", n);
    // The kernels index rows as data() + 3 i (row3 in core/vec3.hpp).
    if (x.stride_0() != 3 || v.stride_0() != 3 || force.stride_0() != 3)
      throw std::logic_error("Particles: n x 3 Views must be unpadded");
  }
};

// A solid sphere's mass and moment of inertia (2/5) m R^2 from its radius as
// stored and its density, on the host: one expression for a new run and a
// resumed one, so that both hold the same bits.
inline Real sphere_mass(Real radius, double density) {
  return Real((4.0 / 3.0) * kPi * std::pow(double(radius), 3) * density);
}
inline Real sphere_inertia(Real radius, Real mass) { return Real(0.4 * double(mass) * double(radius) * double(radius)); }

// Periodic box with walls: L in every direction (the paper's cube).
// L is a PosReal: in the mixed build a float L would shift every wrapped
// difference by L's own rounding (~L/2^24), as large as the error avoided.
struct Box {
  PosReal L = 0;
  // Minimum-image difference along a periodic axis, in the type it is given.
  // Call it on the difference of two positions (PosReal) and round after.
  // Selects, not branches: the record batches' vector lanes take it too
  // (kernels/host/record_batch.hpp).
  template <class T>
  KOKKOS_FORCEINLINE_FUNCTION T wrap_delta(T d) const {
    const T half = T(0.5) * T(L);
    return d > half ? d - T(L) : (d < -half ? d + T(L) : d);
  }
  KOKKOS_INLINE_FUNCTION PosReal wrap_position(PosReal p) const {
    if (p >= L) return p - L;
    if (p < 0) return p + L;
    return p;
  }
  // The minimum-image vector from particle a to particle b of the position
  // rows x (n x 3), computed in PosReal and rounded to Real only once short.
  // An array and indices, not row pointers: GCC vectorizes the loads of
  // x[3 a + k] in the record batches' lanes, not those of (x + 3 a)[k].
  KOKKOS_FORCEINLINE_FUNCTION void delta(const PosReal* x, int a, int b, Real& dx, Real& dy, Real& dz) const {
    dx = Real(wrap_delta(x[3 * b] - x[3 * a]));
    dy = Real(x[3 * b + 1] - x[3 * a + 1]);
    dz = Real(wrap_delta(x[3 * b + 2] - x[3 * a + 2]));
  }
  // The same for a position View (its rows are unpadded: Particles checks).
  template <class Positions, class = std::enable_if_t<Kokkos::is_view<Positions>::value>>
  KOKKOS_FORCEINLINE_FUNCTION void delta(const Positions& x, int a, int b, Real& dx, Real& dy, Real& dz) const {
    delta(x.data(), a, b, dx, dy, dz);
  }
};

}  // namespace coagflow
