// Subnormal results are flushed to zero on every host thread
// (core/subnormals.hpp): a velocity decaying in a quiescent fluid would
// otherwise turn subnormal and slow every operation on it many times over.
#include <gtest/gtest.h>

#include <Kokkos_Core.hpp>

#include "core/types.hpp"

namespace coagflow {
namespace {

// Products whose exact value is subnormal, on every host thread; the factors
// come from a View so the compiler cannot fold them.
template <class T>
int nonzero_subnormal_products(T a, T b) {
  using Host = Kokkos::DefaultHostExecutionSpace;
  Kokkos::View<T[2], Kokkos::HostSpace> factors("factors");
  factors(0) = a;
  factors(1) = b;
  const int n = 64 * Host().concurrency();
  int nonzero = 0;
  Kokkos::parallel_reduce(
      "test::subnormal_products", Kokkos::RangePolicy<Host>(0, n),
      KOKKOS_LAMBDA(int, int& count) { count += factors(0) * factors(1) != T(0); }, nonzero);
  return nonzero;
}

TEST(Subnormals, EveryHostThreadFlushesSubnormalResultsToZero) {
  EXPECT_EQ(nonzero_subnormal_products<double>(1e-300, 1e-10), 0);  // 1e-310 < 2.2e-308
  EXPECT_EQ(nonzero_subnormal_products<float>(1e-30f, 1e-10f), 0);  // 1e-40 < 1.2e-38
  // Normal results are untouched.
  EXPECT_EQ(nonzero_subnormal_products<double>(1e-300, 1e-5), 64 * Kokkos::DefaultHostExecutionSpace().concurrency());
}

}  // namespace
}  // namespace coagflow
