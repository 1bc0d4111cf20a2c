#pragma once
// A batch of particle-particle contacts whose laws run in one vector loop
// on a CPU (BatchedContacts::flush, kernels/host/pair_batches.hpp). The
// contacts' inputs are gathered here as structure of arrays, one lane per
// contact, the law (law::pair_contact_load<true>, the whole model) runs over
// the lanes, and the results go back to the pair results and contact tables.
//
// Why: a contact's law is about a hundred dependent floating-point
// operations with divisions and roots; one contact at a time the processor
// waits on them, eight at a time (AVX-512) or four (AVX2) it does not
// (perf/RESULTS.md §8, contact batches). The lanes compute exactly what the
// one-at-a-time path computes, to the bit (tested).
#include <initializer_list>

#include "kernels/laws/pair_contact_law.hpp"

namespace coagflow {

namespace detail {
// A batch's law results, lane by lane (ContactBatch, RecordBatch: arrays
// force, torque_a, torque_b and spring of [component][lane], stiffness of [lane]).
template <class Batch>
KOKKOS_FORCEINLINE_FUNCTION void store_lane_load(Batch& B, int c, const law::PairContactLoad& L) {
  for (int q = 0; q < 3; ++q) {
    B.force[q][c] = L.force_a[q];
    B.torque_a[q][c] = L.torque_a[q];
    B.torque_b[q][c] = L.torque_b[q];
    B.spring[q][c] = L.springs.slide[q];
    B.spring[3 + q][c] = L.springs.roll[q];
  }
  B.spring[6][c] = L.springs.twist;
  B.stiffness[c] = L.normal_stiffness;
  B.damping[c] = L.normal_damping;
  B.sliding[c] = L.sliding_link;
  B.twisting[c] = L.twisting_link;
  B.rolling[c] = L.rolling_link;
}
template <class Batch>
law::PairContactLoad lane_load(const Batch& B, int c) {
  law::PairContactLoad L;
  L.force_a = Vec3(B.force[0][c], B.force[1][c], B.force[2][c]);
  L.torque_a = Vec3(B.torque_a[0][c], B.torque_a[1][c], B.torque_a[2][c]);
  L.torque_b = Vec3(B.torque_b[0][c], B.torque_b[1][c], B.torque_b[2][c]);
  L.springs.slide = Vec3(B.spring[0][c], B.spring[1][c], B.spring[2][c]);
  L.springs.roll = Vec3(B.spring[3][c], B.spring[4][c], B.spring[5][c]);
  L.springs.twist = B.spring[6][c];
  L.normal_stiffness = B.stiffness[c];
  L.normal_damping = B.damping[c];
  L.sliding_link = B.sliding[c];
  L.twisting_link = B.twisting[c];
  L.rolling_link = B.rolling[c];
  return L;
}
}  // namespace detail

struct ContactBatch {
  // The contacts of one call of the host pass (PairPass<HostLayout>: 16
  // rows, about 45 in a contact-rich scene) fit in one flush.
  static constexpr int kCapacity = 64;
  int count = 0;
  // Where each contact's results go.
  // a, a's entry, b's entry, a's slot, the contact's record (ContactRecords)
  int a[kCapacity], k[kCapacity], kb[kCapacity], slot[kCapacity], record[kCapacity];
  // The law's inputs (and, for the springs, its outputs).
  Real nx[kCapacity], ny[kCapacity], nz[kCapacity], overlap[kCapacity], Ra[kCapacity], Rb[kCapacity];
  Real ma[kCapacity], mb[kCapacity];
  Real a0[kCapacity], deltaC[kCapacity], FC[kCapacity];  // JKR scales of the pair
  Real va[3][kCapacity], vb[3][kCapacity], oma[3][kCapacity], omb[3][kCapacity];
  Real spring[7][kCapacity];  // slide (3), roll (3), twist
  Real lub_in_force[kCapacity], lub_c[kCapacity], lub_t[3][kCapacity];
  // The law's outputs.
  Real force[3][kCapacity], torque_a[3][kCapacity], torque_b[3][kCapacity];
  Real stiffness[kCapacity];  // the normal stiffness (law::PairContactLoad::normal_stiffness)
  // implicit-stiff: normal_damping, sliding_link, twisting_link, rolling_link
  Real damping[kCapacity], sliding[kCapacity], twisting[kCapacity], rolling[kCapacity];

