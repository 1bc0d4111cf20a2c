#include "drivers/sweep.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <toml++/toml.h>

#include "core/scene_io.hpp"
#include "drivers/atomic_file.hpp"
#include "drivers/simulation.hpp"

namespace fs = std::filesystem;

namespace coagflow {
namespace {

std::string value_text(const toml::node& n) {
  std::ostringstream out;
  if (auto s = n.as_string()) return "\"" + s->get() + "\"";
  if (auto f = n.as_floating_point()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.12g", f->get());
    std::string t = buf;
    if (t.find_first_of(".eEn") == std::string::npos) t += ".0";
    return t;
  }
  if (auto i = n.as_integer()) return std::to_string(i->get());
  if (auto b = n.as_boolean()) return b->get() ? "true" : "false";
  throw std::invalid_argument("unsupported value type");
}

std::string folder_name(const std::vector<std::pair<std::string, std::string>>& varied) {
  std::string name;
  for (const auto& [k, v] : varied) {
    if (!name.empty()) name += "_";
    name += k.substr(k.find('.') + 1) + "=" + v;
  }
  for (char& c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '=' || c == '.' || c == '-' || c == '_' || c == '+')) c = '-';
  return name.empty() ? "base" : name;
}

}  // namespace

SweepPlan read_sweep(const std::string& path) {
  toml::table t;
  try {
    t = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw std::invalid_argument(path + ": " + std::string(e.description()));
  }
  SweepPlan plan;
  std::string mode = "grid";
  for (auto&& [k, v] : t) {
    const std::string key(k.str());
    if (key == "base") {
      if (!v.is_string()) throw std::invalid_argument(path + ": key 'base' must be a string (a scene file)");
      const std::string b = v.as_string()->get();
      plan.base_scene = b.empty() ? "" : (fs::path(path).parent_path() / b).string();
    } else if (key == "mode") {
      mode = v.is_string() ? v.as_string()->get() : "";
      if (mode != "grid" && mode != "zip")
        throw std::invalid_argument(path + ": key 'mode' = '" + mode + "': allowed are \"grid\" and \"zip\"");
    } else if (key == "set") {
      if (!v.is_table()) throw std::invalid_argument(path + ": [set] must be a table of section.key = value");
      for (auto&& [sk, sv] : *v.as_table()) plan.fixed.push_back(std::string(sk.str()) + "=" + value_text(sv));
    } else if (key == "vary") {
      if (!v.is_table()) throw std::invalid_argument(path + ": [vary] must be a table of section.key = [values]");
    } else {
      throw std::invalid_argument(path + ": unknown key '" + key + "' (allowed: base, mode, [set], [vary])");
    }
  }
  std::vector<std::vector<std::string>> values;
  if (auto vary = t["vary"].as_table()) {
    for (auto&& [vk, vv] : *vary) {
      auto arr = vv.as_array();
      if (!arr || arr->empty())
        throw std::invalid_argument(path + ": [vary] key '" + std::string(vk.str()) + "' must be a non-empty array");
      plan.varied_keys.emplace_back(vk.str());
      values.emplace_back();
      for (auto&& e : *arr) values.back().push_back(value_text(e));
    }
  }
  if (mode == "zip")
    for (size_t k = 1; k < values.size(); ++k)
      if (values[k].size() != values[0].size())
        throw std::invalid_argument(path + ": mode \"zip\" needs equally long [vary] arrays ('" + plan.varied_keys[k] + "')");
  // Enumerate the points.
  size_t count = values.empty() ? 1 : (mode == "zip" ? values[0].size() : 1);
  if (mode == "grid")
    for (const auto& v : values) count *= v.size();
  for (size_t p = 0; p < count; ++p) {
    SweepPoint pt;
    size_t rest = p;
    for (size_t k = 0; k < values.size(); ++k) {
      const size_t idx = mode == "zip" ? p : rest % values[k].size();
      if (mode == "grid") rest /= values[k].size();
      pt.varied.emplace_back(plan.varied_keys[k], values[k][idx]);
    }
    pt.overrides = plan.fixed;
    for (const auto& [k, v] : pt.varied) pt.overrides.push_back(k + "=" + v);
    pt.name = folder_name(pt.varied);
    plan.points.push_back(pt);
  }
  // Every point must be a valid scene before anything runs.
  for (const auto& pt : plan.points) load_scene(plan.base_scene, pt.overrides);
  return plan;
}

