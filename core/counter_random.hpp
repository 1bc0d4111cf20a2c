#pragma once
// Counter-based random numbers: each value is a pure function of a key
// (seed, step, particle id, stream), not of a generator's state, so a run
// draws the same numbers on any thread count, in any particle order (a
// spatial sort moves particles in memory, not their ids) and after a
// restart from a checkpoint, which only has to carry the step. The hash is
// the SplitMix64 finaliser (Steele, Lea & Flood 2014), applied to the key's
// words in turn; normals come from two uniforms by Box-Muller.
#include <Kokkos_Core.hpp>
#include <cstdint>

#include "core/math.hpp"
#include "core/types.hpp"

namespace coagflow::random {

KOKKOS_FORCEINLINE_FUNCTION std::uint64_t mix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

struct Key {
  std::uint64_t seed, step, subject, stream;
};

KOKKOS_FORCEINLINE_FUNCTION std::uint64_t hash(const Key& k) {
  return mix64(mix64(mix64(mix64(k.seed) ^ k.step) ^ k.subject) ^ k.stream);
}

// A uniform number in (0, 1) from the 53 high bits of a hash.
KOKKOS_FORCEINLINE_FUNCTION double uniform_open(std::uint64_t h) {
  return (double(h >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

// Two independent standard normals from the streams 2s and 2s + 1 of a key.
struct NormalPair {
  Real a, b;
};
KOKKOS_INLINE_FUNCTION NormalPair normal_pair(std::uint64_t seed, std::uint64_t step, std::uint64_t subject,
                                              std::uint64_t s) {
  const double u1 = uniform_open(hash({seed, step, subject, 2 * s}));
  const double u2 = uniform_open(hash({seed, step, subject, 2 * s + 1}));
  const double r = math::sqrt(-2.0 * math::log(u1));
  const double phi = 2.0 * kPi * u2;
  return {Real(r * math::cos(phi)), Real(r * math::sin(phi))};
}

// The subject of a pair, the same for (a, b) and (b, a): ids below 2^31.
KOKKOS_FORCEINLINE_FUNCTION std::uint64_t pair_subject(int a, int b) {
  const std::uint64_t lo = std::uint64_t(a < b ? a : b), hi = std::uint64_t(a < b ? b : a);
  return (hi << 32) | lo | (std::uint64_t(1) << 63);
}

}  // namespace coagflow::random
