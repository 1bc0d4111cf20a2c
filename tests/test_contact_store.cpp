// ContactStore's slot search: find(i, j) and any(i) (vectorised on x86
// hosts) against a plain scan of the table, on random tables with free slots
// (-1) anywhere, duplicates of the sought value and full or empty rows.
#include <gtest/gtest.h>

#include <random>

#include "core/contacts.hpp"

using namespace coagflow;

namespace {

int scan(const std::vector<int>& row, int j) {
  for (int s = 0; s < kMaxContacts; ++s)
    if (row[s] == j) return s;
  return -1;
}

// Every partner 0..queries-2 and -1 sought in every row, on the device
// (a free function: CUDA forbids device lambdas inside a TEST body).
void search_on_device(const ContactStore& C, int n, int queries, const Kokkos::View<int**, MemSpace>& found,
                      const Kokkos::View<int*, MemSpace>& any) {
  Kokkos::parallel_for(
      "test::find", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int i) {
        for (int q = 0; q < queries; ++q) found(i, q) = C.find(i, q - 1);
        any(i) = C.any(i) ? 1 : 0;
      });
}

}  // namespace

TEST(ContactStore, FindAndAnyAgreeWithAPlainScan) {
  const int n = 400;
  ContactStore C(n);
  std::mt19937 rng(5);
  std::vector<std::vector<int>> rows(n, std::vector<int>(kMaxContacts, -1));
  auto h = Kokkos::create_mirror_view(C.partner);
  for (int i = 0; i < n; ++i) {
    const int kind = i % 4;  // empty, full, sparse, dense rows
    for (int s = 0; s < kMaxContacts; ++s) {
      int value = -1;
      if (kind == 1) value = static_cast<int>(rng() % 50);
      if (kind == 2 && rng() % 5 == 0) value = static_cast<int>(rng() % 50);
      if (kind == 3 && rng() % 5 != 0) value = static_cast<int>(rng() % 50);
      rows[i][s] = value;
      h(i, s) = value;
    }
  }
  Kokkos::deep_copy(C.partner, h);
  // Queries: every value 0..49 and -1 for every row, on the device.
  const int queries = 51;
  Kokkos::View<int**, MemSpace> found("found", n, queries);
  Kokkos::View<int*, MemSpace> any("any", n);
  search_on_device(C, n, queries, found, any);
  auto hf = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), found);
  auto ha = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), any);
  int hits = 0;
  for (int i = 0; i < n; ++i) {
    bool used = false;
    for (int s = 0; s < kMaxContacts; ++s) used = used || rows[i][s] >= 0;
    EXPECT_EQ(ha(i) != 0, used) << "row " << i;
    for (int q = 0; q < queries; ++q) {
      EXPECT_EQ(hf(i, q), scan(rows[i], q - 1)) << "row " << i << ", partner " << q - 1;
      hits += hf(i, q) >= 0;
    }
  }
  EXPECT_GT(hits, n) << "the table must hold matches";
}

// mirror_contact_histories: each pair's history goes from the lower index's
// slot (where the pair loop keeps it) to the higher index's slot, whatever
// the slots' positions; the lower slots and the free slots keep their values.
TEST(ContactStore, MirrorCopiesEachPairsHistoryFromTheLowerIndex) {
  const int n = 6;
  ContactStore C(n);
  auto p = Kokkos::create_mirror_view(C.partner);
  auto sl = Kokkos::create_mirror_view(C.slide);
  auto ro = Kokkos::create_mirror_view(C.roll);
  auto tw = Kokkos::create_mirror_view(C.twist);
  for (int i = 0; i < n; ++i)
    for (int s = 0; s < kMaxContacts; ++s) p(i, s) = -1;
  // Pairs (0,3), (0,5), (2,3), (4,5) in scattered slots; upper slots hold junk.
  const int pairs[4][4] = {{0, 1, 3, 7}, {0, 4, 5, 0}, {2, 15, 3, 2}, {4, 0, 5, 9}};  // a, slot in a, b, slot in b
  for (const auto& q : pairs) {
    p(q[0], q[1]) = q[2];
    p(q[2], q[3]) = q[0];
    for (int c = 0; c < 3; ++c) {
      sl(q[0], q[1], c) = 10 * q[0] + q[2] + 0.1 * c;
      ro(q[0], q[1], c) = -(10 * q[0] + q[2]) - 0.1 * c;
      sl(q[2], q[3], c) = ro(q[2], q[3], c) = 1e9;
    }
    tw(q[0], q[1]) = 0.5 * q[2];
    tw(q[2], q[3]) = 1e9;
  }
  Kokkos::deep_copy(C.partner, p);
  Kokkos::deep_copy(C.slide, sl);
  Kokkos::deep_copy(C.roll, ro);
  Kokkos::deep_copy(C.twist, tw);

  mirror_contact_histories(C);

  auto sl2 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), C.slide);
  auto ro2 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), C.roll);
  auto tw2 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), C.twist);
  for (const auto& q : pairs) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(sl2(q[2], q[3], c), 10 * q[0] + q[2] + 0.1 * c) << "pair " << q[0] << "-" << q[2];
      EXPECT_EQ(ro2(q[2], q[3], c), -(10 * q[0] + q[2]) - 0.1 * c);
      EXPECT_EQ(sl2(q[0], q[1], c), sl(q[0], q[1], c)) << "the lower slot is the source";
    }
    EXPECT_EQ(tw2(q[2], q[3]), 0.5 * q[2]);
    EXPECT_EQ(tw2(q[0], q[1]), 0.5 * q[2]);
  }
  for (int s = 0; s < kMaxContacts; ++s)  // particle 1 has no contacts: its slots stay zero
    EXPECT_EQ(tw2(1, s), 0.0);
}
