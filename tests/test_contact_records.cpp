// ContactRecords (core/contacts.hpp): the histories of the contacts that
// existed at the last neighbour build, kept in the order of the list's
// entries. They are a working copy of the table slots: a run must give the
// same bits whether the pair loop reads them or the slots, the slots must
// hold each record's history after a write-back, and a contact that breaks
// must lose its record.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "core/spatial_sort.hpp"
#include "kernels/contact_seeding.hpp"
#include "kernels/pair_forces.hpp"
#include "tests/test_support.hpp"

namespace coagflow {
namespace {

using testing::TestSystem;
using testing::upload;
using V = std::vector<double>;

using testing::same_bits;

int loaded_records(const TestSystem& s) {
  if (!s.C.records.loaded()) return 0;
  auto of_entry = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.C.records.of_entry);
  int count = 0;
  for (int k = 0; k < s.stepper->neighbors().total_pairs(); ++k) count += of_entry(k) >= 0;
  return count;
}

// Reorders the particles as the simulation's spatial sort does.
void sort_particles(TestSystem& s) {
  const NeighborList& nl = s.stepper->neighbors();
  apply_permutation(s.P, s.C, spatial_sort_permutation(s.P, nl.box, nl.cutoff + nl.skin, CellOrder::Morton));
  s.stepper->rebuild_neighbors();
}

TEST(ContactRecords, ARunIsTheSameWhetherThePairLoopReadsRecordsOrSlots) {
  // The same sheared suspension (contacts forming and breaking, the list
  // rebuilt, the particles sorted twice), once as is and once without
  // records (StepperOptions::contact_records), every history in its slot.
  auto with_records = testing::sheared_adhesive_suspension(Integrator::Explicit);
  auto from_slots = testing::sheared_adhesive_suspension(Integrator::Explicit, false);
  int most_records = 0;
  for (int k = 0; k < 3000; ++k) {
    if (k == 1000 || k == 2000) {
      sort_particles(*with_records);
      sort_particles(*from_slots);
    }
    with_records->step();
    from_slots->step();
    if (k % 100 == 99) most_records = std::max(most_records, loaded_records(*with_records));
  }
  EXPECT_GT(most_records, 3) << "the run must keep contacts in records";
  EXPECT_FALSE(from_slots->C.records.loaded());
  EXPECT_GT(with_records->stepper->neighbors().builds, 4) << "and rebuild the list";
  EXPECT_TRUE(same_bits(with_records->x(), from_slots->x()));
  EXPECT_TRUE(same_bits(with_records->v(), from_slots->v()));
  EXPECT_TRUE(same_bits(with_records->omega(), from_slots->omega()));
  EXPECT_TRUE(same_bits(testing::contact_springs(*with_records), testing::contact_springs(*from_slots)));
}

TEST(ContactRecords, UnequalSpheresGiveTheSameRunFromRecordsAsFromSlots) {
  // Pairs off the scene's nominal radius take their own JKR scales in the
  // record batches (RecordedContacts::flush).
  auto with_records = testing::sheared_adhesive_suspension(Integrator::Explicit, true, 0.2);
  auto from_slots = testing::sheared_adhesive_suspension(Integrator::Explicit, false, 0.2);
  const V radius = TestSystem::copy(with_records->P.radius);
  EXPECT_GT(*std::max_element(radius.begin(), radius.end()), 1.1 * *std::min_element(radius.begin(), radius.end()));
  int most_records = 0;
  for (int k = 0; k < 4000; ++k) {
    with_records->step();
    from_slots->step();
    if (k % 100 == 99) most_records = std::max(most_records, loaded_records(*with_records));
  }
  EXPECT_GE(most_records, 2) << "the run must keep contacts in records";
  EXPECT_TRUE(same_bits(with_records->x(), from_slots->x()));
  EXPECT_TRUE(same_bits(with_records->v(), from_slots->v()));
  EXPECT_TRUE(same_bits(with_records->omega(), from_slots->omega()));
  EXPECT_TRUE(same_bits(testing::contact_springs(*with_records), testing::contact_springs(*from_slots)));
}

// A simple-cubic block of touching spheres, bonded (seed_contacts), under
// random velocities (of standard deviation `speed`, m/s), so that every
// bond's springs load. lubrication_eps_in > 0: with normal lubrication of
// that inner cut-off.
std::unique_ptr<TestSystem> bonded_block(double speed = 0.002, double lubrication_eps_in = 0,
                                         testing::StepperSetup options = testing::StepperSetup{}) {
  Scene sc;
  sc.flow.shear_rate = 0;
  sc.lubrication.enabled = lubrication_eps_in > 0;
  if (sc.lubrication.enabled) sc.lubrication.eps_in = lubrication_eps_in;
  sc.particles.surface_potential = 0;
  const double R = sc.particles.radius, L = 16 * R;
  V x, v, om;
  std::mt19937 rng(5);
  std::normal_distribution<double> jiggle(0.0, speed);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) {
        for (double c : {(4 + 2 * i) * R, (4 + 2 * j) * R, (4 + 2 * k) * R}) x.push_back(c);
        for (int d = 0; d < 3; ++d) v.push_back(jiggle(rng));
        for (int d = 0; d < 3; ++d) om.push_back(jiggle(rng) / R);
      }
  auto sys = testing::make_system(sc, x, v, om, {}, L, options);
  seed_contacts(sys->P, sys->stepper->neighbors(), sys->C, sys->ip);
  return sys;
}

