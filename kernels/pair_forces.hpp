#pragma once
// The particle-particle loop: DLVO outside contact, JKR (or Hertz) inside,
// contact damping, sliding/twisting/rolling resistance and lubrication.
//
// Each pair is evaluated once, by its lower index a (in canonical
// orientation: n from a to b), in two kernels without atomics:
//  1. PairEvaluator: thread a visits the entries of its row with b > a,
//     updates the contact history (in its record or a's table:
//     core/contacts.hpp) and writes the pair's force
//     and torque on a into PairResults at a's entry, and those on b at b's
//     entry for a (NeighborList::mirror), which no other pair writes. On a CPU
//     a thread takes 16 rows a call and runs the laws of their contacts in
//     vector batches (kernels/host/contact_batch.hpp; those with records,
//     kernels/host/record_batch.hpp), the same law (kernels/laws/pair_contact_law.hpp)
//     a GPU thread runs one contact at a time.
//  2. PairGather (called per particle, e.g. from the stepper's fused force
//     kernel): thread i sums its own row's entries in row order, one stream
//     of loads, and takes or frees its slot for a partner below it when
//     their contact forms or breaks (the history itself stays in the
//     partner's table: core/contacts.hpp).
// The summation order is the row order, whatever the thread layout, so
// results are bit-identical on every thread count and in both layouts
// (core/layout.hpp; another backend's maths library may round otherwise:
// docs/determinism.md); Newton's
// third law holds exactly (b receives the negated force of a); each thread
// writes only its own particle's slots. Evaluating each pair once halves the
// contact-law work against evaluating it from both sides (perf/RESULTS.md §8).
#include "core/contacts.hpp"
#include "kernels/host/home_shares.hpp"
#include "core/layout.hpp"
#include "core/neighbor_list.hpp"
#include "core/particles.hpp"
#include "core/vec3.hpp"
#include "kernels/host/contact_batch.hpp"
#include "kernels/laws/interaction_params.hpp"
#include "kernels/laws/jkr.hpp"
#include "kernels/laws/lubrication.hpp"
#include "kernels/laws/pair_contact_law.hpp"
#include "kernels/host/record_batch.hpp"
#include "kernels/laws/tangential.hpp"
#include "kernels/laws/vdw.hpp"

namespace coagflow {

// Normal lubrication of each neighbour entry, for the implicit solve and the
// explicit rate bound. Both entries of a pair hold the same c and n.
struct LubricationLinks {
  RealView coefficient;  // c (N s/m) per neighbour-list entry; 0 when outside the window
  VecView normal;        // unit normal of the pair (either sign)
  void ensure(int entries) {
    if (static_cast<int>(coefficient.extent(0)) < entries) {
      coefficient = RealView("coagflow::lub_coefficient", entries);
      normal = VecView("coagflow::lub_normal", entries);
    }
  }
};

// What pass 1 leaves for pass 2, per neighbour-list entry (both entries of
// a pair): the force and torque on the row's particle. Pass 1 writes b's
// share at b's entry, so that the gather reads its own row as one stream
// instead of chasing the mirror index, and two vectors an entry do where
// a's force and both torques took three (perf/RESULTS.md §8, both
// entries of a pair).
struct PairResults {
  VecView force;   // force on the row's particle (the partner's entry holds the negative)
  VecView torque;  // torque on the row's particle
  // kPairNoForce: beyond reach; kPairNoContact: a force without a contact;
  // kPairBroken: as kPairNoContact, and the contact broke this step;
  // kPairContact: a contact (its history is in its record or the lower
  // index's table: ContactRecords);
  // kPairFormed: as kPairContact, and the contact formed this step. The same
  // value in both entries.
  IntView state;
  void ensure(int entries) {
    if (static_cast<int>(state.extent(0)) < entries) {
      force = VecView("coagflow::pair_force", entries);
      torque = VecView("coagflow::pair_torque", entries);
      state = IntView("coagflow::pair_state", entries);
    }
  }
};

inline constexpr int kPairBroken = -3;
inline constexpr int kPairNoForce = -2;
inline constexpr int kPairNoContact = -1;
inline constexpr int kPairContact = 0;  // and every state above: a contact
inline constexpr int kPairFormed = 1;

struct PairForceStats {
  Real max_overlap_ratio = 0;  // max overlap / min radius over pairs
  int overflow = 0;            // a particle ran out of contact slots
};

// Pass 1 as a functor: operator()(a, max_overlap, overflow) evaluates the
// pairs (a, b > a). implicit_lubrication: normal lubrication only goes to the
// links (the implicit solve applies it); otherwise it is also in the force.
struct PairEvaluator {
  PosView x;
  VecView v, om;
  RealView R, mass;
  Kokkos::View<int*, MemSpace> offsets, nbr, mirror, evaluators;
  Box box;
  PairLawParams pp;
  law::LubricationParams lub;
  bool lub_on = true, lub_t = false, implicit_lubrication = true;
  Real reach_gap = 0, dt_history = 0;
  int evaluator_count = 0;  // the range of operator()
  ContactStore cs;
  LubricationLinks links;
  PairResults out;

