// GoogleTest entry point that brackets all tests with Kokkos initialize/finalize.
#include <gtest/gtest.h>

#include <cstdlib>
#include <Kokkos_Core.hpp>

#include "core/subnormals.hpp"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  // CTest discovers tests by listing them: keep Kokkos (and its start-up
  // messages, which would be read as test names) out of that.
  if (::testing::GTEST_FLAG(list_tests)) return RUN_ALL_TESTS();
  coagflow::flush_subnormals_to_zero();  // as the program does
  setenv("OMP_PROC_BIND", "false", 0);  // silences Kokkos' binding advice; unbound threads suit shared machines
  Kokkos::ScopeGuard kokkos(argc, argv);
  return RUN_ALL_TESTS();
}
