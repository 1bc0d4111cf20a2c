// Colloidal interactions through the real time stepper (docs/physics.md §6):
// snap-in and pull-off of a JKR pair, Hertz collisions (energy, restitution),
// the DLVO barrier, and the independence of trajectories from the
// neighbour-list rebuild schedule.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "kernels/laws/jkr.hpp"
#include "kernels/pair_forces.hpp"
#include "tests/test_support.hpp"

namespace coagflow {
namespace {

using testing::TestSystem;
using testing::upload;
using V = std::vector<double>;

constexpr double kR = 125e-9;
constexpr double kL = 20 * kR;

using testing::quiet_scene;

// Two equal spheres on the x axis, centred in the box, at surface gap h,
// approaching each other with relative speed `approach`.
V pair_at_gap(double h) {
  const double c = 0.5 * kL, u = 2 * kR + h;
  return {c - 0.5 * u, c, c, c + 0.5 * u, c, c};
}
V approaching(double approach) { return {0.5 * approach, 0, 0, -0.5 * approach, 0, 0}; }

double gap_of(const TestSystem& s) {
  const V x = s.x();
  return std::sqrt((x[3] - x[0]) * (x[3] - x[0]) + (x[4] - x[1]) * (x[4] - x[1]) + (x[5] - x[2]) * (x[5] - x[2])) -
         2 * kR;
}

double relative_speed_along_x(const TestSystem& s) {
  const V v = s.v();
  return v[3] - v[0];
}

law::JkrScales pair_scales(const TestSystem& s) {
  return law::jkr_scales(s.scene.particles.surface_energy, 0.5 * kR, s.ip.pair.Estar);
}

// Released at rest 1 nm apart, a JKR pair snaps into contact and settles at
// the zero-load overlap (2/3) 6^(1/3) deltaC. Pulled apart quasi-statically
// (prescribed positions, zero velocities, pair loop evaluated directly), the
// largest tensile force it sustains is F_C; it breaks at -deltaC, where the
// force is -(5/9) F_C, and then feels the capped van der Waals force
// -(8/9) F_C (the documented step at breaking, docs/physics.md §6).
// Drag (implicit) and the contact damping bring the pair to rest; the static
// state depends on neither. Lubrication is off: it only slows the approach
// (~10x at the 1 nm start, where its clamp at eps_in R acts) and the
// settling, and it is tested with the implicit solver elsewhere.
TEST(ContactDynamics, SnapInSettlesAtZeroLoadOverlapAndPullsOffAtFC) {
  Scene scene = quiet_scene();
  scene.lubrication.enabled = false;
  auto sys = testing::make_system(scene, pair_at_gap(1e-9), {}, {}, {}, kL);
  const law::JkrScales js = pair_scales(*sys);
  const double delta_eq = 2.0 / 3.0 * law::kCbrt6 * js.deltaC;

  for (int k = 0; k < 3000; ++k) sys->step();
  ASSERT_EQ(sys->contacts_of(0), 1) << "the pair must have snapped into contact";
  ASSERT_EQ(sys->contacts_of(1), 1);
  EXPECT_NEAR(-gap_of(*sys), delta_eq, 0.005 * delta_eq);
  EXPECT_LT(std::fabs(relative_speed_along_x(*sys)), 1e-6) << "at rest";

  // Quasi-static pull-off along the bond.
  V x = sys->x();
  const double c = 0.5 * (x[0] + x[3]);
  const V rest(6, 0.0);
  upload(sys->P.v, rest);
  upload(sys->P.omega, rest);
  // Normal force on a (positive = repulsive) at the given overlap, and whether still bonded.
  auto pull_to = [&](double overlap) {
    const double u = 2 * kR - overlap;
    x[0] = c - 0.5 * u;
    x[3] = c + 0.5 * u;
    upload(sys->P.x, x);
    Kokkos::deep_copy(sys->P.force, 0.0);
    Kokkos::deep_copy(sys->P.torque, 0.0);
    compute_pair_forces(sys->P, sys->stepper->neighbors(), sys->C, sys->ip, 0, false, LubricationLinks{});
    return std::make_pair(-sys->force()[0], sys->contacts_of(0) == 1);
  };
  double max_tension = 0;
  for (double overlap = delta_eq; overlap > -js.deltaC; overlap -= 0.002 * js.deltaC) {
    const auto [F, bonded] = pull_to(overlap);
    ASSERT_TRUE(bonded) << "broke early, at overlap " << overlap / js.deltaC << " deltaC";
    max_tension = std::max(max_tension, -F);
  }
  EXPECT_NEAR(max_tension, js.FC, 0.01 * js.FC);
  // Just inside the break distance the force is -(5/9) F_C (F approaches it
  // as sqrt(delta + deltaC): the pull-off point is a turning point of JKR).
  const auto [F_last, bonded_last] = pull_to(-js.deltaC * (1 - 1e-8));
  EXPECT_TRUE(bonded_last);
  EXPECT_NEAR(F_last, -5.0 / 9.0 * js.FC, 0.01 * js.FC);
  // Beyond it the bond is gone and the capped van der Waals force acts.
  const auto [F_after, bonded_after] = pull_to(-js.deltaC * (1 + 1e-3));
  EXPECT_FALSE(bonded_after);
  EXPECT_EQ(sys->contacts_of(1), 0);
  EXPECT_NEAR(F_after, -8.0 / 9.0 * js.FC, 0.01 * js.FC);
}

// Hertz (gamma = 0, A_H = 0), no damping, drag or lubrication: a head-on
// collision with velocity Verlet gives back the kinetic energy.
struct Collision {
  double e_in, e_out, v_in, v_out;
  double max_overlap;
  bool separated;
};

Collision head_on(bool damping, Integrator integrator, double dt) {
  Scene scene = quiet_scene();
  scene.particles.surface_energy = 0;
  scene.particles.hamaker = 0;
  scene.particles.damping = damping;
  scene.lubrication.enabled = false;
  StepperOptions opt;
  opt.integrator = integrator;
  opt.dt = dt;
  StepperSeams no_drag;
  no_drag.drag = false;
  const double v0 = 0.1;
  auto sys = testing::make_system(scene, pair_at_gap(0.05e-9), approaching(v0), {}, {}, kL, {opt, no_drag});
  const double m = (4.0 / 3.0) * kPi * kR * kR * kR * scene.particles.density;
  auto kinetic = [&](const TestSystem& s) {
    double e = 0;
    for (double vi : s.v()) e += 0.5 * m * vi * vi;
    return e;
  };
  Collision c{kinetic(*sys), 0, v0, 0, 0, false};
  bool touched = false;
  for (long long k = 0; k < 200000; ++k) {
    sys->step();
    const double h = gap_of(*sys);
    c.max_overlap = std::max(c.max_overlap, -h);
    touched = touched || h < 0;
    if (touched && h > 0.05e-9) {
      c.separated = true;
      break;
    }
  }
  c.e_out = kinetic(*sys);
  c.v_out = relative_speed_along_x(*sys);
  return c;
}

TEST(ContactDynamics, UndampedHertzCollisionConservesEnergy) {
  const Collision c = head_on(false, Integrator::Explicit, 1e-12);
  ASSERT_TRUE(c.separated);
  // The overlap of Hertz theory, delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5).
  const double m = (4.0 / 3.0) * kPi * kR * kR * kR * 1000.0, mstar = 0.5 * m;
  const double Estar = law::effective_young(1.6e9, 0.2, 1.6e9, 0.2);
  const double dmax = std::pow(15 * mstar * c.v_in * c.v_in / (16 * Estar * std::sqrt(0.5 * kR)), 0.4);
  EXPECT_NEAR(c.max_overlap, dmax, 0.01 * dmax);
  EXPECT_NEAR(c.e_out, c.e_in, 1e-4 * c.e_in);
  EXPECT_NEAR(c.v_out, c.v_in, 1e-4 * c.v_in) << "rebounds with the speed it came in with";
}

// With the normal damping on, the restitution coefficient is the requested
// e = 0.5 (Tsuji's alpha(e) with the sqrt(2) convention), for both integrators.
TEST(ContactDynamics, DampedHertzCollisionHasRequestedRestitution) {
  const double e = Scene{}.particles.restitution;
  for (Integrator integ : {Integrator::Explicit, Integrator::Implicit}) {
    const Collision c = head_on(true, integ, 2e-12);
    ASSERT_TRUE(c.separated);
    EXPECT_NEAR(c.v_out / c.v_in, e, 0.02 * e) << (integ == Integrator::Explicit ? "explicit" : "implicit");
  }
}

// DLVO: a pair 30 nm apart in a quiescent fluid is pushed together slowly
// by a constant external force F (drag on, so it approaches at ~F/(3 pi eta R);
// lubrication off so that only the double layer can hold it apart). With
// psi = 100 mV the double layer stops it at the gap where the DLVO force
// balances F; with psi = 0 it coagulates.
constexpr double kPush = 1e-10;  // N, about half the largest net repulsion at 100 mV

struct Approach {
  double min_gap, final_gap, final_speed;
  int contacts;
};

Approach dlvo_approach(double psi, double dt, int steps) {
  Scene scene = quiet_scene();
  scene.particles.surface_potential = psi;
  scene.lubrication.enabled = false;
  StepperOptions opt;
  opt.dt = dt;
  auto sys = testing::make_system(scene, pair_at_gap(30e-9), {}, {}, {}, kL, opt);
  VecView push("push", 2);
  upload(push, {kPush, 0, 0, -kPush, 0, 0});
  sys->stepper->set_external_force(push);
  Approach a{1, 0, 0, 0};
  for (int k = 0; k < steps; ++k) {
    sys->step();
    a.min_gap = std::min(a.min_gap, gap_of(*sys));
  }
  a.contacts = sys->contacts_of(0);
  a.final_gap = gap_of(*sys);
  a.final_speed = relative_speed_along_x(*sys);
  return a;
}

TEST(ContactDynamics, DoubleLayerBarrierPreventsCoagulation) {
  const Approach neutral = dlvo_approach(0.0, 1e-10, 4500);  // contact needs the small step
  EXPECT_EQ(neutral.contacts, 1) << "psi = 0 coagulates";
  EXPECT_LT(neutral.min_gap, 0.0);

  const Approach charged = dlvo_approach(0.1, 4e-10, 3000);  // rests ~15 nm apart: a long step is fine
  EXPECT_EQ(charged.contacts, 0) << "psi = 100 mV is held apart";
  EXPECT_GT(charged.min_gap, 5e-9);
  EXPECT_LT(std::fabs(charged.final_speed), 1e-4) << "at rest";
  // The rest gap is where F_el + F_vdW = F (DLVO laws, bisection on the gap).
  Scene scene = quiet_scene();
  scene.particles.surface_potential = 0.1;
  const law::DoubleLayerParams dl = law::make_double_layer(80.1, 0.1, scene.particles.debye_length);
  auto net = [&](double h) {
    return law::edl_force(h, 0.5 * kR, dl) + law::vdw_pp_force(h, kR, kR, scene.particles.hamaker) - kPush;
  };
  double lo = 2e-9, hi = 100e-9;  // net > 0 at lo, < 0 at hi
  ASSERT_GT(net(lo), 0.0);
  ASSERT_LT(net(hi), 0.0);
  for (int k = 0; k < 100; ++k) (net(0.5 * (lo + hi)) > 0 ? lo : hi) = 0.5 * (lo + hi);
  EXPECT_NEAR(charged.final_gap, lo, 0.01 * lo);
}

// Host copy of the contact tables: partners and springs.
struct ContactTables {
  std::vector<int> partner;
  std::vector<double> slide, roll, twist;
};
ContactTables tables(const TestSystem& s) {
  mirror_contact_histories(s.C);  // the higher index's slots take their copy
  auto p = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.C.partner);
  auto sl = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.C.slide);
  auto ro = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.C.roll);
  auto tw = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.C.twist);
  ContactTables t;
  t.partner.assign(p.data(), p.data() + p.size());
  t.slide.assign(sl.data(), sl.data() + sl.size());
  t.roll.assign(ro.data(), ro.data() + ro.size());
  t.twist.assign(tw.data(), tw.data() + tw.size());
  return t;
}

