#pragma once
// What differs between the Kokkos releases coagflow builds with: Debian's
// 3.4 (scripts/setup.sh) and current 4.x releases (README, "Kokkos").
#include <Kokkos_Core.hpp>

// The arguments of a functor's reduction join(dst, src). Kokkos before 3.7
// finds a join only with volatile arguments (any other it ignores, falling
// back to +=); 3.7 deprecates them and 4.x refuses them.
#if KOKKOS_VERSION < 30700
#define COAGFLOW_JOIN_VOLATILE volatile
#else
#define COAGFLOW_JOIN_VOLATILE
#endif
