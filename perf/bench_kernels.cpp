// Micro-benchmarks of the particle kernels at N = 1e3 ... 1e6. Each reports
// items_per_second = particle-evaluations (particle-steps) per second.
//   coagflow_bench --benchmark_filter=PairForces
#include <Kokkos_Core.hpp>

#include "drivers/cluster_stats.hpp"
#include "kernels/cluster_labels.hpp"
#include "kernels/pair_forces.hpp"
#include "kernels/wall_forces.hpp"
#include "perf/bench_support.hpp"

namespace coagflow::bench {
namespace {

// ---- neighbour list -------------------------------------------------------
void BM_NeighborBuild(benchmark::State& state, Layout layout) {
  const int requested = int(state.range(0));
  auto sys = make_bench_system(bench_scene(requested), layout);
  const int n = sys->P.n;  // the cubic block rounds N to a whole cube
  NeighborList& nl = sys->stepper->neighbors();
  for (auto _ : state) {
    nl.build(sys->P);
    Kokkos::fence();
  }
  state.counters["pairs_per_particle"] = double(nl.total_pairs()) / n;
  report_particles(state, n);
}
BENCHMARK_CAPTURE(BM_NeighborBuild, dilute, Layout::Dilute)->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_NeighborBuild, cubic, Layout::Cubic)->Apply(all_sizes);

// ---- pair forces, one physics term on or off at a time --------------------
// The neighbour list is built for each variant's own reach (as a run would).
enum class PairVariant { All, Psi, NoDlvo, NoTangential, NoLubrication, JkrOnly };

Scene pair_variant_scene(int n, PairVariant v) {
  Scene s = bench_scene(n);
  if (v == PairVariant::Psi) s.particles.surface_potential = -0.025;  // EDL on (default psi = 0: off)
  if (v == PairVariant::NoDlvo || v == PairVariant::JkrOnly) s.particles.hamaker = 0;
  if (v == PairVariant::NoTangential || v == PairVariant::JkrOnly)
    s.particles.sliding = s.particles.rolling = s.particles.twisting = false;
  if (v == PairVariant::NoLubrication || v == PairVariant::JkrOnly) s.lubrication.enabled = false;
  return s;
}

void BM_PairForces(benchmark::State& state, Layout layout, PairVariant variant) {
  const int requested = int(state.range(0));
  auto sys = make_bench_system(pair_variant_scene(requested, variant), layout);
  const int n = sys->P.n;  // the cubic block rounds N to a whole cube
  const NeighborList& nl = sys->stepper->neighbors();
  LubricationLinks links;
  links.ensure(nl.total_pairs());
  PairResults results;  // kept across calls, as the stepper keeps it
  results.ensure(nl.total_pairs());
  const Real dt = sys->scene.time.dt;
  PairForceStats ps;
  for (auto _ : state) {
    ps = compute_pair_forces(sys->P, nl, sys->C, sys->ip, dt, true, links, results);
    Kokkos::fence();
  }
  state.counters["max_overlap_ratio"] = double(ps.max_overlap_ratio);
  int contacts = 0;
  for (int i = 0; i < std::min(n, 2000); ++i) contacts += sys->contacts_of(i);
  state.counters["contacts_per_particle"] = double(contacts) / std::min(n, 2000);
  state.counters["pairs_per_particle"] = double(nl.total_pairs()) / n;
  report_particles(state, n);
}
// (Google Benchmark names: PairForces/<layout>_<variant>/<N>)
BENCHMARK_CAPTURE(BM_PairForces, dilute_all, Layout::Dilute, PairVariant::All)->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_PairForces, dilute_psi, Layout::Dilute, PairVariant::Psi)->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_PairForces, dilute_no_dlvo, Layout::Dilute, PairVariant::NoDlvo)->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_PairForces, dilute_no_tangential, Layout::Dilute, PairVariant::NoTangential)
    ->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_PairForces, dilute_no_lubrication, Layout::Dilute, PairVariant::NoLubrication)
    ->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_PairForces, dilute_jkr_only, Layout::Dilute, PairVariant::JkrOnly)->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_PairForces, cubic_all, Layout::Cubic, PairVariant::All)->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_PairForces, cubic_psi, Layout::Cubic, PairVariant::Psi)->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_PairForces, cubic_no_dlvo, Layout::Cubic, PairVariant::NoDlvo)->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_PairForces, cubic_no_tangential, Layout::Cubic, PairVariant::NoTangential)
    ->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_PairForces, cubic_no_lubrication, Layout::Cubic, PairVariant::NoLubrication)
    ->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_PairForces, cubic_jkr_only, Layout::Cubic, PairVariant::JkrOnly)->Apply(all_sizes);

