#include "drivers/rates_report.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "drivers/atomic_file.hpp"

using nlohmann::json;

namespace coagflow {

namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.8g", v);
  return buf;
}

json estimate_json(const RateEstimate& r) {
  const auto finite = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"value", finite(r.value)}, {"lo", finite(r.lo)}, {"hi", finite(r.hi)}, {"count", r.count},
          {"exposure", r.exposure}};
}

int largest_bin(const RunGroup& g) {
  int n = 1;
  for (const RunFolder* r : g.runs) n = std::max(n, r->run.n_particles);
  return size_bin(n);
}

}  // namespace

RateTallies tally_group(const RunGroup& group) {
  RateTallies tal(largest_bin(group) + 1);
  for (const RunFolder* r : group.runs) tally_run(r->run, tal);
  return tal;
}

json rates_summary(const RunGroup& group, const RateTallies& t, double confidence) {
  const RunFolder& first = *group.runs.front();
  json j;
  json runs = json::array();
  for (const RunFolder* r : group.runs)
    runs.push_back({{"dir", r->dir}, {"window_tGphi", {r->window_tGphi[0], r->window_tGphi[1]}},
                    {"window_s", {r->run.t_from, r->run.t_to}}, {"status", r->status}});
  j["runs"] = runs;
  j["confidence"] = confidence;
  json varied = json::object();
  for (const auto& kv : group.varied) varied[kv.first] = kv.second;
  j["varied"] = varied;
  j["n_particles"] = first.run.n_particles;
  j["shear_rate"] = first.shear_rate;
  j["radius"] = first.radius;
  j["volume_fraction"] = first.volume_fraction;
  j["window_time_s"] = t.window_time;
  j["aggregations"] = t.aggregations;
  j["multiway_aggregations"] = t.multiway_aggregations;
  const RateEstimate beta11 = rate_estimate(t.collisions[0], t.pair_exposure[0], confidence);
  j["beta_11"] = estimate_json(beta11);
  // Smoluchowski (1917): straight streamlines of simple shear bring centres
  // within d = 2 Rp of a singlet at (4/3) G d^3 per pair and unit volume.
  const double d = 2.0 * first.radius;
  const double smol = 4.0 / 3.0 * first.shear_rate * d * d * d;
  if (smol > 0.0)
    j["smoluchowski"] = {{"beta_11", smol},
                         {"alpha_11",
                          {{"value", beta11.value / smol}, {"lo", beta11.lo / smol}, {"hi", beta11.hi / smol}}}};
  else
    j["smoluchowski"] = nullptr;
  double breakups = 0, erosions = 0, exposure_ge2 = 0;
  for (int k = 0; k < t.bins; ++k) {
    breakups += t.breakups[k];
    erosions += t.erosions[k];
    if (k > 0) exposure_ge2 += t.cluster_exposure[k];
  }
  j["breakups"] = breakups;
  j["erosions"] = erosions;
  j["breakup_rate_per_cluster"] = estimate_json(rate_estimate(breakups, exposure_ge2, confidence));
  const double per_deposition = t.depositions > 0 ? t.deposited_particles / t.depositions : 1.0;
  const double per_detachment = t.detachments > 0 ? t.detached_particles / t.detachments : 1.0;
  j["deposition"] = {{"events", t.depositions},
                     {"particles", t.deposited_particles},
                     {"k_dep_m_per_s", estimate_json(rate_estimate(t.depositions, t.deposition_exposure, confidence,
                                                                   per_deposition))}};
  j["detachment"] = {{"events", t.detachments},
                     {"particles", t.detached_particles},
                     {"k_det_per_s", estimate_json(rate_estimate(t.detachments, t.wall_exposure, confidence,
                                                                 per_detachment))}};
  return j;
}

