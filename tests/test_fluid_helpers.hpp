#pragma once
// Shared set-up for the fluid tests: physical parameters of the paper's
// scale (water, micrometre box) and particles placed from host arrays.
#include <cmath>
#include <vector>

#include "core/particles.hpp"
#include "fluid/navier_stokes.hpp"

namespace coagflow::fluid::testing {

struct Scale {
  double eta = 1e-3, rho = 1000, L = 8e-6, G = 1e5;
  double nu() const { return eta / rho; }
  double diffusion_time() const { return L * L / nu(); }
};

inline FluidParams params_for(const Scale& s, int n, double wall_speed) {
  FluidParams p{s.eta, s.rho, wall_speed, s.L, n};
  return p;
}

inline Particles make_particles(const std::vector<Vec3>& pos, const std::vector<double>& radius) {
  Particles P(int(pos.size()));
  auto hx = Kokkos::create_mirror_view(P.x);
  auto hr = Kokkos::create_mirror_view(P.radius);
  for (size_t i = 0; i < pos.size(); ++i) {
    hx(i, 0) = pos[i].x; hx(i, 1) = pos[i].y; hx(i, 2) = pos[i].z;
    hr(i) = Real(radius[i]);
  }
  Kokkos::deep_copy(P.x, hx);
  Kokkos::deep_copy(P.radius, hr);
  return P;
}

inline std::vector<double> host(const RealView& v) {
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
  return std::vector<double>(h.data(), h.data() + h.extent(0));
}

// Upper wall (y = L) set moving at t = 0, fluid at rest, lower wall fixed.
inline double couette_startup(double y, double t, double U, double L, double nu) {
  double u = U * y / L;
  for (int k = 1; k <= 400; ++k) {
    const double sign = (k % 2 == 1) ? 1.0 : -1.0;
    u -= 2 * U / kPi * sign / k * std::sin(k * kPi * y / L) * std::exp(-k * k * kPi * kPi * nu * t / (L * L));
  }
  return u;
}

}  // namespace coagflow::fluid::testing
