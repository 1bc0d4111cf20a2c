// Unit tests of the JKR / Hertz contact laws, the normal damping and the
// effective moduli (docs/physics.md §6, §8): the closed-form contact radius against
// an independent solve of the implicit relation, the characteristic points of
// the JKR curve, energy consistency (finite differences and Johnson's
// elastic + surface energy), and a device evaluation.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "kernels/laws/jkr.hpp"

#include <random>

using namespace coagflow;
using namespace coagflow::law;

namespace {

constexpr double kRp = 125e-9, kGamma = 1e-4, kE = 1.6e9, kNu = 0.2;

bool double_precision() { return sizeof(Real) == sizeof(double); }
// Tolerance for the double build, and the looser one the float build can meet.
double tol(double for_double, double for_float) { return double_precision() ? for_double : for_float; }

JkrScales paper_scales() { return jkr_scales(kGamma, kRp / 2, effective_young(kE, kNu, kE, kNu)); }

// Reference x(d): bisection of the implicit relation on the stable branch
// x >= 6^{-2/3} (where dd/dx >= 0), in long double. At d = -1 the root is
// the double root x = 6^{-2/3} (the turning point), which bisection can only
// locate to ~sqrt(epsilon), so there the exact value is used.
long double reference_x_of_d(long double d) {
  if (d <= -1) return std::pow(6.0L, -2.0L / 3.0L);
  auto d_of_x = [](long double x) {
    return std::cbrt(6.0L) * (2 * x * x - (4.0L / 3.0L) * std::sqrt(x));
  };
  long double lo = std::pow(6.0L, -2.0L / 3.0L), hi = 2;
  while (d_of_x(hi) < d) hi *= 2;
  for (int i = 0; i < 200; ++i) {
    const long double mid = 0.5L * (lo + hi);
    (d_of_x(mid) < d ? lo : hi) = mid;
  }
  return 0.5L * (lo + hi);
}

// Golden-section minimiser and bisection root finder for scalar checks.
double argmin(const std::function<double(double)>& f, double a, double b) {
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double c = b - g * (b - a), d = a + g * (b - a);
  for (int i = 0; i < 200; ++i) {
    if (f(c) < f(d)) b = d; else a = c;
    c = b - g * (b - a), d = a + g * (b - a);
  }
  return 0.5 * (a + b);
}
double root(const std::function<double(double)>& f, double a, double b) {
  const bool rising = f(a) < 0;
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (a + b);
    ((f(m) < 0) == rising ? a : b) = m;
  }
  return 0.5 * (a + b);
}

}  // namespace

TEST(JkrClosedForm, MatchesBisectionOfImplicitRelation) {
  if (!double_precision()) GTEST_SKIP() << "1e-10 tolerance assumes double";
  // d from the pull-off point -1 to deep compression 100, denser near -1 where
  // x(d) has its square-root turning point.
  for (int i = 0; i <= 2000; ++i) {
    const double d = i == 0 ? -1.0
                     : i <= 1000 ? -1.0 + 1e-6 * std::pow(1e6, i / 1000.0)
                                 : 100.0 * (i - 1000) / 1000.0;
    const double x = jkr_x_of_d(d);
    const double ref = double(reference_x_of_d(d));
    EXPECT_NEAR(x, ref, 1e-10 * ref) << "d=" << d;
    EXPECT_NEAR(jkr_d_of_x(x), d, 1e-12 * std::fmax(1.0, std::fabs(d))) << "d=" << d;
  }
  EXPECT_NEAR(jkr_x_of_d(-1.0), std::pow(6.0, -2.0 / 3.0), 1e-10);  // exact turning point
}

TEST(JkrClosedForm, SpecCheckValues) {
  // d = -1 is a square-root turning point: x is only determined to
  // ~sqrt(epsilon) there, i.e. ~1e-3 in float.
  EXPECT_NEAR(jkr_x_of_d(-1.0), 0.302853, tol(5e-7, 1e-3));
  EXPECT_NEAR(jkr_x_of_d(0.0), 0.763143, tol(5e-7, 1e-6));
  // Below the pull-off point there is no solution; the law clamps to d = -1.
  EXPECT_DOUBLE_EQ(jkr_x_of_d(-1.5), jkr_x_of_d(-1.0));
}