TEST(ContactRecords, WithNormalLubricationRecordsGiveTheSameRunAsSlots) {
  // A bonded block shaken apart, with lubrication: contacts whose gap is
  // below the inner cut-off take the record batches' clamped coefficient;
  // with eps_in R (about 1e-12 m) below the JKR break distance deltaC some
  // contact gaps lie above it, and those contacts go one at a time, as do
  // the bonds that break.
  // (Explicit steps with eps_in = 1e-5 would need dt of about 1e-14 s.)
  struct Case {
    Integrator integrator;
    double eps_in, dt;
  };
  for (const Case& cs : {Case{Integrator::Explicit, 0.01, 1e-11}, Case{Integrator::Implicit, 0.01, 1e-10},
                         Case{Integrator::Implicit, 1e-5, 1e-10}}) {
    SCOPED_TRACE(::testing::Message() << "integrator " << static_cast<int>(cs.integrator)
                                      << ", eps_in " << cs.eps_in);
    StepperOptions o;
    o.integrator = cs.integrator;
    o.dt = cs.dt;
    o.speed_limit = 100;
    o.implicit_iterations = 500;  // the stiff links of eps_in = 1e-5
    auto with_records = bonded_block(6.0, cs.eps_in, o);
    StepperSeams slots_only;
    slots_only.contact_records = false;
    auto from_slots = bonded_block(6.0, cs.eps_in, {o, slots_only});
    const int bonds = loaded_records(*with_records);
    const int steps = static_cast<int>(std::lround(4e-8 / cs.dt));
    with_records->run(steps);
    from_slots->run(steps);
    int kept = 0;
    for (int i = 0; i < with_records->P.n; ++i) kept += with_records->contacts_of(i);
    kept /= 2;  // both tables hold a contact
    EXPECT_LT(kept, bonds) << "some bonds must break";
    EXPECT_GT(kept, 0) << "and some hold";
    EXPECT_TRUE(same_bits(with_records->x(), from_slots->x()));
    EXPECT_TRUE(same_bits(with_records->v(), from_slots->v()));
    EXPECT_TRUE(same_bits(with_records->omega(), from_slots->omega()));
    EXPECT_TRUE(same_bits(testing::contact_springs(*with_records), testing::contact_springs(*from_slots)));
  }
}

// Compares each record with its contact's slot in the lower index's table;
// returns the records compared and the largest |slide| and |twist| among them.
int compare_records_with_slots(const TestSystem& s, double& largest_slide, double& largest_twist) {
  const NeighborList& nl = s.stepper->neighbors();
  auto offsets = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.offsets);
  auto nbr = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.neighbors);
  auto of_entry = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.C.records.of_entry);
  auto springs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.C.records.springs);
  auto partner = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.C.partner);
  auto slide = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.C.slide);
  auto roll = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.C.roll);
  auto twist = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.C.twist);
  int compared = 0;
  largest_slide = largest_twist = 0;
  for (int a = 0; a < s.P.n; ++a)
    for (int k = offsets(a); k < offsets(a + 1); ++k) {
      const int b = nbr(k), r = of_entry(k);
      if (b < a) {
        EXPECT_LT(r, 0) << "only the lower index's entry has a record";
        continue;
      }
      if (r < 0) continue;
      int slot = -1;
      for (int q = 0; q < kMaxContacts; ++q)
        if (partner(a, q) == b) slot = q;
      EXPECT_GE(slot, 0) << "a record stands for a contact of the tables: " << a << "-" << b;
      if (slot < 0) continue;
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(slide(a, slot, c), springs(r, c));
        EXPECT_EQ(roll(a, slot, c), springs(r, 3 + c));
        largest_slide = std::max(largest_slide, double(std::abs(springs(r, c))));
      }
      EXPECT_EQ(twist(a, slot), springs(r, 6));
      largest_twist = std::max(largest_twist, double(std::abs(springs(r, 6))));
      ++compared;
    }
  return compared;
}

