#pragma once
// A guard in front of the TOML reader, for two faults of Debian's toml++ 3.3
// (found by tests/scene_fuzz.py under the sanitizers; toml++ issues #190,
// #294 and #295, fixed upstream after 3.3):
//  - it reaches an unreachable point (undefined behaviour: UBSan reports it,
//    an optimised build may do anything) when it asks whether a code point
//    in U+00A1..U+0499 or U+FB36..U+FEFE is whitespace, which it asks of
//    every character outside a string or a comment and of the first one
//    after a line-ending backslash in a multi-line basic string. TOML allows
//    non-ASCII characters only in strings and comments;
//  - it asserts (aborting a build with assertions, assuming with clang)
//    that a table header's first character after `[` or `[[` begins a key.
// A scene or sweep file with either is refused here, with its line and
// column, before toml++ sees it.
#include <string>
#include <string_view>

namespace coagflow {

struct TomlTextProblem {
  int line = 0, column = 0;  // 1-based; line 0: no problem
  std::string what;
};

// The first place in `text` that the TOML reader must not be shown.
TomlTextProblem toml_text_problem(std::string_view text);

}  // namespace coagflow
