#include "drivers/rates_inputs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/scene/scene.hpp"
#include "drivers/scene_json.hpp"
#include "drivers/timeseries_writer.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace coagflow {

namespace {

std::vector<int> sizes_of(const std::string& field) {
  std::vector<int> out;
  if (field.empty() || field == "-" || field == "–") return out;
  for (const std::string& s : io::split_cells(field, ';')) out.push_back(std::stoi(s));
  return out;
}

std::vector<EventRecord> read_events(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read (the run needs output.events_check_steps > 0)");
  std::string line;
  std::getline(in, line);
  if (line != "step,t,tGphi,kind,sizes_before,sizes_after")
    throw std::runtime_error(path + ": not an events table (header '" + line + "')");
  std::vector<EventRecord> events;
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    const std::vector<std::string> f = io::split_cells(line);
    try {
      if (f.size() < 5) throw std::invalid_argument("too few fields");
      EventRecord e;
      e.step = std::stoll(f[0]);
      e.t = std::stod(f[1]);
      e.kind = f[3];
      e.before = sizes_of(f[4]);
      e.after = sizes_of(f.size() > 5 ? f[5] : "");
      if (!events.empty() && e.step < events.back().step) throw std::invalid_argument("steps not in order");
      events.push_back(std::move(e));
    } catch (const std::exception& ex) {
      throw std::runtime_error(path + ": line " + std::to_string(row) + " unreadable (" + ex.what() + "): " + line);
    }
  }
  return events;
}

// step, n_clusters, n_w of each row of timeseries.csv.
struct SeriesRow {
  long long step;
  long long clusters, wall;
};
std::vector<SeriesRow> read_series(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read");
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> head = io::split_cells(line);
  auto column = [&](const char* name) {
    const auto it = std::find(head.begin(), head.end(), name);
    if (it == head.end()) throw std::runtime_error(path + ": no column " + name);
    return std::size_t(it - head.begin());
  };
  const std::size_t c_step = column("step"), c_clusters = column("n_clusters"), c_wall = column("n_w");
  std::vector<SeriesRow> rows;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = io::split_cells(line);
    if (f.size() < head.size()) continue;  // a torn last line
    rows.push_back({std::stoll(f[c_step]), std::stoll(f[c_clusters]), std::stoll(f[c_wall])});
  }
  return rows;
}

void flatten(const json& j, const std::string& prefix, std::vector<std::pair<std::string, std::string>>& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object())
      flatten(*it, key, out);
    else
      out.emplace_back(key, it->is_string() ? it->get<std::string>() : it->dump());
  }
}

// Keys that do not change what the run simulates (or how its events were
// sampled): they do not split groups.
bool ignored_for_grouping(const std::string& key) {
  if (key == "scene.seed") return true;
  return key.rfind("output.", 0) == 0 && key != "output.events_check_steps";
}

