#pragma once
// Joining DLVO to JKR, and where DLVO may be cut off (docs/physics.md §6 [choice]).
//
// Outside contact van der Waals is evaluated at h_eff = max(h, h0), where h0
// solves F_vdW(h0) + F_el(0) = -(8/9) F_C (the JKR force at first touch,
// delta = 0), so the normal force is continuous when a contact forms. The
// double layer is evaluated at the true gap h >= 0. The host helpers below
// are solved once per pair type at set-up; dlvo_pair_force / dlvo_wall_force
// are the device-side laws that use the result.
//
// Existence of h0: F_vdW -> -infinity as h -> 0 and F_vdW -> 0 far off, while
// -(8/9) F_C - F_el(0) < 0 is a constant, so for A > 0 and gamma > 0 there is
// always exactly one root (vdW is monotone in h). A strong double layer makes
// the right-hand side more negative and h0 smaller; for psi of ~100 mV at the
// paper's values h0 falls to ~0.6 nm, and for still larger psi below
// molecular size, where the model itself stops being meaningful: the solver
// still returns the root and the caller may warn.
#include <cmath>
#include <stdexcept>

#include "core/math.hpp"
#include "core/types.hpp"
#include "kernels/laws/electrostatic.hpp"
#include "kernels/laws/jkr.hpp"
#include "kernels/laws/vdw.hpp"

