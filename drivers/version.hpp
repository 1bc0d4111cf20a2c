#pragma once
// The version and the git revision of this build. They live in one generated
// file (BUILD/generated/version.cpp, from drivers/version.cpp.in) rather than
// in a compile definition of the whole library, so a new commit recompiles
// that one file instead of everything (a full CUDA rebuild is ~17 CPU-min).
namespace coagflow {

const char* version_string();  // e.g. "0.1.0"
const char* git_revision();    // short hash at configure time, or "unknown"
const char* source_folder();   // the source tree this build was configured from (its scripts/)

}  // namespace coagflow