TEST(JkrForce, CharacteristicPointsOfTheCurve) {
  const JkrScales s = paper_scales();
  const double FC = s.FC, dC = s.deltaC;
  auto F_of_d = [&](double d) { return double(jkr_force(d * dC, s)) / FC; };
  EXPECT_NEAR(F_of_d(0.0), -8.0 / 9.0, tol(1e-12, 1e-6));   // first touch
  EXPECT_NEAR(F_of_d(-1.0), -5.0 / 9.0, tol(1e-12, 2e-3));  // pull-off (contact breaks)
  const double d_min = argmin(F_of_d, -1.0, 0.5);
  EXPECT_NEAR(F_of_d(d_min), -1.0, tol(1e-12, 1e-6));       // minimum is -F_C ...
  EXPECT_NEAR(d_min, -0.4807, tol(1e-4, 1e-3));             // ... at d = -(1/3) 3^{1/3}
  const double d_eq = root(F_of_d, 0.0, 5.0);
  EXPECT_NEAR(d_eq, 1.2114, 1e-4);                          // zero-load overlap (2/3) 6^{1/3}
  EXPECT_NEAR(jkr_contact_radius(d_eq * dC, s), s.a0, tol(1e-9, 1e-6) * s.a0);  // a = a0 at zero load
}

TEST(JkrScalesAtPaperValues, MatchSection8) {
  const double Estar = effective_young(kE, kNu, kE, kNu);
  EXPECT_NEAR(Estar, kE / (2 * (1 - kNu * kNu)), tol(1e-12, 1e-6) * kE);
  const JkrScales s = paper_scales();
  EXPECT_NEAR(s.a0, 2.37e-9, 0.005e-9);
  EXPECT_NEAR(s.deltaC, 0.025e-9, 0.0005e-9);
  EXPECT_NEAR(s.FC, 5.9e-11, 0.05e-11);
  // Definitions, independently: a0^3 = 9 pi gamma R*^2/E*, deltaC = a0^2/(2 6^{1/3} R*).
  const double Rstar = kRp / 2;
  EXPECT_NEAR(std::pow(s.a0, 3), 9 * kPi * kGamma * Rstar * Rstar / Estar, tol(1e-12, 1e-6) * std::pow(s.a0, 3));
  EXPECT_NEAR(s.deltaC, s.a0 * s.a0 / (2 * std::cbrt(6.0) * Rstar), tol(1e-12, 1e-6) * s.deltaC);
}

TEST(JkrEnergy, ForceIsEnergyGradientInOverlap) {
  if (!double_precision()) GTEST_SKIP() << "finite-difference tolerance assumes double";
  const JkrScales s = paper_scales();
  auto U = [&](double delta) { return double(jkr_energy(delta, s)); };
  for (int i = 0; i <= 400; ++i) {
    const double d = -0.99 + 10.99 * i / 400.0;
    const double delta = d * s.deltaC, step = 1e-5 * s.deltaC;
    const double F = jkr_force(delta, s);
    const double FD = (U(delta + step) - U(delta - step)) / (2 * step);  // F = dU/d(overlap)
    // Relative to |F|, with a floor of 1e-3 F_C near the zero-load crossing.
    EXPECT_NEAR(FD, F, 1e-6 * std::fmax(std::fabs(F), 1e-3 * s.FC)) << "d=" << d;
  }
}

TEST(JkrEnergy, EqualsJohnsonElasticMinusSurfaceEnergy) {
  // Independent construction: JKR state = Hertz field at radius a minus a flat
  // punch of displacement Delta = sqrt(2 pi w a/E*), w = 2 gamma (F_C = 3 pi gamma R*).
  // U_E = U_Hertz(a) - P_Hertz Delta + E* a Delta^2, U = U_E - w pi a^2.
  const double Rstar = kRp / 2, Estar = effective_young(kE, kNu, kE, kNu);
  const JkrScales s = jkr_scales(kGamma, Rstar, Estar);
  for (double d : {-1.0, -0.5, 0.0, 1.2114, 5.0, 50.0}) {
    const double a = jkr_contact_radius(d * s.deltaC, s);
    const double Delta = std::sqrt(4 * kPi * kGamma * a / Estar);
    const double UE = 8.0 / 15 * Estar * std::pow(a, 5) / (Rstar * Rstar) - 4.0 / 3 * Estar * a * a * a / Rstar * Delta +
                      Estar * a * Delta * Delta;
    const double U = UE - 2 * kGamma * kPi * a * a;
    EXPECT_NEAR(jkr_energy(d * s.deltaC, s), U, tol(1e-9, 1e-5) * std::fmax(std::fabs(U), s.FC * s.deltaC)) << "d=" << d;
    // The same construction gives the overlap: delta = a^2/R* - Delta.
    EXPECT_NEAR(a * a / Rstar - Delta, d * s.deltaC, tol(1e-8, 1e-5) * std::fmax(1.0, std::fabs(d)) * s.deltaC)
        << "d=" << d;
  }
}

