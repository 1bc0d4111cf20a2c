#pragma once
// timeseries.csv: one header line, then one row per output interval.
//
// The file is a stream appended row by row, not replaced whole: every row is
// formatted completely in memory and handed to the kernel in one write() on
// an O_APPEND descriptor, so it is in the file (page cache) as soon as row()
// returns. A run killed at any instant can at most leave the last line
// partial; a resumed run drops that partial line and every row written after
// its checkpoint (truncate_after_step), so rows are never duplicated or torn.
#include <string>
#include <vector>

namespace coagflow::io {

// The cells of one line of coagflow's CSVs (no quoting: they hold none),
// split at `sep`; "a,,b," gives four cells, the empty line one.
std::vector<std::string> split_cells(const std::string& line, char sep = ',');

class TimeseriesWriter {
 public:
  // New file (resume == false, or no file yet): written with the header line,
  // replacing any old file. resume == true: keeps the existing rows (a trailing
  // partial line is dropped) after checking that the header equals `columns`.
  TimeseriesWriter(const std::string& path, const std::vector<std::string>& columns, bool resume);
  ~TimeseriesWriter();
  TimeseriesWriter(const TimeseriesWriter&) = delete;
  TimeseriesWriter& operator=(const TimeseriesWriter&) = delete;

  // One value per column. NaN is an empty cell; integral values print without
  // decimals (step, counts); others with 10 significant digits (%.10g).
  void row(const std::vector<double>& values);
  // Rows are already in the file after row(); flush() also makes them durable
  // (fsync), for the driver to call at checkpoints.
  void flush();

  const std::vector<std::string>& columns() const { return columns_; }

  // For resume: keep the header and the rows whose `step` column (or the first
  // column when there is none named step) is <= step; drops torn lines too.
  // The file is replaced atomically: call it before opening a writer on it.
  static void truncate_after_step(const std::string& path, long long step);

  // How one value is printed in a cell (exposed for tests and other CSVs).
  static std::string format_value(double v);

 private:
  std::string path_;
  std::vector<std::string> columns_;
  int fd_ = -1;
};

}  // namespace coagflow::io