// ---- wall forces ----------------------------------------------------------
void BM_WallForces(benchmark::State& state, const char* lower) {
  const int requested = int(state.range(0));
  Scene s = bench_scene(requested);
  s.walls.lower = lower;
  auto sys = make_bench_system(s, Layout::Dilute);
  const int n = sys->P.n;  // the cubic block rounds N to a whole cube
  WallLubrication wl;
  wl.ensure(n);
  const Real dt = s.time.dt;
  for (auto _ : state) {
    compute_wall_forces(sys->P, sys->C, sys->ip, dt, true, wl);
    Kokkos::fence();
  }
  report_particles(state, n);
}
BENCHMARK_CAPTURE(BM_WallForces, repulsive, "repulsive")->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_WallForces, adhesive, "adhesive")->Apply(all_sizes);

// ---- implicit hydrodynamics (PCG on drag + normal lubrication) -------------
void BM_ImplicitSolve(benchmark::State& state, Layout layout) {
  const int requested = int(state.range(0));
  auto sys = make_bench_system(bench_scene(requested), layout);
  const int n = sys->P.n;  // the cubic block rounds N to a whole cube
  const NeighborList& nl = sys->stepper->neighbors();
  LubricationLinks links;
  links.ensure(nl.total_pairs());
  WallLubrication wl;
  wl.ensure(n);
  const Real dt = sys->scene.time.dt;
  compute_pair_forces(sys->P, nl, sys->C, sys->ip, dt, true, links);
  compute_wall_forces(sys->P, sys->C, sys->ip, dt, true, wl);
  ImplicitHydrodynamics solver(n);
  const auto& opt = sys->stepper->options();
  ImplicitSolveResult r;
  long long iters = 0;
  for (auto _ : state) {
    r = solver.solve(sys->P, nl, links, wl, sys->ip.viscosity, sys->flow, dt, opt.implicit_tolerance,
                     opt.implicit_iterations);
    Kokkos::fence();
    iters += r.iterations;
  }
  state.counters["cg_iterations"] = double(iters) / std::max<int64_t>(1, state.iterations());
  report_particles(state, n);
}
BENCHMARK_CAPTURE(BM_ImplicitSolve, dilute, Layout::Dilute)->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_ImplicitSolve, cubic, Layout::Cubic)->Apply(all_sizes);

// ---- cluster labelling and the full cluster analysis -----------------------
void BM_ClusterLabels(benchmark::State& state, Layout layout, bool full_analysis) {
  const int requested = int(state.range(0));
  auto sys = make_bench_system(bench_scene(requested), layout);
  const int n = sys->P.n;  // the cubic block rounds N to a whole cube
  sys->step();  // forms the lattice contacts
  IntView labels("labels", n), wall("wall", n);
  const Box box{Real(sys->ip.box)};
  int clusters = 0;
  for (auto _ : state) {
    if (full_analysis) {
      clusters = analyse_clusters(sys->P, sys->C, box, labels, wall).n_clusters;
    } else {
      label_clusters(sys->C, n, labels);
      Kokkos::fence();
    }
  }
  if (full_analysis) state.counters["clusters"] = clusters;
  report_particles(state, n);
}
BENCHMARK_CAPTURE(BM_ClusterLabels, label_dilute, Layout::Dilute, false)->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_ClusterLabels, label_cubic, Layout::Cubic, false)->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_ClusterLabels, analyse_dilute, Layout::Dilute, true)->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_ClusterLabels, analyse_cubic, Layout::Cubic, true)->Apply(all_sizes);

// ---- one full particle step (one-way coupling, prescribed shear) ------------
void BM_FullStep(benchmark::State& state, Layout layout, Integrator integrator) {
  const int requested = int(state.range(0));
  StepperOptions opt;
  opt.integrator = integrator;
  auto sys = make_bench_system(bench_scene(requested), layout, opt);
  const int n = sys->P.n;  // the cubic block rounds N to a whole cube
  long long builds0 = sys->stepper->neighbors().builds;
  long long cg = 0;
  for (auto _ : state) {
    try {
      cg += sys->step().cg_iterations;
    } catch (const InstabilityError& e) {
      state.SkipWithError(e.what());
      break;
    }
    Kokkos::fence();
  }
  state.counters["rebuilds_per_step"] =
      double(sys->stepper->neighbors().builds - builds0) / std::max<int64_t>(1, state.iterations());
  state.counters["cg_per_step"] = double(cg) / std::max<int64_t>(1, state.iterations());
  report_particles(state, n);
}
BENCHMARK_CAPTURE(BM_FullStep, dilute_implicit, Layout::Dilute, Integrator::Implicit)->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_FullStep, cubic_implicit, Layout::Cubic, Integrator::Implicit)->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_FullStep, dilute_implicit_stiff, Layout::Dilute, Integrator::ImplicitStiff)->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_FullStep, cubic_implicit_stiff, Layout::Cubic, Integrator::ImplicitStiff)->Apply(all_sizes);
BENCHMARK_CAPTURE(BM_FullStep, dilute_explicit, Layout::Dilute, Integrator::Explicit)->Apply(all_sizes);

}  // namespace
}  // namespace coagflow::bench
