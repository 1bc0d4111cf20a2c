// Spatial sorting (core/spatial_sort.hpp): the permutation is a bijection in
// cell order, applying it moves every particle with its whole state, the
// contact tables stay symmetric with their partners renamed, the pair
// histories are turned to the new canonical orientation (checked
// dynamically: a permuted sheared cluster follows the unpermuted one to
// round-off), and a Simulation that sorts gives the run of one that does not.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <vector>

#include "core/spatial_sort.hpp"
#include "drivers/simulation.hpp"
#include "kernels/contact_seeding.hpp"
#include "kernels/laws/jkr.hpp"
#include "scratch_path.hpp"
#include "snapshot_reader.hpp"
#include "test_support.hpp"

using namespace coagflow;
namespace fs = std::filesystem;
using V = std::vector<double>;

namespace {

constexpr double kR = 125e-9;

template <class View>
auto host(const View& v) {
  return Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
}

IntView device_ints(const std::vector<int>& a) {
  IntView d("perm", a.size());
  auto h = Kokkos::create_mirror_view(d);
  for (size_t i = 0; i < a.size(); ++i) h(i) = a[i];
  Kokkos::deep_copy(d, h);
  return d;
}

Particles random_particles(int n, double L, unsigned seed) {
  Particles P(n);
  auto x = Kokkos::create_mirror_view(P.x);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0, 1);
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) x(i, d) = L * uni(rng);
  x(0, 1) = L;  // on the upper wall: the last cell takes it
  Kokkos::deep_copy(P.x, x);
  return P;
}

// Every particle in a small cube of touching spheres (bonded once seeded) plus
// a short chain, with random velocity kicks on top of the shear so that the
// sliding springs and rolling angles are loaded, not just rigid rotation.
struct Cluster {
  V x, v, om;
  double L = 12 * kR;
};
Cluster sheared_cluster(double G) {
  Cluster c;
  const double d = 2 * kR - 0.3e-9;  // centre distance: 0.3 nm overlap
  const double c0 = 0.5 * c.L - 0.5 * d;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int e = 0; e < 2; ++e) c.x.insert(c.x.end(), {c0 + a * d, c0 + b * d, c0 + e * d});
  for (int k = 1; k <= 3; ++k) c.x.insert(c.x.end(), {c0 + (1 + k) * d, c0 + d, c0});  // chain off one corner
  const int n = static_cast<int>(c.x.size() / 3);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> kick(0, 1);
  c.v.assign(3 * n, 0);
  c.om.assign(3 * n, 0);
  for (int i = 0; i < n; ++i) {
    c.v[3 * i] = G * c.x[3 * i + 1];
    for (int k = 0; k < 3; ++k) {
      c.v[3 * i + k] += 2e-3 * kick(rng);
      c.om[3 * i + k] += 2e4 * kick(rng);
    }
    c.om[3 * i + 2] -= 0.5 * G;
  }
  return c;
}

// Host state of one particle by id, and the pair histories keyed by the id
// pair (lower id first), turned to the orientation seen from the lower id.
struct ById {
  std::map<int, std::vector<double>> particle;
  std::map<std::pair<int, int>, std::vector<double>> pair;  // slide, roll, twist
};
ById state_by_id(const Particles& P, const ContactStore& C) {
  mirror_contact_histories(C);  // the higher index's slots take their copy
  ById s;
  auto id = host(P.id);
  auto x = host(P.x);
  auto v = host(P.v), om = host(P.omega), F = host(P.force), T = host(P.torque);
  auto R = host(P.radius), m = host(P.mass), I = host(P.inertia);
  auto wc = host(C.wall_contact);
  auto ws = host(C.wall_slide), wr = host(C.wall_roll);
  auto wt = host(C.wall_twist);
  auto partner = host(C.partner);
  auto slide = host(C.slide), roll = host(C.roll);
  auto twist = host(C.twist);
  for (int i = 0; i < P.n; ++i) {
    std::vector<double> row;
    for (int d = 0; d < 3; ++d)
      row.insert(row.end(), {x(i, d), v(i, d), om(i, d), F(i, d), T(i, d), ws(i, d), wr(i, d)});
    row.insert(row.end(), {R(i), m(i), I(i), double(wc(i)), wt(i)});
    s.particle[id(i)] = row;
    for (int k = 0; k < kMaxContacts; ++k) {
      const int j = partner(i, k);
      if (j < 0) continue;
      // Stored as seen from the lower index; seen from the lower id instead:
      const double sg = (i < j) == (id(i) < id(j)) ? 1.0 : -1.0;
      std::vector<double> h;
      for (int c = 0; c < 3; ++c) h.push_back(sg * slide(i, k, c));
      for (int c = 0; c < 3; ++c) h.push_back(sg * roll(i, k, c));
      h.push_back(twist(i, k));
      const auto key = std::make_pair(std::min(id(i), id(j)), std::max(id(i), id(j)));
      if (s.pair.count(key)) {
        EXPECT_EQ(s.pair[key], h) << "the two copies of a pair's history differ";
      }
      s.pair[key] = h;
    }
  }
  return s;
}

