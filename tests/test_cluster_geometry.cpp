// Cluster geometry and summary (kernels/cluster_geometry.hpp,
// drivers/cluster_stats.hpp): analytic radii of gyration, invariance under
// periodic translation, percolation, wall attachment, the z- and number
// averages from their definitions, and the fractal dimension of chains and
// compact blobs.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "drivers/cluster_stats.hpp"
#include "core/contacts.hpp"
#include "core/particles.hpp"

using namespace coagflow;

namespace {

constexpr double kR = 1e-6;  // m
// Relative tolerances: round-off of the build's Real (positions are Real).
constexpr bool kSingle = sizeof(Real) == sizeof(float);
constexpr double kTight = kSingle ? 2e-5 : 1e-12;
constexpr double kLoose = kSingle ? 1e-4 : 1e-9;
constexpr double kContactSlack = kSingle ? 1e-4 : 1e-9;

// A configuration described on the host in unwrapped coordinates; bonds are
// found by brute force (touching within kContactSlack, minimum image).
struct Scene {
  double L;
  std::vector<double> x;  // unwrapped, 3 per particle
  std::vector<double> radius;
  std::vector<int> on_wall;
  std::vector<std::vector<int>> members;  // clusters as built, for references

  explicit Scene(double L_) : L(L_) {}
  int size() const { return int(radius.size()); }
  // Adds a group of particles (one intended cluster) and returns its index.
  int add_group(const std::vector<double>& pos, const std::vector<double>& radii) {
    std::vector<int> ids;
    for (size_t k = 0; k < radii.size(); ++k) {
      ids.push_back(size());
      for (int c = 0; c < 3; ++c) x.push_back(pos[3 * k + c]);
      radius.push_back(radii[k]);
      on_wall.push_back(0);
    }
    members.push_back(ids);
    return int(members.size()) - 1;
  }
};

struct Device {
  Particles P;
  ContactStore C;
  IntView labels, wall_attached;
};

Device upload(const Scene& s) {
  const int n = s.size();
  Device d{Particles(n), ContactStore(n), IntView("labels", n), IntView("wall_attached", n)};
  auto hx = Kokkos::create_mirror_view(d.P.x);
  auto hr = Kokkos::create_mirror_view(d.P.radius);
  auto hp = Kokkos::create_mirror_view(d.C.partner);
  auto hw = Kokkos::create_mirror_view(d.C.wall_contact);
  Kokkos::deep_copy(hp, -1);
  auto wrap = [&](double p) { return p - s.L * std::floor(p / s.L); };
  for (int i = 0; i < n; ++i) {
    hx(i, 0) = wrap(s.x[3 * i + 0]);
    hx(i, 1) = s.x[3 * i + 1];
    hx(i, 2) = wrap(s.x[3 * i + 2]);
    hr(i) = s.radius[i];
    hw(i) = s.on_wall[i];
  }
  std::vector<int> degree(n, 0);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      double r2 = 0;
      for (int c = 0; c < 3; ++c) {
        double dd = hx(j, c) - hx(i, c);
        if (c != 1) dd -= s.L * std::rint(dd / s.L);
        r2 += dd * dd;
      }
      const double contact = s.radius[i] + s.radius[j];
      if (r2 < contact * contact * (1 + kContactSlack)) {
        EXPECT_LT(degree[i], kMaxContacts);
        EXPECT_LT(degree[j], kMaxContacts);
        hp(i, degree[i]++) = j;
        hp(j, degree[j]++) = i;
      }
    }
  Kokkos::deep_copy(d.P.x, hx);
  Kokkos::deep_copy(d.P.radius, hr);
  Kokkos::deep_copy(d.C.partner, hp);
  Kokkos::deep_copy(d.C.wall_contact, hw);
  return d;
}

ClusterSummary analyse(const Scene& s, Device* keep = nullptr) {
  Device d = upload(s);
  const ClusterSummary summary = analyse_clusters(d.P, d.C, Box{Real(s.L)}, d.labels, d.wall_attached);
  if (keep) *keep = d;
  return summary;
}

// Reference R_g^2 of a group straight from the definition (unwrapped input).
double reference_Rg2(const Scene& s, const std::vector<int>& ids) {
  double cm[3] = {0, 0, 0}, R2 = 0;
  for (int i : ids) {
    for (int c = 0; c < 3; ++c) cm[c] += s.x[3 * i + c] / ids.size();
    R2 += s.radius[i] * s.radius[i] / ids.size();
  }
  double sum = 0;
  for (int i : ids)
    for (int c = 0; c < 3; ++c) sum += (s.x[3 * i + c] - cm[c]) * (s.x[3 * i + c] - cm[c]) / ids.size();
  return sum + 0.6 * R2;
}