  // Geometry of one entry, computed ahead of its laws (see operator()).
  // Plain values, no Vec3: its zeroing default constructor cleared every
  // row's whole block of them, about 6 % of a contact-rich pair pass.
  struct Geometry {
    Real dx, dy, dz;  // d, from a to b (minimum image)
    Real u;           // |d|
    Real root;        // JKR root sqrt(a/a0) of the entry's overlap, used if it is
                      // in contact; < 0: not taken (evaluate takes it if needed)
    KOKKOS_FORCEINLINE_FUNCTION Vec3 d() const { return Vec3(dx, dy, dz); }
  };
  // Entries per block: in the host layout (core/layout.hpp) the geometry and
  // JKR roots of a block are computed first, the roots in one vector loop,
  // which also overlaps their long chains of divisions and roots (about half
  // of a contact's latency); in the device layout a thread takes one entry
  // at a time.
  static constexpr int kBlock = kHostLayout ? 16 : 1;

  // Rows whose contacts share batches: 16 a call in the host layout, one
  // (a thread each) in the device layout. Sixteen rows of a contact-rich
  // scene (about 45 contacts) share a flush's fixed costs where eight did:
  // 5-6 % of a cubic-block step (perf/RESULTS.md §8, 16 rows a call).
  // kHostLayout, not __CUDA_ARCH__: call_count() runs on the host and
  // operator() on the device, and the two must agree on it.
  static constexpr int kRowsPerCall = kHostLayout ? 16 : 1;
  bool batch_contacts = true;  // host: the full model's contacts in vector batches (tests turn it off)
  bool use_records = false;     // cs.records were loaded for this list (make_pair_evaluator)

  // Calls for the whole evaluator list: operator()(call) takes its rows
  // kRowsPerCall * call, ... (the rows of particles with a partner above).
  int call_count() const { return (evaluator_count + kRowsPerCall - 1) / kRowsPerCall; }

  KOKKOS_FORCEINLINE_FUNCTION void operator()(int call, Real& ov_max, int& ovf) const {
    const int e0 = call * kRowsPerCall, e1 = math::min(e0 + kRowsPerCall, evaluator_count);
#if COAGFLOW_HOST_LAYOUT_CODE
    if constexpr (kHostLayout) {
      ContactBatch batch;
      // Only in double: GCC 12 does not vectorize the float law (the mixed and
      // float builds run it one contact at a time, which is then faster).
      ContactBatch* const to_batch = batch_contacts && full_model() && sizeof(Real) == 8 ? &batch : nullptr;
      // Without tangential lubrication the contacts with records go to a
      // RecordBatch (kernels/host/record_batch.hpp).
      RecordBatch records;
      RecordBatch* const to_records = to_batch && use_records && !lub_t ? &records : nullptr;
      for (int e = e0; e < e1; ++e) evaluate_row(evaluators(e), to_batch, ov_max, ovf, to_records);
      if (to_batch) flush(batch);
      if (to_records) flush_records(records, ov_max, ovf);
      return;
    }
#endif
    for (int e = e0; e < e1; ++e) evaluate_row(evaluators(e), nullptr, ov_max, ovf);
  }

