#pragma once
// van der Waals attraction of Hamaker spheres (docs/physics.md §6, eqs. 9-10).
//
// Forces are scalar normal forces, positive = repulsive, so van der Waals is
// negative. Gaps h (sphere-sphere) and H (sphere-wall) are surface gaps in m
// and must be > 0: the contact model caps them at h0 / h_min before calling.
//
// Everything is evaluated in lengths scaled by the sphere size, so that the
// eighth powers of nanometre gaps never underflow in single precision.
#include "core/math.hpp"
#include "core/types.hpp"

namespace coagflow::law {

namespace detail {

// Shape function of the Hamaker energy, U = -(A/6) f(t), written in the one
// variable both geometries share: t = 4 Ri Rj / ((h+2Ri)(h+2Rj)) for two
// spheres, t = 2R/(H+2R) for sphere-wall (the Rj -> infinity limit), t in (0,1].
// Closed form: f = t(2-t)/(2(1-t)) + ln(1-t); its Taylor series is
// f = sum_{n>=3} (1/2 - 1/n) t^n. Far off (small t) the closed form cancels to
// ~t^3/6, so there the series is used; one_minus_t is passed separately
// because near contact 1 - t must not be formed by subtraction.
KOKKOS_INLINE_FUNCTION Real hamaker_shape(Real t, Real one_minus_t) {
  if (t < Real(0.25)) {
    // 30 terms: truncation ~3 t^27 relative, below double epsilon at t = 0.25.
    Real sum = 0;
    for (int n = 30; n >= 3; --n) sum = sum * t + (Real(0.5) - Real(1) / Real(n));
    return sum * t * t * t;
  }
  return t * (Real(2) - t) / (Real(2) * one_minus_t) + math::log(one_minus_t);
}

}  // namespace detail

// Sphere-sphere force, eq. 9 (unequal radii), u = h + Ri + Rj:
// F = -(32/3) A Ri^3 Rj^3 u / ((u^2-(Ri+Rj)^2)^2 (u^2-(Ri-Rj)^2)^2).
// u^2-(Ri+Rj)^2 = h(h+2(Ri+Rj)) and u^2-(Ri-Rj)^2 = (h+2Ri)(h+2Rj) avoid the
// cancellation of the textbook form at nanometre gaps.
KOKKOS_INLINE_FUNCTION Real vdw_pp_force(Real h, Real Ri, Real Rj, Real A) {
  const Real s = Ri + Rj;
  const Real hs = h / s, ri = Ri / s, rj = Rj / s;
  const Real a = hs * (hs + Real(2));
  const Real b = (hs + Real(2) * ri) * (hs + Real(2) * rj);
  const Real rirj = ri * rj;
  return -(Real(32) / Real(3)) * (A / s) * rirj * rirj * rirj * (hs + Real(1)) /
         (a * a * b * b);
}

// Hamaker sphere-sphere energy
// U = -(A/6)[2RiRj/(u^2-(Ri+Rj)^2) + 2RiRj/(u^2-(Ri-Rj)^2) + ln((u^2-(Ri+Rj)^2)/(u^2-(Ri-Rj)^2))],
// zero at infinite separation; vdw_pp_force = -dU/dh.
KOKKOS_INLINE_FUNCTION Real vdw_pp_energy(Real h, Real Ri, Real Rj, Real A) {
  const Real s = Ri + Rj;
  const Real hs = h / s, ri = Ri / s, rj = Rj / s;
  const Real a = hs * (hs + Real(2));
  const Real b = (hs + Real(2) * ri) * (hs + Real(2) * rj);
  return -(A / Real(6)) * detail::hamaker_shape(Real(4) * ri * rj / b, a / b);
}

// Sphere-wall force, eq. 10: F = -2 A R^3 / (3 H^2 (H+2R)^2)  (~ -A R/(6H^2)).
KOKKOS_INLINE_FUNCTION Real vdw_pw_force(Real H, Real R, Real A) {
  const Real hs = H / R;
  const Real p = hs * (hs + Real(2));
  return -(Real(2) / Real(3)) * (A / R) / (p * p);
}

// Sphere-half-space energy U = -(A/6)[R/H + R/(H+2R) + ln(H/(H+2R))];
// vdw_pw_force = -dU/dH.
KOKKOS_INLINE_FUNCTION Real vdw_pw_energy(Real H, Real R, Real A) {
  const Real hs = H / R;
  const Real q = hs + Real(2);
  return -(A / Real(6)) * detail::hamaker_shape(Real(2) / q, hs / q);
}

}  // namespace coagflow::law
