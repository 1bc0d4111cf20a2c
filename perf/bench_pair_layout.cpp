// Full neighbour list without atomics (what kernels/pair_forces.hpp does)
// against a half list with atomic updates of the partner, on the same DLVO
// pair law and the same list, so the only difference is the accumulation
// pattern. It measures a half list with atomics against a full list for
// the particle loop on the backend at hand.
//   coagflow_bench --benchmark_filter=PairLayout
#include <Kokkos_Core.hpp>

#include "core/vec3.hpp"
#include "kernels/laws/dlvo_join.hpp"
#include "perf/bench_support.hpp"

namespace coagflow::bench {
namespace {

// The DLVO force of every listed pair within the cut-off (no contacts), summed per particle.
template <bool kHalf>
void pair_dlvo(const Particles& P, const NeighborList& nl, const InteractionParams& ip) {
  auto x = P.x;
  auto R = P.radius;
  auto F = P.force;
  auto off = nl.offsets;
  auto nbr = nl.neighbors;
  const Box box = nl.box;
  const PairLawParams pp = ip.pair;
  Kokkos::deep_copy(F, 0);
  Kokkos::parallel_for(
      "coagflow::bench_pair_layout", Kokkos::RangePolicy<ExecSpace>(0, P.n), KOKKOS_LAMBDA(int i) {
        Vec3 Fi;
        for (int k = off(i); k < off(i + 1); ++k) {
          const int j = nbr(k);
          if (kHalf && j < i) continue;  // each pair once
          const Vec3 d(box.wrap_delta(x(j, 0) - x(i, 0)), x(j, 1) - x(i, 1), box.wrap_delta(x(j, 2) - x(i, 2)));
          const Real u = norm(d);
          const Real h = u - R(i) - R(j);
          if (h > pp.dlvo_cutoff_gap) continue;
          const Real Fn = law::dlvo_pair_force(h, pp.h0, R(i), R(j), pp.hamaker, pp.double_layer);
          const Vec3 f = (-Fn / u) * d;  // on i
          Fi += f;
          if (kHalf) {
            Kokkos::atomic_add(&F(j, 0), -f.x);
            Kokkos::atomic_add(&F(j, 1), -f.y);
            Kokkos::atomic_add(&F(j, 2), -f.z);
          }
        }
        if (kHalf) {
          Kokkos::atomic_add(&F(i, 0), Fi.x);
          Kokkos::atomic_add(&F(i, 1), Fi.y);
          Kokkos::atomic_add(&F(i, 2), Fi.z);
        } else {
          F(i, 0) += Fi.x; F(i, 1) += Fi.y; F(i, 2) += Fi.z;
        }
      });
}

template <bool kHalf>
void BM_PairLayout(benchmark::State& state) {
  const int requested = int(state.range(0));
  auto sys = make_bench_system(bench_scene(requested), Layout::Dilute);
  const int n = sys->P.n;
  for (auto _ : state) {
    pair_dlvo<kHalf>(sys->P, sys->stepper->neighbors(), sys->ip);
    Kokkos::fence();
  }
  report_particles(state, n);
}
BENCHMARK_TEMPLATE(BM_PairLayout, false)->Name("BM_PairLayout/full_no_atomics")->Apply(sizes_to_1e5);
BENCHMARK_TEMPLATE(BM_PairLayout, true)->Name("BM_PairLayout/half_atomics")->Apply(sizes_to_1e5);

}  // namespace
}  // namespace coagflow::bench
