#include "drivers/cli_commands.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "core/derived.hpp"
#include "core/layout.hpp"
#include "core/scene/scene_io.hpp"
#include "drivers/scene_file.hpp"
#include "core/subnormals.hpp"
#include "drivers/time_stepper.hpp"
#include "core/types.hpp"
#include "drivers/simulation.hpp"
#include "drivers/sweep.hpp"
#include "drivers/version.hpp"
#include "kernels/interaction_setup.hpp"
#include "kernels/stability_ratio.hpp"
#include "kernels/step_resolution.hpp"
#include "drivers/run_schedule.hpp"

namespace fs = std::filesystem;

namespace coagflow {

std::string version_text() {
  std::ostringstream out;
  out << "coagflow " << version_string() << " (git " << git_revision() << ")\n"
      << "Kokkos " << KOKKOS_VERSION / 10000 << "." << (KOKKOS_VERSION / 100) % 100 << "." << KOKKOS_VERSION % 100
      << ", execution space " << ExecSpace::name() << ", backends:";
#ifdef KOKKOS_ENABLE_SERIAL
  out << " Serial";
#endif
#ifdef KOKKOS_ENABLE_OPENMP
  out << " OpenMP";
#endif
#ifdef KOKKOS_ENABLE_CUDA
  out << " CUDA";
#endif
  out << "\nprecision " << kPrecisionName << ", kernel layout " << kLayoutName << "\n";
  const int kept = host_subnormal_products_kept();
  out << "subnormal results: "
      << (kept == 0 ? "flushed to zero on every host thread" : std::to_string(kept) + " of the probes kept (not flushed)")
      << "\n";
  return out.str();
}

// `coagflow check SWEEP.toml`: every point of the sweep is a valid scene.
static int check_sweep(const std::string& sweep_path) {
  try {
    const SweepPlan plan = read_sweep(sweep_path);
    std::printf("%s: valid sweep of %zu points\n", sweep_path.c_str(), plan.points.size());
    for (const SweepPoint& p : plan.points) std::printf("  %s\n", p.name.c_str());
    return 0;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "coagflow: %s: %s\n", sweep_path.c_str(), e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "coagflow: %s\n", e.what());
    return 2;
  }
}

// Fuchs' stability ratio of the scene's nominal pair (kernels/stability_ratio.hpp).
static void print_stability_ratio(const Scene& s, const InteractionParams& ip, const DerivedScales& d) {
  const double R = s.particles.radius, kT = kBoltzmann * s.brownian.temperature;
  const double W = stability_ratio(brownian_pair(ip, R, kT, PairHydrodynamics::Model));
  std::printf("perikinetic stability (Fuchs, docs/physics.md §10):\n"
              "  stability ratio W (the model)       %.4g  (lubrication %s)\n"
              "  W without hydrodynamic interaction  %.4g\n",
              W,
              !ip.lubrication               ? "off"
              : ip.lub.honig_reach > Real(0) ? "on, Honig's pair resistance to lubrication.honig_reach"
                                             : "on, Jeffrey-Onishi's squeeze inside lubrication.eps_out",
              stability_ratio(brownian_pair(ip, R, kT, PairHydrodynamics::None)));
  if (ip.pair.hamaker > 0)
    std::printf("  W with Honig's hydrodynamics        %.4g  (Hamaker energy, the untapered resistance)\n",
                stability_ratio(brownian_pair(ip, R, kT, PairHydrodynamics::Honig, PairEnergy::Hamaker)));
  std::printf("  slow perikinetic half-life W t1/2   %.4g s\n", W * d.smoluchowski_half_life);
  const double K = crowding_coefficient(brownian_pair(ip, R, kT, PairHydrodynamics::Model));
  std::printf("  self-mobility the pair resistances take  %.3g (K phi, K = %.3g; exact hydrodynamics 1.83 phi = %.3g)\n",
              K * d.volume_fraction, K, 1.83 * d.volume_fraction);
}

