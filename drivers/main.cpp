// The coagflow command line (as documented in README.md, "Running a scene"):
//   coagflow run SCENE.toml [-o RUN_DIR] [--set section.key=value ...] [--force]
//   coagflow check SCENE.toml [--set ...]
//   coagflow resume RUN_DIR [--set section.key=value ...]
//   coagflow sweep SWEEP.toml [-o DIR] [-j N] [--list | --point NAME | --index I | --collect] [--force]
//   coagflow rates RUN_DIR... [-o DIR] [--from-tGphi X] [--to-tGphi Y | --steady] [--confidence C] [--no-plots]
//   coagflow --version
// Exit codes: 0 ok, 2 bad scene or arguments, 3 stopped by the stability guard, 1 anything else.
#include <CLI/CLI.hpp>
#include <Kokkos_Core.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "core/derived.hpp"
#include "core/scene/scene_io.hpp"
#include "core/subnormals.hpp"
#include "core/types.hpp"
#include "drivers/cli_commands.hpp"

int main(int argc, char** argv) {
  coagflow::flush_subnormals_to_zero();
  CLI::App app{"coagflow: coagulation and fouling of colloidal dispersions in shear flow (DEM + fluid)"};
  app.require_subcommand(0, 1);
  bool show_version = false;
  app.add_flag("--version", show_version, "print version, git revision, Kokkos backends and precision");

  std::string scene_path, run_dir, sweep_path;
  std::vector<std::string> overrides;
  bool force = false;
  auto* run = app.add_subcommand("run", "run a scene into a run folder");
  run->add_option("scene", scene_path, "scene file (TOML)")->required();
  run->add_option("-o,--output", run_dir, "run folder (default: the scene's name + .run)");
  run->add_option("--set", overrides, "override a scene key: section.key=value");
  run->add_flag("--force", force, "overwrite an existing run folder");
  auto* check = app.add_subcommand("check", "validate a scene and print its derived scales");
  check->add_option("scene", scene_path, "scene file (TOML)")->required();
  check->add_option("--set", overrides, "override a scene key: section.key=value");
  auto* resume = app.add_subcommand("resume", "continue a run from its checkpoint.h5");
  resume->add_option("run_dir", run_dir, "run folder")->required();
  resume->add_option("--set", overrides, "override a key of the run's scene, e.g. time.end_tGphi=5 to run longer");
  auto* sweep = app.add_subcommand("sweep", "run a base scene over a list or grid of parameter values");
  sweep->add_option("sweep", sweep_path, "sweep file (TOML)")->required();
  sweep->add_option("-o,--output", run_dir, "folder for the run folders and the combined table");
  sweep->add_flag("--force", force, "rerun finished points");
  coagflow::SweepOptions sweep_opt;
  sweep->add_option("-j,--jobs", sweep_opt.jobs, "points at a time, each a process with its share of the threads");
  auto* sweep_list = sweep->add_flag("--list", sweep_opt.list, "print the points' names, one a line");
  auto* sweep_point = sweep->add_option("--point", sweep_opt.point, "run only the point of this name (no sweep.csv)");
  auto* sweep_index = sweep->add_option("--index", sweep_opt.index, "run only the point of this index, from 0 (no sweep.csv)");
  auto* sweep_collect = sweep->add_flag("--collect", sweep_opt.collect, "write sweep.csv from the finished point folders");
  sweep_list->excludes(sweep_point, sweep_index, sweep_collect);
  sweep_point->excludes(sweep_index, sweep_collect);
  sweep_index->excludes(sweep_collect);

  auto* rates = app.add_subcommand("rates", "population-balance rates (aggregation, breakage, deposition) from "
                                   "runs' events.csv; docs/rates.md");
  std::vector<std::string> rate_dirs;
  coagflow::RatesWindow rate_window;
  double confidence = 0.95;
  rates->add_option("run_dirs", rate_dirs, "run folders, or folders of run folders (a sweep's)")->required();
  rates->add_option("-o,--output", run_dir, "folder for the results (default: RUN_DIR/rates for one run folder)");
  rates->add_option("--from-tGphi", rate_window.from_tGphi, "start of the window in t G phi (default: the start)");
  rates->add_option("--to-tGphi", rate_window.to_tGphi, "end of the window in t G phi (default: the run's end)");
  rates->add_flag("--steady", rate_window.steady, "the window of summary.json's steady state");
  rates->add_option("--confidence", confidence, "confidence of the intervals (default 0.95)");
  bool no_plots = false;
  rates->add_flag("--no-plots", no_plots, "tables only (the PNGs need python3 with matplotlib)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  // Kokkos warns at start-up when OMP_PROC_BIND is unset; unbound threads
  // are the right default on shared machines, so say so and stay quiet.
  setenv("OMP_PROC_BIND", "false", 0);
  if (show_version) {
    Kokkos::ScopeGuard kokkos(argc, argv);
    std::printf("%s", coagflow::version_text().c_str());
    return 0;
  }
  if (app.get_subcommands().empty()) {
    std::cerr << app.help();
    return 2;
  }
  Kokkos::ScopeGuard kokkos(argc, argv);
  if (check->parsed()) return coagflow::command_check(scene_path, overrides);
  if (run->parsed()) return coagflow::command_run(scene_path, run_dir, overrides, force);
  if (resume->parsed()) return coagflow::command_resume(run_dir, overrides);
  if (sweep->parsed()) {
    sweep_opt.out_dir = run_dir;
    sweep_opt.force = force;
    return coagflow::command_sweep(sweep_path, sweep_opt);
  }
  if (rates->parsed()) return coagflow::command_rates(rate_dirs, run_dir, rate_window, confidence, !no_plots);
  return 2;
}
