#pragma once
// Tangential contact laws of a JKR (or Hertz) contact, Marshall 2009 form
// (docs/physics.md §6 "Tangential contact"): sliding spring-dashpot with Coulomb
// cap, twisting and rolling resistance with their caps, the coefficients,
// and the relative contact-point velocity they act on.
//
// Conventions (docs/physics.md): n is the unit vector from particle i to particle
// j (or from the particle to the wall); w = v_i - v_j + (R_i W_i + R_j W_j) x n
// (wall: w = v_i - v_wall + R_i W_i x n); every result is the load on i.
// The caller applies the reactions:
//   sliding  F on i, -F on j, torques R_i n x F on i and R_j n x F on j;
//   twisting +M n on i, -M n on j;   rolling +M on i, -M on j.
// (With these torques the dissipated power of the dashpots is -eta |w_t|^2,
// the sign check that matters.)
//
// Springs are histories the caller stores per contact (ContactStore) and
// passes back next step; each law returns the updated spring.
//
// The laws the contact batches run (kernels/host/contact_batch.hpp) are forced
// inline: one call left out of line keeps the batches' loop from
// vectorizing (perf/RESULTS.md §8, forced inlining).
#include "core/math.hpp"
#include "core/types.hpp"
#include "core/vec3.hpp"

