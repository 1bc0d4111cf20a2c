#pragma once
// Brownian forces and torques (docs/physics.md §10), added to a step's
// forces before the implicit solve, which takes every friction they match:
//  - Stokes drag and fluid torque: per particle, sqrt(2 kT c / dt) times a
//    standard normal per component (c = 6 pi eta R, 8 pi eta R^3);
//  - the normal resistance of a pair, c_ij(h) (the squeeze, or Honig's;
//    kernels/laws/lubrication.hpp):
//    sqrt(2 kT c_ij / dt) xi_ij along the line of centres, the same xi_ij
//    for both (keyed by both ids) along n from each to the other, so the
//    pair's noise is equal and opposite (the pairwise noise of dissipative
//    particle dynamics, Espanol & Warren 1995) and needs no atomics;
//  - wall lubrication c_w(H): sqrt(2 kT c_w / dt) xi along y, per wall;
//  - the drift of a position-dependent friction: where the friction is
//    taken at the start of the step (as here), a particle lubricated
//    against a wall or a partner samples c(h) e^{-U/kT} instead of
//    e^{-U/kT} unless the mean force kT c_m dm/dh (m the mobility of the
//    gap's coordinate, c_m = 1/m) is added: for a gap between two
//    frictions c_a, c_b (the drags, 1/c_b = 0 for a wall) and the
//    lubrication c(h), m = mu/(1 + c mu), mu = 1/c_a + 1/c_b, and the force
//    on each, along the gap's opening, is -kT mu c'(h) / (1 + c mu)
//    (the divergence of the mobility of Ermak & McCammon 1978, pair by pair);
//    for a pair also the drift of the mobility's turning with the line of
//    centres (below), -2 kT c mu / r.
// The frictions are those of the lubrication law at the step's positions,
// not the links of the solve (which implicit-stiff adds dt times the
// stiff forces' stiffness to). Every number is keyed by (seed, step, ids)
// (core/counter_random.hpp), so the forces do not depend on threads,
// particle order or restarts. Contact dampers and the tangential
// lubrication get no noise (docs/model.md).
#include <cstdint>

#include "core/counter_random.hpp"
#include "core/neighbor_list.hpp"
#include "core/particles.hpp"
#include "kernels/laws/brownian.hpp"
#include "kernels/laws/drag.hpp"
#include "kernels/laws/interaction_params.hpp"
#include "kernels/laws/lubrication.hpp"