RunFolder read_run_folder(const std::string& dir, const RatesWindow& window) {
  RunFolder r;
  r.dir = dir;
  r.run.name = dir;
  json j;
  {
    std::ifstream in(dir + "/summary.json");
    try {
      j = json::parse(in);
    } catch (const std::exception& e) {
      throw std::runtime_error(dir + "/summary.json: unreadable (" + e.what() + ")");
    }
  }
  try {
    r.status = j.at("status").get<std::string>();
    r.run.n_particles = j.at("n_particles").get<int>();
    const double box = j.at("box_m").get<double>();
    r.run.volume_m3 = box * box * box;
    r.run.wall_area_m2 = box * box;
    const json& scene = j.at("scene");
    r.shear_rate = scene.at("flow").at("shear_rate").get<double>();
    r.volume_fraction = scene.at("scene").at("volume_fraction").get<double>();
    r.radius = scene.at("particles").at("radius").get<double>();
    const double dt = scene.at("time").at("dt").get<double>();
    const double t_end = double(j.at("steps").get<long long>()) * dt;
    const double gphi = r.shear_rate * r.volume_fraction;
    double from = 0.0, to = t_end;
    if (window.steady) {
      const json& w = j.at("steady").at("window_tGphi");
      from = w.at(0).get<double>() / gphi;
      to = std::min(t_end, w.at(1).get<double>() / gphi);
    }
    if (window.from_tGphi >= 0.0 || window.to_tGphi >= 0.0) {
      if (!(gphi > 0.0))
        throw std::runtime_error("a window in t G phi needs G > 0 (flow.shear_rate is 0); give none for the whole run");
      if (window.from_tGphi >= 0.0) from = window.from_tGphi / gphi;
      if (window.to_tGphi >= 0.0) to = std::min(t_end, window.to_tGphi / gphi);
    }
    if (!(to > from))
      throw std::runtime_error("the window [" + std::to_string(from * gphi) + ", " + std::to_string(to * gphi) +
                               "] in t G phi is empty: the run ends at t G phi = " + std::to_string(t_end * gphi));
    r.run.t_from = from;
    r.run.t_to = to;
    r.window_tGphi[0] = from * gphi;
    r.window_tGphi[1] = to * gphi;
    flatten(scene, "", r.scene_keys);
    // Keys a run's program did not know yet take their defaults, so runs
    // of one physics written by different versions group together.
    static const std::vector<std::pair<std::string, std::string>> defaults = [] {
      std::vector<std::pair<std::string, std::string>> d;
      flatten(json::parse(scene_to_json(Scene{})), "", d);
      return d;
    }();
    for (const auto& kv : defaults)
      if (std::none_of(r.scene_keys.begin(), r.scene_keys.end(), [&](const auto& k) { return k.first == kv.first; }))
        r.scene_keys.push_back(kv);
    std::sort(r.scene_keys.begin(), r.scene_keys.end());
    json physics = json::object();
    for (const auto& kv : r.scene_keys)
      if (!ignored_for_grouping(kv.first)) physics[kv.first] = kv.second;
    r.physics = physics.dump();
  } catch (const json::exception& e) {
    throw std::runtime_error(dir + "/summary.json: " + e.what());
  }
  r.run.events = read_events(dir + "/events.csv");
  // The events must be the whole history: replayed from N singles they give
  // every time-series row's n_clusters and n_w where the row falls on a check.
  long long check_steps = 0;
  for (const auto& kv : r.scene_keys)
    if (kv.first == "output.events_check_steps") check_steps = std::stoll(kv.second);
  if (check_steps <= 0) throw std::runtime_error(dir + ": output.events_check_steps is 0: the run wrote no events");
  std::vector<long long> steps;
  std::vector<SeriesRow> rows;
  const long long first_step =
      !r.run.events.empty() && r.run.events.front().kind == "census" ? r.run.events.front().step : 0;
  if (first_step > 0) {
    r.run.t_from = std::max(r.run.t_from, r.run.events.front().t);
    r.window_tGphi[0] = std::max(r.window_tGphi[0], r.run.events.front().t * r.shear_rate * r.volume_fraction);
    if (!(r.run.t_to > r.run.t_from))
      throw std::runtime_error(dir + ": the window ends before the events begin (their census is at step " +
                               std::to_string(first_step) + ")");
  }
  for (const SeriesRow& row : read_series(dir + "/timeseries.csv"))
    if (row.step % check_steps == 0 && row.step >= first_step) {
      rows.push_back(row);
      steps.push_back(row.step);
    }
  const std::vector<PopulationAt> pop = population_at_steps(r.run, steps);
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (pop[k].clusters != rows[k].clusters || pop[k].wall_particles != rows[k].wall)
      throw std::runtime_error(dir + ": events.csv does not explain timeseries.csv at step " +
                               std::to_string(rows[k].step) + " (clusters " + std::to_string(pop[k].clusters) +
                               " from the events, " + std::to_string(rows[k].clusters) + " in the row; n_w " +
                               std::to_string(pop[k].wall_particles) + " against " + std::to_string(rows[k].wall) +
                               "): the events must be one uninterrupted record from step 0 or from their census "
                               "(a run resumed from a checkpoint written before events.csv had censuses is not)");
  return r;
}

}  // namespace

