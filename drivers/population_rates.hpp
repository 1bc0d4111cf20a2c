#pragma once
// Population-balance rates from a run's cluster events (docs/rates.md).
// The cluster-size population is rebuilt from events.csv (every particle a
// free single at step 0, or what a first `census` row lists, from its time
// on; each event replaces its clusters before by those after), and between
// events it is constant, so the exposures below are exact sums over the
// intervals between events. In a window [t_from, t_to]:
//  - aggregation kernel of size bins I ≤ J: β_IJ = A_IJ / E_IJ, A_IJ the
//    binary collisions between a cluster of bin I and one of bin J,
//    E_IJ = ∫ P_IJ / V dt, P_IJ the pairs of distinct clusters one in each
//    (M_I M_J, or M_I (M_I − 1)/2 for I = J, M_I the clusters in bin I);
//    for singlets this is Smoluchowski's rate ½ β n1² per volume;
//  - breakage rate of bin K: S_K = B_K / ∫ M_K dt, B_K the breakups
//    (breakage and erosion; erosion also on its own) of clusters in bin K;
//  - deposition rate constant k_dep = (particles deposited) / (A_wall ∫ c dt),
//    c = (N − n_w)/V the concentration of particles off the wall, and the
//    detachment rate k_det = (particles detached) / ∫ n_w dt.
// Counts and exposures add over runs, so several seeds pool into one
// estimate; intervals are Poisson intervals of the counts
// (drivers/poisson_interval.hpp).
#include <string>
#include <vector>

namespace coagflow {

// One row of events.csv.
struct EventRecord {
  long long step = 0;
  double t = 0.0;
  std::string kind;                // census, aggregation, breakage, erosion, deposition, detachment
  std::vector<int> before, after;  // cluster sizes, descending
};

// What the estimators need of one run.
struct RunForRates {
  std::string name;
  int n_particles = 0;
  double volume_m3 = 0.0;     // the box between the walls
  double wall_area_m2 = 0.0;  // the lower wall
  double t_from = 0.0, t_to = 0.0;  // the window, s
  std::vector<EventRecord> events;  // in the order of the file
};

// Size bins in powers of two: bin b holds sizes 2^b … 2^(b+1) − 1, so bin 0
// is the singlets alone.
int size_bin(int size);
int bin_smallest(int bin);
int bin_largest(int bin);

// Counts and exposures, pooled over runs; arrays are [I * bins + J].
struct RateTallies {
  explicit RateTallies(int bins = 1);
  int bins;
  std::vector<double> collisions, pair_exposure;         // A_IJ, E_IJ (s m^-3), I ≤ J
  std::vector<double> breakups, erosions, cluster_exposure;  // per bin K (erosions among the breakups); ∫ M_K dt (s)
  std::vector<double> fragments;  // [K * bins + F]: fragments of bin F from breakups of bin K
  double aggregations = 0, multiway_aggregations = 0;     // events; of them, more than two clusters
  double depositions = 0, deposited_particles = 0, deposition_exposure = 0;  // A_wall ∫ c dt (s m^-1)
  double detachments = 0, detached_particles = 0, wall_exposure = 0;         // ∫ n_w dt (s)
  double window_time = 0;  // Σ over runs of t_to − t_from (s)
  int runs = 0;
};

// Adds one run's events in its window to `tallies` (which must have bins
// for its N). Throws std::runtime_error naming the run and the row where the
// events cannot be a history of its clusters (a cluster that does not
// exist, sizes that do not add up).
void tally_run(const RunForRates& run, RateTallies& tallies);

// The population rebuilt from the events at each of `steps` (ascending;
// the events with step ≤ it applied): clusters counted, and particles in
// clusters on the wall. Throws as tally_run does.
struct PopulationAt {
  long long clusters = 0, wall_particles = 0;
};
std::vector<PopulationAt> population_at_steps(const RunForRates& run, const std::vector<long long>& steps);

struct RateEstimate {
  double count = 0, exposure = 0;  // events; what the rate is per
  double value = 0, lo = 0, hi = 0;  // rate and its interval (NaN when exposure is 0)
};

// count / exposure with the Poisson interval of the count; `scale` turns
// events into what is counted (particles per deposition, say).
RateEstimate rate_estimate(double count, double exposure, double confidence, double scale = 1.0);

}  // namespace coagflow
