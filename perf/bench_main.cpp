// main of coagflow_bench: Kokkos around Google Benchmark, and the backend
// in the context block so every result file says what it ran on.
#include <benchmark/benchmark.h>

#include <Kokkos_Core.hpp>

#include "core/subnormals.hpp"
#include "core/types.hpp"

int main(int argc, char** argv) {
  coagflow::flush_subnormals_to_zero();
  Kokkos::ScopeGuard kokkos(argc, argv);
  benchmark::AddCustomContext("kokkos_exec_space", coagflow::ExecSpace::name());
  benchmark::AddCustomContext("precision", coagflow::kPrecisionName);
  benchmark::AddCustomContext("concurrency", std::to_string(coagflow::ExecSpace().concurrency()));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
