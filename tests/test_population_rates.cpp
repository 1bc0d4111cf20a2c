// Population-balance estimators (drivers/population_rates.hpp,
// drivers/poisson_interval.hpp): the Poisson interval against closed forms;
// exposures and counts of a hand-built history worked out on paper; and
// event histories drawn from known kernels by the stochastic simulation
// algorithm (Gillespie 1976), whose rates the estimators must recover
// within their intervals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "drivers/poisson_interval.hpp"
#include "drivers/population_rates.hpp"

using namespace coagflow;

namespace {

EventRecord event(long long step, double t, const char* kind, std::vector<int> before, std::vector<int> after = {}) {
  return {step, t, kind, std::move(before), std::move(after)};
}

RunForRates run_of(int n, double volume, std::vector<EventRecord> events, double t_from, double t_to) {
  RunForRates r;
  r.name = "constructed";
  r.n_particles = n;
  r.volume_m3 = volume;
  r.wall_area_m2 = 2.0;
  r.t_from = t_from;
  r.t_to = t_to;
  r.events = std::move(events);
  return r;
}

// A history drawn from a constant aggregation kernel beta0 (per pair, in a
// volume V), binary breakage of every cluster of two or more at S0 into two
// pieces split uniformly, until t_end.
std::vector<EventRecord> draw_history(int n, double volume, double beta0, double s0, double t_end, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<int> sizes(n, 1);
  std::vector<EventRecord> events;
  double t = 0.0;
  while (true) {
    const double m = double(sizes.size());
    const double pairs = 0.5 * m * (m - 1.0);
    const double breakable = double(std::count_if(sizes.begin(), sizes.end(), [](int s) { return s > 1; }));
    const double agg_rate = beta0 / volume * pairs, brk_rate = s0 * breakable, total = agg_rate + brk_rate;
    if (total <= 0.0) break;
    t += -std::log(1.0 - u(rng)) / total;
    if (t > t_end) break;
    if (u(rng) * total < agg_rate) {
      const std::size_t a = std::size_t(u(rng) * m);
      std::size_t b = std::size_t(u(rng) * (m - 1.0));
      if (b >= a) ++b;
      const int sa = sizes[a], sb = sizes[b];
      sizes[a] = sa + sb;
      sizes.erase(sizes.begin() + long(b));
      events.push_back(event(long(events.size()) + 1, t, "aggregation", {std::max(sa, sb), std::min(sa, sb)},
                             {sa + sb}));
    } else {
      std::vector<std::size_t> big;
      for (std::size_t k = 0; k < sizes.size(); ++k)
        if (sizes[k] > 1) big.push_back(k);
      const std::size_t k = big[std::size_t(u(rng) * double(big.size()))];
      const int s = sizes[k];
      const int piece = 1 + int(u(rng) * (s - 1));
      const int a = std::max(piece, s - piece), b = std::min(piece, s - piece);
      sizes[k] = a;
      sizes.push_back(b);
      const bool erosion = b == 1 && a == s - 1;
      events.push_back(event(long(events.size()) + 1, t, erosion ? "erosion" : "breakage", {s}, {a, b}));
    }
  }
  return events;
}

}  // namespace

