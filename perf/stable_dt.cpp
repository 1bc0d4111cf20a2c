// stable_dt: the largest stable particle step of the explicit, the
// implicit and the implicit-stiff integrator, and the cost of a step, for several radii Rp and
// lubrication clamps eps_in (docs/integrators.md shows the table).
//
// Stress scene: a compact 13-particle FCC aggregate (36 JKR bonds at zero
// load, every bond at the lubrication clamp) sitting in JKR contact on the
// adhesive lower wall with 4 particles, pressed onto it by 0.2 F_C per
// particle, in a prescribed shear G = 1e5 s^-1. A step dt is stable when N
// steps run without an InstabilityError (NaN, wall crossing, speed limit,
// overlap beyond time.max_overlap, implicit solve failure) and the kinetic
// energy stays below 100 times that of the particles moving with the local
// fluid. The explicit integrator runs with its rate guard off, so the
// dynamics decide; the step its guard accepts (2 / the Gershgorin bound of
// the damping rates) is printed beside it. Bisection in log dt, 1e-14 to
// 1e-6 s, to 10%.
//
// Cost: ns per particle-step on a random suspension (N = 4000, phi = 0.09,
// paper defaults otherwise) and on the stress scene (13 particles: launch
// overhead dominates).
//
// Usage: stable_dt [--steps 1000] [--radii 50e-9,125e-9,400e-9] [--eps-in 0.001,0.01,0.05]
//                  [--bulk-particles 4000] [--bulk-steps 100] [--no-sweep] [--no-cost]
// The sweep runs 13-particle systems: on a shared machine one thread is
// fastest (OMP_NUM_THREADS=1); time the cost part with the threads you use.
#include <CLI/CLI.hpp>
#include <Kokkos_Core.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/derived.hpp"
#include "core/placement.hpp"
#include "core/subnormals.hpp"
#include "kernels/contact_seeding.hpp"
#include "kernels/laws/jkr.hpp"
#include "tests/test_support.hpp"  // make_system: small systems from host arrays

using namespace coagflow;
using coagflow::testing::make_system;
using coagflow::testing::TestSystem;

namespace {

constexpr double kShear = 1e5;
constexpr double kPushOverFC = 0.2;

Scene stress_scene(double R, double eps_in) {
  Scene s;
  s.particles.radius = R;
  s.lubrication.eps_in = eps_in;
  s.flow.shear_rate = kShear;
  s.walls.lower = "adhesive";
  return s;
}

double zero_load_overlap(double gamma, double Rstar, double Estar) {
  return 2.0 / 3.0 * law::kCbrt6 * law::jkr_scales(gamma, Rstar, Estar).deltaC;
}

// The cuboctahedron (FCC centre + 12), bottom square of 4 on the wall.
std::vector<double> cluster_on_wall(const Scene& s, double L) {
  const auto& p = s.particles;
  const double R = p.radius;
  const double Es = law::effective_young(p.young_modulus, p.poisson_ratio, p.young_modulus, p.poisson_ratio);
  const double Ew = law::effective_young(p.young_modulus, p.poisson_ratio, s.walls.young_modulus, s.walls.poisson_ratio);
  const double d = 2 * R - zero_load_overlap(p.surface_energy, R / 2, Es);
  const double a = d / std::sqrt(2.0);
  const double cx = L / 2, cz = L / 2, cy = R - zero_load_overlap(s.walls.surface_energy, R, Ew) + a;
  std::vector<double> x = {cx, cy, cz};
  for (int s1 : {-1, 1})
    for (int s2 : {-1, 1}) {
      const double q[3][3] = {{s1 * a, s2 * a, 0}, {s1 * a, 0, s2 * a}, {0, s1 * a, s2 * a}};
      for (const auto& o : q) x.insert(x.end(), {cx + o[0], cy + o[1], cz + o[2]});
    }
  return x;
}

std::vector<double> with_flow(const std::vector<double>& x, double G) {
  std::vector<double> v(x.size(), 0.0);
  for (size_t i = 0; i < x.size() / 3; ++i) v[3 * i] = G * x[3 * i + 1];
  return v;
}

std::unique_ptr<TestSystem> build_stress(const Scene& s, Integrator integ, double dt, bool rate_guard) {
  const double R = s.particles.radius, L = 16 * R;
  const auto x = cluster_on_wall(s, L);
  StepperOptions o;
  o.integrator = integ;
  o.dt = dt;
  StepperSeams seams;
  seams.explicit_rate_guard = rate_guard;
  auto sys = make_system(s, x, with_flow(x, s.flow.shear_rate), {}, {}, L, {o, seams});
  seed_contacts(sys->P, sys->stepper->neighbors(), sys->C, sys->ip);
  const double FC = law::jkr_scales(s.particles.surface_energy, R / 2, sys->ip.pair.Estar).FC;
  VecView f("stable_dt::push", sys->P.n);
  auto hf = Kokkos::create_mirror_view(f);
  for (int i = 0; i < sys->P.n; ++i) hf(i, 0) = 0, hf(i, 1) = -kPushOverFC * FC, hf(i, 2) = 0;
  Kokkos::deep_copy(f, hf);
  sys->stepper->set_external_force(f);
  return sys;
}

// Kinetic energy, and that of every particle moving with the local fluid (G y).
void energies(const TestSystem& s, double& kinetic, double& with_fluid) {
  const auto v = s.v(), x = s.x();
  auto m = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.P.mass);
  kinetic = with_fluid = 0;
  for (int i = 0; i < s.P.n; ++i) {
    kinetic += 0.5 * m(i) * (v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] + v[3 * i + 2] * v[3 * i + 2]);
    const double u = s.scene.flow.shear_rate * x[3 * i + 1];
    with_fluid += 0.5 * m(i) * u * u;
  }
}

