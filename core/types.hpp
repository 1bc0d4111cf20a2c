#pragma once
// One place for the execution/memory spaces, the floating-point type and the
// View aliases. Everything else in coagflow uses these names.
#include <type_traits>

#include <Kokkos_Core.hpp>

namespace coagflow {

#ifdef COAGFLOW_FORCE_SERIAL
using ExecSpace = Kokkos::Serial;   // the `serial` preset: same Kokkos, one thread
#else
using ExecSpace = Kokkos::DefaultExecutionSpace;
#endif
using MemSpace = ExecSpace::memory_space;
using HostExec = Kokkos::DefaultHostExecutionSpace;

// Real: forces, velocities, the fluid and every other field. PosReal:
// positions and the box length. The mixed build keeps positions in double and
// everything else in float: two positions are subtracted in double and only the
// short difference is rounded, so a contact overlap (~1e-11 m) keeps float's
// relative precision anywhere in the box, where a float position alone
// resolves only ~L/2^24 (2e-13 m at L = 3 um).
#if defined(COAGFLOW_SINGLE_PRECISION) && defined(COAGFLOW_MIXED_PRECISION)
#error "COAGFLOW_SINGLE_PRECISION and COAGFLOW_MIXED_PRECISION exclude each other"
#endif
#if defined(COAGFLOW_MIXED_PRECISION)
using Real = float;
using PosReal = double;
inline constexpr const char* kPrecisionName = "mixed";
#elif defined(COAGFLOW_SINGLE_PRECISION)
using Real = float;
using PosReal = float;
inline constexpr const char* kPrecisionName = "float";
#else
using Real = double;
using PosReal = double;
inline constexpr const char* kPrecisionName = "double";
#endif

// Structure of arrays; the second index of a vector View is the x/y/z component.
using VecView = Kokkos::View<Real* [3], Kokkos::LayoutRight, MemSpace>;
using PosView = Kokkos::View<PosReal* [3], Kokkos::LayoutRight, MemSpace>;  // positions
using RealView = Kokkos::View<Real*, MemSpace>;
using IntView = Kokkos::View<int*, MemSpace>;
using Int2View = Kokkos::View<int**, Kokkos::LayoutRight, MemSpace>;
using Real2View = Kokkos::View<Real**, Kokkos::LayoutRight, MemSpace>;
using Vec2View = Kokkos::View<Real** [3], Kokkos::LayoutRight, MemSpace>;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kBoltzmann = 1.380649e-23;   // J/K
inline constexpr double kVacuumPermittivity = 8.8541878128e-12;  // F/m

}  // namespace coagflow
