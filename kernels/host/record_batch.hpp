#pragma once
// A batch of the contacts that have records (ContactRecords: those that
// existed at the neighbour list's build, most contacts of a contact-rich
// scene), on a CPU. The pair loop gives each such contact only its indices;
// the flush (RecordedContacts::flush) runs one vector loop in which
// each lane gathers its pair's positions, velocities, masses and springs
// and runs the law (law::pair_contact_load<true>, the whole model).
//
// Why: a ContactBatch is filled one contact at a time, with scalar loads of
// the springs, the separation, the normal and the JKR scales and about
// forty stores per contact, which cost the pair loop more than the law's
// vector loop did; here the lanes do that work (perf/RESULTS.md §8,
// record batches). The lanes compute what the one-at-a-time path
// computes, to the bit (tested).
//
// With normal lubrication, a contact's gap is almost always below the inner
// cut-off eps_in R, where the coefficient no longer depends on it: the
// lanes take that one (RecordedContacts::flush computes it, a
// logarithm having no vector form here), and a contact whose gap is above
// goes one at a time. Scenes with tangential lubrication take ContactBatch.
#include "core/contacts.hpp"
#include "core/math.hpp"
#include "core/vec3.hpp"
#include "kernels/host/contact_batch.hpp"
#include "kernels/laws/interaction_params.hpp"
#include "kernels/laws/pair_contact_law.hpp"

namespace coagflow {

struct RecordBatch {
  static constexpr int kCapacity = ContactBatch::kCapacity;
  int count = 0;
  // Per lane: the pair (lower index a, partner b), a's entry k, b's entry
  // kb, the contact's record.
  int a[kCapacity], b[kCapacity], k[kCapacity], kb[kCapacity], record[kCapacity];
  Real Ra[kCapacity], Rb[kCapacity], rstar[kCapacity];
  Real a0[kCapacity], deltaC[kCapacity], FC[kCapacity];  // JKR scales of the pair
  Real lub_c[kCapacity];  // normal lubrication coefficient at a clamped gap (0 without lubrication)
  // The law's results, and what the stores check.
  Real force[3][kCapacity], torque_a[3][kCapacity], torque_b[3][kCapacity];
  Real spring[kHistoryValues][kCapacity];
  Real stiffness[kCapacity];  // the normal stiffness (law::PairContactLoad::normal_stiffness)
  // implicit-stiff: normal_damping, sliding_link, twisting_link, rolling_link
  Real damping[kCapacity], sliding[kCapacity], twisting[kCapacity], rolling[kCapacity];
  Real overlap[kCapacity], overlap_ratio[kCapacity];  // overlap, and overlap / min(Ra, Rb)
  Real nx[kCapacity], ny[kCapacity], nz[kCapacity];    // the unit normal, for the lubrication links

  bool full() const { return count == kCapacity; }

  void add(int a_, int b_, int k_, int kb_, int record_) {
    const int c = count++;
    a[c] = a_;
    b[c] = b_;
    k[c] = k_;
    kb[c] = kb_;
    record[c] = record_;
  }

  // count rounded up to whole vectors (ContactBatch::kLanes); the extra
  // lanes repeat lane 0's contact (their results are discarded).
  int padded_count() {
    const int padded = (count + ContactBatch::kLanes - 1) / ContactBatch::kLanes * ContactBatch::kLanes;
    for (int c = count; c < padded; ++c) {
      a[c] = a[0];
      b[c] = b[0];
      record[c] = record[0];
    }
    return padded;
  }

  // Lanes [0, padded): the radii, R*, the nominal pair's JKR scales
  // (RecordedContacts::flush fixes the lanes whose R* differs) and no
  // lubrication (RecordedContacts::flush sets it).
  void prepare(int padded, const Real* R, const PairLawParams& pp) {
    const Real a0_ = pp.uniform_jkr.a0, deltaC_ = pp.uniform_jkr.deltaC, FC_ = pp.uniform_jkr.FC;
    COAGFLOW_SIMD_LOOP
    for (int c = 0; c < padded; ++c) {
      const Real Ra_ = R[a[c]], Rb_ = R[b[c]];
      Ra[c] = Ra_;
      Rb[c] = Rb_;
      rstar[c] = law::reduced_radius(Ra_, Rb_);
      a0[c] = a0_; deltaC[c] = deltaC_; FC[c] = FC_;
      lub_c[c] = 0;
    }
  }

  // The law of lane c (called in a vector loop: no branch but selects), its
  // inputs gathered as PairEvaluator::evaluate computes them one contact at
  // a time: x, v, om are n x 3 rows, springs records x kHistoryValues.
  // kNormalLubInForce: the normal lubrication is in the force (explicit
  // steps), a template argument because GCC 12 vectorizes no select on a
  // loop-invariant condition; kImplicitContact likewise (the implicit-stiff
  // integrator's law, law::pair_contact_load).
  template <bool kNormalLubInForce, bool kImplicitContact = false>
  KOKKOS_FORCEINLINE_FUNCTION void solve(int c, const PosReal* x, const Real* v, const Real* om, const Real* mass,
                                         const Real* springs, PosReal L, const PairLawParams& pp, Real dt) {
    const int ia = a[c], ib = b[c];
    // norm() and (1 / u) d written out in scalars: Vec3 locals here kept the
    // loop from vectorizing (omp simd gave each lane's copy a place in memory).
    Real dx, dy, dz;
    Box{L}.delta(x, ia, ib, dx, dy, dz);
    const Real u = math::sqrt(dx * dx + dy * dy + dz * dz);
    const Real inv_u = Real(1) / u;
    const Real Ra_ = Ra[c], Rb_ = Rb[c];
    const Real ov = -(u - Ra_ - Rb_);
    overlap[c] = ov;
    overlap_ratio[c] = ov / math::min(Ra_, Rb_);
    const int h = kHistoryValues * record[c];  // an index, not a pointer: GCC gathers only base[index]
    const law::PairSprings old{Vec3(springs[h], springs[h + 1], springs[h + 2]),
                               Vec3(springs[h + 3], springs[h + 4], springs[h + 5]), springs[h + 6]};
    const law::JkrScales js{a0[c], deltaC[c], FC[c]};
    const Real root = law::jkr_sqrt_x_of_d(ov / js.deltaC);
    const Real n_x = inv_u * dx, n_y = inv_u * dy, n_z = inv_u * dz;
    nx[c] = n_x; ny[c] = n_y; nz[c] = n_z;
    law::PairLubricationTerms lt;
    lt.normal_in_force = kNormalLubInForce;
    lt.c = lub_c[c];
    const law::PairContactLoad F = law::pair_contact_load<true, kImplicitContact>(
        Vec3(n_x, n_y, n_z), ov, Ra_, Rb_, mass[ia], mass[ib], Vec3(v[3 * ia], v[3 * ia + 1], v[3 * ia + 2]),
        Vec3(v[3 * ib], v[3 * ib + 1], v[3 * ib + 2]), Vec3(om[3 * ia], om[3 * ia + 1], om[3 * ia + 2]),
        Vec3(om[3 * ib], om[3 * ib + 1], om[3 * ib + 2]), root, old, lt, pp, js, dt);
    detail::store_lane_load(*this, c, F);
  }

  // Lane c's results, as the one-at-a-time path returns them.
  law::PairContactLoad result(int c) const { return detail::lane_load(*this, c); }
};

}  // namespace coagflow
