// End to end through the `coagflow` program: a run folder with every file,
// exit codes for bad input and for an unstable run, no overwrite without
// --force, resumed runs (a stopped one, and a two-way one killed within a
// fluid step) that end in exactly the state of an uninterrupted one, every
// shipped scene and sweep file valid, subnormals flushed.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>
#include "drivers/checkpoint.hpp"
#include "snapshot_reader.hpp"
#include "tests/cli_support.hpp"

namespace fs = std::filesystem;
using coagflow::testing::read_file;
using coagflow::testing::run_coagflow;
using coagflow::testing::work_dir;
using coagflow::testing::write_scene;

namespace {

int run(const std::string& args, std::string* err = nullptr) { return run_coagflow(args, err); }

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

using Cli = coagflow::testing::CliTest;

// What differs between two checkpoints, compared to the bit ("" if nothing;
// the wall-clock statistics are not in a checkpoint).
std::string checkpoint_differences(const std::string& a_path, const std::string& b_path) {
  const coagflow::io::CheckpointData a = coagflow::io::read_checkpoint(a_path);
  const coagflow::io::CheckpointData b = coagflow::io::read_checkpoint(b_path);
  std::string found;
  if (a.step != b.step || a.time != b.time) found += "step or time; ";
  if (a.scene_toml != b.scene_toml) found += "scene; ";
  if (a.scalars != b.scalars) found += "scalars; ";
  for (const auto& [name, values] : a.real_arrays)
    if (!b.real_arrays.count(name) || values.size() != b.real_arrays.at(name).size() ||
        std::memcmp(values.data(), b.real_arrays.at(name).data(), values.size() * sizeof(double)) != 0)
      found += name + "; ";
  if (a.int_arrays != b.int_arrays) found += "integer arrays; ";
  return found;
}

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
  EXPECT_NE(err.find("missing.toml: cannot read the scene file (no such file)"), std::string::npos) << err;
  EXPECT_EQ(run("run /dev/null -o " + work_dir() + "/null.run", &err), 2);
  EXPECT_NE(err.find("/dev/null: cannot read the scene file (not a regular file"), std::string::npos) << err;
  EXPECT_EQ(run("check " + work_dir(), &err), 2);
  EXPECT_NE(err.find("(it is a folder)"), std::string::npos) << err;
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

// The shipped scene files (quickstart, presets, the paper's base scenes, the
// paper-scale study's scenes) stay valid as the keys evolve, and so does every
// point of every shipped sweep file (a file with a sweep's keys: `coagflow
// check` validates its points). The study's run folders hold resolved
// scenes of their own version: not these.
TEST_F(Cli, EveryShippedSceneAndSweepFileChecks) {
  int scenes = 0, sweeps = 0;
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(std::string(COAGFLOW_SOURCE_DIR) + "/examples"))
    if (entry.path().extension() == ".toml") files.push_back(entry.path());
  const std::string study = std::string(COAGFLOW_SOURCE_DIR) + "/study";
  for (const char* sub : {"", "/scenes", "/numerics"})
    for (const auto& entry : fs::directory_iterator(study + sub))
      if (entry.path().extension() == ".toml") files.push_back(entry.path());
  for (const fs::path& path : files) {
    std::string err, out;
    EXPECT_EQ(run_coagflow("check " + path.string(), &err, &out), 0) << path << ": " << err;
    if (out.find("valid sweep of") != std::string::npos) ++sweeps;
    else if (out.find("valid scene") != std::string::npos) ++scenes;
    else ADD_FAILURE() << path << ": neither a valid scene nor a valid sweep:\n" << out;
  }
  EXPECT_GE(scenes, 7);   // quickstart, three presets, the paper's base scenes, the study's two
  EXPECT_GE(sweeps, 29);  // the paper's studies, full size and CPU-sized, and the study's 12
}

