// Unit tests of the DLVO and hydration laws (docs/physics.md §6, eqs. 8-11):
// forces are -dU/dgap, near-contact and far-field limits, the continuation of
// the hydration force into overlap, and device-callability.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kernels/laws/dlvo_join.hpp"
#include "kernels/laws/electrostatic.hpp"
#include "kernels/laws/hydration.hpp"
#include "kernels/laws/vdw.hpp"

using namespace coagflow;
using namespace coagflow::law;

namespace {

// Paper values (docs/physics.md §8).
constexpr double kA = 1.3e-20;      // Hamaker constant, J
constexpr double kRp = 125e-9;      // primary radius, m
constexpr double kRbig = 400e-9;    // the paper's other radius, for unequal pairs
constexpr double kGamma = 1e-4;     // J/m^2
constexpr double kEstar = 1.6e9 / (2.0 * (1.0 - 0.2 * 0.2));

bool double_precision() { return sizeof(Real) == sizeof(double); }
// Tolerance for the double build, and the looser one the float build can meet.
double tol(double for_double, double for_float) { return double_precision() ? for_double : for_float; }

// Central difference -dU/dgap with a step relative to the gap (all these laws
// vary on a length scale >= the gap itself, or the Debye length).
template <class U>
double minus_dU(U energy, double gap, double step) {
  return -(energy(gap + step) - energy(gap - step)) / (2.0 * step);
}

std::vector<double> log_gaps(double from, double to, int n) {
  std::vector<double> g(n);
  for (int i = 0; i < n; ++i) g[i] = from * std::pow(to / from, double(i) / (n - 1));
  return g;
}

double pair_cutoff(double Ri, double Rj, DoubleLayerParams dl) {
  const double h0 = solve_h0_pair(Ri, Rj, kA, dl, kGamma, kEstar);
  return dlvo_cutoff_gap_pair(Ri, Rj, kA, dl, h0, 1e-6);
}

DoubleLayerParams no_double_layer() { return make_double_layer(80.1, 0.0, 10e-9); }

}  // namespace

TEST(VanDerWaals, PairForceIsMinusEnergyGradientEqualAndUnequalRadii) {
  if (!double_precision()) GTEST_SKIP() << "finite-difference tolerance assumes double";
  const double radii[][2] = {{kRp, kRp}, {kRp, kRbig}, {kRbig, kRp}};
  for (auto& r : radii) {
    const double Ri = r[0], Rj = r[1];
    const double cut = pair_cutoff(Ri, Rj, no_double_layer());
    auto U = [&](double h) { return double(vdw_pp_energy(h, Ri, Rj, kA)); };
    for (double h : log_gaps(0.1e-9, cut, 60)) {
      const double F = vdw_pp_force(h, Ri, Rj, kA);
      EXPECT_LT(F, 0.0);
      EXPECT_NEAR(minus_dU(U, h, 1e-5 * h), F, 1e-6 * std::fabs(F)) << "Ri=" << Ri << " Rj=" << Rj << " h=" << h;
    }
  }
}

TEST(VanDerWaals, PairForceIsSymmetricInTheRadii) {
  for (double h : {0.3e-9, 5e-9, 200e-9})
    EXPECT_DOUBLE_EQ(vdw_pp_force(h, kRp, kRbig, kA), vdw_pp_force(h, kRbig, kRp, kA));
}

TEST(VanDerWaals, WallForceIsMinusEnergyGradient) {
  if (!double_precision()) GTEST_SKIP() << "finite-difference tolerance assumes double";
  const double H0 = solve_h0_wall(kRp, kA, kGamma, kEstar);
  const double cut = dlvo_cutoff_gap_wall(kRp, kA, H0, 1e-6);
  auto U = [&](double H) { return double(vdw_pw_energy(H, kRp, kA)); };
  for (double H : log_gaps(0.1e-9, cut, 60)) {
    const double F = vdw_pw_force(H, kRp, kA);
    EXPECT_LT(F, 0.0);
    EXPECT_NEAR(minus_dU(U, H, 1e-5 * H), F, 1e-6 * std::fabs(F)) << "H=" << H;
  }
}