// Straight chain of touching equal spheres along a direction.
std::vector<double> chain(int i, double R, const double start[3], const double dir[3]) {
  std::vector<double> p;
  for (int k = 0; k < i; ++k)
    for (int c = 0; c < 3; ++c) p.push_back(start[c] + 2 * R * k * dir[c]);
  return p;
}

// m x m x m simple cubic block of touching spheres.
std::vector<double> cube(int m, double R, const double start[3]) {
  std::vector<double> p;
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b)
      for (int c = 0; c < m; ++c) {
        p.push_back(start[0] + 2 * R * a);
        p.push_back(start[1] + 2 * R * b);
        p.push_back(start[2] + 2 * R * c);
      }
  return p;
}

// Regular tetrahedron of touching spheres (edge 2R) around a centre.
std::vector<double> tetrahedron(double R, const double centre[3]) {
  const double h = 2 * R / std::sqrt(8.0);  // vertices at (±h, ±h, ±h) with even sign count
  const int signs[4][3] = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  std::vector<double> p;
  for (const auto& s : signs)
    for (int c = 0; c < 3; ++c) p.push_back(centre[c] + h * s[c]);
  return p;
}

// A random branched aggregate of touching spheres (each new sphere touches
// a random earlier one, no overlaps), for the translation test.
std::vector<double> random_aggregate(int i, double R, const double start[3], unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0, 1);
  std::vector<double> p(start, start + 3);
  while (int(p.size()) < 3 * i) {
    const int parent = std::uniform_int_distribution<int>(0, int(p.size()) / 3 - 1)(rng);
    double d[3] = {gauss(rng), gauss(rng), gauss(rng)};
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    double q[3];
    for (int c = 0; c < 3; ++c) q[c] = p[3 * parent + c] + 2 * R * d[c] / len;
    bool free = true;
    for (size_t k = 0; k < p.size() / 3 && free; ++k) {
      if (int(k) == parent) continue;
      double r2 = 0;
      for (int c = 0; c < 3; ++c) r2 += (q[c] - p[3 * k + c]) * (q[c] - p[3 * k + c]);
      free = r2 > 4 * R * R * 1.01;
    }
    if (free) p.insert(p.end(), q, q + 3);
  }
  return p;
}

std::vector<double> shifted(std::vector<double> p, double dx, double dy, double dz) {
  for (size_t k = 0; k < p.size(); k += 3) {
    p[k] += dx;
    p[k + 1] += dy;
    p[k + 2] += dz;
  }
  return p;
}

double rel(double a, double b) { return std::fabs(a - b) / std::fabs(b); }

}  // namespace

TEST(ClusterGeometry, SingleParticleHasRgOfItsSphere) {
  Scene s(20 * kR);
  s.add_group({5 * kR, 5 * kR, 5 * kR}, {kR});
  const ClusterSummary sum = analyse(s);
  EXPECT_EQ(sum.n_clusters, 1);
  EXPECT_EQ(sum.n_p, 0);
  EXPECT_EQ(sum.largest, 1);
  EXPECT_LT(rel(sum.Rg_z, std::sqrt(0.6) * kR), kTight);
  EXPECT_TRUE(std::isnan(sum.Rg_n));  // no cluster of size >= 2
  for (double r : sum.largest_principal_radii) EXPECT_LT(rel(r, std::sqrt(0.2) * kR), kTight);
}

TEST(ClusterGeometry, StraightChainsHaveTheAnalyticRg) {
  const double dir[3] = {1 / std::sqrt(3.0), 1 / std::sqrt(3.0), 1 / std::sqrt(3.0)};
  for (int i : {2, 3, 7, 20}) {
    Scene s(200 * kR);
    const double start[3] = {3 * kR, 3 * kR, 3 * kR};
    s.add_group(chain(i, kR, start, dir), std::vector<double>(i, kR));
    const ClusterSummary sum = analyse(s);
    ASSERT_EQ(sum.n_clusters, 1);
    const double Rg2 = (2 * kR) * (2 * kR) * (double(i) * i - 1) / 12 + 0.6 * kR * kR;
    EXPECT_LT(rel(sum.Rg_z, std::sqrt(Rg2)), kTight) << i;
    EXPECT_LT(rel(sum.Rg_n, std::sqrt(Rg2)), kTight) << i;
    // Principal radii: the chain's axis, and the spheres' own extent across it.
    EXPECT_LT(rel(sum.largest_principal_radii[0], std::sqrt(Rg2 - 0.4 * kR * kR)), kLoose) << i;
    EXPECT_LT(rel(sum.largest_principal_radii[1], std::sqrt(0.2) * kR), kSingle ? 1e-3 : 1e-6) << i;
    EXPECT_LT(rel(sum.largest_principal_radii[2], std::sqrt(0.2) * kR), kSingle ? 1e-3 : 1e-6) << i;
  }
}