TEST(PoissonInterval, GammaFunctionAndIntervalsMatchClosedForms) {
  for (double x : {0.1, 1.0, 3.0, 20.0}) {
    EXPECT_NEAR(regularized_lower_gamma(1.0, x), 1.0 - std::exp(-x), 1e-13);
    EXPECT_NEAR(regularized_lower_gamma(0.5, x), std::erf(std::sqrt(x)), 1e-12);
    // P(k + 1, x) = 1 − e^−x Σ_{i ≤ k} x^i / i!  (the Poisson tail), k = 3.
    const double tail = std::exp(-x) * (1 + x + x * x / 2 + x * x * x / 6);
    EXPECT_NEAR(regularized_lower_gamma(4.0, x), 1.0 - tail, 1e-12);
  }
  // No events: the upper limit solves e^-mu = 0.025.
  const CountInterval none = poisson_interval(0.0, 0.95);
  EXPECT_EQ(none.lo, 0.0);
  EXPECT_NEAR(none.hi, -std::log(0.025), 1e-9);
  // One event: lo solves 1 − e^-mu = 0.025, hi solves e^-mu (1 + mu) = 0.025.
  const CountInterval one = poisson_interval(1.0, 0.95);
  EXPECT_NEAR(one.lo, -std::log(0.975), 1e-9);
  EXPECT_NEAR(std::exp(-one.hi) * (1.0 + one.hi), 0.025, 1e-12);
  // Ten events, 90 %: the chi-square tables' 0.5 chi2(0.05; 20) and 0.5 chi2(0.95; 22).
  const CountInterval ten = poisson_interval(10.0, 0.90);
  EXPECT_NEAR(ten.lo, 0.5 * 10.8508, 1e-3);
  EXPECT_NEAR(ten.hi, 0.5 * 33.9244, 1e-3);
  EXPECT_THROW(poisson_interval(-1.0), std::invalid_argument);
  EXPECT_THROW(poisson_interval(3.0, 1.0), std::invalid_argument);
}

TEST(PopulationRates, SizeBinsArePowersOfTwo) {
  EXPECT_EQ(size_bin(1), 0);
  EXPECT_EQ(size_bin(2), 1);
  EXPECT_EQ(size_bin(3), 1);
  EXPECT_EQ(size_bin(4), 2);
  EXPECT_EQ(size_bin(7), 2);
  EXPECT_EQ(size_bin(8), 3);
  for (int b = 0; b < 12; ++b) {
    EXPECT_EQ(size_bin(bin_smallest(b)), b);
    EXPECT_EQ(size_bin(bin_largest(b)), b);
    EXPECT_EQ(bin_largest(b) + 1, bin_smallest(b + 1));
  }
}

// Four singles in V = 1: 1;1 -> 2 at t = 1, 2;1 -> 3 at t = 3, the 3
// erodes at t = 5 (3 -> 2;1), deposits at t = 6 and detaches at t = 7.
// Window [0, 8]: singles 4 on [0,1), 2 on [1,3), 1 on [3,5), 2 on [5,8)
// (the eroded one); one cluster of 2-3 particles from t = 1 on.
TEST(PopulationRates, HandBuiltHistoryGivesThePaperExposures) {
  const std::vector<EventRecord> ev = {event(1, 1.0, "aggregation", {1, 1}, {2}),
                                       event(3, 3.0, "aggregation", {2, 1}, {3}),
                                       event(5, 5.0, "erosion", {3}, {2, 1}),
                                       event(6, 6.0, "deposition", {2}),
                                       event(7, 7.0, "detachment", {2})};
  RateTallies t(3);
  tally_run(run_of(4, 1.0, ev, 0.0, 8.0), t);
  // (1,1): pairs 6·1 + 1·2 + 0·2 + 1·3; one collision.
  EXPECT_DOUBLE_EQ(t.pair_exposure[0 * 3 + 0], 11.0);
  EXPECT_DOUBLE_EQ(t.collisions[0 * 3 + 0], 1.0);
  // (1, 2-3): singles × clusters of 2-3: 2·1 on [1,3), 1·1 on [3,5), 2·1 on [5,8).
  EXPECT_DOUBLE_EQ(t.pair_exposure[0 * 3 + 1], 2.0 * 2.0 + 1.0 * 2.0 + 2.0 * 3.0);
  EXPECT_DOUBLE_EQ(t.collisions[0 * 3 + 1], 1.0);
  // Clusters of 2-3 exist from t = 1 on: 7 time units; one breakup, an erosion.
  EXPECT_DOUBLE_EQ(t.cluster_exposure[1], 7.0);
  EXPECT_DOUBLE_EQ(t.breakups[1], 1.0);
  EXPECT_DOUBLE_EQ(t.erosions[1], 1.0);
  EXPECT_DOUBLE_EQ(t.fragments[1 * 3 + 0], 1.0);  // the single
  EXPECT_DOUBLE_EQ(t.fragments[1 * 3 + 1], 1.0);  // the doublet
  // Two particles on the wall during [6, 7); four off it elsewhere.
  EXPECT_DOUBLE_EQ(t.wall_exposure, 2.0);
  EXPECT_DOUBLE_EQ(t.deposition_exposure, 2.0 * (4.0 * 7.0 + 2.0 * 1.0));
  EXPECT_DOUBLE_EQ(t.deposited_particles, 2.0);
  EXPECT_DOUBLE_EQ(t.detached_particles, 2.0);

  // A window [2, 5.5] counts only the events inside and clips the exposures.
  RateTallies w(3);
  tally_run(run_of(4, 1.0, ev, 2.0, 5.5), w);
  EXPECT_DOUBLE_EQ(w.collisions[0], 0.0);
  EXPECT_DOUBLE_EQ(w.pair_exposure[0], 1.0 + 0.5);  // one pair of singles on [2, 3) and on [5, 5.5)
  EXPECT_DOUBLE_EQ(w.collisions[1], 1.0);
  EXPECT_DOUBLE_EQ(w.pair_exposure[1], 2.0 * 1.0 + 1.0 * 2.0 + 2.0 * 0.5);
  EXPECT_DOUBLE_EQ(w.breakups[1], 1.0);
  EXPECT_DOUBLE_EQ(w.window_time, 3.5);
  // A volume enters every pair exposure as 1/V.
  RateTallies v(3);
  tally_run(run_of(4, 4.0, ev, 0.0, 8.0), v);
  EXPECT_DOUBLE_EQ(v.pair_exposure[0], 11.0 / 4.0);
}

