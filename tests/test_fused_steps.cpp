// TimeStepper::advance: a run of explicit steps whose closing kick and the
// next step's opening kick and drift share one kernel. It must give the
// trajectory of the same number of single steps to the bit (same positions,
// velocities, forces, contact histories and neighbour builds), whatever the
// batch lengths, with contacts forming and breaking and the list rebuilt.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "core/layout.hpp"
#include "core/placement.hpp"
#include "tests/test_support.hpp"

using namespace coagflow;
using coagflow::testing::make_system;
using coagflow::testing::TestSystem;
using coagflow::testing::sheared_adhesive_suspension;

namespace {

using coagflow::testing::contact_springs;
using coagflow::testing::same_bits;

}  // namespace

TEST(FusedSteps, AdvanceMatchesSingleStepsToTheBit) {
  auto single = sheared_adhesive_suspension(Integrator::Explicit);
  auto fused = sheared_adhesive_suspension(Integrator::Explicit);
  std::vector<double> upper_single, upper_fused;
  const int total = 3000;
  int contacts = 0;  // the most seen at once
  for (int k = 0; k < total; ++k) {
    upper_single.push_back(single->step().upper_wall_force_x);
    if (k % 50 == 0) {
      int now = 0;
      for (int i = 0; i < single->P.n; ++i) now += single->contacts_of(i);
      contacts = std::max(contacts, now);
    }
  }
  // Batches of assorted lengths, including 1 (the unfused step).
  const int batches[] = {1, 7, 250, 3, 1, 600, 2, 2136};
  int done = 0;
  for (int b : batches) {
    fused->stepper->advance(b, fused->flow, [&](const StepStats& st) { upper_fused.push_back(st.upper_wall_force_x); });
    done += b;
  }
  ASSERT_EQ(done, total);
  ASSERT_EQ(fused->stepper->steps(), single->stepper->steps());

  EXPECT_GT(contacts, 0) << "the run must exercise contacts";
  EXPECT_GT(single->stepper->neighbors().builds, 2) << "and neighbour rebuilds";

  EXPECT_EQ(fused->stepper->neighbors().builds, single->stepper->neighbors().builds);
  EXPECT_TRUE(same_bits(fused->x(), single->x()));
  EXPECT_TRUE(same_bits(fused->v(), single->v()));
  EXPECT_TRUE(same_bits(fused->omega(), single->omega()));
  EXPECT_TRUE(same_bits(fused->force(), single->force()));
  EXPECT_TRUE(same_bits(fused->torque(), single->torque()));
  EXPECT_TRUE(same_bits(contact_springs(*fused), contact_springs(*single)));
  EXPECT_TRUE(same_bits(upper_fused, upper_single)) << "the per-step statistics arrive in order";
}

// A dilute suspension without DLVO forces (only contacts act between
// spheres): sites 3.2 R apart, every sixteenth sphere moved into contact with
// the next (adhesive dimers, which may break), random velocities of ~5 m/s
// and an adhesive lower wall. Most blocks of eight spheres carry no pair or
// wall load and take the vector lanes; those with a dimer or near the wall
// take the one-at-a-time path. 8 * 12 + 5 spheres: the last block is partial.
std::unique_ptr<TestSystem> dilute_dimers(bool vector_lanes, bool lubrication, Integrator integrator) {
  Scene sc;
  sc.particles.radius = 50e-9;
  sc.particles.surface_energy = 1e-3;
  sc.particles.hamaker = 0;
  sc.particles.surface_potential = 0;
  sc.flow.shear_rate = 2e6;
  sc.walls.lower = "adhesive";
  sc.walls.surface_energy = 1e-3;
  sc.lubrication.enabled = lubrication;
  const int n = 8 * 12 + 5;
  const double R = sc.particles.radius, a = 3.2 * R, L = 7 * a;
  std::vector<double> x;
  for (int i = 0; i < n; ++i) {  // layers of 7 x 7 sites, two walls' reach apart from the walls
    const double site[3] = {(0.5 + i % 7) * a, (1.5 + i / 49) * a, (0.5 + (i / 7) % 7) * a};
    for (double c : site) x.push_back(c);
  }
  for (int i = 0; i + 1 < n; i += 16)
    if ((i + 1) % 7 != 0) x[3 * i] = x[3 * (i + 1)] - (2 - 1e-3) * R;  // touching its neighbour along x
  std::mt19937 rng(9);
  std::normal_distribution<double> jiggle(0.0, 5.0);
  std::vector<double> v(x.size(), 0.0);
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) v[3 * i + d] = jiggle(rng) + (d == 0 ? sc.flow.shear_rate * x[3 * i + 1] : 0.0);
  StepperOptions o;
  o.integrator = integrator;
  o.dt = 1e-11;
  o.speed_limit = 100 * sc.flow.shear_rate * L;
  StepperSeams seams;
  seams.vector_lanes = vector_lanes;
  return make_system(sc, x, v, {}, {}, L, {o, seams});
}

