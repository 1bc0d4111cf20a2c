#pragma once
// Elastic-adhesive normal contact (docs/physics.md §6, eqs. 13-18): JKR in the
// Marshall (2009) normalised form, its gamma = 0 limit Hertz, the normal
// damping coefficient and the effective moduli.
//
// Sign conventions: `overlap` delta = -h (> 0 when the spheres are pressed
// together); scalar normal forces are positive = repulsive. Energies U are
// defined so that F = dU/d(overlap) = -dU/dh, i.e. the same relation
// F = -dU/dgap as for the DLVO laws.
#include "core/math.hpp"
#include "core/types.hpp"

namespace coagflow::law {

inline constexpr double kCbrt6 = 1.81712059283213965889;  // 6^{1/3}

// Effective contact moduli (docs/physics.md conventions):
// 1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j,
// 1/G* = 2(2-nu_i)(1+nu_i)/E_i + 2(2-nu_j)(1+nu_j)/E_j.
KOKKOS_INLINE_FUNCTION Real effective_young(Real Ei, Real nui, Real Ej, Real nuj) {
  return Real(1) / ((Real(1) - nui * nui) / Ei + (Real(1) - nuj * nuj) / Ej);
}
KOKKOS_INLINE_FUNCTION Real effective_shear(Real Ei, Real nui, Real Ej, Real nuj) {
  return Real(1) / (Real(2) * (Real(2) - nui) * (Real(1) + nui) / Ei +
                    Real(2) * (Real(2) - nuj) * (Real(1) + nuj) / Ej);
}

// --- JKR ------------------------------------------------------------------

// The reduced radius R* = Ra Rb / (Ra + Rb) of a pair.
KOKKOS_INLINE_FUNCTION Real reduced_radius(Real Ra, Real Rb) { return Ra * Rb / (Ra + Rb); }

struct JkrScales {
  Real a0;      // contact radius at zero load, (9 pi gamma R*^2 / E*)^{1/3}
  Real deltaC;  // critical (pull-off) overlap scale, a0^2 / (2 6^{1/3} R*)
  Real FC;      // critical force, 3 pi gamma R*
};

// gamma > 0 required (gamma = 0 makes a0 = 0; use the Hertz functions then).
KOKKOS_INLINE_FUNCTION JkrScales jkr_scales(Real gamma, Real Rstar, Real Estar) {
  JkrScales s;
  // a0 = R* (9 pi gamma/(E* R*))^{1/3}: no R*^2-sized intermediates (float).
  s.a0 = Rstar * math::cbrt(Real(9.0 * kPi) * gamma / (Estar * Rstar));
  s.deltaC = s.a0 * (s.a0 / Rstar) / Real(2.0 * kCbrt6);
  s.FC = Real(3.0 * kPi) * gamma * Rstar;
  return s;
}

// The implicit JKR relation d = delta/deltaC = 6^{1/3} [2 x^2 - (4/3) x^{1/2}],
// x = a/a0 (used by tests and to document what jkr_x_of_d inverts).
KOKKOS_INLINE_FUNCTION Real jkr_d_of_x(Real x) {
  return Real(kCbrt6) * (Real(2) * x * x - Real(4.0 / 3.0) * math::sqrt(x));
}

// y = sqrt(x) on the stable branch, from the exact solution of the quartic
// y^4 - (2/3) y - P = 0, P = d/(2 6^{1/3}) (Ferrari; no iteration, so the
// cost is fixed and GPU friendly). d = -1 is the turning point where the
// stable and unstable branches meet (the pull-off point); below it there is
// no contact solution, so d is clamped to -1 (the caller has broken the
// contact by then).
// In double, d is also clamped to at most 1e100, far beyond any contact a
// run survives (the overlap guard stops it at a few per cent of R), so that
// the cube root's argument stays in range: the function then has no branch
// and vectorizes (PairEvaluator takes a block of roots in one loop). Forced
// inline: called out of line, it keeps the contact batches' loop from
// vectorizing, which made the pair pass 2.7x slower when GCC 12 once
// declined to inline it (perf/RESULTS.md §8, forced inlining).
KOKKOS_FORCEINLINE_FUNCTION Real jkr_sqrt_x_of_d(Real d) {
  d = math::max(d, Real(-1));
  if (sizeof(Real) == 8) d = math::min(d, Real(1e100));
  const Real P = d / Real(2.0 * kCbrt6);
  const Real D = Real(1.0 / 1296.0) + (P / Real(3)) * (P / Real(3)) * (P / Real(3));
  const Real q = math::cbrt_in_range(Real(1.0 / 36.0) + math::sqrt(math::max(D, Real(0))));
  // Real root of the resolvent cubic, written as (1/18)/(u^2 - uv + v^2) = u + v
  // to avoid the cancellation of Cardano's u + v for large |P|.
  const Real m = Real(1.0 / 18.0) / (q * q + P / Real(3) + P * P / (Real(9) * q * q));
  const Real sq = math::sqrt(Real(2) * m);
  return Real(0.5) * (sq + math::sqrt(math::max(Real(0), Real(4.0 / 3.0) / sq - sq * sq)));
}

// x = a/a0 as a function of d = delta/deltaC (closed form, docs/physics.md §6).
KOKKOS_INLINE_FUNCTION Real jkr_x_of_d(Real d) {
  const Real y = jkr_sqrt_x_of_d(d);
  return y * y;
}

// F_ne = F_C (4 x^3 - 4 x^{3/2}); valid while the contact exists (delta >= -deltaC).
KOKKOS_INLINE_FUNCTION Real jkr_force(Real overlap, JkrScales s) {
  const Real y = jkr_sqrt_x_of_d(overlap / s.deltaC);
  const Real y3 = y * y * y;
  return Real(4) * s.FC * y3 * (y3 - Real(1));
}

KOKKOS_INLINE_FUNCTION Real jkr_contact_radius(Real overlap, JkrScales s) {
  return s.a0 * jkr_x_of_d(overlap / s.deltaC);
}

// Both at once from one root of the quartic (the contact kernels need both;
// the root's cube root is the costliest operation of a contact).
struct JkrContact {
  Real radius;  // a
  Real force;   // F_ne, positive = repulsive
  Real root;    // JKR: y = sqrt(a/a0), from which the damping and rolling
                // coefficients follow without more roots; Hertz: 0
};
// From the root y = jkr_sqrt_x_of_d(overlap / deltaC), when the caller has it.
KOKKOS_FORCEINLINE_FUNCTION JkrContact jkr_contact_from_root(Real y, JkrScales s) {
  const Real y3 = y * y * y;
  return JkrContact{s.a0 * y * y, Real(4) * s.FC * y3 * (y3 - Real(1)), y};
}
KOKKOS_INLINE_FUNCTION JkrContact jkr_contact(Real overlap, JkrScales s) {
  return jkr_contact_from_root(jkr_sqrt_x_of_d(overlap / s.deltaC), s);
}

// The restoring part of the normal stiffness dF/d(overlap) of a JKR contact
// at root y (the implicit-stiff integrator, docs/integrators.md): from
// F = F_C (4x^3 - 4x^{3/2}) and d = 6^{1/3} (2x^2 - (4/3) x^{1/2}), x = y^2,
//   dF/ddelta = (F_C/deltaC) (12 y^5 - 6 y^2) / (6^{1/3} (4 y^3 - 2/3)).
// Zero where the force softens (x < 2^{-2/3}: dF/ddelta < 0 between the
// turning point of the force and the pull-off point), so the linearised
// system stays positive definite. At zero load (y = 1) it is 0.991 F_C/deltaC.
KOKKOS_FORCEINLINE_FUNCTION Real jkr_normal_stiffness(Real y, JkrScales s) {
  const Real y2 = y * y, y3 = y2 * y;
  const Real num = Real(12) * y3 * y2 - Real(6) * y2;  // > 0 iff y^3 > 1/2
  // The denominator vanishes at the pull-off point y^3 = 1/6, below the
  // softening range: there the numerator is negative and the select gives 0.
  const Real den = Real(kCbrt6) * math::max(Real(4) * y3 - Real(2.0 / 3.0), Real(1e-30));
  return num > Real(0) ? (s.FC / s.deltaC) * num / den : Real(0);
}

// Johnson's total energy (elastic minus work of adhesion) along the JKR
// equilibrium curve, as the integral of F d(overlap) in x:
// U = F_C deltaC 6^{1/3} [(16/5) x^5 - (16/3) x^{7/2} + (4/3) x^2].
// Zero is the unstrained touching state (a = 0, delta = 0). Reference values:
// U(0) = -0.847 F_C deltaC (stable branch), U(-deltaC) = +0.089 F_C deltaC.
KOKKOS_INLINE_FUNCTION Real jkr_energy(Real overlap, JkrScales s) {
  const Real y = jkr_sqrt_x_of_d(overlap / s.deltaC);
  const Real x = y * y;
  const Real x2 = x * x;
  const Real poly = Real(16.0 / 5.0) * x2 * x2 * x - Real(16.0 / 3.0) * x2 * x * y +
                    Real(4.0 / 3.0) * x2;
  return s.FC * s.deltaC * Real(kCbrt6) * poly;
}

// --- Hertz (gamma = 0) ---------------------------------------------------

KOKKOS_INLINE_FUNCTION Real hertz_contact_radius(Real overlap, Real Rstar) {
  return overlap > Real(0) ? math::sqrt(Rstar * overlap) : Real(0);
}
// F = (4/3) E* sqrt(R*) delta^{3/2}, 0 for delta <= 0.
KOKKOS_INLINE_FUNCTION Real hertz_force(Real overlap, Real Rstar, Real Estar) {
  return Real(4.0 / 3.0) * Estar * hertz_contact_radius(overlap, Rstar) * math::max(overlap, Real(0));
}
// dF/d(overlap) = 2 E* a (a = sqrt(R* delta)), the restoring stiffness of a Hertz contact.
KOKKOS_INLINE_FUNCTION Real hertz_normal_stiffness(Real contact_radius, Real Estar) {
  return Real(2) * Estar * contact_radius;
}
// U = (8/15) E* sqrt(R*) delta^{5/2}.
KOKKOS_INLINE_FUNCTION Real hertz_energy(Real overlap, Real Rstar, Real Estar) {
  const Real d = math::max(overlap, Real(0));
  return Real(8.0 / 15.0) * Estar * hertz_contact_radius(overlap, Rstar) * d * d;
}

// The elastic normal contact of a pair or a wall: JKR when adhesive (gamma >
// 0), else Hertz. Radius and force, as jkr_contact.
KOKKOS_INLINE_FUNCTION JkrContact elastic_contact(Real overlap, bool adhesive, JkrScales s, Real Rstar, Real Estar) {
  if (adhesive) return jkr_contact(overlap, s);
  return JkrContact{hertz_contact_radius(overlap, Rstar), hertz_force(overlap, Rstar, Estar), Real(0)};
}

// --- Normal damping ------------------------------------------------------

// Tsuji's fit alpha(e) for a Hertzian dashpot with restitution e in [0, 1]
// (alpha(1) ~ 0).
KOKKOS_INLINE_FUNCTION Real damping_alpha(Real e) {
  return Real(1.2728) +
         e * (Real(-4.2783) +
              e * (Real(11.087) +
                   e * (Real(-22.348) + e * (Real(27.467) + e * (Real(-18.022) + e * Real(4.8218))))));
}

// eta_N = sqrt(2) alpha(e) sqrt(m* k_N), k_N = (4/3) E* a (a = contact radius).
// The sqrt(2) is Tsuji's effective-mass convention as in LAMMPS [docs/physics.md].
KOKKOS_INLINE_FUNCTION Real damping_prefactor(Real e) { return Real(1.41421356237309504880) * damping_alpha(e); }
KOKKOS_INLINE_FUNCTION Real normal_damping_coefficient(Real e, Real mstar, Real a, Real Estar) {
  const Real kN = Real(4.0 / 3.0) * Estar * a;
  return damping_prefactor(e) * math::sqrt(mstar * kN);
}

// The same for a JKR contact from its root y = sqrt(a/a0) (JkrContact::root):
// sqrt(m* (4/3) E* a0 y^2) = sqrt(m* (4/3) E* a0) y. The square root no
// longer waits for the JKR root, which shortens a contact's longest chain of
// dependent operations. prefactor = damping_prefactor(e), cached per scene.
KOKKOS_FORCEINLINE_FUNCTION Real normal_damping_coefficient_jkr(Real prefactor, Real mstar, Real a0, Real y,
                                                                Real Estar) {
  return prefactor * math::sqrt(mstar * (Real(4.0 / 3.0) * Estar * a0)) * y;
}

}  // namespace coagflow::law