  // The whole model is on (JKR, damping, sliding, twisting, rolling): contacts
  // can take law::pair_contact_load<true>, which vectorizes.
  KOKKOS_INLINE_FUNCTION bool full_model() const {
    return pp.adhesive && pp.damping && pp.sliding && pp.twisting && pp.rolling;
  }

  // The entries of row a with partners above a.
  // records: where the contacts with records go (on a CPU, without
  // tangential lubrication), else nullptr. (Both are the host layout's: the
  // device layout passes nullptr and compiles no use of them.)
  KOKKOS_FORCEINLINE_FUNCTION void evaluate_row(int a, [[maybe_unused]] ContactBatch* batch, Real& ov_max, int& ovf,
                                                [[maybe_unused]] RecordBatch* records = nullptr) const {
    const int first = offsets(a);
    int k = offsets(a + 1) - 1;  // rows are sorted: partners above a come last
    // A particle without contacts (most, in a dilute scene) needs no slot
    // search per entry; a contact made during this row is with that entry's
    // partner only, so the flag stays right for the others.
    const bool a_has_contacts = cs.any(a);
#if COAGFLOW_HOST_LAYOUT_CODE
    if (records && a_has_contacts) {
      for (; k >= first; --k) {
        const int b = nbr(k);
        if (b < a) break;
        const int record = cs.records.of_entry(k);
        if (record < 0) {
          evaluate(a, b, k, geometry(a, b), true, batch, ov_max, ovf);
          continue;
        }
        if (records->full()) flush_records(*records, ov_max, ovf);
        records->add(a, b, k, mirror(k), record);
      }
      return;
    }
#endif
    const Real Ra = R(a);
    if (!a_has_contacts) {
      // No contact to evaluate (a new one is rare): one entry at a time, the
      // root taken only for a contact that forms; blocks would only add their
      // bookkeeping to pairs that mostly have none.
      for (; k >= first; --k) {
        const int b = nbr(k);
        if (b < a) break;
        evaluate(a, b, k, geometry(a, b), false, batch, ov_max, ovf);
      }
      return;
    }
    Geometry g[kBlock];
    Real depth[kBlock], root[kBlock];  // overlap / deltaC and its JKR root, per entry
    // Entries k, k-1, ... with partners above a, a block at a time, in the
    // same (descending) order as one at a time: slots are taken in that order.
    while (k >= first && nbr(k) > a) {
      int count = 0;
      for (; count < kBlock && k - count >= first; ++count) {
        const int b = nbr(k - count);
        if (b < a) break;
        g[count] = geometry(a, b);
        if (pp.adhesive && !batch) depth[count] = relative_depth(Ra, R(b), g[count].u);
      }
      if (pp.adhesive && !batch) {
        // The roots of the block in one loop without branches, which the
        // compiler vectorizes; an entry uses its root only if it is in
        // contact (overlap >= -deltaC, i.e. depth >= -1), where it is the
        // root evaluate() would take, to the bit. (A batch takes the roots
        // of its contacts in its own vector loop.)
        COAGFLOW_SIMD_LOOP
        for (int c = 0; c < count; ++c) root[c] = law::jkr_sqrt_x_of_d(depth[c]);
        for (int c = 0; c < count; ++c) g[c].root = root[c];
      }
      for (int c = 0; c < count; ++c, --k) evaluate(a, nbr(k), k, g[c], a_has_contacts, batch, ov_max, ovf);
    }
  }

