#pragma once
// Thermal fluctuations matched to the frictions (docs/physics.md §10): a
// friction c on a velocity (N s/m; N m s on an angular velocity) is
// accompanied, by the fluctuation-dissipation theorem, by a random force
// (torque) whose mean over a step dt has the variance 2 kT c / dt per
// component, independent between steps. With the friction taken
// implicitly, the displacement of a free particle over a step then has the
// variance 2 D dt, D = kT/c, at any dt.
#include "core/math.hpp"
#include "core/types.hpp"

namespace coagflow::law {

// The standard deviation of the step-mean random force on a friction c.
KOKKOS_INLINE_FUNCTION Real brownian_amplitude(Real kT, Real c, Real dt) {
  return math::sqrt(Real(2) * kT * c / dt);
}

}  // namespace coagflow::law