void expect_symmetric_tables(const ContactStore& C) {
  auto partner = host(C.partner);
  for (int i = 0; i < C.n; ++i)
    for (int k = 0; k < kMaxContacts; ++k) {
      const int j = partner(i, k);
      if (j < 0) continue;
      ASSERT_LT(j, C.n);
      int back = 0;
      for (int s = 0; s < kMaxContacts; ++s) back += partner(j, s) == i;
      EXPECT_EQ(back, 1) << "pair " << i << "-" << j << " is not in " << j << "'s table once";
    }
}

}  // namespace

TEST(SpatialSort, PermutationIsABijectionInCellOrderWithTiesInIndexOrder) {
  const double L = 40 * kR;
  const int n = 5000;
  Particles P = random_particles(n, L, 11);
  for (CellOrder order : {CellOrder::Morton, CellOrder::Lexicographic}) {
    const Real cell = 3 * kR;
    auto perm = host(spatial_sort_permutation(P, Box{L}, cell, order));
    auto keys = host(spatial_cell_keys(P, Box{L}, cell, order));
    std::vector<int> seen(n, 0);
    for (int k = 0; k < n; ++k) {
      ASSERT_GE(perm(k), 0);
      ASSERT_LT(perm(k), n);
      ++seen[perm(k)];
    }
    EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), n) << "not a bijection";
    int ties = 0;
    for (int k = 1; k < n; ++k) {
      ASSERT_LE(keys(perm(k - 1)), keys(perm(k))) << "not in cell order at " << k;
      if (keys(perm(k - 1)) == keys(perm(k))) {
        ++ties;
        EXPECT_LT(perm(k - 1), perm(k)) << "a tie is not in index order";
      }
    }
    EXPECT_GT(ties, 100);  // the tie rule was exercised
    // The inverse undoes it.
    auto inv = host(inverse_permutation(spatial_sort_permutation(P, Box{L}, cell, order)));
    for (int k = 0; k < n; ++k) EXPECT_EQ(inv(perm(k)), k);
  }
}

TEST(SpatialSort, CellKeysFollowMortonAndLexicographicOrder) {
  // Cells of L/4: particle at the centre of cell (cx, cy, cz).
  const double L = 4e-6, w = L / 4;
  const std::vector<std::array<int, 3>> cells = {{0, 0, 2}, {1, 1, 1}, {0, 1, 0}, {2, 0, 0}, {0, 0, 1}, {3, 3, 3}};
  Particles P(static_cast<int>(cells.size()));
  auto x = Kokkos::create_mirror_view(P.x);
  for (size_t i = 0; i < cells.size(); ++i)
    for (int d = 0; d < 3; ++d) x(i, d) = (cells[i][d] + 0.5) * w;
  Kokkos::deep_copy(P.x, x);
  auto morton = host(spatial_cell_keys(P, Box{L}, w, CellOrder::Morton));
  auto lex = host(spatial_cell_keys(P, Box{L}, w, CellOrder::Lexicographic));
  // Morton: bits interleaved x2 y2 z2 x1 y1 z1 (x most significant).
  const unsigned expect_morton[] = {8, 7, 2, 32, 1, 63};
  for (size_t i = 0; i < cells.size(); ++i) {
    EXPECT_EQ(morton(i), expect_morton[i]) << i;
    EXPECT_EQ(lex(i), unsigned((cells[i][0] * 4 + cells[i][1]) * 4 + cells[i][2])) << i;
  }
  // A sorted system sorts to the identity.
  Particles Q = random_particles(3000, L, 5);
  auto p1 = spatial_sort_permutation(Q, Box{L}, 0.1 * L);
  ContactStore C(Q.n);
  apply_permutation(Q, C, p1);
  auto p2 = host(spatial_sort_permutation(Q, Box{L}, 0.1 * L));
  for (int k = 0; k < Q.n; ++k) ASSERT_EQ(p2(k), k);
}