  // Separation of an entry; root = -1: evaluate() takes the JKR root itself
  // if a contact forms.
  KOKKOS_FORCEINLINE_FUNCTION Geometry geometry(int a, int b) const {
    Geometry g;
    box.delta(x, a, b, g.dx, g.dy, g.dz);
    g.u = norm(g.d());
    g.root = -1;
    return g;
  }

  // overlap / deltaC of a pair at centre distance u (adhesive scenes).
  KOKKOS_FORCEINLINE_FUNCTION Real relative_depth(Real Ra, Real Rb, Real u) const {
    const Real overlap = -(u - Ra - Rb);
    return overlap / pp.jkr_scales_for(law::reduced_radius(Ra, Rb)).deltaC;
  }

  KOKKOS_FORCEINLINE_FUNCTION void evaluate(int a, int b, int k, const Geometry& g, bool a_has_contacts,
                                            [[maybe_unused]] ContactBatch* batch, Real& ov_max, int& ovf) const {
    const Vec3 d = g.d();
    const Real u = g.u;
    const Real Ra = R(a), Rb = R(b);
    const Real h = u - Ra - Rb;
    // A contact's history is in its record if the contact existed at the
    // list's build, else in a's slot (ContactRecords). A record stands for a
    // contact of the tables, so a's slot is only looked up without one, or
    // to free it when the contact breaks.
    int record = a_has_contacts && use_records ? cs.records.of_entry(k) : -1;
    int slot = record < 0 && a_has_contacts ? cs.find(a, b) : -1;
    const bool had_contact = record >= 0 || slot >= 0;
    const int kb = mirror(k);  // b's entry for a
    // Without lubrication the links stay zero from their allocation: no store.
    if (lub_on) links.coefficient(k) = links.coefficient(kb) = 0;
    if (!had_contact && h > reach_gap) {
      out.state(k) = out.state(kb) = kPairNoForce;
      return;
    }
    const Vec3 n = (Real(1) / u) * d;
    const Real overlap = -h;
    const Vec3 va = load3(v, a), vb = load3(v, b), oma = load3(om, a), omb = load3(om, b);
    const Real Rmin = math::min(Ra, Rb);
    if (overlap / Rmin > ov_max) ov_max = overlap / Rmin;

    // Contact state: JKR hysteresis (form at overlap >= 0, break below
    // -deltaC), or Hertz contact while overlapping without adhesion.
    law::JkrScales js{0, 0, 0};
    if (pp.adhesive) js = pp.jkr_scales_for(law::reduced_radius(Ra, Rb));
    bool contact = had_contact;
    if (pp.adhesive) {
      if (!contact && overlap >= 0) contact = true;
      else if (contact && overlap < -js.deltaC) contact = false;
    } else {
      contact = overlap > 0;
    }
    if (contact && !had_contact) {  // new contact: take a free slot, springs start at zero
      slot = cs.find(a, -1);
      if (slot < 0) {
        ovf = 1;
        contact = false;
      } else {
        cs.reset_slot(a, slot, b);
      }
    } else if (!contact && had_contact) {  // broken: clear the history
      if (record >= 0) {
        slot = cs.find(a, b);
        cs.records.of_entry(k) = record = -1;  // a contact formed again starts in a slot
      }
      if (slot >= 0) cs.reset_slot(a, slot, -1);
      slot = -1;
    }
    out.state(k) = out.state(kb) =
        contact ? (had_contact ? kPairContact : kPairFormed) : (had_contact ? kPairBroken : kPairNoContact);

    law::PairLubricationTerms lt;
    if (lub_on && h < lub.eps_out * Rmin) {
      const Real c = law::lub_normal_pair_coefficient(h, Ra, Rb, lub);
      links.coefficient(k) = links.coefficient(kb) = c;
      store3(links.normal, k, n);
      store3(links.normal, kb, n);
      lt.normal_in_force = !implicit_lubrication;
      lt.c = c;
      if (lub_t) {  // docs/physics.md §5: on w with arms R_a, R_b, torques R_a n x F on a, R_b n x F on b
        const Vec3 w_lub = law::contact_velocity_pair(va, vb, oma, omb, Ra, Rb, n);
        lt.tangential = (-law::lub_tangential_pair_coefficient(h, Ra, Rb, lub)) * law::tangential_part(w_lub, n);
      }
    }

    if (contact) {
      const law::PairSprings old = springs(a, slot, record);
#if COAGFLOW_HOST_LAYOUT_CODE
      if (batch) {  // the root and the law run in the batch's vector loop (flush)
        if (batch->count == ContactBatch::kCapacity) flush(*batch);
        batch->add(a, k, kb, slot, record, n, overlap, Ra, Rb, mass(a), mass(b), va, vb, oma, omb, js, old, lt);
        return;
      }
#endif
      const Real y = pp.adhesive ? (g.root >= 0 ? g.root : law::jkr_sqrt_x_of_d(overlap / js.deltaC)) : Real(0);
      const law::PairContactLoad L =
          full_model() ? law::pair_contact_load<true>(n, overlap, Ra, Rb, mass(a), mass(b), va, vb, oma, omb, y, old,
                                                      lt, pp, js, dt_history)
                       : law::pair_contact_load<false>(n, overlap, Ra, Rb, mass(a), mass(b), va, vb, oma, omb, y, old,
                                                       lt, pp, js, dt_history);
      store_contact(a, k, kb, slot, record, L);
      return;
    }

    // No contact: DLVO within its cut-off, lubrication within its window.
    Real Fn = 0;  // normal force on a, positive = repulsive (along -n)
    if (h < pp.dlvo_cutoff_gap) {
      if (pp.hamaker > 0) Fn += law::vdw_pp_force(math::max(h, pp.h0), Ra, Rb, pp.hamaker);
      if (pp.double_layer_on) Fn += law::edl_force(math::max(h, Real(0)), law::reduced_radius(Ra, Rb), pp.double_layer);
    }
    if (lt.normal_in_force) {
      const Real wn = dot(law::contact_velocity_pair(va, vb, oma, omb, law::contact_arm(Ra, overlap),
                                                     law::contact_arm(Rb, overlap), n), n);
      Fn += lt.c * wn;
    }
    // Without tangential lubrication the torques are zero: they are not
    // stored (PairGather knows), which halves the memory traffic of the
    // DLVO-only pairs that dominate dilute scenes.
    const Vec3 F = (-Fn) * n + lt.tangential;
    store3(out.force, k, F);
    store3(out.force, kb, -F);
    if (lub_t) {
      store3(out.torque, k, Ra * cross(n, lt.tangential));
      store3(out.torque, kb, Rb * cross(n, lt.tangential));
    }
  }

