// Unit tests of the lubrication resistances (kernels/laws/lubrication.hpp):
// Jeffrey-Onishi squeeze against the equal-sphere formula, pair symmetry,
// the h_in/h_out window, Cox-Brenner wall limit, log-order shear terms, the
// Goldman-Cox-Brenner wall block, and the docs/physics.md §8 time scales.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "kernels/laws/lubrication.hpp"
#include "kernels/laws/tangential.hpp"

using namespace coagflow;
using namespace coagflow::law;

namespace {

constexpr bool kDouble = sizeof(Real) == 8;
const Real kTol = kDouble ? Real(1e-12) : Real(2e-5);
// Relative tolerance of a short formula against its double-written reference.
const Real kRel = kDouble ? Real(1e-10) : Real(1e-4);
const LubricationParams kParams{1e-3, 0.01, 0.5};  // docs/physics.md §5 defaults, water

Real six_pi_eta_R(Real R) { return 6 * kPi * kParams.viscosity * R; }

Real X_equal(Real e) { return 1 / (4 * e) + 9.0 / 40 * std::log(1 / e) + 3.0 / 112 * e * std::log(1 / e); }

Real cox_brenner(Real e) { return 1 / e + std::log(1 / e) / 5 + e * std::log(1 / e) / 21; }

struct Rng {
  std::mt19937_64 gen{987};
  Real uniform(Real lo, Real hi) { return std::uniform_real_distribution<double>(lo, hi)(gen); }
  Real log_uniform(Real lo, Real hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
  Vec3 vec(Real s) { return Vec3(uniform(-s, s), uniform(-s, s), uniform(-s, s)); }
  Vec3 unit() {
    for (;;) {
      const Vec3 v = vec(1);
      const Real l = norm(v);
      if (l > 0.1 && l < 1) return (1 / l) * v;
    }
  }
};

}  // namespace

// ------------------------------------------------------------ normal squeeze

TEST(LubricationX, EqualSpheresMatchTheEqualSphereFormula) {
  for (Real e : {1e-4, 1e-3, 0.01, 0.05, 0.2, 0.5}) EXPECT_NEAR(lub_X(e, 1), X_equal(e), kTol * X_equal(e));
  // Leading term 2 lambda^2/(1+lambda)^3 / xi = 1/(4 xi) at lambda = 1.
  const Real xi = 1e-9;
  EXPECT_NEAR(lub_X(xi, 1) * xi, 0.25, 1e-7);
  // For lambda != 1 the leading coefficient is g1 = 2 lambda^2/(1+lambda)^3.
  EXPECT_NEAR(lub_X(xi, 3) * xi, 2 * 9.0 / 64, 1e-7);
}

// At lambda = 1, xi = 2h/(Ri+Rj) is h/R, so the pair coefficient is the
// equal-sphere formula with the value at eps_out subtracted.
TEST(LubricationNormalPair, EqualSpheresUseEpsEqualsHOverR) {
  const Real R = 125e-9;
  for (Real e : {0.01, 0.03, 0.1, 0.3, 0.49}) {
    const Real c = lub_normal_pair_coefficient(e * R, R, R, kParams);
    const Real expected = six_pi_eta_R(R) * (X_equal(e) - X_equal(kParams.eps_out));
    EXPECT_NEAR(c, expected, kRel * expected) << "eps = " << e;
  }
}

// The symmetric (s, p) form in the code is the same function as
// 6 pi eta R_i [X(xi, lambda) - X(xi_out, lambda)] for unequal radii.
TEST(LubricationNormalPair, SymmetricFormEqualsJeffreyOnishiForm) {
  Rng rng;
  for (int t = 0; t < 500; ++t) {
    const Real Ri = rng.log_uniform(50e-9, 800e-9), Rj = rng.log_uniform(50e-9, 800e-9);
    const Real rmin = std::min(Ri, Rj);
    const Real h = rng.uniform(kParams.eps_in, kParams.eps_out) * rmin;
    const Real xi = 2 * h / (Ri + Rj), xi_out = 2 * kParams.eps_out * rmin / (Ri + Rj);
    const Real expected = six_pi_eta_R(Ri) * (lub_X(xi, Rj / Ri) - lub_X(xi_out, Rj / Ri));
    // Relative to the terms, not the difference (it vanishes at h_out).
    const Real scale = six_pi_eta_R(Ri) * lub_X(xi, Rj / Ri);
    EXPECT_NEAR(lub_normal_pair_coefficient(h, Ri, Rj, kParams), expected, kRel * scale);
  }
}

// Swapping i and j (lambda -> 1/lambda, prefactor R_j): the JO coefficients
// make 6 pi eta R_i X(lambda) symmetric, and the coefficient is bit-for-bit
// symmetric, so the force on j evaluated from j's side is exactly -F_i.
TEST(LubricationNormalPair, SwappingThePairGivesTheOppositeForce) {
  Rng rng;
  for (int t = 0; t < 500; ++t) {
    const Real Ri = rng.log_uniform(50e-9, 800e-9), Rj = rng.log_uniform(50e-9, 800e-9);
    const Real xi = rng.log_uniform(1e-4, 0.9);
    const Real lhs = Ri * lub_X(xi, Rj / Ri), rhs = Rj * lub_X(xi, Ri / Rj);
    EXPECT_NEAR(lhs, rhs, kRel * lhs);  // the JO property, in the lambda form

    const Real h = rng.uniform(-0.01, 0.6) * std::min(Ri, Rj);
    const Real ci = lub_normal_pair_coefficient(h, Ri, Rj, kParams);
    const Real cj = lub_normal_pair_coefficient(h, Rj, Ri, kParams);
    EXPECT_EQ(ci, cj);
    const Vec3 n = rng.unit(), vi = rng.vec(1), vj = rng.vec(1);
    const Vec3 Fi = -ci * dot(vi - vj, n) * n;
    const Vec3 Fj = -cj * dot(vj - vi, -n) * (-n);  // j's view: n_j = -n, w_j = v_j - v_i
    EXPECT_EQ(Fi.x, -Fj.x);
    EXPECT_EQ(Fi.y, -Fj.y);
    EXPECT_EQ(Fi.z, -Fj.z);
  }
}

TEST(LubricationNormalPair, WindowClampAndContinuity) {
  const Real Ri = 100e-9, Rj = 300e-9;
  const Real h_in = kParams.eps_in * Ri, h_out = kParams.eps_out * Ri;  // R_min = Ri
  const Real c_in = lub_normal_pair_coefficient(h_in, Ri, Rj, kParams);
  EXPECT_GT(c_in, 0);
  // Zero at and beyond h_out, and it goes to zero continuously there.
  EXPECT_EQ(lub_normal_pair_coefficient(h_out, Ri, Rj, kParams), 0);
  EXPECT_EQ(lub_normal_pair_coefficient(2 * h_out, Ri, Rj, kParams), 0);
  EXPECT_EQ(lub_normal_pair_coefficient(1.0, Ri, Rj, kParams), 0);
  const Real c_near = lub_normal_pair_coefficient(h_out * (1 - 1e-7), Ri, Rj, kParams);
  EXPECT_GT(c_near, 0);
  EXPECT_LT(c_near, 1e-5 * c_in);
  // Clamped (constant) below h_in, inside a JKR contact (h < 0) too.
  for (Real h : {Real(0.5) * h_in, Real(0), Real(-1e-10), -h_in})
    EXPECT_EQ(lub_normal_pair_coefficient(h, Ri, Rj, kParams), c_in);
  // Strictly decreasing through the window.
  Real prev = c_in;
  for (int k = 1; k <= 100; ++k) {
    const Real c = lub_normal_pair_coefficient(h_in + (h_out - h_in) * k / 101.0, Ri, Rj, kParams);
    EXPECT_LT(c, prev);
    prev = c;
  }
}

TEST(LubricationNormalPair, NonNegativeAndFinite) {
  Rng rng;
  for (int t = 0; t < 2000; ++t) {
    const Real Ri = rng.log_uniform(10e-9, 1e-6), Rj = rng.log_uniform(10e-9, 1e-6);
    const Real h = rng.uniform(-0.1, 1.0) * std::min(Ri, Rj);
    const LubricationParams p{1e-3, rng.uniform(1e-3, 0.05), rng.uniform(0.1, 1.0)};
    const Real c = lub_normal_pair_coefficient(h, Ri, Rj, p);
    const Real ct = lub_tangential_pair_coefficient(h, Ri, Rj, p);
    ASSERT_TRUE(std::isfinite(c) && std::isfinite(ct));
    EXPECT_GE(c, 0);
    EXPECT_GE(ct, 0);
  }
}

// -------------------------------------------------------------- normal wall

// ------------------------------------------- Honig's two-sphere resistance

namespace {
LubricationParams honig(Real reach) {
  LubricationParams p = kParams;
  p.honig_reach = reach;
  return p;
}
// Batchelor (1976): the relative mobility of two equal spheres along their
// line of centres, G = A11 - A12 = 1 - 3/(2 rho) + 1/rho^3 - 15/(4 rho^4)
// + O(rho^-6), rho = r/a; Honig's beta is 1/G.
Real batchelor_G(Real rho) {
  return 1 - 3 / (2 * rho) + 1 / (rho * rho * rho) - 15 / (4 * rho * rho * rho * rho);
}
}  // namespace

// The pair resistance c makes beta = 1 + 2c/(6 pi eta a): near contact it is
// the squeeze's 6 pi eta a^2/(4h), far away Batchelor's two-sphere mobility.
TEST(LubricationHonigPair, IsTheSqueezeAtContactAndBatchelorsMobilityFarAway) {
  const Real R = 125e-9;
  LubricationParams p = honig(50);
  p.eps_in = 1e-6;  // no clamp in the range looked at
  for (Real u : {1e-4, 3e-4}) {
    const Real h = u * R;
    EXPECT_NEAR(lub_normal_pair_coefficient(h, R, R, p) * h / (six_pi_eta_R(R) * R / 4), 1.0, 4 * u) << u;  // 1 + 3u
  }
  for (Real u : {8.0, 12.0, 20.0}) {
    const Real beta = 1 + 2 * lub_normal_pair_coefficient(u * R, R, R, p) / six_pi_eta_R(R);
    EXPECT_NEAR(1 / beta, batchelor_G(2 + u), 5e-3 * batchelor_G(2 + u)) << u;
  }
  // Unequal spheres: symmetric bit for bit, and the squeeze's leading
  // 6 pi eta (Ri Rj/(Ri + Rj))^2 / h.
  const Real Rj = 0.4 * R, h = 1e-4 * Rj;
  EXPECT_EQ(lub_normal_pair_coefficient(h, R, Rj, p), lub_normal_pair_coefficient(h, Rj, R, p));
  const Real reduced = R * Rj / (R + Rj);
  EXPECT_NEAR(lub_normal_pair_coefficient(h, R, Rj, p) * h / (6 * kPi * kParams.viscosity * reduced * reduced), 1.0,
              1e-3);
}

TEST(LubricationHonigPair, TaperIsContinuousAndEndsAtTheReach) {
  const Real R = 125e-9, Rj = 0.7 * R, a = 2 * R * Rj / (R + Rj);
  const LubricationParams p = honig(8), untapered = honig(50);
  EXPECT_DOUBLE_EQ(lub_normal_pair_reach(R, Rj, p), 8 * a);
  EXPECT_DOUBLE_EQ(lub_normal_pair_reach(R, Rj, kParams), 0.5 * Rj);
  for (Real u : {0.02, 0.5, 2.0, 3.999})  // untouched below half the reach
    EXPECT_EQ(lub_normal_pair_coefficient(u * a, R, Rj, p), lub_normal_pair_coefficient(u * a, R, Rj, untapered));
  EXPECT_EQ(lub_normal_pair_coefficient(8 * a, R, Rj, p), 0);
  EXPECT_EQ(lub_normal_pair_coefficient(20 * a, R, Rj, p), 0);
  // Continuous at both ends of the taper, and falling across it.
  for (Real u : {4.0, 8.0}) {
    const Real below = lub_normal_pair_coefficient(u * a * (1 - 1e-7), R, Rj, p);
    const Real above = lub_normal_pair_coefficient(u * a * (1 + 1e-7), R, Rj, p);
    EXPECT_NEAR(below, above, 1e-5 * lub_normal_pair_coefficient(4 * a, R, Rj, p)) << u;
  }
  Real last = lub_normal_pair_coefficient(4 * a, R, Rj, p);
  for (int k = 1; k <= 40; ++k) {
    const Real c = lub_normal_pair_coefficient((4 + 0.1 * k) * a, R, Rj, p);
    EXPECT_LT(c, last) << k;
    last = c;
  }
  // Clamped at eps_in R_min like the squeeze (JKR contacts included).
  const Real c_in = lub_normal_pair_coefficient(kParams.eps_in * Rj, R, Rj, p);
  EXPECT_EQ(lub_normal_pair_coefficient(-1e-9, R, Rj, p), c_in);
  EXPECT_EQ(lub_normal_pair_coefficient(0.5 * kParams.eps_in * Rj, R, Rj, p), c_in);
}

TEST(LubricationNormalWall, CoxBrennerFormulaAndLeadingTerm) {
  const Real R = 125e-9;
  for (Real e : {0.01, 0.02, 0.1, 0.4}) {
    const Real expected = six_pi_eta_R(R) * (cox_brenner(e) - cox_brenner(kParams.eps_out));
    EXPECT_NEAR(lub_normal_wall_coefficient(e * R, R, kParams), expected, kRel * expected);
  }
  // Small gaps: c -> 6 pi eta R (R/H) (Reynolds' sphere-plane result).
  const LubricationParams fine{1e-3, 1e-9, 0.5};
  for (Real e : {1e-4, 1e-5, 1e-6}) {
    const Real H = e * R;
    const Real c = lub_normal_wall_coefficient(H, R, fine);
    // The next terms are (1/5) eps ln(1/eps) and the subtracted eps f(eps_out).
    EXPECT_NEAR(c / (six_pi_eta_R(R) * R / H), 1.0, 0.5 * e * std::log(1 / e) + 3 * e);
  }
}

TEST(LubricationNormalWall, WindowClampAndContinuity) {
  const Real R = 400e-9;
  const Real c_in = lub_normal_wall_coefficient(kParams.eps_in * R, R, kParams);
  EXPECT_GT(c_in, 0);
  EXPECT_EQ(lub_normal_wall_coefficient(kParams.eps_out * R, R, kParams), 0);
  EXPECT_EQ(lub_normal_wall_coefficient(3 * R, R, kParams), 0);
  EXPECT_LT(lub_normal_wall_coefficient(kParams.eps_out * R * (1 - 1e-7), R, kParams), 1e-5 * c_in);
  for (Real H : {0.3 * kParams.eps_in * R, 0.0, -1e-10}) EXPECT_EQ(lub_normal_wall_coefficient(H, R, kParams), c_in);
}

// -------------------------------------------------------- tangential (shear)

TEST(LubricationTangentialPair, EqualSpheresAndJeffreyOnishiForm) {
  const Real R = 125e-9;
  for (Real e : {0.01, 0.05, 0.3}) {
    const Real expected = six_pi_eta_R(R) * (std::log(1 / e) - std::log(1 / kParams.eps_out)) / 6;
    EXPECT_NEAR(lub_tangential_pair_coefficient(e * R, R, R, kParams), expected, kRel * expected);
  }
  EXPECT_NEAR(lub_Y(0.01, 1), std::log(100.0) / 6, kTol);
  Rng rng;
  for (int t = 0; t < 300; ++t) {
    const Real Ri = rng.log_uniform(50e-9, 800e-9), Rj = rng.log_uniform(50e-9, 800e-9);
    const Real rmin = std::min(Ri, Rj);
    const Real h = rng.uniform(-0.02, 0.7) * rmin;
    const Real c = lub_tangential_pair_coefficient(h, Ri, Rj, kParams);
    EXPECT_EQ(c, lub_tangential_pair_coefficient(h, Rj, Ri, kParams));  // symmetric
    if (h >= kParams.eps_out * rmin) {
      EXPECT_EQ(c, 0);
      continue;
    }
    const Real hc = std::max(h, kParams.eps_in * rmin);
    const Real xi = 2 * hc / (Ri + Rj), xi_out = 2 * kParams.eps_out * rmin / (Ri + Rj);
    const Real expected = six_pi_eta_R(Ri) * (lub_Y(xi, Rj / Ri) - lub_Y(xi_out, Rj / Ri));
    EXPECT_NEAR(c, expected, kRel * six_pi_eta_R(Ri) * lub_Y(xi, Rj / Ri));
  }
}

TEST(LubricationTangentialWall, GoldmanCoxBrennerLogTerms) {
  const Real R = 125e-9;
  for (Real e : {0.01, 0.1, 0.45}) {
    const Real L = std::log(kParams.eps_out / e);
    const Real ct = lub_tangential_wall_coefficient(e * R, R, kParams);
    const Real cr = lub_wall_rotation_coupling_coefficient(e * R, R, kParams);
    EXPECT_NEAR(ct, six_pi_eta_R(R) * 8.0 / 15 * L, kRel * ct);
    EXPECT_NEAR(cr, six_pi_eta_R(R) * 2.0 / 15 * L, kRel * cr);
  }
  EXPECT_EQ(lub_tangential_wall_coefficient(kParams.eps_out * R, R, kParams), 0);
  EXPECT_EQ(lub_wall_rotation_coupling_coefficient(kParams.eps_out * R, R, kParams), 0);
  EXPECT_EQ(lub_tangential_wall_coefficient(-1e-10, R, kParams),
            lub_tangential_wall_coefficient(kParams.eps_in * R, R, kParams));
}

// Coupling off: exactly the translation term, no torque, normal slip ignored.
TEST(LubricationWallShear, WithoutCouplingIsTranslationOnly) {
  const Real R = 125e-9, ct = lub_tangential_wall_coefficient(0.02 * R, R, kParams);
  const Vec3 n(0, -1, 0);
  const WallShearResult r = lub_wall_shear(Vec3(2, 5, -1), Vec3(1e6, 2e6, 3e6), n, R, ct, 0);
  EXPECT_NEAR(r.force.x, -2 * ct, kTol * ct);
  EXPECT_NEAR(r.force.y, 0, kTol * ct);
  EXPECT_NEAR(r.force.z, ct, kTol * ct);
  EXPECT_EQ(norm2(r.torque), 0);
}

// Coupling on: the resistance block is symmetric (reciprocal theorem) and
// positive definite, and a force-free sphere spun near the wall drifts in
// the rolling direction at a quarter of the rolling speed.
TEST(LubricationWallShear, CoupledBlockIsReciprocalDissipativeAndRolls) {
  const Real R = 125e-9, e = 0.02;
  const Real ct = lub_tangential_wall_coefficient(e * R, R, kParams);
  const Real cr = lub_wall_rotation_coupling_coefficient(e * R, R, kParams);
  Rng rng;
  for (int t = 0; t < 200; ++t) {
    const Vec3 n = rng.unit(), U = rng.vec(1), W = rng.vec(1 / R);
    const WallShearResult r = lub_wall_shear(U, W, n, R, ct, cr);
    EXPECT_LE(dot(r.force, U) + dot(r.torque, W), kRel * ct * norm2(U));
    // Reciprocity: d F_a / d W_b == d T_b / d U_a (the loads are linear).
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        Vec3 ea, eb;
        ea[a] = 1;
        eb[b] = 1;
        const Real dF_dW = lub_wall_shear(Vec3(), eb, n, R, ct, cr).force[a];
        const Real dT_dU = lub_wall_shear(ea, Vec3(), n, R, ct, cr).torque[b];
        EXPECT_NEAR(dF_dW, dT_dU, kRel * ct * R);
      }
  }
  // Lower wall, n = -y, spin -z is rolling towards +x (bottom point moves -x).
  const Vec3 n(0, -1, 0), W(0, 0, -1e5);
  // Force-free translation: -ct U - cr R (W x n) = 0.
  const Vec3 U = (-cr * R / ct) * cross(W, n);
  EXPECT_GT(U.x, 0);
  EXPECT_NEAR(U.x, R * 1e5 / 4, kRel * R * 1e5);
  EXPECT_NEAR(norm(lub_wall_shear(U, W, n, R, ct, cr).force), 0, kRel * ct * U.x);
}