bool stable(const Scene& s, Integrator integ, double dt, int steps, bool rate_guard) {
  auto sys = build_stress(s, integ, dt, rate_guard);
  try {
    for (int k = 0; k < steps; ++k) {
      sys->step();
      if (k % 10 == 9 || k == steps - 1) {
        double ke, ref;
        energies(*sys, ke, ref);
        if (!(ke <= 100 * ref)) return false;
      }
    }
  } catch (const InstabilityError&) {
    return false;
  }
  return true;
}

struct Limit {
  double dt;
  int flag;  // 0 found, +1 stable at the top of the range, -1 unstable at the bottom
};

Limit largest_stable(const Scene& s, Integrator integ, int steps, bool rate_guard) {
  double lo = 1e-14, hi = 1e-6;
  if (stable(s, integ, hi, steps, rate_guard)) return {hi, +1};
  if (!stable(s, integ, lo, steps, rate_guard)) return {lo, -1};
  while (hi / lo > 1.1) {
    const double mid = std::sqrt(lo * hi);
    (stable(s, integ, mid, steps, rate_guard) ? lo : hi) = mid;
  }
  return {lo, 0};
}

std::string fmt_dt(Limit l) {
  char b[32];
  std::snprintf(b, sizeof b, "%s%.2e", l.flag > 0 ? ">" : (l.flag < 0 ? "<" : ""), l.dt);
  return b;
}

struct Cost {
  double ns_per_particle_step;
  double mean_cg_iterations;
};

Cost cost_per_step(TestSystem& sys, int steps) {
  for (int k = 0; k < 5; ++k) sys.step();  // warm-up: first-touch, neighbour list
  Kokkos::fence();
  long long cg = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) cg += sys.step().cg_iterations;
  Kokkos::fence();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {1e9 * s / (double(steps) * sys.P.n), double(cg) / steps};
}

std::unique_ptr<TestSystem> build_bulk(double R, int n, Integrator integ) {
  Scene s;
  s.particles.radius = R;
  s.scene.n_particles = n;
  const double L = scales::box_length_for(n, R, s.scene.volume_fraction);
  PlacementRequest req;
  req.n = n, req.L = L, req.radius = R, req.min_gap = s.scene.min_gap * R, req.seed = 1;
  const HostConfiguration c = random_placement(req);
  StepperOptions o;
  o.integrator = integ;
  o.dt = 1e-10;
  o.speed_limit = 100 * s.flow.shear_rate * L;
  StepperSeams seams;
  seams.explicit_rate_guard = false;  // timing only
  return make_system(s, c.x, with_flow(c.x, s.flow.shear_rate), {}, {}, L, {o, seams});
}

