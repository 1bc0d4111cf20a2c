// Fluid benchmarks: one Navier-Stokes step on the grid a run of N particles
// at phi = 0.09 uses (cell edge 2.5 Rp), and the particle <-> grid transfers
// (Gaussian phi' deposition, CIC reaction, trilinear interpolation).
#include <Kokkos_Core.hpp>

#include "drivers/fluid_setup.hpp"
#include "fluid/grid.hpp"
#include "fluid/navier_stokes.hpp"
#include "perf/bench_support.hpp"

namespace coagflow::bench {
namespace {

void BM_FluidStep(benchmark::State& state) {
  const int requested = int(state.range(0));
  const Scene s = bench_scene(requested);
  auto sys = make_bench_system(s, Layout::Dilute);
  const int n = sys->P.n;  // the cubic block rounds N to a whole cube
  fluid::FluidSolver fs(fluid_params_for_scene(s, sys->ip.box));
  fs.set_linear_profile();
  fs.deposit_volume_fraction(sys->P);
  const double dt_fluid = 1.0 / (s.time.fluid_steps_per_shear_time * s.flow.shear_rate);
  for (auto _ : state) {
    fs.step(dt_fluid);
    Kokkos::fence();
  }
  const double cells = double(fs.cells()) * fs.cells() * fs.cells();
  state.counters["cells"] = cells;
  state.counters["pressure_iterations"] = fs.last_step_stats().pressure.iterations;
  report_particles(state, n);
}
BENCHMARK(BM_FluidStep)->Apply(all_sizes);

void BM_Deposition(benchmark::State& state) {
  const int requested = int(state.range(0));
  const Scene s = bench_scene(requested);
  auto sys = make_bench_system(s, Layout::Dilute);
  const int n = sys->P.n;  // the cubic block rounds N to a whole cube
  fluid::FluidSolver fs(fluid_params_for_scene(s, sys->ip.box));
  VecView drag("drag", n);
  Kokkos::deep_copy(drag, Real(1e-12));
  for (auto _ : state) {
    fs.deposit_volume_fraction(sys->P);
    fs.clear_particle_force();
    fs.add_particle_reaction(sys->P, drag, Real(1));
    Kokkos::fence();
  }
  report_particles(state, n);
}
BENCHMARK(BM_Deposition)->Apply(all_sizes);

void BM_Interpolation(benchmark::State& state) {
  const int requested = int(state.range(0));
  const Scene s = bench_scene(requested);
  auto sys = make_bench_system(s, Layout::Dilute);
  const int n = sys->P.n;  // the cubic block rounds N to a whole cube
  fluid::FluidSolver fs(fluid_params_for_scene(s, sys->ip.box));
  fs.set_linear_profile();
  VecView u("u", n), w("vorticity", n);
  for (auto _ : state) {
    fs.interpolate(sys->P, u, w);
    Kokkos::fence();
  }
  report_particles(state, n);
}
BENCHMARK(BM_Interpolation)->Apply(all_sizes);

}  // namespace
}  // namespace coagflow::bench
