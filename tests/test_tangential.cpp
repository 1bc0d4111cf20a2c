// Unit tests of the tangential contact laws (kernels/laws/tangential.hpp):
// spring projection, sliding/twisting/rolling with their caps, coefficients,
// and the sign conventions of the contact-point velocity.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "kernels/laws/tangential.hpp"

using namespace coagflow;
using namespace coagflow::law;

namespace {

constexpr bool kDouble = sizeof(Real) == 8;
// Relative round-off tolerance for a handful of operations.
const Real kTol = kDouble ? Real(1e-12) : Real(2e-5);

struct Rng {
  std::mt19937_64 gen{12345};
  Real uniform(Real lo, Real hi) { return std::uniform_real_distribution<double>(lo, hi)(gen); }
  Vec3 vec(Real scale) { return Vec3(uniform(-scale, scale), uniform(-scale, scale), uniform(-scale, scale)); }
  Vec3 unit() {
    for (;;) {
      Vec3 v = vec(1);
      const Real l = norm(v);
      if (l > Real(0.1) && l < Real(1)) return (Real(1) / l) * v;
    }
  }
  // A random vector in the plane normal to n.
  Vec3 tangent(Vec3 n, Real scale) { return tangential_part(vec(scale), n); }
};

void expect_vec_near(Vec3 a, Vec3 b, Real tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

// Rotation of v about the unit axis k by angle phi (Rodrigues).
Vec3 rotate(Vec3 v, Vec3 k, Real phi) {
  const Real c = std::cos(phi), s = std::sin(phi);
  return c * v + s * cross(k, v) + (Real(1) - c) * dot(k, v) * k;
}

}  // namespace

// ---------------------------------------------------------------- projection

TEST(ProjectSpring, KeepsLengthAndIsNormalToN) {
  Rng rng;
  for (int t = 0; t < 1000; ++t) {
    const Vec3 n = rng.unit();
    const Vec3 s = rng.vec(1e-9);
    const Vec3 p = project_spring(s, n);
    EXPECT_NEAR(norm(p), norm(s), kTol * norm(s));
    EXPECT_NEAR(dot(p, n), 0, kTol * norm(s));
    // Same direction within the plane as the plain projection.
    const Vec3 t_part = tangential_part(s, n);
    EXPECT_NEAR(dot(p, t_part), norm(p) * norm(t_part), 10 * kTol * norm(p) * norm(t_part));
  }
}

TEST(ProjectSpring, TangentialSpringIsUnchanged) {
  Rng rng;
  const Vec3 n = rng.unit();
  const Vec3 s = rng.tangent(n, 1e-9);
  expect_vec_near(project_spring(s, n), s, kTol * norm(s));
}

TEST(ProjectSpring, ZeroAndParallelSpringsGiveZero) {
  const Vec3 n(0, 0, 1);
  const Vec3 zero = project_spring(Vec3(), n);
  EXPECT_EQ(norm2(zero), 0);
  const Vec3 par = project_spring(Vec3(0, 0, 3e-9), n);
  EXPECT_EQ(norm2(par), 0);
}

// A bonded pair turning rigidly: n and the spring turn together, and a rigid
// rotation has no relative contact-point velocity, so w_t = 0. The stored
// spring must keep its length, stay normal to n, and turn with the pair.
TEST(ProjectSpring, FollowsARigidlyRotatingPair) {
  const Vec3 n0 = (Real(1) / std::sqrt(Real(3))) * Vec3(1, 1, 1);
  const Vec3 k = (Real(1) / std::sqrt(Real(2))) * Vec3(1, -1, 0);  // rotation axis, normal to n0
  const Vec3 m0 = cross(n0, k);
  // The spring has parts along the axis and along the direction n moves.
  const Vec3 s0 = Real(2e-10) * k + Real(1e-10) * m0;
  const int steps = kDouble ? 2000000 : 20000;
  const Real quarter = Real(kPi) / 2;
  const Real dphi = quarter / steps;

  auto run = [&](int nsteps) {
    const Real d = quarter / nsteps;
    Vec3 s = s0;
    for (int i = 1; i <= nsteps; ++i) {
      const Vec3 n = rotate(n0, k, i * d);
      s = sliding_force(s, n, Vec3(), 1.0, 0.0, 1e30, 1e-10).spring;
      EXPECT_TRUE(i % 100000 != 0 || std::fabs(dot(s, n)) < 1e-6 * norm(s0));
    }
    const Vec3 n_end = rotate(n0, k, quarter);
    const Vec3 m_end = cross(n_end, k);
    // Components in the co-rotating frame (n, k, m) versus the initial ones.
    const Real err = std::sqrt(std::pow(dot(s, k) - dot(s0, k), 2) + std::pow(dot(s, m_end) - dot(s0, m0), 2) +
                               std::pow(dot(s, n_end), 2)) /
                     norm(s0);
    EXPECT_NEAR(norm(s), norm(s0), 100 * kTol * norm(s0));
    return err;
  };
  const Real err = run(steps);
  EXPECT_LT(err, kDouble ? 1e-6 : 1e-3) << "dphi = " << dphi;
  // The projection follows the rotation to O(dphi^2) a step: halving the step
  // halves the error over the quarter turn (first order), so the small
  // residual is time-step error, not drift.
  if (kDouble) {
    const Real e1 = run(20000), e2 = run(40000);
    EXPECT_NEAR(e1 / e2, 2.0, 0.05);
  }
}

// ------------------------------------------------------------------- sliding

TEST(Sliding, BelowCapIsTheLinearLaw) {
  Rng rng;
  for (int t = 0; t < 1000; ++t) {
    const Vec3 n = rng.unit();
    const Vec3 s_old = rng.tangent(n, 1e-10);
    const Vec3 w = rng.tangent(n, 1e-2);
    const Real kT = rng.uniform(0.1, 10), etaT = rng.uniform(0, 1e-8), dt = 1e-10;
    const SlidingResult r = sliding_force(s_old, n, w, kT, etaT, 1e30, dt);
    const Vec3 xi = s_old + dt * w;
    const Vec3 f = -kT * xi - etaT * w;
    EXPECT_FALSE(r.slipping);
    expect_vec_near(r.spring, xi, 10 * kTol * norm(xi));
    expect_vec_near(r.force, f, 10 * kTol * norm(f));
  }
}

TEST(Sliding, NeverExceedsCapAndResetIsConsistent) {
  Rng rng;
  int slips = 0;
  for (int t = 0; t < 5000; ++t) {
    const Vec3 n = rng.unit();
    // Old springs a little off the new tangent plane, as after a step.
    const Vec3 s_old = rng.tangent(n, 1e-9) + rng.uniform(-1e-11, 1e-11) * n;
    const Vec3 w = rng.tangent(n, 1e-1);
    const Real kT = rng.uniform(0.1, 10), etaT = rng.uniform(0, 1e-8), dt = 1e-10;
    const Real Fcrit = rng.uniform(0, 1e-8);
    const SlidingResult r = sliding_force(s_old, n, w, kT, etaT, Fcrit, dt);
    ASSERT_LE(norm(r.force), Fcrit * (1 + kTol));
    const Vec3 trial = -kT * (project_spring(s_old, n) + dt * w) - etaT * w;
    EXPECT_EQ(r.slipping, norm(trial) > Fcrit);
    if (r.slipping) {
      ++slips;
      EXPECT_NEAR(norm(r.force), Fcrit, kTol * Fcrit);
      // Parallel to the trial force: the cap only scales it.
      EXPECT_NEAR(dot(r.force, trial), norm(r.force) * norm(trial), 10 * kTol * norm(r.force) * norm(trial));
      // The reset spring with the same w_t gives back the capped force...
      const Real scale = Fcrit + etaT * norm(w);
      expect_vec_near(-kT * r.spring - etaT * w, r.force, 10 * kTol * scale);
      // ...so a zero-length step from the stored state reproduces it.
      const SlidingResult again = sliding_force(r.spring, n, w, kT, etaT, Fcrit, 0);
      expect_vec_near(again.force, r.force, 100 * kTol * scale);
    }
  }
  EXPECT_GT(slips, 1000);  // the cap was exercised
}

// Constant slip: the force rises elastically, then saturates at F_crit
// against the slip, with the spring at (F_crit - eta |w|)/kT.
TEST(Sliding, SteadySlipSaturatesAtCoulombLimit) {
  const Vec3 n(0, 1, 0), w(1e-3, 0, 0);
  const Real kT = 2.0, etaT = 1e-9, Fcrit = 1e-10, dt = 1e-10;
  Vec3 s;
  SlidingResult r{};
  int first_slip = -1;
  for (int i = 0; i < 2000; ++i) {
    r = sliding_force(s, n, w, kT, etaT, Fcrit, dt);
    s = r.spring;
    if (r.slipping && first_slip < 0) first_slip = i;
  }
  // Elastic until kT (i+1) |w| dt + eta |w| reaches F_crit.
  const int expected = static_cast<int>(std::ceil((Fcrit - etaT * 1e-3) / (kT * 1e-3 * dt))) - 1;
  EXPECT_NEAR(first_slip, expected, 1);
  EXPECT_TRUE(r.slipping);
  expect_vec_near(r.force, Vec3(-Fcrit, 0, 0), kTol * Fcrit);
  EXPECT_NEAR(s.x, (Fcrit - etaT * 1e-3) / kT, 10 * kTol * Fcrit / kT);
}

// Below the cap the spring is elastic: slide forth and back, and it returns
// to zero (no hidden dissipation in the spring update).
TEST(Sliding, ElasticBelowCapIsReversible) {
  const Vec3 n(0, 0, 1), w(3e-3, -1e-3, 0);
  Vec3 s;
  for (int i = 0; i < 500; ++i) s = sliding_force(s, n, w, 1.0, 0.0, 1.0, 1e-10).spring;
  EXPECT_GT(norm(s), 0);
  for (int i = 0; i < 500; ++i) s = sliding_force(s, n, -w, 1.0, 0.0, 1.0, 1e-10).spring;
  EXPECT_LT(norm(s), 10 * kTol * 500 * 1e-10 * norm(w));
}

// ------------------------------------------------------------------ twisting

TEST(Twisting, BelowCapLinearNeverAboveCapResetConsistent) {
  Rng rng;
  int capped = 0;
  for (int t = 0; t < 5000; ++t) {
    const Real a_old = rng.uniform(-1, 1), om = rng.uniform(-1e6, 1e6);
    const Real kQ = rng.uniform(1e-20, 1e-18), etaQ = rng.uniform(0, 1e-26), dt = 1e-10;
    const Real Mcap = rng.uniform(0, 1e-18);
    const TwistResult r = twisting_moment(a_old, om, kQ, etaQ, Mcap, dt);
    ASSERT_LE(std::fabs(r.moment), Mcap * (1 + kTol));
    const Real angle = a_old + om * dt;
    const Real trial = -kQ * angle - etaQ * om;
    if (std::fabs(trial) <= Mcap) {
      EXPECT_NEAR(r.moment, trial, kTol * std::fabs(trial));
      EXPECT_NEAR(r.angle, angle, kTol * std::fabs(angle));
    } else {
      ++capped;
      EXPECT_NEAR(r.moment, std::copysign(Mcap, trial), kTol * Mcap);
      EXPECT_NEAR(-kQ * r.angle - etaQ * om, r.moment, 10 * kTol * (Mcap + etaQ * std::fabs(om)));
    }
  }
  EXPECT_GT(capped, 1000);
}

// ------------------------------------------------------------------- rolling

TEST(Rolling, BelowCapLinearNeverAboveCapResetConsistent) {
  Rng rng;
  int capped = 0;
  for (int t = 0; t < 5000; ++t) {
    const Vec3 n = rng.unit();
    const Vec3 a_old = rng.tangent(n, 1.0) + rng.uniform(-0.01, 0.01) * n;
    const Vec3 om = rng.tangent(n, 1e6);
    // Magnitudes of a 125 nm contact: kR ~ 4 F_C R* ~ 1.5e-17 N m, etaR ~ etaN R*^2.
    const Real kR = rng.uniform(1e-18, 1e-16), etaR = rng.uniform(0, 1e-23), dt = 1e-10;
    const Real Mcap = rng.uniform(1e-18, 1e-17);
    const RollResult r = rolling_moment(a_old, n, om, kR, etaR, Mcap, dt);
    ASSERT_LE(norm(r.moment), Mcap * (1 + kTol));
    const Vec3 angle = project_spring(a_old, n) + dt * om;
    const Vec3 trial = -kR * angle - etaR * om;
    if (norm(trial) <= Mcap) {
      expect_vec_near(r.moment, trial, 10 * kTol * norm(trial));
      expect_vec_near(r.angle, angle, 10 * kTol * norm(angle));
    } else {
      ++capped;
      EXPECT_NEAR(norm(r.moment), Mcap, kTol * Mcap);
      EXPECT_NEAR(dot(r.moment, trial), norm(r.moment) * norm(trial), 10 * kTol * norm(r.moment) * norm(trial));
      expect_vec_near(-kR * r.angle - etaR * om, r.moment, 10 * kTol * (Mcap + etaR * norm(om)));
    }
  }
  EXPECT_GT(capped, 1000);
}

TEST(Rolling, HertzContactHasNoRollingResistance) {
  const TangentialCoefficients c = tangential_coefficients(1e-9, 0.0, 1e9, 1e-8, 1e-9, 0.0, 6.25e-8, 0.5, kPi / 4);
  EXPECT_EQ(c.kR, 0);
  EXPECT_EQ(c.Mroll_cap, 0);
  const RollResult r = rolling_moment(Vec3(0.1, 0, 0), Vec3(0, 0, 1), Vec3(1e6, 0, 0), c.kR, c.etaR, c.Mroll_cap, 1e-10);
  EXPECT_EQ(norm2(r.moment), 0);
  EXPECT_EQ(norm2(r.angle), 0);
}

// -------------------------------------------------------------- coefficients

TEST(TangentialCoefficients, MatchPhysicsFormulas) {
  // A JKR contact of two 125 nm particles (docs/physics.md §8 values).
  const Real E = 1.6e9, nu = 0.2, R = 125e-9, gamma = 1e-4;
  const Real Rs = R / 2;
  const Real Es = 1 / (2 * (1 - nu * nu) / E);
  const Real Gs = 1 / (2 * 2 * (2 - nu) * (1 + nu) / E);
  const Real a0 = std::cbrt(9 * kPi * gamma * Rs * Rs / Es);
  const Real FC = 3 * kPi * gamma * Rs;
  const Real a = 0.8 * a0, etaN = 3e-9;
  const Real x = a / a0;
  const Real Fne = FC * (4 * x * x * x - 4 * std::pow(x, 1.5));  // < 0 here: adhesive
  const Real mu = 0.5, th = kPi / 4;
  const TangentialCoefficients c = tangential_coefficients(a, a0, Gs, etaN, Fne, FC, Rs, mu, th);
  const Real load = std::fabs(Fne + 2 * FC);
  EXPECT_NEAR(c.kT, 8 * Gs * a, kTol * c.kT);
  EXPECT_EQ(c.etaT, etaN);
  EXPECT_NEAR(c.Fcrit, mu * load, kTol * c.Fcrit);
  EXPECT_NEAR(c.kQ, 0.5 * 8 * Gs * a * a * a, kTol * c.kQ);
  EXPECT_NEAR(c.etaQ, 0.5 * etaN * a * a, kTol * c.etaQ);
  EXPECT_NEAR(c.Mtw_cap, 2.0 / 3.0 * a * mu * load, kTol * c.Mtw_cap);
  EXPECT_NEAR(c.kR, 4 * FC * std::pow(x, 1.5) * Rs, kTol * c.kR);
  EXPECT_NEAR(c.etaR, etaN * Rs * Rs, kTol * c.etaR);
  EXPECT_NEAR(c.Mroll_cap, c.kR * th, kTol * c.Mroll_cap);
  // The sliding limit is positive even under the adhesive (negative) load,
  // since F_ne >= -F_C in JKR.
  EXPECT_GT(c.Fcrit, 0);
  // At zero load (x = 1 gives F_ne = 0) the rolling stiffness is 4 F_C R*.
  const TangentialCoefficients c1 = tangential_coefficients(a0, a0, Gs, etaN, 0, FC, Rs, mu, th);
  EXPECT_NEAR(c1.kR, 4 * FC * Rs, kTol * c1.kR);
  // Given the JKR root sqrt(a/a0) (as the contact kernels pass it), kR uses
  // root^3 = (a/a0)^(3/2): the same coefficients to round-off.
  for (Real xr : {Real(0.3), Real(0.8), Real(1.0), Real(2.5)}) {
    const Real ar = xr * a0;
    const TangentialCoefficients g = tangential_coefficients(ar, a0, Gs, etaN, Fne, FC, Rs, mu, th);
    const TangentialCoefficients r = tangential_coefficients(ar, a0, Gs, etaN, Fne, FC, Rs, mu, th, std::sqrt(xr));
    EXPECT_NEAR(r.kR, g.kR, kTol * g.kR) << "a/a0 = " << xr;
    EXPECT_NEAR(r.Mroll_cap, g.Mroll_cap, kTol * g.Mroll_cap);
    EXPECT_EQ(r.kT, g.kT);
    EXPECT_EQ(r.Fcrit, g.Fcrit);
  }
}

// ------------------------------------------------------ contact velocity signs

TEST(ContactVelocity, PureTranslationIsVelocityDifference) {
  const Vec3 vi(1, 2, 3), vj(-0.5, 0.25, 4), n(0, 0, 1);
  expect_vec_near(contact_velocity_pair(vi, vj, Vec3(), Vec3(), 1e-7, 2e-7, n), vi - vj, kTol * 10);
  expect_vec_near(contact_velocity_wall(vi, vj, Vec3(), 1e-7, n), vi - vj, kTol * 10);
}

// The formula against the velocities of the two material points that meet
// at the contact point x_c = x_i + R_i n = x_j - R_j n.
TEST(ContactVelocity, EqualsDifferenceOfSurfacePointVelocities) {
  Rng rng;
  for (int t = 0; t < 200; ++t) {
    const Vec3 n = rng.unit();
    const Real Ri = rng.uniform(1e-7, 4e-7), Rj = rng.uniform(1e-7, 4e-7);
    const Vec3 vi = rng.vec(1), vj = rng.vec(1), wi = rng.vec(1e7), wj = rng.vec(1e7);
    const Vec3 ui = vi + cross(wi, Ri * n);     // surface point of i at x_c
    const Vec3 uj = vj + cross(wj, -Rj * n);    // surface point of j at x_c
    expect_vec_near(contact_velocity_pair(vi, vj, wi, wj, Ri, Rj, n), ui - uj, 100 * kTol);
  }
}

// Two spheres rolling on each other without slip: counter-rotating gears
// with fixed centres, and a sphere rolling over a fixed one.
TEST(ContactVelocity, RollingWithoutSlipHasNoTangentialSlip) {
  const Real Ri = 1e-7, Rj = 3e-7, om = 2e5;
  const Vec3 n(1, 0, 0);
  // Gears: surface speeds Ri om_i = Rj om_j, opposite senses.
  const Vec3 wi(0, 0, om), wj(0, 0, -om * Ri / Rj);
  expect_vec_near(contact_velocity_pair(Vec3(), Vec3(), wi, wj, Ri, Rj, n), Vec3(), kTol * Ri * om);
  // Rolling over a fixed sphere j: v_i = R_i n x W_i, and the normal
  // approach speed stays zero.
  const Vec3 w2(0.3e5, -1e5, 2e5);
  const Vec3 vi = Ri * cross(n, w2);
  const Vec3 w = contact_velocity_pair(vi, Vec3(), w2, Vec3(), Ri, Rj, n);
  expect_vec_near(w, Vec3(), kTol * Ri * norm(w2));
  // A rigid rotation of a touching pair about any axis moves both contact
  // points together.
  const Vec3 W(1e4, -2e4, 3e4);
  const Vec3 xi(0.2e-7, -0.1e-7, 0.3e-7), xj = xi + (Ri + Rj) * n;
  const Vec3 w3 = contact_velocity_pair(cross(W, xi), cross(W, xj), W, W, Ri, Rj, n);
  expect_vec_near(w3, Vec3(), 10 * kTol * norm(W) * norm(xj));
}

// A sphere spinning on the lower wall (n = -y, particle -> wall) with spin
// +z: its bottom point moves in +x, so the slip is +x, the friction pushes
// it in -x, and the friction torque R n x F slows the spin.
TEST(ContactVelocity, SphereSpinningOnAWall) {
  const Real R = 1e-7, om = 1e5;
  const Vec3 n(0, -1, 0), W(0, 0, om);
  const Vec3 w = contact_velocity_wall(Vec3(), Vec3(), W, R, n);
  expect_vec_near(w, Vec3(R * om, 0, 0), kTol * R * om);
  const SlidingResult r = sliding_force(Vec3(), n, tangential_part(w, n), 1.0, 1e-9, 1.0, 1e-10);
  EXPECT_LT(r.force.x, 0);
  const Vec3 torque = R * cross(n, r.force);
  EXPECT_LT(dot(torque, W), 0);
  // Upper wall moving in +x over a resting sphere: slip of the sphere is -x.
  const Vec3 w_top = contact_velocity_wall(Vec3(), Vec3(1, 0, 0), Vec3(), R, Vec3(0, 1, 0));
  expect_vec_near(w_top, Vec3(-1, 0, 0), kTol);
}

// With F on i, -F on j and torques R_i n x F, R_j n x F, the power of the
// sliding dashpot is F.w = -eta |w_t|^2 <= 0 for any motion: the torque
// signs documented in the header are the dissipative ones.
TEST(ContactVelocity, DashpotWithDocumentedTorquesDissipates) {
  Rng rng;
  for (int t = 0; t < 200; ++t) {
    const Vec3 n = rng.unit();
    const Real Ri = rng.uniform(1e-7, 4e-7), Rj = rng.uniform(1e-7, 4e-7), eta = 1e-9;
    const Vec3 vi = rng.vec(1), vj = rng.vec(1), wi = rng.vec(1e7), wj = rng.vec(1e7);
    const Vec3 wt = tangential_part(contact_velocity_pair(vi, vj, wi, wj, Ri, Rj, n), n);
    const Vec3 F = sliding_force(Vec3(), n, wt, 0.0, eta, 1e30, 0).force;
    const Real power = dot(F, vi) - dot(F, vj) + dot(Ri * cross(n, F), wi) + dot(Rj * cross(n, F), wj);
    EXPECT_NEAR(power, -eta * norm2(wt), (kDouble ? 1e-6 : 1e-3) * eta * norm2(wt));
  }
}

// ------------------------------------------------------- device == host

namespace {

// Kernels live outside TEST bodies (private members) so that CUDA's extended
// lambdas are allowed there.
void run_laws_on_device(Kokkos::View<Real* [12], Kokkos::LayoutRight, MemSpace> in,
                        Kokkos::View<Real* [10], Kokkos::LayoutRight, MemSpace> out) {
  Kokkos::parallel_for(
      "coagflow::test_tangential_laws", Kokkos::RangePolicy<ExecSpace>(0, static_cast<int>(in.extent(0))), KOKKOS_LAMBDA(int i) {
        const Vec3 n = Vec3(in(i, 0), in(i, 1), in(i, 2));
        const Vec3 s = Vec3(in(i, 3), in(i, 4), in(i, 5));
        const Vec3 w = Vec3(in(i, 6), in(i, 7), in(i, 8));
        const Real kT = in(i, 9), eta = in(i, 10), Fc = in(i, 11);
        const SlidingResult r = sliding_force(s, n, w, kT, eta, Fc, Real(1e-10));
        const RollResult q = rolling_moment(s, n, w, kT, eta, Fc, Real(1e-10));
        out(i, 0) = r.force.x; out(i, 1) = r.force.y; out(i, 2) = r.force.z;
        out(i, 3) = r.spring.x; out(i, 4) = r.spring.y; out(i, 5) = r.spring.z;
        out(i, 6) = r.slipping ? 1 : 0;
        out(i, 7) = q.moment.x; out(i, 8) = q.moment.y; out(i, 9) = q.moment.z;
      });
}

}  // namespace

TEST(TangentialDevice, ParallelForMatchesHost) {
  const int N = 4096;
  Kokkos::View<Real* [12], Kokkos::LayoutRight, MemSpace> in("in", N);
  Kokkos::View<Real* [10], Kokkos::LayoutRight, MemSpace> out("out", N);
  auto h_in = Kokkos::create_mirror_view(in);
  Rng rng;
  for (int i = 0; i < N; ++i) {
    const Vec3 n = rng.unit(), s = rng.vec(1e-9), w = rng.tangent(n, 1e-1);
    const Real v[12] = {n.x, n.y, n.z, s.x, s.y, s.z, w.x, w.y, w.z,
                        rng.uniform(0.1, 10), rng.uniform(0, 1e-8), rng.uniform(0, 1e-8)};
    for (int c = 0; c < 12; ++c) h_in(i, c) = v[c];
  }
  Kokkos::deep_copy(in, h_in);
  run_laws_on_device(in, out);
  auto h_out = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), out);
  int slips = 0;
  for (int i = 0; i < N; ++i) {
    const Vec3 n(h_in(i, 0), h_in(i, 1), h_in(i, 2)), s(h_in(i, 3), h_in(i, 4), h_in(i, 5)),
        w(h_in(i, 6), h_in(i, 7), h_in(i, 8));
    const SlidingResult r = sliding_force(s, n, w, h_in(i, 9), h_in(i, 10), h_in(i, 11), Real(1e-10));
    const RollResult q = rolling_moment(s, n, w, h_in(i, 9), h_in(i, 10), h_in(i, 11), Real(1e-10));
    const Real F = norm(r.force) + 1e-30, S = norm(r.spring) + 1e-30, M = norm(q.moment) + 1e-30;
    expect_vec_near(Vec3(h_out(i, 0), h_out(i, 1), h_out(i, 2)), r.force, 10 * kTol * F);
    expect_vec_near(Vec3(h_out(i, 3), h_out(i, 4), h_out(i, 5)), r.spring, 10 * kTol * S);
    EXPECT_EQ(h_out(i, 6) != 0, r.slipping);
    expect_vec_near(Vec3(h_out(i, 7), h_out(i, 8), h_out(i, 9)), q.moment, 10 * kTol * M);
    slips += r.slipping;
  }
  EXPECT_GT(slips, 0);
  EXPECT_LT(slips, N);
}
