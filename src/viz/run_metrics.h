// A run folder's learning-curve data for `areq plot` (DESIGN §5): the preset
// the run belongs to (`name` in its config.yaml, else the folder name before "__seed") and the
// rows of its metrics.csv (run/metrics_log.h: header first, one row per evaluation, empty cells
// for values a row does not have).
#pragma once

#include <string>
#include <vector>

namespace areq {

struct RunMetrics {
  std::string dir;
  std::string path;  // the file the rows came from (DIR/metrics.csv unless read_run was told)
  std::string preset;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  // NaN for an empty cell
  std::vector<int> lines;                 // 1-based line of each row in the file

  // Index of a column; throws std::invalid_argument naming the file and listing the columns.
  size_t column(const std::string& name) const;
  // Whether the file has that column (an eval_N.csv has no wall_time_s, an older run fewer).
  bool has_column(const std::string& name) const;
};

// The preset of a run folder: the `name` key of DIR/config.yaml when that file exists (an
// unreadable file or a missing key is an error), otherwise the folder name up to "__seed".
std::string run_preset(const std::string& dir);

// A run folder's name up to "__seed": "areq__seed0__20261213-100000" -> "areq", and a sweep run
// with a grid point "areq_hints__env.size-16__seed1" -> "areq_hints__env.size-16".
std::string run_name_without_seed(const std::string& dir);

// Reads DIR/FILE: metrics.csv, or a file of the same form such as the one `areq eval --csv`
// writes (test metrics on more episodes, one row per checkpoint). Errors (std::invalid_argument)
// name the file and line: a missing file or header, a row with the wrong number of fields, a value
// that is not a number, t_env missing or not increasing. A last line without a newline is a row
// being written by a running trainer and is skipped.
RunMetrics read_run(const std::string& dir, const std::string& file = "metrics.csv");

}  // namespace areq
