// Scene files: one table of keys drives parsing, writing and comparing, so
// a key added to core/scene/scene.hpp needs one line here (and a row in
// docs/scenes.md). Validation rules are written out per key below.
#include "core/scene/scene_io.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>

#include "core/derived.hpp"
#include "core/scene/toml_guard.hpp"

namespace coagflow {

namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------- key table

enum class Kind { Real, Int, Int64, Bool, Text };

struct Key {
  const char* section;
  const char* name;
  Kind kind;
  void* (*field)(Scene&);
  const char* comment;  // written after the value in scene.toml
};

#define COAGFLOW_FIELD(sec, member) [](Scene& s) -> void* { return &s.sec.member; }

const Key kKeys[] = {
    {"scene", "n_particles", Kind::Int, COAGFLOW_FIELD(scene, n_particles), "number of primary particles"},
    {"scene", "volume_fraction", Kind::Real, COAGFLOW_FIELD(scene, volume_fraction), "phi (derived when box > 0)"},
    {"scene", "seed", Kind::Int64, COAGFLOW_FIELD(scene, seed), "random placement seed"},
    {"scene", "box", Kind::Real, COAGFLOW_FIELD(scene, box), "m; 0 = L from n_particles and volume_fraction"},
    {"scene", "positions", Kind::Text, COAGFLOW_FIELD(scene, positions), "CSV x,y,z[,vx,vy,vz] (m, m/s); \"\" = random"},
    {"scene", "min_gap", Kind::Real, COAGFLOW_FIELD(scene, min_gap), "initial surface gap / Rp [choice]"},
    {"scene", "radius_spread", Kind::Real, COAGFLOW_FIELD(scene, radius_spread), "log-normal relative std of radius"},

    {"particles", "radius", Kind::Real, COAGFLOW_FIELD(particles, radius), "Rp, m"},
    {"particles", "density", Kind::Real, COAGFLOW_FIELD(particles, density), "rho_p, kg m^-3"},
    {"particles", "young_modulus", Kind::Real, COAGFLOW_FIELD(particles, young_modulus), "E, Pa"},
    {"particles", "poisson_ratio", Kind::Real, COAGFLOW_FIELD(particles, poisson_ratio), "nu"},
    {"particles", "surface_energy", Kind::Real, COAGFLOW_FIELD(particles, surface_energy), "gamma, J m^-2"},
    {"particles", "hamaker", Kind::Real, COAGFLOW_FIELD(particles, hamaker), "A_H, J"},
    {"particles", "surface_potential", Kind::Real, COAGFLOW_FIELD(particles, surface_potential), "psi, V (0 = no double layer)"},
    {"particles", "debye_length", Kind::Real, COAGFLOW_FIELD(particles, debye_length), "1/kappa, m [choice]"},
    {"particles", "ionic_strength", Kind::Real, COAGFLOW_FIELD(particles, ionic_strength), "mol/L; > 0 sets debye_length"},
    {"particles", "relative_permittivity", Kind::Real, COAGFLOW_FIELD(particles, relative_permittivity), "eps_r [choice]"},
    {"particles", "friction", Kind::Real, COAGFLOW_FIELD(particles, friction), "mu_eff"},
    {"particles", "rolling_angle", Kind::Real, COAGFLOW_FIELD(particles, rolling_angle), "theta_crit, rad"},
    {"particles", "restitution", Kind::Real, COAGFLOW_FIELD(particles, restitution), "e of the normal damping"},
    {"particles", "damping", Kind::Bool, COAGFLOW_FIELD(particles, damping), "normal contact damping [choice]"},
    {"particles", "sliding", Kind::Bool, COAGFLOW_FIELD(particles, sliding), "sliding friction"},
    {"particles", "rolling", Kind::Bool, COAGFLOW_FIELD(particles, rolling), "rolling resistance"},
    {"particles", "twisting", Kind::Bool, COAGFLOW_FIELD(particles, twisting), "twisting resistance"},
    {"particles", "min_gap_no_adhesion", Kind::Real, COAGFLOW_FIELD(particles, min_gap_no_adhesion), "h_min for gamma = 0, m [choice]"},
    {"particles", "dlvo_cutoff", Kind::Real, COAGFLOW_FIELD(particles, dlvo_cutoff), "relative DLVO force cut-off [choice]"},

    {"walls", "lower", Kind::Text, COAGFLOW_FIELD(walls, lower), "\"repulsive\" or \"adhesive\""},
    {"walls", "hydration_F0", Kind::Real, COAGFLOW_FIELD(walls, hydration_F0), "F0, N m^-2"},
    {"walls", "hydration_delta0", Kind::Real, COAGFLOW_FIELD(walls, hydration_delta0), "delta0, m"},
    {"walls", "hydration_cutoff", Kind::Real, COAGFLOW_FIELD(walls, hydration_cutoff), "relative hydration force cut-off [choice]"},
    {"walls", "surface_energy", Kind::Real, COAGFLOW_FIELD(walls, surface_energy), "gamma_w, J m^-2 (adhesive wall)"},
    {"walls", "hamaker", Kind::Real, COAGFLOW_FIELD(walls, hamaker), "A_pw, J (adhesive wall)"},
    {"walls", "young_modulus", Kind::Real, COAGFLOW_FIELD(walls, young_modulus), "E_w, Pa"},
    {"walls", "poisson_ratio", Kind::Real, COAGFLOW_FIELD(walls, poisson_ratio), "nu_w"},

    {"flow", "shear_rate", Kind::Real, COAGFLOW_FIELD(flow, shear_rate), "G, s^-1"},
    {"flow", "viscosity", Kind::Real, COAGFLOW_FIELD(flow, viscosity), "eta_f, Pa s"},
    {"flow", "density", Kind::Real, COAGFLOW_FIELD(flow, density), "rho_f, kg m^-3"},
    {"flow", "coupling", Kind::Text, COAGFLOW_FIELD(flow, coupling), "\"one-way\" or \"two-way\""},
    {"flow", "cell_size", Kind::Real, COAGFLOW_FIELD(flow, cell_size), "grid cell edge / Rp"},
    {"flow", "kernel_width", Kind::Real, COAGFLOW_FIELD(flow, kernel_width), "Gaussian sigma / cell edge [choice]"},
    {"flow", "solver_tolerance", Kind::Real, COAGFLOW_FIELD(flow, solver_tolerance), "relative CG tolerance"},
    {"flow", "viscous_form", Kind::Text, COAGFLOW_FIELD(flow, viscous_form), "\"suspension\", \"flux\" or \"paper\""},
    {"flow", "pressure_force", Kind::Bool, COAGFLOW_FIELD(flow, pressure_force), "-V_p <grad p> on the particles (two-way)"},

    {"lubrication", "enabled", Kind::Bool, COAGFLOW_FIELD(lubrication, enabled), "squeeze lubrication"},
    {"lubrication", "eps_in", Kind::Real, COAGFLOW_FIELD(lubrication, eps_in), "inner gap clamp / R [choice]"},
    {"lubrication", "eps_out", Kind::Real, COAGFLOW_FIELD(lubrication, eps_out), "outer gap / R [choice]"},
    {"lubrication", "tangential", Kind::Bool, COAGFLOW_FIELD(lubrication, tangential), "log-term shear lubrication"},
    {"lubrication", "pair_normal", Kind::Text, COAGFLOW_FIELD(lubrication, pair_normal),
     "\"jeffrey-onishi\" (near field) or \"honig\" (near and far field)"},
    {"lubrication", "honig_reach", Kind::Real, COAGFLOW_FIELD(lubrication, honig_reach),
     "gap / R where the \"honig\" resistance ends"},

    {"brownian", "enabled", Kind::Bool, COAGFLOW_FIELD(brownian, enabled), "thermal forces and torques"},
    {"brownian", "temperature", Kind::Real, COAGFLOW_FIELD(brownian, temperature), "T, K"},

    {"time", "dt", Kind::Real, COAGFLOW_FIELD(time, dt), "particle step, s"},
    {"time", "fluid_steps_per_shear_time", Kind::Int, COAGFLOW_FIELD(time, fluid_steps_per_shear_time), "dt_F = 1/(this G)"},
    {"time", "end_tGphi", Kind::Real, COAGFLOW_FIELD(time, end_tGphi), "end at t G phi (0 = unset)"},
    {"time", "end_time", Kind::Real, COAGFLOW_FIELD(time, end_time), "end at t, s (0 = unset)"},
    {"time", "max_steps", Kind::Int64, COAGFLOW_FIELD(time, max_steps), "0 = unlimited"},
    {"time", "integrator", Kind::Text, COAGFLOW_FIELD(time, integrator), "\"implicit\", \"implicit-stiff\" or \"explicit\""},
    {"time", "implicit_iterations", Kind::Int, COAGFLOW_FIELD(time, implicit_iterations), "CG iteration cap"},
    {"time", "implicit_tolerance", Kind::Real, COAGFLOW_FIELD(time, implicit_tolerance), "residual relative to the warm start's"},
    {"time", "skin", Kind::Real, COAGFLOW_FIELD(time, skin), "neighbour skin / Rp"},
    {"time", "rebuild_every", Kind::Int, COAGFLOW_FIELD(time, rebuild_every), "0 = on displacement > skin/2"},
    {"time", "max_overlap", Kind::Real, COAGFLOW_FIELD(time, max_overlap), "stability guard / Rp"},
    {"time", "sort_every", Kind::Int, COAGFLOW_FIELD(time, sort_every), "spatial sort every N steps, 0 = never"},

    {"output", "interval_tGphi", Kind::Real, COAGFLOW_FIELD(output, interval_tGphi), "time-series cadence in t G phi"},
    {"output", "snapshot_interval_tGphi", Kind::Real, COAGFLOW_FIELD(output, snapshot_interval_tGphi), "snapshot cadence in t G phi"},
    {"output", "checkpoint_interval_s", Kind::Real, COAGFLOW_FIELD(output, checkpoint_interval_s), "wall-clock s"},
    {"output", "progress", Kind::Bool, COAGFLOW_FIELD(output, progress), "progress line on a terminal"},
    {"output", "steady_window", Kind::Real, COAGFLOW_FIELD(output, steady_window), "last fraction for steady means"},
    {"output", "crossing_check_steps", Kind::Int, COAGFLOW_FIELD(output, crossing_check_steps), "t_c, t_f resolution in steps, 0 = rows"},
    {"output", "events_check_steps", Kind::Int, COAGFLOW_FIELD(output, events_check_steps), "events.csv cadence in steps, 0 = none"},
};

#undef COAGFLOW_FIELD

const char* const kSections[] = {"scene", "particles", "walls", "flow", "lubrication", "brownian", "time", "output"};

std::string full_name(const Key& k) { return std::string(k.section) + "." + k.name; }

const Key* find_key(const std::string& section, const std::string& name) {
  for (const Key& k : kKeys)
    if (section == k.section && name == k.name) return &k;
  return nullptr;
}

bool is_section(const std::string& name) {
  for (const char* s : kSections)
    if (name == s) return true;
  return false;
}

template <class T>
T& ref(Scene& s, const Key& k) {
  return *static_cast<T*>(k.field(s));
}
template <class T>
const T& ref(const Scene& s, const Key& k) {
  return *static_cast<const T*>(k.field(const_cast<Scene&>(s)));
}

// ---------------------------------------------------------------- text

// Shortest decimal that reads back to the same double, in TOML float syntax.
std::string format_real(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[40];
  int digits = 1;
  for (; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  if (v == std::floor(v) && std::fabs(v) < 1e5) {  // small integral values: 1000.0, not 1e3
    std::snprintf(buf, sizeof buf, "%.1f", v);
    return buf;
  }
  std::string general = buf;
  // The same digits in exponent form, without '+' and leading exponent zeros (1e-7, 2e8).
  std::snprintf(buf, sizeof buf, "%.*e", digits - 1, v);
  std::string mantissa(buf), exponent;
  const auto e = mantissa.find('e');
  exponent = mantissa.substr(e + 1);
  mantissa.resize(e);
  const bool negative = exponent[0] == '-';
  exponent.erase(0, exponent.find_first_not_of("+-0"));
  if (exponent.empty()) exponent = "0";
  const std::string scientific = mantissa + "e" + (negative ? "-" : "") + exponent;
  std::string text = scientific.size() < general.size() ? scientific : general;
  if (text.find_first_of(".eE") == std::string::npos) text += ".0";
  return text;
}

std::string quote(const std::string& text) {
  std::string out = "\"";
  for (unsigned char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char esc[8];
          std::snprintf(esc, sizeof esc, "\\u%04x", c);
          out += esc;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

std::string value_text(const Scene& s, const Key& k) {
  switch (k.kind) {
    case Kind::Real: return format_real(ref<double>(s, k));
    case Kind::Int: return std::to_string(ref<int>(s, k));
    case Kind::Int64: return std::to_string(ref<long long>(s, k));
    case Kind::Bool: return ref<bool>(s, k) ? "true" : "false";
    case Kind::Text: return quote(ref<std::string>(s, k));
  }
  return "";
}

std::string node_text(const toml::node& node) {
  if (node.is_table()) return "(a table)";
  if (const auto* v = node.as_floating_point()) return format_real(v->get());
  if (const auto* v = node.as_string()) return quote(v->get());
  std::ostringstream os;
  node.visit([&os](const auto& n) { os << n; });
  std::string text = os.str();
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

const char* type_phrase(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number with a fraction";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    default: return "a date or time";
  }
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

int edit_distance(const std::string& a, const std::string& b) {
  std::vector<int> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    int diagonal = row[0];
    row[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j) {
      const int up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// "did you mean" for an unknown section.key: the same key name in another
// section first, else the closest full name within edit distance 3.
std::string suggestion(const std::string& section, const std::string& name) {
  const std::string lname = lower(name);
  for (const Key& k : kKeys)
    if (lname == k.name && lower(section) != k.section) return full_name(k);
  const std::string wanted = lower(section.empty() ? name : section + "." + name);
  int best = 4;
  std::string found;
  for (const Key& k : kKeys) {
    const int d = edit_distance(wanted, full_name(k));
    if (d < best) {
      best = d;
      found = full_name(k);
    }
  }
  return found;
}

std::string nearest_section(const std::string& section) {
  int best = 4;
  std::string found;
  for (const char* s : kSections) {
    const int d = edit_distance(lower(section), s);
    if (d < best) {
      best = d;
      found = s;
    }
  }
  return found;
}

std::string section_keys(const std::string& section) {
  std::string list;
  for (const Key& k : kKeys)
    if (section == k.section) list += (list.empty() ? "" : ", ") + std::string(k.name);
  return list;
}

std::string section_list() {
  std::string list;
  for (const char* s : kSections) list += (list.empty() ? "" : ", ") + std::string(s);
  return list;
}

// ---------------------------------------------------------------- context

// Where each key's value came from, so a message can point at it.
struct Origin {
  int line = 0;               // in the scene file
  std::string override_text;  // the --set argument
};

struct Context {
  std::string source;  // file name for messages ("" = no file)
  std::map<std::string, Origin> origins;
  fs::path file_dir;   // relative positions in the file are taken from here
  bool positions_from_override = false;
  bool volume_fraction_given = false;
  bool debye_length_given = false;

  std::string file_label() const { return source.empty() ? "(no scene file)" : source; }

  std::string where(const std::string& key) const {
    const auto it = origins.find(key);
    if (it == origins.end()) return file_label();
    if (!it->second.override_text.empty()) return file_label() + ": --set '" + it->second.override_text + "'";
    if (it->second.line > 0) return file_label() + ":" + std::to_string(it->second.line);
    return file_label();
  }

  [[noreturn]] void fail(const std::string& key, const std::string& value, const std::string& allowed) const {
    throw SceneError(where(key) + ": key '" + key + "' = " + value + ": " + allowed);
  }
};

// ---------------------------------------------------------------- reading

[[noreturn]] void fail_unknown(const Context& ctx, const std::string& section, const std::string& name,
                               const std::string& value) {
  const std::string dotted = section.empty() ? name : section + "." + name;
  std::string msg = "unknown key";
  const std::string hint = suggestion(section, name);
  if (!hint.empty())
    msg += "; did you mean '" + hint + "'?";
  else if (is_section(section))
    msg += "; [" + section + "] has: " + section_keys(section);
  else
    msg += "; sections are: " + section_list();
  ctx.fail(dotted, value, msg);
}

void set_value(Scene& s, const Key& k, const toml::node& node, const Context& ctx) {
  const std::string key = full_name(k);
  const std::string shown = node_text(node);
  const std::string got = std::string(", not ") + type_phrase(node);
  switch (k.kind) {
    case Kind::Real: {
      if (const auto* f = node.as_floating_point())
        ref<double>(s, k) = f->get();
      else if (const auto* i = node.as_integer())
        ref<double>(s, k) = static_cast<double>(i->get());
      else
        ctx.fail(key, shown, "must be a number" + got);
      return;
    }
    case Kind::Int:
    case Kind::Int64: {
      long long v = 0;
      if (const auto* i = node.as_integer()) {
        v = i->get();
      } else if (const auto* f = node.as_floating_point()) {
        const double x = f->get();
        if (!(std::isfinite(x) && x == std::floor(x) && std::fabs(x) < 9.0e18))
          ctx.fail(key, shown, "must be an integer");
        v = static_cast<long long>(x);
      } else {
        ctx.fail(key, shown, "must be an integer" + got);
      }
      if (k.kind == Kind::Int) {
        if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
          ctx.fail(key, shown, "must be an integer within +-2147483647");
        ref<int>(s, k) = static_cast<int>(v);
      } else {
        ref<long long>(s, k) = v;
      }
      return;
    }
    case Kind::Bool: {
      if (const auto* b = node.as_boolean())
        ref<bool>(s, k) = b->get();
      else
        ctx.fail(key, shown, "must be true or false" + got);
      return;
    }
    case Kind::Text: {
      if (const auto* t = node.as_string())
        ref<std::string>(s, k) = t->get();
      else
        ctx.fail(key, shown, "must be a string in quotes" + got);
      return;
    }
  }
}

void note_given(Context& ctx, const std::string& key) {
  if (key == "scene.volume_fraction") ctx.volume_fraction_given = true;
  if (key == "particles.debye_length") ctx.debye_length_given = true;
}

void read_document(const toml::table& root, Scene& s, Context& ctx) {
  for (auto&& [top_key, top_node] : root) {
    const std::string section(top_key.str());
    const toml::table* table = top_node.as_table();
    if (!table) {
      Origin o;
      o.line = static_cast<int>(top_key.source().begin.line);
      ctx.origins[section] = o;
      if (is_section(section))
        ctx.fail(section, node_text(top_node), "is a section: write [" + section + "] and its keys below it");
      fail_unknown(ctx, "", section, node_text(top_node));
    }
    if (table->empty() && !is_section(section)) {
      Origin o;
      o.line = static_cast<int>(top_key.source().begin.line);
      ctx.origins[section] = o;
      const std::string hint = nearest_section(section);
      ctx.fail(section, "(a table)",
               "unknown section; " + (hint.empty() ? "sections are: " + section_list() : "did you mean [" + hint + "]?"));
    }
    for (auto&& [key, node] : *table) {
      const std::string name(key.str());
      const std::string dotted = section + "." + name;
      Origin o;
      o.line = static_cast<int>(key.source().begin.line);
      ctx.origins[dotted] = o;
      const Key* k = find_key(section, name);
      if (!k) fail_unknown(ctx, section, name, node_text(node));
      set_value(s, *k, node, ctx);
      note_given(ctx, dotted);
    }
  }
}

void apply_override(Scene& s, const std::string& text, Context& ctx) {
  const std::string label = ctx.file_label() + ": --set '" + text + "': ";
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw SceneError(label + "malformed override: expected section.key=value (no '=')");
  const std::string dotted = trim(text.substr(0, eq));
  const std::string value = trim(text.substr(eq + 1));
  const auto dot = dotted.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == dotted.size() ||
      dotted.find('.', dot + 1) != std::string::npos)
    throw SceneError(label + "malformed override: expected section.key=value, got key '" + dotted + "'");
  const std::string section = dotted.substr(0, dot), name = dotted.substr(dot + 1);
  Origin o;
  o.override_text = text;
  ctx.origins[dotted] = o;
  const Key* k = find_key(section, name);
  if (!k) fail_unknown(ctx, section, name, value.empty() ? "\"\"" : value);
  if (value.empty() && k->kind != Kind::Text)
    throw SceneError(label + "malformed override: no value after '=' for key '" + dotted + "'");

  // The value is read as a TOML value; if it is not one (a bare word such
  // as adhesive or one-way), it is taken as a string.
  toml::table parsed;
  bool is_toml = false;
  try {
    const std::string snippet = "v = " + value;
    if (toml_text_problem(snippet).line == 0) {  // (else toml++ must not read it: core/scene/toml_guard.hpp)
      parsed = toml::parse(snippet);
      is_toml = parsed.size() == 1 && parsed.contains("v");
    }
  } catch (const toml::parse_error&) {
    is_toml = false;
  }
  if (is_toml) {
    set_value(s, *k, *parsed.get("v"), ctx);
  } else {
    set_value(s, *k, toml::value<std::string>(value), ctx);
  }
  if (dotted == "scene.positions") ctx.positions_from_override = true;
  note_given(ctx, dotted);
}

// ---------------------------------------------------------------- resolving

bool close(double a, double b) { return std::fabs(a - b) <= 1e-6 * std::fabs(b); }

double implied_volume_fraction(const Scene& s) {
  return scales::volume_fraction_for(s.scene.n_particles, s.particles.radius, s.scene.box);
}

double ionic_debye_length(const Scene& s) {
  return scales::debye_length_from_ionic_strength(s.particles.ionic_strength);
}

// Derived fields. A value the user gave that disagrees with the derived one
// is left in place, so that validation names it.
void resolve(Scene& s, const Context* ctx, const fs::path& positions_base) {
  if (s.scene.box > 0 && std::isfinite(s.scene.box)) {
    const double phi = implied_volume_fraction(s);
    if (!(ctx && ctx->volume_fraction_given) || close(s.scene.volume_fraction, phi)) s.scene.volume_fraction = phi;
  }
  if (s.particles.ionic_strength > 0 && std::isfinite(s.particles.ionic_strength)) {
    const double debye = ionic_debye_length(s);
    if (!(ctx && ctx->debye_length_given) || close(s.particles.debye_length, debye)) s.particles.debye_length = debye;
  }
  if (!s.scene.positions.empty()) {
    fs::path p(s.scene.positions);
    if (p.is_relative()) p = positions_base / p;
    std::error_code ec;
    const fs::path absolute = fs::absolute(p, ec);
    if (!ec) s.scene.positions = absolute.lexically_normal().string();
  }
}

// ---------------------------------------------------------------- validation

struct Checker {
  const Scene& s;
  const Context& ctx;

  void real(bool ok, const char* key, double v, const std::string& allowed) const {
    if (!ok) ctx.fail(key, format_real(v), allowed);
  }
  void integer(bool ok, const char* key, long long v, const std::string& allowed) const {
    if (!ok) ctx.fail(key, std::to_string(v), allowed);
  }
  void text(bool ok, const char* key, const std::string& v, const std::string& allowed) const {
    if (!ok) ctx.fail(key, quote(v), allowed);
  }
};

void validate(const Scene& s, const Context& ctx) {
  const Checker c{s, ctx};
  // scene.box sets scene.volume_fraction (resolve_scene): a box too small
  // for one particle makes that infinite, so the box is checked first, for
  // the message to name it.
  const auto& sc = s.scene;
  const auto& p = s.particles;
  if (sc.box > 0 && std::isfinite(sc.box) && std::isfinite(sc.min_gap) && std::isfinite(p.radius)) {
    const double smallest = 2 * (1 + sc.min_gap) * p.radius;
    c.real(sc.box >= smallest, "scene.box", sc.box,
           "must hold a particle and its wall gaps: box >= 2 (1 + scene.min_gap) particles.radius = " +
               format_real(smallest) + " m");
  }
  // Every float must be finite (TOML allows inf and nan).
  for (const Key& k : kKeys)
    if (k.kind == Kind::Real && !std::isfinite(ref<double>(s, k)))
      ctx.fail(full_name(k), format_real(ref<double>(s, k)), "must be a finite number");

  c.integer(sc.n_particles >= 1 && sc.n_particles <= 100000000, "scene.n_particles", sc.n_particles,
            "must be from 1 to 1e8");
  c.real(p.radius > 0 && p.radius <= 1e-3, "particles.radius", p.radius,
         "must be in (0, 1e-3] m (colloidal particles; larger ones are not modelled)");
  c.real(sc.min_gap >= 0, "scene.min_gap", sc.min_gap, "must be >= 0 (units of Rp)");
  c.real(sc.box >= 0 && sc.box <= 1, "scene.box", sc.box,
         "must be in [0, 1] m (0 = from n_particles and volume_fraction)");
  if (sc.box > 0) {
    const double phi = implied_volume_fraction(s);
    c.real(phi <= 0.64, "scene.box", sc.box,
           "implies volume fraction N (4/3) pi Rp^3 / box^3 = " + format_real(phi) +
               "; must be <= 0.64 (random close packing; random placement above ~0.5 may fail)");
    c.real(close(sc.volume_fraction, phi), "scene.volume_fraction", sc.volume_fraction,
           "is set by scene.box = " + format_real(sc.box) + " (phi = " + format_real(phi) +
               "): leave scene.volume_fraction out, or set scene.box = 0");
  }
  c.real(sc.volume_fraction > 0 && sc.volume_fraction <= 0.64, "scene.volume_fraction", sc.volume_fraction,
         "must be in (0, 0.64] (random close packing; random placement above ~0.5 may fail)");
  if (sc.box == 0) {
    const double L = box_length(s);
    c.real(L <= 1, "scene.volume_fraction", sc.volume_fraction,
           "gives with scene.n_particles = " + std::to_string(sc.n_particles) + " a box of L = " + format_real(L) +
               " m; at most 1 m is supported");
    c.real(std::isfinite(L) && L >= 2 * (1 + sc.min_gap) * p.radius, "scene.min_gap", sc.min_gap,
           "leaves no room between the walls of the box L = " + format_real(L) +
               " m from scene.n_particles and scene.volume_fraction: box >= 2 (1 + scene.min_gap) particles.radius");
  }
  c.integer(sc.seed >= 0, "scene.seed", sc.seed, "must be >= 0");
  if (!sc.positions.empty()) {
    std::error_code ec;
    const fs::path path(sc.positions);
    c.text(fs::exists(path, ec), "scene.positions", sc.positions, "file not found");
    c.text(fs::is_regular_file(path, ec), "scene.positions", sc.positions, "is not a regular file");
  }
  c.real(sc.radius_spread >= 0 && sc.radius_spread <= 0.5, "scene.radius_spread", sc.radius_spread,
         "must be in [0, 0.5]");

  c.real(p.density >= 1 && p.density <= 1e5, "particles.density", p.density,
         "must be in [1, 1e5] kg m^-3 (solids and liquids)");
  c.real(p.young_modulus > 0, "particles.young_modulus", p.young_modulus, "must be > 0 Pa");
  c.real(p.poisson_ratio > -1 && p.poisson_ratio < 0.5, "particles.poisson_ratio", p.poisson_ratio,
         "must be in (-1, 0.5)");
  c.real(p.surface_energy >= 0, "particles.surface_energy", p.surface_energy, "must be >= 0 J m^-2");
  c.real(p.hamaker >= 0, "particles.hamaker", p.hamaker, "must be >= 0 J");
  c.real(p.debye_length > 0, "particles.debye_length", p.debye_length, "must be > 0 m");
  c.real(p.ionic_strength >= 0, "particles.ionic_strength", p.ionic_strength, "must be >= 0 mol/L");
  if (p.ionic_strength > 0) {
    const double debye = ionic_debye_length(s);
    c.real(close(p.debye_length, debye), "particles.debye_length", p.debye_length,
           "is set by particles.ionic_strength = " + format_real(p.ionic_strength) + " (0.304 nm / sqrt(I) = " +
               format_real(debye) + " m): give only one of them");
  }
  c.real(p.relative_permittivity >= 1, "particles.relative_permittivity", p.relative_permittivity, "must be >= 1");
  c.real(p.friction >= 0, "particles.friction", p.friction, "must be >= 0");
  c.real(p.rolling_angle > 0 && p.rolling_angle <= scales::pi / 2, "particles.rolling_angle", p.rolling_angle,
         "must be in (0, pi/2] rad");
  c.real(p.restitution > 0 && p.restitution <= 1, "particles.restitution", p.restitution, "must be in (0, 1]");
  c.real(p.min_gap_no_adhesion > 0, "particles.min_gap_no_adhesion", p.min_gap_no_adhesion, "must be > 0 m");
  c.real(p.dlvo_cutoff > 0 && p.dlvo_cutoff <= 0.1, "particles.dlvo_cutoff", p.dlvo_cutoff, "must be in (0, 0.1]");

  const auto& w = s.walls;
  c.text(w.lower == "repulsive" || w.lower == "adhesive", "walls.lower", w.lower,
         "must be \"repulsive\" or \"adhesive\"");
  c.real(w.hydration_F0 >= 0, "walls.hydration_F0", w.hydration_F0, "must be >= 0 N m^-2");
  c.real(w.hydration_delta0 > 0, "walls.hydration_delta0", w.hydration_delta0, "must be > 0 m");
  c.real(w.hydration_cutoff > 0 && w.hydration_cutoff <= 0.1, "walls.hydration_cutoff", w.hydration_cutoff,
         "must be in (0, 0.1]");
  c.real(w.surface_energy >= 0, "walls.surface_energy", w.surface_energy, "must be >= 0 J m^-2");
  c.real(w.hamaker >= 0, "walls.hamaker", w.hamaker, "must be >= 0 J");
  c.real(w.young_modulus > 0, "walls.young_modulus", w.young_modulus, "must be > 0 Pa");
  c.real(w.poisson_ratio > -1 && w.poisson_ratio < 0.5, "walls.poisson_ratio", w.poisson_ratio,
         "must be in (-1, 0.5)");

  const auto& f = s.flow;
  c.real(f.shear_rate >= 0, "flow.shear_rate", f.shear_rate, "must be >= 0 s^-1");
  c.real(f.viscosity > 0, "flow.viscosity", f.viscosity, "must be > 0 Pa s");
  c.real(f.density >= 1 && f.density <= 1e5, "flow.density", f.density,
         "must be in [1, 1e5] kg m^-3 (liquids)");
  c.text(f.coupling == "one-way" || f.coupling == "two-way", "flow.coupling", f.coupling,
         "must be \"one-way\" or \"two-way\"");
  c.real(f.cell_size >= 1, "flow.cell_size", f.cell_size, "must be >= 1 (units of Rp)");
  {
    const double L = box_length(s);
    const double cells = std::floor(L / (f.cell_size * p.radius));
    c.real(cells >= 4, "flow.cell_size", f.cell_size,
           "gives " + format_real(cells) + " grid cells per side (floor(L / (cell_size Rp)), L = " + format_real(L) +
               " m); need >= 4: use cell_size <= " + format_real(L / (4 * p.radius)) + " or a larger box");
    // The two-way fluid's grid: 512^3 cells hold ~30 GB of fields.
    c.real(f.coupling != "two-way" || cells <= 512, "flow.cell_size", f.cell_size,
           "gives " + format_real(cells) + " grid cells per side (L = " + format_real(L) +
               " m); at most 512 are supported: use cell_size >= " + format_real(L / (512 * p.radius)));
  }
  c.real(f.kernel_width > 0 && f.kernel_width <= 3.5, "flow.kernel_width", f.kernel_width,
         "must be in (0, 3.5] (units of the cell edge; a wider 3-sigma kernel reaches beyond the 12 cells "
         "the deposition holds)");
  c.real(f.solver_tolerance > 0 && f.solver_tolerance < 1, "flow.solver_tolerance", f.solver_tolerance,
         "must be in (0, 1)");
  c.text(f.viscous_form == "suspension" || f.viscous_form == "flux" || f.viscous_form == "paper", "flow.viscous_form",
         f.viscous_form, "must be \"suspension\", \"flux\" or \"paper\"");
  // The paper form divides each row by phi_v, so its fluid already feels the
  // whole -grad p: the particles' share would be counted twice.
  if (f.pressure_force && f.viscous_form == "paper")
    ctx.fail("flow.pressure_force", "true",
             "needs flow.viscous_form = \"suspension\" or \"flux\" (the \"paper\" form gives the fluid the whole "
             "pressure gradient already)");

  const auto& l = s.lubrication;
  c.real(l.eps_in > 0 && l.eps_in < l.eps_out, "lubrication.eps_in", l.eps_in,
         "must be > 0 and < lubrication.eps_out = " + format_real(l.eps_out));
  c.real(l.eps_out <= 1, "lubrication.eps_out", l.eps_out, "must be > lubrication.eps_in and <= 1");
  c.text(l.pair_normal == "jeffrey-onishi" || l.pair_normal == "honig", "lubrication.pair_normal", l.pair_normal,
         "must be \"jeffrey-onishi\" or \"honig\"");
  c.real(l.honig_reach >= 1 && l.honig_reach <= 50, "lubrication.honig_reach", l.honig_reach,
         "must be in [1, 50] (gap / R; the resistance tapers to zero from half of it)");

  const auto& b = s.brownian;
  c.real(b.temperature > 0 && b.temperature <= 1e4, "brownian.temperature", b.temperature, "must be in (0, 1e4] K");

  const auto& t = s.time;
  c.real(t.dt > 0, "time.dt", t.dt, "must be > 0 s");
  c.text(!b.enabled || t.integrator != "explicit", "time.integrator", t.integrator,
         "must be \"implicit\" or \"implicit-stiff\" with brownian.enabled = true (the thermal forces are matched "
         "to the frictions the implicit solve takes)");
  c.integer(t.fluid_steps_per_shear_time >= 1, "time.fluid_steps_per_shear_time", t.fluid_steps_per_shear_time,
            "must be >= 1");
  c.real(t.end_tGphi >= 0, "time.end_tGphi", t.end_tGphi, "must be >= 0 (0 = unset)");
  c.real(t.end_time >= 0, "time.end_time", t.end_time, "must be >= 0 s (0 = unset)");
  c.integer(t.max_steps >= 0, "time.max_steps", t.max_steps, "must be >= 0 (0 = unlimited)");
  if (t.max_steps == 0) {
    c.real(t.end_tGphi > 0 || t.end_time > 0, "time.end_tGphi", t.end_tGphi,
           "time.end_tGphi and time.end_time are both 0: set one of them (or time.max_steps > 0)");
    c.real(t.end_time > 0 || f.shear_rate > 0 || b.enabled, "time.end_tGphi", t.end_tGphi,
           "cannot be reached with flow.shear_rate = 0 and brownian.enabled = false (no physical time unit; "
           "with Brownian motion it counts Smoluchowski half-lives): set time.end_time or time.max_steps");
  }
  c.text(t.integrator == "implicit" || t.integrator == "implicit-stiff" || t.integrator == "explicit",
         "time.integrator", t.integrator, "must be \"implicit\", \"implicit-stiff\" or \"explicit\"");
  c.integer(t.implicit_iterations >= 1, "time.implicit_iterations", t.implicit_iterations, "must be >= 1");
  c.real(t.implicit_tolerance > 0 && t.implicit_tolerance < 1, "time.implicit_tolerance", t.implicit_tolerance,
         "must be in (0, 1)");
  c.real(t.skin > 0, "time.skin", t.skin, "must be > 0 (units of Rp)");
  c.integer(t.rebuild_every >= 0, "time.rebuild_every", t.rebuild_every, "must be >= 0 (0 = on displacement)");
  c.integer(t.sort_every >= 0, "time.sort_every", t.sort_every, "must be >= 0 (0 = never sort)");
  c.real(t.max_overlap > 0 && t.max_overlap <= 1, "time.max_overlap", t.max_overlap,
         "must be in (0, 1] (units of Rp)");
  if (f.coupling == "two-way" && f.shear_rate > 0) {
    const double fluid_dt = 1.0 / (t.fluid_steps_per_shear_time * f.shear_rate);
    c.real(t.dt <= fluid_dt, "time.dt", t.dt,
           "must not exceed the fluid step 1 / (time.fluid_steps_per_shear_time flow.shear_rate) = " +
               format_real(fluid_dt) + " s");
  }

  const auto& o = s.output;
  c.real(o.interval_tGphi > 0, "output.interval_tGphi", o.interval_tGphi, "must be > 0");
  c.real(o.snapshot_interval_tGphi > 0, "output.snapshot_interval_tGphi", o.snapshot_interval_tGphi, "must be > 0");
  c.real(o.checkpoint_interval_s > 0, "output.checkpoint_interval_s", o.checkpoint_interval_s, "must be > 0 s");
  c.real(o.steady_window > 0 && o.steady_window <= 1, "output.steady_window", o.steady_window, "must be in (0, 1]");
  c.integer(o.crossing_check_steps >= 0, "output.crossing_check_steps", o.crossing_check_steps,
            "must be >= 0 (particle steps between checks; 0 = at the time-series rows only)");
  c.integer(o.events_check_steps >= 0, "output.events_check_steps", o.events_check_steps,
            "must be >= 0 (particle steps between cluster comparisons; 0 = no events.csv)");
}

Scene parse_with(const std::string& text, Context& ctx, const std::vector<std::string>& overrides) {
  Scene s;
  s.source = ctx.source;
  if (!text.empty()) {
    toml::table root;
    const TomlTextProblem unsafe = toml_text_problem(text);
    if (unsafe.line > 0)
      throw SceneError(ctx.file_label() + ":" + std::to_string(unsafe.line) + ":" + std::to_string(unsafe.column) +
                       ": TOML syntax error: " + unsafe.what);
    try {
      root = toml::parse(text, ctx.source);
    } catch (const toml::parse_error& e) {
      const auto& at = e.source().begin;
      std::string description(e.description());
      std::replace(description.begin(), description.end(), '\n', ' ');
      throw SceneError(ctx.file_label() + ":" + std::to_string(at.line) + ":" + std::to_string(at.column) +
                       ": TOML syntax error: " + description);
    }
    read_document(root, s, ctx);
  }
  // A relative positions path from the file is relative to the file; one
  // from --set is relative to the current folder.
  const bool file_positions = !s.scene.positions.empty();
  for (const auto& o : overrides) apply_override(s, o, ctx);
  const fs::path base = (ctx.positions_from_override || !file_positions) ? fs::current_path() : ctx.file_dir;
  resolve(s, &ctx, base);
  validate(s, ctx);
  return s;
}

fs::path folder_of(const std::string& path) {
  if (path.empty()) return fs::current_path();
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? fs::current_path() : parent;
}

}  // namespace

// ---------------------------------------------------------------- public

Scene parse_scene_string(const std::string& toml_text, const std::string& source_name,
                         const std::vector<std::string>& overrides) {
  Context ctx;
  ctx.source = source_name;
  ctx.file_dir = folder_of(source_name);
  return parse_with(toml_text, ctx, overrides);
}

void resolve_scene(Scene& s) { resolve(s, nullptr, fs::current_path()); }

void validate_scene(const Scene& s) {
  Context ctx;
  ctx.source = s.source;
  validate(s, ctx);
}

std::string scene_to_toml(const Scene& s) {
  std::string out =
      "# coagflow scene, resolved: every key with its value in use (SI units).\n"
      "# Keys, units and ranges: docs/scenes.md.\n";
  if (s.scene.box > 0) out += "# scene.box > 0: scene.volume_fraction below is derived from it.\n";
  if (s.particles.ionic_strength > 0) out += "# particles.ionic_strength > 0: particles.debye_length is derived from it.\n";
  const char* section = "";
  for (const Key& k : kKeys) {
    if (std::string(section) != k.section) {
      section = k.section;
      out += std::string("\n[") + section + "]\n";
    }
    std::string line = std::string(k.name) + " = " + value_text(s, k);
    if (line.size() < 40) line.resize(40, ' ');
    out += line + " # " + k.comment + "\n";
  }
  return out;
}

double box_length(const Scene& s) {
  if (s.scene.box > 0) return s.scene.box;
  return scales::box_length_for(s.scene.n_particles, s.particles.radius, s.scene.volume_fraction);
}

std::vector<std::string> scene_keys() {
  std::vector<std::string> keys;
  for (const Key& k : kKeys) keys.push_back(full_name(k));
  return keys;
}

std::vector<std::string> scene_differences(const Scene& a, const Scene& b) {
  std::vector<std::string> diff;
  for (const Key& k : kKeys) {
    bool same = true;
    switch (k.kind) {
      case Kind::Real: same = ref<double>(a, k) == ref<double>(b, k); break;
      case Kind::Int: same = ref<int>(a, k) == ref<int>(b, k); break;
      case Kind::Int64: same = ref<long long>(a, k) == ref<long long>(b, k); break;
      case Kind::Bool: same = ref<bool>(a, k) == ref<bool>(b, k); break;
      case Kind::Text: same = ref<std::string>(a, k) == ref<std::string>(b, k); break;
    }
    if (!same) diff.push_back(full_name(k));
  }
  return diff;
}

}  // namespace coagflow
