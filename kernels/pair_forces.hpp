#pragma once
// The particle-particle loop: DLVO outside contact, JKR (or Hertz) inside,
// contact damping, sliding/twisting/rolling resistance and lubrication.
//
// Each particle i visits its full neighbour row. The pair (i, j) is always
// evaluated in its canonical orientation a = min(i, j), b = max(i, j) (n from
// a to b, force computed on a), then negated for b. Both threads therefore
// compute bit-identical pair quantities: Newton's third law holds exactly,
// and the copy of the contact history that each particle keeps stays equal
// to its partner's without any communication. Measured against a half list
// with atomics (perf/bench_pair_layout.cpp, perf/RESULTS.md): the half list is
// only 7-10% faster on the CPU, so the deterministic full list is kept.
#include "core/contacts.hpp"
#include "core/neighbor_list.hpp"
#include "core/particles.hpp"
#include "core/vec3.hpp"
#include "kernels/interaction_params.hpp"
#include "kernels/jkr.hpp"
#include "kernels/lubrication.hpp"
#include "kernels/tangential.hpp"
#include "kernels/vdw.hpp"

namespace coagflow {

// Normal lubrication of each neighbour entry, for the implicit solve.
struct LubricationLinks {
  RealView coefficient;  // c (N s/m) per neighbour-list entry; 0 when outside the window
  VecView normal;        // unit normal of the pair (either sign)
  void ensure(int entries) {
    if (static_cast<int>(coefficient.extent(0)) < entries) {
      coefficient = RealView("coagflow::lub_coefficient", entries);
      normal = VecView("coagflow::lub_normal", entries);
    }
  }
};

struct PairForceStats {
  Real max_overlap_ratio = 0;  // max overlap / min radius over pairs
  int overflow = 0;            // a particle ran out of contact slots
};

// Adds pair forces and torques into P.force / P.torque, updates contact
// histories with step dt_history (0 = evaluate without advancing springs).
// implicit_lubrication: normal lubrication goes to `links` instead of forces.
inline PairForceStats compute_pair_forces(const Particles& P, const NeighborList& nl, const ContactStore& C,
                                          const InteractionParams& ip, Real dt_history, bool implicit_lubrication,
                                          LubricationLinks links) {
  auto x = P.x;
  auto v = P.v;
  auto om = P.omega;
  auto R = P.radius;
  auto mass = P.mass;
  auto F = P.force;
  auto T = P.torque;
  auto offsets = nl.offsets;
  auto nbr = nl.neighbors;
  const Box box = nl.box;
  const PairLawParams pp = ip.pair;
  const law::LubricationParams lub = ip.lub;
  const bool lub_on = ip.lubrication, lub_t = ip.lubrication_tangential;
  const Real reach_gap = ip.pair_reach_gap;
  auto lub_c = links.coefficient;
  auto lub_n = links.normal;
  const ContactStore cs = C;

  PairForceStats stats;
  Real max_ov = 0;
  int overflow = 0;
  Kokkos::parallel_reduce(
      "coagflow::pair_forces", Kokkos::RangePolicy<ExecSpace>(0, P.n),
      KOKKOS_LAMBDA(int i, Real& ov_max, int& ovf) {
        Vec3 Fi, Ti;
        for (int k = offsets(i); k < offsets(i + 1); ++k) {
          const int j = nbr(k);
          const bool i_is_a = i < j;
          const int a = i_is_a ? i : j, b = i_is_a ? j : i;
          const Vec3 d(box.wrap_delta(x(b, 0) - x(a, 0)), x(b, 1) - x(a, 1), box.wrap_delta(x(b, 2) - x(a, 2)));
          const Real u = norm(d);
          const Real Ra = R(a), Rb = R(b);
          const Real h = u - Ra - Rb;
          int slot = cs.find(i, j);
          if (implicit_lubrication) lub_c(k) = 0;
          if (slot < 0 && h > reach_gap) continue;
          const Vec3 n = (Real(1) / u) * d;
          const Real overlap = -h;
          // Lever arms of the contact forces: the contact point lies in the
          // middle of the overlap, arm_a + arm_b = u. Then a rigidly rotating
          // pair has w_t = 0 exactly (its springs stay relaxed) and the
          // tangential force with its torques conserves angular momentum
          // exactly; with arms R_a, R_b both fail by O(overlap/R).
          const Real arm_a = Ra - Real(0.5) * overlap, arm_b = Rb - Real(0.5) * overlap;
          const Vec3 va = load3(v, a), vb = load3(v, b), oma = load3(om, a), omb = load3(om, b);
          const Vec3 w = law::contact_velocity_pair(va, vb, oma, omb, arm_a, arm_b, n);
          const Real wn = dot(w, n);
          const Vec3 wt = w - wn * n;
          const Real Rstar = Ra * Rb / (Ra + Rb);
          const Real mstar = mass(a) * mass(b) / (mass(a) + mass(b));
          const Real Rmin = math::min(Ra, Rb);
          if (overlap / Rmin > ov_max) ov_max = overlap / Rmin;

          // Contact state: JKR hysteresis (form at overlap >= 0, break below
          // -deltaC), or Hertz contact while overlapping without adhesion.
          law::JkrScales js{0, 0, 0};
          if (pp.adhesive) js = law::jkr_scales(pp.surface_energy, Rstar, pp.Estar);
          bool contact = slot >= 0;
          if (pp.adhesive) {
            if (!contact && overlap >= 0) contact = true;
            else if (contact && overlap < -js.deltaC) contact = false;
          } else {
            contact = overlap > 0;
          }
          if (contact && slot < 0) {  // new contact: take a free slot, springs start at zero
            for (int s = 0; s < kMaxContacts && slot < 0; ++s)
              if (cs.partner(i, s) < 0) slot = s;
            if (slot < 0) {
              ovf = 1;
              contact = false;
            } else {
              cs.reset_slot(i, slot, j);
            }
          } else if (!contact && slot >= 0) {  // broken: clear the history
            cs.reset_slot(i, slot, -1);
            slot = -1;
          }

          Real Fn = 0;  // normal force on a, positive = repulsive (along -n)
          Vec3 Ft;      // tangential force on a
          Vec3 Ma;      // pure moments on a (twisting, rolling); -Ma on b
          Vec3 Flub;    // tangential lubrication force on a
          if (contact) {
            const Real ac = pp.adhesive ? law::jkr_contact_radius(overlap, js) : law::hertz_contact_radius(overlap, Rstar);
            const Real Fne = pp.adhesive ? law::jkr_force(overlap, js) : law::hertz_force(overlap, Rstar, pp.Estar);
            Fn += Fne;
            if (!pp.adhesive && pp.hamaker > 0) Fn += law::vdw_pp_force(math::max(h, pp.h0), Ra, Rb, pp.hamaker);
            const Real etaN = pp.damping ? law::normal_damping_coefficient(pp.restitution, mstar, ac, pp.Estar) : Real(0);
            Fn += etaN * wn;  // -etaN w_n on a, written as a normal component
            if (pp.sliding || pp.twisting || pp.rolling) {
              const law::TangentialCoefficients tc = law::tangential_coefficients(
                  ac, js.a0, pp.Gstar, etaN, Fne, js.FC, Rstar, pp.friction, pp.rolling_angle);
              if (pp.sliding) {
                const law::SlidingResult sr =
                    law::sliding_force(Vec3(cs.slide(i, slot, 0), cs.slide(i, slot, 1), cs.slide(i, slot, 2)), n, wt,
                                       tc.kT, tc.etaT, tc.Fcrit, dt_history);
                Ft += sr.force;
                for (int c = 0; c < 3; ++c) cs.slide(i, slot, c) = sr.spring[c];
              }
              const Vec3 dOm = oma - omb;
              if (pp.twisting) {
                const law::TwistResult tr =
                    law::twisting_moment(cs.twist(i, slot), dot(dOm, n), tc.kQ, tc.etaQ, tc.Mtw_cap, dt_history);
                Ma += tr.moment * n;
                cs.twist(i, slot) = tr.angle;
              }
              if (pp.rolling && tc.kR > 0) {
                const law::RollResult rr =
                    law::rolling_moment(Vec3(cs.roll(i, slot, 0), cs.roll(i, slot, 1), cs.roll(i, slot, 2)), n,
                                        law::tangential_part(dOm, n), tc.kR, tc.etaR, tc.Mroll_cap, dt_history);
                Ma += rr.moment;
                for (int c = 0; c < 3; ++c) cs.roll(i, slot, c) = rr.angle[c];
              }
            }
          } else if (h < pp.dlvo_cutoff_gap) {
            if (pp.hamaker > 0) Fn += law::vdw_pp_force(math::max(h, pp.h0), Ra, Rb, pp.hamaker);
            if (pp.double_layer_on) Fn += law::edl_force(math::max(h, Real(0)), Rstar, pp.double_layer);
          }

          if (lub_on && h < lub.eps_out * Rmin) {
            const Real c = law::lub_normal_pair_coefficient(h, Ra, Rb, lub);
            if (implicit_lubrication) {
              lub_c(k) = c;
              store3(lub_n, k, n);
            } else {
              Fn += c * wn;
            }
            if (lub_t) {  // PHYSICS.md §5: on w with arms R_a, R_b, torques R_a n x F on a, R_b n x F on b
              const Vec3 w_lub = law::contact_velocity_pair(va, vb, oma, omb, Ra, Rb, n);
              Flub = (-law::lub_tangential_pair_coefficient(h, Ra, Rb, lub)) * law::tangential_part(w_lub, n);
            }
          }

          const Vec3 Fa = (-Fn) * n + Ft + Flub;
          const Real sign = i_is_a ? Real(1) : Real(-1);
          Fi += sign * Fa;
          // Tangential forces turn both spheres the same way (arm_i n x F_t on i, arm_j n x F_t on j).
          Ti += (i_is_a ? arm_a : arm_b) * cross(n, Ft) + (i_is_a ? Ra : Rb) * cross(n, Flub) + sign * Ma;
        }
        F(i, 0) += Fi.x; F(i, 1) += Fi.y; F(i, 2) += Fi.z;
        T(i, 0) += Ti.x; T(i, 1) += Ti.y; T(i, 2) += Ti.z;
      },
      Kokkos::Max<Real>(max_ov), Kokkos::Max<int>(overflow));
  stats.max_overlap_ratio = math::max(max_ov, Real(0));
  stats.overflow = overflow > 0 ? 1 : 0;  // the Max reducer starts from the lowest int
  return stats;
}

}  // namespace coagflow