// ------------------------------------------------- docs/physics.md §8 time scales

// At h = eps_in R, Rp = 125 nm, rho = 1000: c/m* ~ 1.5e10 1/s for a pair and
// ~2.9e10 1/s at a wall (2.84e10 with the eps_out value subtracted; the
// quoted 2.9e10 is the bare Cox-Brenner value).
TEST(LubricationTimeScales, MatchPhysicsSection8) {
  const Real R = 125e-9, rho = 1000;
  const Real m = 4.0 / 3 * kPi * R * R * R * rho;
  const Real c_pair = lub_normal_pair_coefficient(kParams.eps_in * R, R, R, kParams);
  EXPECT_NEAR(c_pair / (m / 2), 1.5e10, 0.05e10);
  const Real c_wall = lub_normal_wall_coefficient(kParams.eps_in * R, R, kParams);
  EXPECT_NEAR(c_wall / m, 2.9e10, 0.1e10);
  EXPECT_NEAR(six_pi_eta_R(R) * cox_brenner(kParams.eps_in) / m, 2.9e10, 0.05e10);
}

// ------------------------------------------------------- device == host

namespace {

void lubrication_on_device(Kokkos::View<Real* [3], Kokkos::LayoutRight, MemSpace> in,
                           Kokkos::View<Real* [4], Kokkos::LayoutRight, MemSpace> out, LubricationParams p) {
  Kokkos::parallel_for(
      "coagflow::test_lubrication_laws", Kokkos::RangePolicy<ExecSpace>(0, static_cast<int>(in.extent(0))),
      KOKKOS_LAMBDA(int i) {
        const Real h = in(i, 0), Ri = in(i, 1), Rj = in(i, 2);
        out(i, 0) = lub_normal_pair_coefficient(h, Ri, Rj, p);
        out(i, 1) = lub_tangential_pair_coefficient(h, Ri, Rj, p);
        out(i, 2) = lub_normal_wall_coefficient(h, Ri, p);
        out(i, 3) = lub_tangential_wall_coefficient(h, Ri, p);
      });
}

}  // namespace

