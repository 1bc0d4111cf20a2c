// Particle <-> grid transfer: exact sums of the Gaussian volume fraction and
// of the CIC reaction (near walls and across the periodic seams), and
// trilinear interpolation that is exact for (multi)linear fields.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tests/test_fluid_helpers.hpp"

using namespace coagflow;
using namespace coagflow::fluid;
using namespace coagflow::fluid::testing;

namespace {

// Particles in the bulk, touching both walls and straddling the x and z seams.
std::vector<Vec3> awkward_positions(double L, double dx) {
  std::vector<Vec3> pos = {
      Vec3(Real(0.5 * L), Real(0.5 * L), Real(0.5 * L)),
      Vec3(Real(0.01 * dx), Real(0.2 * dx), Real(L - 0.01 * dx)),      // seam corner, at the lower wall
      Vec3(Real(L - 0.3 * dx), Real(L - 0.1 * dx), Real(0.4 * dx)),    // at the upper wall
      Vec3(Real(0.3 * L), Real(0.7 * dx), Real(L - 0.5 * dx)),
      Vec3(Real(L - 1e-3 * dx), Real(0.5 * L), Real(1e-3 * dx)),
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int i = 0; i < 20; ++i) pos.push_back(Vec3(Real(L * uni(rng)), Real(L * uni(rng)), Real(L * uni(rng))));
  return pos;
}

// out(i) = sampler(point i), on the device (a free function: CUDA lambdas
// may not live in a TEST body, a private member).
template <class Sampler>
void sample_on_device(const Sampler& s, const VecView& points, const RealView& out) {
  Kokkos::parallel_for("test_sample", Kokkos::RangePolicy<ExecSpace>(0, int(points.extent(0))),
                       KOKKOS_LAMBDA(int i) { out(i) = s(load3(points, i)); });
}

}  // namespace

TEST(FluidCoupling, GaussianVolumeFractionConservesParticleVolume) {
  Scale s;
  FluidSolver f(params_for(s, 12, s.G * s.L));
  const auto pos = awkward_positions(s.L, f.dx());
  std::vector<double> rad;
  double vp = 0;
  for (size_t i = 0; i < pos.size(); ++i) {
    rad.push_back(f.dx() / 2.5 * (0.8 + 0.02 * i));
    vp += 4.0 / 3.0 * kPi * std::pow(rad.back(), 3);
  }
  Particles P = make_particles(pos, rad);
  f.deposit_volume_fraction(P);
  const auto phi = host(f.fields().phi);
  double sum = 0, min_phi = 1;
  for (double x : phi) {
    sum += x * f.grid().cell_volume();
    min_phi = std::min(min_phi, x);
  }
  EXPECT_NEAR(sum, vp, 1e-12 * vp);
  EXPECT_GE(min_phi, 0.0);
  // One particle alone: the kernel is mirrored, so the cell next to the wall
  // holds more than the cell at the same distance on the open side would.
  Particles one = make_particles({pos[1]}, {rad[1]});
  f.deposit_volume_fraction(one);
  const auto phi1 = host(f.fields().phi);
  double s1 = 0;
  for (double x : phi1) s1 += x * f.grid().cell_volume();
  EXPECT_NEAR(s1, 4.0 / 3.0 * kPi * std::pow(rad[1], 3), 1e-12 * s1);
}

namespace {
// The Gaussian with its two wall mirrors, cut at `cutoff`, summed directly
// over every periodic image of the cell within reach: the definition the
// separable deposition must reproduce.
std::vector<double> direct_gaussian_phi(const Grid& g, const Vec3& p, double radius, double sigma, double cutoff) {
  const int reach = int(std::floor(cutoff / double(g.dx))) + 1;
  std::vector<double> w(size_t(g.cells()), 0.0);
  auto kern = [&](double r2) { return r2 <= cutoff * cutoff ? std::exp(-r2 / (2 * sigma * sigma)) : 0.0; };
  const int ic = int(std::floor(p.x / g.dx)), kc = int(std::floor(p.z / g.dx));
  double sum = 0;
  for (int ci = ic - reach; ci <= ic + reach; ++ci)
    for (int cj = 0; cj < g.n; ++cj)
      for (int ck = kc - reach; ck <= kc + reach; ++ck) {
        const double dx = (ci + 0.5) * g.dx - p.x, dz = (ck + 0.5) * g.dx - p.z, yc = (cj + 0.5) * g.dx;
        const double h2 = dx * dx + dz * dz;
        const double d0 = yc - p.y, d1 = yc + p.y, d2 = yc - (2 * double(g.L) - p.y);
        const double wc = kern(h2 + d0 * d0) + kern(h2 + d1 * d1) + kern(h2 + d2 * d2);
        w[size_t(g.cell(ci, cj, ck))] += wc;
        sum += wc;
      }
  const double scale = 4.0 / 3.0 * kPi * radius * radius * radius / g.cell_volume() / sum;
  for (double& x : w) x *= scale;
  return w;
}
}  // namespace

