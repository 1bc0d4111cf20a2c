#pragma once
// The host layout's pass 1 (core/layout.hpp): a thread takes 16 rows a
// call and runs the laws of their contacts in vector batches
// (kernels/host/contact_batch.hpp; those with records,
// kernels/host/record_batch.hpp). Each lane runs the law a device thread
// runs for one contact (kernels/laws/pair_contact_law.hpp), to the bit, and
// the batches store their results where PairEvaluator would.
// Included by kernels/pair_forces.hpp in host-layout builds only.
#include "kernels/host/contact_batch.hpp"
#include "kernels/host/record_batch.hpp"
#include "kernels/pair_evaluator.hpp"

namespace coagflow {

// PairEvaluator's contacts, gathered into a ContactBatch and their laws run
// in one vector loop when it is full or the call ends.
struct BatchedContacts {
  static constexpr bool kBatched = true;
  ContactBatch batch;

  void add(const PairEvaluator& e, int a, int k, int kb, int slot, int record, const Vec3& n, Real overlap, Real Ra,
           Real Rb, Real ma, Real mb, const Vec3& va, const Vec3& vb, const Vec3& oma, const Vec3& omb,
           const law::JkrScales& js, const law::PairSprings& old, const law::PairLubricationTerms& lt) {
    if (batch.count == ContactBatch::kCapacity) flush(e);
    batch.add(a, k, kb, slot, record, n, overlap, Ra, Rb, ma, mb, va, vb, oma, omb, js, old, lt);
  }

  // The batch's contact laws in one vector loop, then their results stored.
  void flush(const PairEvaluator& e) {
    const int lanes = batch.padded_count();
    if (e.stiff_dt > Real(0)) {
      COAGFLOW_SIMD_LOOP
      for (int c = 0; c < lanes; ++c) batch.solve<true>(c, e.pp, e.dt_history);
    } else {
      COAGFLOW_SIMD_LOOP
      for (int c = 0; c < lanes; ++c) batch.solve<false>(c, e.pp, e.dt_history);
    }
    for (int c = 0; c < batch.count; ++c) {
      const law::PairContactLoad L = batch.result(c);
      e.store_contact(batch.a[c], batch.k[c], batch.kb[c], batch.slot[c], batch.record[c], L);
      e.add_contact_links(batch.k[c], batch.kb[c], Vec3(batch.nx[c], batch.ny[c], batch.nz[c]), L, batch.overlap[c],
                          batch.Ra[c], batch.Rb[c]);
    }
    batch.count = 0;
  }
};

// The contacts that have records (without tangential lubrication): only
// their pair and record are gathered; the flush's vector loop loads their
// inputs itself.
struct RecordedContacts {
  RecordBatch batch;

  void add(const PairEvaluator& e, int a, int b, int k, int record, Real& ov_max, int& ovf) {
    if (batch.full()) flush(e, ov_max, ovf);
    batch.add(a, b, k, e.mirror(k), record);
  }

