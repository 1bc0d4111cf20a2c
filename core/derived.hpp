#pragma once
// Derived scales of a scene: the sizes, forces, rates and time scales that
// follow from its parameters (docs/physics.md §8), printed by `coagflow check`.
// Host-only. The formulas are small inline functions of scalars so tests
// can check them one by one; they restate only what the scale estimates
// need and do not replace the force laws in kernels/.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/scene/scene.hpp"

namespace coagflow {

namespace scales {

inline constexpr double pi = 3.14159265358979323846;
inline constexpr double infinity = std::numeric_limits<double>::infinity();

inline double sphere_volume(double R) { return (4.0 / 3.0) * pi * R * R * R; }
inline double sphere_mass(double R, double density) { return sphere_volume(R) * density; }
inline double sphere_inertia(double mass, double R) { return 0.4 * mass * R * R; }  // I = (2/5) m R^2

// L = (N (4/3) pi R^3 / phi)^(1/3) and its inverse (docs/physics.md §1).
inline double box_length_for(double N, double R, double phi) { return std::cbrt(N * sphere_volume(R) / phi); }
inline double volume_fraction_for(double N, double R, double L) { return N * sphere_volume(R) / (L * L * L); }

// Reduced quantities of two bodies (docs/physics.md conventions).
inline double reduced(double a, double b) { return a * b / (a + b); }
inline double effective_modulus(double E1, double nu1, double E2, double nu2) {  // E*, eq. 14
  return 1.0 / ((1 - nu1 * nu1) / E1 + (1 - nu2 * nu2) / E2);
}
inline double effective_shear_modulus(double E1, double nu1, double E2, double nu2) {  // G*
  return 1.0 / (2 * (2 - nu1) * (1 + nu1) / E1 + 2 * (2 - nu2) * (1 + nu2) / E2);
}

// JKR (eqs. 13, 16, 18).
inline double jkr_a0(double gamma, double Rs, double Es) { return std::cbrt(9 * pi * gamma * Rs * Rs / Es); }
inline double jkr_delta_c(double a0, double Rs) { return a0 * a0 / (2 * std::cbrt(6.0) * Rs); }
inline double jkr_critical_force(double gamma, double Rs) { return 3 * pi * gamma * Rs; }

// Period of an undamped spring-mass oscillator; infinite without stiffness.
inline double oscillation_period(double mass, double stiffness) {
  return stiffness > 0 ? 2 * pi * std::sqrt(mass / stiffness) : infinity;
}

// Relaxation times of the drag and the fluid torque (eqs. 3-4).
inline double stokes_relaxation(double mass, double viscosity, double R) { return mass / (6 * pi * viscosity * R); }
inline double rotational_relaxation(double inertia, double viscosity, double R) {
  return inertia / (pi * viscosity * 8 * R * R * R);
}

// Normal squeeze resistance functions, in units of 6 pi eta R (docs/physics.md §5).
inline double lubrication_X_equal_spheres(double eps) {  // eps = h / R
  const double l = std::log(1 / eps);
  return 1 / (4 * eps) + (9.0 / 40.0) * l + (3.0 / 112.0) * eps * l;
}
// Honig et al.'s pair resistance (lubrication.pair_normal = "honig"), same units:
// c / (6 pi eta R) = (beta - 1)/2, beta - 1 = (9 eps + 2)/(6 eps^2 + 4 eps).
inline double lubrication_honig_equal_spheres(double eps) { return 0.5 * (9 * eps + 2) / (6 * eps * eps + 4 * eps); }
inline double lubrication_X_sphere_wall(double eps) {  // eps = H / R (Cox & Brenner)
  const double l = std::log(1 / eps);
  return 1 / eps + 0.2 * l + (1.0 / 21.0) * eps * l;
}

// Hydration repulsion (eq. 8): F = pi R F0 delta0 exp(-H/delta0); its
// stiffness at contact is -dF/dH at H = 0 = pi R F0.
inline double hydration_stiffness_at_contact(double R, double F0) { return pi * R * F0; }

// Rapid perikinetic coagulation, dN/dt = -(4 kT / 3 eta) n^2 per volume
// (Smoluchowski 1917): the number halves at 3 eta / (4 kT n0), n0 = phi / (4/3 pi R^3).
inline double smoluchowski_half_life(double viscosity, double kT, double R, double phi) {
  return 3 * viscosity / (4 * kT * (phi / sphere_volume(R)));
}

// Debye length from ionic strength I (mol/L): 0.304 nm / sqrt(I) (water, 25 C).
inline double debye_length_from_ionic_strength(double I) { return 0.304e-9 / std::sqrt(I); }

}  // namespace scales

// Contact scales of one body pair (particle-particle or particle-wall).
struct ContactScales {
  double R_star = 0;      // m, reduced radius
  double E_star = 0;      // Pa
  double G_star = 0;      // Pa
  double m_star = 0;      // kg, reduced mass (= m for a wall)
  double a0 = 0;          // m, zero-load contact radius (eq. 13); 0 when gamma = 0
  double delta_c = 0;     // m, critical overlap (eq. 16)
  double F_C = 0;         // N, pull-off force (eq. 18)
  double k_N = 0;         // N/m, normal stiffness at zero load (estimate; see docs/scenes.md)
  double period = 0;      // s, 2 pi sqrt(m*/k_N); infinite when k_N = 0
};

struct DerivedScales {
  // Geometry
  int N = 0;
  double radius = 0;          // m, Rp (the nominal radius)
  double L = 0;               // m, box edge
  double volume_fraction = 0; // the phi that t G phi uses
  int cells = 0;              // grid cells per side, floor(L / (cell_size Rp))
  double dx = 0;              // m, L / cells
  // One particle
  double mass = 0;            // kg
  double inertia = 0;         // kg m^2
  // Contacts
  ContactScales pair, wall;
  double hydration_stiffness = 0;  // N/m at contact (both walls when repulsive; the upper always)
  double hydration_period = 0;     // s, 2 pi sqrt(m/k)
  // Hydrodynamics
  double stokes_relaxation = 0;      // s, m / (6 pi eta R)
  double rotational_relaxation = 0;  // s, I / (pi eta (2R)^3)
  double lubrication_rate_pair = 0;  // 1/s, c/m* at h = eps_in R (0 if off)
  double lubrication_rate_wall = 0;  // 1/s, c/m at H = eps_in R (0 if off)
  double lubrication_rate_cluster = 0;  // 1/s, ~(z+1) c_pair/m for a particle with z = 6 bonds at the clamp
  double debye_length = 0;           // m
  double reynolds_box = 0;           // rho_f G L^2 / eta_f
  // Brownian motion at brownian.temperature (whether enabled or not):
  bool brownian = false;             // brownian.enabled
  double peclet = 0;                 // 6 pi eta Rp^3 G / kT: shear over diffusion
  double diffusivity = 0;            // D = kT / (6 pi eta Rp), m^2/s
  double brownian_time = 0;          // Rp^2 / D: to diffuse a radius, s
  double smoluchowski_half_life = 0; // 3 eta / (4 kT n0): perikinetic half-life of the particle number, s
  // Time stepping
  double fluid_dt = 0;                    // s, 1/(fluid_steps_per_shear_time G); infinite if G = 0
  long long particle_steps_per_fluid_step = 0;  // max(1, round(fluid_dt / dt))
  double viscous_explicit_limit = 0;      // s, dx^2 rho_f / (6 eta_f) (why the fluid is implicit)
  double dt_stable_explicit = 0;          // s, largest stable step of the explicit integrator
  std::string explicit_limit_by;          // which scale sets it
  double dt_stable_implicit = 0;          // s, the same for the implicit integrator (contacts only)
  std::string implicit_limit_by;
  double dt_bound_implicit = 0;           // s, T/pi of the same oscillation: beyond it the spring itself is unstable
  double dt_stable_stiff = 0;             // s, the implicit-stiff integrator's stability bound (explicit tangential springs)
  std::string stiff_limit_by;
  double dt_bound_explicit = 0;           // s, the explicit integrator's hard bound (damping limits, T/pi)
  std::string explicit_bound_by;
  double dt_explicit_cluster = 0;         // s, 2 / lubrication_rate_cluster (explicit, inside clusters)
  double end_time = 0;                    // s, the first of end_time and end_tGphi / (G phi); infinite if neither
  double steps_estimate = 0;              // end_time / dt, capped by max_steps
};

// Finds the smallest of the candidate time steps (a stability limit is set
// by the *fastest* process: min, never max). Candidates that are infinite
// or not positive do not apply and are skipped. Returns infinity and leaves
// `which` empty when none applies.
struct StepCandidate {
  const char* name;
  double dt;
};
double smallest_step(const StepCandidate* candidates, int count, std::string* which);

DerivedScales derive_scales(const Scene& s);
std::string format_scales(const DerivedScales& d);

// A warning (empty if none) when time.dt exceeds the integrator's hard
// stability bound: T/pi of the stiffest contact oscillation (implicit), or
// the explicit stable step. The run still starts (the stability guard stops
// it if it blows up), but the answer near that contact is not trustworthy.
std::string step_size_warning(const Scene& s, const DerivedScales& d);

// A warning (empty if none) when positions of relative precision
// position_epsilon (that of PosReal) resolve the box edge L too coarsely for
// the motion: a particle one radius above the lower wall moves G Rp dt a
// step, and below ~100 position quanta L eps that step is rounded by more
// than 1 % (below one quantum it is lost). Only the all-float build warns.
std::string position_precision_warning(const Scene& s, const DerivedScales& d, double position_epsilon);

// Every warning above that applies to this scene in this build (PosReal's
// precision), for `coagflow check` and the run log.
std::vector<std::string> scene_warnings(const Scene& s, const DerivedScales& d);

}  // namespace coagflow
