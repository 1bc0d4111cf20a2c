#include "drivers/scene_json.hpp"

#include <sstream>
#include <toml++/toml.h>

#include "core/scene/scene_io.hpp"

namespace coagflow {

std::string scene_to_json(const Scene& s) {
  const toml::table t = toml::parse(scene_to_toml(s));
  std::ostringstream out;
  out << toml::json_formatter{t};
  return out.str();
}

}  // namespace coagflow