TEST(Hertz, ForceEnergyRadiusAndJkrLimit) {
  const double Rstar = kRp / 2, Estar = effective_young(kE, kNu, kE, kNu);
  EXPECT_EQ(hertz_force(0.0, Rstar, Estar), 0.0);
  EXPECT_EQ(hertz_force(-1e-10, Rstar, Estar), 0.0);
  EXPECT_EQ(hertz_energy(-1e-10, Rstar, Estar), 0.0);
  EXPECT_EQ(hertz_contact_radius(-1e-10, Rstar), 0.0);
  const double delta = 0.1e-9;
  EXPECT_NEAR(hertz_force(delta, Rstar, Estar), 4.0 / 3 * Estar * std::sqrt(Rstar) * std::pow(delta, 1.5),
              tol(1e-12, 1e-6) * hertz_force(delta, Rstar, Estar));
  EXPECT_NEAR(hertz_contact_radius(delta, Rstar), std::sqrt(Rstar * delta), tol(1e-12, 1e-6) * std::sqrt(Rstar * delta));
  if (double_precision()) {
    auto U = [&](double x) { return double(hertz_energy(x, Rstar, Estar)); };
    for (double dl : {1e-12, 1e-11, 1e-10, 1e-9, 5e-9}) {
      const double F = hertz_force(dl, Rstar, Estar), step = 1e-5 * dl;
      EXPECT_NEAR((U(dl + step) - U(dl - step)) / (2 * step), F, 1e-6 * F) << dl;
    }
  }
  // Deep in compression adhesion is negligible: JKR -> Hertz. From
  // delta = a^2/R* - sqrt(2 pi w a/E*) the contact radius converges as d^{-3/4}
  // and the force as d^{-3/2} (31x and 5.6x per decade of d).
  const JkrScales s = jkr_scales(kGamma, Rstar, Estar);
  double prev = 1, prev_a = 1;
  for (double d : {1e2, 1e3, 1e4}) {
    const double dl = d * s.deltaC;
    const double err = std::fabs(jkr_force(dl, s) / hertz_force(dl, Rstar, Estar) - 1);
    const double err_a = std::fabs(jkr_contact_radius(dl, s) / hertz_contact_radius(dl, Rstar) - 1);
    EXPECT_LT(err, prev / 20) << d;
    EXPECT_LT(err_a, prev_a / 4) << d;
    prev = err, prev_a = err_a;
  }
  EXPECT_LT(prev, 1e-5);
  EXPECT_LT(prev_a, 1e-3);
}

TEST(EffectiveModuli, Definitions) {
  EXPECT_NEAR(effective_shear(kE, kNu, kE, kNu), kE / (4 * (2 - kNu) * (1 + kNu)), tol(1e-12, 1e-6) * kE);
  // A rigid partner contributes nothing: E* -> E/(1-nu^2).
  EXPECT_NEAR(effective_young(kE, kNu, 1e30, 0.3), kE / (1 - kNu * kNu), tol(1e-12, 1e-6) * kE);
  EXPECT_DOUBLE_EQ(effective_young(kE, kNu, 3e9, 0.3), effective_young(3e9, 0.3, kE, kNu));
}

TEST(NormalDamping, AlphaPolynomialAndCoefficient) {
  // alpha(e) = 1.2728 - 4.2783 e + 11.087 e^2 - 22.348 e^3 + 27.467 e^4 - 18.022 e^5 + 4.8218 e^6
  const double c[] = {1.2728, -4.2783, 11.087, -22.348, 27.467, -18.022, 4.8218};
  for (double e : {0.0, 0.1, 0.5, 0.9, 1.0}) {
    double expect = 0;
    for (int k = 0; k < 7; ++k) expect += c[k] * std::pow(e, k);
    EXPECT_NEAR(damping_alpha(e), expect, tol(1e-12, 2e-6));
  }
  EXPECT_NEAR(damping_alpha(1.0), 0.0, 1e-3);  // perfectly elastic: no damping
  for (double e = 0.0; e < 1.0; e += 0.01) EXPECT_GT(damping_alpha(e), damping_alpha(e + 0.01));  // monotone
  const double mstar = 4.1e-18, a = 1e-9, Estar = 8.3e8;
  EXPECT_NEAR(normal_damping_coefficient(0.5, mstar, a, Estar),
              std::sqrt(2.0) * damping_alpha(0.5) * std::sqrt(mstar * 4.0 / 3 * Estar * a),
              tol(1e-12, 1e-6) * normal_damping_coefficient(0.5, mstar, a, Estar));
}

