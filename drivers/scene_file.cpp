#include "drivers/scene_file.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace coagflow {

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  std::string text;
  if (!path.empty()) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw SceneError(path + ": cannot read the scene file (no such file)");
    if (fs::is_directory(path, ec)) throw SceneError(path + ": cannot read the scene file (it is a folder)");
    if (!fs::is_regular_file(path, ec))
      throw SceneError(path + ": cannot read the scene file (not a regular file: a scene is a TOML file on disk)");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw SceneError(path + ": cannot read the scene file");
    std::ostringstream buf;
    buf << in.rdbuf();
    text = buf.str();
  }
  return parse_scene_string(text, path, overrides);
}

}  // namespace coagflow
