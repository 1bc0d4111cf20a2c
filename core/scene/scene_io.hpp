#pragma once
// Scene files: parse TOML, apply `--set section.key=value` overrides,
// resolve derived fields, validate, and write the resolved scene back.
// Every key, its unit, default and allowed range: docs/scenes.md.
// (toml++ is included only in scene_io.cpp, to keep compile times down.)
#include <stdexcept>
#include <string>
#include <vector>

#include "core/scene/scene.hpp"

namespace coagflow {

// One line: "FILE[:LINE]: key 'section.key' = VALUE: what is allowed".
// Problems from an override say "FILE: --set 'section.key=value': ...".
struct SceneError : std::runtime_error {
  using runtime_error::runtime_error;
};

// Parses TOML text (drivers/scene_file.hpp reads it from a file), applies
// the overrides in order, resolves and validates. Throws SceneError.
// source_name names the text in messages, and a relative scene.positions in
// the text is taken relative to source_name's folder.
Scene parse_scene_string(const std::string& toml_text, const std::string& source_name,
                         const std::vector<std::string>& overrides = {});

// Fills the fields other keys determine (parse_scene_string does this; call it on a
// scene built in code before validate_scene):
//  - scene.box > 0: scene.volume_fraction = N (4/3) pi Rp^3 / box^3;
//  - particles.ionic_strength > 0: particles.debye_length = 0.304 nm / sqrt(I);
//  - scene.positions: made absolute (relative to the current folder here).
void resolve_scene(Scene& s);

// Checks every key's type-independent rules (ranges, choices, consistency
// between keys, the positions file exists). Throws SceneError.
void validate_scene(const Scene& s);

// The resolved scene as TOML, every key written with its unit as a comment;
// parse_scene_string(scene_to_toml(s), ...) gives back an identical Scene.
std::string scene_to_toml(const Scene& s);

// Box edge: scene.box if > 0, else (N (4/3) pi Rp^3 / phi)^(1/3).
double box_length(const Scene& s);

// Every key as "section.key", in file order (for docs, tests and sweeps).
std::vector<std::string> scene_keys();

// The keys whose values differ between two scenes (source is ignored);
// empty when they are the same scene.
std::vector<std::string> scene_differences(const Scene& a, const Scene& b);

}  // namespace coagflow