TEST(ContactRecords, SeededBondsGetRecordsWhichTheSlotsTakeAndGiveBack) {
  auto sys = bonded_block();
  const int bonds = 3 * 3 * 3 * 2;  // 54 touching pairs in a 3 x 3 x 3 block
  EXPECT_EQ(loaded_records(*sys), bonds) << "seed_contacts gives each bond a record";
  sys->run(200);
  double slide = 0, twist = 0;
  // A write-back gives each slot its record's history ...
  write_back_contact_records(sys->C);
  EXPECT_EQ(compare_records_with_slots(*sys, slide, twist), bonds);
  EXPECT_GT(slide, 0) << "the sliding springs must have loaded";
  EXPECT_GT(twist, 0) << "and the twisting ones";
  // ... and a new list loads each record from its slot.
  sys->run(100);
  sys->stepper->rebuild_neighbors();
  EXPECT_EQ(compare_records_with_slots(*sys, slide, twist), bonds);
  EXPECT_GT(twist, 0);
  discard_contact_records(sys->C);
  EXPECT_FALSE(sys->C.records.loaded());
}

TEST(ContactRecords, AContactThatBreaksLosesItsRecordAndFormsAgainRelaxed) {
  // Two bonded spheres slide past each other (the spring loads in their
  // record), are pulled beyond the break distance and pushed back into
  // contact, all on one neighbour list: the contact that forms again must
  // start with relaxed springs, not with the broken contact's record.
  Scene sc;
  sc.flow.shear_rate = 0;
  sc.lubrication.enabled = false;
  sc.particles.surface_potential = 0;
  const double R = sc.particles.radius, L = 20 * R;
  auto place = [&](double gap) {
    return V{0.5 * L - R - 0.5 * gap, 0.5 * L, 0.5 * L, 0.5 * L + R + 0.5 * gap, 0.5 * L, 0.5 * L};
  };
  auto sys = testing::make_system(sc, place(0), {}, {}, {}, L);
  seed_contacts(sys->P, sys->stepper->neighbors(), sys->C, sys->ip);
  ASSERT_EQ(loaded_records(*sys), 1);
  const NeighborList& nl = sys->stepper->neighbors();
  const double dt = 1e-10;
  auto evaluate = [&](double gap, const V& v) {
    upload(sys->P.x, place(gap));
    upload(sys->P.v, v);
    return compute_pair_forces(sys->P, nl, sys->C, sys->ip, dt, false, LubricationLinks{});
  };
  const V sliding{0, 0, 0.5, 0, 0, -0.5}, still(6, 0.0);
  for (int k = 0; k < 20; ++k) evaluate(-1e-3 * R, sliding);
  ASSERT_EQ(loaded_records(*sys), 1);
  const V loaded = testing::contact_springs(*sys);
  double spring = 0;
  for (double q : loaded) spring = std::max(spring, std::abs(q));
  ASSERT_GT(spring, 0) << "the sliding spring loads";
  // The break distance deltaC is ~2e-4 R here; 2e-2 R is far beyond it and
  // within the list's reach.
  evaluate(2e-2 * R, still);
  EXPECT_EQ(sys->contacts_of(0), 0) << "the contact broke";
  EXPECT_EQ(loaded_records(*sys), 0) << "and lost its record";
  evaluate(-1e-3 * R, still);
  EXPECT_EQ(sys->contacts_of(0), 1) << "the contact formed again";
  for (double q : testing::contact_springs(*sys)) EXPECT_EQ(q, 0.0) << "with relaxed springs";
}

}  // namespace
}  // namespace coagflow
