#pragma once
// Reading a scene file: its text, then core/scene/scene_io.hpp's parser.
#include <string>
#include <vector>

#include "core/scene/scene_io.hpp"

namespace coagflow {

// Parses a scene file ("" = the empty scene, i.e. all defaults), applies
// the overrides in order, resolves and validates. Throws SceneError, also
// when the path is no regular file.
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace coagflow
