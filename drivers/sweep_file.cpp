// Reading a sweep file (TOML). Kept apart from the runner, which includes
// Kokkos: under CUDA this file is compiled host-only (toml++ clashes with
// CUDA's __noinline__ macro).
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

#include "core/scene/scene_io.hpp"
#include "drivers/scene_file.hpp"
#include "core/scene/toml_guard.hpp"
#include "drivers/sweep.hpp"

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

// The file's TOML, read only when toml++ may read it (core/scene/toml_guard.hpp).
toml::table parse_sweep_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot open the sweep file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  const TomlTextProblem unsafe = toml_text_problem(text);
  if (unsafe.line > 0)
    throw std::invalid_argument(path + ":" + std::to_string(unsafe.line) + ":" + std::to_string(unsafe.column) +
                                ": TOML syntax error: " + unsafe.what);
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    const auto& at = e.source().begin;
    throw std::invalid_argument(path + ":" + std::to_string(at.line) + ":" + std::to_string(at.column) +
                                ": TOML syntax error: " + std::string(e.description()));
  }
}

}  // namespace

bool is_sweep_file(const std::string& path) {
  toml::table t;
  try {
    t = parse_sweep_text(path);
  } catch (const std::invalid_argument&) {
    return false;
  }
  for (const char* key : {"base", "mode", "set", "vary"})
    if (t.contains(key)) return true;
  return false;
}

SweepPlan read_sweep(const std::string& path) {
  const toml::table t = parse_sweep_text(path);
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

}  // namespace coagflow
