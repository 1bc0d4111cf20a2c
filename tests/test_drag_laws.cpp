// Unit tests of Stokes drag and fluid torque (kernels/laws/drag.hpp, docs/physics.md §3)
// and the relaxation times quoted in docs/physics.md §8.
#include <gtest/gtest.h>

#include <cmath>

#include "kernels/laws/drag.hpp"

using namespace coagflow;
using namespace coagflow::law;

namespace {

constexpr bool kDouble = sizeof(Real) == 8;
const Real kTol = kDouble ? Real(1e-12) : Real(2e-5);
constexpr Real kEta = 1e-3;  // water, Pa s

Real sphere_mass(Real R, Real rho) { return 4.0 / 3 * kPi * R * R * R * rho; }

}  // namespace

TEST(Drag, Coefficients) {
  const Real R = 125e-9;
  EXPECT_NEAR(stokes_drag_coefficient(kEta, R), 6 * kPi * kEta * R, kTol * 6 * kPi * kEta * R);
  EXPECT_NEAR(rotational_drag_coefficient(kEta, R), 8 * kPi * kEta * R * R * R, kTol * 8 * kPi * kEta * R * R * R);
}

// In fluid at rest the drag is exactly opposite to the velocity, so a free
// particle decelerates along its own direction of motion.
TEST(Drag, FreeParticleInFluidAtRestDecelerates) {
  const Real R = 400e-9;
  const Vec3 v(0.3, -1.2, 0.5);
  const Vec3 F = stokes_drag(kEta, R, Vec3(), v);
  EXPECT_LT(dot(F, v), 0);
  EXPECT_NEAR(norm(cross(F, v)), 0, kTol * norm(F) * norm(v));
  EXPECT_NEAR(norm(F), 6 * kPi * kEta * R * norm(v), kTol * norm(F));
  // Moving with the fluid: no drag. Lagging the shear flow u_x = G y: pulled along +x.
  const Real G = 1e5, y = 2e-6;
  const Vec3 u(G * y, 0, 0);
  EXPECT_EQ(norm2(stokes_drag(kEta, R, u, u)), 0);
  EXPECT_GT(stokes_drag(kEta, R, u, Vec3()).x, 0);
}

// A free particle in simple shear spins at half the vorticity: Omega = -G/2 z.
TEST(Drag, TorqueVanishesAtHalfTheVorticity) {
  const Real R = 125e-9, G = 1e6;
  const Vec3 omega_f(0, 0, -G);  // curl of (G y, 0, 0)
  const Vec3 M = fluid_torque(kEta, R, omega_f, 0.5 * omega_f);
  EXPECT_EQ(norm2(M), 0);
  // Spinning faster than -G/2 is braked, slower is driven.
  EXPECT_GT(fluid_torque(kEta, R, omega_f, Vec3(0, 0, -G)).z, 0);
  EXPECT_LT(fluid_torque(kEta, R, omega_f, Vec3()).z, 0);
  const Vec3 M2 = fluid_torque(kEta, R, Vec3(), Vec3(1, 2, 3));
  EXPECT_NEAR(M2.y, -2 * kPi * kEta * 8 * R * R * R, kTol * std::fabs(M2.y));
}

// docs/physics.md §8 at Rp = 125 nm, rho = 1000: m = 8.2e-18 kg, Stokes
// relaxation m/(6 pi eta R) = 3.5e-9 s, rotational I/(8 pi eta R^3) = 1e-9 s.
TEST(Drag, RelaxationTimesMatchPhysicsSection8) {
  const Real R = 125e-9, rho = 1000;
  const Real m = sphere_mass(R, rho);
  EXPECT_NEAR(m, 8.2e-18, 0.05e-18);
  const Real tau = m / stokes_drag_coefficient(kEta, R);
  EXPECT_NEAR(tau, 3.5e-9, 0.05e-9);
  const Real tau_rot = 0.4 * m * R * R / rotational_drag_coefficient(kEta, R);
  EXPECT_NEAR(tau_rot, 1.0e-9, 0.05e-9);
  // Integrating m dv/dt = F_d with small explicit steps for one tau leaves
  // v0/e: the coefficient and the sign together make the relaxation.
  const int steps = 10000;
  const Real dt = tau / steps;
  Vec3 v(1, 0, 0);
  for (int i = 0; i < steps; ++i) v += (dt / m) * stokes_drag(kEta, R, Vec3(), v);
  EXPECT_NEAR(v.x, std::exp(-1.0), 1e-4);
}

namespace {

void drag_on_device(Kokkos::View<Real* [6], Kokkos::LayoutRight, MemSpace> out, Real eta, Real R) {
  Kokkos::parallel_for(
      "coagflow::test_drag_laws", Kokkos::RangePolicy<ExecSpace>(0, static_cast<int>(out.extent(0))),
      KOKKOS_LAMBDA(int i) {
        const Vec3 u(Real(i), Real(0.5) * i, -Real(1)), v(Real(1), Real(2) * i, Real(0));
        const Vec3 F = stokes_drag(eta, R, u, v);
        const Vec3 M = fluid_torque(eta, R, u, v);
        out(i, 0) = F.x; out(i, 1) = F.y; out(i, 2) = F.z;
        out(i, 3) = M.x; out(i, 4) = M.y; out(i, 5) = M.z;
      });
}

}  // namespace

TEST(DragDevice, ParallelForMatchesHost) {
  const int N = 1000;
  const Real R = 125e-9;
  Kokkos::View<Real* [6], Kokkos::LayoutRight, MemSpace> out("out", N);
  drag_on_device(out, kEta, R);
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), out);
  for (int i = 0; i < N; ++i) {
    const Vec3 u(Real(i), Real(0.5) * i, -Real(1)), v(Real(1), Real(2) * i, Real(0));
    const Vec3 F = stokes_drag(kEta, R, u, v), M = fluid_torque(kEta, R, u, v);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(h(i, k), F[k], 10 * kTol * norm(F));
      EXPECT_NEAR(h(i, 3 + k), M[k], 10 * kTol * norm(M));
    }
  }
}