int run_sweep(const std::string& path, std::string out_dir, bool force) {
  SweepPlan plan;
  try {
    plan = read_sweep(path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coagflow: %s\n", e.what());
    return 2;
  }
  if (out_dir.empty()) out_dir = fs::path(path).stem().string() + ".sweep";
  fs::create_directories(out_dir);
  int worst = 0;
  using nlohmann::json;
  std::ostringstream table;
  for (const auto& k : plan.varied_keys) table << k << ",";
  table << "status,t_c_N3,t_c_N100,t_f_N3,t_f_N100,tGphi_c_N3,tGphi_c_N100,tGphi_f_N3,tGphi_f_N100,"
           "Rg_z_mean,Rg_z_std,eta_r_mean,eta_r_std,n_p_mean,n_p_std,n_w_mean,n_w_std,steps,wall_time_s,run_dir\n";
  for (const auto& pt : plan.points) {
    const std::string dir = out_dir + "/" + pt.name;
    auto finished = [&]() {
      std::ifstream in(dir + "/summary.json");
      if (!in) return false;
      try {
        return json::parse(in).value("status", "") == "finished";
      } catch (...) {
        return false;
      }
    };
    int rc = 0;
    if (!force && finished()) {
      std::printf("sweep: %s finished earlier, skipped\n", pt.name.c_str());
    } else {
      const bool resume = !force && fs::exists(dir + "/checkpoint.h5");
      std::printf("sweep: %s %s\n", resume ? "resuming" : "running", pt.name.c_str());
      std::fflush(stdout);
      try {
        const Scene s = resume ? load_scene(dir + "/scene.toml") : load_scene(plan.base_scene, pt.overrides);
        RunOptions opt;
        opt.run_dir = dir;
        opt.resume = resume;
        opt.force = true;
        Simulation sim(s, opt);
        rc = sim.run();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "coagflow: sweep point %s: %s\n", pt.name.c_str(), e.what());
        rc = 1;
      }
    }
    worst = std::max(worst, rc);
    for (const auto& kv : pt.varied) table << kv.second << ",";
    std::ifstream in(dir + "/summary.json");
    json j;
    try {
      j = json::parse(in);
    } catch (...) {
      table << "failed,,,,,,,,,,,,,,,,,,,," << dir << "\n";
      continue;
    }
    auto num = [](const json& v) -> std::string {
      if (v.is_null()) return "";
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.8g", v.get<double>());
      return buf;
    };
    const std::string status = j.value("status", "") == "finished" ? "finished" : "stopped";
    table << status << "," << num(j["t_c"]["N/3"]) << "," << num(j["t_c"]["N/100"]) << "," << num(j["t_f"]["N/3"]) << ","
          << num(j["t_f"]["N/100"]) << "," << num(j["tGphi_c"]["N/3"]) << "," << num(j["tGphi_c"]["N/100"]) << ","
          << num(j["tGphi_f"]["N/3"]) << "," << num(j["tGphi_f"]["N/100"]);
    for (const char* q : {"Rg_z", "eta_r", "n_p", "n_w"})
      table << "," << num(j["steady"][q]["mean"]) << "," << num(j["steady"][q]["std"]);
    table << "," << j["steps"].get<long long>() << "," << num(j["wall_time_s"]) << "," << dir << "\n";
  }
  io::write_text_atomic(out_dir + "/sweep.csv", table.str());
  std::printf("sweep: table in %s/sweep.csv\n", out_dir.c_str());
  return worst;
}

}  // namespace coagflow