TEST(VanDerWaals, NearContactLimits) {
  // Equal radii: F -> -A Rp/(12 h^2); unequal: -A R*/(6 h^2); wall: -A R/(6 H^2).
  // The relative correction is O(h/R), so it must shrink tenfold per decade.
  const double Rstar = kRp * kRbig / (kRp + kRbig);
  double prev_pp = 1, prev_un = 1, prev_pw = 1;
  for (double h : {1e-9, 1e-10, 1e-11}) {
    const double e_pp = std::fabs(vdw_pp_force(h, kRp, kRp, kA) / (-kA * kRp / (12 * h * h)) - 1);
    const double e_un = std::fabs(vdw_pp_force(h, kRp, kRbig, kA) / (-kA * Rstar / (6 * h * h)) - 1);
    const double e_pw = std::fabs(vdw_pw_force(h, kRp, kA) / (-kA * kRp / (6 * h * h)) - 1);
    EXPECT_LT(e_pp, 3 * h / kRp);
    EXPECT_LT(e_un, 3 * h / Rstar);
    EXPECT_LT(e_pw, 3 * h / kRp);
    EXPECT_LT(e_pp, 0.2 * prev_pp);
    EXPECT_LT(e_un, 0.2 * prev_un);
    EXPECT_LT(e_pw, 0.2 * prev_pw);
    prev_pp = e_pp, prev_un = e_un, prev_pw = e_pw;
  }
}

TEST(VanDerWaals, FarFieldLimitsAndEnergySeriesBranch) {
  // Far off, point-dipole limits: F -> -(32/3) A Ri^3 Rj^3/u^7, U -> -(16/9) A Ri^3 Rj^3/u^6,
  // and for the wall F -> -(2/3) A R^3/H^4, U -> -(2/9) A R^3/H^3. These exercise
  // the series branch of the energy (no cancellation at small t).
  const double u = 1000 * (kRp + kRbig), h = u - kRp - kRbig;
  const double r3 = std::pow(kRp * kRbig, 3);
  EXPECT_NEAR(vdw_pp_force(h, kRp, kRbig, kA) / (-(32.0 / 3) * kA * r3 / std::pow(u, 7)), 1.0, 1e-5);
  EXPECT_NEAR(vdw_pp_energy(h, kRp, kRbig, kA) / (-(16.0 / 9) * kA * r3 / std::pow(u, 6)), 1.0, 1e-5);
  const double H = 1e4 * kRp;
  EXPECT_NEAR(vdw_pw_force(H, kRp, kA) / (-(2.0 / 3) * kA * std::pow(kRp, 3) / std::pow(H, 4)), 1.0, 1e-3);
  EXPECT_NEAR(vdw_pw_energy(H, kRp, kA) / (-(2.0 / 9) * kA * std::pow(kRp, 3) / std::pow(H, 3)), 1.0, 1e-3);
}

TEST(VanDerWaals, EnergyShapeIsAccurateOnBothSidesOfTheSeriesSwitch) {
  if (!double_precision()) GTEST_SKIP();
  // f(t) = sum_{n>=3} (1/2 - 1/n) t^n summed to convergence in long double is
  // the reference for both branches (series below t = 0.25, closed form above).
  for (double t : {1e-3, 0.05, 0.2, 0.2499999, 0.25, 0.2500001, 0.4, 0.7, 0.9}) {
    long double ref = 0, tn = (long double)t * t * t;
    for (int n = 3; n < 2000; ++n, tn *= t) ref += (0.5L - 1.0L / n) * tn;
    EXPECT_NEAR(detail::hamaker_shape(t, 1 - t), double(ref), 1e-13 * double(ref)) << "t=" << t;
  }
}

TEST(VanDerWaals, WallIsTheLargeRadiusLimitOfThePair) {
  const double H = 3e-9;
  EXPECT_NEAR(vdw_pp_force(H, kRp, 1e6 * kRp, kA) / vdw_pw_force(H, kRp, kA), 1.0, 1e-5);
  EXPECT_NEAR(vdw_pp_energy(H, kRp, 1e6 * kRp, kA) / vdw_pw_energy(H, kRp, kA), 1.0, 1e-5);
}

