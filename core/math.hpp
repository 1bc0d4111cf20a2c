#pragma once
// Math functions callable from host and device code alike. Kokkos 3.4 has no
// Kokkos::sqrt etc. in the main namespace, so kernels use these wrappers.
#include <cmath>
#include <cstring>
#include <Kokkos_Core.hpp>

// A loop whose iterations the compiler should run in vector lanes (OpenMP
// simd on the host; nothing on a GPU, where a thread is already a lane).
#if defined(_OPENMP) && !defined(__CUDA_ARCH__) && !defined(__HIP_DEVICE_COMPILE__)
#define COAGFLOW_SIMD_LOOP _Pragma("omp simd")
#else
#define COAGFLOW_SIMD_LOOP
#endif

namespace coagflow::math {

KOKKOS_INLINE_FUNCTION double sqrt(double x) { return ::sqrt(x); }
KOKKOS_INLINE_FUNCTION float sqrt(float x) { return ::sqrtf(x); }
namespace detail {
// Cube root of a positive normal double without a library call: a 5-bit
// guess from the exponent bits and two Halley steps (error cubed each: about
// 2^-15, then 2^-45), then fdlibm's last step: chop to 20 bits, rounded up
// (so t*t is exact and t >= the root), and one Newton step, which leaves an
// error below 0.667 ulp (tested against cbrtl). glibc's cbrt goes through
// frexp/scalbn calls and cost ~20% of a JKR contact.
KOKKOS_FORCEINLINE_FUNCTION double cbrt_positive_normal(double x) {
  unsigned long long bits;
  memcpy(&bits, &x, sizeof bits);
  // The high word's division in 32 bits (the same value: it fits), which
  // vector units have, so that loops over this function vectorize.
  const unsigned hi = static_cast<unsigned>(bits >> 32) / 3u + 715094163u;
  bits = static_cast<unsigned long long>(hi) << 32;
  double t;
  memcpy(&t, &bits, sizeof t);
  double t3 = t * t * t;  // two Halley steps, written out (no inner loop to vectorize)
  t *= (t3 + 2 * x) / (2 * t3 + x);
  t3 = t * t * t;
  t *= (t3 + 2 * x) / (2 * t3 + x);
  memcpy(&bits, &t, sizeof bits);
  bits = ((bits >> 32) + 1) << 32;
  memcpy(&t, &bits, sizeof t);
  const double s = t * t;  // exact: t has 21 significant bits
  double r = x / s;
  const double w = t + t;
  r = (r - t) / (w + r);
  return t + t * r;
}
}  // namespace detail

KOKKOS_INLINE_FUNCTION double cbrt(double x) {
#if defined(__CUDA_ARCH__) || defined(__HIP_DEVICE_COMPILE__)
  return ::cbrt(x);  // a fast hardware-assisted routine on GPUs
#else
  // Zero, negatives, subnormals, Inf, NaN and values whose cube could
  // overflow in the Halley steps go to the library.
  if (x >= 2.2250738585072014e-308 && x <= 1e300) return detail::cbrt_positive_normal(x);
  return ::cbrt(x);
#endif
}
KOKKOS_INLINE_FUNCTION float cbrt(float x) { return ::cbrtf(x); }
// Cube root of x known to lie in [1e-300, 1e300]: no branch, so a loop of
// them vectorizes on the host (the JKR roots of PairEvaluator's blocks).
KOKKOS_FORCEINLINE_FUNCTION double cbrt_in_range(double x) {
#if defined(__CUDA_ARCH__) || defined(__HIP_DEVICE_COMPILE__)
  return ::cbrt(x);
#else
  return detail::cbrt_positive_normal(x);
#endif
}
KOKKOS_INLINE_FUNCTION float cbrt_in_range(float x) { return ::cbrtf(x); }
KOKKOS_INLINE_FUNCTION double exp(double x) { return ::exp(x); }
KOKKOS_INLINE_FUNCTION float exp(float x) { return ::expf(x); }
KOKKOS_INLINE_FUNCTION double log(double x) { return ::log(x); }
KOKKOS_INLINE_FUNCTION float log(float x) { return ::logf(x); }
KOKKOS_INLINE_FUNCTION double log1p(double x) { return ::log1p(x); }
KOKKOS_INLINE_FUNCTION float log1p(float x) { return ::log1pf(x); }
KOKKOS_INLINE_FUNCTION double cos(double x) { return ::cos(x); }
KOKKOS_INLINE_FUNCTION float cos(float x) { return ::cosf(x); }
KOKKOS_INLINE_FUNCTION double sin(double x) { return ::sin(x); }
KOKKOS_INLINE_FUNCTION float sin(float x) { return ::sinf(x); }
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