// A small coagulating suspension in strong shear: doublets (some just
// bonded, some a few nm apart) collide, bond, break (the shear force
// 6 pi eta G R^2 is ~20 F_C at G = 4e6 s^-1) and rotate. The trajectory and
// the contact tables are the same to round-off whether the neighbour list is
// rebuilt every step or every 50 steps: no contact state is lost or
// duplicated at rebuilds.
TEST(ContactDynamics, TrajectoryIndependentOfRebuildSchedule) {
  Scene scene;
  scene.flow.shear_rate = 4e6;
  const int n = 24;
  const double L = 10 * kR;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uni(0, 1);
  V x;
  auto free_at = [&](double px, double py, double pz, double min_gap) {
    if (py < 1.1 * kR || py > L - 1.1 * kR) return false;
    for (size_t k = 0; k < x.size() / 3; ++k) {
      double dx = px - x[3 * k], dz = pz - x[3 * k + 2];
      dx -= L * std::round(dx / L);
      dz -= L * std::round(dz / L);
      const double dy = py - x[3 * k + 1];
      if (std::sqrt(dx * dx + dy * dy + dz * dz) - 2 * kR < min_gap) return false;
    }
    return true;
  };
  const double deltaC = law::jkr_scales(scene.particles.surface_energy, 0.5 * kR,
                                        law::effective_young(1.6e9, 0.2, 1.6e9, 0.2)).deltaC;
  while (static_cast<int>(x.size() / 3) < n) {
    const double px = L * uni(rng), py = L * uni(rng), pz = L * uni(rng);
    if (!free_at(px, py, pz, 5e-9)) continue;
    x.insert(x.end(), {px, py, pz});
    // A partner in a random direction: bonded (overlap up to deltaC) or 0.5-2 nm off.
    const double th = std::acos(2 * uni(rng) - 1), ph = 2 * kPi * uni(rng);
    const double gap = uni(rng) < 0.5 ? -deltaC * uni(rng) : 0.5e-9 + 1.5e-9 * uni(rng);
    const double u = 2 * kR + gap;
    double qx = px + u * std::sin(th) * std::cos(ph), qy = py + u * std::sin(th) * std::sin(ph),
           qz = pz + u * std::cos(th);
    qx -= L * std::floor(qx / L);
    qz -= L * std::floor(qz / L);
    x.resize(x.size() - 3);  // test the partner against the others only
    const bool ok = static_cast<int>(x.size() / 3) + 2 <= n && free_at(qx, qy, qz, 5e-9);
    x.insert(x.end(), {px, py, pz});
    if (ok) x.insert(x.end(), {qx, qy, qz});
  }
  V v(3 * n, 0.0), om(3 * n, 0.0);
  for (int i = 0; i < n; ++i) {
    v[3 * i] = scene.flow.shear_rate * x[3 * i + 1];
    om[3 * i + 2] = -0.5 * scene.flow.shear_rate;
  }

  const int steps = 3000;
  auto run = [&](int rebuild_every) {
    StepperOptions opt;
    opt.rebuild_every = rebuild_every;
    auto sys = testing::make_system(scene, x, v, om, {}, L, opt);
    std::vector<int> bonds;  // bond count every 10 steps
    for (int k = 0; k < steps; ++k) {
      sys->step();
      if (k % 10 == 9) {
        int c = 0;
        for (int i = 0; i < n; ++i) c += sys->contacts_of(i);
        bonds.push_back(c / 2);
      }
    }
    return std::make_pair(std::move(sys), bonds);
  };
  auto [every, bonds_every] = run(1);
  auto [sparse, bonds_sparse] = run(50);
  EXPECT_EQ(every->stepper->neighbors().builds, steps);
  EXPECT_LE(sparse->stepper->neighbors().builds, steps / 50 + 1);
  // For the comparison to mean anything, bonds must both break and form.
  int breaks = 0, forms = 0;
  for (size_t k = 1; k < bonds_every.size(); ++k) {
    breaks += bonds_every[k] < bonds_every[k - 1];
    forms += bonds_every[k] > bonds_every[k - 1];
  }
  ASSERT_GE(breaks, 1);
  ASSERT_GE(forms, 1);
  EXPECT_EQ(bonds_every, bonds_sparse);

  const V xa = every->x(), xb = sparse->x();
  double worst = 0;
  for (size_t k = 0; k < xa.size(); ++k) worst = std::max(worst, std::fabs(xa[k] - xb[k]));
  EXPECT_LE(worst, 1e-12 * kR) << "positions differ";

  const ContactTables ta = tables(*every), tb = tables(*sparse);
  EXPECT_EQ(ta.partner, tb.partner);
  for (size_t k = 0; k < ta.slide.size(); ++k) ASSERT_NEAR(ta.slide[k], tb.slide[k], 1e-12 * deltaC) << k;
  for (size_t k = 0; k < ta.roll.size(); ++k) ASSERT_NEAR(ta.roll[k], tb.roll[k], 1e-12) << k;
  for (size_t k = 0; k < ta.twist.size(); ++k) ASSERT_NEAR(ta.twist[k], tb.twist[k], 1e-12) << k;
  // Each bond appears once in each partner's table, and both copies agree.
  for (int i = 0; i < n; ++i)
    for (int s = 0; s < kMaxContacts; ++s) {
      const int j = tb.partner[i * kMaxContacts + s];
      if (j < 0) continue;
      int copies = 0, back = -1;
      for (int s2 = 0; s2 < kMaxContacts; ++s2) {
        copies += tb.partner[i * kMaxContacts + s2] == j;
        if (tb.partner[j * kMaxContacts + s2] == i) back = s2;
      }
      EXPECT_EQ(copies, 1) << "duplicate bond " << i << "-" << j;
      ASSERT_GE(back, 0) << "bond " << i << "-" << j << " missing in " << j << "'s table";
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(tb.slide[(i * kMaxContacts + s) * 3 + c], tb.slide[(j * kMaxContacts + back) * 3 + c]);
    }
}

}  // namespace
}  // namespace coagflow