TEST(DoubleLayer, ParametersAndEqualRadiusForm) {
  const double eps_r = 80.1, psi = 0.025, debye = 10e-9;
  const DoubleLayerParams p = make_double_layer(eps_r, psi, debye);
  EXPECT_DOUBLE_EQ(p.kappa, 1.0 / debye);
  // Equal radii, R* = Rp/2: U = 2 pi eps0 epsr Rp psi^2 ln(1 + e^{-kappa h}) (eq. 11).
  const double h = 3e-9;
  const double U_eq11 = 2 * kPi * kVacuumPermittivity * eps_r * kRp * psi * psi * std::log1p(std::exp(-h / debye));
  EXPECT_NEAR(edl_energy(h, kRp / 2, p), U_eq11, tol(1e-12, 1e-6) * U_eq11);
  const double F_eq11 = 2 * kPi * kVacuumPermittivity * eps_r * kRp * psi * psi / debye * std::exp(-h / debye) /
                        (1 + std::exp(-h / debye));
  EXPECT_NEAR(edl_force(h, kRp / 2, p), F_eq11, tol(1e-12, 1e-6) * F_eq11);
  // Contact values and psi = 0 switch-off.
  EXPECT_NEAR(edl_energy(0, kRp / 2, p), p.prefactor * kRp / 2 * std::log(2.0), tol(1e-14, 1e-6) * p.prefactor * kRp);
  EXPECT_NEAR(edl_force(0, kRp / 2, p), p.prefactor * kRp / 2 * p.kappa / 2, tol(1e-14, 1e-6) * p.prefactor * kRp * p.kappa);
  EXPECT_EQ(edl_force(h, kRp / 2, make_double_layer(eps_r, 0.0, debye)), 0.0);
  // No overflow far inside or far outside.
  EXPECT_TRUE(std::isfinite(edl_energy(-1e-6, kRp / 2, p)));
  EXPECT_TRUE(std::isfinite(edl_force(-1e-6, kRp / 2, p)));
  EXPECT_EQ(edl_force(1e-3, kRp / 2, p), 0.0);
}

TEST(DoubleLayer, ForceIsMinusEnergyGradient) {
  if (!double_precision()) GTEST_SKIP() << "finite-difference tolerance assumes double";
  const DoubleLayerParams p = make_double_layer(80.1, 0.030, 10e-9);
  const double Rstar = kRp * kRbig / (kRp + kRbig);
  const double cut = pair_cutoff(kRp, kRbig, p);
  auto U = [&](double h) { return double(edl_energy(h, Rstar, p)); };
  for (double h : log_gaps(0.1e-9, cut, 60)) {
    const double F = edl_force(h, Rstar, p);
    EXPECT_GT(F, 0.0);
    const double step = 1e-5 * std::fmin(h, 1.0 / p.kappa);
    EXPECT_NEAR(minus_dU(U, h, step), F, 1e-6 * F) << "h=" << h;
  }
}

TEST(Hydration, ForceIsMinusEnergyGradientIncludingOverlapContinuation) {
  if (!double_precision()) GTEST_SKIP() << "finite-difference tolerance assumes double";
  const HydrationParams p{2e8, 3e-10};
  auto U = [&](double H) { return double(hydration_energy(H, kRp, p)); };
  // Overlap side (linear continuation), across H = 0, and out to 30 decay lengths.
  std::vector<double> gaps = {-3e-9, -1e-9, -3e-10, -1e-11, 0.0, 1e-11};
  for (double H : log_gaps(0.1e-9, 30 * p.delta0, 40)) gaps.push_back(H);
  for (double H : gaps) {
    const double F = hydration_force(H, kRp, p);
    EXPECT_GT(F, 0.0);
    EXPECT_NEAR(minus_dU(U, H, 1e-5 * p.delta0), F, 1e-6 * F) << "H=" << H;
  }
}

