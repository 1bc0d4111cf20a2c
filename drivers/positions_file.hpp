#pragma once
// Reading a prepared configuration (scene.positions).
#include <string>

#include "core/placement.hpp"

namespace coagflow {

// CSV with columns x,y,z[,vx,vy,vz] in SI, one particle a line, an optional
// header line. Radii are set to `radius`. Throws std::invalid_argument (bad
// input, as for a failed random placement) with the line number on malformed
// input; `validate_configuration` checks the box.
HostConfiguration read_positions_csv(const std::string& path, double radius);

}  // namespace coagflow