TEST(FluidCoupling, SeparableGaussianMatchesTheDirectKernelSum) {
  Scale s;
  for (int n : {5, 12}) {  // 5: the kernel's reach wraps around the whole period
    FluidSolver f(params_for(s, n, s.G * s.L));
    const double rad = f.dx() / 2.5, sigma = f.dx();
    for (const Vec3& p : awkward_positions(s.L, f.dx())) {
      f.deposit_volume_fraction(make_particles({p}, {rad}));
      const auto phi = host(f.fields().phi);
      const auto ref = direct_gaussian_phi(f.grid(), p, rad, sigma, 3 * sigma);
      double peak = 0, err = 0;
      for (size_t c = 0; c < ref.size(); ++c) {
        peak = std::max(peak, ref[c]);
        err = std::max(err, std::fabs(phi[c] - ref[c]));
      }
      EXPECT_LT(err, 1e-13 * peak) << "n " << n << " at (" << p.x << ", " << p.y << ", " << p.z << ")";
    }
  }
}

TEST(FluidCoupling, CicReactionConservesMomentum) {
  Scale s;
  FluidSolver f(params_for(s, 10, s.G * s.L));
  const auto pos = awkward_positions(s.L, f.dx());
  Particles P = make_particles(pos, std::vector<double>(pos.size(), f.dx() / 2.5));
  VecView drag("drag", P.n);
  auto hd = Kokkos::create_mirror_view(drag);
  double total[3] = {0, 0, 0}, scale = 0;
  for (int i = 0; i < P.n; ++i)
    for (int d = 0; d < 3; ++d) {
      hd(i, d) = Real(1e-9 * std::sin(1.3 * i + 2.1 * d));
      total[d] += hd(i, d);
      scale += std::fabs(hd(i, d));
    }
  Kokkos::deep_copy(drag, hd);
  f.clear_particle_force();
  // Two sub-steps with weights summing to 1 (the driver's sub-step average).
  f.add_particle_reaction(P, drag, Real(0.25));
  f.add_particle_reaction(P, drag, Real(0.75));
  auto hf = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), f.fields().force);
  for (int d = 0; d < 3; ++d) {
    double sum = 0;
    for (size_t c = 0; c < hf.extent(0); ++c) sum += hf(c, d) * f.grid().cell_volume();
    EXPECT_NEAR(sum, -total[d], 1e-12 * scale) << "component " << d;
  }
}

TEST(FluidCoupling, InterpolationReproducesLinearShear) {
  Scale s;
  const double U = s.G * s.L;
  FluidSolver f(params_for(s, 9, U));
  f.set_linear_profile();
  const auto pos = awkward_positions(s.L, f.dx());
  Particles P = make_particles(pos, std::vector<double>(pos.size(), f.dx() / 2.5));
  VecView u("u", P.n), w("w", P.n);
  f.interpolate(P, u, w);
  auto hu = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), u);
  auto hw = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), w);
  for (int i = 0; i < P.n; ++i) {
    EXPECT_NEAR(hu(i, 0), s.G * pos[i].y, 1e-12 * U) << i;
    EXPECT_NEAR(hu(i, 1), 0.0, 1e-12 * U);
    EXPECT_NEAR(hu(i, 2), 0.0, 1e-12 * U);
    EXPECT_NEAR(hw(i, 0), 0.0, 1e-9 * s.G);
    EXPECT_NEAR(hw(i, 1), 0.0, 1e-9 * s.G);
    EXPECT_NEAR(hw(i, 2), -s.G, 1e-9 * s.G) << i;
  }
}