  // A contact's springs: its record (record >= 0) or a's slot.
  KOKKOS_FORCEINLINE_FUNCTION law::PairSprings springs(int a, int slot, int record) const {
    if (record >= 0) {
      const Real* h = &cs.records.springs(record, 0);
      return law::PairSprings{Vec3(h[0], h[1], h[2]), Vec3(h[3], h[4], h[5]), h[6]};
    }
    return law::PairSprings{Vec3(cs.slide(a, slot, 0), cs.slide(a, slot, 1), cs.slide(a, slot, 2)),
                            Vec3(cs.roll(a, slot, 0), cs.roll(a, slot, 1), cs.roll(a, slot, 2)), cs.twist(a, slot)};
  }

  // A contact's results at a's entry k and b's entry kb, its springs in its
  // record or a's slot.
  KOKKOS_FORCEINLINE_FUNCTION void store_contact(int a, int k, int kb, int slot, int record,
                                                 const law::PairContactLoad& L) const {
    store3(out.force, k, L.force_a);
    store3(out.torque, k, L.torque_a);
    store3(out.force, kb, -L.force_a);
    store3(out.torque, kb, L.torque_b);
    if (record >= 0) {
      Real* h = &cs.records.springs(record, 0);
      for (int c = 0; c < 3; ++c) {
        h[c] = L.springs.slide[c];
        h[3 + c] = L.springs.roll[c];
      }
      h[6] = L.springs.twist;
      return;
    }
    for (int c = 0; c < 3; ++c) {
      cs.slide(a, slot, c) = L.springs.slide[c];
      cs.roll(a, slot, c) = L.springs.roll[c];
    }
    cs.twist(a, slot) = L.springs.twist;
  }

#if COAGFLOW_HOST_LAYOUT_CODE
  // The batch's contact laws in one vector loop, then their results stored.
  void flush(ContactBatch& B) const {
    const int lanes = B.padded_count();
    COAGFLOW_SIMD_LOOP
    for (int c = 0; c < lanes; ++c) B.solve(c, pp, dt_history);
    for (int c = 0; c < B.count; ++c) store_contact(B.a[c], B.k[c], B.kb[c], B.slot[c], B.record[c], B.result(c));
    B.count = 0;
  }