TEST(NormalDamping, JkrFormFromTheRootEqualsTheGeneralForm) {
  // The pair and wall kernels take eta_N from the JKR root y = sqrt(a/a0):
  // sqrt(m* (4/3) E* a0) y. Across the whole stable branch (d from the
  // pull-off point -1 to deep compression) it must equal the general form at
  // a = a0 y^2 to round-off.
  const JkrScales s = jkr_scales(1e-4, 62.5e-9, 8.3e8);
  const double mstar = 4.1e-18, Estar = 8.3e8;
  for (double e : {0.1, 0.5, 0.9}) {
    for (double d = -1.0; d <= 40.0; d += 0.37) {
      const JkrContact c = jkr_contact(d * s.deltaC, s);
      EXPECT_NEAR(c.radius, s.a0 * c.root * c.root, tol(1e-15, 1e-6) * c.radius) << "d = " << d;
      const double general = normal_damping_coefficient(e, mstar, c.radius, Estar);
      EXPECT_NEAR(normal_damping_coefficient_jkr(damping_prefactor(e), mstar, s.a0, c.root, Estar), general,
                  tol(1e-14, 1e-6) * general)
          << "e = " << e << ", d = " << d;
    }
  }
  EXPECT_EQ(elastic_contact(1e-10, false, s, 62.5e-9, Estar).root, 0.0) << "Hertz has no JKR root";
}

TEST(NormalDamping, HertzDashpotRestitutionIndependentOfSpeed) {
  // One-dimensional Hertz + eta_N collision of the relative coordinate,
  // m* ddot(delta) = -F_Hertz - eta_N(a(delta)) dot(delta), integrated by RK4.
  // With Tsuji's alpha(e) and the sqrt(2) convention the rebound speed ratio
  // is the requested e at any impact speed (the full DEM collision test lives
  // in the integration suite).
  const double Rstar = kRp / 2, Estar = effective_young(kE, kNu, kE, kNu), mstar = 4.1e-18;
  for (double e : {0.5, 0.8}) {
    for (double v0 : {0.01, 1.0}) {
      auto acc = [&](double d, double v) {
        if (d <= 0) return 0.0;
        const double a = hertz_contact_radius(d, Rstar);
        return (-double(hertz_force(d, Rstar, Estar)) - double(normal_damping_coefficient(e, mstar, a, Estar)) * v) /
               mstar;
      };
      // Contact time ~ 2.87 (m*^2/(R* E*^2 v0))^{1/5}; 20000 steps per contact.
      const double tc = 2.87 * std::pow(mstar * mstar / (Rstar * Estar * Estar * v0), 0.2);
      const double dt = tc / 20000;
      double d = 0, v = v0;
      for (int i = 0; i < 200000 && d >= 0; ++i) {
        const double k1x = v, k1v = acc(d, v);
        const double k2x = v + 0.5 * dt * k1v, k2v = acc(d + 0.5 * dt * k1x, k2x);
        const double k3x = v + 0.5 * dt * k2v, k3v = acc(d + 0.5 * dt * k2x, k3x);
        const double k4x = v + dt * k3v, k4v = acc(d + dt * k3x, k4x);
        d += dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
        v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
      }
      ASSERT_LT(d, 0.0) << "no rebound";
      EXPECT_NEAR(-v / v0, e, 0.01) << "e=" << e << " v0=" << v0;
    }
  }
}

