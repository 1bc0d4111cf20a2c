#pragma once
// The files `coagflow rates` writes for one group of runs (docs/rates.md):
// aggregation.csv, breakage.csv, fragments.csv and rates.json, each
// replaced whole (drivers/atomic_file.hpp).
#include <string>
#include <vector>

#include "drivers/population_rates.hpp"
#include "drivers/rates_inputs.hpp"
#include <nlohmann/json.hpp>

namespace coagflow {

// The pooled tallies of a group's runs.
RateTallies tally_group(const RunGroup& group);

// rates.json's content: the headline rates with their intervals, the
// orthokinetic reference (4/3) G d^3 and α_11 = β_11 over it.
nlohmann::json rates_summary(const RunGroup& group, const RateTallies& tallies, double confidence);

// Writes the four files into `dir` (which must exist); `summary` is
// rates_summary's for the same tallies (rates.json).
void write_group_rates(const std::string& dir, const RateTallies& tallies, const nlohmann::json& summary,
                       double confidence);

// rates_by_group.csv: one row per group with its varied keys and headline rates.
void write_group_table(const std::string& path, const std::vector<RunGroup>& groups,
                       const std::vector<nlohmann::json>& summaries);

}  // namespace coagflow