namespace coagflow {

// Streams of a particle's key.
namespace brownian_stream {
inline constexpr std::uint64_t force_xy = 0, force_z = 1, torque_xy = 2, torque_z = 3, wall_lower = 4,
                               wall_upper = 5, pair = 6;
}

// The mean force on each side of a lubricated gap that makes the
// start-of-step friction sample the Boltzmann distribution (see above):
// along the gap's opening; mu = 1/c_a + 1/c_b (0 = no drag: the lubrication alone).
KOKKOS_INLINE_FUNCTION Real brownian_gap_drift(Real kT, Real mu, Real c, Real slope) {
  if (!(c > Real(0))) return Real(0);
  return mu > Real(0) ? -kT * mu * slope / (Real(1) + c * mu) : -kT * slope / c;
}

// A pair's relative mobility is m n n + mu (1 - n n): lubrication slows only
// the normal motion, and n turns with the line of centres, so the
// divergence of the mobility also has the part (2/r)(m - mu) n, which the
// force f on each side along the opening supplies when m f = 2 kT (m - mu)/r,
// f = -2 kT c mu / r (it closes the gap; a wall does not turn: none there).
KOKKOS_INLINE_FUNCTION Real brownian_pair_turning_drift(Real kT, Real mu, Real c, Real r) {
  return -Real(2) * kT * c * mu / r;
}

// Adds the thermal forces and torques of step `step` at kT (J) to P.force
// and P.torque; `viscosity` 0 leaves out the drag's (as the solve does).
inline void add_brownian_forces(const Particles& P, const NeighborList& nl, const InteractionParams& ip,
                                Real viscosity, Real dt, long long step, Real kT, std::uint64_t seed) {
  const VecView force = P.force, torque = P.torque;
  const PosView x = P.x;
  const RealView radius = P.radius;
  const IntView id = P.id;
  const auto offsets = nl.offsets;
  const auto neighbors = nl.neighbors;
  const bool lub_on = ip.lubrication;
  const law::LubricationParams lub = ip.lub;
  const Box box{ip.box};
  const PosReal L = ip.box;
  const std::uint64_t s = std::uint64_t(step);
  Kokkos::parallel_for(
      "coagflow::brownian_forces", Kokkos::RangePolicy<ExecSpace>(0, P.n), KOKKOS_LAMBDA(const int i) {
        const std::uint64_t me = std::uint64_t(id(i));
        const Real R = radius(i);
        const Real c_drag = law::stokes_drag_coefficient(viscosity, R);
        const Real mu_i = c_drag > Real(0) ? Real(1) / c_drag : Real(0);
        const Real a_t = law::brownian_amplitude(kT, c_drag, dt);
        const Real a_r = law::brownian_amplitude(kT, law::rotational_drag_coefficient(viscosity, R), dt);
        const random::NormalPair f_xy = random::normal_pair(seed, s, me, brownian_stream::force_xy);
        const random::NormalPair f_z = random::normal_pair(seed, s, me, brownian_stream::force_z);
        const random::NormalPair t_xy = random::normal_pair(seed, s, me, brownian_stream::torque_xy);
        const random::NormalPair t_z = random::normal_pair(seed, s, me, brownian_stream::torque_z);
        Real fx = a_t * f_xy.a, fy = a_t * f_xy.b, fz = a_t * f_z.a;
        if (lub_on) {
          const Real y = Real(x(i, 1));
          // The lower wall's gap opens with +y, the upper wall's with -y.
          const Real gaps[2] = {y - R, Real(L) - y - R}, sign[2] = {Real(1), Real(-1)};
          const std::uint64_t streams[2] = {brownian_stream::wall_lower, brownian_stream::wall_upper};
          for (int w = 0; w < 2; ++w) {
            const Real c = law::lub_normal_wall_coefficient(gaps[w], R, lub);
            if (!(c > Real(0))) continue;
            const Real drift = brownian_gap_drift(kT, mu_i, c, law::lub_normal_wall_coefficient_slope(gaps[w], R, lub));
            fy += sign[w] * drift + law::brownian_amplitude(kT, c, dt) * random::normal_pair(seed, s, me, streams[w]).a;
          }
          for (int k = offsets(i); k < offsets(i + 1); ++k) {
            const int j = neighbors(k);
            const Real Rj = radius(j);
            Real dx, dy, dz;
            box.delta(x.data(), i, j, dx, dy, dz);
            const Real d = math::sqrt(dx * dx + dy * dy + dz * dz);
            const Real h = d - R - Rj;
            const Real c = law::lub_normal_pair_coefficient(h, R, Rj, lub);
            if (!(c > Real(0))) continue;
            const Real c_j = law::stokes_drag_coefficient(viscosity, Rj);
            const Real mu = c_j > Real(0) ? mu_i + Real(1) / c_j : Real(0);
            const Real drift = brownian_gap_drift(kT, mu, c, law::lub_normal_pair_coefficient_slope(h, R, Rj, lub)) +
                               brownian_pair_turning_drift(kT, mu, c, d);
            const Real xi =
                random::normal_pair(seed, s, random::pair_subject(id(i), id(j)), brownian_stream::pair).a;
            // Along n from i to j: the noise (the partner, computing from its
            // side, gets the opposite) and the drift, which opens the gap.
            const Real along = (law::brownian_amplitude(kT, c, dt) * xi - drift) / d;
            fx += along * dx;
            fy += along * dy;
            fz += along * dz;
          }
        }
        force(i, 0) += fx;
        force(i, 1) += fy;
        force(i, 2) += fz;
        torque(i, 0) += a_r * t_xy.a;
        torque(i, 1) += a_r * t_xy.b;
        torque(i, 2) += a_r * t_z.a;
      });
}

}  // namespace coagflow