TEST(SpatialSort, ApplyPermutationMovesEveryParticleWithItsStateAndRenamesPartners) {
  Scene scene;
  scene.flow.shear_rate = 1e6;
  Cluster c = sheared_cluster(scene.flow.shear_rate);
  const int n = static_cast<int>(c.x.size() / 3);
  auto sys = coagflow::testing::make_system(scene, c.x, c.v, c.om, {}, c.L);
  seed_contacts(sys->P, sys->stepper->neighbors(), sys->C, sys->ip);
  sys->run(50);
  // Wall state by hand (no particle is at the wall): arbitrary but distinct values.
  {
    auto wc = Kokkos::create_mirror_view(sys->C.wall_contact);
    auto ws = Kokkos::create_mirror_view(sys->C.wall_slide);
    auto wt = Kokkos::create_mirror_view(sys->C.wall_twist);
    for (int i = 0; i < n; ++i) {
      wc(i) = i % 2;
      wt(i) = 1e-3 * i;
      for (int d = 0; d < 3; ++d) ws(i, d) = 1e-12 * (3 * i + d);
    }
    Kokkos::deep_copy(sys->C.wall_contact, wc);
    Kokkos::deep_copy(sys->C.wall_slide, ws);
    Kokkos::deep_copy(sys->C.wall_twist, wt);
  }
  const ById before = state_by_id(sys->P, sys->C);
  ASSERT_GE(before.pair.size(), 12u) << "the cluster is bonded";
  double max_slide = 0;
  for (const auto& [key, h] : before.pair) max_slide = std::max({max_slide, std::abs(h[0]), std::abs(h[1]), std::abs(h[2])});
  ASSERT_GT(max_slide, 0) << "springs are loaded";

  // A permutation that reverses some pairs and keeps others: a random shuffle.
  std::vector<int> shuffle(n);
  for (int i = 0; i < n; ++i) shuffle[i] = i;
  std::shuffle(shuffle.begin(), shuffle.end(), std::mt19937(3));
  apply_permutation(sys->P, sys->C, device_ints(shuffle));
  auto id = host(sys->P.id);
  for (int k = 0; k < n; ++k) EXPECT_EQ(id(k), shuffle[k]);  // ids were the identity
  const ById after = state_by_id(sys->P, sys->C);
  EXPECT_EQ(after.particle, before.particle);
  EXPECT_EQ(after.pair, before.pair);
  expect_symmetric_tables(sys->C);
  {  // Free slots hold relaxed springs, as reset_slot leaves them.
    auto partner = host(sys->C.partner);
    auto slide = host(sys->C.slide), roll = host(sys->C.roll);
    auto twist = host(sys->C.twist);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < kMaxContacts; ++k) {
        if (partner(i, k) >= 0) continue;
        for (int c = 0; c < 3; ++c) {
          EXPECT_EQ(slide(i, k, c), 0.0);
          EXPECT_EQ(roll(i, k, c), 0.0);
        }
        EXPECT_EQ(twist(i, k), 0.0);
      }
  }

  // A generic per-particle array follows along.
  RealView extra("extra", n);
  {
    auto h = Kokkos::create_mirror_view(extra);
    for (int i = 0; i < n; ++i) h(i) = 10.0 * i;
    Kokkos::deep_copy(extra, h);
  }
  permute_rows(extra, device_ints(shuffle));
  auto he = host(extra);
  for (int k = 0; k < n; ++k) EXPECT_EQ(he(k), 10.0 * shuffle[k]);
  EXPECT_THROW(permute_rows(RealView("short", n - 1), device_ints(shuffle)), std::invalid_argument);
}

