#pragma once
// Systems for the micro-benchmarks: a dilute random suspension at the
// paper's phi = 0.09, or a contact-rich simple-cubic block (touching
// spheres, coordination ~5-6) centred in a larger box. Placement at 1e6
// particles takes seconds, so host positions are cached (24 MB at 1e6).
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "core/placement.hpp"
#include "core/scene/scene.hpp"
#include "core/scene/scene_io.hpp"
#include "tests/test_support.hpp"

namespace coagflow::bench {

enum class Layout { Dilute, Cubic };

inline const char* layout_name(Layout l) { return l == Layout::Dilute ? "dilute" : "cubic"; }

struct HostScene {
  std::vector<double> x;
  double L = 0;
};

// Sphere centres of an nx x ny x nz simple-cubic block of spacing a, centred
// in a box of edge L (y between the walls).
inline HostScene cubic_block(int nx, int ny, int nz, double a, double L) {
  HostScene h;
  h.L = L;
  h.x.reserve(3 * size_t(nx) * ny * nz);
  const double x0 = 0.5 * (L - (nx - 1) * a), y0 = 0.5 * (L - (ny - 1) * a), z0 = 0.5 * (L - (nz - 1) * a);
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        h.x.push_back(x0 + i * a);
        h.x.push_back(y0 + j * a);
        h.x.push_back(z0 + k * a);
      }
  return h;
}

// Touching spheres: spacing 2R (1 - 1e-3), i.e. a 0.25 nm overlap at R = 125 nm,
// inside JKR's hysteresis window, so every lattice bond is a contact.
inline double cubic_spacing(double R) { return 2 * R * (1 - 1e-3); }

inline const HostScene& host_scene(const Scene& s, Layout layout) {
  static std::map<std::pair<int, int>, HostScene> cache;
  const int n = s.scene.n_particles;
  auto key = std::make_pair(n, int(layout));
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  HostScene h;
  const double R = s.particles.radius;
  if (layout == Layout::Dilute) {
    h.L = box_length(s);
    PlacementRequest req;
    req.n = n;
    req.L = h.L;
    req.radius = R;
    req.min_gap = s.scene.min_gap * R;
    req.seed = 1;
    h.x = random_placement(req).x;
  } else {
    const int side = std::max(2, int(std::lround(std::cbrt(double(n)))));
    const double a = cubic_spacing(R);
    h = cubic_block(side, side, side, a, 1.6 * side * a + 8 * R);
  }
  return cache.emplace(key, std::move(h)).first->second;
}

inline Scene bench_scene(int n) {
  Scene s = parse_scene_string("", "bench");
  s.scene.n_particles = n;
  return s;
}

// A ready system (particles, contacts, stepper with its neighbour list built).
template <class Tweak = void (*)(InteractionParams&)>
inline std::unique_ptr<testing::TestSystem> make_bench_system(const Scene& s, Layout layout,
                                                               StepperOptions opt = StepperOptions{},
                                                               Tweak tweak = [](InteractionParams&) {}) {
  const HostScene& h = host_scene(s, layout);
  opt.dt = s.time.dt;
  return testing::make_system(s, h.x, {}, {}, {}, h.L, opt, tweak);
}

// Counters every benchmark reports: particles, and particle-steps per second.
inline void report_particles(benchmark::State& state, int n) {
  state.counters["N"] = n;
  state.SetItemsProcessed(int64_t(state.iterations()) * n);
}

// 1e3, 1e4, 1e5, 1e6 (the last only where the kernel's memory allows).
inline void sizes(benchmark::internal::Benchmark* b, int max_exp = 6) {
  for (int e = 3; e <= max_exp; ++e) b->Arg(int(std::lround(std::pow(10.0, e))));
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}
inline void all_sizes(benchmark::internal::Benchmark* b) { sizes(b); }
inline void sizes_to_1e5(benchmark::internal::Benchmark* b) { sizes(b, 5); }

}  // namespace coagflow::bench
