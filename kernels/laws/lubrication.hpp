#pragma once
// Lubrication resistances of narrow gaps (docs/physics.md §5; Dance & Maxey 2003,
// Jeffrey & Onishi 1984, Cox & Brenner 1967, Goldman, Cox & Brenner 1967).
//
// The coarse fluid grid resolves none of the flow in a gap, so the singular
// part of the resistance is added pairwise, inside a window
// h_in = eps_in R <= h <= h_out = eps_out R (R = the smaller radius; a wall
// uses the particle radius): the gap is clamped at h_in below the window
// (this also covers JKR contacts, h < 0), the resistance is zero beyond h_out,
// and its value at h_out is subtracted (the outer flow carries that part), so
// every coefficient goes to zero continuously at h_out.
//
// Every function returns a scalar coefficient c >= 0 (N s/m). How to apply it
// (n from i to j, or from the particle to the wall; w the contact-point
// velocity of kernels/laws/tangential.hpp):
//   normal, pair or wall:  F_i = -c (w.n) n,  F_j = -F_i;
//   tangential, pair:      F_i = -c w_t, F_j = -F_i, torques R_i n x F_i on i
//                          and R_j n x F_i on j (as for sliding; the pair then
//                          dissipates -c |w_t|^2);
//   tangential, wall:      see lub_wall_shear below.
#include "core/math.hpp"
#include "core/types.hpp"
#include "core/vec3.hpp"

