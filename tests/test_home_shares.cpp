// parallel_reduce_on_home_shares (kernels/host/home_shares.hpp): every call runs
// exactly once whatever the count, the chunk and the threads, reductions
// given as reducers and those the functor defines both come out right, and
// the owner and a thief claiming one share from its two ends never take the
// same call.
#include <gtest/gtest.h>

#include <climits>
#include <thread>
#include <vector>

#include "kernels/host/home_shares.hpp"
#include "core/kokkos_compat.hpp"

using namespace coagflow;

// A named namespace: nvcc warns about the implicit destructor of a functor
// holding a View in an anonymous one.
namespace home_shares_test {

// Counts the runs of each call and reduces the largest call and the number of runs.
struct CountRuns {
  Kokkos::View<int*, MemSpace> runs;
  KOKKOS_INLINE_FUNCTION void operator()(int call, int& largest, int& total) const {
    Kokkos::atomic_add(&runs(call), 1);
    if (call > largest) largest = call;
    ++total;
  }
};

// The smallest and largest call, through the functor's own value_type, init and join.
struct Range {
  int lo, hi;
};
struct CallRange {
  using value_type = Range;
  KOKKOS_INLINE_FUNCTION void init(Range& r) const {
    r.lo = INT_MAX;
    r.hi = INT_MIN;
  }
  KOKKOS_INLINE_FUNCTION void join(COAGFLOW_JOIN_VOLATILE Range& into, const COAGFLOW_JOIN_VOLATILE Range& from) const {
    if (from.lo < into.lo) into.lo = from.lo;
    if (from.hi > into.hi) into.hi = from.hi;
  }
  KOKKOS_INLINE_FUNCTION void operator()(int call, Range& r) const {
    if (call < r.lo) r.lo = call;
    if (call > r.hi) r.hi = call;
  }
};

}  // namespace home_shares_test

using home_shares_test::CallRange;
using home_shares_test::CountRuns;
using home_shares_test::Range;

TEST(HomeShares, EveryCallRunsExactlyOnce) {
  for (int count : {0, 1, 3, 17, 1000, 100003}) {
    for (int chunk : {1, 7, 64}) {
      CountRuns f{Kokkos::View<int*, MemSpace>("runs", count)};
      int largest = -1, total = 0;
      parallel_reduce_on_home_shares("test::count_runs", count, chunk, f, Kokkos::Max<int>(largest),
                                     Kokkos::Sum<int>(total));
      auto runs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), f.runs);
      int wrong = 0;
      for (int c = 0; c < count; ++c) wrong += runs(c) != 1;
      EXPECT_EQ(wrong, 0) << "count " << count << ", chunk " << chunk;
      EXPECT_EQ(total, count) << "count " << count << ", chunk " << chunk;
      if (count > 0) {
        EXPECT_EQ(largest, count - 1) << "count " << count << ", chunk " << chunk;
      }
    }
  }
}

TEST(HomeShares, AFunctorDefinedReductionCarriesOver) {
  for (int count : {1, 2, 5000}) {
    Range r{0, 0};
    parallel_reduce_on_home_shares("test::call_range", count, 16, CallRange{}, r);
    EXPECT_EQ(r.lo, 0) << "count " << count;
    EXPECT_EQ(r.hi, count - 1) << "count " << count;
  }
}

TEST(HomeShares, OwnerAndThiefNeverClaimTheSameCall) {
  const int n = 200000;
  for (int chunk : {1, 3, 50}) {
    detail::HomeShare share;
    share.reset(0, n);
    std::vector<int> owner_claims(n, 0), thief_claims(n, 0);
    auto take = [&](bool from_front, std::vector<int>& claims) {
      int first = 0, last = 0;
      while (share.claim(from_front, chunk, first, last)) {
        ASSERT_LE(last - first, chunk);
        for (int c = first; c < last; ++c) ++claims[c];
      }
    };
    std::thread owner(take, true, std::ref(owner_claims));
    std::thread thief(take, false, std::ref(thief_claims));
    owner.join();
    thief.join();
    int wrong = 0;
    for (int c = 0; c < n; ++c) wrong += owner_claims[c] + thief_claims[c] != 1;
    EXPECT_EQ(wrong, 0) << "chunk " << chunk;
    // The owner's calls come first: no thief's call lies below an owner's.
    int last_owner = -1, first_thief = n;
    for (int c = 0; c < n; ++c) {
      if (owner_claims[c]) last_owner = c;
      if (thief_claims[c] && c < first_thief) first_thief = c;
    }
    EXPECT_LT(last_owner, first_thief) << "chunk " << chunk;
  }
}