TEST(ClusterGeometry, RegularTetrahedronHasTheAnalyticRg) {
  Scene s(20 * kR);
  const double centre[3] = {10 * kR, 10 * kR, 10 * kR};
  s.add_group(tetrahedron(kR, centre), std::vector<double>(4, kR));
  const ClusterSummary sum = analyse(s);
  ASSERT_EQ(sum.n_clusters, 1);
  // Every vertex lies at the circumradius a sqrt(6)/4 (edge a = 2R) from the centre.
  const double circum = 2 * kR * std::sqrt(6.0) / 4;
  const double Rg2 = circum * circum + 0.6 * kR * kR;
  EXPECT_LT(rel(sum.Rg_z, std::sqrt(Rg2)), kTight);
  // Tetrahedral symmetry: an isotropic gyration tensor.
  EXPECT_LT(sum.mean_asphericity, kTight);
  for (double r : sum.largest_principal_radii) EXPECT_LT(rel(r * r, Rg2 / 3), kLoose);
}

TEST(ClusterGeometry, TranslationAcrossThePeriodicBoundaryKeepsRg) {
  const double L = 30 * kR;
  const double start[3] = {0, 0, 0};
  const std::vector<double> agg = random_aggregate(40, kR, start, 3);
  std::vector<double> radii(40, kR);
  // Centred in the box, then straddling x, z and the (x, z) corner, and
  // shifted by whole box lengths.
  const double shifts[][3] = {{15 * kR, 15 * kR, 15 * kR}, {0.3 * kR, 15 * kR, 15 * kR},
                              {15 * kR, 15 * kR, -0.2 * kR}, {L - 0.1 * kR, 15 * kR, 0.05 * kR},
                              {3 * L + 0.5 * kR, 15 * kR, -2 * L + 0.7 * kR}};
  std::vector<ClusterSummary> sums;
  for (const auto& d : shifts) {
    Scene s(L);
    s.add_group(shifted(agg, d[0], d[1], d[2]), radii);
    sums.push_back(analyse(s));
    ASSERT_EQ(sums.back().n_clusters, 1);
    EXPECT_EQ(sums.back().n_percolating, 0);
  }
  Scene ref(L);
  ref.add_group(agg, radii);
  const double Rg = std::sqrt(reference_Rg2(ref, ref.members[0]));
  for (const auto& sum : sums) {
    EXPECT_LT(rel(sum.Rg_z, Rg), kTight);
    for (int k = 0; k < 3; ++k)
      EXPECT_LT(rel(sum.largest_principal_radii[k], sums[0].largest_principal_radii[k]), kLoose);
  }
}

TEST(ClusterGeometry, CentreIsWrappedIntoTheBox) {
  const double L = 30 * kR;
  const double dir[3] = {1, 0, 0};
  const double start[3] = {L - 3 * kR, 10 * kR, 0.5 * kR};  // chain of 4 spans x = L-3R .. L+3R
  Scene s(L);
  s.add_group(chain(4, kR, start, dir), std::vector<double>(4, kR));
  Device d = upload(s);
  const Box box{Real(L)};
  ImageView images("images", s.size());
  label_clusters_with_images(d.C, s.size(), d.P.x, box, d.labels, images);
  ClusterTable t = measure_clusters(d.P, d.C, box, d.labels, images);
  ASSERT_EQ(t.n_clusters, 1);
  auto centre = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), t.centre);
  // The unwrapped centre is at L: wrapped to 0 (or, by rounding, just below L).
  EXPECT_GE(centre(0, 0), 0.0);
  EXPECT_LT(centre(0, 0), L);
  EXPECT_NEAR(std::fmin(centre(0, 0), L - centre(0, 0)), 0.0, kLoose * L);
  EXPECT_NEAR(centre(0, 1), 10 * kR, kLoose * L);
  EXPECT_NEAR(centre(0, 2), 0.5 * kR, kLoose * L);
}

