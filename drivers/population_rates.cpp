#include "drivers/population_rates.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "drivers/poisson_interval.hpp"

namespace coagflow {

int size_bin(int size) {
  int bin = 0;
  while (size > 1) {
    size >>= 1;
    ++bin;
  }
  return bin;
}
int bin_smallest(int bin) { return 1 << bin; }
int bin_largest(int bin) { return (1 << (bin + 1)) - 1; }

RateTallies::RateTallies(int bins_)
    : bins(bins_),
      collisions(bins_ * bins_, 0.0),
      pair_exposure(bins_ * bins_, 0.0),
      breakups(bins_, 0.0),
      erosions(bins_, 0.0),
      cluster_exposure(bins_, 0.0),
      fragments(bins_ * bins_, 0.0) {}

namespace {

std::string describe(const RunForRates& run, const EventRecord& e) {
  return run.name + ": events.csv row at step " + std::to_string(e.step) + " (" + e.kind + ")";
}

// The clusters by size and the particles on the wall, replayed event by event.
class Population {
 public:
  explicit Population(int n) : by_size_(n + 1, 0), per_bin_(size_bin(n) + 1, 0.0), n_(n) {
    by_size_[1] = n;
    per_bin_[0] = n;
    clusters_ = n;
  }

  void apply(const RunForRates& run, const EventRecord& e) {
    const auto sum = [](const std::vector<int>& v) { return std::accumulate(v.begin(), v.end(), 0LL); };
    if (e.kind == "aggregation" || e.kind == "breakage" || e.kind == "erosion") {
      if (e.kind == "aggregation" ? (e.before.size() < 2 || e.after.size() != 1)
                                  : (e.before.size() != 1 || e.after.size() < 2))
        throw std::runtime_error(describe(run, e) + ": wrong number of clusters before or after");
      if (sum(e.before) != sum(e.after))
        throw std::runtime_error(describe(run, e) + ": the sizes before and after do not add up to the same");
      remove(run, e, e.before);
      for (int s : e.after) add(run, e, s);
    } else if (e.kind == "census") {
      // The clusters at the first check (written when they are not all free
      // singles at step 0): on the wall (before), of two or more (after).
      if (applied_ > 0) throw std::runtime_error(describe(run, e) + ": a census must be the first row");
      for (int s : e.after) {
        if (s < 2 || s > by_size_[1]) throw std::runtime_error(describe(run, e) + ": clusters larger than N");
        for (int k = 0; k < s; ++k) remove_one(1);
        add(run, e, s);
      }
      wall_particles_ = sum(e.before);
      if (wall_particles_ > n_) throw std::runtime_error(describe(run, e) + ": more particles on the wall than N");
    } else if (e.kind == "deposition" || e.kind == "detachment") {
      // The sizes are those of the clusters before (deposition) or after
      // (detachment) the piece of change they belong to, which an
      // aggregation or breakage row at the same step may already have
      // replaced: only the particles they move onto or off the wall count.
      for (int s : e.before)
        if (s < 1 || s > n_) throw std::runtime_error(describe(run, e) + ": cluster size out of range");
      wall_particles_ += (e.kind == "deposition" ? 1 : -1) * sum(e.before);
      if (wall_particles_ < 0 || wall_particles_ > n_)
        throw std::runtime_error(describe(run, e) + ": more particles off the wall than were on it");
    } else {
      throw std::runtime_error(describe(run, e) + ": unknown kind (census, aggregation, breakage, erosion, "
                               "deposition, detachment are known)");
    }
    ++applied_;
  }

  long long clusters() const { return clusters_; }
  long long wall_particles() const { return wall_particles_; }
  // Clusters per size bin.
  const std::vector<double>& per_bin() const { return per_bin_; }

 private:
  void remove(const RunForRates& run, const EventRecord& e, const std::vector<int>& sizes) {
    for (int s : sizes) {
      if (s < 1 || s > n_ || by_size_[s] == 0)
        throw std::runtime_error(describe(run, e) + ": no cluster of size " + std::to_string(s) +
                                 " to take part (do the events start at step 0 or with a census?)");
      remove_one(s);
    }
  }
  void remove_one(int s) {
    --by_size_[s];
    per_bin_[size_bin(s)] -= 1.0;
    --clusters_;
  }
  void add(const RunForRates& run, const EventRecord& e, int s) {
    if (s < 1 || s > n_) throw std::runtime_error(describe(run, e) + ": cluster size out of range");
    ++by_size_[s];
    per_bin_[size_bin(s)] += 1.0;
    ++clusters_;
  }

