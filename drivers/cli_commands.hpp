#pragma once
// The sub-commands of the `coagflow` program; each returns the exit code.
#include <string>
#include <vector>

#include "drivers/rates_inputs.hpp"
#include "drivers/sweep.hpp"

namespace coagflow {

std::string version_text();
int command_check(const std::string& scene, const std::vector<std::string>& overrides);
int command_run(const std::string& scene, std::string run_dir, const std::vector<std::string>& overrides, bool force);
int command_resume(const std::string& run_dir, const std::vector<std::string>& overrides = {});
int command_sweep(const std::string& sweep, const SweepOptions& opt);
int command_rates(const std::vector<std::string>& run_dirs, std::string out_dir, const RatesWindow& window,
                  double confidence, bool plots = true);

}  // namespace coagflow
