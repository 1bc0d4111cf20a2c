#pragma once
// Small systems for integration tests: particles at given positions with
// given velocities, the scene's interaction laws, and a TimeStepper.
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include "core/contacts.hpp"
#include "core/particles.hpp"
#include "core/placement.hpp"
#include "core/scene/scene.hpp"
#include "core/scene/scene_io.hpp"
#include "drivers/time_stepper.hpp"
#include "kernels/interaction_setup.hpp"

namespace coagflow::testing {

struct TestSystem {
  Scene scene;
  Particles P;
  ContactStore C;
  InteractionParams ip;
  std::unique_ptr<TimeStepper> stepper;
  FlowAtParticles flow;  // prescribed shear at scene.flow.shear_rate

  // Host copies.
  std::vector<double> x() const { return copy(P.x); }
  std::vector<double> v() const { return copy(P.v); }
  std::vector<double> omega() const { return copy(P.omega); }
  std::vector<double> force() const { return copy(P.force); }
  std::vector<double> torque() const { return copy(P.torque); }
  StepStats step() { return stepper->step(flow); }
  void run(long long steps) { for (long long k = 0; k < steps; ++k) stepper->step(flow); }
  int contacts_of(int i) const {
    auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), C.partner);
    int c = 0;
    for (int s = 0; s < kMaxContacts; ++s) c += h(i, s) >= 0;
    return c;
  }

  // Any vector View (positions are PosReal, the rest Real) as doubles.
  template <class View>
  static std::vector<double> copy(const View& v) {
    auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
    return std::vector<double>(h.data(), h.data() + h.size());
  }
};

// A scene at rest: no shear, lubrication on or off, everything else the
// paper's base case.
inline Scene quiet_scene(bool lubrication = true) {
  Scene s;
  s.flow.shear_rate = 0;
  s.lubrication.enabled = lubrication;
  return s;
}

// Two arrays hold the same bits (not merely equal values: -0 and 0 differ).
inline bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// Every contact slot's springs (slide, roll, twist), after
// mirror_contact_histories has made each slot whole (the records' and the
// higher index's copies).
inline std::vector<double> contact_springs(const TestSystem& s) {
  mirror_contact_histories(s.C);
  std::vector<double> out = TestSystem::copy(s.C.slide);
  for (double r : TestSystem::copy(s.C.roll)) out.push_back(r);
  for (double t : TestSystem::copy(s.C.twist)) out.push_back(t);
  return out;
}

// Overwrites a View's entries, in storage order, with the given doubles.
template <class View>
void upload(const View& view, const std::vector<double>& host) {
  auto h = Kokkos::create_mirror_view(view);
  for (size_t k = 0; k < host.size(); ++k) h.data()[k] = host[k];
  Kokkos::deep_copy(view, h);
}

// The stepper's options with its test seams (make_system's argument): a
// StepperOptions alone converts to one with the default seams.
struct StepperSetup {
  StepperOptions options;
  StepperSeams seams;
  StepperSetup(StepperOptions o = StepperOptions{}, StepperSeams s = StepperSeams{}) : options(o), seams(s) {}
};

// x, v, omega: n*3 row-major (v, omega may be empty = zero); radius: n (empty = scene radius).
// L: box edge (0 = box_length(scene)). `interaction_tweak` may edit the interaction
// parameters (e.g. switch a term off) before the stepper is built.
template <class Tweak = void (*)(InteractionParams&)>
inline std::unique_ptr<TestSystem> make_system(const Scene& scene_in, const std::vector<double>& x,
                                               const std::vector<double>& v = {}, const std::vector<double>& omega = {},
                                               std::vector<double> radius = {}, double L = 0,
                                               StepperSetup setup = StepperSetup{},
                                               Tweak interaction_tweak = [](InteractionParams&) {}) {
  auto sys = std::make_unique<TestSystem>();
  sys->scene = scene_in;
  const int n = static_cast<int>(x.size() / 3);
  if (L <= 0) L = box_length(scene_in);
  if (radius.empty()) radius.assign(n, scene_in.particles.radius);
  sys->P = Particles(n);
  sys->C = ContactStore(n);
  auto hx = Kokkos::create_mirror_view(sys->P.x);
  auto hv = Kokkos::create_mirror_view(sys->P.v);
  auto hw = Kokkos::create_mirror_view(sys->P.omega);
  auto hr = Kokkos::create_mirror_view(sys->P.radius);
  auto hm = Kokkos::create_mirror_view(sys->P.mass);
  auto hI = Kokkos::create_mirror_view(sys->P.inertia);
  auto hid = Kokkos::create_mirror_view(sys->P.id);
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) {
      hx(i, d) = x[3 * i + d];
      hv(i, d) = v.empty() ? 0.0 : v[3 * i + d];
      hw(i, d) = omega.empty() ? 0.0 : omega[3 * i + d];
    }
    hr(i) = radius[i];
    hm(i) = (4.0 / 3.0) * kPi * radius[i] * radius[i] * radius[i] * scene_in.particles.density;
    hI(i) = 0.4 * hm(i) * radius[i] * radius[i];
    hid(i) = i;
  }
  Kokkos::deep_copy(sys->P.x, hx);
  Kokkos::deep_copy(sys->P.v, hv);
  Kokkos::deep_copy(sys->P.omega, hw);
  Kokkos::deep_copy(sys->P.radius, hr);
  Kokkos::deep_copy(sys->P.mass, hm);
  Kokkos::deep_copy(sys->P.inertia, hI);
  Kokkos::deep_copy(sys->P.id, hid);
  sys->ip = make_interaction_params(scene_in, L, scene_in.particles.radius);
  interaction_tweak(sys->ip);
  StepperOptions opt = setup.options;
  if (opt.skin <= 0) opt.skin = scene_in.time.skin * scene_in.particles.radius;
  sys->stepper = std::make_unique<TimeStepper>(sys->P, sys->C, sys->ip, opt, setup.seams);
  sys->flow.prescribed = true;
  sys->flow.shear_rate = scene_in.flow.shear_rate;
  return sys;
}

