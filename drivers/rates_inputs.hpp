#pragma once
// The run folders `coagflow rates` reads (docs/rates.md): summary.json for
// N, the box, G, φ and the scene; events.csv for the events; timeseries.csv
// to check that the events are the whole history of the clusters. Runs
// that differ only in their seed form one group, to be pooled.
#include <string>
#include <vector>

#include "drivers/population_rates.hpp"

namespace coagflow {

// The window of each run, in t·G·φ; a bound < 0 is unset (the run's start
// or end); `steady` takes each run's steady-state window from summary.json.
struct RatesWindow {
  double from_tGphi = -1.0, to_tGphi = -1.0;
  bool steady = false;
};

struct RunFolder {
  RunForRates run;
  std::string dir;
  double shear_rate = 0, volume_fraction = 0, radius = 0;
  double window_tGphi[2] = {0, 0};
  std::string status;
  std::string physics;  // the scene without its seed and output keys (JSON), the grouping key
  std::vector<std::pair<std::string, std::string>> scene_keys;  // section.key -> value, flattened
};

// Each argument is a run folder (it holds summary.json) or a folder of run
// folders (a sweep's); in a folder of run folders, those without
// summary.json (unfinished) or events.csv, or whose events cannot be read
// or do not explain the time series, are skipped with a line on stderr. Throws std::runtime_error with the folder,
// file and what is wrong (no events.csv, events that do not explain the
// time series, a window outside the run).
std::vector<RunFolder> read_run_folders(const std::vector<std::string>& paths, const RatesWindow& window);

struct RunGroup {
  std::string name;  // the varied scene keys, key=value joined by "_" ("" for a single group)
  std::vector<std::pair<std::string, std::string>> varied;  // key -> value
  std::vector<const RunFolder*> runs;
};

// Runs with the same physics in one group each, in the order of first
// appearance; `varied` lists the keys that differ between groups.
std::vector<RunGroup> group_runs(const std::vector<RunFolder>& runs);

}  // namespace coagflow