  // The record batch's contacts: their laws in one vector loop that
  // gathers their inputs, then their loads stored. A contact that broke
  // (overlap below -deltaC), or whose lubrication gap is above the inner
  // cut-off, goes through evaluate() instead (its lane is discarded).
  void flush_records(RecordBatch& RB, Real& ov_max, int& ovf) const {
    if (RB.count == 0) return;
    const int lanes = RB.padded_count();
    RB.prepare(lanes, R.data(), pp);
    // The coefficient at a clamped gap depends on the radii only: lane 0's,
    // which in a monodisperse scene every lane shares.
    const Real lub_c0 = lub_on ? law::lub_normal_pair_coefficient(Real(0), RB.Ra[0], RB.Rb[0], lub) : Real(0);
    for (int c = 0; c < RB.count; ++c) {
      if (RB.rstar[c] != pp.uniform_rstar) {  // pairs off the nominal R* (polydisperse scenes)
        const law::JkrScales js = pp.jkr_scales_for(RB.rstar[c]);
        RB.a0[c] = js.a0; RB.deltaC[c] = js.deltaC; RB.FC[c] = js.FC;
      }
      if (lub_on)
        RB.lub_c[c] = RB.Ra[c] == RB.Ra[0] && RB.Rb[c] == RB.Rb[0]
                          ? lub_c0
                          : law::lub_normal_pair_coefficient(Real(0), RB.Ra[c], RB.Rb[c], lub);
    }
    const PosReal* const xp = x.data();
    const Real *const vp = v.data(), *const omp = om.data(), *const mp = mass.data();
    Real* const sp = cs.records.springs.data();
    const PosReal L = box.L;
    const Real dt = dt_history;
    if (lub_on && !implicit_lubrication) {
      COAGFLOW_SIMD_LOOP
      for (int c = 0; c < lanes; ++c) RB.solve<true>(c, xp, vp, omp, mp, sp, L, pp, dt);
    } else {
      COAGFLOW_SIMD_LOOP
      for (int c = 0; c < lanes; ++c) RB.solve<false>(c, xp, vp, omp, mp, sp, L, pp, dt);
    }
    for (int c = 0; c < RB.count; ++c) {
      const int a = RB.a[c], k = RB.k[c], kb = RB.kb[c];
      const bool kept = RB.overlap[c] >= -RB.deltaC[c];
      const bool clamped = !lub_on || -RB.overlap[c] <= lub.eps_in * math::min(RB.Ra[c], RB.Rb[c]);
      if (!(kept && clamped)) {
        evaluate(a, RB.b[c], k, geometry(a, RB.b[c]), true, nullptr, ov_max, ovf);
        continue;
      }
      if (RB.overlap_ratio[c] > ov_max) ov_max = RB.overlap_ratio[c];
      out.state(k) = out.state(kb) = kPairContact;
      store_contact(a, k, kb, -1, RB.record[c], RB.result(c));
      if (lub_on) {
        links.coefficient(k) = links.coefficient(kb) = RB.lub_c[c];
        const Vec3 n(RB.nx[c], RB.ny[c], RB.nz[c]);
        store3(links.normal, k, n);
        store3(links.normal, kb, n);
      }
    }
    RB.count = 0;
  }
#endif
};

// Pass 2, per particle: the pair force and torque on i, summed over its row,
// and i's slots for the partners below it kept in step with theirs (taken
// when the contact forms, freed when it breaks).
struct PairGather {
  Kokkos::View<int*, MemSpace> offsets, nbr;
  ContactStore cs;
  LubricationLinks links;
  PairResults res;
  bool torques_without_contact = false;  // tangential lubrication is on
  bool links_on = true;                  // lubrication is on (else the links stay zero)

