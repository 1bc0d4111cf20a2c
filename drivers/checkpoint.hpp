#pragma once
// checkpoint.h5: everything a resumed run needs to continue exactly where it
// stopped (particle and contact state, statistics so far, the resolved scene).
// It is written whole to `path + ".tmp"`, fsynced, then renamed over `path`,
// so a run killed while checkpointing keeps its previous checkpoint intact.
//
// Layout (HDF5): root attributes `format` ("coagflow-checkpoint"),
// `format_version` (1), `step`, `time`; dataset `scene_toml` (string);
// `scalars/names` (strings) + `scalars/values` (doubles, same order);
// `real/<name>` and `int/<name>` (int64) with their shapes, where a name such
// as "particles/x" becomes nested groups. Non-empty arrays carry HDF5's
// Fletcher32 checksum, so a damaged file fails loudly instead of resuming
// from wrong numbers.
#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace coagflow::io {

struct CheckpointData {
  long long step = 0;
  double time = 0;
  std::string scene_toml;                                    // resolved scene text
  std::map<std::string, double> scalars;                     // statistics so far
  std::map<std::string, std::vector<double>> real_arrays;    // e.g. "particles/x"
  std::map<std::string, std::vector<long long>> int_arrays;  // e.g. "contacts/pair"
  // Shape per array name; optional on write (default 1-D). read_checkpoint
  // fills it for every array. A name may not be both real and int.
  std::map<std::string, std::vector<std::size_t>> shapes;
};

// Throws std::invalid_argument for inconsistent data (a shape that does not
// match an array's size, a bad name) before touching any file, and
// std::runtime_error when the file cannot be written; the old checkpoint then
// stays. `before_rename` is a test hook (see replace_file_atomically).
void write_checkpoint(const std::string& path, const CheckpointData& d,
                      const std::function<void(const std::string& tmp_path)>& before_rename = {});

// Throws std::runtime_error naming the file and what is wrong when it is
// missing, not HDF5, not a coagflow checkpoint, or damaged.
CheckpointData read_checkpoint(const std::string& path);

}  // namespace coagflow::io