TEST(ClusterGeometry, RingWrappingTheBoxPercolatesAndIsExcluded) {
  // m touching spheres with spacing L/m = 2R along x: the last touches the
  // first across the boundary, a bond cycle with winding 1.
  const int m = 12;
  const double L = 2 * kR * m;
  const double dir[3] = {1, 0, 0};
  const double start[3] = {0.5 * kR, 5 * kR, 7 * kR};
  Scene s(L);
  s.add_group(chain(m, kR, start, dir), std::vector<double>(m, kR));
  s.add_group({3 * kR, 15 * kR, 3 * kR}, {kR});  // a free particle
  const ClusterSummary sum = analyse(s);
  EXPECT_EQ(sum.n_clusters, 2);
  EXPECT_EQ(sum.n_percolating, 1);
  EXPECT_EQ(sum.largest, m);
  EXPECT_EQ(sum.n_p, m);
  EXPECT_LT(rel(sum.Rg_z, std::sqrt(0.6) * kR), kTight);  // the free particle only
  EXPECT_TRUE(std::isnan(sum.Rg_n));
  EXPECT_TRUE(std::isnan(sum.largest_principal_radii[0]));
}

TEST(ClusterGeometry, RingWrappingInZPercolates) {
  const int m = 10;
  const double L = 2 * kR * m;
  const double dir[3] = {0, 0, 1};
  const double start[3] = {4 * kR, 5 * kR, 0.3 * kR};
  Scene s(L);
  s.add_group(chain(m, kR, start, dir), std::vector<double>(m, kR));
  EXPECT_EQ(analyse(s).n_percolating, 1);
}

TEST(ClusterGeometry, ClosedRingAcrossTheCornerDoesNotPercolate) {
  // A hexagonal ring of touching spheres (cycle with zero winding) centred
  // on the (x, z) corner of the box.
  const double L = 20 * kR;
  std::vector<double> p;
  for (int k = 0; k < 6; ++k) {
    const double a = k * kPi / 3;
    p.push_back(2 * kR * std::cos(a));  // circumradius of a hexagon = its edge
    p.push_back(10 * kR);
    p.push_back(2 * kR * std::sin(a));
  }
  Scene s(L);
  s.add_group(p, std::vector<double>(6, kR));
  const ClusterSummary sum = analyse(s);
  EXPECT_EQ(sum.n_clusters, 1);
  EXPECT_EQ(sum.n_percolating, 0);
  EXPECT_LT(rel(sum.Rg_z, std::sqrt(reference_Rg2(s, s.members[0]))), kTight);
}

TEST(ClusterGeometry, WallAttachmentSpreadsThroughTheCluster) {
  const double L = 40 * kR;
  const double x1[3] = {5 * kR, kR, 5 * kR}, x2[3] = {20 * kR, 10 * kR, 20 * kR};
  const double up[3] = {0, 1, 0}, along[3] = {1, 0, 0};
  Scene s(L);
  s.add_group(chain(3, kR, x1, up), std::vector<double>(3, kR));     // a column standing on the wall
  s.add_group(chain(3, kR, x2, along), std::vector<double>(3, kR));  // a free trimer
  s.add_group({30 * kR, kR, 30 * kR}, {kR});                         // a single on the wall
  s.add_group({30 * kR, 20 * kR, 10 * kR}, {kR});                    // a free single
  s.on_wall[s.members[0][0]] = 1;
  s.on_wall[s.members[2][0]] = 1;
  Device d;
  const ClusterSummary sum = analyse(s, &d);
  EXPECT_EQ(sum.n_clusters, 4);
  EXPECT_EQ(sum.n_p, 6);
  EXPECT_EQ(sum.n_w, 4);
  auto attached = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), d.wall_attached);
  auto labels = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), d.labels);
  const int expected[] = {1, 1, 1, 0, 0, 0, 1, 0};
  for (int i = 0; i < s.size(); ++i) EXPECT_EQ(attached(i), expected[i]) << i;
  const int expected_labels[] = {0, 0, 0, 3, 3, 3, 6, 7};
  for (int i = 0; i < s.size(); ++i) EXPECT_EQ(labels(i), expected_labels[i]) << i;
}

