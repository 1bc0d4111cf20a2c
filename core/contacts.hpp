#pragma once
// Contact state, keyed by the pair (partner id), never by a neighbour-list
// slot, so it survives neighbour-list rebuilds (LAMMPS lost JKR contacts at
// rebuilds). Each particle owns kMaxContacts slots. A pair (i, j) has one
// slot in i's table and one in j's; both hold the same values, written in
// the pair's canonical orientation (seen from the lower index), because both
// threads evaluate the pair in that orientation. A thread writes only the
// slots of its own particle, so no atomics are needed.
#include "core/types.hpp"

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
  // (An early-exit scan: measured faster than a branch-free one in the
  // contact-rich block, where a contact's slot is usually among the first.)
  KOKKOS_FORCEINLINE_FUNCTION int find(int i, int j) const {
    for (int s = 0; s < kMaxContacts; ++s)
      if (partner(i, s) == j) return s;
    return -1;
  }
};

}  // namespace coagflow