std::vector<RunFolder> read_run_folders(const std::vector<std::string>& paths, const RatesWindow& window) {
  std::vector<std::string> dirs;
  std::vector<bool> named;  // given as an argument (not found inside one)
  for (const std::string& p : paths) {
    if (!fs::is_directory(p)) throw std::runtime_error(p + ": not a folder");
    if (fs::exists(fs::path(p) / "summary.json")) {
      dirs.push_back(p);
      named.push_back(true);
      continue;
    }
    std::vector<std::string> inner;
    bool any_run = false;
    for (const auto& entry : fs::directory_iterator(p)) {
      if (!entry.is_directory()) continue;
      const bool has_summary = fs::exists(entry.path() / "summary.json");
      const bool is_run = has_summary || fs::exists(entry.path() / "timeseries.csv");
      any_run = any_run || is_run;
      if (has_summary && !fs::exists(entry.path() / "events.csv"))
        std::fprintf(stderr, "coagflow rates: %s has no events.csv (output.events_check_steps = 0), skipped\n",
                     entry.path().string().c_str());
      else if (has_summary)
        inner.push_back(entry.path().string());
      else if (is_run)
        std::fprintf(stderr, "coagflow rates: %s has no summary.json (unfinished), skipped\n",
                     entry.path().string().c_str());
    }
    if (!any_run)
      throw std::runtime_error(p + ": neither a run folder (summary.json) nor a folder of run folders");
    std::sort(inner.begin(), inner.end());
    dirs.insert(dirs.end(), inner.begin(), inner.end());
    named.insert(named.end(), inner.size(), false);
  }
  std::vector<RunFolder> runs;
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    const std::string& d = dirs[k];
    // A run named as an argument must be usable; one found in a folder of
    // runs that is not (its events resumed mid-way, say) is left out, loudly.
    try {
      runs.push_back(read_run_folder(d, window));
    } catch (const std::runtime_error& e) {
      if (named[k]) throw;
      std::fprintf(stderr, "coagflow rates: skipped: %s\n", e.what());
      continue;
    }
    if (runs.back().status != "finished")
      std::fprintf(stderr, "coagflow rates: %s did not finish (%s); its events up to the stop are used\n", d.c_str(),
                   runs.back().status.c_str());
  }
  if (runs.empty()) throw std::runtime_error("no finished run folders with events among the arguments");
  return runs;
}

std::vector<RunGroup> group_runs(const std::vector<RunFolder>& runs) {
  std::vector<RunGroup> groups;
  std::vector<std::string> keys;  // the physics of each group
  for (const RunFolder& r : runs) {
    const auto it = std::find(keys.begin(), keys.end(), r.physics);
    if (it == keys.end()) {
      keys.push_back(r.physics);
      groups.emplace_back();
      groups.back().runs.push_back(&r);
    } else {
      groups[it - keys.begin()].runs.push_back(&r);
    }
  }
  if (groups.size() < 2) return groups;
  // The keys whose values differ between the groups name them.
  std::map<std::string, std::vector<std::string>> values;
  for (const RunGroup& g : groups)
    for (const auto& kv : g.runs.front()->scene_keys)
      if (!ignored_for_grouping(kv.first)) values[kv.first].push_back(kv.second);
  std::vector<std::string> varied;
  for (const auto& kv : values) {
    const bool differs = kv.second.size() != groups.size() ||
                         std::any_of(kv.second.begin(), kv.second.end(),
                                     [&](const std::string& v) { return v != kv.second.front(); });
    if (differs) varied.push_back(kv.first);
  }
  for (RunGroup& g : groups) {
    for (const std::string& key : varied) {
      std::string value;
      for (const auto& kv : g.runs.front()->scene_keys)
        if (kv.first == key) value = kv.second;
      g.varied.emplace_back(key, value);
      const std::string short_key = key.substr(key.rfind('.') + 1);
      g.name += (g.name.empty() ? "" : "_") + short_key + "=" + value;
    }
  }
  return groups;
}

}  // namespace coagflow
