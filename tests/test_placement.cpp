// Random placement: no overlaps, the requested volume fraction, gaps to
// walls and neighbours, reproducible from the seed; CSV input checks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "core/placement.hpp"
#include "drivers/positions_file.hpp"

using namespace coagflow;

namespace {
double min_surface_gap(const HostConfiguration& c, double L) {
  double g = 1e300;
  const int n = c.size();
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      double d2 = 0;
      for (int k = 0; k < 3; ++k) {
        double d = c.x[3 * j + k] - c.x[3 * i + k];
        if (k != 1) d -= L * std::round(d / L);
        d2 += d * d;
      }
      g = std::min(g, std::sqrt(d2) - c.radius[i] - c.radius[j]);
    }
  return g;
}
}  // namespace

TEST(Placement, NoOverlapsGapsAndVolumeFraction) {
  for (double phi : {0.09, 0.3}) {
    PlacementRequest req;
    req.n = 1000;
    req.radius = 125e-9;
    req.min_gap = 0.05 * req.radius;
    req.L = std::cbrt(req.n * 4.0 / 3.0 * M_PI * std::pow(req.radius, 3) / phi);
    req.seed = 7;
    const HostConfiguration c = random_placement(req);
    ASSERT_EQ(c.size(), req.n);
    EXPECT_GE(min_surface_gap(c, req.L), req.min_gap * (1 - 1e-12));
    double vol = 0;
    for (int i = 0; i < c.size(); ++i) {
      vol += 4.0 / 3.0 * M_PI * std::pow(c.radius[i], 3);
      EXPECT_GE(c.x[3 * i + 1] - c.radius[i], req.min_gap * (1 - 1e-12));
      EXPECT_LE(c.x[3 * i + 1] + c.radius[i], req.L - req.min_gap * (1 - 1e-12));
      EXPECT_GE(c.x[3 * i], 0);
      EXPECT_LT(c.x[3 * i], req.L);
      EXPECT_GE(c.x[3 * i + 2], 0);
      EXPECT_LT(c.x[3 * i + 2], req.L);
    }
    EXPECT_NEAR(vol / std::pow(req.L, 3), phi, 1e-12);
    EXPECT_EQ(validate_configuration(c, req.L, 0.0), "");
  }
}

TEST(Placement, SameSeedSamePositionsOtherSeedOther) {
  PlacementRequest req;
  req.n = 300;
  req.radius = 1.0;
  req.L = 20;
  req.min_gap = 0.05;
  req.seed = 42;
  const auto a = random_placement(req), b = random_placement(req);
  EXPECT_EQ(a.x, b.x);
  req.seed = 43;
  EXPECT_NE(a.x, random_placement(req).x);
}

TEST(Placement, PolydisperseRadiiSpreadAndStillNoOverlap) {
  PlacementRequest req;
  req.n = 500;
  req.radius = 1.0;
  req.radius_spread = 0.2;
  req.L = 25;
  req.min_gap = 0.05;
  const auto c = random_placement(req);
  double s = 0, s2 = 0;
  for (double r : c.radius) s += r, s2 += r * r;
  const double mean = s / c.size(), sd = std::sqrt(s2 / c.size() - mean * mean);
  EXPECT_NEAR(mean, 1.0, 0.05);
  EXPECT_NEAR(sd / mean, 0.2, 0.05);
  EXPECT_GE(min_surface_gap(c, req.L), 0.05 * (1 - 1e-12));
}

TEST(Placement, ImpossiblePackingIsAClearError) {
  PlacementRequest req;
  req.n = 2000;
  req.radius = 1.0;
  req.L = 20;  // phi = 1.05
  req.min_gap = 0.05;
  try {
    random_placement(req);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("volume_fraction"), std::string::npos) << e.what();
  }
}

TEST(PositionsCsv, ReadsHeaderAndVelocitiesAndRejectsBadInput) {
  const std::string path = std::string(COAGFLOW_BINARY_DIR) + "/test_positions.csv";
  {
    std::ofstream f(path);
    f << "x,y,z,vx,vy,vz\n1e-6,1e-6,1e-6,0.1,0,0\n2e-6,1e-6,1e-6,0,0.2,0\n";
  }
  const auto c = read_positions_csv(path, 125e-9);
  ASSERT_EQ(c.size(), 2);
  EXPECT_TRUE(c.has_velocity);
  EXPECT_DOUBLE_EQ(c.x[3], 2e-6);
  EXPECT_DOUBLE_EQ(c.v[4], 0.2);
  EXPECT_EQ(validate_configuration(c, 4e-6, 0.01), "");
  // Outside the box, through a wall, overlapping.
  EXPECT_NE(validate_configuration(c, 1.5e-6, 0.01).find("outside"), std::string::npos);
  HostConfiguration wall = c;
  wall.x[1] = 0.5e-7;
  EXPECT_NE(validate_configuration(wall, 4e-6, 0.01).find("wall"), std::string::npos);
  HostConfiguration ov = c;
  ov.x[3] = 1e-6 + 2 * 125e-9 * 0.98;
  EXPECT_NE(validate_configuration(ov, 4e-6, 0.01).find("overlap"), std::string::npos);
  {
    std::ofstream f(path);
    f << "x,y,z\n1e-6,1e-6\n";
  }
  EXPECT_THROW(read_positions_csv(path, 125e-9), std::invalid_argument);
  {
    std::ofstream f(path);
    f << "1e-6,1e-6,abc\n";
  }
  EXPECT_THROW(read_positions_csv(path, 125e-9), std::invalid_argument);
  std::remove(path.c_str());
}
