#include "core/scene/toml_guard.hpp"

namespace coagflow {

namespace {
bool begins_key(unsigned char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
         c == '"' || c == '\'';
}
}  // namespace

TomlTextProblem toml_text_problem(std::string_view text) {
  enum class In { Plain, Comment, Basic, Literal, MultiBasic, MultiLiteral } in = In::Plain;
  int line = 1, column = 0;
  bool line_start = true;  // only whitespace so far on this line
  auto problem = [&](const char* what) { return TomlTextProblem{line, column, what}; };
  auto starts = [&](size_t at, const char* s) { return text.substr(at, std::char_traits<char>::length(s)) == s; };
  for (size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      ++line;
      column = 0;
      line_start = true;
      if (in == In::Comment || in == In::Basic || in == In::Literal) in = In::Plain;  // (an unclosed string is toml++'s to report)
      continue;
    }
    ++column;
    if ((c & 0xC0) == 0x80) continue;  // a UTF-8 continuation byte: counted with its lead byte
    switch (in) {
      case In::Plain:
        if (c >= 0x80) return problem("a non-ASCII character outside a string or a comment");
        if (c == '[' && line_start) {  // a table header: `[` or `[[`, whitespace, then a key or `]`
          size_t j = i + 1;
          if (j < text.size() && text[j] == '[') ++j;
          while (j < text.size() && (text[j] == ' ' || text[j] == '\t')) ++j;
          if (j < text.size() && !begins_key(static_cast<unsigned char>(text[j])) && text[j] != ']') {
            column += int(j - i);
            return problem("a table header that does not begin with a key");
          }
        }
        if (c != ' ' && c != '\t' && c != '\r') line_start = false;
        if (c == '#') in = In::Comment;
        else if (starts(i, "\"\"\"")) in = In::MultiBasic, i += 2, column += 2;
        else if (starts(i, "'''")) in = In::MultiLiteral, i += 2, column += 2;
        else if (c == '"') in = In::Basic;
        else if (c == '\'') in = In::Literal;
        break;
      case In::Comment: break;
      case In::Basic:
        if (c == '\\') ++i, ++column;  // an escape: the next character is not the closing quote
        else if (c == '"') in = In::Plain;
        break;
      case In::Literal:
        if (c == '\'') in = In::Plain;
        break;
      case In::MultiBasic:
        if (c == '\\') {
          // A line-ending backslash: toml++ skips the whitespace after it
          // and tests the first other character for whitespace too.
          size_t j = i + 1;
          while (j < text.size() && (text[j] == ' ' || text[j] == '\t' || text[j] == '\r')) ++j;
          if (j < text.size() && text[j] == '\n') {
            while (j < text.size() && (text[j] == ' ' || text[j] == '\t' || text[j] == '\r' || text[j] == '\n')) {
              if (text[j] == '\n') ++line, column = 0;
              else ++column;
              ++j;
            }
            if (j < text.size() && static_cast<unsigned char>(text[j]) >= 0x80) {
              ++column;
              return problem("a non-ASCII character right after a line-ending backslash");
            }
            i = j - 1;
          } else {
            ++i, ++column;  // an escape
          }
        } else if (starts(i, "\"\"\"")) {
          in = In::Plain, i += 2, column += 2;
        }
        break;
      case In::MultiLiteral:
        if (starts(i, "'''")) in = In::Plain, i += 2, column += 2;
        break;
    }
  }
  return {};
}

}  // namespace coagflow