  // The batch's contacts: their laws in one vector loop that gathers their
  // inputs, then their loads stored. A contact that broke (overlap below
  // -deltaC), or whose lubrication gap is above the inner cut-off, goes
  // through PairEvaluator::evaluate instead (its lane is discarded).
  void flush(const PairEvaluator& e, Real& ov_max, int& ovf) {
    if (batch.count == 0) return;
    const int lanes = batch.padded_count();
    batch.prepare(lanes, e.R.data(), e.pp);
    // The coefficient at a clamped gap depends on the radii only: lane 0's,
    // which in a monodisperse scene every lane shares.
    const Real lub_c0 = e.lub_on ? law::lub_normal_pair_coefficient(Real(0), batch.Ra[0], batch.Rb[0], e.lub) : Real(0);
    for (int c = 0; c < batch.count; ++c) {
      if (batch.rstar[c] != e.pp.uniform_rstar) {  // pairs off the nominal R* (polydisperse scenes)
        const law::JkrScales js = e.pp.jkr_scales_for(batch.rstar[c]);
        batch.a0[c] = js.a0; batch.deltaC[c] = js.deltaC; batch.FC[c] = js.FC;
      }
      if (e.lub_on)
        batch.lub_c[c] = batch.Ra[c] == batch.Ra[0] && batch.Rb[c] == batch.Rb[0]
                          ? lub_c0
                          : law::lub_normal_pair_coefficient(Real(0), batch.Ra[c], batch.Rb[c], e.lub);
    }
    const PosReal* const xp = e.x.data();
    const Real *const vp = e.v.data(), *const omp = e.om.data(), *const mp = e.mass.data();
    Real* const sp = e.cs.records.springs.data();
    const PosReal L = e.box.L;
    const Real dt = e.dt_history;
    if (e.lub_on && !e.implicit_lubrication) {
      COAGFLOW_SIMD_LOOP
      for (int c = 0; c < lanes; ++c) batch.solve<true>(c, xp, vp, omp, mp, sp, L, e.pp, dt);
    } else if (e.stiff_dt > Real(0)) {
      COAGFLOW_SIMD_LOOP
      for (int c = 0; c < lanes; ++c) batch.solve<false, true>(c, xp, vp, omp, mp, sp, L, e.pp, dt);
    } else {
      COAGFLOW_SIMD_LOOP
      for (int c = 0; c < lanes; ++c) batch.solve<false>(c, xp, vp, omp, mp, sp, L, e.pp, dt);
    }
    for (int c = 0; c < batch.count; ++c) {
      const int a = batch.a[c], k = batch.k[c], kb = batch.kb[c];
      const bool kept = batch.overlap[c] >= -batch.deltaC[c];
      const bool clamped = !e.lub_on || -batch.overlap[c] <= e.lub.eps_in * math::min(batch.Ra[c], batch.Rb[c]);
      if (!(kept && clamped)) {
        OneAtATime one;
        e.evaluate(a, batch.b[c], k, e.geometry(a, batch.b[c]), true, one, ov_max, ovf);
        continue;
      }
      if (batch.overlap_ratio[c] > ov_max) ov_max = batch.overlap_ratio[c];
      e.out.state(k) = e.out.state(kb) = kPairContact;
      const law::PairContactLoad load = batch.result(c);
      e.store_contact(a, k, kb, -1, batch.record[c], load);
      // The links as PairEvaluator::evaluate sets them (lub_c is 0 without lubrication).
      const Vec3 n(batch.nx[c], batch.ny[c], batch.nz[c]);
      if (e.lub_on || e.stiff_dt > Real(0)) {
        e.links.coefficient(k) = e.links.coefficient(kb) = batch.lub_c[c];
        store3(e.links.normal, k, n);
        store3(e.links.normal, kb, n);
      }
      e.add_contact_links(k, kb, n, load, batch.overlap[c], batch.Ra[c], batch.Rb[c]);
    }
    batch.count = 0;
  }
};

template <>
struct PairPass<HostLayout> {
  PairEvaluator e;
  bool batch_contacts = true;  // the full model's contacts in vector batches (tests turn it off)

  // Rows whose contacts share batches: sixteen rows of a contact-rich scene
  // (about 45 contacts) share a flush's fixed costs where eight did: 5-6 %
  // of a cubic-block step (perf/RESULTS.md §8, 16 rows a call).
  static constexpr int kRowsPerCall = 16;
  int call_count() const { return (e.evaluator_count + kRowsPerCall - 1) / kRowsPerCall; }

  void operator()(int call, Real& ov_max, int& ovf) const {
    const int r0 = call * kRowsPerCall, r1 = math::min(r0 + kRowsPerCall, e.evaluator_count);
    // Only in double: GCC 12 does not vectorize the float law (the mixed and
    // float builds run it one contact at a time, which is then faster).
    if (!(batch_contacts && e.full_model() && sizeof(Real) == 8)) {
      OneAtATime one;
      for (int r = r0; r < r1; ++r) e.evaluate_row(e.evaluators(r), one, ov_max, ovf);
      return;
    }
    BatchedContacts contacts;
    // Without tangential lubrication the contacts with records go to a
    // RecordBatch.
    if (!(e.use_records && !e.lub_t)) {
      for (int r = r0; r < r1; ++r) e.evaluate_row(e.evaluators(r), contacts, ov_max, ovf);
      contacts.flush(e);
      return;
    }
    RecordedContacts recorded;
    for (int r = r0; r < r1; ++r) {
      const int a = e.evaluators(r);
      if (e.cs.any(a)) record_row(a, contacts, recorded, ov_max, ovf);
      else e.evaluate_row(a, contacts, ov_max, ovf);
    }
    contacts.flush(e);
    recorded.flush(e, ov_max, ovf);
  }

  // Row a, which has contacts: those with records go to `recorded`, the
  // other entries through PairEvaluator::evaluate (in the same descending
  // order as evaluate_row: slots are taken in that order).
  void record_row(int a, BatchedContacts& contacts, RecordedContacts& recorded, Real& ov_max, int& ovf) const {
    for (int k = e.offsets(a + 1) - 1; k >= e.offsets(a); --k) {
      const int b = e.nbr(k);
      if (b < a) break;
      const int record = e.cs.records.of_entry(k);
      if (record < 0) e.evaluate(a, b, k, e.geometry(a, b), true, contacts, ov_max, ovf);
      else recorded.add(e, a, b, k, record, ov_max, ovf);
    }
  }
};

}  // namespace coagflow