namespace {
// A free function: CUDA extended lambdas may not live in a TEST body.
void jkr_laws_on_device(Kokkos::View<Real* [5], MemSpace> out, JkrScales s, Real Rstar, Real Estar) {
  const int n = static_cast<int>(out.extent(0));
  Kokkos::parallel_for(
      "jkr_eval", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const int i) {
        const Real overlap = (Real(-1) + Real(11) * Real(i) / Real(n - 1)) * s.deltaC;
        out(i, 0) = jkr_force(overlap, s);
        out(i, 1) = jkr_energy(overlap, s);
        out(i, 2) = jkr_contact_radius(overlap, s);
        out(i, 3) = hertz_force(overlap, Rstar, Estar);
        out(i, 4) = normal_damping_coefficient(Real(0.5), Real(4.1e-18), jkr_contact_radius(overlap, s), Estar);
      });
}
}  // namespace

TEST(DeviceCallability, JkrLawsMatchHostInsideParallelFor) {
  const JkrScales s = paper_scales();
  const Real Rstar = kRp / 2, Estar = effective_young(kE, kNu, kE, kNu);
  const int n = 301;
  Kokkos::View<Real* [5], MemSpace> out("out", n);
  jkr_laws_on_device(out, s, Rstar, Estar);
  auto host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), out);
  const double tol = double_precision() ? 1e-12 : 1e-5;
  for (int i = 0; i < n; ++i) {
    const Real overlap = (Real(-1) + Real(11) * Real(i) / Real(n - 1)) * s.deltaC;
    const double expect[5] = {jkr_force(overlap, s), jkr_energy(overlap, s), jkr_contact_radius(overlap, s),
                              hertz_force(overlap, Rstar, Estar),
                              normal_damping_coefficient(Real(0.5), Real(4.1e-18), jkr_contact_radius(overlap, s), Estar)};
    for (int k = 0; k < 5; ++k)
      EXPECT_NEAR(host(i, k), expect[k], tol * std::fmax(std::fabs(expect[k]), 1e-30)) << i << "," << k;
  }
}

// math::cbrt replaces the library's on the host (the JKR root needs one per
// contact): within 1 ulp of the root over the normal range (reference: the
// long double cbrtl; glibc's double cbrt itself is off by up to 3 ulp), and
// the library's answer at zero, negatives, subnormals, Inf and NaN.
TEST(FastCubeRoot, WithinOneUlpOfTheRoot) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> expo(-300, 299), mant(1, 10);  // the fast path: up to 1e300
  int worse = 0;
  for (int k = 0; k < 200000; ++k) {
    const double x = mant(rng) * std::pow(10.0, expo(rng));
    const long double exact = std::cbrt(static_cast<long double>(x));
    const double got = coagflow::math::cbrt(x), near = static_cast<double>(exact);
    if (std::fabs(static_cast<long double>(got) - exact) > std::fabs(std::nextafter(near, 0.0) - near)) ++worse;
  }
  EXPECT_EQ(worse, 0);
  for (double x : {1.0, 8.0, 27.0, 1e-300, 1e300, 2.2250738585072014e-308, 1.7976931348623157e308})
    EXPECT_NEAR(coagflow::math::cbrt(x), std::cbrt(x), 1e-15 * std::cbrt(x)) << x;
  for (double x : {0.0, -0.0, -8.0, 1e-310, double(INFINITY), -double(INFINITY)})
    EXPECT_EQ(coagflow::math::cbrt(x), std::cbrt(x)) << x;
  EXPECT_TRUE(std::isnan(coagflow::math::cbrt(NAN)));
}

TEST(ElasticContact, IsJkrWhenAdhesiveAndHertzOtherwise) {
  const JkrScales s = paper_scales();
  const Real Rstar = Real(kRp / 2), Estar = Real(effective_young(kE, kNu, kE, kNu));
  for (const double f : {-0.9, -0.3, 0.0, 0.5, 3.0}) {
    const Real d = Real(f * s.deltaC);
    const JkrContact a = elastic_contact(d, true, s, Rstar, Estar), j = jkr_contact(d, s);
    EXPECT_EQ(a.radius, j.radius);
    EXPECT_EQ(a.force, j.force);
    const JkrContact h = elastic_contact(d, false, s, Rstar, Estar);
    EXPECT_EQ(h.radius, hertz_contact_radius(d, Rstar));
    EXPECT_EQ(h.force, hertz_force(d, Rstar, Estar));
    if (f <= 0) {
      EXPECT_EQ(h.force, Real(0));  // Hertz has no tension
    }
    if (f < 0) {
      EXPECT_LT(a.force, Real(0));  // JKR holds on in tension
    }
  }
}