namespace coagflow::law {

// Particle-particle DLVO normal force outside contact, positive = repulsive:
// van der Waals at max(h, h_cap) (h_cap = h0, or h_min without adhesion),
// double layer at max(h, 0).
KOKKOS_INLINE_FUNCTION Real dlvo_pair_force(Real h, Real h_cap, Real Ri, Real Rj, Real A,
                                            DoubleLayerParams dl) {
  const Real Rstar = reduced_radius(Ri, Rj);
  return vdw_pp_force(math::max(h, h_cap), Ri, Rj, A) + edl_force(math::max(h, Real(0)), Rstar, dl);
}

// Particle-wall: van der Waals only (no double layer at walls).
KOKKOS_INLINE_FUNCTION Real dlvo_wall_force(Real H, Real H_cap, Real R, Real A_pw) {
  return vdw_pw_force(math::max(H, H_cap), R, A_pw);
}

namespace detail {

// law::reduced_radius in double whatever Real is: the set-up solves below run
// in double (a float R* would cost the cut-off gaps their last digits).
inline double reduced_radius_exact(double Ri, double Rj) { return Ri * Rj / (Ri + Rj); }

// Root of an increasing function g with g(0+) < 0 < g(large): expand a
// bracket geometrically from `start`, then bisect to the last representable
// digit. Returns the gap (m).
template <class G>
double solve_increasing_gap(G g, double start) {
  double lo = start, hi = start;
  for (int i = 0; i < 200 && !(g(lo) < 0.0); ++i) lo *= 0.5;
  for (int i = 0; i < 200 && !(g(hi) > 0.0); ++i) hi *= 2.0;
  if (!(g(lo) < 0.0) || !(g(hi) > 0.0))
    throw std::runtime_error("solve_h0: could not bracket the root");
  for (int i = 0; i < 400; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (g(mid) < 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Outermost gap h >= h_ref at which |force(h)| falls to T = threshold |force(h_ref)|.
// `bound(h)` >= |force(h)| must be monotone decreasing (sum of magnitudes of
// monotone terms); beyond the first gap where bound < T nothing can exceed T.
// In between, a log-spaced scan finds the last gap with |force| >= T and a
// bisection refines it; a repulsive barrier and the zero of force at its
// flank are thereby handled (a bump narrower than the scan step, 1/4096 of
// the log range, could be missed).
template <class F, class B>
double outermost_threshold_gap(F force, B bound, double h_ref, double threshold) {
  const double T = threshold * std::fabs(force(h_ref));
  if (!(T > 0.0) || threshold >= 1.0) return h_ref;  // nothing to cut off
  double h_end = h_ref;
  for (int i = 0; i < 200 && bound(h_end) >= T; ++i) h_end *= 2.0;
  const int n = 4096;
  const double ratio = std::pow(h_end / h_ref, 1.0 / n);
  double lo = h_ref, hi = h_end, h = h_ref;
  for (int i = 1; i <= n; ++i) {
    const double next = (i == n) ? h_end : h * ratio;
    if (std::fabs(force(h)) >= T && std::fabs(force(next)) < T) {
      lo = h;
      hi = next;
    }
    h = next;
  }
  for (int i = 0; i < 400; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (std::fabs(force(mid)) >= T ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace detail

// h0 for a particle pair: F_vdW(h0) + F_el(0) = -(8/9) F_C, F_C = 3 pi gamma R*.
// Estar enters only through jkr_scales (F_C itself does not depend on it).
// gamma = 0 has no h0 (use the fixed h_min of docs/physics.md): throws. A = 0 has
// no van der Waals to cap: returns 0.
inline double solve_h0_pair(double Ri, double Rj, double A, DoubleLayerParams dl, double gamma,
                            double Estar) {
  if (!(gamma > 0.0)) throw std::invalid_argument("solve_h0_pair: gamma must be > 0 (use h_min for gamma = 0)");
  if (A < 0.0) throw std::invalid_argument("solve_h0_pair: Hamaker constant must be >= 0");
  if (A == 0.0) return 0.0;
  const double Rstar = detail::reduced_radius_exact(Ri, Rj);
  const double FC = double(jkr_scales(Real(gamma), Real(Rstar), Real(Estar)).FC);
  const double target = -(8.0 / 9.0) * FC - double(edl_force(Real(0), Real(Rstar), dl));
  auto g = [&](double h) { return double(vdw_pp_force(Real(h), Real(Ri), Real(Rj), Real(A))) - target; };
  return detail::solve_increasing_gap(g, 1e-9);
}

// h0 for particle-wall: F_vdW,pw(h0) = -(8/9) F_C, F_C = 3 pi gamma_w R (R* = R),
// no double layer at the wall.
inline double solve_h0_wall(double R, double A_pw, double gamma_w, double Estar) {
  if (!(gamma_w > 0.0)) throw std::invalid_argument("solve_h0_wall: gamma_w must be > 0 (use h_min for gamma_w = 0)");
  if (A_pw < 0.0) throw std::invalid_argument("solve_h0_wall: Hamaker constant must be >= 0");
  if (A_pw == 0.0) return 0.0;
  const double target = -(8.0 / 9.0) * double(jkr_scales(Real(gamma_w), Real(R), Real(Estar)).FC);
  auto g = [&](double H) { return double(vdw_pw_force(Real(H), Real(R), Real(A_pw))) - target; };
  return detail::solve_increasing_gap(g, 1e-9);
}

// DLVO cut-off gap for a pair: the outermost gap beyond which
// |F_vdW(h) + F_el(h)| < threshold |F_vdW(h_ref) + F_el(h_ref)|
// (h_ref = h0, or h_min without adhesion; docs/physics.md default threshold 1e-6).
// Returns h_ref when there is nothing to cut (zero force, threshold >= 1).
// The neighbour cut-off must cover this gap and the JKR break distance deltaC.
inline double dlvo_cutoff_gap_pair(double Ri, double Rj, double A, DoubleLayerParams dl,
                                   double h_ref, double threshold = 1e-6) {
  const double Rstar = detail::reduced_radius_exact(Ri, Rj);
  auto vdw = [&](double h) { return double(vdw_pp_force(Real(h), Real(Ri), Real(Rj), Real(A))); };
  auto edl = [&](double h) { return double(edl_force(Real(h), Real(Rstar), dl)); };
  auto force = [&](double h) { return vdw(h) + edl(h); };
  auto bound = [&](double h) { return std::fabs(vdw(h)) + std::fabs(edl(h)); };
  return detail::outermost_threshold_gap(force, bound, h_ref, threshold);
}

// DLVO (van der Waals only) cut-off gap for particle-wall.
inline double dlvo_cutoff_gap_wall(double R, double A_pw, double h_ref, double threshold = 1e-6) {
  auto force = [&](double H) { return double(vdw_pw_force(Real(H), Real(R), Real(A_pw))); };
  auto bound = [&](double H) { return std::fabs(force(H)); };
  return detail::outermost_threshold_gap(force, bound, h_ref, threshold);
}

}  // namespace coagflow::law
