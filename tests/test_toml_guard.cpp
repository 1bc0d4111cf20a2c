// The guard in front of the TOML reader (core/scene/toml_guard.hpp): non-ASCII
// characters outside strings and comments, and right after a line-ending
// backslash in a multi-line basic string, and table headers that do not
// begin with a key, are refused with their line and column; everything
// else passes to toml++ unchanged.
#include <gtest/gtest.h>

#include <string>

#include "core/scene/scene_io.hpp"
#include "core/scene/toml_guard.hpp"

namespace coagflow {
namespace {

TEST(TomlGuard, NonAsciiOutsideStringsAndCommentsIsRefusedWithItsPlace) {
  struct Case {
    const char* text;
    int line, column;
  };
  for (const Case& c : {Case{"[flow]\nshear_rat\xc3\xa9 = 1\n", 2, 10}, Case{"\xc3\x9f = 1", 1, 1},
                        Case{"a = 1 \xcc\xaa\n", 1, 7}, Case{"[fl\xc3\xb6w]\n", 1, 4},
                        Case{"s = \"\"\"\\\n\xc2\xa7\"\"\"\n", 2, 1}, Case{"s = \"\"\"x\\  \r\n   \n  \xef\xac\xb6\"\"\"", 3, 3},
                        Case{"a = \"x\" \xc2\xa0\n", 1, 9}}) {
    const TomlTextProblem p = toml_text_problem(c.text);
    EXPECT_EQ(p.line, c.line) << c.text;
    EXPECT_EQ(p.column, c.column) << c.text;
    EXPECT_FALSE(p.what.empty()) << c.text;
  }
}

TEST(TomlGuard, ATableHeaderWithoutAKeyIsRefused) {
  for (const char* text : {"[&]\n", "[[&]]\n", "[ .x]\n", "a = 1\n  [=]\n", "[\n", "[[\tx]]\n[[[x]]]\n", "[ [x]]\n"}) {
    const TomlTextProblem p = toml_text_problem(text);
    EXPECT_GT(p.line, 0) << text;
    EXPECT_NE(p.what.find("table header"), std::string::npos) << text;
  }
  // Headers with keys (bare, quoted, dotted, spaced) and arrays whose '['
  // is a value pass; `[]` is toml++'s own clean error.
  for (const char* text : {"[a]\n", "[[a]]\n", "[ a.b ]\n", "[\"q\"]\n", "['l']\n", "a = [1, [2]]\n", "[]\n",
                           "a = \"[&]\"\n"})
    EXPECT_EQ(toml_text_problem(text).line, 0) << text;
}

TEST(TomlGuard, NonAsciiInStringsAndCommentsPasses) {
  for (const char* text : {"s = \"\xc3\xa9t\xc3\xa9\"\n", "# caf\xc3\xa9\na = 1\n", "s = 'd\xc3\xa9j\xc3\xa0'\n",
                           "s = \"a \\\" \xc3\xa9\"\n", "s = '''\n\xc3\xa9\n'''\n", "s = \"\"\"\n\xc3\xa9\n\"\"\"\n",
                           "s = \"\"\"\\n\xc3\xa9\"\"\"\n", "a = 1 # \xf0\x9f\x98\x80\nb = 2\n"})
    EXPECT_EQ(toml_text_problem(text).line, 0) << text;
}

TEST(TomlGuard, ASceneWithOneIsASceneErrorNamingTheLine) {
  try {
    parse_scene_string("[flow]\nshear_rate = 1e5\nviscosit\xc3\xa9 = 1e-3\n", "s.toml");
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("s.toml:3:9: TOML syntax error: a non-ASCII character"), std::string::npos)
        << e.what();
  }
  // In a comment and a string it is read as before.
  const Scene s = parse_scene_string("# \xc3\xa9t\xc3\xa9\n[scene]\npositions = \"\"\n", "s.toml");
  EXPECT_EQ(s.scene.positions, "");
}

}  // namespace
}  // namespace coagflow