TEST(FusedSteps, VectorLanesMatchOneParticleAtATime) {
  // Explicit: the fused steps' quiet blocks (with lubrication on, the lanes
  // also bound the damping rate). Implicit: the unloaded blocks of the force
  // pass, every whole block of the drift and the unlinked blocks of the
  // solve's setup.
  struct Case {
    Integrator integrator;
    bool lubrication;
  };
  for (const Case cs : {Case{Integrator::Explicit, false}, Case{Integrator::Explicit, true},
                        Case{Integrator::Implicit, true}}) {
    const bool implicit = cs.integrator == Integrator::Implicit;
    SCOPED_TRACE(std::string(implicit ? "implicit" : "explicit") + (cs.lubrication ? ", lubrication" : ""));
    auto lanes = dilute_dimers(true, cs.lubrication, cs.integrator);
    auto one_by_one = dilute_dimers(false, cs.lubrication, cs.integrator);
    long long vector_blocks = 0, without = 0;
    int contacts = 0;  // the most seen at once
    for (int batch = 0; batch < 20; ++batch) {
      lanes->stepper->advance(150, lanes->flow, [&](const StepStats& st) { vector_blocks += st.vector_blocks; });
      one_by_one->stepper->advance(150, one_by_one->flow, [&](const StepStats& st) { without += st.vector_blocks; });
      int now = 0;
      for (int i = 0; i < lanes->P.n; ++i) now += lanes->contacts_of(i);
      contacts = std::max(contacts, now);
    }
    // Whole blocks of the force passes that may take the lanes (the fused
    // steps, or every implicit step), and of the implicit drifts.
    // The device layout (core/layout.hpp) has no lanes: one particle a thread.
    if (kHostLayout) {
      const long long blocks = 20 * (implicit ? 150 : 149) * (lanes->P.n / kParticleBlock);
      const long long drift_blocks = implicit ? 20 * 150 * (lanes->P.n / kParticleBlock) : 0;
      EXPECT_GT(vector_blocks - drift_blocks, blocks / 4) << "most blocks must take the vector lanes";
      EXPECT_LT(vector_blocks - drift_blocks, blocks) << "and some the one-at-a-time path";
    } else {
      EXPECT_EQ(vector_blocks, 0);
    }
    EXPECT_EQ(without, 0);
    EXPECT_GT(contacts, 0) << "the run must exercise contacts";

    EXPECT_EQ(lanes->stepper->neighbors().builds, one_by_one->stepper->neighbors().builds);
    EXPECT_TRUE(same_bits(lanes->x(), one_by_one->x()));
    EXPECT_TRUE(same_bits(lanes->v(), one_by_one->v()));
    EXPECT_TRUE(same_bits(lanes->omega(), one_by_one->omega()));
    EXPECT_TRUE(same_bits(lanes->force(), one_by_one->force()));
    EXPECT_TRUE(same_bits(lanes->torque(), one_by_one->torque()));
    EXPECT_TRUE(same_bits(contact_springs(*lanes), contact_springs(*one_by_one)));
  }
}

TEST(FusedSteps, ImplicitAdvanceIsSingleSteps) {
  auto single = sheared_adhesive_suspension(Integrator::Implicit);
  auto batched = sheared_adhesive_suspension(Integrator::Implicit);
  single->run(120);
  int calls = 0;
  batched->stepper->advance(120, batched->flow, [&](const StepStats&) { ++calls; });
  EXPECT_EQ(calls, 120);
  EXPECT_TRUE(same_bits(batched->x(), single->x()));
  EXPECT_TRUE(same_bits(batched->v(), single->v()));
}