namespace coagflow::law {

struct LubricationParams {
  Real viscosity;  // fluid viscosity eta_f (Pa s)
  Real eps_in;     // inner clamp, in units of the smaller radius [choice: 0.01]
  Real eps_out;    // outer cut-off, in units of the smaller radius [choice: 0.5]
  // 0: the pair's normal resistance is Jeffrey-Onishi's squeeze inside the
  // window above. > 0: Honig's two-sphere resistance over the whole range,
  // tapered to zero between honig_reach/2 and honig_reach (gap / R_h, below).
  Real honig_reach = 0;
};

// Jeffrey-Onishi normal squeeze X(xi) for spheres of radius ratio
// lambda = R_j/R_i at xi = 2h/(R_i+R_j) (the singular terms of X11A):
// X = g1/xi + g2 ln(1/xi) + g3 xi ln(1/xi). lambda = 1 gives the equal-sphere
// 1/(4 eps) + (9/40) ln(1/eps) + (3/112) eps ln(1/eps) with eps = h/R.
KOKKOS_INLINE_FUNCTION Real lub_X(Real xi, Real lambda) {
  const Real l = lambda;
  const Real q = (Real(1) + l) * (Real(1) + l) * (Real(1) + l);
  const Real g1 = Real(2) * l * l / q;
  const Real g2 = l * (Real(1) + Real(7) * l + l * l) / (Real(5) * q);
  const Real g3 = (Real(1) + l * (Real(18) + l * (Real(-29) + l * (Real(18) + l)))) / (Real(42) * q);
  const Real L = -math::log(xi);
  return g1 / xi + g2 * L + g3 * xi * L;
}

// Log term of the Jeffrey-Onishi tangential (shear) resistance:
// Y = (4/15) lambda (2 + lambda + 2 lambda^2)/(1+lambda)^3 ln(1/xi)
// (= (1/6) ln(1/eps) for equal spheres).
KOKKOS_INLINE_FUNCTION Real lub_Y(Real xi, Real lambda) {
  const Real l = lambda;
  const Real q = (Real(1) + l) * (Real(1) + l) * (Real(1) + l);
  return Real(4) / Real(15) * l * (Real(2) + l + Real(2) * l * l) / q * (-math::log(xi));
}

namespace detail {

// The pair window in xi = 2h/(Ri+Rj): returns false beyond h_out, else the
// clamped xi and xi_out.
KOKKOS_INLINE_FUNCTION bool pair_window(Real h, Real Ri, Real Rj, LubricationParams p, Real& xi, Real& xi_out) {
  const Real rmin = math::min(Ri, Rj);
  const Real h_out = p.eps_out * rmin;
  if (!(h < h_out)) return false;  // also false for NaN
  const Real hc = math::max(h, p.eps_in * rmin);
  const Real s = Ri + Rj;
  xi = Real(2) * hc / s;
  xi_out = Real(2) * h_out / s;
  return true;
}

// The wall window in eps = H/R: false beyond eps_out, else the clamped eps.
KOKKOS_INLINE_FUNCTION bool wall_window(Real H, Real R, LubricationParams p, Real& eps) {
  const Real e = H / R;
  if (!(e < p.eps_out)) return false;
  eps = math::max(e, p.eps_in);
  return true;
}

// R_i g1, R_i g2, R_i g3 of the pair's X in the symmetric variables
// s = R_i + R_j, p = R_i R_j (see lub_normal_pair_coefficient).
struct SqueezeTerms {
  Real A, B, C;
};
KOKKOS_INLINE_FUNCTION SqueezeTerms pair_squeeze_terms(Real Ri, Real Rj) {
  const Real s = Ri + Rj;
  const Real pr = Ri * Rj;
  const Real s2 = s * s;
  const Real s3 = s2 * s;
  const Real d = s2 - Real(2) * pr;
  return {Real(2) * pr * pr / s3, pr * (s2 + Real(5) * pr) / (Real(5) * s3),
          (d * d + Real(18) * pr * s2 - Real(67) * pr * pr) / (Real(42) * s3)};
}

}  // namespace detail

// Honig, Roebersen & Wiersema (1971): two equal spheres of radius a
// approaching along their line of centres under equal and opposite forces
// move apart at 2 D0 / beta(u), u = h/a, with
//   beta(u) = (6u^2 + 13u + 2) / (6u^2 + 4u),
// a fit to Brenner's exact result that holds from contact (beta ~ 1/(2u), the
// squeeze's 6 pi eta a^2/(4h)) to far away (beta - 1 ~ 3/(2u), the two
// spheres' long-range interaction). As a pair resistance on top of both
// drags (each 6 pi eta a), beta = 1 + 2c/(6 pi eta a), so c = 3 pi eta a (beta - 1).
// Unequal spheres use a = R_h = 2 R_i R_j/(R_i + R_j), which keeps the
// squeeze's leading 6 pi eta (R_i R_j/(R_i + R_j))^2/h.
KOKKOS_INLINE_FUNCTION Real honig_beta_minus_one(Real u) {
  return (Real(9) * u + Real(2)) / (Real(6) * u * u + Real(4) * u);
}
KOKKOS_INLINE_FUNCTION Real honig_beta_slope(Real u) {  // d beta / du
  const Real q = Real(6) * u * u + Real(4) * u;
  return -(Real(54) * u * u + Real(24) * u + Real(8)) / (q * q);
}

namespace detail {

// The Honig law's taper: 1 below u_reach/2, 0 beyond u_reach, a smoothstep
// between (so c and dc/dh are continuous, which the Brownian drift needs);
// its slope in u through `slope`.
KOKKOS_INLINE_FUNCTION Real honig_taper(Real u, Real u_reach, Real& slope) {
  const Real a = Real(0.5) * u_reach;
  slope = Real(0);
  if (!(u > a)) return Real(1);
  if (!(u < u_reach)) return Real(0);
  const Real t = (u - a) / (u_reach - a);
  slope = -Real(6) * t * (Real(1) - t) / (u_reach - a);
  return Real(1) - t * t * (Real(3) - Real(2) * t);
}

KOKKOS_INLINE_FUNCTION Real honig_radius(Real Ri, Real Rj) { return Real(2) * Ri * Rj / (Ri + Rj); }

}  // namespace detail

// The gap up to which a pair has a normal resistance: eps_out R_min, or
// with the Honig law honig_reach R_h.
KOKKOS_INLINE_FUNCTION Real lub_normal_pair_reach(Real Ri, Real Rj, LubricationParams p) {
  return p.honig_reach > Real(0) ? p.honig_reach * detail::honig_radius(Ri, Rj) : p.eps_out * math::min(Ri, Rj);
}

// Honig's pair resistance (above), clamped at h_in = eps_in R_min like the
// squeeze, tapered to zero at honig_reach R_h. Symmetric in i <-> j.
KOKKOS_INLINE_FUNCTION Real lub_honig_pair_coefficient(Real h, Real Ri, Real Rj, LubricationParams p) {
  const Real a = detail::honig_radius(Ri, Rj);
  const Real u = math::max(h, p.eps_in * math::min(Ri, Rj)) / a;
  if (!(u < p.honig_reach)) return Real(0);  // also 0 for NaN
  Real ds;
  const Real s = detail::honig_taper(u, p.honig_reach, ds);
  return Real(3) * Real(kPi) * p.viscosity * a * honig_beta_minus_one(u) * s;
}

// dc/dh of lub_honig_pair_coefficient: 0 beyond the reach and where the gap is clamped.
KOKKOS_INLINE_FUNCTION Real lub_honig_pair_coefficient_slope(Real h, Real Ri, Real Rj, LubricationParams p) {
  if (!(h > p.eps_in * math::min(Ri, Rj))) return Real(0);
  const Real a = detail::honig_radius(Ri, Rj);
  const Real u = h / a;
  if (!(u < p.honig_reach)) return Real(0);
  Real ds;
  const Real s = detail::honig_taper(u, p.honig_reach, ds);
  return Real(3) * Real(kPi) * p.viscosity * (honig_beta_slope(u) * s + honig_beta_minus_one(u) * ds);
}

// Normal squeeze of a pair: c = 6 pi eta R_i [X(xi) - X(xi_out)], F_i = -c (w.n) n.
// 6 pi eta R_i X(xi, R_j/R_i) is symmetric under i <-> j (the JO coefficients
// are palindromic), so it is evaluated in the symmetric variables
// s = R_i + R_j, p = R_i R_j:
//   R_i g1 = 2 p^2/s^3,  R_i g2 = p (s^2 + 5p)/(5 s^3),
//   R_i g3 = ((s^2 - 2p)^2 + 18 p s^2 - 67 p^2)/(42 s^3),
// which makes c(h, Ri, Rj) == c(h, Rj, Ri) bit for bit, so the two
// orientations of a pair give exactly opposite forces. With honig_reach > 0
// it is Honig's resistance instead (lub_honig_pair_coefficient).
KOKKOS_INLINE_FUNCTION Real lub_normal_pair_coefficient(Real h, Real Ri, Real Rj, LubricationParams p) {
  if (p.honig_reach > Real(0)) return lub_honig_pair_coefficient(h, Ri, Rj, p);
  Real xi, xi_out;
  if (!detail::pair_window(h, Ri, Rj, p, xi, xi_out)) return Real(0);
  const detail::SqueezeTerms t = detail::pair_squeeze_terms(Ri, Rj);
  const Real L = -math::log(xi);
  const Real L_out = -math::log(xi_out);
  const Real X = t.A / xi + t.B * L + t.C * xi * L;
  const Real X_out = t.A / xi_out + t.B * L_out + t.C * xi_out * L_out;
  return math::max(Real(6) * Real(kPi) * p.viscosity * (X - X_out), Real(0));
}

// Normal squeeze sphere-wall (Cox & Brenner), eps = H/R:
// c = 6 pi eta R [f(eps) - f(eps_out)], f = 1/eps + (1/5) ln(1/eps) + (1/21) eps ln(1/eps);
// leading term 6 pi eta R^2/H. F_i = -c (w.n) n with w = v_i - v_wall.
KOKKOS_INLINE_FUNCTION Real lub_normal_wall_coefficient(Real H, Real R, LubricationParams p) {
  Real e;
  if (!detail::wall_window(H, R, p, e)) return Real(0);
  const Real eo = p.eps_out;
  const Real L = -math::log(e);
  const Real L_out = -math::log(eo);
  const Real f = Real(1) / e + L / Real(5) + e * L / Real(21);
  const Real f_out = Real(1) / eo + L_out / Real(5) + eo * L_out / Real(21);
  return math::max(Real(6) * Real(kPi) * p.viscosity * R * (f - f_out), Real(0));
}

// dc/dh of lub_normal_pair_coefficient (N s/m^2): 0 outside the window and
// where the gap is clamped (h <= h_in), else 6 pi eta (2/s) dX/dxi with
// dX/dxi = -A/xi^2 - B/xi + C (ln(1/xi) - 1). The Brownian drift of a
// lubricated pair needs it (kernels/brownian_forces.hpp).
KOKKOS_INLINE_FUNCTION Real lub_normal_pair_coefficient_slope(Real h, Real Ri, Real Rj, LubricationParams p) {
  if (p.honig_reach > Real(0)) return lub_honig_pair_coefficient_slope(h, Ri, Rj, p);
  Real xi, xi_out;
  if (!detail::pair_window(h, Ri, Rj, p, xi, xi_out)) return Real(0);
  if (!(h > p.eps_in * math::min(Ri, Rj))) return Real(0);
  const detail::SqueezeTerms t = detail::pair_squeeze_terms(Ri, Rj);
  const Real L = -math::log(xi);
  const Real dX = -t.A / (xi * xi) - t.B / xi + t.C * (L - Real(1));
  return Real(6) * Real(kPi) * p.viscosity * dX * Real(2) / (Ri + Rj);
}

// dc/dH of lub_normal_wall_coefficient: 0 outside the window and where the
// gap is clamped, else 6 pi eta df/deps, df/deps = -1/eps^2 - 1/(5 eps) + (ln(1/eps) - 1)/21.
KOKKOS_INLINE_FUNCTION Real lub_normal_wall_coefficient_slope(Real H, Real R, LubricationParams p) {
  Real e;
  if (!detail::wall_window(H, R, p, e)) return Real(0);
  if (!(H / R > p.eps_in)) return Real(0);
  const Real L = -math::log(e);
  return Real(6) * Real(kPi) * p.viscosity * (-Real(1) / (e * e) - Real(1) / (Real(5) * e) + (L - Real(1)) / Real(21));
}

// Tangential (shear) lubrication of a pair, log term only:
// c = 6 pi eta R_i [Y(xi) - Y(xi_out)], F_i = -c w_t. Symmetric form:
// R_i (4/15) lambda (2 + lambda + 2 lambda^2)/(1+lambda)^3 = (4/15) p (2 s^2 - 3p)/s^3.
KOKKOS_INLINE_FUNCTION Real lub_tangential_pair_coefficient(Real h, Real Ri, Real Rj, LubricationParams p) {
  Real xi, xi_out;
  if (!detail::pair_window(h, Ri, Rj, p, xi, xi_out)) return Real(0);
  const Real s = Ri + Rj;
  const Real pr = Ri * Rj;
  const Real G = Real(4) / Real(15) * pr * (Real(2) * s * s - Real(3) * pr) / (s * s * s);
  // ln(1/xi) - ln(1/xi_out) = ln(xi_out/xi)
  return math::max(Real(6) * Real(kPi) * p.viscosity * G * math::log(xi_out / xi), Real(0));
}

// Tangential lubrication sphere-wall (Goldman, Cox & Brenner, translation):
// c = 6 pi eta R (8/15) [ln(1/eps) - ln(1/eps_out)], acting on the
// translational slip v_i,t - v_wall,t (not on the contact-point velocity).
KOKKOS_INLINE_FUNCTION Real lub_tangential_wall_coefficient(Real H, Real R, LubricationParams p) {
  Real e;
  if (!detail::wall_window(H, R, p, e)) return Real(0);
  return math::max(Real(6) * Real(kPi) * p.viscosity * R * Real(8) / Real(15) * math::log(p.eps_out / e),
                   Real(0));
}

// Rotation-translation coupling sphere-wall (Goldman, Cox & Brenner):
// c_r = 6 pi eta R (2/15) [ln(1/eps) - ln(1/eps_out)]. It enters the force as
// -c_r R (W_i x n): the fluid in the gap drags the surface moving through it,
// like the contact-point slip but with 2/15 instead of 8/15. By reciprocity the
// same coefficient gives the torque from translation; lub_wall_shear applies
// both (and the rotation-rotation term that keeps the block positive).
KOKKOS_INLINE_FUNCTION Real lub_wall_rotation_coupling_coefficient(Real H, Real R, LubricationParams p) {
  Real e;
  if (!detail::wall_window(H, R, p, e)) return Real(0);
  return math::max(Real(6) * Real(kPi) * p.viscosity * R * Real(2) / Real(15) * math::log(p.eps_out / e),
                   Real(0));
}

struct WallShearResult {
  Vec3 force;   // on the particle, tangential
  Vec3 torque;  // on the particle
};

// The tangential lubrication load of a wall on a particle, from the two
// coefficients above (c_t = lub_tangential_wall_coefficient, c_r =
// lub_wall_rotation_coupling_coefficient, or 0 to leave the coupling off).
// v_slip = v_i - v_wall (its tangential part is taken here), W = Omega_i,
// n = particle -> wall. At log order (GCB), with U = v_slip,t, W_t = tangential W:
//   F = -c_t U - c_r R (W x n),
//   T = -c_r R (n x U) - 4 c_r R^2 W_t.
// The torque is the reciprocal of the force coupling (a symmetric resistance
// matrix; GCB's (1/10) 8 pi eta R^2 = (2/15) 6 pi eta R^2) plus GCB's rotation
// term (2/5) 8 pi eta R^3 ln = (8/15) 6 pi eta R^3 ln = 4 c_r R^2. Both come
// with the coupling, so c_r = 0 (the default) gives exactly the translation
// term -c_t U and no torque, and c_r > 0 gives a positive definite block (the
// power F.v + T.W is never positive). A force-free sphere spun at W (by an
// external torque) drifts along the wall at U = -(c_r/c_t) R W x n, a quarter
// of the rolling speed, in the rolling direction.
KOKKOS_INLINE_FUNCTION WallShearResult lub_wall_shear(Vec3 v_slip, Vec3 W, Vec3 n, Real R, Real c_t, Real c_r) {
  const Vec3 U = v_slip - dot(v_slip, n) * n;
  const Vec3 Wt = W - dot(W, n) * n;
  WallShearResult r;
  r.force = -c_t * U - (c_r * R) * cross(W, n);
  r.torque = -(c_r * R) * cross(n, U) - (Real(4) * c_r * R * R) * Wt;
  return r;
}

}  // namespace coagflow::law
