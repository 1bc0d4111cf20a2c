#include "drivers/positions_file.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace coagflow {

HostConfiguration read_positions_csv(const std::string& path, double radius) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open positions file");
  HostConfiguration c;
  std::string line;
  int lineno = 0, columns = -1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    std::vector<double> vals;
    std::stringstream ss(line);
    std::string cell;
    bool numeric = true;
    while (std::getline(ss, cell, ',')) {
      try {
        size_t used = 0;
        vals.push_back(std::stod(cell, &used));
        if (cell.find_first_not_of(" \t\r", used) != std::string::npos) numeric = false;
      } catch (const std::exception&) {
        numeric = false;
      }
    }
    if (!numeric) {
      if (c.radius.empty() && columns < 0) continue;  // header line
      throw std::invalid_argument(path + ":" + std::to_string(lineno) + ": not a number in '" + line + "'");
    }
    if (vals.size() != 3 && vals.size() != 6)
      throw std::invalid_argument(path + ":" + std::to_string(lineno) + ": expected 3 (x,y,z) or 6 (x,y,z,vx,vy,vz) columns, got " +
                               std::to_string(vals.size()));
    if (columns < 0) columns = static_cast<int>(vals.size());
    if (static_cast<int>(vals.size()) != columns)
      throw std::invalid_argument(path + ":" + std::to_string(lineno) + ": column count changed from " + std::to_string(columns));
    for (int k = 0; k < 3; ++k) c.x.push_back(vals[k]);
    for (int k = 0; k < 3; ++k) c.v.push_back(columns == 6 ? vals[3 + k] : 0.0);
    c.radius.push_back(radius);
  }
  if (c.radius.empty()) throw std::invalid_argument(path + ": no particles in positions file");
  c.has_velocity = columns == 6;
  return c;
}

}  // namespace coagflow