// A record that starts with a census (clusters at the first check): the
// population is the census's from its time on, and nothing is exposed before.
// Six particles; at t = 2 a triplet (on the wall) and a doublet, one single.
TEST(PopulationRates, ACensusStartsTheRecord) {
  const std::vector<EventRecord> ev = {event(20, 2.0, "census", {3}, {3, 2}),
                                       event(30, 3.0, "aggregation", {2, 1}, {3}),
                                       event(40, 4.0, "detachment", {3})};
  RateTallies t(3);
  tally_run(run_of(6, 1.0, ev, 0.0, 5.0), t);
  EXPECT_DOUBLE_EQ(t.window_time, 3.0);
  EXPECT_DOUBLE_EQ(t.pair_exposure[0 * 3 + 1], 1.0 * 2.0 * 1.0);  // one single, two clusters of 2-3 on [2, 3)
  EXPECT_DOUBLE_EQ(t.collisions[0 * 3 + 1], 1.0);
  EXPECT_DOUBLE_EQ(t.cluster_exposure[1], 2.0 * 1.0 + 2.0 * 2.0);  // two clusters of 2-3 on [2, 5)
  EXPECT_DOUBLE_EQ(t.wall_exposure, 3.0 * 2.0);                      // three on the wall on [2, 4)
  EXPECT_DOUBLE_EQ(t.detached_particles, 3.0);
  const std::vector<PopulationAt> at = population_at_steps(run_of(6, 1.0, ev, 0.0, 5.0), {20, 30});
  EXPECT_EQ(at[0].clusters, 3);
  EXPECT_EQ(at[0].wall_particles, 3);
  EXPECT_EQ(at[1].clusters, 2);
  // Only as the first row.
  RateTallies u(3);
  EXPECT_THROW(tally_run(run_of(6, 1.0, {event(10, 1.0, "aggregation", {1, 1}, {2}), event(20, 2.0, "census", {}, {2})},
                                0.0, 5.0),
                         u),
               std::runtime_error);
}

