#pragma once
// Bonds for a prepared aggregate read from a positions file: pairs that
// touch (surface gap below the JKR break distance deltaC) start in contact,
// with relaxed springs, and so do particles touching the adhesive lower wall
// (gap below the wall's deltaC). Each particle fills only its own slots.
#include "core/contacts.hpp"
#include "core/neighbor_list.hpp"
#include "core/particles.hpp"
#include "core/vec3.hpp"
#include "kernels/laws/interaction_params.hpp"
#include "kernels/laws/jkr.hpp"

namespace coagflow {

// Returns the number of bonds formed.
inline int seed_contacts(const Particles& P, const NeighborList& nl, ContactStore& C, const InteractionParams& ip) {
  auto x = P.x;
  auto R = P.radius;
  auto offsets = nl.offsets;
  auto nbr = nl.neighbors;
  const Box box = nl.box;
  const ContactStore cs = C;
  const PairLawParams pp = ip.pair;
  int bonds = 0;
  Kokkos::parallel_reduce(
      "coagflow::seed_contacts", Kokkos::RangePolicy<ExecSpace>(0, P.n),
      KOKKOS_LAMBDA(int i, int& count) {
        for (int k = offsets(i); k < offsets(i + 1); ++k) {
          const int j = nbr(k);
          Real dx, dy, dz;
          box.delta(x, i, j, dx, dy, dz);
          const Real h = math::sqrt(dx * dx + dy * dy + dz * dz) - R(i) - R(j);
          const Real Rstar = R(i) * R(j) / (R(i) + R(j));
          const Real reach = pp.adhesive ? law::jkr_scales(pp.surface_energy, Rstar, pp.Estar).deltaC : Real(0);
          if (h >= reach || cs.find(i, j) >= 0) continue;
          for (int s = 0; s < kMaxContacts; ++s)
            if (cs.partner(i, s) < 0) {
              cs.partner(i, s) = j;
              if (i < j) ++count;
              break;
            }
        }
      },
      bonds);
  // The new bonds' histories go to records too, if the list has them.
  if (C.records.index(nl.offsets, nl.neighbors)) {
    write_back_contact_records(C);
    load_contact_records(C, nl.offsets, nl.neighbors);
  }
  return bonds;
}

// The adhesive lower wall's bonds; returns their number (0 for a repulsive
// wall, which holds no contacts). gamma_w = 0 (Hertz) bonds only overlaps.
inline int seed_wall_contacts(const Particles& P, ContactStore& C, const InteractionParams& ip) {
  if (!ip.wall.lower_adhesive) return 0;
  auto x = P.x;
  auto R = P.radius;
  auto contact = C.wall_contact;
  const WallLawParams wp = ip.wall;
  int bonds = 0;
  Kokkos::parallel_reduce(
      "coagflow::seed_wall_contacts", Kokkos::RangePolicy<ExecSpace>(0, P.n),
      KOKKOS_LAMBDA(int i, int& count) {
        const Real gap = Real(x(i, 1)) - R(i);
        const Real reach = wp.surface_energy > 0 ? law::jkr_scales(wp.surface_energy, R(i), wp.Estar).deltaC : Real(0);
        if (gap >= reach || contact(i) != 0) return;
        contact(i) = 1;
        ++count;
      },
      bonds);
  return bonds;
}

}  // namespace coagflow