// The history transform, dynamically: two copies of a sheared bonded cluster
// run 300 steps; one is then stored in reverse order (every pair changes
// orientation) and both run 400 more. Per id they must agree to round-off.
// Without the sign change of the sliding spring and rolling angle the
// permuted copy feels springs pulling the wrong way.
TEST(SpatialSort, ReversedClusterFollowsTheUnpermutedOneToRoundOff) {
  Scene scene;
  scene.flow.shear_rate = 1e6;
  const Cluster c = sheared_cluster(scene.flow.shear_rate);
  const int n = static_cast<int>(c.x.size() / 3);
  auto a = coagflow::testing::make_system(scene, c.x, c.v, c.om, {}, c.L);
  auto b = coagflow::testing::make_system(scene, c.x, c.v, c.om, {}, c.L);
  for (auto* s : {a.get(), b.get()}) {
    seed_contacts(s->P, s->stepper->neighbors(), s->C, s->ip);
    s->run(300);
  }
  // The springs are loaded (else the test could not see a sign error).
  const ById mid = state_by_id(a->P, a->C);
  double slide = 0, roll = 0;
  for (const auto& [key, h] : mid.pair) {
    slide = std::max({slide, std::abs(h[0]), std::abs(h[1]), std::abs(h[2])});
    roll = std::max({roll, std::abs(h[3]), std::abs(h[4]), std::abs(h[5])});
  }
  ASSERT_GT(slide, 1e-13) << "sliding springs (m)";
  ASSERT_GT(roll, 1e-7) << "rolling angles (rad)";

  std::vector<int> reverse(n);
  for (int k = 0; k < n; ++k) reverse[k] = n - 1 - k;
  apply_permutation(b->P, b->C, device_ints(reverse));
  b->stepper->rebuild_neighbors();
  a->run(400);
  b->run(400);

  const ById sa = state_by_id(a->P, a->C), sb = state_by_id(b->P, b->C);
  ASSERT_EQ(sa.pair.size(), sb.pair.size());
  auto xa = host(a->P.x), xb = host(b->P.x);
  auto wa = host(a->P.omega), wb = host(b->P.omega);
  auto ida = host(a->P.id), idb = host(b->P.id);
  std::vector<int> where_b(n);
  for (int k = 0; k < n; ++k) where_b[idb(k)] = k;
  // Positions relative to the cluster's first particle (the absolute ones are
  // dominated by the box), against the distance each one has moved.
  double dx_worst = 0, moved = 0, dw_worst = 0, w_scale = 0;
  for (int i = 0; i < n; ++i) {
    const int k = where_b[ida(i)];
    for (int d = 0; d < 3; ++d) {
      dx_worst = std::max(dx_worst, std::abs(xa(i, d) - xb(k, d)));
      double m = xa(i, d) - c.x[3 * ida(i) + d];
      if (d != 1) m -= c.L * std::round(m / c.L);  // periodic in x and z
      moved = std::max(moved, std::abs(m));
      dw_worst = std::max(dw_worst, double(std::abs(wa(i, d) - wb(k, d))));
      w_scale = std::max(w_scale, double(std::abs(wa(i, d))));
    }
  }
  RecordProperty("dx_over_moved", std::to_string(dx_worst / moved));
  RecordProperty("domega_relative", std::to_string(dw_worst / w_scale));
  std::printf("reversed vs unpermuted: |dx| = %.3e m of %.3e m moved (%.2e), |d omega| / omega = %.2e\n", dx_worst,
              moved, dx_worst / moved, dw_worst / w_scale);
  EXPECT_LT(dx_worst, 1e-12 * moved + 1e-12 * kR);
  EXPECT_LT(dw_worst, 1e-9 * w_scale);
  for (const auto& [key, h] : sa.pair) {
    ASSERT_TRUE(sb.pair.count(key));
    for (size_t q = 0; q < h.size(); ++q)
      EXPECT_NEAR(h[q], sb.pair.at(key)[q], 1e-8 * (std::abs(h[q]) + (q < 3 ? slide : q < 6 ? roll : 1e-6)))
          << "pair " << key.first << "-" << key.second << " entry " << q;
  }
}