// Explicit steps of 0.1 ns with the speed guard at 2 m/s.
static StepperOptions guard_options() {
  StepperOptions o;
  o.integrator = Integrator::Explicit;
  o.dt = 1e-10;
  o.speed_limit = 2.0;
  return o;
}

TEST(FusedSteps, TheGuardStillStopsAFusedRun) {
  // A particle pushed along x by 1e-8 N runs up to its terminal speed F/(6 pi
  // eta R) = 4.2 m/s, past the guard's 2 m/s after ~25 steps: the guard must
  // stop the batch with the error a single step gives, at the same step.
  Scene sc;
  const double R = sc.particles.radius, L = 40 * R;
  const StepperOptions o = guard_options();
  const std::vector<double> x = {0.5 * L, 0.5 * L, 0.5 * L};
  long long stopped[2] = {-1, -1};
  for (int fusedrun = 0; fusedrun < 2; ++fusedrun) {
    auto sys = make_system(sc, x, {}, {}, {}, L, o);
    VecView push("test::push", 1);
    auto hp = Kokkos::create_mirror_view(push);
    hp(0, 0) = 1e-8, hp(0, 1) = 0, hp(0, 2) = 0;
    Kokkos::deep_copy(push, hp);
    sys->stepper->set_external_force(push);
    try {
      if (fusedrun) sys->stepper->advance(100000, sys->flow, [](const StepStats&) {});
      else for (int k = 0; k < 100000; ++k) sys->step();
    } catch (const InstabilityError& e) {
      stopped[fusedrun] = sys->stepper->steps();
      EXPECT_NE(std::string(e.what()).find("faster than the guard"), std::string::npos) << e.what();
    }
  }
  ASSERT_GT(stopped[0], 5) << "the single steps must trip the speed guard after a while";
  EXPECT_EQ(stopped[1], stopped[0]);
}

TEST(FusedSteps, TheGuardStopsVectorLanesAtTheSameParticle) {
  // Eight spheres far apart (one block of vector lanes); the sixth moves at
  // 3 m/s, past the guard's 2 m/s, and drag slows it below 2 m/s only after
  // many steps: the first fused step must stop with the error a single step
  // gives, naming the same particle.
  Scene sc;
  const double R = sc.particles.radius, L = 80 * R;
  const StepperOptions o = guard_options();
  std::vector<double> x, v;
  for (int i = 0; i < 8; ++i) {
    const double p[3] = {(5 + 9 * i) * R, 0.5 * L, (7 + 8 * i) * R};
    for (double c : p) x.push_back(c);
    for (int d = 0; d < 3; ++d) v.push_back(i == 5 && d == 2 ? 3.0 : 0.0);
  }
  std::string message[2];
  for (int fusedrun = 0; fusedrun < 2; ++fusedrun) {
    auto sys = make_system(sc, x, v, {}, {}, L, o);
    long long blocks = 0;
    try {
      if (fusedrun) sys->stepper->advance(50, sys->flow, [&](const StepStats& st) { blocks += st.vector_blocks; });
      else for (int k = 0; k < 50; ++k) sys->step();
    } catch (const InstabilityError& e) {
      message[fusedrun] = e.what();
    }
    if (fusedrun) {
      EXPECT_EQ(blocks, 0) << "the guard stops the first fused step";
    }
  }
  // The same particle, code and step; the fused run reports the state it
  // stored, which is the next step's opening kick and drift further on, and
  // says so.
  EXPECT_NE(message[0].find("particle 5 moves faster than the guard"), std::string::npos) << message[0];
  const std::string later = " (after the next step's half kick and drift: y = ";
  EXPECT_EQ(message[0].find(later), std::string::npos) << message[0];
  ASSERT_NE(message[1].find(later), std::string::npos) << message[1];
  const auto what_and_when = [&](const std::string& m) {
    const size_t state = std::min(m.find(" (y = "), m.find(later));
    return m.substr(0, state) + m.substr(m.find(" at step"));
  };
  EXPECT_EQ(what_and_when(message[1]), what_and_when(message[0]));
}
