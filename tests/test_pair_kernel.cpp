// The particle-particle loop (kernels/pair_forces.hpp) driven kinematically:
// positions and velocities are prescribed, the kernel is called directly,
// and its forces, torques and contact springs are checked against the caps
// and conservation laws of docs/physics.md §6.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <random>
#include <vector>

#include "kernels/contact_seeding.hpp"
#include "kernels/laws/jkr.hpp"
#include "kernels/pair_forces.hpp"
#include "tests/test_support.hpp"

namespace coagflow {
namespace {

using testing::TestSystem;
using testing::upload;
using V = std::vector<double>;

constexpr double kR = 125e-9;

// At rest, without lubrication.
Scene quiet_scene() { return testing::quiet_scene(false); }

// Prescribes the state, rebuilds the neighbour list and evaluates the pair
// loop alone; springs advance by dt_history.
// batch_contacts = false: every contact one at a time (no vector batches).
PairForceStats evaluate(TestSystem& s, const V& x, const V& v, const V& om, double dt_history, bool rebuild = true,
                        bool batch_contacts = true) {
  upload(s.P.x, x);
  upload(s.P.v, v);
  upload(s.P.omega, om);
  if (rebuild) s.stepper->rebuild_neighbors();
  Kokkos::deep_copy(s.P.force, 0.0);
  Kokkos::deep_copy(s.P.torque, 0.0);
  return compute_pair_forces(s.P, s.stepper->neighbors(), s.C, s.ip, dt_history, false, LubricationLinks{},
                             PairResults{}, batch_contacts);
}

struct Vec {
  double x, y, z;
};
Vec at(const V& a, int i) { return {a[3 * i], a[3 * i + 1], a[3 * i + 2]}; }
double dotv(Vec a, Vec b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
double normv(Vec a) { return std::sqrt(dotv(a, a)); }
Vec crossv(Vec a, Vec b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
Vec operator+(Vec a, Vec b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec operator-(Vec a, Vec b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec operator*(double s, Vec a) { return {s * a.x, s * a.y, s * a.z}; }
Vec tangential(Vec a, Vec n) { return a - dotv(a, n) * n; }

// A bonded equal pair along x at the given overlap, centred in the box.
struct BondedPair {
  std::unique_ptr<TestSystem> sys;
  double L = 20 * kR;
  law::JkrScales js{};
  V x0;

  explicit BondedPair(double overlap_over_deltaC, Scene scene = quiet_scene()) {
    sys = testing::make_system(scene, place(0), {}, {}, {}, L);
    js = law::jkr_scales(scene.particles.surface_energy, 0.5 * kR, sys->ip.pair.Estar);
    // Form the contact pressed together, then move to the requested overlap
    // (a JKR contact persists down to -deltaC).
    evaluate(*sys, place(js.deltaC), V(6, 0.0), V(6, 0.0), 0);
    x0 = place(overlap_over_deltaC * js.deltaC);
    evaluate(*sys, x0, V(6, 0.0), V(6, 0.0), 0);
  }
  V place(double overlap) const {
    const double c = 0.5 * L, u = 2 * kR - overlap;
    return {c - 0.5 * u, c, c, c + 0.5 * u, c, c};
  }
  // Elastic normal force (positive = repulsive) and the tangential caps' load |Fne + 2FC|.
  double overlap() const { return 2 * kR - (x0[3] - x0[0]); }
  double load() const { return std::fabs(law::jkr_force(overlap(), js) + 2 * js.FC); }
  double contact_radius() const { return law::jkr_contact_radius(overlap(), js); }
};

// Sliding: particle b dragged tangentially past a bonded a. The tangential
// force never exceeds mu |F_ne + 2 F_C|, reaches it (slips), and resists the motion.
TEST(PairKernel, SlidingForceIsCappedAtCoulombLimit) {
  for (double d : {-0.5, 1.2114, 4.0}) {
    BondedPair bp(d);
    const double mu = bp.sys->scene.particles.friction;
    const double cap = mu * bp.load();
    const V vel = {0, 0, 0, 0, 0, 2e-3};  // b moves along +z
    double largest = 0;
    for (int k = 0; k < 400; ++k) {
      evaluate(*bp.sys, bp.x0, vel, V(6, 0.0), 1e-10, false);
      const V F = bp.sys->force();
      const Vec n{1, 0, 0};
      const Vec Ft = tangential(at(F, 0), n);
      largest = std::max(largest, normv(Ft));
      ASSERT_LE(normv(Ft), cap * (1 + 1e-12)) << "overlap " << d << " deltaC, call " << k;
      ASSERT_GT(Ft.z, 0.0) << "a must be dragged along with b";
      // Newton's third law for the pair.
      ASSERT_NEAR(F[0] + F[3], 0.0, 1e-15 * cap);
      ASSERT_NEAR(F[2] + F[5], 0.0, 1e-15 * cap);
    }
    EXPECT_NEAR(largest, cap, 1e-9 * cap) << "the contact must slip at overlap " << d << " deltaC";
  }
}

// Twisting: a spun about the bond axis. |M| <= (2/3) a mu |F_ne + 2 F_C|,
// reached, and opposing the spin; b feels the opposite moment.
TEST(PairKernel, TwistingMomentIsCapped) {
  for (double d : {-0.5, 1.2114, 4.0}) {
    BondedPair bp(d);
    const double mu = bp.sys->scene.particles.friction;
    const double cap = 2.0 / 3.0 * bp.contact_radius() * mu * bp.load();
    const V om = {1e6, 0, 0, 0, 0, 0};
    double largest = 0;
    for (int k = 0; k < 400; ++k) {
      evaluate(*bp.sys, bp.x0, V(6, 0.0), om, 1e-10, false);
      const V T = bp.sys->torque();
      largest = std::max(largest, std::fabs(T[0]));
      ASSERT_LE(std::fabs(T[0]), cap * (1 + 1e-12)) << "overlap " << d;
      ASSERT_LT(T[0], 0.0) << "the twisting moment resists the spin";
      ASSERT_NEAR(T[0] + T[3], 0.0, 1e-12 * cap);
      ASSERT_NEAR(std::hypot(T[1], T[2]), 0.0, 1e-12 * cap) << "pure twist: no rolling or sliding moment";
    }
    EXPECT_NEAR(largest, cap, 1e-9 * cap);
  }
}

// Rolling: a and b counter-rotating about y (no sliding of the contact point
// for equal spheres). |M_R| <= k_R theta_crit, reached, opposing the motion.
TEST(PairKernel, RollingMomentIsCapped) {
  for (double d : {-0.5, 1.2114, 4.0}) {
    BondedPair bp(d);
    const double x = bp.contact_radius() / bp.js.a0;
    const double k_roll = 4 * bp.js.FC * std::pow(x, 1.5) * (0.5 * kR);
    const double cap = k_roll * bp.sys->scene.particles.rolling_angle;
    const double spin = 1e5;
    const V om = {0, spin, 0, 0, -spin, 0};
    double largest = 0;
    for (int k = 0; k < 200; ++k) {
      // A long history step: the rolling spring needs ~1 rad to reach its cap.
      evaluate(*bp.sys, bp.x0, V(6, 0.0), om, 1e-7, false);
      const V F = bp.sys->force();
      const V T = bp.sys->torque();
      ASSERT_NEAR(std::hypot(F[1], F[2]), 0.0, 1e-12 * bp.js.FC) << "rolling must not slide";
      largest = std::max(largest, std::fabs(T[1]));
      ASSERT_LE(std::fabs(T[1]), cap * (1 + 1e-12)) << "overlap " << d;
      ASSERT_LT(T[1], 0.0) << "the rolling moment resists the relative rotation";
      ASSERT_NEAR(T[1] + T[4], 0.0, 1e-12 * cap);
    }
    EXPECT_NEAR(largest, cap, 1e-9 * cap);
  }
}

// Rigid rotation of a bonded pair about the vorticity axis (positions,
// velocities and spins of one rigid body) through a quarter turn.
struct RigidRotation {
  double Omega, dt;
  V x_at(const BondedPair& bp, double phi) const {
    const double c = 0.5 * bp.L, hu = 0.5 * (bp.x0[3] - bp.x0[0]);
    return {c - hu * std::cos(phi), c - hu * std::sin(phi), c, c + hu * std::cos(phi), c + hu * std::sin(phi), c};
  }
  V v_at(const V& x, double c) const {  // v = Omega z x (x - c)
    return {-Omega * (x[1] - c), Omega * (x[0] - c), 0, -Omega * (x[4] - c), Omega * (x[3] - c), 0};
  }
  // Turns the pair a quarter turn about z, one evaluation a step; returns the steps.
  int quarter_turn(BondedPair& bp) const {
    const int steps = static_cast<int>(0.5 * kPi / (Omega * dt));
    const double c = 0.5 * bp.L;
    for (int k = 0; k <= steps; ++k) {
      const V x = x_at(bp, Omega * dt * k);
      evaluate(*bp.sys, x, v_at(x, c), {0, 0, Omega, 0, 0, Omega}, dt, false);
    }
    return steps;
  }
};

// A rigidly rotating pair has no relative motion at the contact: its springs
// stay relaxed (zero tangential force, no rolling or twisting moment).
TEST(PairKernel, RigidlyRotatingPairKeepsSpringsRelaxed) {
  for (double d : {1.2114, 4.0}) {
    BondedPair bp(d);
    const RigidRotation rot{1e7, 1e-10};  // 1e-3 rad a step; the pair keeps its neighbour row
    const double cap = bp.sys->scene.particles.friction * bp.load();
    rot.quarter_turn(bp);
    const V x = bp.sys->x();
    const Vec n = (1.0 / normv(at(x, 1) - at(x, 0))) * (at(x, 1) - at(x, 0));
    ASSERT_GT(n.y, 0.999) << "the pair turned by a quarter";
    const V F = bp.sys->force();
    const V T = bp.sys->torque();
    EXPECT_LT(normv(tangential(at(F, 0), n)), 1e-9 * cap) << "overlap " << d;
    EXPECT_LT(normv(at(T, 0) - at(T, 1)), 1e-9 * cap * kR) << "no rolling or twisting moment";
    EXPECT_EQ(bp.sys->contacts_of(0), 1);
  }
}

// A loaded spring turns with a rigidly rotating pair: in the co-rotating
// frame the tangential force keeps its components (docs/physics.md: "rotate it
// into the new tangent plane keeping its length").
TEST(PairKernel, LoadedSpringRotatesWithThePair) {
  BondedPair bp(1.2114);
  const double cap = bp.sys->scene.particles.friction * bp.load();
  // Load the spring below the cap with a tangential shift in y and z.
  for (int k = 0; k < 40; ++k) evaluate(*bp.sys, bp.x0, {0, 0, 0, 0, 1e-3, 0.5e-3}, V(6, 0.0), 1e-10);
  evaluate(*bp.sys, bp.x0, V(6, 0.0), V(6, 0.0), 0);
  const V F0 = bp.sys->force();
  const double ft_y = F0[1], ft_z = F0[2];  // along t = z x n = y and along z
  ASSERT_GT(std::hypot(ft_y, ft_z), 0.05 * cap);
  ASSERT_LT(std::hypot(ft_y, ft_z), 0.9 * cap) << "must stay below the cap (no slip)";

  const RigidRotation rot{1e7, 1e-10};  // 1e-3 rad a step; the pair keeps its neighbour row
  const int steps = rot.quarter_turn(bp);
  const V x = bp.sys->x();
  const Vec n = (1.0 / normv(at(x, 1) - at(x, 0))) * (at(x, 1) - at(x, 0));
  const Vec t = crossv({0, 0, 1}, n);
  const V F = bp.sys->force();  // w = 0 in a rigid rotation: no damping force, only the spring
  const double f0 = std::hypot(ft_y, ft_z);
  EXPECT_NEAR(std::hypot(dotv(at(F, 0), t), F[2]), f0, 1e-12 * f0) << "the spring keeps its length";
  // Projecting onto the new tangent plane and restoring the length is a
  // rotation up to O(dphi^2) a step: over the angle phi the direction errs by
  // at most ~phi dphi (tangential.hpp; it vanishes linearly with the step).
  const double phi = rot.Omega * rot.dt * steps, dphi = rot.Omega * rot.dt;
  EXPECT_NEAR(dotv(at(F, 0), t), ft_y, phi * dphi * f0);
  EXPECT_NEAR(F[2], ft_z, phi * dphi * f0);
}

// A random dense cluster: polydisperse, straddling the periodic boundary,
// random velocities and spins, lubrication on.
struct RandomCluster {
  Scene scene = quiet_scene();
  int n = 40;
  double L = 24 * kR;
  V xu, x, v, om;  // unwrapped and wrapped positions, velocities, spins
  std::unique_ptr<TestSystem> sys;
};
RandomCluster random_cluster() {
  RandomCluster c;
  c.scene.lubrication.enabled = true;
  const int n = c.n;
  const double L = c.L;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uni(0, 1);
  std::normal_distribution<double> gauss(0, 1);
  V radius(n);
  V& xu = c.xu;
  const double deltaC = law::jkr_scales(c.scene.particles.surface_energy, 0.5 * kR,
                                        law::effective_young(1.6e9, 0.2, 1.6e9, 0.2)).deltaC;
  for (int i = 0; i < n; ++i) radius[i] = kR * (0.85 + 0.3 * uni(rng));
  xu = {0.01 * kR, 0.5 * L, 0.5 * L};  // the seed sits on the periodic boundary x = 0
  for (int i = 1; i < n; ++i) {
    for (int attempt = 0;; ++attempt) {
      if (attempt >= 100000) throw std::runtime_error("random_cluster: no room for a particle");
      const int j = static_cast<int>(uni(rng) * i);
      Vec dir{gauss(rng), gauss(rng), gauss(rng)};
      dir = (1.0 / normv(dir)) * dir;
      const double gap = -deltaC * (0.01 + 3.0 * uni(rng));
      const Vec p = at(xu, j) + (radius[i] + radius[j] + gap) * dir;
      bool ok = true;
      for (int k = 0; k < i && ok; ++k)
        ok = normv(p - at(xu, k)) - radius[i] - radius[k] > -4 * deltaC;
      if (!ok) continue;
      xu.insert(xu.end(), {p.x, p.y, p.z});
      break;
    }
  }
  c.x = xu;
  for (int i = 0; i < n; ++i)
    for (int d : {0, 2}) c.x[3 * i + d] = c.x[3 * i + d] - L * std::floor(c.x[3 * i + d] / L);
  c.sys = testing::make_system(c.scene, c.x, {}, {}, radius, L);
  c.v.resize(3 * n);
  c.om.resize(3 * n);
  for (auto& e : c.v) e = 0.05 * gauss(rng);
  for (auto& e : c.om) e = 1e6 * gauss(rng);
  return c;
}

// The random cluster, springs loaded over several calls, some at their
// caps: the pair forces sum to zero and the pair torques conserve angular
// momentum, sum_i (T_i + r_i x F_i) = 0, to round-off.
TEST(PairKernel, ClusterConservesMomentumAndAngularMomentum) {
  RandomCluster c = random_cluster();
  const int n = c.n;
  const auto& sys = c.sys;
  const V& xu = c.xu;
  for (int call = 0; call < 6; ++call) evaluate(*sys, c.x, c.v, c.om, 2e-10);

  int bonds = 0;
  for (int i = 0; i < n; ++i) bonds += sys->contacts_of(i);
  ASSERT_GE(bonds / 2, n - 1) << "the cluster must be bonded";

  const V F = sys->force(), T = sys->torque();
  Vec centre{0, 0, 0};
  for (int i = 0; i < n; ++i) centre = centre + (1.0 / n) * at(xu, i);
  Vec sumF{0, 0, 0}, sumL{0, 0, 0};
  double scaleF = 0, scaleL = 0;
  for (int i = 0; i < n; ++i) {
    const Vec r = at(xu, i) - centre;
    sumF = sumF + at(F, i);
    sumL = sumL + at(T, i) + crossv(r, at(F, i));
    scaleF += normv(at(F, i));
    scaleL += normv(at(T, i)) + normv(r) * normv(at(F, i));
  }
  ASSERT_GT(scaleF, 0.0);
  EXPECT_LT(normv(sumF), 1e-14 * scaleF);
  EXPECT_LT(normv(sumL), 1e-13 * scaleL);
}

// The vector batches of contacts (kernels/host/contact_batch.hpp) compute what
// the one-at-a-time path computes, to the bit: forces, torques and springs
// of the random cluster (polydisperse, lubrication on) over several calls.
TEST(PairKernel, ContactBatchesMatchOneContactAtATimeToTheBit) {
  RandomCluster batched = random_cluster(), single = random_cluster();
  for (int call = 0; call < 6; ++call) {
    evaluate(*batched.sys, batched.x, batched.v, batched.om, 2e-10, true, true);
    evaluate(*single.sys, single.x, single.v, single.om, 2e-10, true, false);
  }
  int bonds = 0;
  for (int i = 0; i < batched.n; ++i) bonds += batched.sys->contacts_of(i);
  ASSERT_GE(bonds / 2, batched.n - 1) << "the cluster must be bonded";
  auto bits = [](const V& a, const V& b) { return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0; };
  EXPECT_TRUE(bits(batched.sys->force(), single.sys->force()));
  EXPECT_TRUE(bits(batched.sys->torque(), single.sys->torque()));
  for (const auto& springs : {&ContactStore::slide, &ContactStore::roll})
    EXPECT_TRUE(bits(TestSystem::copy(batched.sys->C.*springs), TestSystem::copy(single.sys->C.*springs)));
  EXPECT_TRUE(bits(TestSystem::copy(batched.sys->C.twist), TestSystem::copy(single.sys->C.twist)));
}

// Seeded bonds of a prepared aggregate start relaxed and are the same pairs
// the kernel keeps: every touching pair is bonded, symmetrically.
TEST(PairKernel, SeededContactsAreSymmetricAndKept) {
  Scene scene = quiet_scene();
  const double L = 20 * kR, c = 0.5 * L;
  const double dC = law::jkr_scales(scene.particles.surface_energy, 0.5 * kR,
                                    law::effective_young(1.6e9, 0.2, 1.6e9, 0.2)).deltaC;
  // A chain of 4: gaps 0.5 deltaC (touching, within the break distance), -1 deltaC (overlap), 3 deltaC (apart).
  const V x = {c, c, c, c + 2 * kR + 0.5 * dC, c, c, c + 4 * kR - 0.5 * dC, c, c, c + 6 * kR + 2.5 * dC, c, c};
  auto sys = testing::make_system(scene, x, {}, {}, {}, L);
  const int bonds = seed_contacts(sys->P, sys->stepper->neighbors(), sys->C, sys->ip);
  EXPECT_EQ(bonds, 2);
  EXPECT_EQ(sys->contacts_of(0), 1);
  EXPECT_EQ(sys->contacts_of(1), 2);
  EXPECT_EQ(sys->contacts_of(2), 1);
  EXPECT_EQ(sys->contacts_of(3), 0);
  evaluate(*sys, x, V(12, 0.0), V(12, 0.0), 1e-10);
  EXPECT_EQ(sys->contacts_of(0), 1) << "the kernel keeps a seeded bond with a positive gap below deltaC";
  EXPECT_EQ(sys->contacts_of(1), 2);
  EXPECT_EQ(sys->contacts_of(3), 0);
}

}  // namespace
}  // namespace coagflow
