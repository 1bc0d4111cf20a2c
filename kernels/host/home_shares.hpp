#pragma once
// A parallel reduction over calls 0 .. count-1 in which each host thread
// first works through its own contiguous share of the range, a chunk at a
// time from the front, and then takes chunks from the back of the others'
// shares. In the device layout (core/layout.hpp), or with one host thread,
// it is a plain range.
//
// Why: the step's two big kernels (the pair pass and the force assembly)
// read what the other kernel and the last step wrote. When threads take
// chunks as they ask for them (Kokkos' Schedule<Dynamic>), which thread gets
// a chunk changes every step, so about half of the step's data moves between
// the cores' caches each time; with fixed halves it stays put, but a core
// slowed by another process then holds the other one up. Home shares with
// stealing keep the data on its core while the cores run equally fast and
// still balance the work when they do not (perf/RESULTS.md §8, home
// shares: 10 % more particle-steps a second on the cubic block on 2
// threads, 1.4-3x more with the second core loaded).
//
// Which thread runs a call does not change what the call computes; the
// callers' calls write only their own outputs and reduce maxima and counts,
// so their results do not depend on the schedule.
#include <atomic>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <utility>

#include "core/layout.hpp"

namespace coagflow {

namespace detail {
// One thread's share [front, back) packed in one word: the owner (from the
// front) and thieves (from the back) claim chunks with one compare-and-swap,
// so no call is ever taken twice. A cache line each, so that one share's
// claims do not slow the others'.
struct alignas(64) HomeShare {
  std::atomic<std::uint64_t> bounds{0};

  static std::uint64_t pack(std::uint32_t front, std::uint32_t back) { return (std::uint64_t(front) << 32) | back; }
  void reset(int front, int back) {
    bounds.store(pack(std::uint32_t(front), std::uint32_t(back)), std::memory_order_relaxed);
  }

  // Up to `chunk` calls [first, last) from the front (the owner) or the back
  // (a thief); false once the share is used up.
  bool claim(bool from_front, int chunk, int& first, int& last) {
    std::uint64_t old = bounds.load(std::memory_order_relaxed);
    for (;;) {
      const std::uint32_t front = std::uint32_t(old >> 32), back = std::uint32_t(old);
      if (front >= back) return false;
      const std::uint32_t take = back - front < std::uint32_t(chunk) ? back - front : std::uint32_t(chunk);
      const std::uint64_t next = from_front ? pack(front + take, back) : pack(front, back - take);
      if (bounds.compare_exchange_weak(old, next, std::memory_order_relaxed)) {
        first = int(from_front ? front : back - take);
        last = first + int(take);
        return true;
      }
    }
  }
};

// Runs functor(call, values...) for the calls of home share `thread`, then
// for those it can steal from the other shares. Derived from the functor so
// that a reduction the functor defines (value_type, init, join) carries over.
template <class Functor>
struct OnHomeShares : Functor {
  HomeShare* shares;
  int threads, chunk;
  OnHomeShares(const Functor& f, HomeShare* s, int t, int c) : Functor(f), shares(s), threads(t), chunk(c) {}

  template <class... Values>
  void operator()(int thread, Values&... values) const {
    int first = 0, last = 0;
    while (shares[thread].claim(true, chunk, first, last))
      for (int call = first; call < last; ++call) Functor::operator()(call, values...);
    for (int other = 1; other < threads; ++other) {
      HomeShare& share = shares[(thread + other) % threads];
      while (share.claim(false, chunk, first, last))
        for (int call = first; call < last; ++call) Functor::operator()(call, values...);
    }
  }
};

// The shares of `threads` threads, kept from call to call (two calls a step
// need no allocation); one set per calling host thread, since no call nests.
inline HomeShare* home_shares(int threads) {
  thread_local std::unique_ptr<HomeShare[]> shares;
  thread_local int size = 0;
  if (size < threads) {
    shares.reset(new HomeShare[threads]);
    size = threads;
  }
  return shares.get();
}
}  // namespace detail

// Kokkos::parallel_reduce(name, range 0 .. count-1, functor, results...),
// the host threads on home shares taken `chunk` calls at a time.
template <class Functor, class... Results>
void parallel_reduce_on_home_shares(const char* name, int count, int chunk, const Functor& functor,
                                    Results&&... results) {
  if constexpr (kHostLayout) {
    const int threads = ExecSpace::concurrency();
    if (threads > 1) {
      detail::HomeShare* const shares = detail::home_shares(threads);
      for (int t = 0; t < threads; ++t)
        shares[t].reset(int(std::int64_t(count) * t / threads), int(std::int64_t(count) * (t + 1) / threads));
      // One index per thread (a static range of `threads` indices).
      using OneIndexPerThread = Kokkos::RangePolicy<ExecSpace, Kokkos::Schedule<Kokkos::Static>>;
      Kokkos::parallel_reduce(name, OneIndexPerThread(0, threads).set_chunk_size(1),
                              detail::OnHomeShares<Functor>(functor, shares, threads, chunk),
                              std::forward<Results>(results)...);
      return;
    }
  }
  Kokkos::parallel_reduce(name, Kokkos::RangePolicy<ExecSpace>(0, count), functor, std::forward<Results>(results)...);
}

}  // namespace coagflow
