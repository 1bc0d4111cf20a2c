#pragma once
// Contact state, keyed by the pair (partner id), never by a neighbour-list
// slot, so it survives neighbour-list rebuilds (LAMMPS lost JKR contacts at
// rebuilds). Each particle owns kMaxContacts slots. A pair (i, j) has one
// slot in i's table and one in j's, taken and freed together. Its history
// (springs, in the pair's canonical orientation: seen from the lower index)
// lives in the lower index's slot, which the pair loop reads and updates;
// the higher index's slot holds a copy that mirror_contact_histories()
// refreshes for those who read whole tables (sorting, checkpoints, tests).
// Keeping the copy current every step cost 13–16 % of a contact-rich step
// (perf/RESULTS.md §0, seventh session). A thread writes only the slots of
// its own particle, so no atomics are needed.
#include <stdexcept>

#include "core/types.hpp"

#if defined(__SSE2__) && !defined(__CUDA_ARCH__) && !defined(__HIP_DEVICE_COMPILE__)
#include <emmintrin.h>
#define COAGFLOW_SSE2_SLOT_SCAN 1
#endif

namespace coagflow {

inline constexpr int kMaxContacts = 16;  // kissing number is 12 for equal spheres

struct ContactStore {
  int n = 0;
  Int2View partner;   // N x kMaxContacts, partner index or -1
  Vec2View slide;     // sliding spring xi (m), canonical orientation
  Vec2View roll;      // rolling angle vector theta_R (rad)
  Real2View twist;    // twisting angle (rad)
  // The adhesive lower wall: one contact per particle.
  IntView wall_contact;  // 0/1
  VecView wall_slide;
  VecView wall_roll;
  RealView wall_twist;
  IntView overflow;   // set to 1 if a particle ran out of slots

  ContactStore() = default;
  explicit ContactStore(int n_) : n(n_) {
    partner = Int2View("coagflow::contact_partner", n, kMaxContacts);
    slide = Vec2View("coagflow::contact_slide", n, kMaxContacts);
    roll = Vec2View("coagflow::contact_roll", n, kMaxContacts);
    twist = Real2View("coagflow::contact_twist", n, kMaxContacts);
    wall_contact = IntView("coagflow::wall_contact", n);
    wall_slide = VecView("coagflow::wall_slide", n);
    wall_roll = VecView("coagflow::wall_roll", n);
    wall_twist = RealView("coagflow::wall_twist", n);
    overflow = IntView("coagflow::contact_overflow", 1);
    Kokkos::deep_copy(partner, -1);
    // find() and any() read a particle's slots as one contiguous row.
    if (partner.stride_0() != static_cast<size_t>(kMaxContacts))
      throw std::logic_error("ContactStore: the partner table's rows are not contiguous");
  }

  // Gives slot s of particle i to `partner` (-1 = free) with relaxed springs.
  KOKKOS_INLINE_FUNCTION void reset_slot(int i, int s, int new_partner) const {
    partner(i, s) = new_partner;
    for (int c = 0; c < 3; ++c) {
      slide(i, s, c) = 0;
      roll(i, s, c) = 0;
    }
    twist(i, s) = 0;
  }

  // Slot of partner j in i's table (j = -1: the first free slot), or -1.
  // On x86 hosts the 16 slots (one cache line) are compared four at a time,
  // without the loop's data-dependent exit branch, which mispredicts about
  // once per call; elsewhere an early-exit scan.
  KOKKOS_FORCEINLINE_FUNCTION int find(int i, int j) const {
#ifdef COAGFLOW_SSE2_SLOT_SCAN
    static_assert(kMaxContacts == 16, "the SSE2 scan compares four groups of four slots");
    const __m128i* p = reinterpret_cast<const __m128i*>(&partner(i, 0));
    const __m128i key = _mm_set1_epi32(j);
    const int mask = slot_mask(_mm_cmpeq_epi32(_mm_loadu_si128(p), key), _mm_cmpeq_epi32(_mm_loadu_si128(p + 1), key),
                               _mm_cmpeq_epi32(_mm_loadu_si128(p + 2), key), _mm_cmpeq_epi32(_mm_loadu_si128(p + 3), key));
    return mask ? __builtin_ctz(static_cast<unsigned>(mask)) : -1;
#else
    for (int s = 0; s < kMaxContacts; ++s)
      if (partner(i, s) == j) return s;
    return -1;
#endif
  }

  // Whether particle i holds any contact (a slot with a partner).
  KOKKOS_FORCEINLINE_FUNCTION bool any(int i) const {
#ifdef COAGFLOW_SSE2_SLOT_SCAN
    // A free slot is -1 (all bits set): the AND of all 16 is -1 only when all are free.
    const __m128i* p = reinterpret_cast<const __m128i*>(&partner(i, 0));
    const __m128i all = _mm_and_si128(_mm_and_si128(_mm_loadu_si128(p), _mm_loadu_si128(p + 1)),
                                      _mm_and_si128(_mm_loadu_si128(p + 2), _mm_loadu_si128(p + 3)));
    return _mm_movemask_epi8(_mm_cmpeq_epi32(all, _mm_set1_epi32(-1))) != 0xFFFF;
#else
    for (int s = 0; s < kMaxContacts; ++s)
      if (partner(i, s) >= 0) return true;
    return false;
#endif
  }

  // Copies the history of pair (i, j < i) from j's slot, where the pair
  // loop keeps it, into i's slot.
  KOKKOS_INLINE_FUNCTION void mirror_row(int i) const {
    for (int s = 0; s < kMaxContacts; ++s) {
      const int j = partner(i, s);
      if (j < 0 || j > i) continue;
      const int t = find(j, i);
      if (t < 0) continue;  // not in j's table: only a corrupt table lacks it
      for (int c = 0; c < 3; ++c) {
        slide(i, s, c) = slide(j, t, c);
        roll(i, s, c) = roll(j, t, c);
      }
      twist(i, s) = twist(j, t);
    }
  }

#ifdef COAGFLOW_SSE2_SLOT_SCAN
 private:
  // Bit s set where slot s matched, from four groups of four 32-bit lane masks.
  static int slot_mask(__m128i m0, __m128i m1, __m128i m2, __m128i m3) {
    return _mm_movemask_ps(_mm_castsi128_ps(m0)) | (_mm_movemask_ps(_mm_castsi128_ps(m1)) << 4) |
           (_mm_movemask_ps(_mm_castsi128_ps(m2)) << 8) | (_mm_movemask_ps(_mm_castsi128_ps(m3)) << 12);
  }
#endif
};

// Makes both slots of every pair hold its history (ContactStore's comment).
inline void mirror_contact_histories(const ContactStore& C) {
  const ContactStore cs = C;
  Kokkos::parallel_for(
      "coagflow::mirror_contact_histories", Kokkos::RangePolicy<ExecSpace>(0, cs.n),
      KOKKOS_LAMBDA(int i) { cs.mirror_row(i); });
}

}  // namespace coagflow
