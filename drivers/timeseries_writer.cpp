#include "drivers/timeseries_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "drivers/atomic_file.hpp"

namespace coagflow::io {
namespace {

[[noreturn]] void os_fail(const std::string& what, const std::string& path) {
  throw std::runtime_error(what + " '" + path + "': " + std::strerror(errno));
}

std::string join_header(const std::vector<std::string>& columns) {
  std::string line;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) line += ',';
    line += columns[i];
  }
  return line;
}

std::string read_whole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) os_fail("cannot read", path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_all(int fd, const std::string& text, const std::string& path) {
  const char* data = text.data();
  std::size_t size = text.size();
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      os_fail("cannot append to", path);
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

}  // namespace

std::string TimeseriesWriter::format_value(double v) {
  if (std::isnan(v)) return "";
  char buf[64];
  if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 9.0e15)
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(v));
  else
    std::snprintf(buf, sizeof buf, "%.10g", v);  // inf / -inf print as such
  return buf;
}

std::vector<std::string> split_cells(const std::string& line, char sep) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const auto at = line.find(sep, start);
    cells.push_back(line.substr(start, at == std::string::npos ? std::string::npos : at - start));
    if (at == std::string::npos) break;
    start = at + 1;
  }
  return cells;
}

TimeseriesWriter::TimeseriesWriter(const std::string& path, const std::vector<std::string>& columns, bool resume)
    : path_(path), columns_(columns) {
  if (columns_.empty()) throw std::invalid_argument("TimeseriesWriter: no columns for '" + path + "'");
  for (const auto& c : columns_)
    if (c.empty() || c.find_first_of(",\n\r\"") != std::string::npos)
      throw std::invalid_argument("TimeseriesWriter: column name '" + c + "' is empty or holds , \" or a newline");
  const std::string header = join_header(columns_);

  // Resume keeps the file unless there is none (or it is empty: nothing to keep).
  std::string text;
  const bool keep = resume && ::access(path.c_str(), F_OK) == 0 && !(text = read_whole(path)).empty();
  if (keep) {
    const auto eol = text.find('\n');
    const std::string found = text.substr(0, eol);
    if (found != header)
      throw std::runtime_error("cannot resume '" + path + "': its header is '" + found + "', expected '" + header +
                               "'");
    // A run killed mid-row can leave a last line without its newline: drop it.
    const auto last_newline = text.find_last_of('\n');
    if (last_newline + 1 != text.size()) {
      if (::truncate(path.c_str(), static_cast<off_t>(last_newline + 1)) != 0) os_fail("cannot truncate", path);
    }
    fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd_ < 0) os_fail("cannot open", path);
  } else {
    // The header arrives atomically, so a new file is never headerless.
    write_text_atomic(path, header + "\n");
    fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd_ < 0) os_fail("cannot open", path);
  }
}

TimeseriesWriter::~TimeseriesWriter() {
  if (fd_ >= 0) {
    ::fsync(fd_);
    ::close(fd_);
  }
}

void TimeseriesWriter::row(const std::vector<double>& values) {
  if (values.size() != columns_.size())
    throw std::invalid_argument("TimeseriesWriter: " + std::to_string(values.size()) + " values for " +
                                std::to_string(columns_.size()) + " columns in '" + path_ + "'");
  std::string line;
  line.reserve(16 * values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) line += ',';
    line += format_value(values[i]);
  }
  line += '\n';
  write_all(fd_, line, path_);  // one write() per row: whole rows or (on a kill) one partial last line
}

void TimeseriesWriter::flush() {
  if (::fsync(fd_) != 0) os_fail("cannot fsync", path_);
}

void TimeseriesWriter::truncate_after_step(const std::string& path, long long step) {
  const std::string text = read_whole(path);
  const auto eol = text.find('\n');
  if (eol == std::string::npos)
    throw std::runtime_error("cannot truncate '" + path + "': it has no complete header line");
  const std::string header = text.substr(0, eol);
  const auto names = split_cells(header);
  std::size_t step_col = 0;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == "step") step_col = i;

  std::string kept = header + "\n";
  std::size_t start = eol + 1;
  while (start < text.size()) {
    const auto end = text.find('\n', start);
    if (end == std::string::npos) break;  // torn last line
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    const auto cells = split_cells(line);
    if (cells.size() != names.size() || cells[step_col].empty()) continue;
    char* stop = nullptr;
    const double s = std::strtod(cells[step_col].c_str(), &stop);
    if (stop == cells[step_col].c_str() || *stop != '\0') continue;
    if (s <= static_cast<double>(step)) kept += line + "\n";
  }
  write_text_atomic(path, kept);
}

}  // namespace coagflow::io
