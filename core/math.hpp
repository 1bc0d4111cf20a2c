#pragma once
// Math functions callable from host and device code alike. Kokkos 3.4 has no
// Kokkos::sqrt etc. in the main namespace, so kernels use these wrappers.
#include <cmath>
#include <Kokkos_Core.hpp>

namespace coagflow::math {

KOKKOS_INLINE_FUNCTION double sqrt(double x) { return ::sqrt(x); }
KOKKOS_INLINE_FUNCTION float sqrt(float x) { return ::sqrtf(x); }
KOKKOS_INLINE_FUNCTION double cbrt(double x) { return ::cbrt(x); }
KOKKOS_INLINE_FUNCTION float cbrt(float x) { return ::cbrtf(x); }
KOKKOS_INLINE_FUNCTION double exp(double x) { return ::exp(x); }
KOKKOS_INLINE_FUNCTION float exp(float x) { return ::expf(x); }
KOKKOS_INLINE_FUNCTION double log(double x) { return ::log(x); }
KOKKOS_INLINE_FUNCTION float log(float x) { return ::logf(x); }
KOKKOS_INLINE_FUNCTION double log1p(double x) { return ::log1p(x); }
KOKKOS_INLINE_FUNCTION float log1p(float x) { return ::log1pf(x); }
KOKKOS_INLINE_FUNCTION double pow(double x, double y) { return ::pow(x, y); }
KOKKOS_INLINE_FUNCTION float pow(float x, float y) { return ::powf(x, y); }
KOKKOS_INLINE_FUNCTION double fabs(double x) { return ::fabs(x); }
KOKKOS_INLINE_FUNCTION float fabs(float x) { return ::fabsf(x); }
KOKKOS_INLINE_FUNCTION double floor(double x) { return ::floor(x); }
KOKKOS_INLINE_FUNCTION float floor(float x) { return ::floorf(x); }
KOKKOS_INLINE_FUNCTION double rint(double x) { return ::rint(x); }
KOKKOS_INLINE_FUNCTION float rint(float x) { return ::rintf(x); }
// x - x is 0 for finite x and NaN for Inf/NaN (valid without -ffast-math);
// portable where the C isfinite is a macro.
KOKKOS_INLINE_FUNCTION bool isfinite(double x) { return (x - x) == 0.0; }
KOKKOS_INLINE_FUNCTION bool isfinite(float x) { return (x - x) == 0.0f; }
template <class T>
KOKKOS_INLINE_FUNCTION T min(T a, T b) { return a < b ? a : b; }
template <class T>
KOKKOS_INLINE_FUNCTION T max(T a, T b) { return a > b ? a : b; }

}  // namespace coagflow::math
