#pragma once
// The particle-particle loop: DLVO outside contact, JKR (or Hertz) inside,
// contact damping, sliding/twisting/rolling resistance and lubrication.
//
// Each pair is evaluated once, by its lower index a (in canonical
// orientation: n from a to b), in two kernels without atomics:
//  1. PairEvaluator (kernels/pair_evaluator.hpp), run over the rows by the
//     layout's PairPass: thread a visits the entries of its row with b > a,
//     updates the contact history (in its record or a's table:
//     core/contacts.hpp) and writes the pair's force
//     and torque on a into PairResults at a's entry, and those on b at b's
//     entry for a (NeighborList::mirror), which no other pair writes. In the
//     device layout a thread takes one row; in the host layout 16 rows a
//     call, and runs the laws of their contacts in vector batches
//     (kernels/host/pair_batches.hpp), the same law
//     (kernels/laws/pair_contact_law.hpp) a GPU thread runs one contact at
//     a time.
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
#include "core/layout.hpp"
#include "core/neighbor_list.hpp"
#include "core/particles.hpp"
#include "core/vec3.hpp"
#include "kernels/host/home_shares.hpp"
#include "kernels/laws/interaction_params.hpp"
#include "kernels/pair_evaluator.hpp"
#if COAGFLOW_HOST_LAYOUT_CODE
#include "kernels/host/pair_batches.hpp"
#endif

namespace coagflow {

// The device layout's pass 1: one row a call, its contacts one at a time.
template <>
struct PairPass<DeviceLayout> {
  PairEvaluator e;
  bool batch_contacts = false;  // ignored: this layout has no batches
  int call_count() const { return e.evaluator_count; }
  KOKKOS_FORCEINLINE_FUNCTION void operator()(int call, Real& ov_max, int& ovf) const {
    OneAtATime one;
    e.evaluate_row(e.evaluators(call), one, ov_max, ovf);
  }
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


// Pass 2 set up for one evaluation (links and res as for make_pair_evaluator).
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
// batch_contacts = false: the host layout runs every contact one at a time
// too (tests compare the two).
inline PairForceStats evaluate_pairs(const PairEvaluator& e, bool batch_contacts = true) {
  const PairPass<LayoutTag> pass{e, batch_contacts};
  Real max_ov = 0;
  int overflow = 0;
  parallel_reduce_on_home_shares("coagflow::pair_forces", pass.call_count(), 8, pass, Kokkos::Max<Real>(max_ov),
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
  PairForceStats stats =
      evaluate_pairs(make_pair_evaluator(P, nl, C, ip, dt_history, implicit_lubrication, links, res), batch_contacts);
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
