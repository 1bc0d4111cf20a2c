// Unit tests of the DLVO-JKR join (h0) and the DLVO cut-off gap
// (docs/physics.md §6 [choice]): force continuity at contact formation, the
// psi = 0 closed-form estimate of h0, and the cut-off's defining property.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "kernels/laws/dlvo_join.hpp"

using namespace coagflow;
using namespace coagflow::law;

namespace {

constexpr double kA = 1.3e-20, kRp = 125e-9, kRbig = 400e-9, kGamma = 1e-4;
constexpr double kEstar = 1.6e9 / (2.0 * (1.0 - 0.2 * 0.2));
constexpr double kThreshold = 1e-6;

bool double_precision() { return sizeof(Real) == sizeof(double); }

DoubleLayerParams layer(double psi) { return make_double_layer(80.1, psi, 10e-9); }

double pair_dlvo(double h, double Ri, double Rj, DoubleLayerParams dl) {
  return vdw_pp_force(h, Ri, Rj, kA) + edl_force(h, Ri * Rj / (Ri + Rj), dl);
}

}  // namespace

TEST(DlvoJoin, H0WithoutDoubleLayerMatchesNearContactEstimate) {
  // Near contact F_vdW ~ -A R*/(6 h^2) and F_C = 3 pi gamma R*, so
  // h0 ~ sqrt(A/(16 pi gamma)) ~ 1.6 nm, independent of the radii.
  const double estimate = std::sqrt(kA / (16 * kPi * kGamma));
  EXPECT_NEAR(estimate, 1.6e-9, 0.05e-9);
  const double h0 = solve_h0_pair(kRp, kRp, kA, layer(0.0), kGamma, kEstar);
  EXPECT_NEAR(h0 / estimate, 1.0, 0.03);
  const double h0_unequal = solve_h0_pair(kRp, kRbig, kA, layer(0.0), kGamma, kEstar);
  EXPECT_NEAR(h0_unequal / estimate, 1.0, 0.03);
  // Wall (R* = R, gamma_w in the same convention): same estimate.
  EXPECT_NEAR(solve_h0_wall(kRp, kA, kGamma, kEstar) / estimate, 1.0, 0.03);
}

TEST(DlvoJoin, ForceIsContinuousAtContactFormation) {
  const double tol = double_precision() ? 1e-10 : 1e-5;
  const double radii[][2] = {{kRp, kRp}, {kRp, kRbig}};
  for (auto& r : radii) {
    for (double psi : {0.0, 0.025, 0.1}) {
      const DoubleLayerParams dl = layer(psi);
      const double Ri = r[0], Rj = r[1], Rstar = Ri * Rj / (Ri + Rj);
      const double h0 = solve_h0_pair(Ri, Rj, kA, dl, kGamma, kEstar);
      const double jkr_at_touch = jkr_force(0.0, jkr_scales(kGamma, Rstar, kEstar));
      const double dlvo_at_touch = vdw_pp_force(h0, Ri, Rj, kA) + edl_force(0.0, Rstar, dl);
      EXPECT_NEAR(dlvo_at_touch, jkr_at_touch, tol * std::fabs(jkr_at_touch)) << "psi=" << psi;
      // The device-side joined law gives the same value at h = 0.
      EXPECT_NEAR(dlvo_pair_force(0.0, h0, Ri, Rj, kA, dl), jkr_at_touch, tol * std::fabs(jkr_at_touch));
    }
  }
  const double H0 = solve_h0_wall(kRp, kA, 3 * kGamma, kEstar);
  const double jkr_w = jkr_force(0.0, jkr_scales(3 * kGamma, kRp, kEstar));
  EXPECT_NEAR(vdw_pw_force(H0, kRp, kA), jkr_w, tol * std::fabs(jkr_w));
  EXPECT_NEAR(dlvo_wall_force(0.0, H0, kRp, kA), jkr_w, tol * std::fabs(jkr_w));
}

TEST(DlvoJoin, DoubleLayerAndAdhesionMoveH0TheExpectedWay) {
  // A repulsive F_el(0) must be beaten by more van der Waals: smaller h0.
  // Stronger adhesion (larger F_C) likewise.
  const double h_psi0 = solve_h0_pair(kRp, kRp, kA, layer(0.0), kGamma, kEstar);
  const double h_psi1 = solve_h0_pair(kRp, kRp, kA, layer(0.05), kGamma, kEstar);
  const double h_psi2 = solve_h0_pair(kRp, kRp, kA, layer(0.1), kGamma, kEstar);
  EXPECT_LT(h_psi1, h_psi0);
  EXPECT_LT(h_psi2, h_psi1);
  EXPECT_GT(h_psi2, 0.0);
  EXPECT_LT(solve_h0_pair(kRp, kRp, kA, layer(0.0), 3 * kGamma, kEstar), h_psi0);
  // gamma = 0 has no h0 (the caller uses h_min); A = 0 has nothing to cap.
  EXPECT_THROW(solve_h0_pair(kRp, kRp, kA, layer(0.0), 0.0, kEstar), std::invalid_argument);
  EXPECT_THROW(solve_h0_wall(kRp, kA, 0.0, kEstar), std::invalid_argument);
  EXPECT_EQ(solve_h0_pair(kRp, kRp, 0.0, layer(0.0), kGamma, kEstar), 0.0);
}