// A free doublet joining a single on the wall: the aggregation 2;1 -> 3 and
// the deposition of the doublet at the same step, after the doublet has
// merged (docs/outputs.md, events.csv).
TEST(PopulationRates, ADepositionByMergingWithAWallClusterFollowsItsAggregation) {
  const std::vector<EventRecord> ev = {event(1, 1.0, "aggregation", {1, 1}, {2}), event(2, 2.0, "deposition", {1}),
                                       event(3, 3.0, "aggregation", {2, 1}, {3}), event(3, 3.0, "deposition", {2})};
  RateTallies t(3);
  tally_run(run_of(5, 1.0, ev, 0.0, 4.0), t);
  EXPECT_DOUBLE_EQ(t.deposited_particles, 3.0);
  EXPECT_DOUBLE_EQ(t.wall_exposure, 1.0 * 1.0 + 3.0 * 1.0);
  const std::vector<PopulationAt> at = population_at_steps(run_of(5, 1.0, ev, 0.0, 4.0), {3});
  EXPECT_EQ(at[0].clusters, 3);
  EXPECT_EQ(at[0].wall_particles, 3);
}

TEST(PopulationRates, AMultiwayMergeCountsAsSuccessiveBinaryCollisions) {
  RateTallies t(3);
  tally_run(run_of(5, 1.0, {event(1, 1.0, "aggregation", {1, 1, 1}, {3})}, 0.0, 2.0), t);
  EXPECT_DOUBLE_EQ(t.aggregations, 1.0);
  EXPECT_DOUBLE_EQ(t.multiway_aggregations, 1.0);
  EXPECT_DOUBLE_EQ(t.collisions[0 * 3 + 0], 1.0);  // 1 + 1
  EXPECT_DOUBLE_EQ(t.collisions[0 * 3 + 1], 1.0);  // (2) + 1
}

TEST(PopulationRates, AHistoryThatCannotBeTheClustersOnesIsRefused) {
  RateTallies t(3);
  // No doublet exists at step 4.
  EXPECT_THROW(tally_run(run_of(4, 1.0, {event(4, 1.0, "aggregation", {2, 1}, {3})}, 0.0, 2.0), t),
               std::runtime_error);
  // Sizes that do not add up.
  EXPECT_THROW(tally_run(run_of(4, 1.0, {event(4, 1.0, "aggregation", {1, 1}, {3})}, 0.0, 2.0), t),
               std::runtime_error);
  // Detaching what never deposited.
  EXPECT_THROW(tally_run(run_of(4, 1.0, {event(4, 1.0, "detachment", {1})}, 0.0, 2.0), t), std::runtime_error);
  EXPECT_THROW(tally_run(run_of(4, 1.0, {event(4, 1.0, "melting", {1})}, 0.0, 2.0), t), std::runtime_error);
  // Replayed populations: clusters and particles on the wall at given steps.
  const RunForRates r = run_of(4, 1.0, {event(2, 1.0, "aggregation", {1, 1}, {2}), event(5, 2.0, "deposition", {1})},
                               0.0, 3.0);
  const std::vector<PopulationAt> at = population_at_steps(r, {0, 2, 4, 5});
  EXPECT_EQ(at[0].clusters, 4);
  EXPECT_EQ(at[1].clusters, 3);
  EXPECT_EQ(at[2].wall_particles, 0);
  EXPECT_EQ(at[3].wall_particles, 1);
}