TEST(LubricationDevice, ParallelForMatchesHost) {
  const int N = 4096;
  Kokkos::View<Real* [3], Kokkos::LayoutRight, MemSpace> in("in", N);
  Kokkos::View<Real* [4], Kokkos::LayoutRight, MemSpace> out("out", N);
  auto h_in = Kokkos::create_mirror_view(in);
  Rng rng;
  for (int i = 0; i < N; ++i) {
    h_in(i, 1) = rng.log_uniform(50e-9, 800e-9);
    h_in(i, 2) = rng.log_uniform(50e-9, 800e-9);
    h_in(i, 0) = rng.uniform(-0.05, 0.7) * std::min(h_in(i, 1), h_in(i, 2));
  }
  Kokkos::deep_copy(in, h_in);
  lubrication_on_device(in, out, kParams);
  auto h_out = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), out);
  int nonzero = 0;
  for (int i = 0; i < N; ++i) {
    const Real h = h_in(i, 0), Ri = h_in(i, 1), Rj = h_in(i, 2);
    const Real host[4] = {lub_normal_pair_coefficient(h, Ri, Rj, kParams),
                          lub_tangential_pair_coefficient(h, Ri, Rj, kParams),
                          lub_normal_wall_coefficient(h, Ri, kParams), lub_tangential_wall_coefficient(h, Ri, kParams)};
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(h_out(i, k), host[k], 10 * kTol * host[k]);
    nonzero += host[0] > 0;
  }
  EXPECT_GT(nonzero, N / 4);
  EXPECT_LT(nonzero, N);
}