TEST(DlvoJoin, JoinedLawCapsVanDerWaalsOnly) {
  const DoubleLayerParams dl = layer(0.03);
  const double h0 = solve_h0_pair(kRp, kRp, kA, dl, kGamma, kEstar);
  // Inside h0 van der Waals is frozen at h0 while the double layer follows h.
  for (double h : {0.0, 0.3 * h0, 0.9 * h0}) {
    const double expect = vdw_pp_force(h0, kRp, kRp, kA) + edl_force(h, kRp / 2, dl);
    EXPECT_NEAR(dlvo_pair_force(h, h0, kRp, kRp, kA, dl), expect, 1e-12 * std::fabs(expect));
  }
  for (double h : {1.1 * h0, 10 * h0}) {
    const double expect = pair_dlvo(h, kRp, kRp, dl);
    EXPECT_NEAR(dlvo_pair_force(h, h0, kRp, kRp, kA, dl), expect, 1e-12 * std::fabs(expect));
  }
}

TEST(DlvoCutoff, ForceAtCutoffIsThresholdTimesReferenceAndNothingBeyond) {
  const double tol = double_precision() ? 1e-6 : 1e-3;
  const double radii[][2] = {{kRp, kRp}, {kRp, kRbig}};
  for (auto& r : radii) {
    // psi = 40 mV gives a repulsive barrier, so the force changes sign on the way out.
    for (double psi : {0.0, 0.015, 0.04}) {
      const DoubleLayerParams dl = layer(psi);
      const double Ri = r[0], Rj = r[1];
      const double h0 = solve_h0_pair(Ri, Rj, kA, dl, kGamma, kEstar);
      const double T = kThreshold * std::fabs(pair_dlvo(h0, Ri, Rj, dl));
      const double hc = dlvo_cutoff_gap_pair(Ri, Rj, kA, dl, h0, kThreshold);
      EXPECT_GT(hc, h0);
      EXPECT_NEAR(std::fabs(pair_dlvo(hc, Ri, Rj, dl)), T, tol * T) << "psi=" << psi;
      for (double f = 1.001; f < 100; f *= 1.05)
        EXPECT_LT(std::fabs(pair_dlvo(hc * f, Ri, Rj, dl)), T) << "psi=" << psi << " h=" << hc * f;
    }
  }
}

TEST(DlvoCutoff, PaperValuesGiveAboutFourRadii) {
  const double h0 = solve_h0_pair(kRp, kRp, kA, layer(0.0), kGamma, kEstar);
  const double hc = dlvo_cutoff_gap_pair(kRp, kRp, kA, layer(0.0), h0, kThreshold);
  const double u_over_R = (hc + 2 * kRp) / kRp;
  EXPECT_GT(u_over_R, 3.0);
  EXPECT_LT(u_over_R, 5.0);
  // A looser threshold must cut closer in; vdW ~ u^-7 far off, so 1e-4 vs 1e-6
  // changes u by about 100^{1/7} ~ 1.9.
  const double hc_loose = dlvo_cutoff_gap_pair(kRp, kRp, kA, layer(0.0), h0, 1e-4);
  EXPECT_LT(hc_loose, hc);
  EXPECT_NEAR((hc + 2 * kRp) / (hc_loose + 2 * kRp), std::pow(100.0, 1.0 / 7.0), 0.3);
  // The cut-off must cover the JKR break distance deltaC trivially.
  EXPECT_GT(hc, jkr_scales(kGamma, kRp / 2, kEstar).deltaC);
}

TEST(DlvoCutoff, WallCutoff) {
  const double tol = double_precision() ? 1e-6 : 1e-3;
  const double H0 = solve_h0_wall(kRp, kA, kGamma, kEstar);
  const double Hc = dlvo_cutoff_gap_wall(kRp, kA, H0, kThreshold);
  const double T = kThreshold * std::fabs(vdw_pw_force(H0, kRp, kA));
  EXPECT_NEAR(std::fabs(vdw_pw_force(Hc, kRp, kA)), T, tol * T);
  // The sphere-wall force decays as H^-4 (slower than u^-7): it reaches further.
  EXPECT_GT(Hc, dlvo_cutoff_gap_pair(kRp, kRp, kA, layer(0.0), H0, kThreshold));
  // Nothing to cut: zero force.
  EXPECT_EQ(dlvo_cutoff_gap_wall(kRp, 0.0, H0, kThreshold), H0);
}
