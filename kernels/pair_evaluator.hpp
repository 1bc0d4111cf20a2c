#pragma once
// Pass 1 of the particle-particle loop, the law of a row: DLVO outside
// contact, JKR (or Hertz) inside, contact damping, sliding/twisting/rolling
// resistance and lubrication, each pair evaluated once, by its lower index
// (kernels/pair_forces.hpp says how the two passes share the work). Every
// backend runs this scalar kernel; the host layout hands its contacts to
// vector batches (kernels/host/pair_batches.hpp) that run the same law
// (kernels/laws/pair_contact_law.hpp) in lanes, to the bit.
#include "core/contacts.hpp"
#include "core/layout.hpp"
#include "core/neighbor_list.hpp"
#include "core/particles.hpp"
#include "core/vec3.hpp"
#include "kernels/laws/interaction_params.hpp"
#include "kernels/laws/jkr.hpp"
#include "kernels/laws/lubrication.hpp"
#include "kernels/laws/pair_contact_law.hpp"
#include "kernels/laws/tangential.hpp"
#include "kernels/laws/vdw.hpp"

namespace coagflow {

// The links of each neighbour entry for the implicit solve (and the
// explicit rate bound): normal lubrication, and with the implicit-stiff
// integrator also dt times the normal stiffness, the normal damping and the
// sliding springs. Both entries of a pair hold the same c, n and
// kappa.
struct LubricationLinks {
  RealView coefficient;  // c (N s/m) per neighbour-list entry; 0 when outside the window
  VecView normal;        // unit normal of the pair, from the lower index to the higher
  // implicit-stiff only (allocated by ensure(entries, true)): the sliding
  // link kappa = s (kT dt + etaT) of a contact (s the share its Coulomb cap
  // keeps: law::sliding_force_implicit; 0: none), on the slip
  // w_t = P_t(v_i - v_j + (a_i W_i + a_j W_j) x n_ij), and the lever arms
  // over the radii, a/R, of the entry's particle [0] and its partner [1];
  // the spin links [twisting, rolling] (s (kQ dt + etaQ) on n.(W_i - W_j),
  // s (kR dt + etaR) on P_t (W_i - W_j), each with its cap's share s;
  // law::ContactLinks).
  RealView sliding;
  Kokkos::View<Real* [2], Kokkos::LayoutRight, MemSpace> arm, spin;
  void ensure(int entries, bool contact_links = false) {
    if (static_cast<int>(coefficient.extent(0)) < entries) {
      coefficient = RealView("coagflow::lub_coefficient", entries);
      normal = VecView("coagflow::lub_normal", entries);
    }
    if (contact_links && static_cast<int>(sliding.extent(0)) < entries) {
      sliding = RealView("coagflow::sliding_link", entries);
      arm = Kokkos::View<Real* [2], Kokkos::LayoutRight, MemSpace>("coagflow::sliding_arm", entries);
      spin = Kokkos::View<Real* [2], Kokkos::LayoutRight, MemSpace>("coagflow::spin_link", entries);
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


// Where PairEvaluator's contacts go: each runs its law at once (every
// backend; the host layout's batches are kernels/host/pair_batches.hpp).
struct OneAtATime {
  static constexpr bool kBatched = false;
};

// Pass 1's law for the rows of the particles with partners above them:
// evaluate_row(a, ...) evaluates the pairs (a, b > a), the contacts one at a
// time (OneAtATime) or, in the host layout, handed to its vector batches
// (kernels/host/pair_batches.hpp). The pass that runs it over the rows is
// the layout's PairPass (kernels/pair_forces.hpp). implicit_lubrication:
// normal lubrication only goes to the links (the implicit solve applies
// it); otherwise it is also in the force.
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
  // The implicit-stiff integrator (docs/integrators.md): dt, so that each
  // link also carries dt times the restoring normal stiffness of its pair's
  // contact or double layer (F(x + dt v) ~ F(x) - k dt n n.(v_a - v_b)),
  // the contact's normal damping and its sliding link (links.sliding);
  // 0 otherwise (the links hold lubrication only).
  Real stiff_dt = 0;
  int evaluator_count = 0;  // rows with a partner above (NeighborList::evaluators)
  ContactStore cs;
  LubricationLinks links;
  PairResults out;

  // Geometry of one entry, computed ahead of its laws (see evaluate_row).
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

  bool use_records = false;  // cs.records were loaded for this list (make_pair_evaluator)

  // The whole model is on (JKR, damping, sliding, twisting, rolling): contacts
  // can take law::pair_contact_load<true>, which vectorizes.
  KOKKOS_INLINE_FUNCTION bool full_model() const {
    return pp.adhesive && pp.damping && pp.sliding && pp.twisting && pp.rolling;
  }

  // The entries of row a with partners above a; their contacts go to
  // `contacts` (OneAtATime, or a host batch: kernels/host/pair_batches.hpp).
  template <class Contacts>
  KOKKOS_FORCEINLINE_FUNCTION void evaluate_row(int a, Contacts& contacts, Real& ov_max, int& ovf) const {
    const int first = offsets(a);
    int k = offsets(a + 1) - 1;  // rows are sorted: partners above a come last
    // A particle without contacts (most, in a dilute scene) needs no slot
    // search per entry; a contact made during this row is with that entry's
    // partner only, so the flag stays right for the others.
    const bool a_has_contacts = cs.any(a);
    const Real Ra = R(a);
    if (!a_has_contacts) {
      // No contact to evaluate (a new one is rare): one entry at a time, the
      // root taken only for a contact that forms; blocks would only add their
      // bookkeeping to pairs that mostly have none.
      for (; k >= first; --k) {
        const int b = nbr(k);
        if (b < a) break;
        evaluate(a, b, k, geometry(a, b), false, contacts, ov_max, ovf);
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
        if (pp.adhesive && !Contacts::kBatched) depth[count] = relative_depth(Ra, R(b), g[count].u);
      }
      if (pp.adhesive && !Contacts::kBatched) {
        // The roots of the block in one loop without branches, which the
        // compiler vectorizes; an entry uses its root only if it is in
        // contact (overlap >= -deltaC, i.e. depth >= -1), where it is the
        // root evaluate() would take, to the bit. (A batch takes the roots
        // of its contacts in its own vector loop.)
        COAGFLOW_SIMD_LOOP
        for (int c = 0; c < count; ++c) root[c] = law::jkr_sqrt_x_of_d(depth[c]);
        for (int c = 0; c < count; ++c) g[c].root = root[c];
      }
      for (int c = 0; c < count; ++c, --k) evaluate(a, nbr(k), k, g[c], a_has_contacts, contacts, ov_max, ovf);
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

  template <class Contacts>
  KOKKOS_FORCEINLINE_FUNCTION void evaluate(int a, int b, int k, const Geometry& g, bool a_has_contacts,
                                            [[maybe_unused]] Contacts& contacts, Real& ov_max, int& ovf) const {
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
    // Without lubrication or stiffness the links stay zero from their allocation: no store.
    if (lub_on || stiff_dt > Real(0)) links.coefficient(k) = links.coefficient(kb) = 0;
    if (stiff_dt > Real(0)) {
      links.sliding(k) = links.sliding(kb) = 0;
      links.spin(k, 0) = links.spin(kb, 0) = links.spin(k, 1) = links.spin(kb, 1) = 0;
    }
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
    if (lub_on && h < law::lub_normal_pair_reach(Ra, Rb, lub)) {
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
      if constexpr (Contacts::kBatched) {  // the root and the law run in the batch's vector loop
        contacts.add(*this, a, k, kb, slot, record, n, overlap, Ra, Rb, mass(a), mass(b), va, vb, oma, omb, js, old, lt);
        return;
      }
      const Real y = pp.adhesive ? (g.root >= 0 ? g.root : law::jkr_sqrt_x_of_d(overlap / js.deltaC)) : Real(0);
      const law::PairContactLoad L = contact_load(n, overlap, Ra, Rb, mass(a), mass(b), va, vb, oma, omb, y, old, lt, js);
      store_contact(a, k, kb, slot, record, L);
      add_contact_links(k, kb, n, L, overlap, Ra, Rb);
      return;
    }

    // No contact: DLVO within its cut-off, lubrication within its window.
    Real Fn = 0;  // normal force on a, positive = repulsive (along -n)
    if (h < pp.dlvo_cutoff_gap) {
      if (pp.hamaker > 0) Fn += law::vdw_pp_force(math::max(h, pp.h0), Ra, Rb, pp.hamaker);
      if (pp.double_layer_on) {
        const Real h_edl = math::max(h, Real(0)), Rstar = law::reduced_radius(Ra, Rb);
        Fn += law::edl_force(h_edl, Rstar, pp.double_layer);
        // The double layer's restoring stiffness (not with Brownian motion:
        // PairLawParams::double_layer_in_solve); van der Waals softens and stays explicit.
        if (stiff_dt > Real(0) && pp.double_layer_in_solve)
          add_stiffness(k, kb, n, law::edl_stiffness(h_edl, Rstar, pp.double_layer));
      }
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

  // One contact's law, one at a time: the instantiation for the model's
  // switches and the integrator.
  KOKKOS_FORCEINLINE_FUNCTION law::PairContactLoad contact_load(const Vec3& n, Real overlap, Real Ra, Real Rb, Real ma,
                                                                Real mb, const Vec3& va, const Vec3& vb,
                                                                const Vec3& oma, const Vec3& omb, Real y,
                                                                const law::PairSprings& old,
                                                                const law::PairLubricationTerms& lt,
                                                                const law::JkrScales& js) const {
    const Real dt = dt_history;
    if (stiff_dt > Real(0))
      return full_model()
                 ? law::pair_contact_load<true, true>(n, overlap, Ra, Rb, ma, mb, va, vb, oma, omb, y, old, lt, pp, js, dt)
                 : law::pair_contact_load<false, true>(n, overlap, Ra, Rb, ma, mb, va, vb, oma, omb, y, old, lt, pp, js,
                                                       dt);
    return full_model()
               ? law::pair_contact_load<true>(n, overlap, Ra, Rb, ma, mb, va, vb, oma, omb, y, old, lt, pp, js, dt)
               : law::pair_contact_load<false>(n, overlap, Ra, Rb, ma, mb, va, vb, oma, omb, y, old, lt, pp, js, dt);
  }

  // The implicit-stiff integrator's share of the links of entries k and kb:
  // dt times the restoring normal stiffness (>= 0, so the system stays SPD)
  // plus a normal damping (>= 0).
  KOKKOS_FORCEINLINE_FUNCTION void add_stiffness(int k, int kb, const Vec3& n, Real stiffness,
                                                 Real damping = 0) const {
    if (!(stiff_dt > Real(0))) return;
    const Real extra = (stiffness > Real(0) ? stiff_dt * stiffness : Real(0)) + damping;
    if (!(extra > Real(0))) return;
    const Real c = links.coefficient(k) + extra;
    links.coefficient(k) = links.coefficient(kb) = c;
    store3(links.normal, k, n);
    store3(links.normal, kb, n);
  }

  // A contact's links under the implicit-stiff integrator (nothing
  // otherwise): its normal stiffness and damping, its spin links, and its
  // sliding link with the two lever arms (law::contact_arm) over the radii.
  KOKKOS_FORCEINLINE_FUNCTION void add_contact_links(int k, int kb, const Vec3& n, const law::PairContactLoad& L,
                                                     Real overlap, Real Ra, Real Rb) const {
    if (!(stiff_dt > Real(0))) return;
    add_stiffness(k, kb, n, L.normal_stiffness, L.normal_damping);
    links.sliding(k) = links.sliding(kb) = L.sliding_link;
    links.spin(k, 0) = links.spin(kb, 0) = L.twisting_link;
    links.spin(k, 1) = links.spin(kb, 1) = L.rolling_link;
    if (L.sliding_link > Real(0)) {
      const Real arm_a = law::contact_arm(Ra, overlap) / Ra, arm_b = law::contact_arm(Rb, overlap) / Rb;
      links.arm(k, 0) = arm_a; links.arm(k, 1) = arm_b;
      links.arm(kb, 0) = arm_b; links.arm(kb, 1) = arm_a;
    }
    if (L.sliding_link > Real(0) || L.twisting_link > Real(0) || L.rolling_link > Real(0)) {
      store3(links.normal, k, n);
      store3(links.normal, kb, n);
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

};
// Pass 1 over the rows, laid out as the layout takes them: a specialization
// per layout tag (core/layout.hpp), PairPass<DeviceLayout> in
// kernels/pair_forces.hpp, PairPass<HostLayout> in
// kernels/host/pair_batches.hpp. Each holds a PairEvaluator `e`, offers
// call_count() calls and operator()(call, max_overlap, overflow).
template <class Layout>
struct PairPass;

// Pass 1 set up for one evaluation (links and res must hold
// nl.total_pairs() entries: LubricationLinks::ensure, PairResults::ensure).
// stiff_dt > 0: the links also take dt times the contacts' and double
// layers' stiffness (PairEvaluator::stiff_dt).
inline PairEvaluator make_pair_evaluator(const Particles& P, const NeighborList& nl, const ContactStore& C,
                                         const InteractionParams& ip, Real dt_history, bool implicit_lubrication,
                                         const LubricationLinks& links, const PairResults& res,
                                         Real stiff_dt = 0) {
  PairEvaluator e;
  e.x = P.x; e.v = P.v; e.om = P.omega; e.R = P.radius; e.mass = P.mass;
  e.offsets = nl.offsets; e.nbr = nl.neighbors; e.mirror = nl.mirror; e.evaluators = nl.evaluators; e.box = nl.box;
  e.evaluator_count = nl.evaluator_count();
  e.pp = ip.pair; e.lub = ip.lub; e.lub_on = ip.lubrication; e.lub_t = ip.lubrication_tangential;
  e.implicit_lubrication = implicit_lubrication;
  e.reach_gap = ip.pair_reach_gap; e.dt_history = dt_history; e.stiff_dt = stiff_dt;
  e.cs = C; e.links = links; e.out = res;
  // Records index the entries of the list they were loaded for; with
  // another list (tests, benchmarks) the slots hold every history.
  e.use_records = C.records.index(nl.offsets, nl.neighbors);
  return e;
}

}  // namespace coagflow
