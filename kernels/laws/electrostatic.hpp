#pragma once
// Electrostatic double-layer repulsion between two particles (docs/physics.md §6,
// eq. 11, unequal-radii form): U = 4 pi eps0 epsr R* psi^2 ln(1 + e^{-kappa h}).
// Positive = repulsive. Particle-particle only (walls carry no double layer).
// psi = 0 gives prefactor 0, i.e. the law switches itself off.
#include "core/math.hpp"
#include "core/types.hpp"

namespace coagflow::law {

struct DoubleLayerParams {
  Real prefactor;  // 4 pi eps0 epsr psi^2 (J/m), so U = prefactor R* ln(1 + e^{-kappa h})
  Real kappa;      // inverse Debye length (1/m)
};

// eps_r: relative permittivity of the fluid; psi: surface potential (V);
// debye_length: kappa^{-1} (m).
inline DoubleLayerParams make_double_layer(Real eps_r, Real psi, Real debye_length) {
  DoubleLayerParams p;
  p.prefactor = Real(4.0 * kPi * kVacuumPermittivity * double(eps_r) * double(psi) * double(psi));
  p.kappa = Real(1.0 / double(debye_length));
  return p;
}

// F = -dU/dh = prefactor R* kappa / (1 + e^{kappa h}); this form cannot
// overflow for either sign of h (e^{kappa h} -> inf gives 0).
KOKKOS_INLINE_FUNCTION Real edl_force(Real h, Real Rstar, DoubleLayerParams p) {
  return p.prefactor * Rstar * p.kappa / (Real(1) + math::exp(p.kappa * h));
}

// The restoring stiffness -dF/dh = kappa F e^{kappa h} / (1 + e^{kappa h}) >= 0
// (the implicit-stiff integrator), written as kappa F (1 - F/F(-inf)).
KOKKOS_INLINE_FUNCTION Real edl_stiffness(Real h, Real Rstar, DoubleLayerParams p) {
  const Real f_max = p.prefactor * Rstar * p.kappa;
  const Real F = edl_force(h, Rstar, p);
  return f_max > Real(0) ? p.kappa * F * (Real(1) - F / f_max) : Real(0);
}

// ln(1 + e^{-x}) split by the sign of x so the exponential never overflows.
KOKKOS_INLINE_FUNCTION Real edl_energy(Real h, Real Rstar, DoubleLayerParams p) {
  const Real x = p.kappa * h;
  const Real softplus = x > Real(0) ? math::log1p(math::exp(-x)) : -x + math::log1p(math::exp(x));
  return p.prefactor * Rstar * softplus;
}

}  // namespace coagflow::law