void write_group_rates(const std::string& dir, const RateTallies& t, const json& summary, double confidence) {
  const int bins = t.bins;
  std::ostringstream agg;
  agg << "i_smallest,i_largest,j_smallest,j_largest,collisions,exposure_s_per_m3,beta_m3_per_s,beta_lo,beta_hi\n";
  for (int i = 0; i < bins; ++i)
    for (int j = i; j < bins; ++j) {
      const int k = i * bins + j;
      if (!(t.pair_exposure[k] > 0.0)) continue;
      const RateEstimate r = rate_estimate(t.collisions[k], t.pair_exposure[k], confidence);
      agg << bin_smallest(i) << "," << bin_largest(i) << "," << bin_smallest(j) << "," << bin_largest(j) << ","
          << t.collisions[k] << "," << num(t.pair_exposure[k]) << "," << num(r.value) << "," << num(r.lo) << ","
          << num(r.hi) << "\n";
    }
  std::ostringstream brk;
  brk << "k_smallest,k_largest,cluster_exposure_s,breakups,S_per_s,S_lo,S_hi,erosions,erosion_per_s,erosion_lo,"
         "erosion_hi,mean_fragments\n";
  std::ostringstream frag;
  frag << "k_smallest,k_largest,fragment_smallest,fragment_largest,fragments,fraction\n";
  for (int k = 1; k < bins; ++k) {
    if (!(t.cluster_exposure[k] > 0.0)) continue;
    const RateEstimate s = rate_estimate(t.breakups[k], t.cluster_exposure[k], confidence);
    const RateEstimate e = rate_estimate(t.erosions[k], t.cluster_exposure[k], confidence);
    double pieces = 0;
    for (int f = 0; f < bins; ++f) pieces += t.fragments[k * bins + f];
    brk << bin_smallest(k) << "," << bin_largest(k) << "," << num(t.cluster_exposure[k]) << "," << t.breakups[k]
        << "," << num(s.value) << "," << num(s.lo) << "," << num(s.hi) << "," << t.erosions[k] << ","
        << num(e.value) << "," << num(e.lo) << "," << num(e.hi) << ","
        << (t.breakups[k] > 0 ? num(pieces / t.breakups[k]) : "") << "\n";
    for (int f = 0; f < bins; ++f)
      if (t.fragments[k * bins + f] > 0)
        frag << bin_smallest(k) << "," << bin_largest(k) << "," << bin_smallest(f) << "," << bin_largest(f) << ","
             << t.fragments[k * bins + f] << "," << num(t.fragments[k * bins + f] / pieces) << "\n";
  }
  io::write_text_atomic(dir + "/aggregation.csv", agg.str());
  io::write_text_atomic(dir + "/breakage.csv", brk.str());
  io::write_text_atomic(dir + "/fragments.csv", frag.str());
  io::write_text_atomic(dir + "/rates.json", summary.dump(1) + "\n");
}

void write_group_table(const std::string& path, const std::vector<RunGroup>& groups, const std::vector<json>& sums) {
  std::ostringstream out;
  for (const auto& kv : groups.front().varied) out << kv.first << ",";
  out << "runs,aggregations,beta_11,beta_11_lo,beta_11_hi,alpha_11,alpha_11_lo,alpha_11_hi,breakups,"
         "breakup_rate_per_cluster,breakup_rate_lo,breakup_rate_hi,k_dep_m_per_s,k_dep_lo,k_dep_hi,k_det_per_s,"
         "k_det_lo,k_det_hi,folder\n";
  const auto v = [](const json& x) { return x.is_null() ? std::string() : num(x.get<double>()); };
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const json& s = sums[g];
    for (const auto& kv : groups[g].varied) out << kv.second << ",";
    const json& a = s["smoluchowski"].is_null() ? json{{"value", nullptr}, {"lo", nullptr}, {"hi", nullptr}}
                                                : s["smoluchowski"]["alpha_11"];
    const json& b = s["breakup_rate_per_cluster"];
    const json& kd = s["deposition"]["k_dep_m_per_s"];
    const json& kt = s["detachment"]["k_det_per_s"];
    out << groups[g].runs.size() << "," << v(s["aggregations"]) << "," << v(s["beta_11"]["value"]) << ","
        << v(s["beta_11"]["lo"]) << "," << v(s["beta_11"]["hi"]) << "," << v(a["value"]) << "," << v(a["lo"]) << ","
        << v(a["hi"]) << "," << v(s["breakups"]) << "," << v(b["value"]) << "," << v(b["lo"]) << "," << v(b["hi"])
        << "," << v(kd["value"]) << "," << v(kd["lo"]) << "," << v(kd["hi"]) << "," << v(kt["value"]) << ","
        << v(kt["lo"]) << "," << v(kt["hi"]) << "," << groups[g].name << "\n";
  }
  io::write_text_atomic(path, out.str());
}

}  // namespace coagflow
