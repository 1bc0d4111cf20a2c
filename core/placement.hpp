#pragma once
// Initial particle configurations: random sequential placement reproducible
// from a seed, or positions (and velocities) read from a CSV file.
#include <cstdint>
#include <string>
#include <vector>

namespace coagflow {

struct HostConfiguration {
  std::vector<double> x, v, radius;  // x, v: n*3 row-major; radius: n
  bool has_velocity = false;
  int size() const { return static_cast<int>(radius.size()); }
};

struct PlacementRequest {
  int n = 0;
  double L = 0;             // box edge, m
  double radius = 0;        // mean radius, m
  double radius_spread = 0; // relative std of a log-normal distribution
  double min_gap = 0;       // minimum surface gap between particles and to the walls, m
  std::uint64_t seed = 1;
};

// Random non-overlapping placement (random sequential addition with a cell
// hash). Throws std::runtime_error if the particles do not fit.
HostConfiguration random_placement(const PlacementRequest& req);

// (drivers/positions_file.hpp reads a configuration from a CSV file.)

// Every particle inside the box (x, z in [0, L), R <= y <= L - R up to
// max_overlap*R) and no pair overlapping by more than max_overlap*R.
// Returns "" when valid, or the reason.
std::string validate_configuration(const HostConfiguration& c, double L, double max_overlap);

}  // namespace coagflow