std::vector<double> parse_list(const std::string& s) {
  std::vector<double> v;
  size_t p = 0;
  while (p < s.size()) {
    size_t q = s.find(',', p);
    if (q == std::string::npos) q = s.size();
    v.push_back(std::stod(s.substr(p, q - p)));
    p = q + 1;
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stable_dt: largest stable particle step and cost per step of the explicit and implicit integrators"};
  int steps = 1000, bulk_n = 4000, bulk_steps = 100;
  bool no_sweep = false, no_cost = false;
  std::string radii = "50e-9,125e-9,400e-9", eps_list = "0.001,0.01,0.05";
  app.add_option("--steps", steps, "steps per stability trial");
  app.add_option("--radii", radii, "comma-separated radii Rp, m");
  app.add_option("--eps-in", eps_list, "comma-separated lubrication clamps eps_in");
  app.add_option("--bulk-particles", bulk_n, "particles of the cost scene (0 = skip)");
  app.add_option("--bulk-steps", bulk_steps, "timed steps of the cost scene");
  app.add_flag("--no-sweep", no_sweep, "skip the stable-step sweep");
  app.add_flag("--no-cost", no_cost, "skip the cost per step");
  CLI11_PARSE(app, argc, argv);
  coagflow::flush_subnormals_to_zero();
  Kokkos::ScopeGuard kokkos(argc, argv);

  std::printf("# stable_dt: %d steps per trial, stress scene = 13-particle bonded aggregate on the adhesive wall,\n"
              "# pressed with %.1f F_C per particle, G = %.0e 1/s; %s, %d threads, Real = %s\n",
              steps, kPushOverFC, kShear, ExecSpace::name(), ExecSpace().concurrency(), kPrecisionName);
  std::printf("%-8s %-7s | %-10s %-10s %-10s %-10s | %-10s %-10s %-10s | %-9s\n", "Rp_nm", "eps_in", "explicit",
              "expl_guard", "implicit", "stiff", "est_expl", "est_impl", "est_stiff", "impl/expl");
  const auto t_all = std::chrono::steady_clock::now();
  for (double R : parse_list(radii)) {
    for (double eps : parse_list(eps_list)) {
      if (no_sweep) break;
      const Scene s = stress_scene(R, eps);
      const Limit ex = largest_stable(s, Integrator::Explicit, steps, false);
      const Limit eg = largest_stable(s, Integrator::Explicit, steps, true);
      const Limit im = largest_stable(s, Integrator::Implicit, steps, false);
      const Limit st = largest_stable(s, Integrator::ImplicitStiff, steps, false);
      const DerivedScales est = derive_scales(s);
      std::printf("%-8.0f %-7.3f | %-10s %-10s %-10s %-10s | %-10.2e %-10.2e %-10.2e | %-9.0f\n", R * 1e9, eps,
                  fmt_dt(ex).c_str(), fmt_dt(eg).c_str(), fmt_dt(im).c_str(), fmt_dt(st).c_str(),
                  est.dt_stable_explicit, est.dt_stable_implicit, est.dt_stable_stiff, im.dt / ex.dt);
      std::fflush(stdout);
    }
  }
  std::printf("# stability sweep: %.0f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t_all).count());

  std::printf("\n%-8s %-9s | %-14s %-8s | %-14s %-8s\n", "Rp_nm", "scene", "explicit_ns", "", "implicit_ns",
              "cg_iter");
  for (double R : parse_list(radii)) {
    if (no_cost) break;
    if (bulk_n > 0) {
      auto ex = build_bulk(R, bulk_n, Integrator::Explicit);
      const Cost ce = cost_per_step(*ex, bulk_steps);
      auto im = build_bulk(R, bulk_n, Integrator::Implicit);
      const Cost ci = cost_per_step(*im, bulk_steps);
      std::printf("%-8.0f %-9s | %-14.1f %-8s | %-14.1f %-8.2f\n", R * 1e9, ("bulk" + std::to_string(bulk_n)).c_str(),
                  ce.ns_per_particle_step, "", ci.ns_per_particle_step, ci.mean_cg_iterations);
    }
    const Scene s = stress_scene(R, 0.01);
    auto ex = build_stress(s, Integrator::Explicit, 1e-12, false);
    const Cost ce = cost_per_step(*ex, 500);
    auto im = build_stress(s, Integrator::Implicit, 1e-10, false);
    const Cost ci = cost_per_step(*im, 500);
    std::printf("%-8.0f %-9s | %-14.1f %-8s | %-14.1f %-8.2f\n", R * 1e9, "cluster13", ce.ns_per_particle_step, "",
                ci.ns_per_particle_step, ci.mean_cg_iterations);
  }
  std::printf("# total: %.0f s\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - t_all).count());
  return 0;
}