// The pressure's force on the particles is the particles' share of the
// pressure the momentum equation applies, sum over the faces of
// phi'_face grad p V: for any pressure field and any particles (at the walls,
// across the seams) the two sums agree to round-off, so that with the
// fluid's share they add up to -sum grad p V, which is 0 along x and z.
// Away from walls and seams a pressure linear in the cells' indices gives
// every sphere -V_p grad p exactly.
TEST(FluidCoupling, PressureForceIsTheParticlesShareOfThePressure) {
  Scale s;
  const int n = 24;
  FluidSolver f(params_for(s, n, s.G * s.L));
  const double dx = f.dx(), R = dx / 2.5, volume = 4.0 / 3.0 * kPi * R * R * R;
  const Grid& g = f.grid();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  FluidState st = f.state();
  for (double& p : st.p) p = 1e3 * uni(rng);
  f.set_state(st);
  const auto pos = awkward_positions(s.L, dx);
  Particles P = make_particles(pos, std::vector<double>(pos.size(), R));
  f.deposit_volume_fraction(P);
  VecView force("force", P.n);
  f.pressure_force(P, force);
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), force);
  const std::vector<double> phi = f.state().phi;
  const auto p = [&](int i, int j, int k) { return st.p[size_t(g.cell(i, j, k))]; };
  const auto ph = [&](int i, int j, int k) { return phi[size_t(g.cell(i, j, k))]; };
  double share[3] = {0, 0, 0}, scale = 0;  // sum over the faces of phi'_face (p_c - p_c-1) dx^2
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        share[0] += 0.5 * (ph(i - 1, j, k) + ph(i, j, k)) * (p(i, j, k) - p(i - 1, j, k)) * dx * dx;
        if (j > 0) share[1] += 0.5 * (ph(i, j - 1, k) + ph(i, j, k)) * (p(i, j, k) - p(i, j - 1, k)) * dx * dx;
        share[2] += 0.5 * (ph(i, j, k - 1) + ph(i, j, k)) * (p(i, j, k) - p(i, j, k - 1)) * dx * dx;
        scale += ph(i, j, k) * 1e3 * dx * dx;
      }
  for (int d = 0; d < 3; ++d) {
    double sum = 0;
    for (int i = 0; i < P.n; ++i) sum += h(i, d);
    EXPECT_NEAR(sum, -share[d], 1e-12 * scale) << "component " << d;
  }

  const double a = 3e5, b = -2e5, c = 1e5;  // Pa/m
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) st.p[size_t(g.cell(i, j, k))] = (a * i + b * j + c * k) * dx;
  f.set_state(st);
  const std::vector<Vec3> inside = {Vec3(Real(12.3 * dx), Real(11.6 * dx), Real(9.2 * dx)),
                                    Vec3(Real(7.1 * dx), Real(15.9 * dx), Real(16.7 * dx))};
  Particles Q = make_particles(inside, std::vector<double>(inside.size(), R));
  VecView fq("fq", Q.n);
  f.pressure_force(Q, fq);
  auto hq = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), fq);
  for (int i = 0; i < Q.n; ++i) {
    EXPECT_NEAR(hq(i, 0), -volume * a, 1e-9 * volume * a) << i;
    EXPECT_NEAR(hq(i, 1), -volume * b, 1e-9 * volume * a) << i;
    EXPECT_NEAR(hq(i, 2), -volume * c, 1e-9 * volume * a) << i;
  }
}

TEST(FluidCoupling, StaggeredSamplerIsExactForTrilinearFields) {
  const Grid g = make_grid(1.0, 8);
  // Rows on the walls (like v): any trilinear function inside one period.
  auto f3 = [](double x, double y, double z) { return 0.3 + 1.1 * x - 0.7 * y + 0.4 * z + 2.0 * x * y * z - 0.5 * x * z; };
  RealView data("data", g.yfaces());
  auto h = Kokkos::create_mirror_view(data);
  for (int i = 0; i < g.n; ++i)
    for (int j = 0; j <= g.n; ++j)
      for (int k = 0; k < g.n; ++k) h(g.yface(i, j, k)) = f3((i + 0.5) * g.dx, j * g.dx, (k + 0.5) * g.dx);
  Kokkos::deep_copy(data, h);
  StaggeredSampler s;
  s.g = g; s.data = data; s.half_x = true; s.half_z = true; s.rows_on_walls = true;
  // Points between the first and last x/z nodes, at all heights.
  std::vector<Vec3> pts = {Vec3(0.07, 0.0, 0.9), Vec3(0.5, 0.33, 0.21), Vec3(0.93, 1.0, 0.07), Vec3(0.61, 0.999, 0.5)};
  Kokkos::View<Real*, Kokkos::HostSpace> out("out", pts.size());
  RealView dout("dout", pts.size());
  Kokkos::View<Real* [3], Kokkos::LayoutRight, Kokkos::HostSpace> hp("hp", pts.size());
  for (size_t i = 0; i < pts.size(); ++i) { hp(i, 0) = pts[i].x; hp(i, 1) = pts[i].y; hp(i, 2) = pts[i].z; }
  VecView dp("dp", pts.size());
  Kokkos::deep_copy(dp, hp);
  sample_on_device(s, dp, dout);
  Kokkos::deep_copy(out, dout);
  for (size_t i = 0; i < pts.size(); ++i) EXPECT_NEAR(out(i), f3(pts[i].x, pts[i].y, pts[i].z), 1e-12) << i;

  // Rows at (j+½)dx with wall values (like u): linear in y up to the walls.
  RealView half("half", g.cells());
  auto hh = Kokkos::create_mirror_view(half);
  auto f1 = [](double x, double y) { return 2.0 - 3.0 * y + 0.0 * x; };
  for (int i = 0; i < g.n; ++i)
    for (int j = 0; j < g.n; ++j)
      for (int k = 0; k < g.n; ++k) hh(g.cell(i, j, k)) = f1(i * g.dx, (j + 0.5) * g.dx);
  Kokkos::deep_copy(half, hh);
  StaggeredSampler s2;
  s2.g = g; s2.data = half; s2.wall_lo = Real(f1(0, 0)); s2.wall_hi = Real(f1(0, 1));
  sample_on_device(s2, dp, dout);
  Kokkos::deep_copy(out, dout);
  for (size_t i = 0; i < pts.size(); ++i) EXPECT_NEAR(out(i), f1(pts[i].x, pts[i].y), 1e-12) << i;
}
