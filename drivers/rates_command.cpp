// `coagflow rates RUN_DIR... [-o DIR] [--from-tGphi X] [--to-tGphi Y]
// [--steady] [--confidence C] [--no-plots]` (docs/rates.md): population-balance rates
// from the events of one or several runs. Runs that differ only in their
// seed are pooled; several groups (a sweep's points) get a folder each and
// rates_by_group.csv. Everything is read and checked before anything is
// written.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "drivers/cli_commands.hpp"
#include "drivers/rates_report.hpp"
#include "drivers/version.hpp"

namespace fs = std::filesystem;

namespace coagflow {

// The PNGs are drawn by scripts/plot_rates.py (matplotlib) of the source tree
// this program was built from; without it (or without matplotlib) the tables
// stand alone and the line says how to draw them later.
static void draw_plots(const std::string& out_dir) {
  const std::string script = std::string(source_folder()) + "/scripts/plot_rates.py";
  int status = -1;
  if (fs::exists(script)) {
    std::fflush(stdout);
    const pid_t pid = fork();
    if (pid == 0) {
      execl(script.c_str(), script.c_str(), out_dir.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    if (pid > 0) waitpid(pid, &status, 0);
  }
  if (status == 0)
    std::printf("rates: plots (PNG) in %s\n", out_dir.c_str());
  else
    std::fprintf(stderr, "coagflow rates: no plots drawn (%s needs python3 with matplotlib); the tables are "
                 "complete\n", script.c_str());
}

int command_rates(const std::vector<std::string>& inputs, std::string out_dir, const RatesWindow& window,
                  double confidence, bool plots) {
  if (!(confidence > 0.0 && confidence < 1.0)) {
    std::fprintf(stderr, "coagflow rates: --confidence %g: must lie between 0 and 1 (0.95 for 95 %%)\n", confidence);
    return 2;
  }
  if ((window.from_tGphi >= 0.0 || window.to_tGphi >= 0.0) && window.steady) {
    std::fprintf(stderr, "coagflow rates: --steady takes the window from summary.json; give it or "
                 "--from-tGphi/--to-tGphi, not both\n");
    return 2;
  }
  if (window.from_tGphi >= 0.0 && window.to_tGphi >= 0.0 && !(window.to_tGphi > window.from_tGphi)) {
    std::fprintf(stderr, "coagflow rates: --to-tGphi %g must be larger than --from-tGphi %g\n", window.to_tGphi,
                 window.from_tGphi);
    return 2;
  }
  if (out_dir.empty()) {
    if (inputs.size() == 1 && fs::exists(fs::path(inputs[0]) / "summary.json")) {
      out_dir = (fs::path(inputs[0]) / "rates").string();
    } else {
      std::fprintf(stderr, "coagflow rates: give -o DIR for the results (the default, RUN_DIR/rates, is for a "
                   "single run folder)\n");
      return 2;
    }
  }
  try {
    const std::vector<RunFolder> runs = read_run_folders(inputs, window);
    const std::vector<RunGroup> groups = group_runs(runs);
    std::vector<RateTallies> tallies;
    std::vector<nlohmann::json> summaries;
    for (const RunGroup& g : groups) {
      tallies.push_back(tally_group(g));
      summaries.push_back(rates_summary(g, tallies.back(), confidence));
    }
    fs::create_directories(out_dir);
    for (std::size_t g = 0; g < groups.size(); ++g) {
      const std::string dir = groups.size() == 1 ? out_dir : out_dir + "/" + groups[g].name;
      fs::create_directories(dir);
      write_group_rates(dir, tallies[g], summaries[g], confidence);
      const nlohmann::json& s = summaries[g];
      std::printf("rates: %s%s%zu run(s), %g aggregations, %g breakups, %g depositions",
                  groups[g].name.c_str(), groups[g].name.empty() ? "" : ": ", groups[g].runs.size(),
                  s["aggregations"].get<double>(), s["breakups"].get<double>(),
                  s["deposition"]["events"].get<double>());
      if (!s["smoluchowski"].is_null() && s["beta_11"]["count"].get<double>() > 0)
        std::printf("; beta_11 / (4/3) G d^3 = %.3f [%.3f, %.3f]",
                    s["smoluchowski"]["alpha_11"]["value"].get<double>(),
                    s["smoluchowski"]["alpha_11"]["lo"].get<double>(),
                    s["smoluchowski"]["alpha_11"]["hi"].get<double>());
      std::printf("\n");
    }
    if (groups.size() > 1) write_group_table(out_dir + "/rates_by_group.csv", groups, summaries);
    std::printf("rates: results in %s\n", out_dir.c_str());
    if (plots) draw_plots(out_dir);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coagflow rates: %s\n", e.what());
    return 1;
  }
}

}  // namespace coagflow
