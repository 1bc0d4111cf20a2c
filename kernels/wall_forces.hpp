#pragma once
// Particle-wall forces. Upper wall (y = L, moving at U in +x): hydration
// repulsion. Lower wall (y = 0, at rest): hydration repulsion, or van der
// Waals + JKR + tangential resistance when adhesive. Lubrication with both.
// One thread per particle; the wall contact history lives in ContactStore.
#include "core/contacts.hpp"
#include "core/particles.hpp"
#include "core/vec3.hpp"
#include "kernels/hydration.hpp"
#include "kernels/interaction_params.hpp"
#include "kernels/jkr.hpp"
#include "kernels/lubrication.hpp"
#include "kernels/tangential.hpp"
#include "kernels/vdw.hpp"

namespace coagflow {

// Normal lubrication with the walls for the implicit solve: F = -c (v - v_wall).n n, n = +-y.
struct WallLubrication {
  RealView lower, upper;  // c per particle (N s/m)
  void ensure(int n) {
    if (static_cast<int>(lower.extent(0)) < n) {
      lower = RealView("coagflow::wall_lub_lower", n);
      upper = RealView("coagflow::wall_lub_upper", n);
    }
  }
};

struct WallForceStats {
  Real max_penetration_ratio = 0;  // largest wall overlap / R
  Real upper_wall_force_x = 0;     // x-force the upper wall exerts on the particles (N)
  int wall_contacts = 0;           // particles in JKR contact with the lower wall
};

inline WallForceStats compute_wall_forces(const Particles& P, const ContactStore& C, const InteractionParams& ip,
                                          Real dt_history, bool implicit_lubrication, WallLubrication wl) {
  auto x = P.x;
  auto v = P.v;
  auto om = P.omega;
  auto R = P.radius;
  auto mass = P.mass;
  auto F = P.force;
  auto T = P.torque;
  const WallLawParams wp = ip.wall;
  const PairLawParams pp = ip.pair;
  const law::LubricationParams lub = ip.lub;
  const bool lub_on = ip.lubrication, lub_t = ip.lubrication_tangential;
  const Real L = ip.box;
  const ContactStore cs = C;
  auto wl_lo = wl.lower;
  auto wl_up = wl.upper;

  Real max_pen = 0, upper_fx = 0;
  Real contacts = 0;  // counted in Real: every reducer of the combined reduction has one value type
  Kokkos::parallel_reduce(
      "coagflow::wall_forces", Kokkos::RangePolicy<ExecSpace>(0, P.n),
      KOKKOS_LAMBDA(int i, Real& pen, Real& fx_up, Real& ncont) {
        const Real Ri = R(i);
        const Vec3 vi = load3(v, i), wi = load3(om, i);
        Vec3 Fi, Ti;
        if (implicit_lubrication) { wl_lo(i) = 0; wl_up(i) = 0; }

        // ---- upper wall, y = L, n = +y, moving with U x ----
        {
          const Real H = L - x(i, 1) - Ri;
          if (-H / Ri > pen) pen = -H / Ri;
          const Vec3 n(0, 1, 0);
          const Vec3 vw(wp.wall_speed, 0, 0);
          if (H < wp.hydration_cutoff_gap) Fi.y -= law::hydration_force(H, Ri, wp.hydration);
          if (lub_on && H < lub.eps_out * Ri) {
            const Real c = law::lub_normal_wall_coefficient(H, Ri, lub);
            if (implicit_lubrication) wl_up(i) = c;
            else Fi.y -= c * (vi.y - vw.y);
            if (lub_t) {  // tangential slip of the translation (PHYSICS.md §5), no rotation coupling
              const law::WallShearResult ws = law::lub_wall_shear(law::tangential_part(vi - vw, n), wi, n, Ri,
                                                                  law::lub_tangential_wall_coefficient(H, Ri, lub), Real(0));
              Fi += ws.force;
              Ti += ws.torque;
              fx_up += ws.force.x;
            }
          }
        }

        // ---- lower wall, y = 0, n = -y, at rest ----
        {
          const Real H = x(i, 1) - Ri;
          if (-H / Ri > pen) pen = -H / Ri;
          const Vec3 n(0, -1, 0);
          const Vec3 vw(0, 0, 0);
          const Vec3 w = law::contact_velocity_wall(vi, vw, wi, Ri, n);
          const Real wn = dot(w, n);
          const Vec3 wt = w - wn * n;
          Real Fn = 0;  // positive = repulsive (pushes the particle along -n = +y)
          Vec3 Ft, M;
          if (!wp.lower_adhesive) {
            if (H < wp.hydration_cutoff_gap) Fn += law::hydration_force(H, Ri, wp.hydration);
          } else {
            // gamma_w = 0 makes the JKR scales zero (0/0 in the normalised
            // form): use Hertz then, with van der Waals kept on at h_min
            // during the contact, as for pairs (PHYSICS.md §6).
            const bool jkr = wp.surface_energy > 0;
            law::JkrScales js{0, 0, 0};
            if (jkr) js = law::jkr_scales(wp.surface_energy, Ri, wp.Estar);
            const Real overlap = -H;
            bool contact = cs.wall_contact(i) != 0;
            if (!jkr) contact = overlap > 0;
            else if (!contact && overlap >= 0) contact = true;
            else if (contact && overlap < -js.deltaC) contact = false;
            if (contact != (cs.wall_contact(i) != 0)) {
              cs.wall_contact(i) = contact ? 1 : 0;
              for (int c = 0; c < 3; ++c) { cs.wall_slide(i, c) = 0; cs.wall_roll(i, c) = 0; }
              cs.wall_twist(i) = 0;
            }
            if (contact) {
              ncont += 1;
              const Real ac = jkr ? law::jkr_contact_radius(overlap, js) : law::hertz_contact_radius(overlap, Ri);
              const Real Fne = jkr ? law::jkr_force(overlap, js) : law::hertz_force(overlap, Ri, wp.Estar);
              Fn += Fne;
              if (!jkr && wp.hamaker > 0) Fn += law::vdw_pw_force(math::max(H, wp.h0), Ri, wp.hamaker);
              const Real etaN = pp.damping ? law::normal_damping_coefficient(pp.restitution, mass(i), ac, wp.Estar) : Real(0);
              Fn += etaN * wn;
              const law::TangentialCoefficients tc = law::tangential_coefficients(
                  ac, js.a0, wp.Gstar, etaN, Fne, js.FC, Ri, pp.friction, pp.rolling_angle);
              if (pp.sliding) {
                const law::SlidingResult sr = law::sliding_force(load3(cs.wall_slide, i), n, wt, tc.kT, tc.etaT, tc.Fcrit, dt_history);
                Ft += sr.force;
                store3(cs.wall_slide, i, sr.spring);
              }
              if (pp.twisting) {
                const law::TwistResult tr = law::twisting_moment(cs.wall_twist(i), dot(wi, n), tc.kQ, tc.etaQ, tc.Mtw_cap, dt_history);
                M += tr.moment * n;
                cs.wall_twist(i) = tr.angle;
              }
              if (pp.rolling && tc.kR > 0) {
                const law::RollResult rr = law::rolling_moment(load3(cs.wall_roll, i), n, law::tangential_part(wi, n), tc.kR,
                                                               tc.etaR, tc.Mroll_cap, dt_history);
                M += rr.moment;
                store3(cs.wall_roll, i, rr.angle);
              }
            } else if (H < wp.dlvo_cutoff_gap && wp.hamaker > 0) {
              Fn += law::vdw_pw_force(math::max(H, wp.h0), Ri, wp.hamaker);
            }
          }
          if (lub_on && H < lub.eps_out * Ri) {
            const Real c = law::lub_normal_wall_coefficient(H, Ri, lub);
            if (implicit_lubrication) wl_lo(i) = c;
            else Fn += c * wn;
            if (lub_t) {
              const law::WallShearResult ws = law::lub_wall_shear(law::tangential_part(vi - vw, n), wi, n, Ri,
                                                                  law::lub_tangential_wall_coefficient(H, Ri, lub), Real(0));
              Fi += ws.force;
              Ti += ws.torque;
            }
          }
          Fi += (-Fn) * n + Ft;
          Ti += Ri * cross(n, Ft) + M;
        }
        F(i, 0) += Fi.x; F(i, 1) += Fi.y; F(i, 2) += Fi.z;
        T(i, 0) += Ti.x; T(i, 1) += Ti.y; T(i, 2) += Ti.z;
      },
      Kokkos::Max<Real>(max_pen), Kokkos::Sum<Real>(upper_fx), Kokkos::Sum<Real>(contacts));
  WallForceStats st;
  st.max_penetration_ratio = max_pen > 0 ? max_pen : 0;
  st.upper_wall_force_x = upper_fx;
  st.wall_contacts = static_cast<int>(contacts + Real(0.5));
  return st;
}

}  // namespace coagflow