namespace {

std::vector<std::vector<double>> read_timeseries(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) row.push_back(cell.empty() ? NAN : std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}


struct RunResult {
  std::vector<std::vector<double>> rows;
  V x_by_id, snapshot_x;
  long long sorts = 0;
};

RunResult run_scene(Scene scene, int sort_every, const std::string& name) {
  scene.time.sort_every = sort_every;
  RunOptions opt;
  opt.run_dir = coagflow::testing::scratch_path("sort_" + name).string();
  opt.force = true;
  opt.progress = false;
  fs::remove_all(opt.run_dir);
  RunResult r;
  {
    Simulation sim(scene, opt);
    EXPECT_EQ(sim.run(), 0);
    auto id = host(sim.particles().id);
    auto x = host(sim.particles().x);
    r.x_by_id.assign(3 * sim.particles().n, 0);
    for (int i = 0; i < sim.particles().n; ++i)
      for (int d = 0; d < 3; ++d) r.x_by_id[3 * id(i) + d] = x(i, d);
    r.sorts = sim.particle_sorts();
  }
  r.rows = read_timeseries(opt.run_dir + "/timeseries.csv");
  r.snapshot_x = coagflow::testing::last_snapshot_positions(opt.run_dir + "/snapshots.h5");
  fs::remove_all(opt.run_dir);
  return r;
}

void expect_same_run(const RunResult& a, const RunResult& b) {
  ASSERT_EQ(a.rows.size(), b.rows.size());
  ASSERT_GE(a.rows.size(), 4u);
  // Columns: 3 n_clusters, 4 n_p, 5 n_w, 6 Rg_z, 7 Rg_n, 10 kinetic_energy.
  for (size_t r = 0; r < a.rows.size(); ++r) {
    for (int c : {0, 3, 4, 5}) EXPECT_EQ(a.rows[r][c], b.rows[r][c]) << "row " << r << " column " << c;
    for (int c : {6, 7, 10}) {
      const double u = a.rows[r][c], w = b.rows[r][c];
      if (std::isnan(u)) EXPECT_TRUE(std::isnan(w));
      else EXPECT_NEAR(u, w, 1e-9 * std::abs(u)) << "row " << r << " column " << c;
    }
  }
  double worst = 0;
  for (size_t i = 0; i < a.x_by_id.size(); ++i) worst = std::max(worst, std::abs(a.x_by_id[i] - b.x_by_id[i]));
  EXPECT_LT(worst, 1e-15) << "positions by id differ by " << worst << " m";  // ~1e-9 of R: round-off
  // The snapshot is in id order whatever the storage order.
  ASSERT_EQ(b.snapshot_x.size(), b.x_by_id.size());
  for (size_t i = 0; i < b.x_by_id.size(); ++i) ASSERT_EQ(b.snapshot_x[i], b.x_by_id[i]) << i;
}

// Pairs of particles, half of them touching (bonded from the start, as a
// prepared aggregate is), half 0.5-2 nm apart (they snap in), in shear strong
// enough to break some bonds: bonds form and break within the run.
Scene small_scene() {
  Scene s;
  const int n = 240;
  const double L = 20 * kR;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uni(0, 1);
  V x;
  auto free_at = [&](double px, double py, double pz) {
    if (py < 1.2 * kR || py > L - 1.2 * kR) return false;
    for (size_t k = 0; k < x.size() / 3; ++k) {
      double dx = px - x[3 * k], dz = pz - x[3 * k + 2];
      dx -= L * std::round(dx / L);
      dz -= L * std::round(dz / L);
      const double dy = py - x[3 * k + 1];
      if (std::sqrt(dx * dx + dy * dy + dz * dz) < 2 * kR + 5e-9) return false;
    }
    return true;
  };
  while (static_cast<int>(x.size() / 3) < n) {
    const double px = L * uni(rng), py = L * uni(rng), pz = L * uni(rng);
    if (!free_at(px, py, pz)) continue;
    const double th = std::acos(2 * uni(rng) - 1), ph = 2 * kPi * uni(rng);
    const double u = 2 * kR + (uni(rng) < 0.5 ? 0.3e-9 * uni(rng) : 0.5e-9 + 1.5e-9 * uni(rng));
    double qx = px + u * std::sin(th) * std::cos(ph), qy = py + u * std::sin(th) * std::sin(ph),
           qz = pz + u * std::cos(th);
    qx -= L * std::floor(qx / L);
    qz -= L * std::floor(qz / L);
    if (!free_at(qx, qy, qz)) continue;
    x.insert(x.end(), {px, py, pz, qx, qy, qz});
  }
  // Read by every run of this process, removed when it ends.
  static const struct PositionsFile {
    std::string path = coagflow::testing::scratch_path("sort_pairs").string() + ".csv";
    ~PositionsFile() { std::remove(path.c_str()); }
  } file;
  const std::string& path = file.path;
  std::ofstream out(path);
  out.precision(17);
  out << "x,y,z\n";
  for (int i = 0; i < n; ++i) out << x[3 * i] << "," << x[3 * i + 1] << "," << x[3 * i + 2] << "\n";
  s.scene.positions = path;
  s.scene.n_particles = n;
  s.scene.box = L;
  s.flow.shear_rate = 4e6;  // ~20 F_C of shear force on a pair: bonds break
  s.time.end_tGphi = 0;
  s.time.max_steps = 1200;
  s.output.interval_tGphi = 0.004;  // a row every ~100 steps
  s.output.snapshot_interval_tGphi = 1;
  s.output.checkpoint_interval_s = 1e9;
  s.output.progress = false;
  return s;
}

}  // namespace

