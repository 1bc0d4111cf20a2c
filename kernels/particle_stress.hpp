#pragma once
// The particles' normal stresses for the bulk stress (drivers/bulk_stress.hpp).
//
// The diagonal of the particles' pair virial, sum over pairs of
// r_ij,a F_ij,a (r_ij = x_i - x_j, minimum image; F_ij the force of j on i),
// for the normal stresses of the bulk stress (drivers/bulk_stress.hpp):
// sigma_aa^pairs = -(1/V) sum_pairs r_ij,a F_ij,a. F_ij is every force of the
// last step between the two: pass 1's explicit force (contacts, DLVO and,
// with the explicit integrator, lubrication) and, with the implicit
// integrators, the links at the step's new velocities: the normal link
// -c n n.(v_i - v_j) (lubrication; implicit-stiff also dt k + eta_N) and the
// sliding link -kappa w_t of a contact (implicit-stiff).
// A diagnostic, run once per fluid step: positions are the step's end, the
// forces the step's.
#include <array>

#include "core/neighbor_list.hpp"
#include "core/particles.hpp"
#include "core/vec3.hpp"
#include "kernels/drag_forces.hpp"
#include "kernels/pair_evaluator.hpp"

namespace coagflow {

struct PairVirial {
  Kokkos::View<int*, MemSpace> offsets, nbr;
  PosView x;
  VecView v, om;
  RealView R;
  PairResults res;
  LubricationLinks links;
  bool normal_links = false;   // the implicit integrators: normal lubrication in the links
  bool sliding_links = false;  // implicit-stiff: the sliding links too
  Box box;

  // Particle i's share: its pairs with partners j > i.
  KOKKOS_INLINE_FUNCTION Vec3 operator()(int i) const {
    Vec3 sum;
    const Vec3 vi = load3(v, i);
    for (int k = offsets(i); k < offsets(i + 1); ++k) {
      const int j = nbr(k);
      if (j <= i || res.state(k) == kPairNoForce) continue;
      Real dx, dy, dz;
      box.delta(x, j, i, dx, dy, dz);  // x_i - x_j
      const Vec3 r(dx, dy, dz);
      Vec3 f = load3(res.force, k);
      const Vec3 dv = vi - load3(v, j);
      if (normal_links) {
        const Vec3 n = load3(links.normal, k);
        f -= (links.coefficient(k) * dot(n, dv)) * n;
      }
      if (sliding_links && links.sliding(k) != Real(0)) {
        const Vec3 n = load3(links.normal, k);  // from i to j (i < j)
        const Vec3 w = dv - dot(dv, n) * n +
                       cross(links.arm(k, 0) * R(i) * load3(om, i) + links.arm(k, 1) * R(j) * load3(om, j), n);
        f -= links.sliding(k) * w;
      }
      sum += Vec3(r.x * f.x, r.y * f.y, r.z * f.z);
    }
    return sum;
  }
};

// The diagonal of the particles' kinetic stress, sum_i m_i v'_a v'_a with
// v' the velocity relative to the fluid at the particle (kg m^2/s^2):
// sigma_aa^kinetic = -(1/V) of it.
inline std::array<double, 3> kinetic_diagonal(const Particles& P, const FlowAtParticles& flow) {
  auto x = P.x;
  auto v = P.v;
  auto m = P.mass;
  const FlowAtParticles fl = flow;
  double xx = 0, yy = 0, zz = 0;
  Kokkos::parallel_reduce(
      "coagflow::kinetic_stress", Kokkos::RangePolicy<ExecSpace>(0, P.n),
      KOKKOS_LAMBDA(int i, double& a, double& b, double& c) {
        const Vec3 w = load3(v, i) - fl.velocity(i, x(i, 1));
        a += double(m(i)) * double(w.x) * double(w.x);
        b += double(m(i)) * double(w.y) * double(w.y);
        c += double(m(i)) * double(w.z) * double(w.z);
      },
      xx, yy, zz);
  return {xx, yy, zz};
}

}  // namespace coagflow
