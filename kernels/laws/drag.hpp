#pragma once
// Stokes drag and fluid torque on a particle (docs/physics.md §3, eqs. 3-4):
//   F_d = 6 pi eta R (u_f - v),   M_f = pi eta (2R)^3 (omega_f/2 - Omega),
// u_f and omega_f = curl u_f taken at the particle centre. A free particle
// therefore relaxes to the local fluid velocity and to half the vorticity
// (Omega = -G/2 z in simple shear u_x = G y).
#include "core/types.hpp"
#include "core/vec3.hpp"

namespace coagflow::law {

// 6 pi eta R (N s/m): the translational relaxation time is m/(6 pi eta R).
KOKKOS_INLINE_FUNCTION Real stokes_drag_coefficient(Real viscosity, Real R) {
  return Real(6) * Real(kPi) * viscosity * R;
}

// pi eta (2R)^3 = 8 pi eta R^3 (N m s): the rotational relaxation time is
// I/(8 pi eta R^3) with I = (2/5) m R^2.
KOKKOS_INLINE_FUNCTION Real rotational_drag_coefficient(Real viscosity, Real R) {
  const Real d = Real(2) * R;
  return Real(kPi) * viscosity * d * d * d;
}

KOKKOS_INLINE_FUNCTION Vec3 stokes_drag(Real viscosity, Real R, Vec3 u_fluid, Vec3 v) {
  return stokes_drag_coefficient(viscosity, R) * (u_fluid - v);
}

KOKKOS_INLINE_FUNCTION Vec3 fluid_torque(Real viscosity, Real R, Vec3 omega_fluid, Vec3 Omega) {
  return rotational_drag_coefficient(viscosity, R) * (Real(0.5) * omega_fluid - Omega);
}

}  // namespace coagflow::law