  void add(int a_, int k_, int kb_, int slot_, int record_, const Vec3& n, Real overlap_, Real Ra_, Real Rb_,
           Real ma_, Real mb_, const Vec3& va_, const Vec3& vb_, const Vec3& oma_, const Vec3& omb_,
           const law::JkrScales& js, const law::PairSprings& old, const law::PairLubricationTerms& lt) {
    const int c = count++;
    a[c] = a_;
    k[c] = k_;
    kb[c] = kb_;
    slot[c] = slot_;
    record[c] = record_;
    nx[c] = n.x; ny[c] = n.y; nz[c] = n.z;
    overlap[c] = overlap_;
    Ra[c] = Ra_; Rb[c] = Rb_;
    ma[c] = ma_; mb[c] = mb_;
    a0[c] = js.a0; deltaC[c] = js.deltaC; FC[c] = js.FC;
    for (int q = 0; q < 3; ++q) {
      va[q][c] = va_[q];
      vb[q][c] = vb_[q];
      oma[q][c] = oma_[q];
      omb[q][c] = omb_[q];
      spring[q][c] = old.slide[q];
      spring[3 + q][c] = old.roll[q];
      lub_t[q][c] = lt.tangential[q];
    }
    spring[6][c] = old.twist;
    lub_in_force[c] = lt.normal_in_force ? Real(1) : Real(0);
    lub_c[c] = lt.c;
  }

  // Lanes per vector register that a flush runs in whole (8 doubles in
  // AVX-512, a multiple of AVX2's 4): the contacts beyond `count` up to the
  // next multiple are padded with copies of lane 0 (and discarded), so the
  // vector loop never ends in its scalar and half-width remainders: about 2 %
  // of a cubic-block step (perf/RESULTS.md §8, padded batches).
  static constexpr int kLanes = 8;
  static_assert(kCapacity % kLanes == 0, "padding must stay within the batch");

  // count rounded up to whole vectors, with the extra lanes filled.
  int padded_count() {
    const int lanes = (count + kLanes - 1) / kLanes * kLanes;
    for_each_input([&](Real* lane) {
      for (int c = count; c < lanes; ++c) lane[c] = lane[0];
    });
    return lanes;
  }

  // The law of lane c (called in a vector loop: no branch but selects).
  // kImplicitContact: the implicit-stiff integrator's law (law::pair_contact_load).
  template <bool kImplicitContact>
  KOKKOS_FORCEINLINE_FUNCTION void solve(int c, const PairLawParams& pp, Real dt) {
    const law::PairSprings old{Vec3(spring[0][c], spring[1][c], spring[2][c]),
                               Vec3(spring[3][c], spring[4][c], spring[5][c]), spring[6][c]};
    law::PairLubricationTerms lt;
    lt.normal_in_force = lub_in_force[c] != Real(0);
    lt.c = lub_c[c];
    lt.tangential = Vec3(lub_t[0][c], lub_t[1][c], lub_t[2][c]);
    const law::JkrScales js{a0[c], deltaC[c], FC[c]};
    // The JKR root of the overlap, as PairEvaluator takes it one at a time.
    const Real root = law::jkr_sqrt_x_of_d(overlap[c] / deltaC[c]);
    const law::PairContactLoad L = law::pair_contact_load<true, kImplicitContact>(
        Vec3(nx[c], ny[c], nz[c]), overlap[c], Ra[c], Rb[c], ma[c], mb[c], Vec3(va[0][c], va[1][c], va[2][c]),
        Vec3(vb[0][c], vb[1][c], vb[2][c]), Vec3(oma[0][c], oma[1][c], oma[2][c]),
        Vec3(omb[0][c], omb[1][c], omb[2][c]), root, old, lt, pp, js, dt);
    detail::store_lane_load(*this, c, L);
  }

  // f(array) for each array the law reads (spring is also written).
  template <class F>
  void for_each_input(F f) {
    for (Real* lane : {nx, ny, nz, overlap, Ra, Rb, ma, mb, a0, deltaC, FC, lub_in_force, lub_c}) f(lane);
    for (int q = 0; q < 3; ++q)
      for (Real* lane : {va[q], vb[q], oma[q], omb[q], lub_t[q]}) f(lane);
    for (Real* lane : spring) f(lane);
  }

  // Lane c's results, as the one-at-a-time path returns them.
  law::PairContactLoad result(int c) const { return detail::lane_load(*this, c); }
};

}  // namespace coagflow