  struct Sum {
    Vec3 force, torque;
    Real link_coefficients = 0;  // sum of the row's lubrication coefficients
    bool overflow = false;
    bool any = false;            // some entry carried a force (else force and torque are zero)
  };

  KOKKOS_FORCEINLINE_FUNCTION Sum operator()(int i) const {
    // The sums in local scalars: summed into the Sum, whose address
    // keep_slot takes, they went through memory at every entry (a chain of
    // store-to-load latencies, about a third of a contact-rich gather).
    Real fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0, links_sum = 0;
    bool any = false, overflow = false;
    for (int k = offsets(i); k < offsets(i + 1); ++k) {
      const int state = res.state(k);
      // Both tables hold a pair's contact together: only a contact that
      // formed or broke this step changes i's slots (for a partner below i).
      if (state == kPairFormed || state == kPairBroken) {
        const int j = nbr(k);
        if (j < i) overflow |= keep_slot(i, j, state);
      }
      if (state == kPairNoForce) continue;
      any = true;
      const Real* const f = row3(res.force, k);
      fx += f[0]; fy += f[1]; fz += f[2];
      if (state >= kPairContact || torques_without_contact) {
        const Real* const t = row3(res.torque, k);
        tx += t[0]; ty += t[1]; tz += t[2];
      }
      if (links_on) links_sum += links.coefficient(k);
    }
    Sum s;
    s.force = Vec3(fx, fy, fz);
    s.torque = Vec3(tx, ty, tz);
    s.link_coefficients = links_sum;
    s.any = any;
    s.overflow = overflow;
    return s;
  }

  // No entry of the rows of i0 .. i1 - 1 carries a force or a contact
  // (operator() would sum nothing and keep no slot for any of them). Their
  // rows are one run of entries; in a contact-rich scene the first decides.
  KOKKOS_FORCEINLINE_FUNCTION bool quiet(int i0, int i1) const {
    const int* const state = res.state.data();
    for (int k = offsets(i0), k1 = offsets(i1); k < k1; ++k)
      if (state[k] != kPairNoForce) return false;
    return true;
  }

