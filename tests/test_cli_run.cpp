// End to end through the `coagflow` program: a run folder with every file,
// exit codes for bad input, no overwrite without --force, and a resumed run
// that ends in exactly the state of an uninterrupted one.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>
#include "snapshot_reader.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kBin = std::string(COAGFLOW_BINARY_DIR) + "/coagflow";
// Each test has a folder of its own, so that `ctest -j` can run them side by side.
std::string work_dir() {
  return std::string(COAGFLOW_BINARY_DIR) + "/test_cli_work/" +
         ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

int run(const std::string& args, std::string* err = nullptr) {
  const std::string errfile = work_dir() + "/stderr.txt";
  const int rc = std::system((kBin + " " + args + " > " + work_dir() + "/stdout.txt 2> " + errfile).c_str());
  if (err) {
    std::ifstream in(errfile);
    std::stringstream ss;
    ss << in.rdbuf();
    *err = ss.str();
  }
  return WEXITSTATUS(rc);
}

std::string write_scene(const std::string& name, const std::string& text) {
  const std::string path = work_dir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

const char* kSmallScene = R"(
[scene]
n_particles = 120
volume_fraction = 0.09
[flow]
shear_rate = 1e6
[time]
end_tGphi = 0
max_steps = 600
[output]
interval_tGphi = 0.002
snapshot_interval_tGphi = 0.005
)";


class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::remove_all(work_dir());
    fs::create_directories(work_dir());
  }
};

}  // namespace

TEST_F(Cli, RunWritesEveryFileOfTheRunFolder) {
  const std::string scene = write_scene("small.toml", kSmallScene);
  ASSERT_EQ(run("run " + scene + " -o " + work_dir() + "/a.run"), 0);
  for (const char* f : {"scene.toml", "timeseries.csv", "summary.json", "snapshots.h5", "snapshots.xdmf", "checkpoint.h5",
                        "log.txt"})
    EXPECT_TRUE(fs::exists(work_dir() + "/a.run/" + f)) << f;
  std::ifstream ts(work_dir() + "/a.run/timeseries.csv");
  std::string header;
  std::getline(ts, header);
  EXPECT_EQ(header.rfind("step,t,tGphi,n_clusters,n_p,n_w,Rg_z,Rg_n,largest_cluster,eta_r,kinetic_energy,max_overlap,steps_per_s", 0), 0u);
  int rows = 0;
  for (std::string line; std::getline(ts, line);) ++rows;
  EXPECT_EQ(rows, 4);  // steps 0, 222, 444 (every 0.002 tGphi) and the final 600
  // The resolved scene runs again as is.
  EXPECT_EQ(run("check " + work_dir() + "/a.run/scene.toml"), 0);
  // No temporary files are left behind.
  for (const auto& e : fs::directory_iterator(work_dir() + "/a.run"))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
}

TEST_F(Cli, ExitCodesAndMessages) {
  std::string err;
  EXPECT_EQ(run("run " + write_scene("bad.toml", "[particles]\nradius = -1\n") + " -o " + work_dir() + "/b.run", &err), 2);
  EXPECT_NE(err.find("particles.radius"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(work_dir() + "/b.run")) << "nothing may be written for a bad scene";
  EXPECT_EQ(run("check " + write_scene("typo.toml", "[flow]\nshear_rat = 1e5\n"), &err), 2);
  EXPECT_NE(err.find("shear_rate"), std::string::npos) << "did-you-mean suggestion: " << err;
  EXPECT_EQ(run("run " + work_dir() + "/missing.toml", &err), 2);
  EXPECT_EQ(run("frobnicate", &err), 2);
  EXPECT_EQ(run("--version", &err), 0);
}

TEST_F(Cli, ExistingRunFolderNeedsForce) {
  const std::string scene = write_scene("small.toml", kSmallScene);
  ASSERT_EQ(run("run " + scene + " -o " + work_dir() + "/c.run --set time.max_steps=100"), 0);
  std::string err;
  EXPECT_EQ(run("run " + scene + " -o " + work_dir() + "/c.run --set time.max_steps=100", &err), 2);
  EXPECT_NE(err.find("--force"), std::string::npos) << err;
  EXPECT_EQ(run("run " + scene + " -o " + work_dir() + "/c.run --set time.max_steps=100 --force"), 0);
}

TEST_F(Cli, ResumedRunEndsInTheStateOfAnUninterruptedOne) {
  const std::string scene = write_scene("small.toml", kSmallScene);
  ASSERT_EQ(run("run " + scene + " -o " + work_dir() + "/whole.run"), 0);
  ASSERT_EQ(run("run " + scene + " -o " + work_dir() + "/split.run --set time.max_steps=300"), 0);
  ASSERT_EQ(run("resume " + work_dir() + "/split.run --set time.max_steps=600"), 0);
  const auto a = coagflow::testing::last_snapshot_positions(work_dir() + "/whole.run/snapshots.h5");
  const auto b = coagflow::testing::last_snapshot_positions(work_dir() + "/split.run/snapshots.h5");
  ASSERT_EQ(a.size(), b.size());
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
  EXPECT_LT(worst, 1e-15) << "positions differ after resume by " << worst << " m";
  // Every row of the uninterrupted run is in the resumed run's time series with
  // the same values; the resumed one has one extra row where its first part ended.
  auto read_rows = [](const std::string& p) {
    std::ifstream in(p);
    std::string l;
    std::getline(in, l);
    std::map<long long, std::vector<std::string>> rows;
    while (std::getline(in, l)) {
      std::vector<std::string> cells;
      std::stringstream ss(l);
      for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
      rows[std::stoll(cells[0])] = cells;
    }
    return rows;
  };
  const auto whole = read_rows(work_dir() + "/whole.run/timeseries.csv");
  const auto split = read_rows(work_dir() + "/split.run/timeseries.csv");
  for (const auto& [step, cells] : whole) {
    ASSERT_TRUE(split.count(step)) << "row of step " << step << " missing after resume";
    for (int c : {3, 4, 5, 6, 10})  // n_clusters, n_p, n_w, Rg_z, kinetic_energy
      EXPECT_EQ(cells[c], split.at(step)[c]) << "step " << step << " column " << c;
  }
  EXPECT_LE(split.size(), whole.size() + 1);
  EXPECT_TRUE(split.count(300)) << "the first part's last row";
}

// The shipped scene files (quickstart, presets, the paper's base scenes) stay
// valid as the keys evolve; sweep files (a `base = ...` line) are run by
// `coagflow sweep` and checked through their base scene.
TEST_F(Cli, EveryShippedSceneFileChecks) {
  int checked = 0;
  for (const auto& entry : fs::recursive_directory_iterator(std::string(COAGFLOW_SOURCE_DIR) + "/examples")) {
    if (entry.path().extension() != ".toml") continue;
    std::ifstream in(entry.path());
    std::string line;
    bool sweep = false;
    while (std::getline(in, line)) sweep = sweep || line.rfind("base =", 0) == 0;
    if (sweep) continue;
    std::string err;
    EXPECT_EQ(run("check " + entry.path().string(), &err), 0) << entry.path() << ": " << err;
    ++checked;
  }
  EXPECT_GE(checked, 5);  // quickstart, three presets, the paper's base scenes
}
