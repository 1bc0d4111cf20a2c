#pragma once
// `coagflow sweep SWEEP.toml [-o DIR]`: one run folder per parameter point.
//
//   base = "scene.toml"            # scene file, relative to the sweep file ("" = the paper's base case)
//   mode = "grid"                  # "grid" (all combinations) or "zip" (i-th values together)
//   [set]                          # overrides applied to every point
//   "time.end_tGphi" = 0.5
//   [vary]                         # the swept keys and their values
//   "flow.shear_rate" = [1e5, 2e5, 4e5]
//
// Finished points (summary.json with status "finished") are skipped,
// interrupted ones (checkpoint.h5 without a finished summary) resumed.
// DIR/sweep.csv holds the varied values, characteristic times and
// steady-state means of every point.
#include <string>
#include <vector>

namespace coagflow {

struct SweepPoint {
  std::string name;                     // run folder name
  std::vector<std::string> overrides;   // section.key=value
  std::vector<std::pair<std::string, std::string>> varied;  // key, value text
};

struct SweepPlan {
  std::string base_scene;
  std::vector<std::string> fixed;       // [set] overrides
  std::vector<std::string> varied_keys;
  std::vector<SweepPoint> points;
};

// Throws std::invalid_argument naming the file and key on bad input.
SweepPlan read_sweep(const std::string& path);
int run_sweep(const std::string& path, std::string out_dir, bool force);

}  // namespace coagflow