  std::vector<long long> by_size_;
  std::vector<double> per_bin_;
  long long clusters_ = 0, wall_particles_ = 0, applied_ = 0;
  int n_;
};

}  // namespace

std::vector<PopulationAt> population_at_steps(const RunForRates& run, const std::vector<long long>& steps) {
  Population pop(run.n_particles);
  std::vector<PopulationAt> out;
  out.reserve(steps.size());
  std::size_t next = 0;
  for (long long step : steps) {
    while (next < run.events.size() && run.events[next].step <= step) pop.apply(run, run.events[next++]);
    out.push_back({pop.clusters(), pop.wall_particles()});
  }
  return out;
}

void tally_run(const RunForRates& run, RateTallies& tal) {
  const int bins = tal.bins;
  if (size_bin(run.n_particles) >= bins)
    throw std::invalid_argument(run.name + ": the tallies have too few size bins for N = " +
                                std::to_string(run.n_particles));
  if (!(run.t_to > run.t_from) || !(run.volume_m3 > 0.0))
    throw std::invalid_argument(run.name + ": empty window or volume");
  Population pop(run.n_particles);
  const std::vector<double>& m = pop.per_bin();
  const int used_bins = int(m.size());
  // Without a census the record starts at t = 0 from free singles; with one,
  // at the census (a run that began from clusters, or resumed from a
  // checkpoint that kept no event tables).
  const double start = std::max(run.t_from, run.events.empty() || run.events.front().kind != "census"
                                                ? 0.0
                                                : run.events.front().t);
  if (!(run.t_to > start))
    throw std::invalid_argument(run.name + ": the window ends before the events begin (census at t = " +
                                std::to_string(start) + " s)");
  double t_last = start;
  // The population is constant between events: add its exposure over the
  // part of [t_last, t] inside the window.
  auto expose_until = [&](double t) {
    const double span = std::min(t, run.t_to) - std::max(t_last, start);
    t_last = std::max(t_last, t);
    if (span <= 0.0) return;
    for (int i = 0; i < used_bins; ++i) {
      if (m[i] == 0.0) continue;
      tal.cluster_exposure[i] += m[i] * span;
      tal.pair_exposure[i * bins + i] += 0.5 * m[i] * (m[i] - 1.0) * span / run.volume_m3;
      for (int j = i + 1; j < used_bins; ++j) tal.pair_exposure[i * bins + j] += m[i] * m[j] * span / run.volume_m3;
    }
    const double on_wall = double(pop.wall_particles());
    tal.deposition_exposure += run.wall_area_m2 * (run.n_particles - on_wall) / run.volume_m3 * span;
    tal.wall_exposure += on_wall * span;
  };
  for (const EventRecord& e : run.events) {
    expose_until(e.t);
    const bool counted = e.t > run.t_from && e.t <= run.t_to;
    pop.apply(run, e);
    if (!counted) continue;
    if (e.kind == "aggregation") {
      // A merge of several clusters within one check interval is counted as
      // successive binary collisions, largest first: (s1, s2), (s1 + s2, s3), ...
      tal.aggregations += 1;
      if (e.before.size() > 2) tal.multiway_aggregations += 1;
      std::vector<int> s = e.before;
      std::sort(s.begin(), s.end(), std::greater<int>());
      int joined = s[0];
      for (std::size_t k = 1; k < s.size(); ++k) {
        const int a = std::min(size_bin(joined), size_bin(s[k])), b = std::max(size_bin(joined), size_bin(s[k]));
        tal.collisions[a * bins + b] += 1;
        joined += s[k];
      }
    } else if (e.kind == "breakage" || e.kind == "erosion") {
      const int k = size_bin(e.before[0]);
      tal.breakups[k] += 1;
      if (e.kind == "erosion") tal.erosions[k] += 1;
      for (int f : e.after) tal.fragments[k * bins + size_bin(f)] += 1;
    } else if (e.kind == "deposition") {
      tal.depositions += 1;
      for (int s : e.before) tal.deposited_particles += s;
    } else if (e.kind == "detachment") {
      tal.detachments += 1;
      for (int s : e.before) tal.detached_particles += s;
    }
  }
  expose_until(run.t_to);
  tal.window_time += run.t_to - start;
  tal.runs += 1;
}

RateEstimate rate_estimate(double count, double exposure, double confidence, double scale) {
  RateEstimate r;
  r.count = count;
  r.exposure = exposure;
  if (!(exposure > 0.0)) {
    r.value = r.lo = r.hi = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  const CountInterval ci = poisson_interval(count, confidence);
  r.value = scale * count / exposure;
  r.lo = scale * ci.lo / exposure;
  r.hi = scale * ci.hi / exposure;
  return r;
}

}  // namespace coagflow
