// Whole two-way runs of non-adhesive, repulsive spheres in shear (no DLVO,
// no adhesion; Hertz contacts, normal lubrication, hydration walls):
//  - the run's x-momentum balance closes (drivers/momentum_balance.hpp:
//    the fluid's and the particles' momentum change against the impulse of
//    the walls, the pressure and the body force) to 1e-5 of the upper
//    wall's impulse at every output row;
//  - the upper-wall viscometer and the bulk stress read the same viscosity
//    (within 2 %), and a dilute suspension reads Einstein's 1 + 2.5 phi
//    from both (within 0.3 phi, the issue's bound);
//  - with contacts and lubrication (phi = 0.2) the pairs carry a share of
//    the stress, and wall and bulk still agree.
// Leaving the stresslet out of the fluid makes the wall read about 1 while
// the bulk (the particles' stresslets) reads Einstein: the agreement fails.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/scene/scene_io.hpp"
#include "drivers/simulation.hpp"
#include "scratch_path.hpp"

namespace fs = std::filesystem;
using namespace coagflow;

namespace {

struct Series {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  std::vector<double> column(const std::string& name) const {
    size_t c = 0;
    while (c < names.size() && names[c] != name) ++c;
    EXPECT_LT(c, names.size()) << "no column " << name;
    std::vector<double> out;
    for (const auto& r : rows) out.push_back(c < r.size() ? r[c] : NAN);
    return out;
  }
};

Series read_series(const std::string& path) {
  std::ifstream in(path);
  Series s;
  std::string line;
  std::getline(in, line);
  std::stringstream head(line);
  for (std::string cell; std::getline(head, cell, ',');) s.names.push_back(cell);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) row.push_back(cell.empty() ? NAN : std::stod(cell));
    s.rows.push_back(row);
  }
  return s;
}

// Mean of a column over the rows with t >= t_from.
double mean_from(const Series& s, const std::string& name, double t_from) {
  const std::vector<double> t = s.column("t"), v = s.column(name);
  double sum = 0;
  int k = 0;
  for (size_t r = 0; r < t.size(); ++r)
    if (t[r] >= t_from && std::isfinite(v[r])) sum += v[r], ++k;
  EXPECT_GT(k, 3) << name;
  return k > 0 ? sum / k : NAN;
}

// The box of docs/viscosity.md (L = 24 R, a 9^3 grid), N spheres, G = 1e6.
Series run_suspension(int n_particles, double end_time, const std::string& name) {
  const std::string toml = R"(
[scene]
box = 3.0e-6
seed = 1
[particles]
radius = 125e-9
surface_energy = 0
hamaker = 0
surface_potential = 0
[walls]
lower = "repulsive"
[flow]
shear_rate = 1e6
coupling = "two-way"
[time]
dt = 2e-10
end_tGphi = 0
[output]
progress = false
snapshot_interval_tGphi = 1000
)";
  const double phi = n_particles * 4.0 / 3.0 * kPi * std::pow(125e-9, 3) / std::pow(3.0e-6, 3);
  Scene scene = parse_scene_string(toml, name + ".toml",
                                   {"scene.n_particles=" + std::to_string(n_particles),
                                    "time.end_time=" + std::to_string(end_time),
                                    "output.interval_tGphi=" + std::to_string(end_time * 1e6 * phi / 20)});
  RunOptions opt;
  opt.run_dir = coagflow::testing::scratch_path("suspension_" + name).string();
  opt.force = true;
  opt.progress = false;
  fs::remove_all(opt.run_dir);
  {
    Simulation sim(scene, opt);
    EXPECT_EQ(sim.run(), 0);
  }
  Series s = read_series(opt.run_dir + "/timeseries.csv");
  fs::remove_all(opt.run_dir);
  return s;
}

void expect_momentum_balance(const Series& s) {
  const std::vector<double> res = s.column("momentum_residual");
  ASSERT_GE(res.size(), 10u);
  for (size_t r = 1; r < res.size(); ++r) EXPECT_LT(std::fabs(res[r]), 1e-5) << "row " << r;
}

}  // namespace

TEST(SuspensionRun, DiluteSpheresReadEinsteinFromTheWallAndTheBulk) {
  const int n = 99;  // phi = 0.03
  const double phi = n * 4.0 / 3.0 * kPi * std::pow(125e-9, 3) / std::pow(3.0e-6, 3);
  const Series s = run_suspension(n, 6e-6, "dilute");
  expect_momentum_balance(s);
  const double wall = mean_from(s, "eta_r_window", 3e-6), bulk = mean_from(s, "eta_r_bulk", 3e-6);
  EXPECT_NEAR(wall, 1 + 2.5 * phi, 0.3 * phi);
  EXPECT_NEAR(bulk, 1 + 2.5 * phi, 0.3 * phi);
  EXPECT_NEAR(wall, bulk, 0.02 * wall);
  // The fluid's own share is eta G (no-slip walls), the stresslets' 2.5 phi eta G.
  EXPECT_NEAR(mean_from(s, "sigma_xy_fluid", 3e-6), 1e3, 1e-3 * 1e3);
  EXPECT_NEAR(mean_from(s, "sigma_xy_stresslet", 3e-6), 2.5 * phi * 1e3, 0.1 * 2.5 * phi * 1e3);
}

TEST(SuspensionRun, ContactsAndLubricationStressTheWallAndTheBulkAlike) {
  const Series s = run_suspension(660, 3e-6, "dense");  // phi = 0.2
  expect_momentum_balance(s);
  const double wall = mean_from(s, "eta_r_window", 1.5e-6), bulk = mean_from(s, "eta_r_bulk", 1.5e-6);
  EXPECT_NEAR(wall, bulk, 0.02 * wall);
  EXPECT_GT(wall, 1.5);  // beyond Einstein's 1.5: the pairs' share
  EXPECT_GT(mean_from(s, "sigma_xy_interparticle", 1.5e-6), 0.05 * 1e3);
  for (const char* name : {"N1", "N2"}) EXPECT_TRUE(std::isfinite(mean_from(s, name, 1.5e-6))) << name;
}