  // A contact with j < i: a new one takes a slot in i's table too, a broken
  // one frees it. Returns whether i ran out of slots.
  KOKKOS_FORCEINLINE_FUNCTION bool keep_slot(int i, int j, int state) const {
    if (state == kPairFormed) {
      if (cs.find(i, j) < 0) {
        const int own = cs.find(i, -1);
        if (own < 0) return true;
        cs.partner(i, own) = j;
      }
    } else {
      const int own = cs.find(i, j);
      if (own >= 0) cs.reset_slot(i, own, -1);
    }
    return false;
  }
};

// The two passes set up for one evaluation (links and res must hold
// nl.total_pairs() entries: LubricationLinks::ensure, PairResults::ensure).
inline PairEvaluator make_pair_evaluator(const Particles& P, const NeighborList& nl, const ContactStore& C,
                                         const InteractionParams& ip, Real dt_history, bool implicit_lubrication,
                                         const LubricationLinks& links, const PairResults& res) {
  PairEvaluator e;
  e.x = P.x; e.v = P.v; e.om = P.omega; e.R = P.radius; e.mass = P.mass;
  e.offsets = nl.offsets; e.nbr = nl.neighbors; e.mirror = nl.mirror; e.evaluators = nl.evaluators; e.box = nl.box;
  e.evaluator_count = nl.evaluator_count();
  e.pp = ip.pair; e.lub = ip.lub; e.lub_on = ip.lubrication; e.lub_t = ip.lubrication_tangential;
  e.implicit_lubrication = implicit_lubrication;
  e.reach_gap = ip.pair_reach_gap; e.dt_history = dt_history;
  e.cs = C; e.links = links; e.out = res;
  // Records index the entries of the list they were loaded for; with
  // another list (tests, benchmarks) the slots hold every history.
  e.use_records = C.records.index(nl.offsets, nl.neighbors);
  return e;
}
inline PairGather make_pair_gather(const NeighborList& nl, const ContactStore& C, const InteractionParams& ip,
                                   const LubricationLinks& links, const PairResults& res) {
  return PairGather{nl.offsets, nl.neighbors, C, links, res, ip.lubrication && ip.lubrication_tangential,
                    ip.lubrication};
}

// Pass 1 over the particles with a partner above them. Rows differ in work
// (contacts cost several times a pair out of reach), so threads take chunks
// of 8 calls (128 rows), from their home shares first (kernels/host/home_shares.hpp). The
// reductions are maxima, the same in any order, and each call writes only
// its own pairs' entries.
inline PairForceStats evaluate_pairs(const PairEvaluator& e) {
  Real max_ov = 0;
  int overflow = 0;
  parallel_reduce_on_home_shares("coagflow::pair_forces", e.call_count(), 8, e, Kokkos::Max<Real>(max_ov),
                                 Kokkos::Max<int>(overflow));
  PairForceStats stats;
  stats.max_overlap_ratio = math::max(max_ov, Real(0));
  stats.overflow = overflow > 0 ? 1 : 0;  // the Max reducer starts from the lowest int
  return stats;
}

// Both passes, adding the pair forces and torques into P.force / P.torque
// and updating contact histories with step dt_history (0 = evaluate without
// advancing springs). implicit_lubrication: normal lubrication goes to
// `links` only. The stepper fuses pass 2 with its other per-particle work;
// this stand-alone form serves tests and benchmarks.
inline PairForceStats compute_pair_forces(const Particles& P, const NeighborList& nl, const ContactStore& C,
                                          const InteractionParams& ip, Real dt_history, bool implicit_lubrication,
                                          LubricationLinks links, PairResults res = PairResults{},
                                          bool batch_contacts = true) {
  links.ensure(nl.total_pairs());  // a no-op when the caller's links are large enough
  res.ensure(nl.total_pairs());
  PairEvaluator evaluator = make_pair_evaluator(P, nl, C, ip, dt_history, implicit_lubrication, links, res);
  evaluator.batch_contacts = batch_contacts;
  PairForceStats stats = evaluate_pairs(evaluator);
  const PairGather gather = make_pair_gather(nl, C, ip, links, res);
  auto F = P.force;
  auto T = P.torque;
  int overflow = 0;
  Kokkos::parallel_reduce(
      "coagflow::pair_gather", Kokkos::RangePolicy<ExecSpace>(0, P.n),
      KOKKOS_LAMBDA(int i, int& ovf) {
        const PairGather::Sum s = gather(i);
        F(i, 0) += s.force.x; F(i, 1) += s.force.y; F(i, 2) += s.force.z;
        T(i, 0) += s.torque.x; T(i, 1) += s.torque.y; T(i, 2) += s.torque.z;
        if (s.overflow) ovf = 1;
      },
      Kokkos::Max<int>(overflow));
  if (overflow > 0) stats.overflow = 1;
  return stats;
}

}  // namespace coagflow