// A scene that validates but blows up (the explicit step 8 times its
// hydration bound, no lubrication): exit 3, the guard's message with what to
// change, a run folder whose summary says so.
TEST_F(Cli, AnUnstableRunStopsWithExitCode3AndAdvice) {
  const std::string scene = write_scene("small.toml", kSmallScene);
  const std::string args = "run " + scene + " -o " + work_dir() + "/u.run --set time.integrator=\"explicit\"" +
                           " --set lubrication.enabled=false --set time.dt=5e-9 --set time.max_steps=2000";
  std::string err;
  ASSERT_EQ(run(args, &err), 3) << err;
  EXPECT_NE(err.find("unstable run: particle"), std::string::npos) << err;
  EXPECT_NE(err.find("Reduce time.dt (now 5e-09 s)"), std::string::npos) << err;
  EXPECT_NE(err.find("`coagflow check` prints the largest stable step"), std::string::npos) << err;
  EXPECT_NE(err.find("no checkpoint was written"), std::string::npos) << "none is there to keep: " << err;
  const std::string summary = read_file(work_dir() + "/u.run/summary.json");
  EXPECT_NE(summary.find("\"status\": \"stopped by the stability guard: unstable run"), std::string::npos) << summary;
  // With a checkpoint written before the blow-up, the message points at it.
  ASSERT_EQ(run(args + " --force --set output.checkpoint_interval_s=1e-9", &err), 3) << err;
  EXPECT_NE(err.find("the last good checkpoint is kept in " + work_dir() + "/u.run/checkpoint.h5"),
            std::string::npos) << err;
  // And a resume with another time.dt is refused: time is counted in steps.
  EXPECT_EQ(run("resume " + work_dir() + "/u.run --set time.dt=1e-10", &err), 2);
  EXPECT_NE(err.find("written with time.dt = 5e-09 s"), std::string::npos) << err;
}

// The program itself flushes subnormal results to zero on every thread
// (core/subnormals.hpp; the test harness does the same for the unit tests).
TEST_F(Cli, TheProgramFlushesSubnormalResultsOnEveryThread) {
  std::string out;
  ASSERT_EQ(run_coagflow("--version", nullptr, &out), 0);
  EXPECT_NE(out.find("subnormal results: flushed to zero on every host thread"), std::string::npos) << out;
}

// A two-way run killed in the middle of a fluid step's particle sub-steps
// (100 sub-steps a fluid step here; COAGFLOW_TEST_KILL_AT_STEP) resumes from
// the checkpoint of the last whole fluid step and ends in the bits of the
// uninterrupted run: every checkpoint array and every time-series row.
static void expect_killed_two_way_run_to_resume_to_the_same_bits(const std::string& extra_sets) {
  const std::string scene = write_scene("small.toml", kSmallScene);
  const std::string sets = " --set flow.coupling=\"two-way\" --set output.checkpoint_interval_s=1e-9"
                           " --set particles.surface_energy=1e-3 --set time.max_steps=600" + extra_sets;
  ASSERT_EQ(run("run " + scene + " -o " + work_dir() + "/whole.run" + sets), 0);
  std::string err;
  ASSERT_EQ(run_coagflow("run " + scene + " -o " + work_dir() + "/split.run" + sets, &err, nullptr,
                         "COAGFLOW_TEST_KILL_AT_STEP=350"),
            128 + SIGKILL)
      << err;
  EXPECT_FALSE(fs::exists(work_dir() + "/split.run/summary.json"));
  ASSERT_EQ(run("resume " + work_dir() + "/split.run", &err), 0) << err;
  EXPECT_NE(read_file(work_dir() + "/split.run/log.txt").find("resumed at step 300"), std::string::npos)
      << "the last checkpoint is the last whole fluid step's";
  EXPECT_EQ(checkpoint_differences(work_dir() + "/whole.run/checkpoint.h5",
                                                      work_dir() + "/split.run/checkpoint.h5"),
            "");
  auto rows_without_speed = [](const std::string& path) {
    std::stringstream in(read_file(path));
    std::vector<std::string> rows;
    for (std::string line; std::getline(in, line);) {
      std::stringstream cells(line);
      std::string cell, kept;
      for (int c = 0; std::getline(cells, cell, ','); ++c)
        if (c != 12) kept += cell + ",";  // column 12: steps_per_s, wall-clock
      rows.push_back(kept);
    }
    return rows;
  };
  EXPECT_EQ(rows_without_speed(work_dir() + "/whole.run/timeseries.csv"),
            rows_without_speed(work_dir() + "/split.run/timeseries.csv"));
}

TEST_F(Cli, TwoWayRunKilledWithinAFluidStepResumesToTheUninterruptedBits) {
  expect_killed_two_way_run_to_resume_to_the_same_bits("");
}

// With the pressure force, which the particles carry from one fluid step to
// the next: the resumed run recomputes it from the checkpoint's pressure.
TEST_F(Cli, TwoWayRunWithThePressureForceResumesToTheUninterruptedBits) {
  expect_killed_two_way_run_to_resume_to_the_same_bits(" --set flow.pressure_force=true");
}
