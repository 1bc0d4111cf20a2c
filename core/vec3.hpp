#pragma once
// A small 3-vector for force laws and kernels (host and device).
#include <cstddef>
#include <type_traits>

#include "core/math.hpp"
#include "core/types.hpp"

namespace coagflow {

struct Vec3 {
  Real x = 0, y = 0, z = 0;
  KOKKOS_INLINE_FUNCTION Vec3() = default;
  KOKKOS_INLINE_FUNCTION Vec3(Real x_, Real y_, Real z_) : x(x_), y(y_), z(z_) {}
  KOKKOS_INLINE_FUNCTION Real& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  KOKKOS_INLINE_FUNCTION Real operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  KOKKOS_INLINE_FUNCTION Vec3& operator+=(const Vec3& o) { x += o.x; y += o.y; z += o.z; return *this; }
  KOKKOS_INLINE_FUNCTION Vec3& operator-=(const Vec3& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  KOKKOS_INLINE_FUNCTION Vec3& operator*=(Real s) { x *= s; y *= s; z *= s; return *this; }
};

KOKKOS_INLINE_FUNCTION Vec3 operator+(Vec3 a, const Vec3& b) { return a += b; }
KOKKOS_INLINE_FUNCTION Vec3 operator-(Vec3 a, const Vec3& b) { return a -= b; }
KOKKOS_INLINE_FUNCTION Vec3 operator-(const Vec3& a) { return Vec3(-a.x, -a.y, -a.z); }
KOKKOS_INLINE_FUNCTION Vec3 operator*(Real s, Vec3 a) { return a *= s; }
KOKKOS_INLINE_FUNCTION Vec3 operator*(Vec3 a, Real s) { return a *= s; }
KOKKOS_INLINE_FUNCTION Real dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
KOKKOS_INLINE_FUNCTION Vec3 cross(const Vec3& a, const Vec3& b) {
  return Vec3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
KOKKOS_INLINE_FUNCTION Real norm2(const Vec3& a) { return dot(a, a); }
KOKKOS_INLINE_FUNCTION Real norm(const Vec3& a) { return math::sqrt(dot(a, a)); }

// Rows of the n x 3 Views (VecView, PosView: LayoutRight with a static
// extent of 3) are packed: row i's components sit at data() + 3 i. They are
// always allocated unpadded (Particles checks it), so the kernels index them
// directly, without the runtime row stride View::operator() multiplies by
// (it cannot be hoisted past a store, and the fused kernels store a lot).
template <class View>
struct PackedRows
    : std::integral_constant<bool, View::rank == 2 && View::static_extent(1) == 3 &&
                                       std::is_same<typename View::array_layout, Kokkos::LayoutRight>::value> {};

// Pointer to row i of a packed n x 3 View.
template <class View>
KOKKOS_FORCEINLINE_FUNCTION typename View::value_type* row3(const View& v, int i) {
  static_assert(PackedRows<View>::value, "row3 needs an n x 3 LayoutRight View");
  return v.data() + 3 * static_cast<std::size_t>(i);
}

// Row i of a vector View as a Vec3, and the reverse.
// Forced inline: GCC otherwise leaves them as calls inside the large fused
// kernels once its inlining budget for the enclosing function runs out.
template <class View>
KOKKOS_FORCEINLINE_FUNCTION Vec3 load3(const View& v, int i) {
  if constexpr (PackedRows<View>::value) {
    const auto* p = row3(v, i);
    return Vec3(p[0], p[1], p[2]);
  } else {
    return Vec3(v(i, 0), v(i, 1), v(i, 2));
  }
}
template <class View>
KOKKOS_FORCEINLINE_FUNCTION void store3(const View& v, int i, const Vec3& a) {
  if constexpr (PackedRows<View>::value) {
    auto* p = row3(v, i);
    p[0] = a.x; p[1] = a.y; p[2] = a.z;
  } else {
    v(i, 0) = a.x; v(i, 1) = a.y; v(i, 2) = a.z;
  }
}

}  // namespace coagflow