// An adhesive, uncharged suspension in fast shear with random velocities of
// ~5 m/s at a small explicit step, without lubrication (which would keep the
// spheres apart at these speeds): contacts form within a few hundred steps
// and the list is rebuilt several times.
// radius_spread: the relative spread of the radii (log-normal), 0 for
// equal spheres.
inline std::unique_ptr<TestSystem> sheared_adhesive_suspension(Integrator integ, bool contact_records = true,
                                                               double radius_spread = 0) {
  Scene sc;
  sc.particles.radius = 50e-9;
  sc.particles.surface_energy = 1e-3;
  sc.scene.volume_fraction = 0.2;
  sc.flow.shear_rate = 2e6;
  sc.walls.lower = "adhesive";
  sc.walls.surface_energy = 1e-3;
  sc.particles.surface_potential = 0;
  sc.lubrication.enabled = false;
  const int n = 80;
  const double R = sc.particles.radius;
  const double L = std::cbrt(n * 4.0 / 3.0 * kPi * R * R * R / sc.scene.volume_fraction);
  PlacementRequest req;
  req.n = n, req.L = L, req.radius = R, req.min_gap = 0.02 * R, req.seed = 11, req.radius_spread = radius_spread;
  const HostConfiguration conf = random_placement(req);
  std::mt19937 rng(3);
  std::normal_distribution<double> jiggle(0.0, 5.0);
  std::vector<double> v(conf.x.size(), 0.0);
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) v[3 * i + d] = jiggle(rng) + (d == 0 ? sc.flow.shear_rate * conf.x[3 * i + 1] : 0.0);
  StepperOptions o;
  o.integrator = integ;
  o.dt = 1e-11;
  o.speed_limit = 100 * sc.flow.shear_rate * L;
  StepperSeams seams;
  seams.contact_records = contact_records;
  return make_system(sc, conf.x, v, {}, conf.radius, L, {o, seams});
}

// The extremes of the parameter space the stability tests take (docs/physics.md
// §8): Rp = 50 nm, gamma = 1 mJ/m^2 (strongly adhesive), psi = 100 mV,
// phi = 0.3, G = 1e6 s^-1.
inline Scene extreme_scene() {
  Scene s;
  s.particles.radius = 50e-9;
  s.particles.surface_energy = 1e-3;
  s.particles.surface_potential = 0.1;
  s.scene.volume_fraction = 0.3;
  s.flow.shear_rate = 1e6;
  s.walls.surface_energy = 1e-3;
  return s;
}

// All the extremes at once: 100 spheres of extreme_scene() placed at random
// (minimum gap 0.05 Rp: every neighbour in the lubrication window), moving
// with the shear, above the adhesive lower wall (gamma_w = 1 mJ/m^2), with
// the driver's speed limit. L: the box edge.
inline std::unique_ptr<TestSystem> dense_extreme_suspension(StepperOptions o, double* L_out = nullptr) {
  Scene sc = extreme_scene();
  sc.walls.lower = "adhesive";
  const int n = 100;
  const double R = sc.particles.radius;
  const double L = std::cbrt(n * 4.0 / 3.0 * kPi * R * R * R / sc.scene.volume_fraction);
  PlacementRequest req;
  req.n = n, req.L = L, req.radius = R, req.min_gap = sc.scene.min_gap * R, req.seed = 3;
  const HostConfiguration conf = random_placement(req);
  std::vector<double> v(conf.x.size(), 0.0);
  for (int i = 0; i < n; ++i) v[3 * i] = sc.flow.shear_rate * conf.x[3 * i + 1];
  o.speed_limit = 100 * sc.flow.shear_rate * L;  // as the driver sets it
  if (L_out) *L_out = L;
  return make_system(sc, conf.x, v, {}, {}, L, o);
}

// Centre and the 12 nearest neighbours of an FCC lattice (a cuboctahedron):
// 36 bonds at centre distance d, 12 to the centre and 24 in the shell.
inline std::vector<double> fcc13(double cx, double cy, double cz, double d) {
  const double a = d / std::sqrt(2.0);
  std::vector<double> x = {cx, cy, cz};
  for (int s1 : {-1, 1})
    for (int s2 : {-1, 1}) {
      const double p[3][3] = {{s1 * a, s2 * a, 0}, {s1 * a, 0, s2 * a}, {0, s1 * a, s2 * a}};
      for (const auto& q : p) x.insert(x.end(), {cx + q[0], cy + q[1], cz + q[2]});
    }
  return x;
}

}  // namespace coagflow::testing
