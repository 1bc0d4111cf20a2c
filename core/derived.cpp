// Derived scales of a scene (docs/physics.md §8); the rules are documented in
// docs/scenes.md, "Derived scales".
#include "core/derived.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "core/scene/scene_io.hpp"
#include "core/types.hpp"

namespace coagflow {

namespace {

using namespace scales;

// "0.1 x JKR period (pair)" -> "JKR period (pair)"; a name without a factor as it is.
std::string process_of(const std::string& limit) {
  const auto x = limit.find("x ");
  return x == std::string::npos ? limit : limit.substr(x + 2);
}

// Normal stiffness at zero load. JKR: the contact radius at zero load is
// a0 exactly (x = 1 makes F_ne = 0 in eq. 17), and k_N = (4/3) E* a is the
// stiffness the damping law uses (docs/physics.md §6). Without adhesion (gamma =
// 0) there is no zero-load contact; estimate a Hertz contact pressed by the
// van der Waals force at h_min, F = A R* / (6 h_min^2), with the tangent
// stiffness dF/dd = 2 E* a, a = sqrt(R* d).
ContactScales contact_scales(double R_star, double E_star, double G_star, double m_star, double gamma,
                             double hamaker, double h_min) {
  ContactScales c;
  c.R_star = R_star;
  c.E_star = E_star;
  c.G_star = G_star;
  c.m_star = m_star;
  if (gamma > 0) {
    c.a0 = jkr_a0(gamma, R_star, E_star);
    c.delta_c = jkr_delta_c(c.a0, R_star);
    c.F_C = jkr_critical_force(gamma, R_star);
    c.k_N = (4.0 / 3.0) * E_star * c.a0;
  } else if (hamaker > 0 && h_min > 0) {
    const double load = hamaker * R_star / (6 * h_min * h_min);
    const double overlap = std::pow(3 * load / (4 * E_star * std::sqrt(R_star)), 2.0 / 3.0);
    c.k_N = 2 * E_star * std::sqrt(R_star * overlap);
  }
  c.period = oscillation_period(m_star, c.k_N);
  return c;
}

}  // namespace

double smallest_step(const StepCandidate* candidates, int count, std::string* which) {
  double best = infinity;
  if (which) which->clear();
  for (int i = 0; i < count; ++i) {
    const double dt = candidates[i].dt;
    if (!(dt > 0) || !std::isfinite(dt)) continue;
    if (dt < best) {
      best = dt;
      if (which) *which = candidates[i].name;
    }
  }
  return best;
}

DerivedScales derive_scales(const Scene& s) {
  const auto& p = s.particles;
  const auto& w = s.walls;
  const auto& f = s.flow;
  DerivedScales d;
  d.N = s.scene.n_particles;
  d.radius = p.radius;
  d.L = box_length(s);
  d.volume_fraction = volume_fraction_for(d.N, p.radius, d.L);
  d.cells = static_cast<int>(std::floor(d.L / (f.cell_size * p.radius)));
  d.dx = d.cells > 0 ? d.L / d.cells : 0.0;

  d.mass = sphere_mass(p.radius, p.density);
  d.inertia = sphere_inertia(d.mass, p.radius);

  const double Ep = p.young_modulus, nup = p.poisson_ratio;
  d.pair = contact_scales(p.radius / 2, effective_modulus(Ep, nup, Ep, nup),
                          effective_shear_modulus(Ep, nup, Ep, nup), d.mass / 2, p.surface_energy, p.hamaker,
                          p.min_gap_no_adhesion);
  // A wall is an infinite radius and an infinite mass: R* = Rp, m* = m.
  d.wall = contact_scales(p.radius, effective_modulus(Ep, nup, w.young_modulus, w.poisson_ratio),
                          effective_shear_modulus(Ep, nup, w.young_modulus, w.poisson_ratio), d.mass,
                          w.surface_energy, w.hamaker, p.min_gap_no_adhesion);
  d.hydration_stiffness = hydration_stiffness_at_contact(p.radius, w.hydration_F0);
  d.hydration_period = oscillation_period(d.mass, d.hydration_stiffness);

  d.stokes_relaxation = stokes_relaxation(d.mass, f.viscosity, p.radius);
  d.rotational_relaxation = rotational_relaxation(d.inertia, f.viscosity, p.radius);
  const auto& lub = s.lubrication;
  if (lub.enabled) {
    const double drag = 6 * pi * f.viscosity * p.radius;
    const double c_pair = lub.pair_normal == "honig"
                              ? drag * lubrication_honig_equal_spheres(lub.eps_in)
                              : drag * (lubrication_X_equal_spheres(lub.eps_in) - lubrication_X_equal_spheres(lub.eps_out));
    const double c_wall = drag * (lubrication_X_sphere_wall(lub.eps_in) - lubrication_X_sphere_wall(lub.eps_out));
    d.lubrication_rate_pair = c_pair / d.pair.m_star;
    d.lubrication_rate_wall = c_wall / d.mass;
    // docs/physics.md §8: a particle with z bonds at the clamp has
    // lambda_max ~ (z + 1) c/m; z = 6 is a compact cluster's interior.
    d.lubrication_rate_cluster = 7 * c_pair / d.mass;
  }
  d.debye_length = p.ionic_strength > 0 ? debye_length_from_ionic_strength(p.ionic_strength) : p.debye_length;
  d.reynolds_box = f.density * f.shear_rate * d.L * d.L / f.viscosity;
  {
    const double kT = kBoltzmann * s.brownian.temperature, R = p.radius;
    d.peclet = 6 * kPi * f.viscosity * R * R * R * f.shear_rate / kT;
    d.diffusivity = kT / (6 * kPi * f.viscosity * R);
    d.brownian_time = R * R / d.diffusivity;
    d.smoluchowski_half_life = smoluchowski_half_life(f.viscosity, kT, R, s.scene.volume_fraction);
    d.brownian = s.brownian.enabled;
  }

  const auto& t = s.time;
  d.fluid_dt = f.shear_rate > 0 ? 1.0 / (t.fluid_steps_per_shear_time * f.shear_rate) : infinity;
  if (std::isfinite(d.fluid_dt) && t.dt > 0)
    d.particle_steps_per_fluid_step = std::max(1LL, std::llround(d.fluid_dt / t.dt));
  d.viscous_explicit_limit = d.dx * d.dx * f.density / (6 * f.viscosity);

  // Stability rule (docs/scenes.md): an oscillation needs ~10 steps a
  // period (0.1 T); an explicitly integrated damping rate lambda needs
  // lambda dt < 2. The step is the smallest of those that apply.
  const bool adhesive_wall = w.lower == "adhesive";
  const double inf = infinity;
  const StepCandidate contact_limits[] = {
      {"0.1 x JKR period (pair)", 0.1 * d.pair.period},
      {"0.1 x JKR period (wall)", adhesive_wall ? 0.1 * d.wall.period : inf},
      {"0.1 x hydration period (wall)", 0.1 * d.hydration_period},
  };
  d.dt_stable_implicit = smallest_step(contact_limits, 3, &d.implicit_limit_by);
  // 0.1 T is an accuracy rule; a spring integrated explicitly (velocity
  // Verlet / the implicit integrator's contact forces) is unstable only
  // beyond omega dt = 2, dt = T/pi. The `fast` preset runs between the two.
  d.dt_bound_implicit = d.dt_stable_implicit * 10 / std::acos(-1.0);
  // implicit-stiff: the normal forces, the normal damping and the sliding,
  // twisting and rolling springs and dashpots of the contacts (scaled to their caps) are
  // in the implicit solve (docs/integrators.md); what stays explicit and
  // velocity-linear is the tangential lubrication, when it is on. An
  // explicit damper eta on a coordinate of inertia mu, damped implicitly by
  // c, is stable while (eta - c) dt < 2 mu. The stiffest case is the spin of a particle with 12 bonds at
  // the clamp whose neighbours turn the same way: 2 sum R^2 c_t P_t =
  // 16 R^2 c_t, c_t = pi eta R ln(eps_out/eps_in) (equal spheres), against
  // c_r. Without tangential lubrication nothing in the contact laws bounds
  // the step: accuracy does (perf/RESULTS.md §4.4, §4.5).
  {
    const double c_r = std::acos(-1.0) * f.viscosity * std::pow(2 * p.radius, 3);
    double limit = inf;
    if (lub.enabled && lub.tangential && lub.eps_out > lub.eps_in) {
      const double c_t = std::acos(-1.0) * f.viscosity * p.radius * std::log(lub.eps_out / lub.eps_in);
      const double eta = 16 * p.radius * p.radius * c_t;
      if (eta > c_r) limit = 2 * d.inertia / (eta - c_r);
    }
    const StepCandidate stiff_limits[] = {
        {"tangential lubrication of a 12-bond particle on its spin (explicit)", limit},
    };
    d.dt_stable_stiff = smallest_step(stiff_limits, 1, &d.stiff_limit_by);
    if (d.stiff_limit_by.empty())
      d.stiff_limit_by = "nothing: every contact spring and damper is in the solve; accuracy sets the step";
  }
  const StepCandidate explicit_limits[] = {
      contact_limits[0],
      contact_limits[1],
      contact_limits[2],
      {"2 / lubrication rate (pair)", lub.enabled ? 2 / d.lubrication_rate_pair : inf},
      {"2 / lubrication rate (wall)", lub.enabled ? 2 / d.lubrication_rate_wall : inf},
      {"2 x Stokes relaxation", 2 * d.stokes_relaxation},
      {"2 x rotational relaxation", 2 * d.rotational_relaxation},
  };
  d.dt_stable_explicit = smallest_step(explicit_limits, 7, &d.explicit_limit_by);
  // The explicit integrator's hard bound: the damping limits (lambda dt < 2
  // is already a stability limit) and T/pi of the contact oscillations.
  const std::string oscillation_bound = "T/pi of the " + process_of(d.implicit_limit_by);
  const StepCandidate explicit_bounds[] = {
      {oscillation_bound.c_str(), d.dt_bound_implicit},
      explicit_limits[3], explicit_limits[4], explicit_limits[5], explicit_limits[6],
  };
  d.dt_bound_explicit = smallest_step(explicit_bounds, 5, &d.explicit_bound_by);
  d.dt_explicit_cluster = d.lubrication_rate_cluster > 0 ? 2 / d.lubrication_rate_cluster : inf;

  double end = inf;
  if (t.end_time > 0) end = t.end_time;
  if (t.end_tGphi > 0 && f.shear_rate > 0 && d.volume_fraction > 0)
    end = std::min(end, t.end_tGphi / (f.shear_rate * d.volume_fraction));
  else if (t.end_tGphi > 0 && d.brownian && d.smoluchowski_half_life > 0)  // at rest: in half-lives (docs/outputs.md)
    end = std::min(end, t.end_tGphi * d.smoluchowski_half_life);
  d.end_time = end;
  d.steps_estimate = t.dt > 0 ? end / t.dt : inf;
  if (t.max_steps > 0) d.steps_estimate = std::min(d.steps_estimate, static_cast<double>(t.max_steps));
  return d;
}

namespace {

void row(std::string& out, const char* name, double value, const char* unit, const std::string& note = "") {
  char buf[256];
  if (std::isfinite(value))
    std::snprintf(buf, sizeof buf, "  %-38s %12.4g %-6s %s\n", name, value, unit, note.c_str());
  else
    std::snprintf(buf, sizeof buf, "  %-38s %12s %-6s %s\n", name, "n/a", unit, note.c_str());
  out += buf;
}

void heading(std::string& out, const char* title) {
  out += title;
  out += '\n';
}

void contact_rows(std::string& out, const ContactScales& c, const char* what) {
  std::string label = std::string("R* ") + what;
  row(out, label.c_str(), c.R_star, "m");
  label = std::string("E* ") + what;
  row(out, label.c_str(), c.E_star, "Pa");
  label = std::string("G* ") + what;
  row(out, label.c_str(), c.G_star, "Pa");
  label = std::string("a0 ") + what;
  row(out, label.c_str(), c.a0, "m", "eq. 13");
  label = std::string("delta_C ") + what;
  row(out, label.c_str(), c.delta_c, "m", "eq. 16");
  label = std::string("F_C ") + what;
  row(out, label.c_str(), c.F_C, "N", "eq. 18");
  label = std::string("k_N at zero load ") + what;
  row(out, label.c_str(), c.k_N, "N/m", c.a0 > 0 ? "(4/3) E* a0" : "Hertz under vdW at h_min");
  label = std::string("normal contact period ") + what;
  row(out, label.c_str(), c.period, "s", "2 pi sqrt(m*/k_N)");
}

}  // namespace

std::string step_size_warning(const Scene& s, const DerivedScales& d) {
  if (s.time.integrator == "implicit-stiff") {
    if (!(s.time.dt > d.dt_stable_stiff)) return "";
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "warning: time.dt = %.3g s exceeds the implicit-stiff integrator's stability bound %.3g s (%s); "
                  "contacts may jitter: reduce time.dt (coagflow check shows why)",
                  s.time.dt, d.dt_stable_stiff, d.stiff_limit_by.c_str());
    return buf;
  }
  const bool implicit = s.time.integrator == "implicit";
  const double bound = implicit ? d.dt_bound_implicit : d.dt_bound_explicit;
  if (!(s.time.dt > bound)) return "";
  const std::string by = implicit ? "T/pi of the " + process_of(d.implicit_limit_by)
                                  : d.explicit_bound_by;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "warning: time.dt = %.3g s exceeds the %s integrator's stability bound %.3g s (%s); the run may "
                "go unstable where that process acts: the recommended step is %.3g s (coagflow check shows why)",
                s.time.dt, implicit ? "implicit" : "explicit", bound, by.c_str(),
                implicit ? d.dt_stable_implicit : d.dt_stable_explicit);
  return buf;
}

