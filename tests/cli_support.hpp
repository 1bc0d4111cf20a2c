#pragma once
// Running the `coagflow` program from a test: each test has a work folder
// of its own (so that `ctest -j` can run them side by side), the program's
// stdout and stderr go to files there.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace coagflow::testing {

inline const std::string kCoagflow = std::string(COAGFLOW_BINARY_DIR) + "/coagflow";

inline std::string work_dir() {
  return std::string(COAGFLOW_BINARY_DIR) + "/test_cli_work/" +
         ::testing::UnitTest::GetInstance()->current_test_info()->test_suite_name() + "." +
         ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs `coagflow ARGS` (with `env` prepended to the command line, e.g.
// "OMP_NUM_THREADS=1"); its exit code, or 128 + the signal that killed it.
inline int run_coagflow(const std::string& args, std::string* err = nullptr, std::string* out = nullptr,
                        const std::string& env = "") {
  const std::string errfile = work_dir() + "/stderr.txt", outfile = work_dir() + "/stdout.txt";
  const std::string cmd = (env.empty() ? "" : "env " + env + " ") + kCoagflow + " " + args + " > " + outfile +
                          " 2> " + errfile;
  const int rc = std::system(cmd.c_str());
  if (err) *err = read_file(errfile);
  if (out) *out = read_file(outfile);
  // The shell reports a child killed by signal s as exit status 128 + s.
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + WTERMSIG(rc);
}

inline std::string write_scene(const std::string& name, const std::string& text) {
  const std::string path = work_dir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// A fresh work folder for each test.
class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::remove_all(work_dir());
    std::filesystem::create_directories(work_dir());
  }
};

}  // namespace coagflow::testing