TEST(Hydration, PaperFormAndLinearContinuation) {
  const HydrationParams p{2e8, 3e-10};
  const double k0 = kPi * kRp * p.F0;  // contact stiffness, docs/physics.md §8 quotes ~79 N/m
  EXPECT_NEAR(k0, 79.0, 0.5);
  const double H = 0.5e-9;
  EXPECT_NEAR(hydration_force(H, kRp, p), k0 * p.delta0 * std::exp(-H / p.delta0), tol(1e-12, 1e-6) * k0 * p.delta0);
  EXPECT_NEAR(hydration_energy(H, kRp, p), k0 * p.delta0 * p.delta0 * std::exp(-H / p.delta0),
              tol(1e-12, 1e-6) * k0 * p.delta0 * p.delta0);
  // Continuation: value and slope match at H = 0; straight line inside.
  const double F0 = hydration_force(0.0, kRp, p);
  EXPECT_NEAR(hydration_force(-1e-25, kRp, p), F0, 1e-12 * F0);
  const double eps = tol(1e-13, 1e-12);  // one-sided slopes differ by O(eps/delta0) ~ 2e-4 (double)
  const double slope_left = (F0 - hydration_force(-eps, kRp, p)) / eps;
  const double slope_right = (hydration_force(eps, kRp, p) - F0) / eps;
  EXPECT_NEAR(slope_left, -k0, tol(1e-6, 1e-2) * k0);
  EXPECT_NEAR(slope_right, -k0, tol(1e-3, 1e-2) * k0);
  const double slope_in = (hydration_force(-2e-9, kRp, p) - hydration_force(-1e-9, kRp, p)) / (-1e-9);
  EXPECT_NEAR(slope_in, -k0, tol(1e-9, 1e-5) * k0);
  EXPECT_TRUE(std::isfinite(hydration_force(-100e-9, kRp, p)));
  EXPECT_NEAR(hydration_energy(-1e-25, kRp, p), hydration_energy(1e-25, kRp, p), 1e-12 * k0 * p.delta0 * p.delta0);
}

namespace {
// A free function: CUDA extended lambdas may not live in a TEST body.
void dlvo_laws_on_device(Kokkos::View<Real* [6], MemSpace> out, DoubleLayerParams dl, HydrationParams hp, Real Ri,
                         Real Rj, Real A, Real Rstar) {
  const int n = static_cast<int>(out.extent(0));
  Kokkos::parallel_for(
      "law_eval", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const int i) {
        const Real h = Real(0.1e-9) * math::pow(Real(2000), Real(i) / Real(n - 1));
        out(i, 0) = vdw_pp_force(h, Ri, Rj, A);
        out(i, 1) = vdw_pp_energy(h, Ri, Rj, A);
        out(i, 2) = vdw_pw_force(h, Ri, A);
        out(i, 3) = edl_force(h, Rstar, dl);
        out(i, 4) = hydration_force(h - Real(1e-9), Ri, hp);
        out(i, 5) = dlvo_pair_force(h, Real(1.6e-9), Ri, Rj, A, dl);
      });
}
}  // namespace

TEST(DeviceCallability, DlvoAndHydrationLawsMatchHostInsideParallelFor) {
  const int n = 257;
  const DoubleLayerParams dl = make_double_layer(80.1, 0.02, 10e-9);
  const HydrationParams hp{2e8, 3e-10};
  const Real Ri = kRp, Rj = kRbig, A = kA, Rstar = kRp * kRbig / (kRp + kRbig);
  Kokkos::View<Real* [6], MemSpace> out("out", n);
  dlvo_laws_on_device(out, dl, hp, Ri, Rj, A, Rstar);
  auto host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), out);
  const double tol = double_precision() ? 1e-12 : 1e-5;  // device FMA contraction may differ in the last bits
  for (int i = 0; i < n; ++i) {
    const Real h = Real(0.1e-9) * math::pow(Real(2000), Real(i) / Real(n - 1));
    const double expect[6] = {vdw_pp_force(h, Ri, Rj, A), vdw_pp_energy(h, Ri, Rj, A), vdw_pw_force(h, Ri, A),
                              edl_force(h, Rstar, dl), hydration_force(h - Real(1e-9), Ri, hp),
                              dlvo_pair_force(h, Real(1.6e-9), Ri, Rj, A, dl)};
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(host(i, k), expect[k], tol * std::fabs(expect[k])) << i << "," << k;
  }
}
