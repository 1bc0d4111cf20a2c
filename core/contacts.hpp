#pragma once
// Contact state, keyed by the pair (partner id), never by a neighbour-list
// slot, so it survives neighbour-list rebuilds (LAMMPS lost JKR contacts at
// rebuilds). Each particle owns kMaxContacts slots. A pair (i, j) has one
// slot in i's table and one in j's, taken and freed together: the tables
// decide which contacts exist. A pair's history (springs, in the pair's
// canonical orientation: seen from the lower index) belongs in the lower
// index's slot; the higher index's slot holds a copy. Two working copies
// make the pair loop cheaper, and mirror_contact_histories() makes every
// slot whole again for those who read whole tables (sorting, checkpoints,
// tests):
//  - the higher index's copy is only refreshed there (keeping it current
//    every step cost 13-16 % of a contact-rich step: perf/RESULTS.md §8,
//    history in the lower slot);
//  - the contacts that existed at the last neighbour build keep their
//    history in ContactRecords, in the order of the list's entries, and
//    their lower index's slot is refreshed there too.
// A thread writes only the slots of its own particle, so no atomics are needed.
#include <stdexcept>

#include "core/layout.hpp"

#if defined(__SSE2__) && COAGFLOW_HOST_LAYOUT_CODE
#include <emmintrin.h>
#define COAGFLOW_SSE2_SLOT_SCAN 1
#endif

namespace coagflow {

inline constexpr int kMaxContacts = 16;  // kissing number is 12 for equal spheres
inline constexpr int kHistoryValues = 7;  // slide (3), roll (3), twist

// The histories of the contacts that existed at the last build of one
// neighbour list, one record per contact in the order of the lower index's
// entries, so that the pair loop reads and writes them as one stream. The
// table slots they stand for lie scattered over seven cache lines per
// particle, whose loads were a fifth of the pair loop in a contact-rich
// scene (perf/RESULTS.md §8, contact records). A contact that forms after the
// build keeps its history in its table slot until the next build.
// Empty views: no records (none loaded, or discarded).
struct ContactRecords {
  Kokkos::View<int*, MemSpace> offsets, neighbors;  // the list's rows, as at the load
  IntView of_entry;   // per list entry: its contact's record, or -1 (none, or the contact is newer)
  Real2View springs;  // records x kHistoryValues, canonical orientation

  bool loaded() const { return of_entry.extent(0) > 0; }
  // Loaded for the list with these rows (their entries are what of_entry indexes).
  bool index(const Kokkos::View<int*, MemSpace>& list_offsets,
             const Kokkos::View<int*, MemSpace>& list_neighbors) const {
    return loaded() && offsets.data() == list_offsets.data() && neighbors.data() == list_neighbors.data();
  }
};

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
  ContactRecords records;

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
  // In the host layout on x86 the 16 slots (one cache line) are compared
  // four at a time, without the loop's data-dependent exit branch, which
  // mispredicts about once per call; elsewhere an early-exit scan.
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

// Copies each record's history into its contact's slot in the lower index's
// table (its partner is above it in the row the record was loaded from).
inline void write_back_contact_records(const ContactStore& C) {
  if (!C.records.loaded()) return;
  const ContactStore cs = C;
  const ContactRecords rec = C.records;
  Kokkos::parallel_for(
      "coagflow::write_back_contact_records", Kokkos::RangePolicy<ExecSpace>(0, cs.n), KOKKOS_LAMBDA(int a) {
        for (int k = rec.offsets(a); k < rec.offsets(a + 1); ++k) {
          const int r = rec.of_entry(k);
          if (r < 0) continue;
          const int s = cs.find(a, rec.neighbors(k));
          if (s < 0) continue;  // freed by a broken contact, which also drops its record
          for (int c = 0; c < 3; ++c) {
            cs.slide(a, s, c) = rec.springs(r, c);
            cs.roll(a, s, c) = rec.springs(r, 3 + c);
          }
          cs.twist(a, s) = rec.springs(r, 6);
        }
      });
}

// Records for the contacts of a neighbour list (rows `offsets`, partners
// `neighbors`), from the tables: call after write_back_contact_records (or
// with tables that no records stand for). Reuses the last load's views
// where they are large enough.
inline void load_contact_records(ContactStore& C, const Kokkos::View<int*, MemSpace>& offsets,
                                 const Kokkos::View<int*, MemSpace>& neighbors) {
  const int n = C.n;
  const int entries = static_cast<int>(neighbors.extent(0));
  ContactRecords rec = C.records;
  rec.offsets = offsets;
  rec.neighbors = neighbors;
  if (static_cast<int>(rec.of_entry.extent(0)) < entries || entries == 0)
    rec.of_entry = IntView(Kokkos::view_alloc(Kokkos::WithoutInitializing, "coagflow::contact_record_of_entry"),
                           entries > 0 ? entries : 1);
  const ContactStore cs = C;
  IntView first(Kokkos::view_alloc(Kokkos::WithoutInitializing, "coagflow::contact_record_first"), n);
  int total = 0;
  Kokkos::parallel_scan(
      "coagflow::count_contact_records", Kokkos::RangePolicy<ExecSpace>(0, n),
      KOKKOS_LAMBDA(int a, int& sum, bool final) {
        if (final) first(a) = sum;
        for (int k = offsets(a); k < offsets(a + 1); ++k) {
          const int b = neighbors(k);
          if (b > a && cs.find(a, b) >= 0) ++sum;
        }
      },
      total);
  if (static_cast<int>(rec.springs.extent(0)) < total || rec.springs.extent(0) == 0)
    rec.springs = Real2View(Kokkos::view_alloc(Kokkos::WithoutInitializing, "coagflow::contact_records"),
                            total > 0 ? total : 1, kHistoryValues);
  const ContactRecords out = rec;
  Kokkos::parallel_for(
      "coagflow::load_contact_records", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int a) {
        int r = first(a);
        for (int k = offsets(a); k < offsets(a + 1); ++k) {
          const int b = neighbors(k);
          const int s = b > a ? cs.find(a, b) : -1;
          out.of_entry(k) = s >= 0 ? r : -1;
          if (s < 0) continue;
          for (int c = 0; c < 3; ++c) {
            out.springs(r, c) = cs.slide(a, s, c);
            out.springs(r, 3 + c) = cs.roll(a, s, c);
          }
          out.springs(r, 6) = cs.twist(a, s);
          ++r;
        }
      });
  C.records = rec;
}

// Forgets the records without writing them back: for whoever rewrites the
// tables (sorting, a restart), after which the records would be stale.
inline void discard_contact_records(ContactStore& C) { C.records = ContactRecords{}; }

// Makes both slots of every pair hold its history (ContactStore's comment).
inline void mirror_contact_histories(const ContactStore& C) {
  write_back_contact_records(C);
  const ContactStore cs = C;
  Kokkos::parallel_for(
      "coagflow::mirror_contact_histories", Kokkos::RangePolicy<ExecSpace>(0, cs.n),
      KOKKOS_LAMBDA(int i) { cs.mirror_row(i); });
}

}  // namespace coagflow
