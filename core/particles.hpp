#pragma once
// Particle state as a structure of Kokkos Views. Positions are absolute (m);
// x and z are periodic in [0, L), y lies between the walls at 0 and L.
#include <string>

#include "core/types.hpp"

namespace coagflow {

struct Particles {
  int n = 0;
  VecView x;       // position, m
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
    x = VecView("coagflow::x", n);
    v = VecView("coagflow::v", n);
    omega = VecView("coagflow::omega", n);
    force = VecView("coagflow::force", n);
    torque = VecView("coagflow::torque", n);
    radius = RealView("coagflow::radius", n);
    mass = RealView("coagflow::mass", n);
    inertia = RealView("coagflow::inertia", n);
    id = IntView("coagflow::id", n);
  }
};

// Periodic box with walls: L in every direction (the paper's cube).
struct Box {
  Real L = 0;
  // Minimum-image difference along a periodic axis.
  KOKKOS_INLINE_FUNCTION Real wrap_delta(Real d) const {
    if (d > Real(0.5) * L) return d - L;
    if (d < Real(-0.5) * L) return d + L;
    return d;
  }
  KOKKOS_INLINE_FUNCTION Real wrap_position(Real p) const {
    if (p >= L) return p - L;
    if (p < 0) return p + L;
    return p;
  }
};

}  // namespace coagflow
