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
