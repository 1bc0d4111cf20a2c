#pragma once
// The resolved scene as a JSON object (for summary.json), made from the same
// TOML text that is written to the run folder, so the two always agree.
#include <string>

#include "core/scene/scene.hpp"

namespace coagflow {
std::string scene_to_json(const Scene& s);
}
