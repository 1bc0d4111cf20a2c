#pragma once
// Subnormal results flushed to zero on the host CPU, for every thread.
// Why: a particle at rest in a quiescent fluid has its velocity decay as
// e^(-t/tau); after ~90 Stokes times it falls below float's smallest normal
// number (1.2e-38, in double 2.2e-308 after ~700) and every operation on it
// runs many times slower on x86: the LAMMPS dilute scene, at rest, ran 2.4x
// slower in the mixed build than in double before this. Such values are
// physically zero. Call it before Kokkos::initialize: threads inherit the
// floating-point control register of the thread that creates them. It holds
// for the whole program, so a scene value below 2.2e-308 reads as 0 (and is
// then refused by the range checks, naming the key).
#if defined(__x86_64__) || defined(__SSE__)
#include <xmmintrin.h>
#endif

#include <Kokkos_Core.hpp>

namespace coagflow {

inline void flush_subnormals_to_zero() {
#if defined(__x86_64__) || defined(__SSE__)
  // FTZ (bit 15): subnormal results become 0, so a decaying velocity never
  // turns subnormal. DAZ (bit 6, subnormal inputs read as 0) stays off: the
  // scene reader must still see a subnormal value as the positive number it is.
  _mm_setcsr(_mm_getcsr() | 0x8000);
#endif
}

// After Kokkos::initialize: products whose exact value is subnormal, 64 on
// each host thread, that came out nonzero (0: every thread flushes). The
// factors come from a View so that the compiler cannot fold them.
inline int host_subnormal_products_kept() {
  using Host = Kokkos::DefaultHostExecutionSpace;
  Kokkos::View<double[2], Kokkos::HostSpace> factors("coagflow::subnormal_factors");
  factors(0) = 1e-300;
  factors(1) = 1e-10;  // 1e-310 < 2.2e-308, the smallest normal double
  int kept = 0;
  Kokkos::parallel_reduce(
      "coagflow::subnormal_products", Kokkos::RangePolicy<Host>(0, 64 * Host().concurrency()),
      KOKKOS_LAMBDA(int, int& count) { count += factors(0) * factors(1) != 0.0; }, kept);
  return kept;
}

}  // namespace coagflow
