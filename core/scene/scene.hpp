#pragma once
// The scene: every user-settable parameter, in SI units, with the defaults
// of docs/physics.md (the paper's Table 1 and base case). An empty scene file
// gives exactly these values. Keys are documented in docs/scenes.md; the
// TOML section.key of each field is named in its comment.
#include <string>

namespace coagflow {

struct SceneSection {
  int n_particles = 5000;          // scene.n_particles
  double volume_fraction = 0.09;   // scene.volume_fraction
  long long seed = 1;              // scene.seed
  double box = 0.0;                // scene.box, m; 0 = from n_particles and volume_fraction
  std::string positions;           // scene.positions, CSV x,y,z[,vx,vy,vz] (m, m/s)
  double min_gap = 0.05;           // scene.min_gap, initial surface gap in units of Rp [choice]
  double radius_spread = 0.0;      // scene.radius_spread, relative std of a log-normal radius distribution (0 = monodisperse)
};

struct ParticleSection {
  double radius = 125e-9;          // particles.radius, m
  double density = 1000.0;         // particles.density, kg m^-3
  double young_modulus = 1.6e9;    // particles.young_modulus, Pa
  double poisson_ratio = 0.2;      // particles.poisson_ratio
  double surface_energy = 1.0e-4;  // particles.surface_energy, gamma, J m^-2
  double hamaker = 1.3e-20;        // particles.hamaker, J
  double surface_potential = 0.0;  // particles.surface_potential, V
  double debye_length = 10e-9;     // particles.debye_length, m (used unless ionic_strength > 0)
  double ionic_strength = 0.0;     // particles.ionic_strength, mol/L; > 0 sets debye_length = 0.304 nm / sqrt(I)
  double relative_permittivity = 80.1;  // particles.relative_permittivity
  double friction = 0.5;           // particles.friction, mu_eff
  double rolling_angle = 0.7853981633974483;  // particles.rolling_angle, theta_crit, rad
  double restitution = 0.5;        // particles.restitution
  bool damping = true;             // particles.damping, normal contact damping [choice]
  bool sliding = true;             // particles.sliding
  bool rolling = true;             // particles.rolling
  bool twisting = true;            // particles.twisting
  double min_gap_no_adhesion = 0.4e-9;  // particles.min_gap_no_adhesion, h_min for gamma = 0, m [choice]
  double dlvo_cutoff = 1e-6;       // particles.dlvo_cutoff, relative force threshold of the DLVO cut-off [choice]
};

struct WallSection {
  std::string lower = "repulsive"; // walls.lower: "repulsive" or "adhesive"
  double hydration_F0 = 2e8;       // walls.hydration_F0, N m^-2
  double hydration_delta0 = 3e-10; // walls.hydration_delta0, m
  double hydration_cutoff = 1e-6;  // walls.hydration_cutoff, relative force threshold of the hydration cut-off [choice]
  double surface_energy = 1.0e-4;  // walls.surface_energy, gamma_w, J m^-2
  double hamaker = 1.3e-20;        // walls.hamaker, A_pw, J
  double young_modulus = 1.6e9;    // walls.young_modulus, Pa
  double poisson_ratio = 0.2;      // walls.poisson_ratio
};

struct FlowSection {
  double shear_rate = 1e5;         // flow.shear_rate, G, s^-1
  double viscosity = 1e-3;         // flow.viscosity, Pa s
  double density = 1000.0;         // flow.density, kg m^-3
  std::string coupling = "one-way";// flow.coupling: "one-way" or "two-way"
  double cell_size = 2.5;          // flow.cell_size, grid cell edge / Rp
  double kernel_width = 1.0;       // flow.kernel_width, Gaussian sigma / cell edge [choice]
  double solver_tolerance = 1e-8;  // flow.solver_tolerance, relative CG tolerance
  // flow.viscous_form: "suspension" (the fluid's stress and the particles' stresslets,
  // div(eta (1 + 2.5 phi') (grad u + grad u^T)), docs/model.md), "flux" (div(phi_v eta grad u),
  // docs/physics.md §4 [choice]) or "paper" (phi_v eta lap u, eq. 6)
  std::string viscous_form = "suspension";
  // flow.pressure_force: the fluid's pressure gradient acts on the particles' share of
  // the volume too, -V_p <grad p>, so that fluid and particles exchange momentum in
  // pairs (docs/model.md); off, as in the paper's equations, that share goes to nobody
  bool pressure_force = false;
};

struct LubricationSection {
  bool enabled = true;             // lubrication.enabled
  double eps_in = 0.01;            // lubrication.eps_in
  double eps_out = 0.5;            // lubrication.eps_out
  bool tangential = false;         // lubrication.tangential
  // lubrication.pair_normal: "jeffrey-onishi" (the squeeze inside eps_in..eps_out) or
  // "honig" (Honig et al. 1971's two-sphere resistance out to honig_reach; docs/physics.md §5)
  std::string pair_normal = "jeffrey-onishi";
  double honig_reach = 8;          // lubrication.honig_reach, gap / R where "honig" ends
};

struct BrownianSection {
  bool enabled = false;            // brownian.enabled: thermal forces and torques (docs/physics.md §10)
  double temperature = 293.15;     // brownian.temperature, K
};

struct TimeSection {
  double dt = 1e-10;               // time.dt, particle step, s
  int fluid_steps_per_shear_time = 100;  // time.fluid_steps_per_shear_time
  double end_tGphi = 3.57;         // time.end_tGphi
  double end_time = 0.0;           // time.end_time, s; 0 = unset
  long long max_steps = 0;         // time.max_steps; 0 = unlimited
  std::string integrator = "implicit";   // time.integrator: "implicit" (hydrodynamics implicit), "implicit-stiff" (also the stiff contact and wall forces) or "explicit" (velocity Verlet)
  int implicit_iterations = 50;    // time.implicit_iterations, CG iteration cap of the implicit solve
  double implicit_tolerance = 1e-10;     // time.implicit_tolerance, residual against the warm start's
  double skin = 0.1;               // time.skin, neighbour skin in units of Rp
  int rebuild_every = 0;           // time.rebuild_every; 0 = when the list could miss a pair (shear-aware test), N = every N steps
  double max_overlap = 0.05;       // time.max_overlap, stability guard, units of Rp
  int sort_every = 1000;           // time.sort_every; spatial sort of the particles every N steps, 0 = never
};

struct OutputSection {
  double interval_tGphi = 0.01;          // output.interval_tGphi
  double snapshot_interval_tGphi = 0.1;  // output.snapshot_interval_tGphi
  double checkpoint_interval_s = 600;    // output.checkpoint_interval_s, wall-clock s
  bool progress = true;                  // output.progress, progress line on a terminal
  double steady_window = 0.3;            // output.steady_window, last fraction of the run used for steady-state means
  int crossing_check_steps = 10;         // output.crossing_check_steps; n_p, n_w against N/100, N/3 every N particle steps, 0 = at output rows only
  int events_check_steps = 10;           // output.events_check_steps; cluster events (events.csv) every N particle steps, 0 = no events.csv
};

struct Scene {
  SceneSection scene;
  ParticleSection particles;
  WallSection walls;
  FlowSection flow;
  LubricationSection lubrication;
  BrownianSection brownian;
  TimeSection time;
  OutputSection output;
  std::string source;  // the file it came from (for messages)
};

}  // namespace coagflow
