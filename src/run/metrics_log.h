// The run's metrics (DESIGN §4-5): one row per evaluation in metrics.csv (fixed columns, header
// first) and the same rows as JSON objects in metrics.jsonl. Rows are appended and flushed one
// at a time, so a killed run keeps every row it logged.
#pragma once

#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace areq {

// A value as the CSV writes it ("%.10g").
std::string format_metric_value(double v);

class MetricsLog {
 public:
  // Opens (creating or appending to) dir/metrics.csv and dir/metrics.jsonl. When `keep_until`
  // is >= 0 (a resumed run), rows with t_env > keep_until are dropped first.
  MetricsLog(const std::string& dir, std::vector<std::string> columns, int64_t keep_until = -1);
  void write(const std::map<std::string, double>& row);

  static const std::vector<std::string>& default_columns();

 private:
  std::string dir_;
  std::vector<std::string> columns_;
  std::ofstream csv_, jsonl_;
};

}  // namespace areq