int command_check(const std::string& scene_path, const std::vector<std::string>& overrides) {
  if (is_sweep_file(scene_path)) {
    if (overrides.empty()) return check_sweep(scene_path);
    std::fprintf(stderr, "coagflow: %s is a sweep file: --set applies to scene files (a sweep's [set] table "
                 "holds the overrides of its points)\n", scene_path.c_str());
    return 2;
  }
  try {
    const Scene s = load_scene(scene_path, overrides);
    const InteractionParams ip = make_interaction_params(s, box_length(s), s.particles.radius);
    check_neighbour_reach(s, ip);
    const DerivedScales d = derive_scales(s);
    std::printf("%s: valid scene\n%s", scene_path.c_str(), format_scales(d).c_str());
    for (const std::string& warning : scene_warnings(s, d)) std::printf("%s\n", warning.c_str());
    if (const std::string w = crowding_warning(ip, s.particles.radius, d.volume_fraction); !w.empty())
      std::printf("%s\n", w.c_str());
    if (const std::string w = shear_step_warning(s, ip); !w.empty()) std::printf("%s\n", w.c_str());
    std::printf("interaction cut-offs:\n"
                "  DLVO join gap h0 (pair)            %.4g m\n"
                "  DLVO cut-off gap (pair)             %.4g m  (centre distance %.3f Rp)\n"
                "  hydration cut-off gap (walls)       %.4g m\n"
                "  pair reach (DLVO, lubrication, dC)  %.4g m\n"
                "  neighbour skin                      %.4g m\n"
                "  neighbour list radius               %.4g m  (%.3f Rp)\n",
                ip.pair.h0, ip.pair.dlvo_cutoff_gap, 2 + ip.pair.dlvo_cutoff_gap / s.particles.radius,
                ip.wall.hydration_cutoff_gap, ip.pair_reach_gap, s.time.skin * s.particles.radius,
                2 * s.particles.radius + ip.pair_reach_gap + s.time.skin * s.particles.radius,
                2 + ip.pair_reach_gap / s.particles.radius + s.time.skin);
    if (ip.wall.lower_adhesive)
      std::printf("  DLVO join gap h0 (wall)             %.4g m\n  DLVO cut-off gap (wall)             %.4g m\n",
                  ip.wall.h0, ip.wall.dlvo_cutoff_gap);
    // What sets an accurate step (kernels/step_resolution.hpp), printed for
    // every adhesive scene, so that a user sees the room a larger step has.
    if (const double dt_resolved = resolving_step(s, ip); dt_resolved > 0)
      std::printf("  shear step 2 G Rp dt                %.4g m  (%.2f h0; h0/2 at time.dt = %.3g s: a larger step "
                  "captures coarsely, and other errors can need a smaller one, perf/RESULTS.md §4.12)\n",
                  shear_step(s), shear_step(s) / ip.pair.h0, dt_resolved);
    const TimeUnit unit = time_unit(s);
    std::printf("time unit of the outputs' tGphi        %s = %.4g s\n", unit.name, unit.seconds());
    if (s.brownian.enabled) print_stability_ratio(s, ip, d);
    return 0;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "coagflow: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {  // the interaction set-up's scene errors
    std::fprintf(stderr, "coagflow: %s: %s\n", scene_path.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coagflow: %s\n", e.what());
    return 1;
  }
}

static int run_simulation(const Scene& s, RunOptions opt) {
  try {
    Simulation sim(s, opt);
    const int rc = sim.run();
    if (rc == 0) std::printf("coagflow: run finished; results in %s\n", opt.run_dir.c_str());
    return rc;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "coagflow: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "coagflow: %s\n", e.what());
    return 2;
  } catch (const InstabilityError& e) {
    std::fprintf(stderr, "coagflow: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coagflow: %s\n", e.what());
    return 1;
  }
}

int command_run(const std::string& scene_path, std::string run_dir, const std::vector<std::string>& overrides,
                bool force) {
  Scene s;
  try {
    s = load_scene(scene_path, overrides);
  } catch (const SceneError& e) {
    std::fprintf(stderr, "coagflow: %s\n", e.what());
    return 2;
  }
  if (run_dir.empty()) run_dir = fs::path(scene_path).stem().string() + ".run";
  RunOptions opt;
  opt.run_dir = run_dir;
  opt.force = force;
  return run_simulation(s, opt);
}

int command_resume(const std::string& run_dir, const std::vector<std::string>& overrides) {
  const std::string scene_path = run_dir + "/scene.toml";
  if (!fs::exists(run_dir + "/checkpoint.h5")) {
    std::fprintf(stderr, "coagflow: %s/checkpoint.h5 not found: nothing to resume\n", run_dir.c_str());
    return 2;
  }
  Scene s;
  try {
    s = load_scene(scene_path, overrides);
  } catch (const SceneError& e) {
    std::fprintf(stderr, "coagflow: %s\n", e.what());
    return 2;
  }
  RunOptions opt;
  opt.run_dir = run_dir;
  opt.resume = true;
  return run_simulation(s, opt);
}

int command_sweep(const std::string& sweep_path, const SweepOptions& opt) { return run_sweep(sweep_path, opt); }

}  // namespace coagflow
