#pragma once
// Hydration repulsion of the repulsive wall (docs/physics.md §6, eq. 8):
// V_h = pi R F0 delta0^2 e^{-H/delta0}, F_h = pi R F0 delta0 e^{-H/delta0},
// H = particle-wall surface gap, positive force = away from the wall.
// The prefactor pi R is the paper's (a strict Derjaguin sphere-plate factor
// would be 2 pi R); it is kept as published.
//
// For H < 0 the force continues linearly with its slope at H = 0,
// F = pi R F0 (delta0 - H): the exponential would overflow float below
// H ~ -26 nm and its stiffness passes the explicit stability limit near
// H ~ -1.2 nm. The energy is continued consistently (quadratic), so that
// F = -dU/dH holds everywhere.
#include "core/math.hpp"
#include "core/types.hpp"

namespace coagflow::law {

struct HydrationParams {
  Real F0;      // N/m^2 (paper: 2e8)
  Real delta0;  // decay length, m (paper: 3e-10)
};

KOKKOS_INLINE_FUNCTION Real hydration_force(Real H, Real R, HydrationParams p) {
  const Real k0 = Real(kPi) * R * p.F0;  // stiffness at contact, -dF/dH at H = 0
  if (H < Real(0)) return k0 * (p.delta0 - H);
  return k0 * p.delta0 * math::exp(-H / p.delta0);
}

// The stiffness -dF/dH >= 0 (the implicit-stiff integrator): F / delta0 for
// H >= 0, the constant k0 of the linear continuation below.
KOKKOS_INLINE_FUNCTION Real hydration_stiffness(Real H, Real R, HydrationParams p) {
  const Real k0 = Real(kPi) * R * p.F0;
  if (H < Real(0)) return k0;
  return k0 * math::exp(-H / p.delta0);
}

KOKKOS_INLINE_FUNCTION Real hydration_energy(Real H, Real R, HydrationParams p) {
  const Real k0 = Real(kPi) * R * p.F0;
  if (H < Real(0)) return k0 * (p.delta0 * p.delta0 - p.delta0 * H + Real(0.5) * H * H);
  return k0 * p.delta0 * p.delta0 * math::exp(-H / p.delta0);
}

}  // namespace coagflow::law