TEST(SpatialSort, SimulationThatSortsGivesTheSameTimeSeries) {
  const Scene s = small_scene();
  const RunResult off = run_scene(s, 0, "off");
  const RunResult every10 = run_scene(s, 10, "every10");
  EXPECT_EQ(off.sorts, 0);
  EXPECT_EQ(every10.sorts, 120);
  EXPECT_GT(off.rows.back()[4], 0) << "some particles cluster in the run (n_p > 0)";
  expect_same_run(off, every10);
}

// Two-way coupling keeps per-particle drag sums across the sub-steps of a
// fluid step, so sorting every 7 steps moves them mid-sum (25 sub-steps per fluid step here).
TEST(SpatialSort, TwoWaySimulationThatSortsGivesTheSameTimeSeries) {
  Scene s = small_scene();
  s.flow.coupling = "two-way";
  s.time.max_steps = 600;
  const RunResult off = run_scene(s, 0, "two_way_off");
  const RunResult every7 = run_scene(s, 7, "two_way_every7");
  EXPECT_EQ(every7.sorts, 86);
  expect_same_run(off, every7);
}

// A run that sorts and is resumed from its checkpoint (stored in sorted order
// with the ids) ends exactly where the uninterrupted run does: the sort
// schedule follows the absolute step count.
namespace {

// Largest per-id position difference (m) between an uninterrupted run of 400
// steps and one stopped at step 200 and resumed from its checkpoint.
double resume_difference(int sort_every, long long* sorts_after_resume) {
  Scene s = small_scene();
  s.time.max_steps = 400;
  const RunResult whole = run_scene(s, sort_every, "whole");
  s.time.max_steps = 200;
  s.time.sort_every = sort_every;
  RunOptions opt;
  opt.run_dir = coagflow::testing::scratch_path("sort_split").string();
  opt.force = true;
  opt.progress = false;
  fs::remove_all(opt.run_dir);
  { Simulation first(s, opt); EXPECT_EQ(first.run(), 0); }
  s.time.max_steps = 400;
  opt.resume = true;
  double worst = 0;
  {
    Simulation second(s, opt);
    EXPECT_EQ(second.run(), 0);
    *sorts_after_resume = second.particle_sorts();
    auto id = host(second.particles().id);
    auto x = host(second.particles().x);
    for (int i = 0; i < second.particles().n; ++i)
      for (int d = 0; d < 3; ++d) worst = std::max(worst, std::abs(x(i, d) - whole.x_by_id[3 * id(i) + d]));
  }
  const V snap = coagflow::testing::last_snapshot_positions(opt.run_dir + "/snapshots.h5");
  EXPECT_EQ(snap.size(), whole.snapshot_x.size());
  for (size_t i = 0; i < snap.size() && i < whole.snapshot_x.size(); ++i)
    worst = std::max(worst, std::abs(snap[i] - whole.snapshot_x[i]));
  fs::remove_all(opt.run_dir);
  return worst;
}

}  // namespace

// A run that sorts and is resumed from its checkpoint (stored in sorted order
// with the ids) ends where the uninterrupted run does, as closely as a run
// that never sorts: the sort schedule follows the absolute step count.
TEST(SpatialSort, ResumedSortingRunEndsInTheUninterruptedState) {
  long long sorts = 0;
  const double worst = resume_difference(70, &sorts);
  EXPECT_EQ(sorts, 3);  // steps 210, 280, 350
  std::printf("resume vs uninterrupted, sorting every 70 steps: %.3e m\n", worst);
  // A few units in the last place of a position (~1e-6 m); a resume without
  // sorting differs by as much (8e-22 m measured), a wrong order by ~R.
  EXPECT_LT(worst, 1e-20);
}
