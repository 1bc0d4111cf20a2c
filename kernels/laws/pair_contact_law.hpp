#pragma once
// The law of one particle-particle contact, as a pure function: from the
// pair's state at the start of the step (normal, overlap, velocities, JKR
// root, springs) to the force on a, the torques on a and b and the updated
// springs: JKR (or Hertz) normal force, normal damping, sliding, twisting
// and rolling resistance, and the lubrication terms the caller computed.
//
// PairEvaluator calls it one contact at a time (on a GPU, and on a CPU for
// the scenes that switch part of the model off) or, on a CPU, for batches
// of contacts in one vector loop (kernels/pair_forces.hpp): the same
// function either way, so both give the same bits.
#include "core/vec3.hpp"
#include "kernels/laws/electrostatic.hpp"
#include "kernels/laws/interaction_params.hpp"
#include "kernels/laws/jkr.hpp"
#include "kernels/laws/tangential.hpp"
#include "kernels/laws/vdw.hpp"

namespace coagflow::law {

// A pair contact's history, in the pair's canonical orientation (seen from a).
using PairSprings = ContactSprings;

// What the pair's lubrication adds (the caller computes the coefficients:
// they need the logarithm of the gap, which has no vector form here).
struct PairLubricationTerms {
  bool normal_in_force = false;  // explicit normal lubrication: F_n += c w_n
  Real c = 0;                    // normal coefficient (N s/m)
  Vec3 tangential;               // tangential lubrication force on a
};

struct PairContactLoad {
  Vec3 force_a;   // force on a (b gets the negative)
  Vec3 torque_a;  // torque on a
  Vec3 torque_b;  // torque on b
  PairSprings springs;
  // The restoring part of dF_n/d(overlap) (>= 0), for the implicit-stiff
  // integrator's links (docs/integrators.md); the force itself is as above.
  Real normal_stiffness;
  // kImplicitContact only (else 0): the normal damping eta_N and the links
  // of the tangential springs (law::ContactLinks: s (kT dt + etaT),
  // s (kQ dt + etaQ), s (kR dt + etaR), s the share each cap keeps), which
  // the implicit solve applies at the new velocities; force_a and the
  // torques then leave them out.
  Real normal_damping;
  Real sliding_link, twisting_link, rolling_link;
};

// Lever arm of a contact force on a sphere of radius R: the contact point
// lies in the middle of the overlap, so the two arms add up to |d|. Then a
// rigidly rotating pair has w_t = 0 exactly (its springs stay relaxed) and
// the tangential force with its torques conserves angular momentum exactly;
// with arms R_a, R_b both fail by O(overlap/R).
KOKKOS_INLINE_FUNCTION Real contact_arm(Real R, Real overlap) { return R - Real(0.5) * overlap; }

// n: unit normal from a to b; root: JKR root y = sqrt(a/a0) of this overlap
// (unused for Hertz). kFull: the whole model (JKR with damping, sliding,
// twisting and rolling) whatever the switches in pp say. kImplicitContact:
// the implicit-stiff integrator's contact (the normal damping and the
// tangential springs' velocity-linear parts go to the links, see
// PairContactLoad). Without a run-time
// test of a switch, a loop of calls vectorizes (GCC 12 vectorizes no select
// on a loop-invariant condition); the caller picks kFull only when every
// switch is on, and then both instantiations compute the same thing.
template <bool kFull, bool kImplicitContact = false>
KOKKOS_FORCEINLINE_FUNCTION PairContactLoad pair_contact_load(const Vec3& n, Real overlap, Real Ra, Real Rb, Real ma,
                                                              Real mb, const Vec3& va, const Vec3& vb, const Vec3& oma,
                                                              const Vec3& omb, Real root, const PairSprings& old,
                                                              const PairLubricationTerms& lub, const PairLawParams& pp,
                                                              const JkrScales& js, Real dt) {
  PairSprings springs = old;  // a local copy: GCC's vectorizer takes no stores of whole structs in a loop
  const bool adhesive = kFull || pp.adhesive;
  const Real arm_a = contact_arm(Ra, overlap), arm_b = contact_arm(Rb, overlap);
  const Vec3 w = contact_velocity_pair(va, vb, oma, omb, arm_a, arm_b, n);
  const Real wn = dot(w, n);
  const Vec3 wt = w - wn * n;
  const Real Rstar = reduced_radius(Ra, Rb);

  Real Fn = 0;  // normal force on a, positive = repulsive (along -n)
  Vec3 Ft;      // tangential force on a
  Vec3 Ma;      // pure moments on a (twisting, rolling); -Ma on b
  const JkrContact ec =
      adhesive ? jkr_contact_from_root(root, js) : elastic_contact(overlap, false, js, Rstar, pp.Estar);
  Fn += ec.force;
  // A Hertz contact (no adhesion) keeps DLVO on as outside contact, at the
  // clamped gaps (van der Waals at h_min, the double layer at 0), so the
  // normal force is continuous when the contact forms and breaks.
  if (!kFull && !pp.adhesive && pp.hamaker > 0) Fn += vdw_pp_force(math::max(-overlap, pp.h0), Ra, Rb, pp.hamaker);
  if (!kFull && !pp.adhesive && pp.double_layer_on) Fn += edl_force(Real(0), Rstar, pp.double_layer);
  const Real mstar = ma * mb / (ma + mb);
  Real etaN = 0;
  if (kFull || pp.damping)
    etaN = adhesive ? normal_damping_coefficient_jkr(pp.damping_prefactor, mstar, js.a0, ec.root, pp.Estar)
                    : normal_damping_coefficient(pp.restitution, mstar, ec.radius, pp.Estar);
  if constexpr (!kImplicitContact) Fn += etaN * wn;  // -etaN w_n on a, written as a normal component
  ContactLinks links;
  if (kFull || pp.sliding || pp.twisting || pp.rolling) {
    const TangentialCoefficients tc =
        kFull ? tangential_coefficients_jkr(ec.radius, pp.Gstar, etaN, ec.force, js.FC, Rstar, pp.friction,
                                            pp.rolling_angle, ec.root)
              : tangential_coefficients(ec.radius, js.a0, pp.Gstar, etaN, ec.force, js.FC, Rstar, pp.friction,
                                        pp.rolling_angle, adhesive ? ec.root : Real(-1));
    // The full model is JKR, where kR = 4 F_C y^3 R* > 0 always (y >= 6^(-1/3)
    // on the stable branch): kFull tests nothing, which would keep the loop
    // from vectorizing.
    tangential_contact_load<kFull, kImplicitContact>(tc, TangentialSwitches{pp.sliding, pp.twisting, pp.rolling}, n, wt, oma - omb, old,
                                   dt, Ft, Ma, springs, links);
  }
  if (lub.normal_in_force) Fn += lub.c * wn;
  // Tangential forces turn both spheres the same way (arm n x F_t on each).
  PairContactLoad out;
  out.force_a = (-Fn) * n + Ft + lub.tangential;
  out.torque_a = arm_a * cross(n, Ft) + Ra * cross(n, lub.tangential) + Ma;
  out.torque_b = arm_b * cross(n, Ft) + Rb * cross(n, lub.tangential) - Ma;
  out.springs = springs;
  out.normal_stiffness = adhesive ? jkr_normal_stiffness(ec.root, js) : hertz_normal_stiffness(ec.radius, pp.Estar);
  out.normal_damping = kImplicitContact ? etaN : Real(0);
  out.sliding_link = links.sliding;
  out.twisting_link = links.twisting;
  out.rolling_link = links.rolling;
  return out;
}

}  // namespace coagflow::law