namespace coagflow::law {

// Tangential part of a vector: a - (a.n) n  (n a unit vector).
KOKKOS_FORCEINLINE_FUNCTION Vec3 tangential_part(Vec3 a, Vec3 n) { return a - dot(a, n) * n; }

// Relative velocity of the contact point of i against that of j.
KOKKOS_FORCEINLINE_FUNCTION Vec3 contact_velocity_pair(Vec3 vi, Vec3 vj, Vec3 wi, Vec3 wj, Real Ri, Real Rj,
                                                       Vec3 n) {
  return vi - vj + cross(Ri * wi + Rj * wj, n);
}

// Relative velocity of the contact point of i against the wall (n: particle -> wall).
KOKKOS_INLINE_FUNCTION Vec3 contact_velocity_wall(Vec3 vi, Vec3 v_wall, Vec3 wi, Real Ri, Vec3 n) {
  return vi - v_wall + cross(Ri * wi, n);
}

namespace detail {
// |a| without squaring tiny SI magnitudes: moments of ~1e-21 N m square to
// below FLT_MIN, which would make the caps inexact in a float build.
KOKKOS_FORCEINLINE_FUNCTION Real scaled_norm(Vec3 a) {
  if (sizeof(Real) == 8) return norm(a);  // double: ~1e-42 squares fine (DBL_MIN ~ 2e-308)
  const Real s = math::max(math::fabs(a.x), math::max(math::fabs(a.y), math::fabs(a.z)));
  if (!(s > Real(0))) return s;
  return s * norm((Real(1) / s) * a);
}
}  // namespace detail

// A spring stored in last step's tangent plane, turned into the plane normal
// to the new n keeping its length. Zero stays zero, and so does a spring that
// has become parallel to n (no direction left to keep). For a rotation of n
// by dphi the spring follows the rotation to O(dphi^2) per step, so the error
// over a fixed angle vanishes linearly with the step (tested).
KOKKOS_FORCEINLINE_FUNCTION Vec3 project_spring(Vec3 spring, Vec3 n) {
  const Real len2 = norm2(spring);
  if (len2 <= Real(0)) return Vec3();
  const Vec3 t = tangential_part(spring, n);
  const Real t2 = norm2(t);
  // Below this (|t| ~ 1e3 round-off of |spring|) the projected direction is
  // noise: drop the spring.
  const Real tiny = sizeof(Real) == 8 ? Real(1e-24) : Real(1e-8);
  if (t2 <= len2 * tiny) return Vec3();
  return math::sqrt(len2 / t2) * t;
}

struct SlidingResult {
  Vec3 force;     // on i, tangential
  Vec3 spring;    // updated sliding spring xi (m), to store
  bool slipping;  // the Coulomb cap was active this step
};

// Sliding: xi = project(xi_old) + w_t dt; F = -kT xi - etaT w_t; if
// |F| > Fcrit, scale F to Fcrit and reset xi = -(F + etaT w_t)/kT, so that the
// stored spring with the same w_t reproduces the capped force exactly.
// w_t must be tangential (use tangential_part). With kT = 0 (zero contact
// radius) there is no spring to reset and xi is cleared.
KOKKOS_FORCEINLINE_FUNCTION SlidingResult sliding_force(Vec3 spring_old, Vec3 n, Vec3 w_t, Real kT, Real etaT,
                                                        Real Fcrit, Real dt) {
  SlidingResult r;
  r.spring = project_spring(spring_old, n) + dt * w_t;
  r.force = -kT * r.spring - etaT * w_t;
  r.slipping = false;
  const Real f = detail::scaled_norm(r.force);
  const Real cap = math::max(Fcrit, Real(0));
  if (f > cap) {
    r.slipping = true;
    r.force = (cap / f) * r.force;
    r.spring = kT > Real(0) ? Real(-1) / kT * (r.force + etaT * w_t) : Vec3();
  }
  return r;
}

// The implicit-stiff integrator's form of a tangential spring and dashpot
// (docs/integrators.md, "Stick or slip"): the spring x = P(x_old) + dt w is
// the displacement at this step's positions, and the load at the step's end
// is -k x - kappa w^{n+1}, kappa = k dt + eta, whose velocity part the
// implicit solve takes. The cap scales that law as a whole,
// s (-k x - kappa w^{n+1}) with s = min(1, cap / |trial|), the trial being
// its value at the old velocity w: the load returned is the explicit part
// -s k x, the link s kappa goes to the solve, so a slipping contact also
// answers to the new velocities (its dashpot stays implicit) and the law is
// continuous across the cap (s = 1 there), where an explicit capped load
// flips with the slip it drives once eta dt exceeds the contact's inertia.
// A capped spring is reset so that the old velocity reproduces the capped
// load, as in sliding_force; with k = 0 it is cleared. Sliding (w the slip
// w_t, k = kT) and rolling (w the tangential relative spin, k = kR) take it
// as it is, twisting in its scalar form (twisting_moment_implicit).
struct ImplicitSpringLoad {
  Vec3 load;    // on i, the explicit part -s k x: the sliding force or the rolling moment
  Vec3 spring;  // updated spring (m or rad), to store
  Real link;    // s kappa (N s/m or N m s)
};

namespace detail {
// s = min(1, cap / |trial|), the share of a linear law that a cap keeps; a
// cap of zero keeps nothing.
KOKKOS_FORCEINLINE_FUNCTION Real cap_share(Real trial_norm, Real cap) {
  cap = math::max(cap, Real(0));
  return trial_norm > cap ? cap / trial_norm : (cap > Real(0) ? Real(1) : Real(0));
}

KOKKOS_FORCEINLINE_FUNCTION ImplicitSpringLoad scaled_spring_implicit(Vec3 spring_old, Vec3 n, Vec3 w, Real k,
                                                                       Real eta, Real cap, Real dt) {
  const Vec3 x = project_spring(spring_old, n) + dt * w;
  const Real kappa = k * dt + eta;
  const Real s = cap_share(scaled_norm(-k * x - kappa * w), cap);
  ImplicitSpringLoad r;
  r.load = (-s * k) * x;
  r.link = s * kappa;
  // s = 1: x itself; otherwise -(s trial + kappa w)/k = s x + (s - 1) kappa w / k.
  r.spring = k > Real(0) ? s * x + ((s - Real(1)) * kappa / k) * w : Vec3();
  return r;
}
}  // namespace detail

// Sliding for the implicit-stiff integrator: F = s (-kT xi - kappa w_t^{n+1}),
// kappa = kT dt + etaT, s the share the Coulomb cap Fcrit keeps.
KOKKOS_FORCEINLINE_FUNCTION ImplicitSpringLoad sliding_force_implicit(Vec3 spring_old, Vec3 n, Vec3 w_t, Real kT,
                                                                      Real etaT, Real Fcrit, Real dt) {
  return detail::scaled_spring_implicit(spring_old, n, w_t, kT, etaT, Fcrit, dt);
}

struct TwistResult {
  Real moment;  // M: the twisting moment on i is +M n, on j -M n
  Real angle;   // updated twist angle theta_tw (rad), to store
  bool capped;  // the cap was active this step
};

// Twisting: theta += omega_twist dt with omega_twist = (W_i - W_j).n;
// M = -kQ theta - etaQ omega_twist; |M| <= Mcap, spring reset on the cap as
// for sliding.
KOKKOS_FORCEINLINE_FUNCTION TwistResult twisting_moment(Real angle_old, Real omega_twist, Real kQ, Real etaQ,
                                                        Real Mcap, Real dt) {
  TwistResult r;
  r.angle = angle_old + omega_twist * dt;
  r.moment = -kQ * r.angle - etaQ * omega_twist;
  const Real cap = math::max(Mcap, Real(0));
  r.capped = math::fabs(r.moment) > cap;
  if (r.capped) {
    r.moment = r.moment > Real(0) ? cap : -cap;
    r.angle = kQ > Real(0) ? -(r.moment + etaQ * omega_twist) / kQ : Real(0);
  }
  return r;
}

// Twisting for the implicit-stiff integrator, as sliding_force_implicit:
// M = s (-kQ theta - kappa omega^{n+1}), kappa = kQ dt + etaQ, s the share
// the cap keeps of the trial at the old relative spin about n; returns
// -s kQ theta and the link s kappa.
struct ImplicitTwistResult {
  Real moment, angle, link;
};
KOKKOS_FORCEINLINE_FUNCTION ImplicitTwistResult twisting_moment_implicit(Real angle_old, Real omega_twist, Real kQ,
                                                                         Real etaQ, Real Mcap, Real dt) {
  const Real theta = angle_old + omega_twist * dt;
  const Real kappa = kQ * dt + etaQ;
  const Real s = detail::cap_share(math::fabs(-kQ * theta - kappa * omega_twist), Mcap);
  ImplicitTwistResult r;
  r.moment = -s * kQ * theta;
  r.link = s * kappa;
  r.angle = kQ > Real(0) ? s * theta + (s - Real(1)) * kappa / kQ * omega_twist : Real(0);
  return r;
}

struct RollResult {
  Vec3 moment;  // on i (tangential); -moment on j
  Vec3 angle;   // updated rolling angle vector theta_R (rad), to store
  bool capped;  // the cap was active this step
};

// Rolling: theta = project(theta_old) + omega_t dt with omega_t the tangential
// part of W_i - W_j (wall: of W_i); M = -kR theta - etaR omega_t;
// |M| <= Mcap, reset on the cap as for sliding. With kR = 0 (no adhesion:
// Mcap = kR theta_crit = 0 too) the moment is zero and the angle is cleared.
KOKKOS_FORCEINLINE_FUNCTION RollResult rolling_moment(Vec3 angle_old, Vec3 n, Vec3 omega_t, Real kR, Real etaR,
                                                      Real Mcap, Real dt) {
  RollResult r;
  r.angle = project_spring(angle_old, n) + dt * omega_t;
  r.moment = -kR * r.angle - etaR * omega_t;
  const Real m = detail::scaled_norm(r.moment);
  const Real cap = math::max(Mcap, Real(0));
  r.capped = m > cap;
  if (r.capped) {
    r.moment = (cap / m) * r.moment;
    r.angle = kR > Real(0) ? Real(-1) / kR * (r.moment + etaR * omega_t) : Vec3();
  }
  return r;
}

// Rolling for the implicit-stiff integrator, as sliding_force_implicit:
// M = s (-kR theta - kappa omega_t^{n+1}), kappa = kR dt + etaR, s the
// share the cap kR theta_crit keeps (load: the moment, spring: the angle).
KOKKOS_FORCEINLINE_FUNCTION ImplicitSpringLoad rolling_moment_implicit(Vec3 angle_old, Vec3 n, Vec3 omega_t, Real kR,
                                                                       Real etaR, Real Mcap, Real dt) {
  return detail::scaled_spring_implicit(angle_old, n, omega_t, kR, etaR, Mcap, dt);
}

struct TangentialCoefficients {
  Real kT;         // sliding stiffness (N/m)
  Real etaT;       // sliding damping (N s/m)
  Real Fcrit;      // sliding cap (N)
  Real kQ;         // twisting stiffness (N m/rad)
  Real etaQ;       // twisting damping (N m s)
  Real Mtw_cap;    // twisting cap (N m)
  Real kR;         // rolling stiffness (N m/rad)
  Real etaR;       // rolling damping (N m s)
  Real Mroll_cap;  // rolling cap (N m)
};

namespace detail {
// Every coefficient, given the rolling stiffness kR.
KOKKOS_FORCEINLINE_FUNCTION TangentialCoefficients tangential_coefficients_given_kR(Real a, Real Gstar, Real etaN,
                                                                                    Real Fne, Real FC, Real Rstar,
                                                                                    Real mu, Real theta_crit, Real kR) {
  TangentialCoefficients c;
  const Real load = math::fabs(Fne + Real(2) * FC);
  c.kT = Real(8) * Gstar * a;
  c.etaT = etaN;
  c.Fcrit = mu * load;
  c.kQ = Real(0.5) * c.kT * a * a;
  c.etaQ = Real(0.5) * c.etaT * a * a;
  c.Mtw_cap = Real(2) / Real(3) * a * mu * load;
  c.kR = kR;
  c.etaR = etaN * Rstar * Rstar;
  c.Mroll_cap = c.kR * theta_crit;
  return c;
}
}  // namespace detail

// Coefficients of one contact from its current state (docs/physics.md §6):
// a contact radius, a0 zero-load JKR radius, Gstar effective shear modulus,
// etaN normal damping, Fne elastic normal force (positive = repulsive),
// FC = 3 pi gamma R* pull-off force, Rstar reduced radius, mu friction
// coefficient, theta_crit critical rolling angle.
//   kT = 8 G* a, etaT = etaN, Fcrit = mu |Fne + 2 FC|,
//   kQ = kT a^2/2, etaQ = etaT a^2/2, Mtw_cap = (2/3) a mu |Fne + 2 FC|,
//   kR = 4 FC (a/a0)^(3/2) R*, etaR = etaN R*^2, Mroll_cap = kR theta_crit.
// Without adhesion (Hertz: a0 = 0, FC = 0) the rolling spring and its cap are
// zero (kR = 0 instead of 0/0): a Hertz contact has only rolling damping, and
// that too is capped to zero by Mroll_cap = 0 in rolling_moment.
// root: sqrt(a/a0) when the caller has it (JkrContact::root), so that
// (a/a0)^(3/2) = root^3 needs no division and square root; < 0: computed here.

// A JKR contact from its root y = sqrt(a/a0): kR = 4 F_C (a/a0)^{3/2} R* =
// 4 F_C y^3 R*, no branch (the vector batches of PairEvaluator).
KOKKOS_FORCEINLINE_FUNCTION TangentialCoefficients tangential_coefficients_jkr(Real a, Real Gstar, Real etaN, Real Fne,
                                                                               Real FC, Real Rstar, Real mu,
                                                                               Real theta_crit, Real root) {
  return detail::tangential_coefficients_given_kR(a, Gstar, etaN, Fne, FC, Rstar, mu, theta_crit,
                                                  Real(4) * FC * (root * root * root) * Rstar);
}

KOKKOS_INLINE_FUNCTION TangentialCoefficients tangential_coefficients(Real a, Real a0, Real Gstar, Real etaN,
                                                                      Real Fne, Real FC, Real Rstar, Real mu,
                                                                      Real theta_crit, Real root = Real(-1)) {
  if (a0 > Real(0) && root >= Real(0))
    return tangential_coefficients_jkr(a, Gstar, etaN, Fne, FC, Rstar, mu, theta_crit, root);
  Real kR = 0;
  if (a0 > Real(0)) {
    const Real x = a / a0;
    kR = Real(4) * FC * x * math::sqrt(x) * Rstar;
  }
  return detail::tangential_coefficients_given_kR(a, Gstar, etaN, Fne, FC, Rstar, mu, theta_crit, kR);
}

// A contact's springs, in the orientation of its particle i (a pair's
// canonical orientation: seen from the lower index).
struct ContactSprings {
  Vec3 slide;      // sliding spring xi (m)
  Vec3 roll;       // rolling angle vector theta_R (rad)
  Real twist = 0;  // twisting angle (rad)
};

// Which tangential laws a contact takes (particles.sliding, .twisting,
// .rolling); kFull of tangential_contact_load takes all three whatever
// these say.
struct TangentialSwitches {
  bool sliding, twisting, rolling;
};

// What the tangential laws add to a contact: the sliding force on i (Ft),
// the pure moments on i (M: twisting and rolling; -M on j) and the updated
// springs, from the coefficients, the unit normal n, the tangential slip w_t
// of the contact point, the relative spin dOm = W_i - W_j (a wall's spin is
// zero) and the old springs. A pair contact and a wall contact take the same
// function. kFull: all three laws, no run-time switch (GCC 12 vectorizes no
// select on a loop-invariant condition: the vector batches pass true, and
// only when every switch is on). A law switched off leaves its spring as it
// was; rolling also needs a rolling spring (kR > 0: no rolling resistance
// without adhesion), which a JKR contact always has.
// The velocity-linear parts the implicit-stiff integrator takes in its
// solve (N s/m, N m s): sliding on the slip w_t, twisting on the relative
// spin about n, rolling on the tangential relative spin, each scaled by the
// share its cap keeps (*_implicit above). 0: none.
struct ContactLinks {
  Real sliding = 0, twisting = 0, rolling = 0;
};

// kImplicit: the laws of the implicit-stiff integrator (*_implicit above),
// their links in `links`; otherwise `links` is left as it was.
template <bool kFull, bool kImplicit = false>
KOKKOS_FORCEINLINE_FUNCTION void tangential_contact_load(const TangentialCoefficients& tc, TangentialSwitches on,
                                                         const Vec3& n, const Vec3& w_t, const Vec3& dOm,
                                                         const ContactSprings& old, Real dt, Vec3& Ft, Vec3& M,
                                                         ContactSprings& springs, ContactLinks& links) {
  if (kFull || on.sliding) {
    if constexpr (kImplicit) {
      const ImplicitSpringLoad sr = sliding_force_implicit(old.slide, n, w_t, tc.kT, tc.etaT, tc.Fcrit, dt);
      Ft += sr.load;
      springs.slide = sr.spring;
      links.sliding = sr.link;
    } else {
      const SlidingResult sr = sliding_force(old.slide, n, w_t, tc.kT, tc.etaT, tc.Fcrit, dt);
      Ft += sr.force;
      springs.slide = sr.spring;
    }
  }
  if (kFull || on.twisting) {
    if constexpr (kImplicit) {
      const ImplicitTwistResult tr = twisting_moment_implicit(old.twist, dot(dOm, n), tc.kQ, tc.etaQ, tc.Mtw_cap, dt);
      M += tr.moment * n;
      springs.twist = tr.angle;
      links.twisting = tr.link;
    } else {
      const TwistResult tr = twisting_moment(old.twist, dot(dOm, n), tc.kQ, tc.etaQ, tc.Mtw_cap, dt);
      M += tr.moment * n;
      springs.twist = tr.angle;
    }
  }
  if (kFull || (on.rolling && tc.kR > 0)) {
    if constexpr (kImplicit) {
      const ImplicitSpringLoad rr =
          rolling_moment_implicit(old.roll, n, tangential_part(dOm, n), tc.kR, tc.etaR, tc.Mroll_cap, dt);
      M += rr.load;
      springs.roll = rr.spring;
      links.rolling = rr.link;
    } else {
      const RollResult rr = rolling_moment(old.roll, n, tangential_part(dOm, n), tc.kR, tc.etaR, tc.Mroll_cap, dt);
      M += rr.moment;
      springs.roll = rr.angle;
    }
  }
}

}  // namespace coagflow::law
