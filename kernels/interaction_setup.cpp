#include "kernels/interaction_setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "kernels/laws/dlvo_join.hpp"
#include "kernels/laws/jkr.hpp"

namespace coagflow {

namespace {
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
// A solve for a join gap h0 that found no root: a scene error naming `keys`.
template <class Solve>
double join_gap(Solve&& solve, const std::string& keys) {
  try {
    return solve();
  } catch (const std::runtime_error&) {
    throw std::invalid_argument(keys + ": no gap h0 joins van der Waals to the JKR contact (F_vdW(h0) + F_el(0) = "
                                "-(8/9) F_C has no root a double can hold): these values lie far outside any "
                                "colloid's (docs/scenes.md gives the defaults)");
  }
}
// The largest gap with a pair lubrication resistance (radii up to
// R (1 + 2 spread), where placement clamps them): eps_out R_min, or with the
// Honig law honig_reach R_h (kernels/laws/lubrication.hpp).
double pair_lubrication_reach(const Scene& s) {
  const auto& l = s.lubrication;
  return (l.pair_normal == "honig" ? l.honig_reach : l.eps_out) * s.particles.radius *
         (1.0 + 2.0 * s.scene.radius_spread);
}
}  // namespace

InteractionParams make_interaction_params(const Scene& s, double L, double R) {
  InteractionParams ip;
  const auto& p = s.particles;
  const auto& w = s.walls;
  PairLawParams& pp = ip.pair;
  pp.hamaker = p.hamaker;
  pp.double_layer_on = p.surface_potential != 0.0;
  pp.double_layer_in_solve = !s.brownian.enabled;
  pp.double_layer = law::make_double_layer(p.relative_permittivity, p.surface_potential, p.debye_length);
  pp.surface_energy = p.surface_energy;
  pp.Estar = law::effective_young(p.young_modulus, p.poisson_ratio, p.young_modulus, p.poisson_ratio);
  pp.Gstar = law::effective_shear(p.young_modulus, p.poisson_ratio, p.young_modulus, p.poisson_ratio);
  pp.adhesive = p.surface_energy > 0;
  pp.restitution = p.restitution;
  pp.damping_prefactor = law::damping_prefactor(pp.restitution);
  pp.damping = p.damping;
  pp.sliding = p.sliding;
  pp.rolling = p.rolling;
  pp.twisting = p.twisting;
  pp.friction = p.friction;
  pp.rolling_angle = p.rolling_angle;
  pp.h0 = pp.adhesive ? join_gap([&] { return law::solve_h0_pair(R, R, p.hamaker, pp.double_layer, p.surface_energy,
                                                                  pp.Estar); },
                                  "keys 'particles.hamaker' = " + number(p.hamaker) + ", 'particles.surface_energy' = " +
                                      number(p.surface_energy) + ", 'particles.young_modulus' = " +
                                      number(p.young_modulus) + " and the double layer's 'particles.surface_potential' = " +
                                      number(p.surface_potential) + ", 'particles.debye_length' = " +
                                      number(p.debye_length) + " (or 'particles.ionic_strength' = " +
                                      number(p.ionic_strength) + "), 'particles.relative_permittivity' = " +
                                      number(p.relative_permittivity))
                      : p.min_gap_no_adhesion;
  if (pp.adhesive) {
    // The same expression as the pair kernel's R* = Ra Rb / (Ra + Rb), so the
    // comparison there is exact for particles of radius R.
    const Real Rp = Real(R);
    pp.uniform_rstar = Rp * Rp / (Rp + Rp);
    pp.uniform_jkr = law::jkr_scales(pp.surface_energy, pp.uniform_rstar, pp.Estar);
  }
  const bool any_dlvo = p.hamaker > 0 || pp.double_layer_on;
  pp.dlvo_cutoff_gap =
      any_dlvo ? law::dlvo_cutoff_gap_pair(R, R, p.hamaker, pp.double_layer, pp.h0, p.dlvo_cutoff) : 0.0;

  WallLawParams& wp = ip.wall;
  wp.lower_adhesive = w.lower == "adhesive";
  wp.hydration = law::HydrationParams{Real(w.hydration_F0), Real(w.hydration_delta0)};
  // Hydration decays as e^{-H/delta0}: cut where it falls to its own
  // threshold of its contact value F(0), so that the DLVO knob
  // (particles.dlvo_cutoff, which `fast` raises) leaves the wall alone.
  wp.hydration_cutoff_gap = w.hydration_delta0 * std::log(1.0 / w.hydration_cutoff);
  wp.hamaker = w.hamaker;
  wp.surface_energy = w.surface_energy;
  wp.Estar = law::effective_young(p.young_modulus, p.poisson_ratio, w.young_modulus, w.poisson_ratio);
  wp.Gstar = law::effective_shear(p.young_modulus, p.poisson_ratio, w.young_modulus, w.poisson_ratio);
  if (wp.lower_adhesive) {
    wp.h0 = w.surface_energy > 0
                ? join_gap([&] { return law::solve_h0_wall(R, w.hamaker, w.surface_energy, wp.Estar); },
                           "keys 'walls.hamaker' = " + number(w.hamaker) + ", 'walls.surface_energy' = " +
                               number(w.surface_energy) + ", 'walls.young_modulus' = " + number(w.young_modulus))
                : p.min_gap_no_adhesion;
    wp.dlvo_cutoff_gap = w.hamaker > 0 ? law::dlvo_cutoff_gap_wall(R, w.hamaker, wp.h0, p.dlvo_cutoff) : 0.0;
  }
  wp.wall_speed = s.flow.shear_rate * L;

  ip.lubrication = s.lubrication.enabled;
  ip.lubrication_tangential = s.lubrication.tangential;
  ip.brownian_kT = s.brownian.enabled ? Real(kBoltzmann * s.brownian.temperature) : Real(0);
  ip.brownian_seed = static_cast<unsigned long long>(s.scene.seed);
  ip.lub = law::LubricationParams{Real(s.flow.viscosity), Real(s.lubrication.eps_in), Real(s.lubrication.eps_out),
                                  s.lubrication.pair_normal == "honig" ? Real(s.lubrication.honig_reach) : Real(0)};
  ip.viscosity = s.flow.viscosity;
  ip.shear_rate = s.flow.shear_rate;
  ip.box = L;

  // Reach of the pair laws (surface gap): DLVO, lubrication window, JKR break.
  double reach = pp.dlvo_cutoff_gap;
  if (ip.lubrication) reach = std::max(reach, pair_lubrication_reach(s));
  if (pp.adhesive) {
    const law::JkrScales js = law::jkr_scales(p.surface_energy, 0.5 * R, pp.Estar);
    reach = std::max(reach, 1.01 * double(js.deltaC));
  }
  ip.pair_reach_gap = reach;

  // Reach of the wall laws (gap to a wall). Contacts with the adhesive wall
  // are never skipped (the kernel checks the contact flag), so the JKR break
  // distance need not be included. Radii are clamped to at most 2 R.
  double wall_reach = wp.hydration_cutoff_gap;
  if (wp.lower_adhesive) wall_reach = std::max(wall_reach, double(wp.dlvo_cutoff_gap));
  if (ip.lubrication) wall_reach = std::max(wall_reach, s.lubrication.eps_out * R * (s.scene.radius_spread > 0 ? 2.0 : 1.0));
  ip.wall_reach_gap = 1.01 * wall_reach;
  return ip;
}

void check_neighbour_reach(const Scene& s, const InteractionParams& ip) {
  const double R = s.particles.radius, L = ip.box;
  const double rmax = R * (1.0 + 2.0 * s.scene.radius_spread);  // placement clamps radii near there
  const double list = 2 * rmax + ip.pair_reach_gap + s.time.skin * R;
  if (list <= 0.5 * L) return;
  // Which law sets the reach (make_interaction_params takes the largest).
  const auto& p = s.particles;
  const double lubrication = ip.lubrication ? pair_lubrication_reach(s) : 0.0;
  const double dlvo = ip.pair.dlvo_cutoff_gap;
  std::string what;
  if (ip.pair_reach_gap > 1.000001 * std::max(dlvo, lubrication))
    what = "key 'particles.surface_energy' = " + number(p.surface_energy) + " (with 'particles.young_modulus' = " +
           number(p.young_modulus) + ") gives the JKR break distance a reach of " + number(ip.pair_reach_gap) + " m";
  else if (dlvo >= lubrication)
    what = "key 'particles.dlvo_cutoff' = " + number(p.dlvo_cutoff) + " (with 'particles.hamaker' = " +
           number(p.hamaker) + ", 'particles.surface_potential' = " + number(p.surface_potential) +
           ", 'particles.debye_length' = " + number(p.debye_length) + ") cuts DLVO off at a gap of " +
           number(ip.pair.dlvo_cutoff_gap) + " m";
  else if (s.lubrication.pair_normal == "honig")
    what = "key 'lubrication.honig_reach' = " + number(s.lubrication.honig_reach) +
           " (with 'lubrication.pair_normal' = \"honig\") gives the lubrication a reach of " + number(lubrication) + " m";
  else
    what = "key 'lubrication.eps_out' = " + number(s.lubrication.eps_out) + " gives the lubrication a reach of " +
           number(lubrication) + " m";
  throw std::invalid_argument(what + ", so the neighbour list reaches 2 Rp + that + time.skin Rp = " + number(list) +
                              " m, more than half the box (L = " + number(L) +
                              " m): lower it, or enlarge the box (scene.n_particles, scene.box)");
}

}  // namespace coagflow