// Constant kernel and breakage rate: every bin pair's beta and every bin's
// S are the same known numbers; pooled over 30 histories the estimates fall
// inside their 95 % intervals and within a few per cent, and over the
// histories one by one the interval of beta_11 holds the truth about as
// often as it says.
TEST(PopulationRates, RecoverKnownKernelsFromDrawnHistories) {
  const int n = 300, runs = 30;
  const double volume = 2.0, beta0 = 0.01, s0 = 0.5, t_end = 4.0;
  const int bins = size_bin(n) + 1;
  RateTallies pooled(bins);
  int covered = 0;
  for (int r = 0; r < runs; ++r) {
    const RunForRates run = run_of(n, volume, draw_history(n, volume, beta0, s0, t_end, 1000u + unsigned(r)), 0.0, t_end);
    tally_run(run, pooled);
    RateTallies one(bins);
    tally_run(run, one);
    const RateEstimate b = rate_estimate(one.collisions[0], one.pair_exposure[0], 0.95);
    covered += (b.lo <= beta0 && beta0 <= b.hi) ? 1 : 0;
  }
  EXPECT_GE(covered, 25);  // P(fewer than 25 of 30 at 95 % coverage) < 2 %
  int checked_pairs = 0, checked_bins = 0;
  for (int i = 0; i < bins; ++i)
    for (int j = i; j < bins; ++j) {
      const RateEstimate b = rate_estimate(pooled.collisions[i * bins + j], pooled.pair_exposure[i * bins + j], 0.95);
      if (b.count < 400) continue;
      ++checked_pairs;
      EXPECT_LE(b.lo, beta0) << "bins " << i << "," << j;
      EXPECT_GE(b.hi, beta0) << "bins " << i << "," << j;
      EXPECT_NEAR(b.value / beta0, 1.0, 0.15) << "bins " << i << "," << j;
    }
  for (int k = 1; k < bins; ++k) {
    const RateEstimate s = rate_estimate(pooled.breakups[k], pooled.cluster_exposure[k], 0.95);
    if (s.count < 400) continue;
    ++checked_bins;
    EXPECT_LE(s.lo, s0) << "bin " << k;
    EXPECT_GE(s.hi, s0) << "bin " << k;
  }
  EXPECT_GE(checked_pairs, 3);
  EXPECT_GE(checked_bins, 2);
  // beta_11 carries the most collisions: within 5 %.
  EXPECT_NEAR(pooled.collisions[0] / pooled.pair_exposure[0] / beta0, 1.0, 0.05);
  // Every breakup drawn is binary: two fragments each.
  double pieces = 0;
  for (int f = 0; f < bins; ++f) pieces += pooled.fragments[1 * bins + f];
  EXPECT_DOUBLE_EQ(pieces, 2.0 * pooled.breakups[1]);
}

// Singles that deposit at kd each and come off at ku each (no aggregation):
// k_dep = kd V / A_wall in m/s and k_det = ku.
TEST(PopulationRates, RecoverDepositionAndDetachmentRates) {
  const int n = 400;
  const double volume = 3.0, area = 2.0, kd = 0.2, ku = 0.5, t_end = 20.0;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<EventRecord> ev;
  int on_wall = 0;
  double t = 0.0;
  while (true) {
    const double dep = kd * (n - on_wall), det = ku * on_wall;
    t += -std::log(1.0 - u(rng)) / (dep + det);
    if (t > t_end) break;
    const bool deposits = u(rng) * (dep + det) < dep;
    on_wall += deposits ? 1 : -1;
    ev.push_back(event(long(ev.size()) + 1, t, deposits ? "deposition" : "detachment", {1}));
  }
  RunForRates run = run_of(n, volume, ev, 0.0, t_end);
  run.wall_area_m2 = area;
  RateTallies tal(size_bin(n) + 1);
  tally_run(run, tal);
  const RateEstimate k_dep = rate_estimate(tal.depositions, tal.deposition_exposure, 0.95);
  const RateEstimate k_det = rate_estimate(tal.detachments, tal.wall_exposure, 0.95);
  ASSERT_GT(tal.depositions, 1000);
  EXPECT_LE(k_dep.lo, kd * volume / area);
  EXPECT_GE(k_dep.hi, kd * volume / area);
  EXPECT_LE(k_det.lo, ku);
  EXPECT_GE(k_det.hi, ku);
  EXPECT_NEAR(k_dep.value / (kd * volume / area), 1.0, 0.1);
}