std::string position_precision_warning(const Scene& s, const DerivedScales& d, double position_epsilon) {
  const double quantum = d.L * position_epsilon;
  const double near_wall_step = s.flow.shear_rate * d.radius * s.time.dt;
  // Without shear there is no near-wall drift to resolve (and no scale to
  // compare with).
  if (!(near_wall_step > 0) || !(quantum > 0.01 * near_wall_step)) return "";
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "warning: positions are float (the `float` build): at L = %.3g m they resolve %.2g m, %.2g of the "
                "%.2g m a particle one radius above the lower wall moves per step (G Rp dt); slow motion is rounded "
                "off or lost. Use the `mixed` build (positions in double, the rest float) or double",
                d.L, quantum, quantum / near_wall_step, near_wall_step);
  return buf;
}

std::vector<std::string> scene_warnings(const Scene& s, const DerivedScales& d) {
  std::vector<std::string> out;
  for (std::string w : {step_size_warning(s, d), position_precision_warning(s, d, std::numeric_limits<PosReal>::epsilon())})
    if (!w.empty()) out.push_back(std::move(w));
  return out;
}

std::string format_scales(const DerivedScales& d) {
  std::string out;
  heading(out, "Geometry");
  row(out, "particles N", d.N, "");
  row(out, "radius Rp", d.radius, "m");
  row(out, "box edge L", d.L, "m", "L = (N (4/3) pi Rp^3 / phi)^(1/3)");
  row(out, "volume fraction phi", d.volume_fraction, "");
  row(out, "grid cells per side", d.cells, "", "floor(L / (cell_size Rp))");
  row(out, "cell edge dx", d.dx, "m");
  heading(out, "Particle");
  row(out, "mass m", d.mass, "kg");
  row(out, "moment of inertia I", d.inertia, "kg m2");
  heading(out, "Particle-particle contact (JKR)");
  contact_rows(out, d.pair, "(pair)");
  heading(out, "Particle-wall contact (adhesive lower wall)");
  contact_rows(out, d.wall, "(wall)");
  heading(out, "Hydration repulsion (repulsive walls)");
  row(out, "stiffness at contact", d.hydration_stiffness, "N/m", "pi Rp F0");
  row(out, "period", d.hydration_period, "s", "2 pi sqrt(m/k)");
  heading(out, "Hydrodynamics");
  row(out, "Stokes relaxation", d.stokes_relaxation, "s", "m / (6 pi eta Rp)");
  row(out, "rotational relaxation", d.rotational_relaxation, "s", "I / (pi eta (2Rp)^3)");
  row(out, "lubrication rate, pair at eps_in", d.lubrication_rate_pair, "1/s", "c/m*");
  row(out, "lubrication rate, wall at eps_in", d.lubrication_rate_wall, "1/s", "c/m");
  row(out, "lubrication rate, 6 bonds at clamp", d.lubrication_rate_cluster, "1/s", "~7 c_pair/m");
  row(out, "Debye length", d.debye_length, "m");
  row(out, "box Reynolds number", d.reynolds_box, "", "rho_f G L^2 / eta_f");
  row(out, "Peclet number", d.peclet, "", "6 pi eta Rp^3 G / kT (brownian.temperature)");
  if (d.brownian) {
    row(out, "Brownian diffusivity", d.diffusivity, "m^2/s", "D = kT / (6 pi eta Rp)");
    row(out, "Brownian time", d.brownian_time, "s", "Rp^2 / D");
    row(out, "perikinetic half-life", d.smoluchowski_half_life, "s", "3 eta / (4 kT n0), rapid coagulation");
  }
  heading(out, "Time stepping");
  row(out, "fluid step", d.fluid_dt, "s", "1 / (fluid_steps_per_shear_time G)");
  row(out, "particle steps per fluid step", static_cast<double>(d.particle_steps_per_fluid_step), "");
  row(out, "explicit viscous limit of the grid", d.viscous_explicit_limit, "s", "dx^2 rho_f / (6 eta_f)");
  row(out, "stable step, explicit integrator", d.dt_stable_explicit, "s", "set by " + d.explicit_limit_by);
  row(out, "stable step, implicit integrator", d.dt_stable_implicit, "s", "set by " + d.implicit_limit_by);
  row(out, "stability bound, implicit integrator", d.dt_bound_implicit, "s", "T / pi of the same oscillation");
  row(out, "stability bound, implicit-stiff", d.dt_stable_stiff, "s", "set by " + d.stiff_limit_by);
  row(out, "explicit step inside clusters", d.dt_explicit_cluster, "s", "2 / (6-bond lubrication rate)");
  row(out, "simulated end time", d.end_time, "s");
  row(out, "particle steps (estimate)", d.steps_estimate, "");
  return out;
}

}  // namespace coagflow
