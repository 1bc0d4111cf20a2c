#pragma once
// A path under the system's temporary folder for one test's files, named
// after the test and this process, so that two test processes at once (the
// two thread-count variants under `ctest -j`, or the suites of two
// checkouts) never share one.
#include <unistd.h>

#include <filesystem>
#include <string>

namespace coagflow::testing {

inline std::filesystem::path scratch_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("coagflow_test_" + name + "_" + std::to_string(::getpid()));
}

}  // namespace coagflow::testing