TEST(ClusterGeometry, AveragesMatchTheirDefinitionsOnAMixedScene) {
  // Polydisperse singles, an unequal dimer, a chain, a tetrahedron and a
  // random aggregate straddling the boundary.
  const double L = 60 * kR;
  Scene s(L);
  s.add_group({10 * kR, 10 * kR, 10 * kR}, {kR});
  s.add_group({20 * kR, 10 * kR, 10 * kR}, {1.5 * kR});
  s.add_group({10 * kR, 20 * kR, 20 * kR, 10 * kR, 20 * kR, 20 * kR + 1.8 * kR}, {kR, 0.8 * kR});
  const double start[3] = {30 * kR, 30 * kR, 40 * kR}, dir[3] = {0, 0.6, 0.8};
  s.add_group(chain(5, kR, start, dir), std::vector<double>(5, kR));
  const double centre[3] = {45 * kR, 45 * kR, 10 * kR};
  s.add_group(tetrahedron(kR, centre), std::vector<double>(4, kR));
  const double origin[3] = {0.2 * kR, 20 * kR, 50 * kR};
  s.add_group(random_aggregate(15, kR, origin, 11), std::vector<double>(15, kR));

  double z_num = 0, z_den = 0, n_num = 0, n_den = 0;
  int n_p = 0;
  for (const auto& ids : s.members) {
    const double i = double(ids.size());
    const double Rg2 = reference_Rg2(s, ids);
    z_num += i * i * Rg2;
    z_den += i * i;
    if (ids.size() >= 2) {
      n_num += Rg2;
      n_den += 1;
      n_p += int(ids.size());
    }
  }
  const ClusterSummary sum = analyse(s);
  ASSERT_EQ(sum.n_clusters, int(s.members.size()));
  EXPECT_EQ(sum.n_p, n_p);
  EXPECT_EQ(sum.n_w, 0);
  EXPECT_EQ(sum.n_percolating, 0);
  EXPECT_EQ(sum.largest, 15);
  EXPECT_LT(rel(sum.Rg_z, std::sqrt(z_num / z_den)), kTight);
  EXPECT_LT(rel(sum.Rg_n, std::sqrt(n_num / n_den)), kTight);
  // Histogram: two singles and one cluster each of sizes 2, 4, 5, 15.
  ASSERT_EQ(sum.size_histogram.size(), 16u);
  for (int i = 0; i <= 15; ++i) {
    const int want = i == 1 ? 2 : (i == 2 || i == 4 || i == 5 || i == 15) ? 1 : 0;
    EXPECT_EQ(sum.size_histogram[i], want) << i;
  }
}

TEST(ClusterGeometry, FractalDimensionOfChainsIsOne) {
  Scene s(400 * kR);
  const double dir[3] = {1, 0, 0};
  int row = 0;
  for (int i : {3, 5, 10, 20, 40}) {
    const double start[3] = {5 * kR, (5 + 5 * row) * kR, (5 + 7 * row) * kR};
    s.add_group(chain(i, kR, start, dir), std::vector<double>(i, kR));
    ++row;
  }
  const ClusterSummary sum = analyse(s);
  ASSERT_EQ(sum.n_clusters, 5);
  EXPECT_NEAR(sum.fractal_dimension, 1.0, 0.1);
  EXPECT_GT(sum.mean_asphericity, 0.9);  // rods
}

TEST(ClusterGeometry, FractalDimensionOfCompactBlobsIsThree) {
  Scene s(400 * kR);
  int row = 0;
  for (int m : {3, 4, 5, 6}) {
    const double start[3] = {(5 + 20 * row) * kR, 5 * kR, 5 * kR};
    s.add_group(cube(m, kR, start), std::vector<double>(m * m * m, kR));
    ++row;
  }
  const ClusterSummary sum = analyse(s);
  ASSERT_EQ(sum.n_clusters, 4);
  EXPECT_NEAR(sum.fractal_dimension, 3.0, 0.3);
  EXPECT_LT(sum.mean_asphericity, kTight);  // cubes are isotropic
}

TEST(ClusterGeometry, FractalDimensionNeedsTwoDistinctSizes) {
  Scene s(100 * kR);
  const double dir[3] = {1, 0, 0};
  const double a[3] = {5 * kR, 5 * kR, 5 * kR}, b[3] = {5 * kR, 30 * kR, 30 * kR};
  s.add_group(chain(4, kR, a, dir), std::vector<double>(4, kR));
  s.add_group(chain(4, kR, b, dir), std::vector<double>(4, kR));
  EXPECT_TRUE(std::isnan(analyse(s).fractal_dimension));
}

TEST(ClusterGeometry, AnEmptySystemGivesAnEmptySummary) {
  Scene s(10 * kR);
  const ClusterSummary sum = analyse(s);
  EXPECT_EQ(sum.n_clusters, 0);
  EXPECT_EQ(sum.largest, 0);
  EXPECT_TRUE(std::isnan(sum.Rg_z));
}
